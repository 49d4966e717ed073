"""PUMA 560 links 1-3: standard DH geometry, inertial parameters and joint limits, as data.

The paper simulates "a three link rotary robot manipulator whose parameters are
taken from the first three links of PUMA 560 arm" (Sec. VII-A) without listing
them.  We take them from Peter Corke's Robotics Toolbox for Python,
``roboticstoolbox.models.DH.Puma560`` (file ``roboticstoolbox/models/DH/Puma560.py``
of ``petercorke/robotics-toolbox-python``), which compiles

* the kinematic and dynamic parameters of B. Armstrong, O. Khatib and J. Burdick,
  "The explicit dynamic model and inertial parameters of the PUMA 560 arm",
  Proc. IEEE ICRA 1986, pp. 510-518, as reconciled in P. Corke and
  B. Armstrong-Helouvry, "A search for consensus among model parameters reported
  for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613;
* the joint limits of Wang & Chen, IEEE Trans. Robotics and Automation 7(4), 1991.

The numbers below are transcribed from that file (the toolbox is a test-only
dependency; this package never imports it).  Each link is a
:class:`fti_analysis.robot.DHLink` (the machinery's one link type); the conventions
are the toolbox's: standard Denavit-Hartenberg parameters, link frame ``i`` at the
distal end of link ``i``, no joint offsets; the centre of mass ``r`` and the inertia
tensor about the centre of mass ``I = (Ixx, Iyy, Izz, Ixy, Iyz, Ixz)`` are expressed
in link frame ``i``; ``Jm`` is the motor (armature) inertia and ``G`` the gear ratio,
so the armature adds ``G**2 * Jm`` to the diagonal of the joint-space inertia.  SI
units; the joint limits are written in degrees, as the toolbox's source gives them,
and stored in radians (``numpy.radians``).

The base frame has z up and its origin at the mounting surface (the toolbox
includes the 26.45 inch pedestal in ``d1``).  The end point of the three-link arm
is the wrist centre, the origin of frame 3 shifted by ``D4`` along ``z3``, the
point that the first three joints position.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from ..robot.dh import DHLink

__all__ = [
    "LINKS",
    "D4",
    "GRAVITY",
    "INCH",
    "Q_READY",
    "X_READY",
    "SOURCE",
    "qlim",
    "motor_inertia",
    "parameter_digest",
]

#: Where the numbers come from (see the module docstring for the full references).
SOURCE = (
    "roboticstoolbox-python, roboticstoolbox/models/DH/Puma560.py (P. Corke): "
    "Armstrong, Khatib & Burdick (ICRA 1986) via Corke & Armstrong-Helouvry (ICRA 1994); "
    "joint limits from Wang & Chen (IEEE T-RA 7(4), 1991)"
)

#: One inch in metres (the toolbox gives the pedestal height in inches).
INCH = 0.0254


def _deg(lo: float, hi: float) -> tuple[float, float]:
    """Joint limits ``(min, max)`` given in degrees, in rad (``numpy.radians``)."""
    lo_rad, hi_rad = np.radians(np.array([lo, hi], dtype=float)).tolist()
    return lo_rad, hi_rad


#: Links 1-3 of ``roboticstoolbox.models.DH.Puma560`` (values transcribed verbatim).
#: Note m1 = 0: Armstrong et al. found no value and it does not enter the model once
#: the inertia about the link-1 frame (Iyy = 0.35) is used (toolbox note).
LINKS: tuple[DHLink, DHLink, DHLink] = (
    DHLink(
        name="waist",
        d=26.45 * INCH,  # mounting surface to shoulder axis
        a=0.0,
        alpha=math.pi / 2,
        m=0.0,
        r=(0.0, 0.0, 0.0),
        I=(0.0, 0.35, 0.0, 0.0, 0.0, 0.0),
        Jm=200e-6,
        G=-62.6111,
        qlim=_deg(-160.0, 160.0),
    ),
    DHLink(
        name="shoulder",
        d=0.0,
        a=0.4318,
        alpha=0.0,
        m=17.4,
        r=(-0.3638, 0.006, 0.2275),
        I=(0.13, 0.524, 0.539, 0.0, 0.0, 0.0),
        Jm=200e-6,
        G=107.815,
        qlim=_deg(-45.0, 225.0),
    ),
    DHLink(
        name="elbow",
        d=0.15005,
        a=0.0203,
        alpha=-math.pi / 2,
        m=4.8,
        r=(-0.0203, -0.0141, 0.070),
        I=(0.066, 0.086, 0.0125, 0.0, 0.0, 0.0),
        Jm=200e-6,
        G=-53.7063,
        qlim=_deg(-225.0, 45.0),
    ),
)

#: Link offset d4 of the toolbox's link 4: wrist centre = origin of frame 3 + D4 * z3 (m).
D4 = 0.4318

#: Gravitational acceleration (m/s^2), acting along -z of the base frame; the
#: toolbox's default ``gravity = [0, 0, -9.81]`` (not the standard 9.80665), kept for
#: the cross-check.
GRAVITY = 9.81

#: A representative working pose for the wall-tracking simulations (Sec. VII): the
#: toolbox's "nominal table top picking pose" ``qn`` (joints 1-3): waist at 0, upper
#: arm raised 45 degrees above the horizontal, forearm pointing 45 degrees below the
#: horizontal, elbow up.  The wrist centre is about 0.60 m in front of the base (+x,
#: the force-controlled direction), 0.15 m to the side (-d3) and 0.66 m up, with a
#: well conditioned Jacobian (condition number 2.6).  Angles in rad.
Q_READY = np.array([0.0, math.pi / 4, -math.pi])
Q_READY.flags.writeable = False

#: Wrist-centre position at ``Q_READY`` (m, base frame), from the closed form for
#: q1 = 0: x = a2 c2 + a3 c23 - d4 s23, y = -d3, z = d1 + a2 s2 + a3 s23 + d4 c23
#: (checked against the derived kinematics and the toolbox in the tests).
X_READY = np.array(
    [
        LINKS[1].a * math.cos(Q_READY[1])
        + LINKS[2].a * math.cos(Q_READY[1] + Q_READY[2])
        - D4 * math.sin(Q_READY[1] + Q_READY[2]),
        -LINKS[2].d,
        LINKS[0].d
        + LINKS[1].a * math.sin(Q_READY[1])
        + LINKS[2].a * math.sin(Q_READY[1] + Q_READY[2])
        + D4 * math.cos(Q_READY[1] + Q_READY[2]),
    ]
)
X_READY.flags.writeable = False


def qlim(links: Sequence[DHLink] = LINKS) -> np.ndarray:
    """Joint limits in radians, one row ``(min, max)`` per joint (each link's ``qlim``).

    Parameters
    ----------
    links : sequence of fti_analysis.robot.DHLink, optional
        The links (default: PUMA 560 links 1-3).

    Returns
    -------
    numpy.ndarray
        Shape ``(n, 2)``.

    Examples
    --------
    >>> import numpy as np
    >>> np.degrees(qlim())
    array([[-160.,  160.],
           [ -45.,  225.],
           [-225.,   45.]])
    """
    return np.array([link.qlim for link in links], dtype=float)


def motor_inertia(links: Sequence[DHLink] = LINKS) -> np.ndarray:
    """Armature inertia reflected to the joints, ``G**2 * Jm`` (kg m^2).

    Parameters
    ----------
    links : sequence of fti_analysis.robot.DHLink, optional
        The links (default: PUMA 560 links 1-3).

    Returns
    -------
    numpy.ndarray
        Shape ``(n,)``.

    Examples
    --------
    >>> motor_inertia().round(4)
    array([0.784 , 2.3248, 0.5769])
    """
    return np.array([link.G**2 * link.Jm for link in links])


class _Text(str):
    """A string that is its own ``repr`` (a link's text inside the digested tuple)."""

    def __repr__(self) -> str:
        return str(self)


#: The fields of :class:`~fti_analysis.robot.DHLink` that the digest's text adds only
#: where they differ from their defaults (the PUMA's links have none of them).
_EXTRA_FIELDS = ("offset", "convention", "joint", "flip")


def _digest_text(link: DHLink) -> _Text:
    """A link as the digest reads it: the text the links were first digested as.

    The committed module's digest was taken of the links' ``repr`` when they were this
    module's own dataclass (``name, d, a, alpha, m, r, I, Jm, G`` and the limits in
    degrees, ``qlim_deg``); the same text keeps that digest valid.  A field of the
    general link beyond those (:data:`_EXTRA_FIELDS`) is appended where it differs from
    its default, so that links differing in it never share a digest.
    """
    lo, hi = np.degrees(np.array(link.qlim, dtype=float)).tolist()
    text = (
        f"DHLink(name={link.name!r}, d={link.d!r}, a={link.a!r}, alpha={link.alpha!r}, "
        f"m={link.m!r}, r={link.r!r}, I={link.I!r}, Jm={link.Jm!r}, G={link.G!r}, "
        f"qlim_deg={(lo, hi)!r}"
    )
    defaults = {f.name: f.default for f in fields(DHLink)}
    for name in _EXTRA_FIELDS:
        if getattr(link, name) != defaults[name]:
            text += f", {name}={getattr(link, name)!r}"
    return _Text(text + ")")


def parameter_digest(links: Sequence[DHLink] = LINKS, d4: float = D4) -> str:
    """SHA-256 fingerprint of the parameters that the generated code bakes in.

    The cached module ``fti_analysis/_generated/puma560_arm3.py`` records the digest
    of the parameters it was generated from; :class:`fti_analysis.paper.arm.Arm` uses it
    only for links with the same digest and derives the code afresh otherwise.  The
    text digested is that of the links as first written (:func:`_digest_text`), so the
    committed digest holds for :data:`LINKS`.

    Parameters
    ----------
    links : sequence of fti_analysis.robot.DHLink, optional
        The links (default: PUMA 560 links 1-3).
    d4 : float, optional
        Offset of the wrist centre along z3 (m).

    Returns
    -------
    str
        64 hexadecimal digits.

    Examples
    --------
    >>> len(parameter_digest())
    64
    """
    text = repr((tuple(_digest_text(link) for link in links), float(d4)))
    return hashlib.sha256(text.encode()).hexdigest()


# --- the six-axis arm (Sec. VIII): the wrist links, friction and the nominal pose -----
# Appended after the three-link data; nothing above changes, so the digest of the
# generated three-link module stays valid.
__all__ += [
    "WRIST_LINKS",
    "LINKS6",
    "MotorFriction",
    "FRICTION6",
    "joint_friction6",
    "Q_NOMINAL6",
]

#: Links 4-6 of ``roboticstoolbox.models.DH.Puma560`` (the spherical wrist; values
#: transcribed verbatim like links 1-3).  Axes 4, 5 and 6 meet at the wrist centre,
#: the common origin of frames 4, 5 and 6 (``a4 = a5 = a6 = d5 = d6 = 0``).
WRIST_LINKS: tuple[DHLink, DHLink, DHLink] = (
    DHLink(
        name="wrist roll",
        d=0.4318,
        a=0.0,
        alpha=math.pi / 2,
        m=0.82,
        r=(0.0, 0.019, 0.0),
        I=(1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0),
        Jm=33e-6,
        G=76.0364,
        qlim=_deg(-110.0, 170.0),
    ),
    DHLink(
        name="wrist pitch",
        d=0.0,
        a=0.0,
        alpha=-math.pi / 2,
        m=0.34,
        r=(0.0, 0.0, 0.0),
        I=(0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0),
        Jm=33e-6,
        G=71.923,
        qlim=_deg(-100.0, 100.0),
    ),
    DHLink(
        name="flange roll",
        d=0.0,
        a=0.0,
        alpha=0.0,
        m=0.09,
        r=(0.0, 0.0, 0.032),
        I=(0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0),
        Jm=33e-6,
        G=76.686,
        qlim=_deg(-266.0, 266.0),
    ),
)

#: All six links of the toolbox's PUMA 560.
LINKS6: tuple[DHLink, ...] = LINKS + WRIST_LINKS


@dataclass(frozen=True)
class MotorFriction:
    """Friction of one joint's motor, as the toolbox gives it (measured at the motor).

    Attributes
    ----------
    B : float
        Viscous friction coefficient at the motor (N m s/rad).
    tc_pos, tc_neg : float
        Coulomb friction for positive and negative joint velocity at the motor (N m);
        the toolbox's ``Tc = [tc_pos, tc_neg]``, ``tc_neg`` negative.
    """

    B: float
    tc_pos: float
    tc_neg: float


#: Motor friction of joints 1-6 of ``roboticstoolbox.models.DH.Puma560`` (``B`` and
#: ``Tc`` transcribed verbatim; from Corke & Armstrong-Helouvry 1994).
FRICTION6: tuple[MotorFriction, ...] = (
    MotorFriction(B=1.48e-3, tc_pos=0.395, tc_neg=-0.435),
    MotorFriction(B=0.817e-3, tc_pos=0.126, tc_neg=-0.071),
    MotorFriction(B=1.38e-3, tc_pos=0.132, tc_neg=-0.105),
    MotorFriction(B=71.2e-6, tc_pos=11.2e-3, tc_neg=-16.9e-3),
    MotorFriction(B=82.6e-6, tc_pos=9.26e-3, tc_neg=-14.5e-3),
    MotorFriction(B=36.7e-6, tc_pos=3.96e-3, tc_neg=-10.5e-3),
)


def joint_friction6(
    links: Sequence[DHLink] = LINKS6, friction: tuple[MotorFriction, ...] = FRICTION6
) -> tuple[np.ndarray, np.ndarray]:
    """Joint-side Coulomb and viscous friction of the six joints, from the motor data.

    The toolbox's friction torque at joint ``i`` is
    ``-|G| (B |G| q' + Tc(sgn q'))``, so the joint sees a viscous coefficient
    ``B G**2`` and a Coulomb level ``|G| Tc``.  The toolbox's Coulomb friction is
    asymmetric (``Tc+ != |Tc-|``); here it is averaged to the symmetric
    ``|G| (|Tc+| + |Tc-|) / 2`` so that ``tau_f = coulomb sgn(q') + viscous q'`` has the
    form of Eq. (1)'s ``tau_f`` in Sec. VII-A.

    Parameters
    ----------
    links : sequence of fti_analysis.robot.DHLink, optional
        The links (for the gear ratios; default :data:`LINKS6`).
    friction : tuple of MotorFriction, optional
        Motor friction per joint (default :data:`FRICTION6`).

    Returns
    -------
    coulomb : numpy.ndarray
        Shape ``(n,)``, N m.
    viscous : numpy.ndarray
        Shape ``(n,)``, N m s/rad.

    Examples
    --------
    >>> coulomb, viscous = joint_friction6()
    >>> coulomb.round(2)
    array([25.98, 10.62,  6.36,  1.07,  0.85,  0.55])
    >>> viscous.round(2)
    array([5.8 , 9.5 , 3.98, 0.41, 0.43, 0.22])
    """
    if len(links) != len(friction):
        raise ValueError(
            f"links and friction must have the same length, got {len(links)} and {len(friction)}"
        )
    gear = np.array([abs(link.G) for link in links])
    viscous = np.array([f.B for f in friction]) * gear**2
    coulomb = gear * np.array([(abs(f.tc_pos) + abs(f.tc_neg)) / 2 for f in friction])
    return coulomb, viscous


#: The six-axis working pose: the toolbox's ``qn`` with ``q5`` negated,
#: ``(0, pi/4, -pi, 0, -pi/4, 0)``.  Joints 1-3 are :data:`Q_READY`; with q5 = -pi/4 the
#: tool z axis points straight down (the toolbox's ``qn`` tilts it 90 degrees off), so
#: a probe along z6 meets a horizontal surface square on.  Wrist centre at
#: (0.5963, -0.1501, 0.6575) m (:data:`X_READY`).  Angles in rad.
Q_NOMINAL6 = np.array([0.0, math.pi / 4, -math.pi, 0.0, -math.pi / 4, 0.0])
Q_NOMINAL6.flags.writeable = False


# --- the six-axis arm of Sec. VIII as SerialArm objects: the model and the plant -------
__all__ += ["TOOL_LENGTH", "TOOL_MASS", "TOOL_COM_Z", "nominal_arm6", "true_arm6"]

#: Wrist centre to probe tip along z6 (m).  Assumed: the paper gives no tool geometry;
#: a JR3 wrist force/torque sensor (about 40 mm thick) plus a probe of about 160 mm.
TOOL_LENGTH = 0.20

#: Mass of the tool (JR3 sensor with its mounting plates and the probe), kg.  Assumed.
TOOL_MASS = 1.0

#: Centre of mass of the tool on z6 (m), assumed half way along the tool.
TOOL_COM_Z = 0.10


def nominal_arm6():
    """The controller's model of Sec. VIII: the PUMA 560, no tool mass, no friction.

    A :class:`fti_analysis.robot.SerialArm` of :data:`LINKS6` (G²J_m on the diagonal,
    gravity 9.81 m/s² along -z).  The TCP is the probe tip, ``(0, 0, TOOL_LENGTH)`` in
    frame 6, as for the plant: the controller knows the tool geometry but not its
    mass or the joint friction.

    Examples
    --------
    >>> arm = nominal_arm6()
    >>> arm.tool.mass, arm.tool.tcp, bool(arm.friction(np.ones(6)).any())
    (0.0, (0.0, 0.0, 0.2), False)
    >>> T = arm.fkine(Q_NOMINAL6)
    >>> T[:3, 3].round(3), float(T[2, 2].round(12))   # probe tip 0.2 m below the wrist
    (array([ 0.596, -0.15 ,  0.457]), -1.0)
    """
    from ..robot import SerialArm, Tool

    return SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, TOOL_LENGTH)), name="nominal PUMA 560")


