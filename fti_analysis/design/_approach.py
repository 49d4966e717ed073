"""The one-axis loop with unilateral contact: approach, impact, contact loss, bouncing.

Mechanism behind :meth:`fti_analysis.design.ForceLoop.approach_response`,
:meth:`~fti_analysis.design.ForceLoop.approach_speed_limit` and the bouncing cycles
(:class:`BounceCycle`).  Written by hand: no library simulates a sampled-data loop
whose plant switches between two linear modes inside a controller tick.

The loop (physical units; the same controller, sensor and inner loop as
:class:`~fti_analysis.design.ForceLoop`):

* **Plant.**  ``p`` is the tip's position along the force direction measured from
  the wall (p > 0: pressed in); the contact force is f_e = k_e max(p, 0), the flat
  wall (15) made unilateral.  ``"ideal"``: p'' = V_k over the tick; ``"tdc"``:
  m_r p'' = τ_k - f_e.  The sensor's low-pass s' = (f_e - s)/τ_f acts on the true
  force; the sample at tick k is r_k = s(kT) (f_e(kT) without a filter).
* **Controller at tick k**, as :class:`~fti_analysis.controller.ForceTrackingController`
  steps on the force axis:

  1. the measured force f_k = r_{k-d} (the sensor read 0 before the start);
  2. contact c_k = f_k > ``contact_threshold``;
  3. at an update instant (k % N = 0): ``"literal"``, if c_k, Ω += η e_prev/b, then
     e_prev = f_d - f_k (stored in free space too); ``"immediate"``, if c_k,
     Ω += η (f_d - f_k)/b;
  4. V_k = (f_d - f_k + b(Ω - v_k))/m in contact (41); in free space the impedance
     (13) with K = 0 along the axis, V_k = (f_d + b(v_r - v_k))/m, whose steady
     speed is v_r + f_d/b.  v_r = speed - f_d/b until the first tick with c_k; from
     that tick on v_r = return_speed - f_d/b (by default 0: the reference, put
     beyond the surface, holds there, as :class:`~fti_analysis.controller.ApproachReference`
     does after its move);
  5. ``"tdc"``: τ_k = τ_{k-1} + m̂ (V_k - (v_k - v_{k-1})/T).

* **Start.**  t = 0 is an update instant, in the steady free approach at ``speed``;
  the tip meets the wall at t = phase λ.

Each tick is the controller's affine map followed by the plant's flow over the
tick.  The flow is linear in each mode (free, contact); a switch inside the tick is
located from the mechanical motion itself, which depends on the held input alone
(a quadratic in t, or for time-delay control in contact a sinusoid): its roots in
closed form, Newton-polished.  The state at the switch comes from the mode's
matrix exponential over the part of the tick before it.  The vector field is
continuous across p = 0 (the force vanishes there), so the flow's Jacobian through
a switch is the product of the two pieces' (no saltation term): the Jacobian of
the return map that the bouncing cycles use is exact.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm

__all__ = ["ApproachResponse", "BounceCycle", "OUTCOMES"]

def one_blas_thread(func):
    """Run ``func`` with the BLAS on one thread.

    The hybrid loop multiplies and exponentiates matrices of a dozen rows thousands
    of times; OpenBLAS's threads only cost there (4 to 28 times slower on this
    project's 2-core machine under load).  The numbers are the same.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        global _POOLS
        if _POOLS is None:  # scanning the loaded libraries costs milliseconds: once
            from threadpoolctl import ThreadpoolController

            _POOLS = ThreadpoolController()
        with _POOLS.limit(limits=1, user_api="blas"):
            return func(*args, **kwargs)

    return wrapper


_POOLS = None


#: A block of steady contact is stepped this many adaptation periods at a time.
BLOCK_PERIODS = 256

#: The outcomes of an approach response.
OUTCOMES = ("settles", "bounces", "diverges")

#: A response whose contact force passes this many times f_d is cut there.
DIVERGED = 1e6

#: The band of the settling time, as :class:`~fti_analysis.design.StepResponse`.
SETTLE_BAND = 0.02


@dataclass(frozen=True)
class BounceCycle:
    """A periodic bouncing orbit of the loop: a fixed point of the hybrid return map.

    Found by Newton's method on X ↦ P^q(X) - X, P the loop's map over one
    adaptation period λ (the loop is λ-periodic, so a periodic orbit lasts a whole
    number q of periods), with the map's exact Jacobian.

    Attributes
    ----------
    period : float
        The orbit's period q λ (s).
    periods : int
        q.
    peak_force : float
        The largest contact force along the orbit (N), over continuous time.
    force_amplitude : float
        Half the peak-to-peak contact force (N) along the orbit (the force is 0 off
        the wall, so this is half the peak when the tip leaves it).
    contact_losses : int
        Times the tip leaves the wall per period of the orbit.
    time_off_wall : float
        Time per period the tip is off the wall (s).
    multipliers : numpy.ndarray
        Eigenvalues of the return map's Jacobian at the fixed point, by decreasing
        modulus.
    stable : bool
        Every multiplier strictly inside the unit circle: the bounce attracts.
    equilibrium_stable : bool
        The contact equilibrium (the linear loop of :class:`ForceLoop` at this η
        and k_e) is stable too.
    residual : float
        |P^q(X) - X| at the fixed point, relative to |X|.
    state : numpy.ndarray
        The fixed point (the loop's state at an update instant, internal order).
    """

    period: float
    periods: int
    peak_force: float
    force_amplitude: float
    contact_losses: int
    time_off_wall: float
    multipliers: np.ndarray
    stable: bool
    equilibrium_stable: bool
    residual: float
    state: np.ndarray = field(repr=False)

    @property
    def coexists(self) -> bool:
        """A stable bounce beside a stable contact equilibrium: which one the loop
        ends in depends on how it arrives (the approach speed), not on η alone."""
        return self.stable and self.equilibrium_stable


