"""Deploy the design: the analysed law as C99 and as a ros2_control configuration.

What is deployed is what was analysed:

* :func:`c_controller` writes the law (the paper's (17)/(41), or the adaptive wrench
  offset for ros2_control's admittance controller) as a C99 header and source from
  the law object the design engine analysed, with its :class:`Certificate`
  (:func:`certify`: the gain's certified bound over the stiffness range, the
  margins) in the comments and its ranges checked by the C ``init``;
* :func:`compile_c` and :func:`load_c` build it with the system compiler
  (:data:`CFLAGS`) and step it from Python (cffi), as a
  :class:`~fti_analysis.controller.laws.ForceLaw` the simulator runs in place of the
  Python law (:class:`CompiledJungLaw`, :class:`CompiledAdmittance`);
* :func:`ros2_admittance` writes the ``ros__parameters`` YAML of ros2_controllers'
  ``admittance_controller`` and the C offset that turns the force error into its
  ``wrench_reference``, certified as the combination it is;
* :func:`export_bundle` writes all of it and a README into a folder, atomically
  (``fti-analysis export``).
"""

from ._build import (
    LINK_FLAGS,
    CLibrary,
    CompiledAdmittance,
    CompiledJungLaw,
    compile_c,
    find_compiler,
    load_c,
)
from ._bundle import Bundle, design_bundle, export_bundle
from ._c import CFLAGS, ERRORS, CCode, c_controller
from ._certificate import Certificate, certify
from ._ros2 import ROBOT_DEFAULTS, Ros2Admittance, filter_coefficient, ros2_admittance

__all__ = [
    "c_controller",
    "CCode",
    "Certificate",
    "certify",
    "compile_c",
    "load_c",
    "find_compiler",
    "CLibrary",
    "CompiledJungLaw",
    "CompiledAdmittance",
    "CFLAGS",
    "LINK_FLAGS",
    "ERRORS",
    "ros2_admittance",
    "Ros2Admittance",
    "filter_coefficient",
    "ROBOT_DEFAULTS",
    "export_bundle",
    "design_bundle",
    "Bundle",
]
