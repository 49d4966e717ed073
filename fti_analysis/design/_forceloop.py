"""ForceLoop: the digital force loop on one axis, as implemented, with its exact bounds."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_count,
    as_nonnegative,
    as_positive,
    nonnegative_float,
    positive_float,
    samples_per_period,
    scalar_or_array,
)
from ..stability import ZETA_OSCILLATORY
from . import _loopmap
from ._approach import ApproachResponse
from ._sensor import MAX_DELAY_SAMPLES, Sensor

__all__ = [
    "ForceLoop",
    "StepResponse",
    "CrackResponse",
    "UPDATES",
    "MAX_TICKS_PER_PERIOD",
    "GROUP_RANGE",
    "ETA_MAX",
    "MAX_POINTS",
    "ACCURACY",
    "minimise_over",
]

#: The update timings of (17): see :class:`ForceLoop`.
UPDATES = _loopmap.UPDATES

#: The most controller ticks per adaptation period, N = λ/T, a :class:`ForceLoop`
#: accepts (its period map is a matrix power, cheap in N, but a simulation of it is
#: not).
MAX_TICKS_PER_PERIOD = 100_000

#: The range of the per-tick groups β_T = bT/m and κ_T = k_e T²/m within which the
#: loop map is computed.  Outside it the map's entries lose all relative accuracy
#: against the identity (below) or overflow in the N-th power (above); the
#: limits are far outside any implemented loop (β_T = 1e-9 is b/m = 1e-6 s⁻¹ at
#: 1 kHz).
GROUP_RANGE = (1e-9, 1e6)

#: The largest update rate η accepted (η* of a loop is of order 1; beyond this the
#: period map's entries approach overflow).
ETA_MAX = 1e6

#: The relative accuracy of :meth:`ForceLoop.eta_bound`, :meth:`ForceLoop.eta_bound_over`
#: and :meth:`ForceLoop.ke_limit` where κ = k_e λ²/m >= 1e-5 (tested against a 30-digit
#: reference; 1e-14/κ below it).
ACCURACY = 1e-9

#: The approach speeds (m/s) :meth:`ForceLoop.approach_response` accepts: a nanometre
#: per second to a kilometre per second (beyond, the start's distance from the wall
#: and the impact's force lose their meaning in double precision).
APPROACH_SPEEDS = (1e-9, 1e3)

#: The largest desired force (N) of the approach analysis.
MAX_FORCE = 1e9

#: The most stiffness values (or broadcast (η, k_e) pairs) one call evaluates: about
#: 6 s of :meth:`ForceLoop.eta_bound` on this project's 2-core machine.
MAX_POINTS = 200_000


def check_speed(name: str, value: object) -> float:
    """An approach speed (m/s): a number within :data:`APPROACH_SPEEDS`, or an error naming it."""
    if np.ndim(value):
        raise TypeError(f"{name} must be a number, got {value!r}")
    v = positive_float(name, value)
    if not APPROACH_SPEEDS[0] <= v <= APPROACH_SPEEDS[1]:
        raise ValueError(
            f"{name} must be in [{APPROACH_SPEEDS[0]:g}, {APPROACH_SPEEDS[1]:g}] m/s, got {value!r}"
        )
    return v


def _check_update(update: object) -> str:
    if not isinstance(update, str) or update not in UPDATES:
        raise ValueError(f"update must be one of {UPDATES}, got {update!r}")
    return update


@dataclass(frozen=True)
class StepResponse:
    """The contact force after a step of f_d, from the exact discrete loop.

    Attributes
    ----------
    t : numpy.ndarray
        Controller ticks kT (s) from the step, which falls on an update instant.
    force : numpy.ndarray
        The true contact force at the ticks, normalised: 0 is the force before the
        step, 1 the new set-point.
    overshoot : float
        max(force) - 1, as a percentage of the step (0 when it never exceeds 1).
    settling : float
        The first tick (s) after which the force stays within ±2 % of the step;
        ``inf`` if it has not settled by the end of ``t``.
    diverged_at : float or None
        For an unstable loop, the tick (s) at which the force passed 1e12 times the
        step and the response was cut there; None otherwise.
    """

    t: np.ndarray
    force: np.ndarray
    overshoot: float
    settling: float
    diverged_at: float | None = None


@dataclass(frozen=True)
class CrackResponse:
    """The contact force while the tool crosses a triangular crack, exact discrete loop.

    The wall recedes at depth/flank_time for one flank and comes back as fast on
    the other (Sec. VII-C, Figs. 5, 7 and 8: 0.02 m deep, 1 s a flank), unknown to
    the controller; the loop rests at f_d in contact before it.

    Attributes
    ----------
    t : numpy.ndarray
        Controller ticks kT (s) from the start of the crack (an update instant).
    force_error : numpy.ndarray
        f_e - f_d (N) at the ticks: negative while the wall runs away.
    depth, flank_time : float
        The crack (m, s); the flanks' kinks fall on the nearest ticks.
    peak : float
        max |f_e - f_d| (N).
    contact_lost_at : float or None
        The first tick (s) at which f_d + force_error <= 0: the tool leaves the wall
        there and the linear loop (in contact) no longer describes it; None if it
        stays in contact.  Always None when ``fd`` was not given.
    diverged_at : float or None
        For an unstable loop, where the response passed 1e12 depths and was cut.
    """

    t: np.ndarray
    force_error: np.ndarray
    depth: float
    flank_time: float
    peak: float
    contact_lost_at: float | None = None
    diverged_at: float | None = None


class ForceLoop:
    """The digital force loop on the force axis, as implemented; exact η bounds.

    The impedance law (41) with K = 0 in contact, V = (f_d - f_meas - b ẋ + bΩ)/m,
    is evaluated at every controller tick kT from x, ẋ and the sensor's reading, and
    its acceleration command is held over the tick and realised exactly (the ideal
    inner loop ẍ = V).  Ω is updated by (17) every λ = N T.  The environment is the
    flat wall (15), f_e = k_e (x - x_e), in contact.  ``m`` and ``b`` are the
    *target* impedance inertia and damping of (41) in the force direction, not the
    robot's mass.

    Parameters
    ----------
    m : float
        Target inertia of (41) (kg), > 0.
    b : float
        Target damping of (41) (N s/m), > 0.
    lam : float
        Adaptation period λ of (17) (s), > 0.
    T : float, optional
        Controller period (s), with λ/T an integer N (to 1e-9); default λ (N = 1).
    update : {"literal", "immediate"}
        When the error enters Ω.  ``"literal"``: Ω(t) = Ω(t - λ) + η ε(t - λ)/b,
        the error of the previous update instant (Eq. (17) as printed).
        ``"immediate"``: the error measured at the update instant, used from that
        instant on.
    sensor : Sensor, optional
        The force measurement; default ideal (no filter, no delay).
    inner : {"ideal", "tdc"}
        The inner loop.  ``"ideal"`` (default): the command is realised exactly,
        ẍ = V over the tick.  ``"tdc"``: time-delay control (42) on a robot of
        inertia ``robot_mass`` pressed on the wall, m_r ẍ = τ - f_e, with
        τ_k = τ_{k-1} + m̂ (V_k - (ẋ_k - ẋ_{k-1})/T) held over the tick.
    robot_mass : float, optional
        For ``"tdc"``: the robot's effective inertia along the force axis at the
        pose (kg), e.g. 1/(J D⁻¹ Jᵀ) for that direction.
    model_mass : float, optional
        For ``"tdc"``: the controller's model of it, m̂ (the D̂ of (42)); default
        ``robot_mass``.

    Raises
    ------
    ValueError, TypeError
        For m, b, lam or T not positive and finite, λ not a whole multiple of T,
        more than :data:`MAX_TICKS_PER_PERIOD` ticks per period, an unknown
        ``update`` or a ``sensor`` that is not a :class:`Sensor`.

    Notes
    -----
    The loop's state at an update instant is (x, ẋ, [filter], delay line, Ω), and
    one period maps it linearly: M(η) = M_0 + η g rᵀ (see
    :mod:`fti_analysis.design._loopmap`).  Its characteristic polynomial is affine
    in η, p(z) = D(z) + η N(z), so a pole meets |z| = 1 only at the η where
    D/N is real on the circle: the roots of a polynomial in cos θ, plus z = -1.
    η* is the smallest of them if the loop is stable halfway below it (the number of
    poles inside is constant between crossings).  With T = λ, no sensor and
    ``"literal"`` the model is the ``"digital"`` one of
    :func:`fti_analysis.stability.exact_eta_bound`.

    Examples
    --------
    >>> loop = ForceLoop(m=50.0, b=1571.0, lam=0.005)    # Sec. VIII's z axis, 200 Hz
    >>> round(loop.eta_bound(1e5), 4)
    0.1267
    >>> jr3 = Sensor(cutoff_hz=31.25, delay_samples=1)
    >>> round(ForceLoop(50.0, 1571.0, 0.005, sensor=jr3).eta_bound(1e5), 4)
    0.0395
    """

    def __init__(
        self,
        m: float,
        b: float,
        lam: float,
        T: float | None = None,
        update: str = "literal",
        sensor: Sensor | None = None,
        inner: str = "ideal",
        robot_mass: float | None = None,
        model_mass: float | None = None,
    ) -> None:
        for name, value in (("m", m), ("b", b), ("lam", lam)):
            if np.ndim(value):
                raise TypeError(f"{name} must be a number, got {value!r}")
        self.m = positive_float("m", m)
        self.b = positive_float("b", b)
        self.lam = positive_float("lam", lam)
        if T is None:
            T = self.lam
        elif np.ndim(T):
            raise TypeError(f"T must be a number, got {T!r}")
        T_ = positive_float("T", T)
        if T_ > self.lam * (1 + 1e-9):
            raise ValueError(
                f"T must not exceed lam (lam = N T with N >= 1), got T={T!r}, lam={lam!r}"
            )
        self.N = samples_per_period(T_, self.lam)
        if self.N > MAX_TICKS_PER_PERIOD:
            raise ValueError(
                f"lam/T = {self.N} ticks per adaptation period exceeds "
                f"{MAX_TICKS_PER_PERIOD}: T={T!r}, lam={lam!r}"
            )
        self.T = self.lam / self.N
        self.update = _check_update(update)
        if sensor is None:
            sensor = Sensor()
        if not isinstance(sensor, Sensor):
            raise TypeError(
                f"sensor must be a fti_analysis.design.Sensor, got {type(sensor).__name__}: "
                f"{sensor!r} (Sensor.from_force_sensor converts a simulation's ForceSensor)"
            )
        self.sensor = sensor
        if not isinstance(inner, str) or inner not in _loopmap.INNERS:
            raise ValueError(f"inner must be one of {_loopmap.INNERS}, got {inner!r}")
        self.inner = inner
        if inner == "ideal":
            if robot_mass is not None or model_mass is not None:
                raise ValueError(
                    "robot_mass and model_mass describe the time-delay inner loop: pass "
                    f"inner='tdc' with them (got robot_mass={robot_mass!r}, "
                    f"model_mass={model_mass!r})"
                )
            self.robot_mass = self.model_mass = None
        else:
            if robot_mass is None:
                raise ValueError(
                    "inner='tdc' needs robot_mass, the robot's inertia along the force axis (kg)"
                )
            for name, value in (("robot_mass", robot_mass), ("model_mass", model_mass)):
                if np.ndim(value):
                    raise TypeError(f"{name} must be a number, got {value!r}")
            self.robot_mass = positive_float("robot_mass", robot_mass)
            self.model_mass = (
                self.robot_mass
                if model_mass is None
                else positive_float("model_mass", model_mass)
            )
        if sensor.cutoff_hz is not None:
            lo, hi = GROUP_RANGE
            a = self.T / sensor.tau
            if not lo <= a <= hi:
                raise ValueError(
                    f"cutoff_hz = {sensor.cutoff_hz:g} Hz gives T/tau = {a:.3g} outside "
                    f"[{lo:g}, {hi:g}] at T = {self.T:g} s (a cut-off far above the rate is "
                    "no filter: pass cutoff_hz=None)"
                )
        self._st = self._structure(sensor.delay_samples)
        # the group's parameters, all named: any of them may be the one out of range
        self._check_group("m, b and T (lam unless T is given)", self.b * self.T / self.m,
                          "beta_T = b T/m")  # fmt: skip

    # ------------------------------------------------------------------ helpers
    def _structure(self, delay: int) -> _loopmap.Structure:
        a = None if self.sensor.cutoff_hz is None else self.T / self.sensor.tau
        if self.inner == "ideal":
            return _loopmap.Structure(self.N, a, delay, self.update)
        return _loopmap.Structure(
            self.N, a, delay, self.update, "tdc", self.m / self.robot_mass, self.m / self.model_mass
        )

    def __repr__(self) -> str:
        inner = (
            ""
            if self.inner == "ideal"
            else f", inner='tdc', robot_mass={self.robot_mass:g}, model_mass={self.model_mass:g}"
        )
        return (
            f"ForceLoop(m={self.m:g}, b={self.b:g}, lam={self.lam:g}, T={self.T:g}, "
            f"update={self.update!r}, sensor={self.sensor!r}{inner})"
        )

    @property
    def beta(self) -> float:
        """β = bλ/m, the damping group of (16) per adaptation period."""
        return self.b * self.lam / self.m

    @property
    def n_states(self) -> int:
        """Dimension of the period map: 3 + [filter] + delay ticks."""
        return self._st.n

    def kappa(self, ke: ArrayLike) -> float | np.ndarray:
        """κ = k_e λ²/m, the stiffness group per adaptation period.

        Parameters
        ----------
        ke : float or array_like
            Environment stiffness k_e (N/m), > 0.
        """
        return scalar_or_array(self._ke(ke) * self.lam**2 / self.m)

    def taylor_bound(self) -> float:
        """The paper's bound (32), bλ/(bλ + m), for comparison (it ignores T, sensor)."""
        return 1.0 / (1.0 + self.m / self.b / self.lam)

    def _check_group(self, name: str, value, label: str) -> None:
        lo, hi = GROUP_RANGE
        v = np.asarray(value, float)
        if np.any(v < lo) or np.any(v > hi):
            raise ValueError(
                f"{name} gives {label} outside [{lo:g}, {hi:g}] (got "
                f"{np.min(v):.3g} .. {np.max(v):.3g}) with m={self.m:g}, b={self.b:g}, "
                f"T={self.T:g}: the loop map is not computed accurately there"
            )

    def _ke(self, ke: ArrayLike) -> np.ndarray:
        ke_ = as_positive("ke", ke)
        if ke_.size > MAX_POINTS:
            raise ValueError(f"ke holds {ke_.size} values; at most {MAX_POINTS} per call")
        self._check_group("ke (with m and T)", ke_ * self.T**2 / self.m, "kappa_T = ke T^2/m")
        if self.inner == "tdc":
            for mass, label in ((self.robot_mass, "robot_mass"), (self.model_mass, "model_mass")):
                self._check_group("ke", ke_ * self.T**2 / mass, f"ke T^2/{label}")
        return ke_

    def _eta(self, eta: ArrayLike, positive: bool = False) -> np.ndarray:
        eta_ = as_positive("eta", eta) if positive else as_nonnegative("eta", eta)
        if np.any(eta_ > ETA_MAX):
            raise ValueError(f"eta must be at most {ETA_MAX:g}, got {eta!r}")
        if eta_.size > MAX_POINTS:
            raise ValueError(f"eta holds {eta_.size} values; at most {MAX_POINTS} per call")
        return eta_

    def _groups(self, ke: np.ndarray, b: ArrayLike | None = None):
        b_ = self.b if b is None else b
        return np.asarray(b_, float) * self.T / self.m, ke * self.T**2 / self.m

    def _matrices(self, eta: np.ndarray, ke: np.ndarray, b=None) -> np.ndarray:
        bt, kt = self._groups(ke, b)
        mats = self._st.period_matrix(eta, bt, kt)
        if not np.all(np.isfinite(mats)):
            raise ValueError(
                f"ke up to {np.max(ke):g} N/m makes the period map overflow "
                f"(N = {self.N} ticks of a loop far outside stability)"
            )
        return mats

    # ------------------------------------------------------------------ public
    def poles(self, eta: ArrayLike, ke: ArrayLike) -> np.ndarray:
        """Z-plane poles of the λ-periodic map, every state included.

        Parameters
        ----------
        eta : float or array_like
            Update rate η of (17), >= 0.
        ke : float or array_like
            Environment stiffness k_e (N/m), > 0; broadcast against ``eta``.

        Returns
        -------
        numpy.ndarray
            Complex poles, shape ``broadcast_shape + (n_states,)``, sorted by
            decreasing |z|.

        Examples
        --------
        >>> z = ForceLoop(50.0, 1571.0, 0.005).poles(0.02, 1e5)
        >>> z.shape, bool(np.all(np.abs(z) < 1))
        ((3,), True)
        """
        eta_ = self._eta(eta)
        ke_ = self._ke(ke)
        if np.broadcast(eta_, ke_).size > MAX_POINTS:
            raise ValueError(f"eta and ke broadcast to more than {MAX_POINTS} points")
        z = np.linalg.eigvals(self._matrices(eta_, ke_))
        order = np.argsort(-np.abs(z), axis=-1, kind="stable")
        return np.take_along_axis(z, order, axis=-1)

    def spectral_radius(self, eta: ArrayLike, ke: ArrayLike) -> float | np.ndarray:
        """Largest |z| of :meth:`poles` (< 1: asymptotically stable).

        Parameters
        ----------
        eta : float or array_like
            Update rate η of (17), >= 0.
        ke : float or array_like
            Environment stiffness k_e (N/m), > 0; broadcast against ``eta``.

        Examples
        --------
        >>> loop = ForceLoop(50.0, 1571.0, 0.005)
        >>> loop.spectral_radius(0.02, 1e5) < 1 < loop.spectral_radius(0.2, 1e5)
        True
        """
        return scalar_or_array(np.max(np.abs(self.poles(eta, ke)), axis=-1))

    def damping(self, eta: ArrayLike, ke: ArrayLike) -> float | np.ndarray:
        """The smallest damping ratio ζ = -Re s/|s| over the poles, s = ln(z)/λ.

        Poles on the positive real axis, and z = 0 (delay states), have ζ = 1; a
        pole z = -r rings sample to sample and has ζ = -ln r/√(ln² r + π²).

        Parameters
        ----------
        eta : float or array_like
            Update rate η of (17), >= 0.
        ke : float or array_like
            Environment stiffness k_e (N/m), > 0; broadcast against ``eta``.

        Examples
        --------
        >>> round(ForceLoop(50.0, 1571.0, 0.005).damping(0.02, 1e5), 3)
        0.27
        """
        return scalar_or_array(_min_damping_batch(self.poles(eta, ke)))

    def eta_bound(self, ke: ArrayLike) -> float | np.ndarray:
        """The exact η*: every pole strictly inside |z| = 1 for 0 < η < η*.

        The smallest η > 0 at which the spectral radius reaches 1; 0.0 when the
        loop is unstable (or marginal) for every small η > 0, ``inf`` when no
        crossing exists and the loop is stable for all η > 0.

        **Accuracy**: within :data:`ACCURACY` = 1e-9 relative of the exact η*, for
        both inner loops, with or without filter and delay, wherever the stiffness
        group per adaptation period κ = k_e λ²/m is at least 1e-5 (every loop of the
        paper and its notebooks; 5e-4 is a 1 kN/m wall at m = 50 kg, λ = 5 ms).
        Below it the slow poles sit within about κ of z = 1, where the period map's
        rounding leaves about 3e-15/κ; 1e-14/κ is the stated accuracy there.  Both
        are checked against a reference written independently in the tests (the
        period map built tick by tick from the law's text, its spectral radius
        bisected, the bracket confirmed in 30-digit arithmetic) on 200 random loops
        with κ in [1e-5, 1], half of them time-delay control with a delay of one to
        three ticks, and 24 with κ in [1e-8, 1e-5].  The candidates come from the
        crossing polynomial; the first is then polished on the period map's spectral
        radius to a bracket of 1e-12 (the polynomial's roots in cos θ are ill
        conditioned for slow crossings, θ near 0).

        Parameters
        ----------
        ke : float or array_like
            Environment stiffness k_e (N/m), > 0; the result has its shape.

        Returns
        -------
        float or numpy.ndarray

        Examples
        --------
        >>> loop = ForceLoop(5.0, 800.0, 0.002)            # 500 Hz
        >>> round(loop.taylor_bound(), 4), round(loop.eta_bound(2e5), 4)
        (0.2424, 0.2288)
        """
        ke_ = self._ke(ke)
        bt, kt = self._groups(ke_)
        out = _loopmap.eta_bounds(self._st, np.broadcast_to(bt, ke_.shape), kt)
        return scalar_or_array(out)

    def eta_bound_over(self, ke_min: float, ke_max: float, num: int = 65) -> tuple[float, float]:
        """η* certified over the whole stiffness interval, and the worst stiffness.

        The result is min over k_e in [ke_min, ke_max] of :meth:`eta_bound`.  The
        argument: η*(k_e) is the lowest positive crossing of the loop's crossing
        curves Im(D conj N)(e^{jθ}; k_e) = 0 in the (k_e, θ) plane (plus z = -1),
        and η is analytic in k_e along each branch of them.  The minimum of the
        lower envelope therefore lies at an end of the interval, at a stationary
        point of a branch, or where a branch is born (a fold of the curves, where
        η* jumps down) or where the loop turns unstable for every η (η* = 0).  A
        scan of ``num`` log-spaced stiffnesses brackets each of these between
        neighbouring scan points, and Brent's method on the two cells around each local
        minimum of the scan locates it (a stationary point, or the limit at a
        jump) to 1e-8 in log k_e (η to about 1e-15 at a smooth minimum), off the grid.  The
        one feature a scan cannot bracket is a branch that is born and dies
        between two neighbouring scan points; raise ``num`` to shrink that gap.

        **Certified**: before it returns a finite η > 0, the loop is checked to be
        stable (spectral radius < 1) at η (1 - :data:`ACCURACY`) on a grid four times
        finer than the scan; a stiffness where it is not is a minimum the scan
        missed, and is searched in its cell (a RuntimeError if that does not
        resolve it).  The value is accurate to :data:`ACCURACY` as
        :meth:`eta_bound` is; the tests attack it with time-delay loops over
        2.6-decade intervals, and it is never above a 2001-point scan's minimum by
        more than that.  The worst stiffness comes out of a numerical search:
        compare it with a tolerance, never exactly.

        Parameters
        ----------
        ke_min, ke_max : float
            The stiffness interval (N/m), 0 < ke_min <= ke_max.
        num : int
            Scan points, >= 3 (default 65).

        Returns
        -------
        (float, float)
            η* over the interval and the stiffness at which it is reached.

        Examples
        --------
        >>> loop = ForceLoop(50.0, 1571.0, 0.005)
        >>> eta, ke = loop.eta_bound_over(1e4, 1e5)
        >>> round(eta, 4), round(ke)
        (0.1267, 100000)
        """
        lo, hi = self._interval(ke_min, ke_max)
        num = as_count("num", num, minimum=3)
        if num > 100_000:
            raise ValueError(f"num must be at most 100000, got {num!r}")
        if lo == hi:
            return float(self.eta_bound(lo)), lo
        func = lambda k: np.asarray(self.eta_bound(k))  # noqa: E731
        rho = lambda eta, k: np.asarray(  # noqa: E731
            self.spectral_radius(np.full(np.shape(k), eta), k)
        )
        return certified_minimum(func, rho, lo, hi, num)

    def _interval(self, ke_min, ke_max) -> tuple[float, float]:
        for name, value in (("ke_min", ke_min), ("ke_max", ke_max)):
            if np.ndim(value):
                raise TypeError(f"{name} must be a number, got {value!r}")
        lo = positive_float("ke_min", ke_min)
        hi = positive_float("ke_max", ke_max)
        if lo > hi:
            raise ValueError(
                f"ke_min must not exceed ke_max, got ke_min={ke_min!r}, ke_max={ke_max!r}"
            )
        for name, value in (("ke_min", lo), ("ke_max", hi)):
            try:
                self._ke(np.array([value]))
            except ValueError as exc:
                raise ValueError(f"{name} = {value!r}: {exc}") from None
        return lo, hi

    def ke_limit(self, eta: float, ke_start: float | None = None) -> float:
        """The largest stiffness up to which the loop is stable at this η.

        Starting from ``ke_start`` (default κ = k_e λ²/m = 1e-4, a very soft
        contact), the stiffness is doubled until the spectral radius reaches 1, then
        the boundary is bisected to 1e-12 relative.  Returns 0.0 if the loop is
        already unstable at ``ke_start``, and ``inf`` if it stays stable up to the
        top of :data:`GROUP_RANGE`.

        **Accuracy**: within :data:`ACCURACY` = 1e-9 relative (where κ = k_e λ²/m at
        the limit is at least 1e-5, as :meth:`eta_bound`), checked against the
        tests' independent 30-digit reference on 130 random loops (the radius is
        below 1 at the limit's lower end and at least 1 at its upper end).  The
        doubling assumes the loop does not turn unstable and stable again between
        two stiffnesses a factor 2 apart; the tests' 40-point scans below each limit
        found no such loop.

        Parameters
        ----------
        eta : float
            Update rate η of (17), > 0.
        ke_start : float, optional
            Stiffness the search starts from (N/m), > 0; default κ = 1e-4.

        Examples
        --------
        >>> round(ForceLoop(50.0, 1571.0, 0.005).ke_limit(0.02))
        558767
        """
        if np.ndim(eta):
            raise TypeError(f"eta must be a number, got {eta!r}")
        eta_ = float(self._eta(eta, positive=True))
        start = 1e-4 * self.m / self.lam**2 if ke_start is None else ke_start
        k = float(self._ke(start))
        top = GROUP_RANGE[1] * self.m / self.T**2

        def stable(ke: float) -> bool:
            return bool(
                _loopmap.spectral_radius_of(self._matrices(np.array(eta_), np.array(ke))) < 1.0
            )

        return doubling_limit(stable, k, top)

    def delay_margin(self, eta: float, ke: float, max_extra: int = 64) -> int:
        """The extra whole ticks of sensor delay that keep the loop stable.

        The largest j such that the loop is stable with the sensor's delay plus 0,
        1, ..., j ticks; -1 if it is unstable already; ``max_extra`` if it is still
        stable with that many (the search stops there).

        **Accuracy**: an integer, exact wherever the spectral radius at the margin
        is not within about 1e-13 of 1 (a loop on its stability boundary); checked
        against the tests' 30-digit reference on 65 random loops.

        Parameters
        ----------
        eta : float
            Update rate η of (17), >= 0.
        ke : float
            Environment stiffness k_e (N/m), > 0.
        max_extra : int, optional
            Most extra ticks tried, >= 0; default 64 (at most
            :data:`MAX_DELAY_SAMPLES` with the sensor's own delay).

        Examples
        --------
        >>> ForceLoop(50.0, 1571.0, 0.005).delay_margin(0.02, 1e5)
        2
        """
        if np.ndim(eta) or np.ndim(ke):
            raise TypeError(f"eta and ke must be numbers, got eta={eta!r}, ke={ke!r}")
        eta_ = self._eta(eta)
        ke_ = self._ke(ke)
        extra = as_count("max_extra", max_extra, minimum=0)
        d0 = self.sensor.delay_samples
        if d0 + extra > MAX_DELAY_SAMPLES:
            raise ValueError(
                f"max_extra must keep the delay within {MAX_DELAY_SAMPLES} ticks, got {max_extra!r}"
            )
        bt, kt = self._groups(ke_)
        for j in range(extra + 1):
            st = self._structure(d0 + j)
            rho = _loopmap.spectral_radius_of(st.period_matrix(eta_, bt, kt))
            if not rho < 1.0:
                return j - 1
        return extra

    def step_response(self, eta: float, ke: float, duration: float | None = None) -> StepResponse:
        """The contact force after a step of f_d, from the exact discrete loop.

        The loop rests at the old set-point (Ω = 0, the filter and the delay line
        reading the old force); f_d steps at t = 0, an update instant.  The force
        is the true contact force k_e (x - x_e) at every tick.

        Parameters
        ----------
        eta : float
            Update rate η, >= 0.
        ke : float
            Stiffness (N/m), > 0.
        duration : float, optional
            Length (s); default: long enough for the slowest pole to decay by 1e-4
            (at most 200 000 ticks).

        Examples
        --------
        >>> r = ForceLoop(50.0, 1571.0, 0.005).step_response(0.02, 1e5)
        >>> round(r.overshoot, 1), round(r.settling, 3)
        (48.7, 0.39)
        """
        if np.ndim(eta) or np.ndim(ke):
            raise TypeError(f"eta and ke must be numbers, got eta={eta!r}, ke={ke!r}")
        eta_ = float(self._eta(eta))
        ke_ = self._ke(ke)
        if duration is None:
            rho = float(_loopmap.spectral_radius_of(self._matrices(np.array(eta_), ke_)))
            if rho >= 1.0:
                raise ValueError(
                    f"the loop is unstable at eta={eta_:g}, ke={float(ke_):g} (spectral radius "
                    f"{rho:.6g} per period): pass a duration to see it diverge"
                )
            periods = 200 if rho <= 0 else math.log(1e-4) / math.log(min(rho, 1 - 1e-9))
            ticks = int(min(max(periods, 20) * self.N, 200_000))
        else:
            dur = positive_float("duration", duration)
            ticks = int(math.ceil(dur / self.T))
            if ticks > 2_000_000:
                raise ValueError(f"duration {duration!r} s is more than 2e6 ticks of T={self.T:g}")
        t, f = _step_force(self._st, eta_, *self._groups(ke_), ticks)
        out = _step_metrics(t * self.T, f)
        if len(t) < ticks + 1:  # cut where it diverged
            return StepResponse(out.t, out.force, out.overshoot, math.inf, float(t[-1] * self.T))
        return out

    def crack_response(
        self,
        eta: float,
        ke: float,
        fd: float | None = None,
        depth: float = 0.02,
        flank_time: float = 1.0,
        duration: float | None = None,
    ) -> CrackResponse:
        """The force error while the tool crosses a triangular crack (Figs. 5, 7, 8).

        The wall's position along the force axis runs away by ``depth`` in
        ``flank_time`` and comes back in as long (the paper's crack: 0.02 m, 0.05 m
        a flank crossed in 1 s, x_e' = 0.02 m/s), with the loop resting at f_d in
        contact before it.  The wall velocity is held over each tick and changes at
        the ticks nearest to the kinks; everything else is :meth:`step_response`'s
        exact discrete loop, the sensor, the update timing and the inner loop
        included.  Without adaptation (η = 0) and with an ideal sensor the error on
        a flank settles at -b x_e' (Sec. VII-C: 440 x 0.02 = 8.8 N); (17) drives it
        back to zero.

        Parameters
        ----------
        eta : float
            Update rate η, >= 0.
        ke : float
            Stiffness (N/m), > 0.
        fd : float, optional
            The desired force (N), > 0: with it, the first tick at which the tool
            would leave the wall is reported (``contact_lost_at``).
        depth : float
            Crack depth (m), > 0 (default 0.02).
        flank_time : float
            Time to cross one flank (s), at least one tick (default 1.0).
        duration : float, optional
            Length (s) from the crack's start; default 3 ``flank_time``.

        Examples
        --------
        >>> loop = ForceLoop(1.0, 440.0, 0.005, T=0.001)       # Sec. VII, Fig. 8
        >>> r0 = loop.crack_response(0.0, 4e4)                 # Fig. 7: no adaptation
        >>> round(float(r0.force_error[999]), 3)               # end of the first flank
        -8.8
        >>> r = loop.crack_response(0.3, 4e4, fd=20.0)         # Fig. 8: eta = 0.3
        >>> abs(float(r.force_error[999])) < 1e-6, r.contact_lost_at is None
        (True, True)
        >>> round(r.peak, 1)                                   # at the reversal, t = 1 s
        14.0
        """
        if np.ndim(eta) or np.ndim(ke):
            raise TypeError(f"eta and ke must be numbers, got eta={eta!r}, ke={ke!r}")
        eta_ = float(self._eta(eta))
        ke_ = float(self._ke(ke))
        fd_ = None if fd is None else positive_float("fd", fd)
        depth_ = positive_float("depth", depth)
        flank = positive_float("flank_time", flank_time)
        k1 = int(round(flank / self.T))
        if k1 < 1:
            raise ValueError(
                f"flank_time must be at least one tick T={self.T:g} s, got {flank_time!r}"
            )
        dur = 3.0 * flank if duration is None else positive_float("duration", duration)
        ticks = int(math.ceil(dur / self.T - 1e-9))
        if ticks > 2_000_000:
            raise ValueError(f"duration {dur!r} s is more than 2e6 ticks of T={self.T:g}")
        wall = np.zeros(ticks)
        wall[: min(k1, ticks)] = 1.0 / k1  # in depths per tick: away, then back
        wall[k1 : min(2 * k1, ticks)] = -1.0 / k1
        bt, kt = self._groups(np.asarray(ke_))
        t, y = _run_ticks(self._st, eta_, bt, kt, ticks, np.zeros(self.n_states), wall)
        t = t * self.T
        err = ke_ * depth_ * y
        diverged = float(t[-1]) if len(t) < ticks + 1 else None
        lost = None
        if fd_ is not None:
            off = np.nonzero(fd_ + err <= 0.0)[0]
            lost = float(t[off[0]]) if off.size else None
        peak = float(np.max(np.abs(err))) if diverged is None else math.inf
        return CrackResponse(t, err, depth_, k1 * self.T, peak, lost, diverged)

    def approach_response(
        self,
        eta: float,
        ke: float,
        *,
        speed: float,
        fd: float | None = None,
        duration: float | None = None,
        contact_threshold: float = 1.0,
        phase: float = 0.5,
        return_speed: float | None = None,
        cycle: bool = True,
    ) -> ApproachResponse:
        """The loop from the free approach through the impact, with contact loss, exactly.

        The same controller, sensor, update timing and inner loop as the rest of
        this class, on a wall that can only push: f_e = k_e max(p, 0), p the tip's
        position from the wall.  Before the controller sees contact (the measured,
        filtered and delayed force above ``contact_threshold``, as
        :class:`~fti_analysis.controller.ForceTrackingController` decides it) it runs
        the free-space impedance (13) with K = 0 along the axis, whose steady speed
        toward the wall is ``speed``; in contact it runs (41) with (17).  Free space
        and contact are two linear modes; the switches inside a tick are located
        exactly (closed-form roots of the tip's motion, Newton-polished) and the
        state there comes from each mode's matrix exponential: no fixed-step
        integration.  The semantics, step by step, are in
        :mod:`fti_analysis.design._approach`.  A response that bounces is searched
        for the periodic orbit it approaches (:class:`BounceCycle`).

        Parameters
        ----------
        eta : float
            Update rate η of (17), >= 0.
        ke : float
            Wall stiffness (N/m), > 0.
        speed : float
            The tip's speed toward the wall before the impact (m/s), > 0: the
            steady speed of the free-space law, whose reference then moves at
            ``speed - fd/b``.
        fd : float, optional
            Desired force (N), > ``contact_threshold``; default 20 (the paper's).
        duration : float, optional
            Length (s) from the start; default: the impact plus long enough for the
            contact loop's slowest pole to decay by 1e-4, and at least 1 s (2 s
            where the contact loop is unstable).
        contact_threshold : float, optional
            Measured force (N), >= 0, above which the controller is in contact;
            default 1 (the controller's default).
        phase : float, optional
            When the tip reaches the wall, as a fraction of the first adaptation
            period, in [0, 1); default 0.5.
        return_speed : float, optional
            The free-space law's steady speed (m/s) once the controller has seen
            contact (a speed toward the wall, >= 0; after a contact loss it brings
            the tip back at it); default f_d/b, the reference holding beyond the
            wall with K = 0 along the axis.  A controller whose impedance keeps a
            spring K_n along the axis in free space (``ForceTrackingController``
            applies its K there; Sec. VIII's ``IMPEDANCE_EXPERIMENT`` has 11844
            N/m) pulls the tip back toward a reference held δ beyond the wall at
            about (f_d + K_n δ)/b: pass that.  It decides whether a bounce
            persists: on the KR210 of ``tests/test_approach_robot.py`` (m = 200,
            b = 6000, δ = 5 mm) the full robot bounces for 6 s from K_n ≈ 19000
            N/m on, and this loop with the equivalent return speed does too.
        cycle : bool, optional
            Search a bouncing response for its periodic orbit (default True).

        Returns
        -------
        ApproachResponse

        Examples
        --------
        >>> from fti_analysis.design import Sensor
        >>> loop = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))
        >>> r = loop.approach_response(0.00337, 2e5, speed=0.04)
        >>> r.contact_losses, round(r.peak_force), r.outcome   # one bounce at the impact
        (1, 188, 'settles')
        >>> slow = loop.approach_response(0.00337, 2e5, speed=0.004)
        >>> slow.outcome, slow.contact_losses
        ('settles', 0)
        """
        from ._approach import response

        eta_, ke_, fd_, thr, ph, ret = self._approach_args(
            eta, ke, fd, contact_threshold, phase, return_speed
        )
        v = check_speed("speed", speed)
        dur = None if duration is None else positive_float("duration", duration)
        if not isinstance(cycle, bool):
            raise TypeError(f"cycle must be True or False, got {cycle!r}")
        return response(self, eta_, ke_, v, fd_, dur, thr, ph, ret, cycle)

    def approach_speed_limit(
        self,
        eta: float,
        ke_min: float,
        ke_max: float,
        *,
        fd: float | None = None,
        contact_threshold: float = 1.0,
        phase: float = 0.5,
        return_speed: float | None = None,
        num: int = 9,
        full_output: bool = False,
    ):
        """The largest approach speed with no contact loss over a stiffness range.

        At each stiffness the margin of :meth:`approach_response` (the lowest
        position of the tip after it has stopped going in: > 0 it stays on the wall)
        is bracketed from v = f_d/b by factors of 4; the bracket's cell is scanned
        upwards on the ratio 2^(1/8) to its first loss, and that step is bisected
        to 1e-4 relative; the limit is the safe end.  A run with no loss ends on a
        certificate rather than a horizon: in contact the loop is linear, and its
        exact linear future (the contact period map's powers, then a bound on the
        rest) is shown to stay on the wall and above the contact threshold.  Over
        the range the per-stiffness limit is scanned on ``num`` log-spaced
        stiffnesses and Brent's method refines the least one in its two cells (at an
        end of the range, only if the limit dips inside the end cell).

        **What is checked**: the limit keeps contact and a speed 1e-4 above it
        loses it; four speeds below it, halving, keep contact (a loss there restarts
        the search below it).  **Blind spots**: contact loss is not monotone in the
        speed.  The margin is a sawtooth at the 1 % level, where the impact and the
        dips after it fall against the controller's ticks, with loss windows
        between safe speeds; a window narrower than the scan's step (9.1 %) below
        the first loss found is not seen, and finer than 1e-4 the limit means
        nothing.  Nor is a minimum over stiffness between two scan points that the
        refinement does not bracket seen, nor a graze between the certificate's
        four samples per tick.  The impact's phase against the controller's clock
        is fixed (``phase``); try a few where it matters.

        Parameters
        ----------
        eta : float
            Update rate η of (17), >= 0.
        ke_min, ke_max : float
            The stiffness interval (N/m), 0 < ke_min <= ke_max.
        fd, contact_threshold, phase, return_speed
            As :meth:`approach_response`.
        num : int, optional
            Scan points over the interval, >= 1 (default 9).
        full_output : bool, optional
            Return a :class:`SpeedLimit` (the speed, the stiffness where it is
            reached, the reason and the scan) instead of the speed.

        Returns
        -------
        float or SpeedLimit
            The speed (m/s): 0.0 if the loop leaves the wall at every speed (its
            contact loop is unstable at this η, or the set-point's own transient
            leaves the wall), ``inf`` if no speed up to 100 m/s makes it leave.

        Examples
        --------
        >>> from fti_analysis.design import Sensor
        >>> loop = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))
        >>> v = loop.approach_speed_limit(0.00337, 2e5, 2e5)
        >>> round(v * 1e3, 1)          # mm/s
        12.4
        >>> loop.approach_response(0.00337, 2e5, speed=0.9 * v).contact_losses
        0
        >>> loop.approach_response(0.00337, 2e5, speed=1.1 * v).contact_losses
        1
        """
        from ._approach import speed_limit_over

        lo, hi = self._interval(ke_min, ke_max)
        eta_, _, fd_, thr, ph, ret = self._approach_args(
            eta, lo, fd, contact_threshold, phase, return_speed
        )
        n = as_count("num", num, minimum=1)
        if n > 1000:
            raise ValueError(f"num must be at most 1000, got {num!r}")
        if not isinstance(full_output, bool):
            raise TypeError(f"full_output must be True or False, got {full_output!r}")
        out = speed_limit_over(self, eta_, lo, hi, fd_, thr, ph, ret, n)
        return out if full_output else out.speed

    def _approach_args(self, eta, ke, fd, contact_threshold, phase, return_speed):
        for name, value in (("eta", eta), ("ke", ke), ("fd", fd), ("phase", phase),
                            ("contact_threshold", contact_threshold),
                            ("return_speed", return_speed)):  # fmt: skip
            if np.ndim(value):
                raise TypeError(f"{name} must be a number, got {value!r}")
        eta_ = float(self._eta(eta))
        ke_ = float(self._ke(ke))
        thr = nonnegative_float("contact_threshold", contact_threshold)
        fd_ = 20.0 if fd is None else positive_float("fd", fd)
        if fd_ > MAX_FORCE:
            raise ValueError(f"fd must be at most {MAX_FORCE:g} N, got {fd!r}")
        if not fd_ > thr:
            raise ValueError(
                f"fd must exceed contact_threshold (the controller would never see the "
                f"set-point as contact), got fd={fd!r}, contact_threshold={contact_threshold!r}"
            )
        ph = nonnegative_float("phase", phase)
        if not ph < 1.0:
            raise ValueError(f"phase must be in [0, 1), got {phase!r}")
        ret = fd_ / self.b if return_speed is None else nonnegative_float(
            "return_speed", return_speed
        )
        if ret > APPROACH_SPEEDS[1]:
            raise ValueError(
                f"return_speed must be at most {APPROACH_SPEEDS[1]:g} m/s, got {return_speed!r}"
            )
        return eta_, ke_, fd_, thr, ph, ret

    def design(
        self,
        ke_min: float,
        ke_max: float,
        zeta_min: float = ZETA_OSCILLATORY,
        *,
        approach_speed: float | None = None,
        fd: float | None = None,
        contact_threshold: float = 1.0,
        b_range: tuple[float, float] | None = None,
        m_range: tuple[float, float] | None = None,
    ):
        """A certified η/b design over a stiffness range: see :class:`Design`.

        With ``approach_speed`` the design also keeps contact through the impact:
        the recommended η must have :meth:`approach_speed_limit` over the interval
        above that speed.  The recommendation of the damping alone is tried first;
        if its limit is too low, four more η spread over the damped range are, and
        the fastest-decaying of those that keep contact is recommended.  If none
        does, the design is infeasible and its remedies are the nearest change that
        keeps contact, one at a time: a slower approach (the largest limit of the
        η tried, which may be a very slow adaptation), a larger b, a faster rate or
        a faster sensor (searched up to 16 times the present value, to a factor
        2^(1/8)).

        With ``b_range`` (and optionally ``m_range``) the target impedance is
        searched too, on a 7-point (and 5-point) log grid: the feasible design (ζ >=
        ``zeta_min`` and, with ``approach_speed``, contact kept) with the fastest
        worst-case decay is returned, its loop carrying the chosen m and b (the
        pairs are tried in the order of their damping-only decay, which bounds the
        decay they reach once contact is kept, until none can beat the best);
        ``impedance_search`` lists every pair tried.  The grid is the blind spot: a
        better impedance between its points is not seen.

        Parameters
        ----------
        ke_min, ke_max : float
            The stiffness interval k_e (N/m), 0 < ke_min <= ke_max.
        zeta_min : float, optional
            The damping ratio every pole should keep over the interval, in (0, 1);
            default :data:`~fti_analysis.stability.ZETA_OSCILLATORY` (0.2, the
            package's threshold of "oscillatory", which was 0.3 here before).
        approach_speed : float, optional
            The speed (m/s) at which the tool meets the surface, > 0.
        fd, contact_threshold : float, optional
            As :meth:`approach_response` (20 N and 1 N by default).
        b_range, m_range : (float, float), optional
            Ranges of the target damping (N s/m) and inertia (kg) to search.

        Returns
        -------
        Design

        Examples
        --------
        >>> d = ForceLoop(50.0, 1571.0, 0.005).design(1e4, 1e5)
        >>> round(d.eta_star, 4), d.eta < d.eta_star
        (0.1267, True)
        """
        from ._report import make_design_full

        return make_design_full(
            self, ke_min, ke_max, zeta_min, approach_speed, fd, contact_threshold,
            b_range, m_range,
        )  # fmt: skip