@dataclass(frozen=True)
class ApproachResponse:
    """The loop from the free approach through the impact, exactly.

    Attributes
    ----------
    t : numpy.ndarray
        Controller ticks kT (s) from the start (an update instant).
    force : numpy.ndarray
        The true contact force f_e at the ticks (N).
    measured : numpy.ndarray
        The force the controller used at the ticks, f_k (N).
    position : numpy.ndarray
        The tip's position p from the wall at the ticks (m; > 0 pressed in).
    contact : numpy.ndarray
        The controller's contact flag at the ticks (bool).
    speed, fd : float
        The approach speed (m/s) and the desired force (N).
    impact_time : float
        When the tip first reaches the wall (s), exactly.
    contact_loss_times : numpy.ndarray
        When the tip leaves the wall after the impact (s), exactly.
    contact_times : numpy.ndarray
        When the tip reaches the wall (s), the impact first.
    time_off_wall : float
        The time after the impact spent with p < 0 (s).
    peak_force : float
        The largest contact force over continuous time (N), not only at the ticks.
    settling_time : float
        From the impact, the first tick after which the tip stays on the wall and
        the force within ±2 % of f_d to the end (s); ``inf`` if none.
    outcome : {"settles", "bounces", "diverges"}
        ``"diverges"``: the force passed 1e6 f_d and the response was cut there;
        ``"bounces"``: the tip was off the wall during the last quarter of the
        response; ``"settles"`` otherwise (see ``settling_time`` for how close).
    diverged_at : float or None
        Where a diverging response was cut (s).
    cycle : BounceCycle or None
        For a response that bounces, the periodic orbit it approaches, if Newton's
        method finds one from the response's tail.  None for a bounce that is not
        an exact periodic orbit of the sampled loop (its period not a whole number
        of adaptation periods: the bounce drifts against the controller's clock and
        only ``bounce_interval`` describes it), or when not searched.
    bounce_interval, bounce_peak : float or None
        For a response that bounces: the mean time between contact losses (s) and
        the largest contact force (N), both over the response's last quarter.
    equilibrium_stable : bool
        The contact equilibrium is stable (the linear loop of :class:`ForceLoop`
        at this η and k_e).
    """

    t: np.ndarray
    force: np.ndarray
    measured: np.ndarray
    position: np.ndarray
    contact: np.ndarray
    speed: float
    fd: float
    impact_time: float
    contact_loss_times: np.ndarray
    contact_times: np.ndarray
    time_off_wall: float
    peak_force: float
    settling_time: float
    outcome: str
    diverged_at: float | None = None
    cycle: BounceCycle | None = None
    bounce_interval: float | None = None
    bounce_peak: float | None = None
    equilibrium_stable: bool = True

    @property
    def coexists(self) -> bool:
        """It bounces to the end although the contact equilibrium is stable.

        The loop then has two attractors, the contact equilibrium and a bounce, and
        the approach decides which one it ends in: the failure the linear bounds
        cannot see."""
        return self.outcome == "bounces" and self.equilibrium_stable

    @property
    def contact_losses(self) -> int:
        """How many times the tip leaves the wall after the impact."""
        return int(self.contact_loss_times.size)


_HYBRID: dict = {}


def hybrid(loop, eta: float, ke: float, fd: float, threshold: float, return_speed: float):
    """The :class:`HybridLoop` of these numbers, built once (its maps are cached in it)."""
    key = (loop.m, loop.b, loop.lam, loop.T, loop.update, loop.sensor.cutoff_hz,
           loop.sensor.delay_samples, loop.inner, loop.robot_mass, loop.model_mass,
           eta, ke, fd, threshold, return_speed)  # fmt: skip
    hl = _HYBRID.get(key)
    if hl is None:
        if len(_HYBRID) > 512:
            _HYBRID.clear()
        hl = _HYBRID[key] = HybridLoop(loop, eta, ke, fd, threshold, return_speed)
    return hl


