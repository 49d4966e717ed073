"""Any serial arm of revolute joints: DH tables, toolbox models and URDFs.

The public names live here; the implementation is in private modules
(:mod:`~fti_analysis.robot.dh`, :mod:`~fti_analysis.robot.serial`,
:mod:`~fti_analysis.robot._codegen`, :mod:`~fti_analysis.robot._pinocchio`,
:mod:`~fti_analysis.robot._inertial`, :mod:`~fti_analysis.robot.interop`).
:mod:`~fti_analysis.robot._lagrange`, the sympy Lagrangian of a three-link DH arm (the
symbolic reference, and the generator of the paper's committed three-link kernels), is
not imported here: it imports sympy.

* :class:`DHLink` (standard or modified DH), :class:`FrameLink` (general joint
  frames), :class:`Tool`, :class:`JointFriction`: frozen data, checked on creation;
* :class:`SerialArm`: pose, Jacobian, ``J' q'``, ``D``, ``h``, friction, forward and
  inverse dynamics, energy, inverse kinematics, and the fast unchecked kernels
  (generated straight-line Python, or pinocchio with ``backend="pinocchio"``);
* :func:`from_roboticstoolbox`, :func:`from_urdf` (through pinocchio, the ``urdf``
  extra) and :func:`to_urdf`;
* :func:`check_inertial_data` (:class:`InertialFinding`): inertial data that look like
  placeholders or are physically impossible, which the two readers above report as an
  :class:`InertialDataWarning`.

Examples
--------
>>> from fti_analysis.paper.puma560 import LINKS6, Q_NOMINAL6
>>> from fti_analysis.robot import SerialArm, Tool
>>> arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)), name="PUMA 560")
>>> arm.n, arm.fkine(Q_NOMINAL6)[:3, 3].round(3)
(6, array([ 0.596, -0.15 ,  0.457]))
"""

from ._inertial import InertialDataWarning, InertialFinding, check_inertial_data
from .dh import DHLink, FrameLink, JointFriction, Tool
from .interop import from_roboticstoolbox, from_urdf, to_urdf
from .serial import SerialArm

__all__ = [
    "DHLink",
    "FrameLink",
    "Tool",
    "JointFriction",
    "SerialArm",
    "from_roboticstoolbox",
    "from_urdf",
    "to_urdf",
    "check_inertial_data",
    "InertialFinding",
    "InertialDataWarning",
]