def _min_damping_batch(z: np.ndarray) -> np.ndarray:
    """ζ of the least damped pole, s = ln z (the period is the unit; ζ is scale-free).

    Vectorised over a batch of pole sets (the minimum is over the last axis), with the
    complex ``np.log``.  Not :func:`fti_analysis.stability.min_damping_ratio`, which takes
    one set of poles: that one counts every pole on the positive real axis as ζ = 1,
    where this one gives -1 for one outside the circle, and their ζ may differ in the
    last bit (``np.log(z).real`` against ``math.log(abs(z))``).
    """
    r = np.abs(z)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(np.where(r > 0, z, 1.0))
        zeta = np.where(r > 0, -s.real / np.abs(s), 1.0)
    zeta = np.where(np.isfinite(zeta), zeta, 1.0)
    return np.min(zeta, axis=-1)


def minimise_over(
    func, grid: np.ndarray, ztol: float = 1e-12, end_probe: bool = False
) -> tuple[float, float]:
    """min of func on [grid[0], grid[-1]]: scan, then Brent around every local minimum.

    The search behind the η* of a stiffness interval (:meth:`ForceLoop.eta_bound_over`,
    which also verifies it; the command line's ``"sampled"`` line uses it alone).

    Parameters
    ----------
    func : callable
        ``func(ke)`` of a 1-D array of stiffnesses, a non-negative bound per stiffness.
    grid : numpy.ndarray
        Increasing positive stiffnesses of the scan (geometric in practice).
    ztol : float
        Where func reaches 0, the bisection of that stiffness in log k_e stops at this
        width.
    end_probe : bool
        A local minimum of the scan at an end of the grid is first probed 1e-6 (in
        log k_e) inside; if func is not lower there the end is taken (its scan value is
        exact) without Brent on the end cell, whose iterations crawl to the boundary.
        :class:`ForceLoop` uses neither option (its numbers unchanged); :class:`LawLoop`
        both (``ztol`` 1e-8, the accuracy of Brent's location).

    Returns
    -------
    (float, float)
        The minimum and the stiffness where it is reached (0.0 and the first stiffness
        from which func is 0, when it reaches 0).

    Examples
    --------
    >>> eta, ke = minimise_over(lambda k: (np.log(k) - 2.0) ** 2 + 1.0, np.geomspace(1, 100, 9))
    >>> round(eta, 6), round(ke, 4)
    (1.0, 7.3891)
    """
    from scipy.optimize import minimize_scalar

    vals = func(grid)
    zero = np.nonzero(vals == 0.0)[0]
    if zero.size:
        i = int(zero[0])
        if i == 0:
            return 0.0, float(grid[0])
        # the stiffness from which on the loop is unstable for every η: bisect
        lo_x, hi_x = math.log(grid[i - 1]), math.log(grid[i])
        while hi_x - lo_x > ztol:
            mid = 0.5 * (lo_x + hi_x)
            if float(func(np.array([math.exp(mid)]))[0]) == 0.0:
                hi_x = mid
            else:
                lo_x = mid
        return 0.0, math.exp(hi_x)
    lg = np.log(grid)
    best_v, best_k = float(np.min(vals)), float(grid[int(np.argmin(vals))])
    n = len(grid)

    def f_log(x: float) -> float:
        return float(func(np.array([math.exp(x)]))[0])

    for i in range(n):
        left = vals[i - 1] if i > 0 else math.inf
        right = vals[i + 1] if i < n - 1 else math.inf
        if not (vals[i] <= left and vals[i] <= right):
            continue
        a = lg[max(i - 1, 0)]
        b = lg[min(i + 1, n - 1)]
        if end_probe and i in (0, n - 1) and n > 1:
            inner = lg[i] + (1e-6 if i == 0 else -1e-6)
            if f_log(inner) >= vals[i]:
                continue  # rising inward from the end: the end's exact value stands
        res = minimize_scalar(f_log, bounds=(a, b), method="bounded", options={"xatol": 1e-8})
        if res.fun < best_v:
            best_v, best_k = float(res.fun), float(math.exp(res.x))
    return best_v, best_k