class HybridLoop:
    """The loop's state layout, its controller maps and its flows (no input checks).

    State (homogeneous, physical units): p, v, [s], w_1..w_d (the delay line, w_1
    the newest sample), [τ_prev, v_prev] (tdc), Ω, [e_prev] (literal), u (the
    input held over the tick: V, or τ for tdc), v_r (the reference speed), 1.
    """

    def __init__(
        self, loop, eta: float, ke: float, fd: float, threshold: float, return_speed: float
    ) -> None:
        self.loop, self.eta, self.ke, self.fd, self.thr = loop, eta, ke, fd, threshold
        #: the reference speed once the controller has seen contact
        self.vr_after = return_speed - fd / loop.b
        self.T, self.N, self.m, self.b = loop.T, loop.N, loop.m, loop.b
        sen = loop.sensor
        self.a = None if sen.cutoff_hz is None else 1.0 / sen.tau
        self.d = sen.delay_samples
        self.tdc = loop.inner == "tdc"
        self.literal = loop.update == "literal"
        self.mr = loop.robot_mass if self.tdc else None
        self.mh = loop.model_mass if self.tdc else None
        i = 2
        self.i_s = None
        if self.a is not None:
            self.i_s, i = i, i + 1
        self.i_w = i  # w_1 .. w_d
        i += self.d
        self.i_tp = self.i_vp = None
        if self.tdc:
            self.i_tp, self.i_vp, i = i, i + 1, i + 2
        self.i_om, i = i, i + 1
        self.i_e = None
        if self.literal:
            self.i_e, i = i, i + 1
        self.i_u, self.i_vr, self.i_1 = i, i + 1, i + 2
        self.n = i + 3
        #: the dynamic states (what a fixed point is solved for)
        self.dyn = np.array([j for j in range(self.i_u)])
        self.i_meas = self.i_w + self.d - 1 if self.d > 0 else None
        self._ctrl: dict = {}
        self._tick: dict = {}
        self._flow_T = {mode: self._flow_small(mode, self.T) for mode in (False, True)}
        self._blk = [0, 1] + ([self.i_s] if self.i_s is not None else []) + [self.i_u]
        self.omega_r = math.sqrt(ke / self.mr) if self.tdc else None

    def key(self) -> tuple:
        """What the loop's maps depend on (for caches)."""
        lp = self.loop
        return (lp.m, lp.b, lp.lam, lp.T, lp.update, lp.sensor.cutoff_hz, self.d, lp.inner,
                lp.robot_mass, lp.model_mass, self.eta, self.ke, self.fd, self.thr,
                self.vr_after)  # fmt: skip

    # --------------------------------------------------------------- building blocks
    def reading_row(self, contact: bool) -> np.ndarray:
        r = np.zeros(self.n)
        if self.i_s is not None:
            r[self.i_s] = 1.0
        elif contact:
            r[0] = self.ke
        return r

    def controller(self, contact: bool, flag: bool, update: bool) -> np.ndarray:
        """The controller's affine map at a tick: plant mode at the tick, flag, update."""
        key = (contact, flag, update)
        c = self._ctrl.get(key)
        if c is not None:
            return c
        n, e = self.n, np.eye(self.n)
        rows = e.copy()
        r = self.reading_row(contact)
        f = e[self.i_meas] if self.d > 0 else r
        fd1 = self.fd * e[self.i_1]
        om = e[self.i_om]
        if update and flag:
            if self.literal:
                om = om + (self.eta / self.b) * e[self.i_e]
            else:
                om = om + (self.eta / self.b) * (fd1 - f)
        rows[self.i_om] = om
        if update and self.literal:
            rows[self.i_e] = fd1 - f
        if flag:
            V = (fd1 - f + self.b * (om - e[1])) / self.m
        else:
            V = (fd1 + self.b * (e[self.i_vr] - e[1])) / self.m
        if self.tdc:
            tau = e[self.i_tp] + self.mh * (V - (e[1] - e[self.i_vp]) / self.T)
            rows[self.i_u] = tau
            rows[self.i_tp] = tau
            rows[self.i_vp] = e[1]
        else:
            rows[self.i_u] = V
        if self.d > 0:
            rows[self.i_w] = r
            for j in range(1, self.d):
                rows[self.i_w + j] = e[self.i_w + j - 1]
        c = rows.reshape(n, n)
        self._ctrl[key] = c
        return c

    def _flow_small(self, contact: bool, h: float) -> np.ndarray:
        """exp(F h) on (p, v, [s], u).

        The ideal inner loop's in closed form (the motion a quadratic, the filter's
        response to it through the φ-functions, :func:`_phis`); time-delay
        control's (an oscillator in contact) by ``scipy.linalg.expm``."""
        if not self.tdc:
            k = 4 if self.i_s is not None else 3
            out = np.eye(k)
            out[0, 1] = h
            out[0, k - 1] = 0.5 * h * h
            out[1, k - 1] = h
            if self.i_s is not None:
                x = self.a * h
                e, p1, p2, p3 = _phis(x)
                out[2, 2] = e
                if contact:
                    ke = self.ke
                    out[2, 0] = ke * x * p1
                    out[2, 1] = ke * x * h * p2
                    out[2, 3] = ke * x * h * h * p3
            return out
        k = 4 if self.i_s is not None else 3
        F = np.zeros((k, k))
        F[0, 1] = 1.0
        iu = k - 1
        if self.tdc:
            F[1, iu] = 1.0 / self.mr
            if contact:
                F[1, 0] = -self.ke / self.mr
        else:
            F[1, iu] = 1.0
        if self.i_s is not None:
            F[2, 2] = -self.a
            if contact:
                F[2, 0] = self.a * self.ke
        return expm(F * h)

    def flow(self, contact: bool, h: float) -> np.ndarray:
        """The full-state flow matrix over h in one mode."""
        if h == self.T:
            small = self._flow_T[contact]
        elif h == 0.0:
            return np.eye(self.n)
        else:
            small = self._flow_small(contact, h)
        out = np.eye(self.n)
        idx = self._blk
        out[np.ix_(idx, idx)] = small
        return out

    def tick_matrix(self, contact: bool, flag: bool, update: bool) -> np.ndarray:
        key = (contact, flag, update)
        g = self._tick.get(key)
        if g is None:
            g = self.flow(contact, self.T) @ self.controller(contact, flag, update)
            self._tick[key] = g
        return g

    # --------------------------------------------------------------- the motion
    def accel_const(self, u: float) -> float:
        """p'' in free space (and for the ideal inner loop, in contact too)."""
        return u / self.mr if self.tdc else u

    def entering_contact(self, p: float, v: float, u: float) -> bool:
        """The mode at p = 0: which side the motion goes to."""
        if v != 0.0:
            return v > 0.0
        return u > 0.0  # at rest on the wall: the held input's sign (p'' = u or u/m_r)

    def crossing(self, contact: bool, p0: float, v0: float, u: float, h: float) -> float | None:
        """The first t in (0, h] at which p returns to 0 in this mode, or None."""
        if contact and self.tdc:
            return _sin_root(p0, v0, u / self.ke, self.omega_r, h)
        return _quad_root(p0, v0, self.accel_const(u), h)

    def piece_max(self, contact: bool, p0: float, v0: float, u: float, h: float) -> float:
        """max of p over a piece of length h that stays in the mode."""
        if contact and self.tdc:
            w = self.omega_r
            pe = u / self.ke
            R = math.hypot(p0 - pe, v0 / w)
            phi = math.atan2(v0 / w, p0 - pe)
            if phi < 0.0:
                phi += 2.0 * math.pi
            end = pe + (p0 - pe) * math.cos(w * h) + v0 / w * math.sin(w * h)
            top = pe + R if (phi <= w * h or w * h >= 2.0 * math.pi) else -math.inf
            return max(p0, end, top)
        A = self.accel_const(u)
        end = p0 + v0 * h + 0.5 * A * h * h
        top = -math.inf
        if A < 0.0 and 0.0 < -v0 / A < h:
            top = p0 - v0 * v0 / (2.0 * A)
        return max(p0, end, top)

    def piece_min(self, contact: bool, p0: float, v0: float, u: float, h: float) -> float:
        """min of p over a piece of length h that stays in the mode."""
        if contact and self.tdc:
            w = self.omega_r
            pe = u / self.ke
            R = math.hypot(p0 - pe, v0 / w)
            phi = math.atan2(v0 / w, p0 - pe)  # max at w t = phi, min at phi + pi
            lo_phase = phi + math.pi
            if lo_phase >= 2.0 * math.pi:
                lo_phase -= 2.0 * math.pi
            end = pe + (p0 - pe) * math.cos(w * h) + v0 / w * math.sin(w * h)
            bot = pe - R if (lo_phase <= w * h or w * h >= 2.0 * math.pi) else math.inf
            return min(p0, end, bot)
        A = self.accel_const(u)
        end = p0 + v0 * h + 0.5 * A * h * h
        bot = math.inf
        if A > 0.0 and 0.0 < -v0 / A < h:
            bot = p0 - v0 * v0 / (2.0 * A)
        return min(p0, end, bot)

    def block_maps(self):
        """(W, U, P^1..P^K): in contact with the flag on, from a period's start.

        W[i] maps the state at the period's start to that at the start of its tick
        i, U[i] gives tick i's held input from it, and the stack holds the period
        map's powers (homogeneous coordinates: the affine part included)."""
        if getattr(self, "_blocks", None) is None:
            N, n = self.N, self.n
            W = np.empty((N, n, n))
            U = np.empty((N, n))
            S = np.eye(n)
            for i in range(N):
                W[i] = S
                U[i] = self.controller(True, True, i == 0)[self.i_u] @ S
                S = self.tick_matrix(True, True, i == 0) @ S
            pows = S[None]  # P^1 .. P^L, doubled: P^(L+1) .. P^(2L) = P^L P^(1..L)
            while pows.shape[0] < BLOCK_PERIODS:
                pows = np.concatenate([pows, pows[-1] @ pows])
            self._blocks = (W, U, pows[:BLOCK_PERIODS])
        return self._blocks

    def pieces_extrema(self, p, v, u, h):
        """(min, max) of p over whole ticks in contact, vectorised (:meth:`piece_min`)."""
        if self.tdc:
            w = self.omega_r
            pe = u / self.ke
            a0, b0 = p - pe, v / w
            R = np.hypot(a0, b0)
            phi = np.mod(np.arctan2(b0, a0), 2.0 * np.pi)
            wh = w * h
            end = pe + a0 * math.cos(wh) + b0 * math.sin(wh)
            full = wh >= 2.0 * math.pi
            top = np.where(full | (phi <= wh), pe + R, -np.inf)
            bot = np.where(full | (np.mod(phi + np.pi, 2.0 * np.pi) <= wh), pe - R, np.inf)
            return np.minimum(np.minimum(p, end), bot), np.maximum(np.maximum(p, end), top)
        A = u
        end = p + v * h + 0.5 * A * h * h
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = -v / A
            vert = p - v * v / (2.0 * A)
        inside = (tv > 0.0) & (tv < h)
        bot = np.where(inside & (A > 0.0), vert, np.inf)
        top = np.where(inside & (A < 0.0), vert, -np.inf)
        return np.minimum(np.minimum(p, end), bot), np.maximum(np.maximum(p, end), top)

    def measured_rows(self, Z: np.ndarray) -> np.ndarray:
        """:meth:`measured` of states in contact, along the last axis."""
        if self.d > 0:
            return Z[..., self.i_meas]
        if self.i_s is not None:
            return Z[..., self.i_s]
        return self.ke * Z[..., 0]

    def measured(self, x: np.ndarray) -> float:
        if self.d > 0:
            return float(x[self.i_meas])
        if self.i_s is not None:
            return float(x[self.i_s])
        return self.ke * float(x[0]) if x[0] > 0.0 else 0.0

    # --------------------------------------------------------------- the start
    def start_state(self, speed: float, phase: float, lam: float) -> np.ndarray:
        x = np.zeros(self.n)
        x[0] = -speed * phase * lam
        x[1] = speed
        if self.tdc:
            x[self.i_vp] = speed
        x[self.i_vr] = speed - self.fd / self.b
        x[self.i_1] = 1.0
        return x


