"""The ros2_controllers admittance controller along one selected axis, with (17) on top.

Source: ros-controls/ros2_controllers, master 94e74de (package 6.9.0),
``admittance_controller/include/admittance_controller/admittance_rule_impl.hpp``
(``apply_parameters_update``, ``calculate_admittance_rule``,
``process_wrench_measurements``), ``admittance_controller/src/admittance_controller.cpp``
(``update_and_write_commands``: the ``~/wrench_reference`` offset added to the sensor's
wrench, PR #1249, release 4.18.0, not in humble) and control_toolbox ``filters.hpp``
(``exponentialSmoothing``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..._validation import nonnegative_float, positive_float, samples_per_period
from ._base import ForceLaw, LawForm, TickForm

__all__ = ["AdmittanceLaw", "stiffness_for_damping", "UPDATES"]

#: ``admittance.mass`` and ``admittance.stiffness`` bounds of the controller's parameter
#: definition (``admittance_controller_parameters.yaml``, ros2_controllers 94e74de).
MASS_BOUNDS = (0.0001, 1.0e6)
STIFFNESS_BOUNDS = (0.0, 1.0e8)

#: The update timings of (17) (as :class:`~fti_analysis.controller.laws.JungLaw`'s).
UPDATES = ("literal", "immediate")


def stiffness_for_damping(damping: float, mass: float, damping_ratio: float) -> float:
    """The stiffness S at which ros2_controllers' damping ratio ζ gives the damping D.

    The admittance controller never takes a damping: it computes
    D = ζ · 2 · sqrt(M S) (``apply_parameters_update`` in ``admittance_rule_impl.hpp``,
    ros-controls/ros2_controllers 94e74de), so the smallest (the only) S that gives a
    wanted D at the ratio ζ is

        S = D² / (4 ζ² M).

    Parameters
    ----------
    damping : float
        The damping D wanted along the axis (N s/m), >= 0.
    mass : float
        The admittance mass M (``admittance.mass``) along the axis (kg), > 0.
    damping_ratio : float
        The ratio ζ (``admittance.damping_ratio``), > 0 (at ζ = 0 no S gives any D).

    Returns
    -------
    float
        S (N/m).  With S > 0 the reference pose pulls on the tool: the steady force
        error is S (x_ss - x_ref), a fraction S/(S + k_e) of f_d on a wall k_e.

    Examples
    --------
    >>> stiffness_for_damping(2000.0, mass=5.5, damping_ratio=1.0)   # 2000**2 / (4 * 5.5)
    181818.18181818182
    >>> AdmittanceLaw.stiffness_for_damping(0.0, 5.5, 2.0)
    0.0
    """
    d = nonnegative_float("damping", damping)
    m = positive_float("mass", mass)
    z = positive_float("damping_ratio", damping_ratio)
    den = 4.0 * z * z * m
    if not 0.0 < den < math.inf:
        raise ValueError(
            f"4 damping_ratio² mass over- or underflows for damping_ratio={damping_ratio!r}, "
            f"mass={mass!r}"
        )
    s = d * d / den
    if d > 0.0 and s == 0.0:
        raise ValueError(
            f"the stiffness D²/(4ζ²M) underflows to 0 for damping={damping!r}, mass={mass!r}, "
            f"damping_ratio={damping_ratio!r}"
        )
    if not math.isfinite(s):
        raise ValueError(
            f"the stiffness D²/(4ζ²M) overflows for damping={damping!r}, mass={mass!r}, "
            f"damping_ratio={damping_ratio!r}"
        )
    return s


class AdmittanceLaw(ForceLaw):
    """ros2_controllers' admittance controller along one selected axis (command: a position).

    At every tick T, along the axis (x into the wall; the sensor's wrench component
    there is -f_meas, the wall pushing back), the operations of ros2_controllers'
    ``admittance_controller`` (94e74de) in their order:

    1. (optional) the adaptive law (17) at an adaptation instant (k ≡ 0 mod N,
       λ = N T) in contact, on the force offset q = b_eff Ω with
       b_eff = D + M·joint_damping: ``"literal"`` q ← q + η e(t - λ) with the error
       stored one adaptation period earlier (stored out of contact too, as
       :class:`~fti_analysis.controller.laws.JungLaw` stores it); ``"immediate"``
       q ← q + η (f_d - f_meas).  This is (17), Ω ← Ω + η e/b_eff, times b_eff;
    2. the wrench reference F_ref = f_d + q (``~/wrench_reference``, added to the raw
       sensor wrench before filtering), so the wrench used is F = F_ref - f_meas;
    3. the exponential smoothing y ← α F + (1 - α) y, α = ``ft_sensor.filter_coefficient``
       (control_toolbox ``filters::exponentialSmoothing``);
    4. a = (y - D v - S x)/M - joint_damping · v, D = ζ · 2 · sqrt(M S), x the measured
       position's deviation from the reference pose (the pose at the CURRENT joint
       state minus the reference pose), v the admittance's own velocity;
    5. semi-implicit Euler: v ← v + a T, then x_adm ← x_adm + v T;
    6. the command: the position x_adm (reference + x_adm in the controller; the
       reference pose is this law's origin).

    With ``eta=None`` (the default) there is no adaptation: F_ref = f_d, the stock
    controller with its desired force sent as the wrench reference.  With a number
    η >= 0 the law carries the offset q (and, literal, the stored error) as states and
    ``eta`` is the gain :class:`~fti_analysis.design.LawLoop` bounds; η = 0 behaves as
    the stock law but its idle offset is an integrator pole at z = 1, which the
    engine's strict test |z| < 1 counts as marginal: analyse the stock law with
    ``eta=None``.  The offset realises (17) so that η multiplies one column (the
    stored error, literal, or the reading, immediate) and b_eff never divides: with
    S = 0 and joint_damping = 0 the law is still defined.

    **The S = 0 trap.**  The controller takes a damping *ratio*, not a damping: with
    ``admittance.stiffness`` 0 on the pressing axis (the natural choice for force
    tracking, no spring to the reference pose), D = ζ · 2 · sqrt(M · 0) = 0 whatever
    ``damping_ratio`` says, and only joint_damping · M damps the contact mode
    M s² + M·joint_damping s + k_e: on a stiff wall it is nearly undamped, and the
    sensor's smoothing and the position loop's tick make it unstable (the tests: 1e5
    N/m at 500 Hz).  Damping needs S > 0 (:func:`stiffness_for_damping`), and S > 0
    costs a steady force error S (x_ss - x_ref) = S f_d/(S + k_e), unless (17) adapts
    the wrench reference (``eta``).

    Parameters
    ----------
    mass : float
        M, ``admittance.mass`` on the axis (kg), > 0.
    damping_ratio : float
        ζ, ``admittance.damping_ratio`` on the axis, >= 0.
    stiffness : float
        S, ``admittance.stiffness`` on the axis (N/m), >= 0.
    T : float
        The controller period (s), > 0 (1/``update_rate`` of the controller manager).
    joint_damping : float, optional
        ``admittance.joint_damping`` (1/s), >= 0; default 5 (the parameter's default).
        On one axis with a unit Jacobian the joint velocity is v.
    filter_coefficient : float, optional
        α, ``ft_sensor.filter_coefficient``, 0 < α <= 1; default 0.05 (the
        parameter's default; 1 is no smoothing).
    eta : float or None, optional
        The update rate η of (17), >= 0, or None (default) for no adaptation.
    lam : float, optional
        With ``eta``: the adaptation period λ, a whole multiple of T; default T.
    update : {"literal", "immediate"}, optional
        With ``eta``: the timing of (17).

    Raises
    ------
    TypeError, ValueError
        For a parameter out of its range (named with its value), or ``lam`` or
        ``update`` given without ``eta``.

    Examples
    --------
    >>> law = AdmittanceLaw(mass=5.5, damping_ratio=2.828427, stiffness=214.3, T=0.002,
    ...                     filter_coefficient=1.0)
    >>> round(law.damping, 3)                  # 2 * 2.828427 * sqrt(5.5 * 214.3)
    194.208
    >>> law.step(0.0, 10.0, 0.0, 0.0)          # 10 N short: a = 10/5.5, x = a T^2
    7.272727272727273e-06
    >>> law.form().states
    ('y', 'v', 'x_adm')
    >>> AdmittanceLaw(5.5, 2.0, 0.0, 0.002).damping   # the S = 0 trap: no damping
    0.0
    >>> AdmittanceLaw(5.5, 2.0, 0.0, 0.002, eta=0.1).form().states
    ('offset', 'err_prev', 'y', 'v', 'x_adm')
    """

    name = "admittance"
    command = "position"
    stiffness_for_damping = staticmethod(stiffness_for_damping)

    def __init__(
        self,
        mass: float,
        damping_ratio: float,
        stiffness: float,
        T: float,
        joint_damping: float = 5.0,
        filter_coefficient: float = 0.05,
        eta: float | None = None,
        lam: float | None = None,
        update: str = "literal",
    ) -> None:
        self.mass = positive_float("mass", mass)
        self.damping_ratio = nonnegative_float("damping_ratio", damping_ratio)
        self.stiffness = nonnegative_float("stiffness", stiffness)
        # the controller's own parameter definition: element_bounds<> of mass and stiffness
        for name, value, (lo, hi) in (("mass", self.mass, MASS_BOUNDS),
                                      ("stiffness", self.stiffness, STIFFNESS_BOUNDS)):  # fmt: skip
            if not lo <= value <= hi:
                raise ValueError(
                    f"{name} must be in [{lo:g}, {hi:g}], the admittance_controller's "
                    f"element_bounds, got {value!r}"
                )
        self.T = positive_float("T", T)
        self.joint_damping = nonnegative_float("joint_damping", joint_damping)
        a = positive_float("filter_coefficient", filter_coefficient)
        if a > 1.0:
            raise ValueError(f"filter_coefficient must be in (0, 1], got {filter_coefficient!r}")
        self.filter_coefficient = a
        if not isinstance(update, str) or update not in UPDATES:
            raise ValueError(f"update must be one of {UPDATES}, got {update!r}")
        if eta is None:
            if lam is not None or update != "literal":
                raise ValueError(
                    f"lam and update set the adaptive law (17): pass eta too (got lam={lam!r}, "
                    f"update={update!r}, eta=None)"
                )
            self.eta = None
            self.gain_name = None
            self.lam = None
            self.N = 1
        else:
            self.eta = nonnegative_float("eta", eta)
            self.gain_name = "eta"
            self.lam = self.T if lam is None else positive_float("lam", lam)
            self.N = samples_per_period(self.T, self.lam)
        self.update = update
        #: D = ζ 2 sqrt(M S) (N s/m), as ``apply_parameters_update`` computes it
        self.damping = self.damping_ratio * 2.0 * math.sqrt(self.mass * self.stiffness)
        #: b_eff = D + M joint_damping (N s/m): the damping of the admittance's ẍ
        self.b_eff = self.damping + self.mass * self.joint_damping
        self.reset()

    @property
    def m(self) -> float:
        """The admittance mass M (kg): the target inertia, the name the design engine reads."""
        return self.mass

    @property
    def omega(self) -> float:
        """(17)'s Ω = q / b_eff (m/s) of the current offset (nan where b_eff = 0)."""
        return self.offset / self.b_eff if self.b_eff > 0.0 else math.nan

    def params(self) -> dict:
        return {"mass": self.mass, "damping_ratio": self.damping_ratio,
                "stiffness": self.stiffness, "T": self.T, "joint_damping": self.joint_damping,
                "filter_coefficient": self.filter_coefficient, "eta": self.eta,
                "lam": self.lam, "update": self.update}  # fmt: skip

    def reset(self) -> None:
        self.offset = 0.0
        self.err_prev = 0.0
        self.y = 0.0
        self.v = 0.0
        self.x_adm = 0.0
        self.k = 0

    def step(self, f_meas: float, fd: float, x: float, xd: float, contact: bool = True) -> float:
        # (17) on the wrench reference's offset q = b_eff * Omega
        if self.eta is not None and self.k % self.N == 0:
            if self.update == "literal":
                if self.eta > 0.0 and contact:
                    self.offset = self.offset + self.eta * self.err_prev
                self.err_prev = fd - f_meas
            elif self.eta > 0.0 and contact:
                self.offset = self.offset + self.eta * (fd - f_meas)
        self.k += 1
        # offsetted wrench (F_ref + measured), then exponentialSmoothing
        wrench = fd + self.offset - f_meas
        a_f = self.filter_coefficient
        self.y = a_f * wrench + (1.0 - a_f) * self.y
        # calculate_admittance_rule: X_ddot = M^-1 (F - D X_dot - K X); - joint_damping v
        acc = (self.y - self.damping * self.v - self.stiffness * x) / self.mass
        acc -= self.joint_damping * self.v
        self.v = self.v + acc * self.T
        self.x_adm = self.x_adm + self.v * self.T
        return self.x_adm

    def _names(self) -> tuple[str, ...]:
        if self.eta is None:
            return ("y", "v", "x_adm")
        if self.update == "literal":
            return ("offset", "err_prev", "y", "v", "x_adm")
        return ("offset", "y", "v", "x_adm")

    def state(self) -> tuple[float, ...]:
        return tuple(getattr(self, s) for s in self._names()) + (self.k,)

    def set_state(self, values: Sequence[float]) -> None:
        names = self._names()
        for s, v in zip(names, values, strict=False):
            setattr(self, s, float(v))
        self.k = int(values[len(names)])

    def form(self) -> LawForm:
        names = self._names()
        return LawForm("position", self.N, self._tick(names, True), self._tick(names, False),
                       names)  # fmt: skip

    def _tick(self, names: tuple[str, ...], update: bool) -> TickForm:
        """One tick's form, composed from the step's operations as rows over (ξ, w)."""
        n = len(names)
        row = {s: np.eye(n + 4)[i] for i, s in enumerate(names)}
        f, fd, x = (np.eye(n + 4)[n + j] for j in range(3))
        nxt = {}
        if self.eta is not None:
            q = row["offset"]
            if update and self.update == "literal":
                q = q + self.eta * row["err_prev"]
                nxt["err_prev"] = fd - f
            elif update:
                q = q + self.eta * (fd - f)
            elif self.update == "literal":
                nxt["err_prev"] = row["err_prev"]
            nxt["offset"] = q
            wrench = fd + q - f
        else:
            wrench = fd - f
        a_f = self.filter_coefficient
        y = a_f * wrench + (1.0 - a_f) * row["y"]
        acc = (y - self.damping * row["v"] - self.stiffness * x) / self.mass
        acc = acc - self.joint_damping * row["v"]
        v = row["v"] + self.T * acc
        p = row["x_adm"] + self.T * v
        nxt.update(y=y, v=v, x_adm=p)
        M = np.array([nxt[s] for s in names])
        return TickForm(A=M[:, :n], B=M[:, n:], C=p[:n], D=p[n:])