def certified_minimum(
    func, rho, lo: float, hi: float, num: int, **search
) -> tuple[float, float]:
    """min over [lo, hi] of a bound ``func(ke)``, verified a posteriori.

    The scan and Brent of :func:`minimise_over` (``search``: its options), then the
    loop is checked stable,
    ``rho(bound (1 - ACCURACY), ke) < 1``, on a grid four times finer than the scan; a
    stiffness where it is not is a minimum the scan missed, searched in its cell.
    """
    grid = np.geomspace(lo, hi, num)
    eta, ke = minimise_over(func, grid, **search)
    if not 0.0 < eta < math.inf:
        return eta, ke
    fine = np.geomspace(lo, hi, 4 * (num - 1) + 1)
    for _ in range(4):
        r = np.asarray(rho(eta * (1.0 - ACCURACY), fine))
        bad = np.nonzero(r >= 1.0)[0]
        if bad.size == 0:
            return eta, ke
        i = int(bad[np.argmin(func(fine[bad]))])
        cell = fine[max(i - 1, 0) : i + 2]
        eta2, ke2 = minimise_over(func, np.geomspace(cell[0], cell[-1], 5), **search)
        if not eta2 < eta:
            break
        eta, ke = eta2, ke2
    raise RuntimeError(
        f"the bound {eta:.10g} over [{lo:g}, {hi:g}] N/m could not be verified: the spectral "
        "radius reaches 1 below it; please report this loop"
    )


