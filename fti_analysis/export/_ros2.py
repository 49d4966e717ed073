"""ros2_control's admittance controller, configured and certified with the adaptive offset.

:func:`ros2_admittance` writes the ``ros__parameters`` YAML of ros2_controllers'
``admittance_controller`` (parameter definition: ros-controls/ros2_controllers
94e74de, :data:`~fti_analysis.controller.laws.ADMITTANCE_PARAMETERS`) for one force
axis, and the piece the stock controller lacks, the adaptive law (17) as C
(:func:`~fti_analysis.export.c_controller` of an
:class:`~fti_analysis.controller.laws.AdmittanceLaw` with ``eta``) turning the force
error into the ``~/wrench_reference`` offset f_d + b_eff Ω.  The certificate in both
files' comments is computed for exactly that combination: the stock law with the
written parameters plus the offset.

The choices (the S = 0 trap of :class:`~fti_analysis.controller.laws.AdmittanceLaw`):

* M = m on the axis, ``damping_ratio`` ζ = 1, ``joint_damping`` 0 (so that the
  admittance's damping is b: b_eff = D + M joint_damping = D), and the smallest S
  that gives D = b at that ζ, S = b²/(4 ζ² M)
  (:func:`~fti_analysis.controller.laws.stiffness_for_damping`): with S = 0 the
  controller's D = ζ 2 sqrt(M S) would be 0 whatever ζ is.  The steady error S > 0
  would cost, S f_d/(S + k_e), is what (17) in the offset removes;
* ``ft_sensor.filter_coefficient`` α = 1 - exp(-2π f_c T) realises the sensor's
  low-pass of cut-off f_c (1: no smoothing, without a cut-off);
* the other axes are not selected (``selected_axes`` true on the force axis only);
  their mass, damping ratio and stiffness entries repeat the axis' (valid values,
  unused);
* the robot's names (joints, kinematics plugin and links, sensor and frames, the
  gravity compensation) are arguments; their defaults are those of the upstream test
  fixture (``admittance_controller/test/test_params.yaml``), placeholders to set for
  the robot, marked as such in the file;
* the controller manager's ``update_rate`` 1/T (a whole number of Hz, as ros2_control
  takes it) is written in a ``controller_manager`` block with the controller's
  ``type``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from .._validation import as_count, nonnegative_float, positive_float
from ..stability import ZETA_OSCILLATORY
from ._c import CCode, c_controller
from ._certificate import Certificate, wrap_lines

__all__ = ["Ros2Admittance", "ros2_admittance", "filter_coefficient", "ROBOT_DEFAULTS"]

#: The robot-specific entries and their defaults: the upstream test fixture's
#: (ros-controls/ros2_controllers 94e74de, admittance_controller/test/test_params.yaml).
ROBOT_DEFAULTS = {
    "joints": ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6"),
    "command_interfaces": ("position",),
    "state_interfaces": ("position",),
    "kinematics.plugin_name": "kinematics_interface_kdl/KinematicsInterfaceKDL",
    "kinematics.plugin_package": "kinematics_interface",
    "kinematics.base": "base_link",
    "kinematics.tip": "tool0",
    "ft_sensor.name": "ft_sensor_name",
    "ft_sensor.frame.id": "link_6",
    "control.frame.id": "tool0",
    "fixed_world_frame.frame.id": "base_link",
    "gravity_compensation.frame.id": "tool0",
    "gravity_compensation.CoG.pos": (0.1, 0.0, 0.0),
    "gravity_compensation.CoG.force": 23.0,
}


#: A ROS 2 node name: ASCII letters, digits and _, not starting with a digit, <= 255.
_NODE = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,254}")


def filter_coefficient(cutoff_hz: float | None, T: float) -> float:
    """α = 1 - exp(-2π f_c T): the exponential smoothing of a low-pass of cut-off f_c.

    ``control_toolbox::exponentialSmoothing`` y ← α x + (1 - α) y at the period T is
    the sampled first-order low-pass of time constant τ = 1/(2π f_c) with
    exp(-T/τ) = 1 - α.  Without a cut-off (None), 1: no smoothing.

    Parameters
    ----------
    cutoff_hz : float or None
        The cut-off (Hz), > 0.
    T : float
        The controller period (s), > 0.

    Returns
    -------
    float
        α in (0, 1].

    Examples
    --------
    >>> round(filter_coefficient(31.25, 0.005), 6)
    0.625344
    >>> filter_coefficient(None, 0.005)
    1.0
    """
    T = positive_float("T", T)
    if cutoff_hz is None:
        return 1.0
    fc = positive_float("cutoff_hz", cutoff_hz)
    return -math.expm1(-2.0 * math.pi * fc * T)


@dataclass(frozen=True)
class Ros2Admittance:
    """The exported ros2_control configuration: the YAML, the C offset, the certificate.

    Attributes
    ----------
    yaml : str
        The parameter file (``controller_manager`` and the controller's
        ``ros__parameters``).
    node : str
        The controller's name in it.
    axis : int
        The force axis 0..5 (x, y, z, rx, ry, rz of the control frame).
    law : AdmittanceLaw
        The combination analysed: the stock law with the written parameters and (17)
        on its wrench reference (``eta``).
    loop : LawLoop
        Its loop.
    offset : CCode
        The C offset (``fti_offset.h``, ``fti_offset.c``).
    certificate : Certificate
        The combination's certificate (the offset's).
    yaml_name : str
        The YAML's file name.
    """

    yaml: str
    node: str
    axis: int
    law: object
    loop: object
    offset: CCode
    certificate: Certificate
    yaml_name: str = "admittance_controller.yaml"

    @property
    def files(self) -> dict[str, str]:
        """File name -> text: the YAML and the offset's header and source."""
        return {self.yaml_name: self.yaml, **self.offset.files}