def _phis(x: float) -> tuple[float, float, float, float]:
    """(e^-x, φ1(-x), φ2(-x), φ3(-x)), φ_k(z) = Σ_j z^j/(j+k)!, accurate for x >= 0.

    ∫_0^h e^{-a(h-σ)} σ^k dσ = h^(k+1) k! φ_{k+1}(-a h): the filter's response to a
    polynomial force.  The series below x = 1 (the recurrence cancels there), the
    recurrence φ_{k+1} = (φ_k - 1/k!)/z above."""
    e = math.exp(-x)
    if x < 1.0:
        z = -x
        p1 = p2 = p3 = 0.0
        term = 1.0  # z^j / j!
        for j in range(24):
            p1 += term / (j + 1)
            p2 += term / ((j + 1) * (j + 2))
            p3 += term / ((j + 1) * (j + 2) * (j + 3))
            term *= z / (j + 1)
        return e, p1, p2, p3
    z = -x
    p1 = -math.expm1(z) / x
    p2 = (p1 - 1.0) / z
    p3 = (p2 - 0.5) / z
    return e, p1, p2, p3


def _quad_root(p0: float, v0: float, A: float, h: float) -> float | None:
    """First t in (0, h] with p0 + v0 t + A t²/2 = 0 (p0 != 0, or p0 == 0 and leaving)."""
    if p0 == 0.0:
        # t = 0 is the switch just made; the other root
        if A == 0.0 or v0 == 0.0:
            return None
        t = -2.0 * v0 / A
        return t if 0.0 < t <= h else None
    half = 0.5 * A
    if half == 0.0:
        if v0 == 0.0:
            return None
        t = -p0 / v0
        return t if 0.0 < t <= h else None
    disc = v0 * v0 - 4.0 * half * p0
    if disc < 0.0:
        return None
    sq = math.sqrt(disc)
    q = -0.5 * (v0 + math.copysign(sq, v0))
    roots = []
    if q != 0.0:
        roots.append(q / half)
        roots.append(p0 / q)
    else:
        roots.append(0.0)
    best = None
    for t in roots:
        if 0.0 < t <= h and (best is None or t < best):
            best = t
    return best


def _sin_root(p0: float, v0: float, pe: float, w: float, h: float) -> float | None:
    """First t in (0, h] with pe + (p0 - pe) cos wt + (v0/w) sin wt = 0."""
    A, B = p0 - pe, v0 / w
    if p0 == 0.0:
        # pe (1 - cos θ) + B sin θ = 0 apart from θ = 0: tan(θ/2) = -B/pe
        th = 2.0 * math.atan2(-B, pe)
        if th <= 0.0:
            th += 2.0 * math.pi
        t = th / w
        return t if 0.0 < t <= h else None
    R = math.hypot(A, B)
    if R == 0.0 or abs(pe) > R:
        return None
    phi = math.atan2(B, A)
    base = math.acos(max(-1.0, min(1.0, -pe / R)))
    cands = []
    for s in (phi + base, phi - base):
        th = math.fmod(s, 2.0 * math.pi)
        if th <= 0.0:
            th += 2.0 * math.pi
        cands.append(th)
    wh = w * h
    best = None
    for th in cands:
        if th <= wh and (best is None or th < best):
            best = th
    if best is None:
        return None
    # Newton polish on the exact expression (acos is ill conditioned near a graze)
    for _ in range(3):
        f = pe + A * math.cos(best) + B * math.sin(best)
        df = -A * math.sin(best) + B * math.cos(best)
        if df == 0.0:
            break
        step = f / df
        best -= step
        if abs(step) <= 1e-16 * max(1.0, abs(best)):
            break
    t = best / w
    return t if 0.0 < t <= h else None


@dataclass
class _Run:
    """What one run of the hybrid loop produced (internal)."""

    force: np.ndarray
    measured: np.ndarray
    position: np.ndarray
    contact: np.ndarray
    states: np.ndarray
    on: list
    off: list
    peak: float
    ticks: int
    diverged_at: float | None
    min_after: float  # min of p after the impact (until the stop)
    stop: str


def _block(hl: HybridLoop, x: np.ndarray, periods: int, thr: float, lim: float):
    """Step whole periods of steady contact at once, exactly; None if not one.

    From an update instant in contact with the flag on, the loop is linear until a
    tick's reading drops to the threshold or its tip's motion reaches the wall (or
    the force the divergence limit): the period map's powers give the state at
    every tick of the next periods, each tick's motion is checked over the whole
    tick (its extrema in closed form), and the periods before the first that
    fails are taken.  Returns (m, the tick states (m, N, n), the largest and the
    smallest p over them, the state after them)."""
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging loop: not taken
        return _block_steps(hl, x, periods, thr, lim)


def _block_steps(hl: HybridLoop, x: np.ndarray, periods: int, thr: float, lim: float):
    W, U, pows = hl.block_maps()
    K = min(periods, BLOCK_PERIODS)
    Y = pows[:K] @ x  # the starts of periods 1..K
    starts = np.empty((K, hl.n))
    starts[0] = x
    starts[1:] = Y[:-1]
    Z = np.einsum("ink,jk->jin", W, starts)
    u = np.einsum("ik,jk->ji", U, starts)
    p = Z[..., 0]
    lo, hi = hl.pieces_extrema(p, Z[..., 1], u, hl.T)
    ok = (hl.measured_rows(Z) > thr) & (lo > 0.0) & (hl.ke * hi < lim)
    bad = np.nonzero(~ok.all(axis=1))[0]
    m = int(bad[0]) if bad.size else K
    if m == 0:
        return None
    return m, Z[:m], float(np.max(hi[:m])), float(np.min(lo[:m])), Y[m - 1].copy()