def doubling_limit(stable, k: float, top: float) -> float:
    """The largest x >= k with stable(x): doubling from k to ``top``, then bisection to 1e-12."""
    if not stable(k):
        return 0.0
    while True:
        nxt = min(2.0 * k, top)
        if not stable(nxt):
            lo_k, hi_k = k, nxt
            break
        if nxt >= top:
            return math.inf
        k = nxt
    while hi_k - lo_k > 1e-12 * hi_k:
        mid = 0.5 * (lo_k + hi_k)
        if stable(mid):
            lo_k = mid
        else:
            hi_k = mid
    return lo_k


#: A step response whose force passes this many steps is cut there (diverged).
_DIVERGED = 1e12


def _step_force(st: _loopmap.Structure, eta: float, bt, kt, ticks: int):
    x = np.zeros(st.n)
    # the old equilibrium in the new set-point's deviation variables: y = -1 (the
    # force is 1 + y), every reading -1, Ω = 0
    x[0] = -1.0
    x[2 if st.a is not None else 0] = -1.0
    x[st.n_p : st.n_p + st.d] = -1.0
    if st.inner == "tdc":
        x[st.i_tdc] = -1.0  # the torque that held the old force
    t, y = _run_ticks(st, eta, bt, kt, ticks, x, offset=1.0)
    return t, 1.0 + y