def _y(v) -> str:
    """A YAML scalar or flow sequence."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_y(x) for x in v) + "]"
    if isinstance(v, float):
        r = repr(v)
        return r if any(c in r for c in ".en") else r + ".0"
    if isinstance(v, int):
        return str(v)
    s = str(v)
    if not s or any(c in s for c in ":#{}[],&*!|>'\"%@`") or s.strip() != s:
        return "'" + s.replace("'", "''") + "'"
    return s


def ros2_admittance(
    m: float,
    b: float,
    T: float,
    ke_min: float,
    ke_max: float,
    *,
    eta: float | None = None,
    lam: float | None = None,
    update: str = "literal",
    zeta_min: float = ZETA_OSCILLATORY,
    sensor_cutoff: float | None = None,
    sensor_delay: int = 0,
    damping_ratio: float = 1.0,
    joint_damping: float = 0.0,
    axis: int = 2,
    contact_threshold: float = 1.0,
    node: str = "admittance_controller",
    robot: dict | None = None,
) -> Ros2Admittance:
    """The admittance controller's YAML and the C offset (17), certified together.

    Parameters
    ----------
    m, b : float
        The target inertia (kg) and damping (N s/m) along the force axis, > 0.
    T : float
        The controller period (s); 1/T must be a whole number of Hz (the controller
        manager's ``update_rate``).
    ke_min, ke_max : float
        The stiffness range to certify (N/m).
    eta : float, optional
        The rate of (17); default designed (:meth:`~fti_analysis.design.LawLoop.design`
        with ``zeta_min`` over the range).
    lam : float, optional
        The adaptation period λ, a whole multiple of T; default T.
    update : {"literal", "immediate"}
        The timing of (17).
    zeta_min : float, optional
        The damping ratio the design keeps at every pole over the range (default
        :data:`~fti_analysis.stability.ZETA_OSCILLATORY`, 0.2, the package's threshold
        of "oscillatory"; 0.3 before).
    sensor_cutoff : float, optional
        The force sensor's low-pass cut-off (Hz), realised by
        ``ft_sensor.filter_coefficient`` (:func:`filter_coefficient`); default none.
    sensor_delay : int, optional
        The force reading's delay in ticks (analysed; default 0).
    damping_ratio : float, optional
        ζ, ``admittance.damping_ratio`` on the axis (default 1), > 0.
    joint_damping : float, optional
        ``admittance.joint_damping`` (1/s), >= 0 (default 0: b_eff = D = b).
    axis : int, optional
        The force axis 0..5 (default 2, z).
    contact_threshold : float, optional
        The offset adapts while the measured pressing force exceeds it (N); default 1.
    node : str, optional
        The controller's name (default ``"admittance_controller"``).
    robot : dict, optional
        Robot-specific entries overriding :data:`ROBOT_DEFAULTS` (dotted names).

    Returns
    -------
    Ros2Admittance

    Raises
    ------
    ValueError
        For a bad argument (named), an infeasible design without ``eta``, or an
        ``eta`` that is not below its certified bound.

    Examples
    --------
    >>> r = ros2_admittance(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.02, sensor_cutoff=31.25)
    >>> round(r.law.stiffness, 3), round(r.law.filter_coefficient, 6), r.law.damping
    (12340.205, 0.625344, 1571.0)
    >>> sorted(r.files)
    ['admittance_controller.yaml', 'fti_offset.c', 'fti_offset.h']
    """
    from ..controller.laws import AdmittanceLaw, stiffness_for_damping
    from ..controller.laws._admittance import STIFFNESS_BOUNDS
    from ..controller.laws._ros2_params import ADMITTANCE_PARAMETERS, AXES
    from ..design import MAX_DELAY_SAMPLES, LawLoop, Sensor

    m = positive_float("m", m)
    b = positive_float("b", b)
    T = positive_float("T", T)
    rate = 1.0 / T
    if abs(rate - round(rate)) > 1e-9 * rate or round(rate) < 1:
        raise ValueError(
            f"T must give a whole update_rate 1/T in Hz (ros2_control's update_rate is an "
            f"integer), got T={T!r} (1/T = {rate:.12g} Hz)"
        )
    zeta = positive_float("damping_ratio", damping_ratio)
    jd = nonnegative_float("joint_damping", joint_damping)
    if isinstance(axis, bool):
        raise TypeError(f"axis must be an integer 0..5, got {axis!r}")
    ax = as_count("axis", axis, minimum=0)
    if ax > 5:
        raise ValueError(f"axis must be 0..5 ({', '.join(AXES)}), got {axis!r}")
    if not isinstance(node, str) or not _NODE.fullmatch(node):
        raise ValueError(
            f"node must be a ROS 2 node name (ASCII letters, digits and _, not starting with a "
            f"digit, at most 255 characters), got {node!r}"
        )
    if robot is not None and not isinstance(robot, dict):
        raise TypeError(f"robot must be a dict of dotted names to values, or None, got {robot!r}")
    d = b - m * jd
    if not d > 0.0:
        raise ValueError(
            f"joint_damping={joint_damping!r} gives M*joint_damping = {m * jd:g} N s/m >= "
            f"b = {b:g}: no stiffness is left to give the damping"
        )
    den = 4.0 * zeta * zeta * m
    S = d * d / den if 0.0 < den < math.inf else math.nan
    hi = STIFFNESS_BOUNDS[1]
    if not 0.0 < S <= hi:
        raise ValueError(
            f"b={b!r}, m={m!r}, damping_ratio={damping_ratio!r} give the stiffness "
            f"S = D²/(4 damping_ratio² M) = {S:.6g} N/m, outside (0, {hi:g}], the "
            "admittance_controller's bound (and S = 0 would give no damping)"
        )
    S = stiffness_for_damping(d, m, zeta)
    if sensor_cutoff is not None:
        positive_float("sensor_cutoff", sensor_cutoff)
    delay = as_count("sensor_delay", sensor_delay, minimum=0)
    if delay > MAX_DELAY_SAMPLES:
        raise ValueError(f"sensor_delay must be at most {MAX_DELAY_SAMPLES} ticks, got "
                         f"{sensor_delay!r}")  # fmt: skip
    alpha = filter_coefficient(sensor_cutoff, T)
    sensor = Sensor(None, delay)
    base = dict(mass=m, damping_ratio=zeta, stiffness=S, T=T, joint_damping=jd,
                filter_coefficient=alpha)  # fmt: skip
    if eta is None:
        design = LawLoop(AdmittanceLaw(**base, eta=0.0, lam=lam, update=update),
                         sensor).design(ke_min, ke_max, zeta_min)  # fmt: skip
        if not design.feasible:
            raise ValueError(
                f"the admittance controller with (17) has no design for zeta_min={zeta_min!r} "
                f"over ke = {ke_min:g} .. {ke_max:g} N/m: {design.reason} (pass eta, or a "
                f"smaller zeta_min)"
            )
        eta = design.gain
    law = AdmittanceLaw(**base, eta=eta, lam=lam, update=update)
    loop = LawLoop(law, sensor)
    offset = c_controller(loop, ke_min, ke_max, contact_threshold=contact_threshold)
    cert = offset.certificate

    names = dict(ROBOT_DEFAULTS)
    for k, v in (robot or {}).items():
        if k not in ROBOT_DEFAULTS:
            raise ValueError(f"robot: {k!r} is not one of {sorted(ROBOT_DEFAULTS)}")
        names[k] = v
    pos = names["gravity_compensation.CoG.pos"]
    try:
        pos_ok = not isinstance(pos, str) and len(pos) == 3 and all(
            not isinstance(x, bool) and math.isfinite(float(x)) for x in pos)  # fmt: skip
    except (TypeError, ValueError):
        pos_ok = False
    if not pos_ok:
        raise ValueError(
            f"robot['gravity_compensation.CoG.pos'] must be 3 finite numbers (m), got {pos!r}"
        )
    force = names["gravity_compensation.CoG.force"]
    try:
        force_ok = not isinstance(force, (bool, str)) and math.isfinite(float(force))
    except (TypeError, ValueError):
        force_ok = False
    if not force_ok:
        raise ValueError(
            f"robot['gravity_compensation.CoG.force'] must be a finite number (N), got {force!r}"
        )
    for k, v in names.items():
        kind = ADMITTANCE_PARAMETERS[k]["type"]
        if kind == "string_array" and not (
            isinstance(v, Sequence) and not isinstance(v, str) and v
            and all(isinstance(x, str) and x for x in v)
        ):  # fmt: skip
            raise ValueError(f"robot[{k!r}] must be a non-empty list of names, got {v!r}")
        if kind == "string" and not (isinstance(v, str) and v):
            raise ValueError(f"robot[{k!r}] must be a non-empty name, got {v!r}")
    sel = [i == ax for i in range(6)]
    lines = ["# " + ln if ln else "#" for ln in _header(law, ax, AXES, S, alpha, sensor_cutoff,
                                                         cert)]  # fmt: skip
    pos = tuple(float(x) for x in names["gravity_compensation.CoG.pos"])
    fixture = "  # robot-specific: set for your robot"
    lines += [
        "controller_manager:",
        "  ros__parameters:",
        f"    update_rate: {round(rate)}  # Hz: the certified rate 1/T",
        f"    {node}:",
        "      type: admittance_controller/AdmittanceController",
        "",
        f"{node}:",
        "  ros__parameters:",
        f"    joints: {_y(tuple(names['joints']))}{fixture}",
        f"    command_interfaces: {_y(tuple(names['command_interfaces']))}{fixture}",
        f"    state_interfaces: {_y(tuple(names['state_interfaces']))}{fixture}",
        f"    kinematics:{fixture}",
        f"      plugin_name: {_y(names['kinematics.plugin_name'])}",
        f"      plugin_package: {_y(names['kinematics.plugin_package'])}",
        f"      base: {_y(names['kinematics.base'])}",
        f"      tip: {_y(names['kinematics.tip'])}",
        "    ft_sensor:",
        f"      name: {_y(names['ft_sensor.name'])}{fixture}",
        "      frame:",
        f"        id: {_y(names['ft_sensor.frame.id'])}{fixture}",
        f"      filter_coefficient: {_y(alpha)}  # certified: 1 - exp(-2 pi f_c T)",
        "    control:",
        "      frame:",
        f"        id: {_y(names['control.frame.id'])}{fixture}",
        "    fixed_world_frame:",
        "      frame:",
        f"        id: {_y(names['fixed_world_frame.frame.id'])}{fixture}",
        f"    gravity_compensation:{fixture}",
        "      frame:",
        f"        id: {_y(names['gravity_compensation.frame.id'])}",
        "      CoG:",
        f"        pos: {_y(pos)}",
        f"        force: {_y(float(names['gravity_compensation.CoG.force']))}",
        "    admittance:  # certified: do not change without re-running the analysis",
        f"      selected_axes: {_y(sel)}  # the force axis {AXES[ax]} only",
        f"      mass: {_y([m] * 6)}",
        f"      damping_ratio: {_y([zeta] * 6)}",
        f"      stiffness: {_y([S] * 6)}  # D^2/(4 zeta^2 M): D = {_y(d)}, not 0",
        f"      joint_damping: {_y(jd)}",
        "",
    ]
    return Ros2Admittance("\n".join(lines), node, ax, law, loop, offset, cert)


def _header(law, ax, axes, S, alpha, cutoff, cert: Certificate) -> list[str]:
    out = [
        "ros2_controllers admittance_controller (parameter definition: ros-controls/",
        "ros2_controllers 94e74de), generated by fti-analysis: do not edit the certified",
        f"entries.  The force axis: {axes[ax]} ({ax}) of the control frame.",
        "",
        "The stock controller's D = damping_ratio * 2 * sqrt(M S): with S = 0 it would be",
        f"0 whatever damping_ratio is.  S = {S:.6g} N/m gives D = {law.damping:.6g} N s/m.",
        "Its steady error S/(S + ke) of f_d is removed by the adaptive law (17) in",
        "fti_offset.c, which publishes ~/wrench_reference = f_d + b_eff Omega along the",
        "axis at every tick (the controller adds it to the sensor's wrench).",
        f"filter_coefficient {alpha:.6g}: "
        + ("no sensor low-pass assumed." if cutoff is None else
           f"the {cutoff:g} Hz low-pass, 1 - exp(-2 pi f_c T)."),  # fmt: skip
        "",
    ]
    return out + wrap_lines(cert.lines())