def run(
    hl: HybridLoop,
    x0: np.ndarray,
    ticks: int,
    *,
    k0: int = 0,
    seen: bool = False,
    record: bool = True,
    stop_at_loss: bool = False,
    first_loss: bool = False,
    jacobian: bool = False,
    certify=None,
):
    """Run the hybrid loop for ``ticks`` ticks from state ``x0`` at tick ``k0``.

    ``stop_at_loss``: stop when the tip, after leaving the wall, would come back
    (``min_after`` is then the lowest p off the wall, < 0); ``first_loss``: stop
    when it leaves.  ``certify``: a callable
    x -> None or the lowest p/p_eq of the future, tried at update instants in
    contact after the rebound; a value stops the run (the rest provably keeps
    contact).  ``jacobian``: also return d x_end / d x0.
    """
    T, N, ke, fd = hl.T, hl.N, hl.ke, hl.fd
    thr = hl.thr
    x = np.array(x0, dtype=float)
    n_rec = ticks + 1 if record else 0
    force = np.empty(n_rec)
    meas = np.empty(n_rec)
    pos = np.empty(n_rec)
    flag = np.empty(n_rec, dtype=bool)
    states = np.empty((ticks + 1, hl.n)) if record else None
    on: list = []
    off: list = []
    peak = 0.0
    lim = DIVERGED * max(fd, 1.0)
    diverged = None
    min_after = math.inf
    off_min = None  # lowest p while off the wall (stop_at_loss)
    jac = np.eye(hl.n) if jacobian else None
    i_u = hl.i_u
    impact_seen = seen
    stop = "end"
    # a start on the wall itself
    if x[0] == 0.0 and not seen and hl.entering_contact(0.0, x[1], 0.0):
        on.append(k0 * T)
        impact_seen = True
    rebound = False  # after the impact, once the tip has stopped going in
    next_cert = 0
    cert_every = N * max(1, int(round(0.01 / (N * T))))  # every 10 ms or so
    k_done = ticks
    use_blocks = jac is None
    # the eight (mode, flag, update) combinations' u rows and tick maps, by code
    U8 = [None] * 8
    G8 = [None] * 8
    for code in range(8):
        key = (bool(code & 4), bool(code & 2), bool(code & 1))
        U8[code] = hl.controller(*key)[i_u].copy()
        G8[code] = hl.tick_matrix(*key)
    i_meas = hl.i_meas if hl.d > 0 else (hl.i_s if hl.i_s is not None else -1)
    quad = not hl.tdc  # the tip's motion is a quadratic in t in both modes
    half_t2 = 0.5 * T * T
    j = -1
    while True:
        j += 1
        if j > ticks:
            break
        k = k0 + j
        p = float(x[0])
        if i_meas >= 0:
            f = float(x[i_meas])
        else:
            f = ke * p if p > 0.0 else 0.0
        c = f > thr
        if record:
            force[j] = ke * p if p > 0.0 else 0.0
            meas[j] = f
            pos[j] = p
            flag[j] = c
            states[j] = x
        fe = ke * p if p > 0.0 else 0.0
        if not (fe < lim) or not math.isfinite(f):
            diverged = k * T
            k_done = j
            stop = "diverged"
            break
        if j == ticks:
            break
        if impact_seen and not rebound and x[1] <= 0.0:
            rebound = True
        upd = k % N == 0
        if (
            upd
            and certify is not None
            and rebound
            and c
            and p > 0.0
            and k >= next_cert
        ):
            low = certify(x)
            if low is not None:
                min_after = min(min_after, low * fd / ke)
                k_done = j
                stop = "certified"
                break
            next_cert = k + cert_every
        if c and not seen:
            seen = True
            x[hl.i_vr] = hl.vr_after
        if use_blocks and upd and rebound and c and p > 0.0 and ticks - j >= 2 * N:
            got = _block(hl, x, (ticks - j) // N, thr, lim)
            if got is not None:
                m, Z, ptop, pbot, xn = got
                if record:
                    sl = slice(j, j + m * N)
                    zp = Z[..., 0].reshape(-1)
                    pos[sl] = zp
                    force[sl] = ke * zp
                    meas[sl] = hl.measured_rows(Z).reshape(-1)
                    flag[sl] = True
                    states[sl] = Z.reshape(-1, hl.n)
                if ptop * ke > peak:
                    peak = ptop * ke
                if pbot < min_after:
                    min_after = pbot
                x = xn
                j += m * N - 1
                continue
        contact0 = p > 0.0
        code = (4 if contact0 else 0) + (2 if c else 0) + (1 if upd else 0)
        u = float(U8[code] @ x)
        v = float(x[1])
        if quad and p != 0.0:
            # the ideal inner loop's tick without a switch, inline: p(t) a quadratic
            pe = p + v * T + u * half_t2
            inside = u != 0.0 and 0.0 < -v / u < T
            vert = p - v * v / (2.0 * u) if inside else p
            if contact0:
                clear = pe > 0.0 and not (u > 0.0 and inside and vert <= 0.0)
            else:
                clear = pe < 0.0 and not (u < 0.0 and inside and vert >= 0.0)
            if clear:
                if contact0:
                    top = max(p, pe, vert)
                    if top * ke > peak:
                        peak = top * ke
                    if rebound:
                        bot = min(p, pe, vert)
                        if bot < min_after:
                            min_after = bot
                elif off_min is not None:
                    bot = min(p, pe, vert)
                    if bot < off_min:
                        off_min = bot
                G = G8[code]
                x = G @ x
                if jac is not None:
                    jac = G @ jac
                continue
        C = hl.controller(contact0, c, upd)
        if p == 0.0:
            mode = hl.entering_contact(0.0, v, u)
        else:
            mode = contact0
        tc = hl.crossing(mode, p, v, u, T)
        if tc is None and mode == contact0:
            if mode:
                pk = hl.piece_max(True, p, v, u, T)
                if pk > peak / ke:
                    peak = ke * pk
                if rebound:
                    lo = hl.piece_min(True, p, v, u, T)
                    if lo < min_after:
                        min_after = lo
            elif off_min is not None:
                lo = hl.piece_min(False, p, v, u, T)
                if lo < off_min:
                    off_min = lo
            G = hl.tick_matrix(contact0, c, upd)
            x = G @ x
            if jac is not None:
                jac = G @ jac
            continue
        # the slow path: the tick holds a switch (or starts on the wall)
        xc = C @ x
        if jac is not None:
            jac = C @ jac
        t_in = 0.0
        for _ in range(16):
            h = T - t_in
            pp, vv = float(xc[0]), float(xc[1])
            tc = hl.crossing(mode, pp, vv, u, h)
            seg = h if tc is None else tc
            if mode:
                pk = hl.piece_max(True, pp, vv, u, seg)
                if pk * ke > peak:
                    peak = pk * ke
                if rebound:
                    min_after = min(min_after, hl.piece_min(True, pp, vv, u, seg))
            elif off_min is not None:
                off_min = min(off_min, hl.piece_min(False, pp, vv, u, seg))
            Fm = hl.flow(mode, seg)
            xc = Fm @ xc
            if jac is not None:
                jac = Fm @ jac
            if tc is None:
                break
            t_in += tc
            xc[0] = 0.0
            vv = float(xc[1])
            if vv == 0.0:  # a graze: stays in its mode
                continue
            mode = vv > 0.0
            when = k * T + t_in
            if mode:
                on.append(when)
                impact_seen = True
                if off_min is not None and stop_at_loss:
                    min_after = off_min
                    stop = "loss"
                    break
            elif impact_seen:
                off.append(when)
                rebound = True
                min_after = min(min_after, 0.0)
                off_min = 0.0
                if first_loss:
                    stop = "loss"
                    break
        x = xc
        if stop == "loss":
            k_done = j + 1
            break
    if stop_at_loss and off_min is not None and stop != "loss":
        # off the wall at the end without coming back: its lowest p so far
        min_after = min(min_after, off_min)
    n_out = k_done + 1 if record else 0
    out = _Run(
        force[:n_out] if record else force,
        meas[:n_out] if record else meas,
        pos[:n_out] if record else pos,
        flag[:n_out] if record else flag,
        states[:n_out] if record else None,
        on,
        off,
        peak,
        k_done,
        diverged,
        min_after,
        stop,
    )
    if jacobian:
        return out, x, jac
    return out


def contact_period_map(hl: HybridLoop) -> tuple[np.ndarray, np.ndarray]:
    """(M, x_eq): the period map in contact with the flag on, and its fixed point.

    M acts on the dynamic states; x_eq is the full homogeneous equilibrium state.
    """
    n = hl.n
    P = hl.block_maps()[2][0]  # the period map, the first of the block's powers
    dyn = hl.dyn
    M = P[np.ix_(dyn, dyn)]
    off = P[dyn, hl.i_1]
    xeq = np.zeros(n)
    try:
        xeq[dyn] = np.linalg.solve(np.eye(dyn.size) - M, off)
    except np.linalg.LinAlgError:
        xeq[dyn] = np.linalg.lstsq(np.eye(dyn.size) - M, off, rcond=None)[0]
    xeq[hl.i_1] = 1.0
    xeq[hl.i_vr] = hl.vr_after
    return M, xeq


#: The certificate follows the contact loop's linear future until its period map's
#: powers have shrunk below this (scaled Frobenius norm, at least 20 periods), then
#: bounds the rest.
CERT_DECAY = 0.5
#: ... over at most this many adaptation periods (else no certificate).
CERT_PERIODS = 1 << 16
#: ... and its table of future values at most this many numbers (else no certificate:
#: the runs then end at the horizon).
CERT_SIZE = 8_000_000


#: Certificates already built, by loop and operating point (a speed search and the
#: refinement over stiffness ask for the same ones again).
_CERTS: dict = {}


def make_certificate(hl: HybridLoop):
    """A test x -> bool: from x (an update instant, in contact) the loop keeps contact.

    In contact with the controller's flag on, the loop is linear: the deviation
    from the contact equilibrium obeys δ_{j+1} = M δ_j per adaptation period, so its
    whole future is δ_j = M^j δ_0.  The test evaluates that future exactly for the
    first J periods, J the first power (at least 20) with |M^J| <= 1/2: the tip's position at
    every tick and at three points inside each tick, and the measured force at
    every tick, must stay on the wall and above the contact threshold.  Beyond J it
    bounds the rest: every later value is a value of the first J periods applied to
    M^J δ_0, M^{2J} δ_0, ..., so |future deviation| <= Γ |M^J δ_0| / (1 - |M^J|),
    Γ the largest gain of the first J periods; that must stay within half the
    margin.  The positions inside a tick are sampled, not bounded (the one blind
    spot; a graze between samples in the linear tail).  Returns None where the
    contact loop is not stable, or its equilibrium is not on the wall above the
    threshold.
    """
    key = hl.key()
    if key in _CERTS:
        return _CERTS[key]
    if len(_CERTS) > 256:
        _CERTS.clear()
    _CERTS[key] = None
    M, xeq = contact_period_map(hl)
    rho = float(np.max(np.abs(np.linalg.eigvals(M)))) if M.size else 0.0
    p_eq = float(xeq[0])
    f_margin = hl.fd - hl.thr
    if not rho < 1.0 or not p_eq > 0.0 or not f_margin > 0.0:
        return None
    dyn = hl.dyn
    sd = _scale(hl)[dyn]
    Ms = M * sd[None, :] / sd[:, None]  # D⁻¹ M D: the map of δ/sd
    # powers M^0 .. M^(J-1) by doubling the stack, J the first (>= 20) with
    # |M^J|_F <= CERT_DECAY (the Frobenius norm bounds the 2-norm)
    stack = np.eye(dyn.size)[None]  # M^0 .. M^(L-1)
    while True:
        nxt = stack @ Ms  # M^1 .. M^L
        if not np.all(np.isfinite(nxt)):
            return None
        norms = np.sqrt(np.sum(nxt * nxt, axis=(1, 2)))
        idx = np.nonzero((norms <= CERT_DECAY) & (np.arange(1, stack.shape[0] + 1) >= 20))[0]
        if idx.size:
            J = int(idx[0]) + 1  # |M^J| small: follow M^0 .. M^(J-1)
            pows, tail = stack[:J], nxt[J - 1]
            break
        if stack.shape[0] >= CERT_PERIODS or 2 * stack.size * 5 * hl.N > CERT_SIZE:
            return None
        stack = np.concatenate([stack, stack @ nxt[-1]])  # M^L .. M^(2L-1)
    # the functionals over one period, on the period-start state (full coordinates)
    rows = []
    S = np.eye(hl.n)
    for j in range(hl.N):
        C = hl.controller(True, True, j == 0)
        Sc = C @ S
        rows.append(S[0] / p_eq)
        if hl.d > 0:
            rows.append(S[hl.i_meas] / f_margin)
        elif hl.i_s is not None:
            rows.append(S[hl.i_s] / f_margin)
        else:
            rows.append(hl.ke * S[0] / f_margin)
        for fr in (0.25, 0.5, 0.75):
            rows.append((hl.flow(True, fr * hl.T) @ Sc)[0] / p_eq)
        S = hl.flow(True, hl.T) @ Sc
    R = np.array(rows)[:, dyn] * sd[None, :]
    Q = np.einsum("rk,jkl->jrl", R, pows)  # (J, rows, n)
    gamma = float(np.max(np.linalg.norm(Q, axis=2)))
    tail_n = float(np.linalg.norm(tail, 2))
    Qf = Q.reshape(-1, dyn.size)
    is_p = np.tile(np.array([True, False, True, True, True]), hl.N * len(pows))

    def certified(x: np.ndarray) -> float | None:
        """None, or the lowest p/p_eq of the certified future."""
        dlt = (x[dyn] - xeq[dyn]) / sd
        fut = Qf @ dlt
        if float(np.min(fut)) <= -1.0:
            return None
        rest = gamma * float(np.linalg.norm(tail @ dlt)) / (1.0 - tail_n)
        if not rest < 0.5:
            return None
        return 1.0 + min(float(np.min(fut[is_p])), -rest)

    _CERTS[key] = certified
    return certified


def settle_metrics(t, force, position, on, off, impact, fd, t_end):
    """(settling_time, time_off_wall, outcome-sans-divergence)."""
    ok = (position > 0.0) & (np.abs(force - fd) <= SETTLE_BAND * fd)
    last_loss = off[-1] if off else -math.inf
    bad = np.nonzero(~ok | (t <= last_loss))[0]
    if bad.size == 0:
        settle = max(0.0, float(t[0]) - impact)
    elif bad[-1] == len(t) - 1:
        settle = math.inf
    else:
        settle = float(t[bad[-1] + 1]) - impact
    # off-wall intervals after the impact
    off_time = 0.0
    intervals = []
    ons = [w for w in on if w > impact]
    for t_off in off:
        t_on = next((w for w in ons if w > t_off), t_end)
        intervals.append((t_off, min(t_on, t_end)))
        off_time += min(t_on, t_end) - t_off
    quarter = t_end - 0.25 * (t_end - float(t[0]))
    bounces = any(b_ > quarter for _, b_ in intervals)
    return settle, off_time, ("bounces" if bounces else "settles")


# ---------------------------------------------------------------------- public work
#: The most ticks one approach response (or one search run) simulates.
MAX_TICKS = 2_000_000


def default_horizon(loop, eta: float, ke: float) -> float:
    """Seconds after the impact a response runs by default.

    Long enough for the contact loop's slowest pole to decay by 1e-4 (at least 20
    adaptation periods) and at least 1 s, so that a bounce shows; 2 s where the
    contact loop is unstable.
    """
    rho = float(loop.spectral_radius(eta, ke))
    if not rho < 1.0:
        return 2.0
    periods = 200.0 if rho <= 0.0 else math.log(1e-4) / math.log(min(rho, 1.0 - 1e-12))
    return max(max(periods, 20.0) * loop.lam, 1.0)


@one_blas_thread
def response(loop, eta, ke, speed, fd, duration, threshold, phase, return_speed, cycle):
    hl = hybrid(loop, eta, ke, fd, threshold, return_speed)
    impact = phase * loop.lam
    if duration is None:
        duration = impact + default_horizon(loop, eta, ke)
    ticks = int(math.ceil(duration / loop.T - 1e-9))
    if ticks > MAX_TICKS:
        raise ValueError(
            f"duration {duration!r} s is more than {MAX_TICKS} ticks of T={loop.T:g} s"
        )
    x0 = hl.start_state(speed, phase, loop.lam)
    res = run(hl, x0, ticks)
    t = np.arange(res.ticks + 1, dtype=float) * loop.T
    t_end = float(t[-1])
    on = res.on
    t_imp = on[0] if on else math.nan
    if not on:
        raise ValueError(
            f"duration {duration!r} s ends before the impact at t = {impact:.6g} s"
        )
    settle, off_time, outcome = settle_metrics(
        t, res.force, res.position, on, res.off, t_imp, fd, t_end
    )
    if res.diverged_at is not None:
        outcome, settle = "diverges", math.inf
    cyc = None
    interval = peak_q = None
    eq_stable = bool(float(loop.spectral_radius(eta, ke)) < 1.0)
    if outcome == "bounces":
        quarter = t_end - 0.25 * t_end
        late = np.array([w for w in res.off if w >= quarter])
        if late.size >= 2:
            interval = float(np.mean(np.diff(late)))
        peak_q = float(np.max(res.force[t >= quarter]))
        if cycle:
            cyc = find_cycle(hl, res, loop, eq_stable)
    return ApproachResponse(
        t=t,
        force=res.force,
        measured=res.measured,
        position=res.position,
        contact=res.contact,
        speed=speed,
        fd=fd,
        impact_time=float(t_imp),
        contact_loss_times=np.array(res.off, dtype=float),
        contact_times=np.array(on, dtype=float),
        time_off_wall=off_time,
        peak_force=res.peak,
        settling_time=settle,
        outcome=outcome,
        diverged_at=res.diverged_at,
        cycle=cyc,
        bounce_interval=interval,
        bounce_peak=peak_q,
        equilibrium_stable=eq_stable,
    )


def _scale(hl: HybridLoop) -> np.ndarray:
    """Typical magnitudes of the states (lengths f_d/k_e, forces f_d, speeds per tick)."""
    p0 = hl.fd / hl.ke
    s = np.ones(hl.n)
    s[0] = p0
    s[1] = p0 / hl.T
    for i in [hl.i_s, hl.i_tp, hl.i_e] + list(range(hl.i_w, hl.i_w + hl.d)):
        if i is not None:
            s[i] = hl.fd
    if hl.tdc:
        s[hl.i_vp] = p0 / hl.T
    s[hl.i_om] = p0 / hl.T
    return s


#: Newton on the return map stops at this residual |P^q(X) - X| (scaled) ...
CYCLE_TOL = 1e-11
#: ... or gives up after this many iterations (or when the residual stops falling).
CYCLE_ITER = 15
#: The most candidate periods tried.
CYCLE_CANDIDATES = 4


def find_cycle(hl: HybridLoop, res: _Run, loop, eq_stable: bool) -> BounceCycle | None:
    """The periodic orbit a bouncing response approaches: Newton on the return map."""
    N = hl.N
    states = res.states[::N]
    if len(states) < 8:
        return None
    sc = _scale(hl)
    dyn = hl.dyn
    last = states[-1]
    qmax = (len(states) - 1) // 2
    dist = np.array(
        [np.linalg.norm((states[-1 - q][dyn] - last[dyn]) / sc[dyn]) for q in range(1, qmax + 1)]
    )
    # candidate periods: local minima of the tail's distance to itself q periods back
    # that hold a contact loss, nearest first
    lt = np.array(res.off)
    t_last = (len(states) - 1) * N * hl.T
    cands = []
    for i in range(dist.size):
        left = dist[i - 1] if i > 0 else math.inf
        right = dist[i + 1] if i + 1 < dist.size else math.inf
        q = i + 1
        if dist[i] <= left and dist[i] <= right and np.any(lt >= t_last - q * N * hl.T):
            cands.append((float(dist[i]), q))
    cands.sort()
    order = [q for _, q in cands[:CYCLE_CANDIDATES]]
    for q in order:
        got = _newton(hl, last.copy(), q, sc)
        if got is None:
            continue
        x, jac, resid = got
        orbit = run(hl, x, q * N, seen=True)
        if not orbit.off:
            continue  # an orbit on the wall: not a bounce
        mult = np.linalg.eigvals(jac)
        mult = mult[np.argsort(-np.abs(mult), kind="stable")]
        t_end = q * N * hl.T
        off_time = 0.0
        for t_off in orbit.off:
            t_on = next((w for w in orbit.on if w > t_off), None)
            if t_on is None:  # it comes back at the start of the next period
                t_on = t_end + (orbit.on[0] if orbit.on else 0.0)
            off_time += t_on - t_off
        return BounceCycle(
            period=t_end,
            periods=q,
            peak_force=orbit.peak,
            force_amplitude=0.5 * (orbit.peak - 0.0),
            contact_losses=len(orbit.off),
            time_off_wall=off_time,
            multipliers=mult,
            stable=bool(np.max(np.abs(mult)) < 1.0),
            equilibrium_stable=eq_stable,
            residual=resid,
            state=x,
        )
    return None


def _newton(hl: HybridLoop, x: np.ndarray, q: int, sc: np.ndarray):
    dyn = hl.dyn
    eye = np.eye(dyn.size)
    best = None
    stalls = 0
    for _ in range(CYCLE_ITER):
        _, xe, jac = run(hl, x, q * hl.N, seen=True, record=False, jacobian=True)
        if not np.all(np.isfinite(xe)):
            return None
        F = xe[dyn] - x[dyn]
        J = jac[np.ix_(dyn, dyn)]
        r = float(np.linalg.norm(F / sc[dyn]))
        if r <= CYCLE_TOL:
            return x, J, r
        if best is not None and r > 0.5 * best and r > 1e-6:
            stalls += 1
            if stalls >= 3:
                return None
        best = r if best is None else min(best, r)
        try:
            step = np.linalg.solve(J - eye, -F)
        except np.linalg.LinAlgError:
            return None
        x = x.copy()
        x[dyn] += step
    return None


# ---------------------------------------------------------------------- speed limit
@dataclass(frozen=True)
class SpeedLimit:
    """The largest approach speed without contact loss, and where it is reached.

    Attributes
    ----------
    speed : float
        The limit (m/s): no contact loss at any tried speed below it, a loss just
        above it; 0.0 when the loop loses contact at every speed (its contact loop
        unstable, or the set-point's own transient leaves the wall), ``inf`` when
        no speed up to 100 m/s makes it leave.
    ke : float
        The stiffness (N/m) at which the limit over the interval is reached.
    reason : str
        One sentence on how the limit was decided.
    speeds : numpy.ndarray
        The per-stiffness limits on the scan grid (``kes``).
    kes : numpy.ndarray
        The scan grid (N/m).
    """

    speed: float
    ke: float
    reason: str
    speeds: np.ndarray = field(repr=False)
    kes: np.ndarray = field(repr=False)


#: The speeds the limit search brackets in (m/s).
SPEED_RANGE = (1e-7, 100.0)
#: The limit is refined to this relative width (finer is meaningless: the margin is
#: a sawtooth in the speed at the 1 % level, see :func:`_refine`).
SPEED_RTOL = 1e-4
#: The bracket's cell is scanned upwards on this ratio for its first loss.
SCAN_RATIO = 2.0 ** (1.0 / 8.0)
#: After the refinement, this many speeds below the limit, halving, must keep contact.
CHECK_SPEEDS = 4
#: The search brackets the limit from f_d/b by this factor, up or down.
BRACKET_FACTOR = 4.0


def _margin(hl: HybridLoop, speed: float, phase: float, lam: float, ticks: int, cert):
    """> 0: no contact loss at this speed (its lowest p after the rebound / p_eq);
    -1: a loss (the run stops there).

    The second value says whether the no-loss answer is certified (the run ended
    on the Lyapunov certificate) rather than at the horizon."""
    x0 = hl.start_state(speed, phase, lam)
    res = run(hl, x0, ticks, record=False, stop_at_loss=True, first_loss=True, certify=cert)
    p_eq = hl.fd / hl.ke
    if res.diverged_at is not None:
        return -1.0, True
    if res.off:
        return -1.0, True
    return res.min_after / p_eq, res.stop == "certified"


def _refine(g, a: float, b: float) -> float:
    """The first loss of [a, b] (g(a) > 0 safe, g(b) <= 0 a loss), from below.

    The margin is not monotone in the speed: it is a sawtooth at the 1 % level
    (where the impact and the dips after it fall against the controller's ticks),
    with loss windows between safe speeds.  So the cell is scanned upwards on the
    ratio :data:`SCAN_RATIO` to its first loss, and that step is bisected on the
    sign to :data:`SPEED_RTOL`; returns the safe end.
    """
    v = a
    while True:
        nxt = min(v * SCAN_RATIO, b)
        if nxt >= b or not g(nxt) > 0.0:
            hi = nxt
            break
        v = nxt
    lo = v
    while hi - lo > SPEED_RTOL * hi:
        mid = math.sqrt(lo * hi)
        if g(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return lo


#: Per-stiffness limits already found (the range's refinement and the design ask
#: for the same ones again).
_LIMITS: dict = {}


def speed_limit_at(loop, eta, ke, fd, thr, phase, ret) -> tuple[float, str]:
    """The largest approach speed with no contact loss at one stiffness, and why."""
    key = hybrid(loop, eta, ke, fd, thr, ret).key() + (phase,)
    if key not in _LIMITS:
        if len(_LIMITS) > 4096:
            _LIMITS.clear()
        _LIMITS[key] = _speed_limit_at(loop, eta, ke, fd, thr, phase, ret)
    return _LIMITS[key]


@one_blas_thread
def _speed_limit_at(loop, eta, ke, fd, thr, phase, ret) -> tuple[float, str]:
    hl = hybrid(loop, eta, ke, fd, thr, ret)
    cert = make_certificate(hl)
    if cert is None:
        rho = float(loop.spectral_radius(eta, ke))
        if eta > 0.0 and not rho < 1.0:
            return 0.0, (
                f"the contact loop is not stable at eta={eta:g}, ke={ke:g} N/m (spectral "
                f"radius {rho:.6g}): every approach ends off the wall or bouncing"
            )
        # stable but too slow for the certificate's table (or eta = 0, the integrator
        # of (17) marginal): the no-loss runs end at the horizon instead
    ticks = int(math.ceil((phase * loop.lam + 2.0 * default_horizon(loop, eta, ke)) / loop.T))
    ticks = min(ticks, MAX_TICKS)
    lam = loop.lam
    memo: dict = {}

    def g(v: float) -> float:
        if v not in memo:
            memo[v] = _margin(hl, v, phase, lam, ticks, cert)
        return memo[v][0]

    lo_v, hi_v = SPEED_RANGE
    v = max(min(fd / loop.b, hi_v), lo_v)
    if g(v) > 0.0:
        while g(v) > 0.0:
            if v >= hi_v:
                return math.inf, f"no contact loss up to {hi_v:g} m/s at ke={ke:g} N/m"
            v_safe, v = v, min(BRACKET_FACTOR * v, hi_v)
        bracket = (v_safe, v)
    else:
        while not g(v) > 0.0:
            if v <= lo_v:
                return 0.0, (
                    f"contact is lost at every speed down to {lo_v:g} m/s at ke={ke:g} N/m: "
                    "the set-point's own transient leaves the wall"
                )
            v_loss, v = v, max(v / BRACKET_FACTOR, lo_v)
        bracket = (v, v_loss)
    for _ in range(4):
        safe = _refine(g, *bracket)
        vs = safe
        # a posteriori: no loss at CHECK_SPEEDS speeds, halving, below the limit
        below = [vs * 2.0 ** (-i) for i in range(CHECK_SPEEDS, 0, -1)]
        lost = [w for w in below if not g(w) > 0.0]
        if not lost:
            certified = all(memo[w][1] for w in memo if memo[w][0] > 0.0 and w <= safe)
            why = (
                f"no contact loss at or below {safe:.10g} m/s ({CHECK_SPEEDS} speeds down to "
                f"1/{2**CHECK_SPEEDS} of it tried), a loss just above, at ke={ke:g} N/m"
            )
            if not certified:
                why += "; some no-loss runs ended at the horizon, not on the certificate"
            return safe, why
        w = lost[0]
        idx = below.index(w)
        lower = below[idx - 1] if idx > 0 else None
        if lower is None:
            v = w
            while not g(v) > 0.0:
                if v <= lo_v:
                    return 0.0, f"contact is lost at every speed down to {lo_v:g} m/s"
                v = v / 4.0
            lower = v
        bracket = (lower, w)
    return safe, "the search did not settle on one limit (a non-monotone loss pattern)"


@one_blas_thread
def speed_limit_over(loop, eta, lo, hi, fd, thr, phase, ret, num) -> SpeedLimit:
    """min over [lo, hi] of the per-stiffness limit: a scan, then Brent in log k_e."""
    from scipy.optimize import minimize_scalar

    kes = np.geomspace(lo, hi, num) if hi > lo else np.array([lo])
    out = [speed_limit_at(loop, eta, float(k), fd, thr, phase, ret) for k in kes]
    speeds = np.array([o[0] for o in out])
    i = int(np.argmin(speeds))
    best_v, best_k, why = float(speeds[i]), float(kes[i]), out[i][1]
    def f(s: float) -> float:
        return speed_limit_at(loop, eta, math.exp(s), fd, thr, phase, ret)[0]

    if 0.0 < best_v < math.inf and kes.size > 2:
        a = math.log(kes[max(i - 1, 0)])
        b_ = math.log(kes[min(i + 1, kes.size - 1)])
        end = i in (0, kes.size - 1)
        if end:
            # at an end of the interval: the minimum is there unless the limit dips
            # inside the end cell (then Brent in that cell)
            inner = 0.5 * (a + b_)
            if f(inner) >= best_v:
                return SpeedLimit(best_v, best_k, why, speeds, kes)
        r = minimize_scalar(f, bounds=(a, b_), method="bounded", options={"xatol": 1e-3})
        if r.fun < best_v:
            best_k = float(math.exp(r.x))
            best_v, why = speed_limit_at(loop, eta, best_k, fd, thr, phase, ret)
    return SpeedLimit(best_v, best_k, why, speeds, kes)