def _run_ticks(st, eta, bt, kt, ticks, x0, wall=None, offset=0.0):
    """y (the state's first entry) at every tick from the update instant at k = 0.

    ``wall``: the wall's motion per tick, e_k, with :meth:`Structure.wall_column`.
    The run stops at the first tick where |offset + y| reaches :data:`_DIVERGED`
    (or is not finite).
    """
    a = st.tick_matrices(bt, kt)
    u = st.u0.copy()
    u += eta * np.outer(st.c, st.r)
    col = None if wall is None else st.wall_column(kt)
    xa = np.zeros(st.na)
    y = np.empty(ticks + 1)
    for k in range(ticks):
        if k % st.N == 0:
            xa = u @ (x0 if k == 0 else xa[: st.n])
        y[k] = xa[0]
        if not abs(offset + y[k]) < _DIVERGED:
            return np.arange(k + 1, dtype=float), y[: k + 1]
        xa = a @ xa
        if col is not None:
            xa += col * wall[k]
    y[ticks] = xa[0]
    return np.arange(ticks + 1, dtype=float), y


def _step_metrics(t: np.ndarray, f: np.ndarray) -> StepResponse:
    over = max(0.0, float(np.max(f)) - 1.0) * 100.0
    outside = np.nonzero(np.abs(f - 1.0) > 0.02)[0]
    if outside.size == 0:
        settle = 0.0
    elif outside[-1] == len(f) - 1:
        settle = math.inf
    else:
        settle = float(t[outside[-1] + 1])
    return StepResponse(t=t, force=f, overshoot=over, settling=settle)