def true_arm6(tool_mass: float = TOOL_MASS, coulomb=None, viscous=None):
    """The simulated plant of Sec. VIII: the tool as a point mass on link 6, joint friction.

    Parameters
    ----------
    tool_mass : float, optional
        Mass of the JR3 sensor and probe (kg), at ``(0, 0, TOOL_COM_Z)`` in frame 6;
        default :data:`TOOL_MASS`.
    coulomb, viscous : array_like, shape (6,), optional
        Joint-side friction; default :func:`joint_friction6` (the toolbox's motor
        friction reflected through the gears, Coulomb averaged).

    Returns
    -------
    fti_analysis.robot.SerialArm

    Examples
    --------
    >>> arm = true_arm6()
    >>> arm.tool.mass, [round(f.viscous, 2) for f in arm.joint_friction]
    (1.0, [5.8, 9.5, 3.98, 0.41, 0.43, 0.22])
    """
    from ..robot import JointFriction, SerialArm, Tool

    c_default, v_default = joint_friction6()
    c = c_default if coulomb is None else np.asarray(coulomb, dtype=float)
    v = v_default if viscous is None else np.asarray(viscous, dtype=float)
    for name, value in (("coulomb", c), ("viscous", v)):
        if value.shape != (6,):
            raise ValueError(f"{name} must hold 6 values, got shape {value.shape}")
    return SerialArm(
        LINKS6,
        tool=Tool(tool_mass, (0.0, 0.0, TOOL_COM_Z), (0.0, 0.0, TOOL_LENGTH)),
        friction=[JointFriction(float(a), float(b)) for a, b in zip(c, v, strict=True)],
        name="true PUMA 560 with tool and friction",
    )
