"""The force sensor identified from a log: its first-order cut-off and its delay in ticks.

The model is the design layer's (:class:`fti_analysis.design.Sensor`): the true contact
force f(t) passes a first-order low-pass, dy/dt = (f - y)/τ, whose output is sampled
at each tick and used ``d`` ticks later, reading_k = y((k - d) T).  The true force is
the contact model's, f = k_e δ + b_e ẋ (Kelvin–Voigt) or k δ^n (1 + λ ẋ)
(Hunt–Crossley), in contact (δ = x - x_s > 0, never pulling), zero outside.

How it is fitted (by hand: no library fits a sampled first-order sensor through a
contact model).  The log's position is interpolated between ticks (cubic Hermite from
x and ẋ, :data:`UPSAMPLE` points a tick) so that the impact's onset falls within an
eighth of a tick, the model's regressors are formed on that grid and passed through
the filter exactly (first-order hold between grid points), sampled at the ticks and
shifted by d.  The contact mask gives each grid point its share of the cell in
contact, so that the fit is continuous in the surface.

The search: for a basis at the current contact model -- Kelvin–Voigt (δ, 1, ẋ), linear
in (k_e, k_e (x_s0 - x_s), b_e); Hunt–Crossley (δ^n, δ^n ẋ) at the current (x_s, n) --
every d = 0 ... ``max_delay`` is profiled over τ by linear solves (a 25-point log grid,
then a bounded scalar search for the three delays best on it).  At the best delay the
model and τ are fitted together by nonlinear least squares: (k_e, b_e, x_s, τ), or (k,
n, λ, x_s, τ) from three starts of λ (the lead λ and the lag τ trade along a ridge
that alternating steps crawl along).  The basis is rebuilt at that fit and the delay
searched again until it repeats (at most four times), and the best fit's two
neighbouring delays are fitted too.  Damping is kept >= 0 (b_e, λ): a damper that
pushes the tool in is a lag in disguise.

The delay is the d of the smallest residual sum; the cut-off's interval is the
profile-likelihood one (an F test on the residual sum over τ at that d) for
Kelvin–Voigt, the joint fit's (Student t) for Hunt–Crossley.  Every row
from ``max_delay`` on enters each fit, so the residual sums of different d and τ
compare the same samples.

What it needs: the impact resolved by the log.  A hard wall at 200 Hz is met within two
or three ticks, where the interpolated position is off (a bag carries positions only):
its cut-off's intervals and k_e's are then too narrow (the validation's ``kv-hard``).
What it cannot see: a sensor delay smaller than a tick (a simulator that holds the
force over a substep of h adds about h/2 of lag, which reads as a slightly slower
filter, h/(2τ) relative), and a filter slower than about 200 ticks or faster than a
twentieth of one (below it the sensor reads as unfiltered).  Both the delay and the
cut-off are seen at the transients (the impact, a change of the force): a log of a
slow steady press determines neither, and says so (:attr:`SensorFit.notes`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import as_count, nonnegative_float, positive_float
from ._contact import (
    HuntCrossleyFit,
    KelvinVoigtFit,
    _check_fit,
    _confidence,
)
from ._contact import _t_quantile as _t_ppf

__all__ = ["SensorFit", "fit_sensor", "UPSAMPLE", "MAX_FIT_DELAY"]

#: Grid points a tick on which the position is interpolated and the filter run.
UPSAMPLE = 4
#: The largest delay (ticks) the fit tries.
MAX_FIT_DELAY = 64
# τ searched over [T/20, 200 T] on a log grid, then refined
_TAU_LO, _TAU_HI, _TAU_GRID = 0.05, 200.0, 25
#: The fewest ticks the window runs past the last onset, whatever ``window`` says (a log
#: whose time is not in seconds, or a slow rate, still has a transient to fit).
_MIN_WINDOW_TICKS = 100


@dataclass(frozen=True)
class SensorFit:
    """The sensor's first-order cut-off and delay, fitted through the contact model.

    Attributes
    ----------
    T : float
        The log's tick (s).
    delay_samples : int
        The delay d (ticks) with the smallest residual sum.
    tau : float
        The filter's time constant (s) at that d; 0 for no filter.
    tau_interval : (float, float)
        Its profile-likelihood interval at ``confidence`` (``math.inf`` where the
        residual sum does not rise enough within the search range).
    confidence : float
    rss_by_delay : tuple of float
        The smallest residual sum (N²) over τ for each d = 0 ... ``max_delay``.
    rss : float
        The residual sum at the fit (N²).
    rows : int
        The samples every fit compares.
    delay_determined : bool
        The next best delay's residual sum exceeds the best by more than the
        ``confidence`` quantile of χ²(1) times the noise variance (a likelihood-ratio
        test): the data tell d from its neighbours.
    contact : KelvinVoigtFit or HuntCrossleyFit
        The contact model refitted through the sensor; its covariance is that of
        the joint fit with τ (the marginal of the contact parameters), so its
        intervals carry the filter's uncertainty (a lag traded for damping).
    notes : tuple of str
    """

    T: float
    delay_samples: int
    tau: float
    tau_interval: tuple
    confidence: float
    rss_by_delay: tuple = field(repr=False)
    rss: float = field(repr=False)
    rows: int = field(repr=False)
    delay_determined: bool = True
    contact: object = field(default=None, repr=False)
    notes: tuple = ()

    def __post_init__(self) -> None:
        # a fit made by hand is checked as fit_sensor's own: T > 0, d a count, tau >= 0
        object.__setattr__(self, "T", positive_float("T", self.T))
        object.__setattr__(self, "delay_samples",
                           as_count("delay_samples", self.delay_samples, minimum=0))  # fmt: skip
        object.__setattr__(self, "tau", nonnegative_float("tau", self.tau))

    @property
    def cutoff_hz(self) -> float | None:
        """The cut-off 1/(2π τ) (Hz); None for no filter."""
        return None if self.tau == 0.0 else 1.0 / (2.0 * math.pi * self.tau)

    @property
    def cutoff_interval(self) -> tuple[float, float]:
        """The cut-off's interval (Hz) from :attr:`tau_interval` (``math.inf`` for τ = 0)."""
        lo, hi = self.tau_interval
        def hz(tau):
            return math.inf if tau == 0.0 else 1.0 / (2.0 * math.pi * tau)

        return (0.0 if hi == math.inf else hz(hi), hz(lo))

    def sensor(self):
        """The :class:`fti_analysis.design.Sensor` for a design: this cut-off and delay.

        Returns
        -------
        fti_analysis.design.Sensor
        """
        from ..design import Sensor

        return Sensor(cutoff_hz=self.cutoff_hz, delay_samples=self.delay_samples)


def _uniform_tick(t: np.ndarray) -> float:
    dt = np.diff(t)
    T = float(np.median(dt))
    worst = float(np.max(np.abs(dt - T)))
    if worst > 1e-3 * T:
        k = int(np.argmax(np.abs(dt - T)))
        raise ValueError(
            f"the sensor fit needs a uniformly sampled log (one tick T = {T:.6g} s): "
            f"t[{k + 1}] - t[{k}] = {dt[k]:.6g} s differs from it by more than 0.1 %"
        )
    return T


class _Grid:
    """The log on a grid of UPSAMPLE points a tick: x and ẋ by cubic Hermite."""

    def __init__(self, x: np.ndarray, xd: np.ndarray, T: float) -> None:
        u = UPSAMPLE
        s = np.arange(u) / u
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        d00, d10 = (6 * s**2 - 6 * s) / T, 3 * s**2 - 4 * s + 1
        d01, d11 = (-6 * s**2 + 6 * s) / T, 3 * s**2 - 2 * s
        x0, x1, v0, v1 = x[:-1, None], x[1:, None], xd[:-1, None], xd[1:, None]
        xf = h00 * x0 + h10 * T * v0 + h01 * x1 + h11 * T * v1
        vf = d00 * x0 + d10 * v0 + d01 * x1 + d11 * v1
        self.x = np.concatenate([xf.ravel(), x[-1:]])
        self.xd = np.concatenate([vf.ravel(), xd[-1:]])
        self.h = T / u
        self.T = T

    def filtered(self, Z: np.ndarray, tau: float) -> np.ndarray:
        """Columns of Z (grid rows) through the filter, sampled at the ticks.

        The first-order hold between grid points, y+ = α y + b0 z + b1 z+ with α =
        exp(-h/τ), unrolled over a tick: y_{k+1} = α^U y_k + Σ_j w_j z_{kU+j}, the
        weights w_j applied to each tick's U + 1 grid points at once and the
        recursion run at the tick rate.  At rest at the start (y_0 = z_0).
        """
        from scipy.signal import lfilter

        u = UPSAMPLE
        if tau == 0.0:
            return Z[::u]
        r = self.h / tau
        alpha = math.exp(-r)
        c = -math.expm1(-r) / r  # (τ/h)(1 - α)
        b0, b1 = c - alpha, 1.0 - c
        j = np.arange(u + 1)
        w = np.zeros(u + 1)
        w[:u] += b0 * alpha ** (u - 1 - j[:u])
        w[1:] += b1 * alpha ** (u - j[1:])
        p = Z.shape[1]
        blocks = Z[:-1].reshape(-1, u, p)
        W = np.einsum("kjp,j->kp", blocks, w[:u]) + w[u] * Z[u::u]
        A = alpha**u
        y0 = Z[0]
        Y = lfilter([1.0], [1.0, -A], W, axis=0, zi=(A * y0)[None, :])[0]
        return np.vstack([y0[None, :], Y])


def _mask(g: _Grid, xs: float) -> np.ndarray:
    """The share of each grid point's cell (±h/2) in contact, x > xs: the crossing placed
    within the cell by the point's velocity, so that the fit is continuous in xs."""
    reach = np.maximum(np.abs(g.xd) * g.h, 1e-300)
    return np.clip((g.x - xs) / reach + 0.5, 0.0, 1.0)


def _kv_basis(g: _Grid, xs0: float, kv: tuple[float, float, float]) -> np.ndarray:
    ke, be, xs = kv
    c = _mask(g, xs) * (ke * (g.x - xs) + be * g.xd > 0.0)
    return np.column_stack([(g.x - xs0) * c, c, g.xd * c])


def _hc_basis(g: _Grid, hc: tuple[float, float, float, float]) -> np.ndarray:
    k, n, lam, xs = hc
    d = np.maximum(g.x - xs, 0.0)
    dn = d**n
    c = ((d > 0.0) & (1.0 + lam * g.xd > 0.0)).astype(float)
    return np.column_stack([dn * c, dn * g.xd * c])


def _lsq(A: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, int]:
    """Least squares with the last column's coefficient (the damping) kept >= 0.

    A damper that pushes the tool in (b_e < 0, k λ < 0) is a lag in disguise, k_e x(t -
    Δ) ≈ k_e x(t) - k_e Δ ẋ: the constraint leaves the lag to the sensor.
    """
    theta, _, rank, _ = np.linalg.lstsq(A, y, rcond=None)
    if theta[-1] < 0.0:
        sub, _, rank, _ = np.linalg.lstsq(A[:, :-1], y, rcond=None)
        theta = np.append(sub, 0.0)
        rank += 1
    return theta, rank


class _Profile:
    """Residual sums over (τ, d) for one basis, every d from one filtering per τ."""

    def __init__(self, g: _Grid, Z: np.ndarray, f: np.ndarray, max_delay: int) -> None:
        self.g, self.Z, self.f, self.D = g, Z, f, max_delay
        self.rows = np.arange(max_delay, f.size)
        self.y = f[self.rows]
        self.cache: dict[float, tuple[np.ndarray, list]] = {}

    def solve(self, tau: float, d: int):
        Y = self.g.filtered(self.Z, tau)
        A = Y[self.rows - d]
        theta, rank = _lsq(A, self.y)
        r = self.y - A @ theta
        return float(r @ r), theta, A, rank

    def all_delays(self, tau: float) -> np.ndarray:
        if tau in self.cache:
            return self.cache[tau]
        Y = self.g.filtered(self.Z, tau)
        # normal equations on unit-norm columns (the exact solve is for the fit itself),
        # every d's Gram matrix from one prefix sum; the residual sum y'y - h'θ holds
        # at the solution and cancels to eps y'y only (the sum is stationary there)
        w = np.linalg.norm(Y, axis=0)
        w[w == 0.0] = 1.0
        Ys = Y / w
        y = self.y
        n, D = Ys.shape[0], self.D
        P = np.zeros((n + 1, Ys.shape[1], Ys.shape[1]))
        np.cumsum(Ys[:, :, None] * Ys[:, None, :], axis=0, out=P[1:])
        yy = float(y @ y)
        out = np.empty(D + 1)
        for d in range(D + 1):
            G = P[n - d] - P[D - d]
            h = Ys[D - d: n - d].T @ y
            try:
                theta = np.linalg.solve(G, h)
                if theta[-1] < 0.0:
                    theta = np.append(np.linalg.solve(G[:-1, :-1], h[:-1]), 0.0)
                out[d] = max(yy - float(h @ theta), 0.0)
            except np.linalg.LinAlgError:
                A = Ys[self.rows - d]
                theta, _ = _lsq(A, y)
                r = y - A @ theta
                out[d] = r @ r
        self.cache[tau] = out
        return out

    def best_tau(self, d: int, taus: np.ndarray, rss: np.ndarray) -> tuple[float, float]:
        """Refine τ around the grid's best for delay d; τ = 0 if no filter does better."""
        from scipy.optimize import minimize_scalar

        i = int(np.argmin(rss))
        if i == 0:  # the smallest τ searched (or none): compare with no filter at all
            r0 = self.all_delays(0.0)[d]
            if r0 <= rss[0]:
                return 0.0, r0
        lo = math.log(taus[max(i - 1, 0)])
        hi = math.log(taus[min(i + 1, taus.size - 1)])
        res = minimize_scalar(lambda u: self.solve(math.exp(u), d)[0], bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-5})  # fmt: skip
        tau, r = math.exp(res.x), float(res.fun)
        if rss[i] < r:
            tau, r = float(taus[i]), float(rss[i])
        return tau, r


def _search(prof: _Profile, T: float, refine: int = 3):
    """The best (d, τ): every d on the log grid of τ, then τ refined for the ``refine``
    delays best on the grid (a coarse grid favours the d whose τ falls near a point)."""
    taus = T * np.geomspace(_TAU_LO, _TAU_HI, _TAU_GRID)
    R = np.array([prof.all_delays(float(tau)) for tau in taus])  # (tau, d)
    by_d = R.min(axis=0)
    found = {}
    for d in np.argsort(by_d, kind="stable")[:refine]:
        found[int(d)] = prof.best_tau(int(d), taus, R[:, d])
        by_d[d] = min(by_d[d], found[int(d)][1])
    d = min(found, key=lambda k: found[k][1])
    tau, rss = found[d]
    return d, tau, rss, by_d, taus, R


def _tau_interval(prof: _Profile, d: int, tau: float, rss: float, taus, Rd, level: float):
    from scipy.optimize import brentq
    from scipy.stats import f as fdist

    dof = prof.rows.size - prof.Z.shape[1] - 1
    limit = rss * (1.0 + fdist.ppf(level, 1, dof) / dof)

    def excess(u):
        return prof.solve(math.exp(u), d)[0] - limit

    lo_u, hi_u = math.log(taus[0]), math.log(taus[-1])
    if tau == 0.0:  # no filter: the interval runs from 0 to where the sum rises
        if excess(lo_u) > 0.0:
            return (0.0, float(taus[0]))
        hi = math.inf if excess(hi_u) <= 0.0 else math.exp(brentq(excess, lo_u, hi_u, xtol=1e-4))
        return (0.0, hi)
    u0 = math.log(tau)
    lo = 0.0 if excess(lo_u) <= 0.0 else math.exp(brentq(excess, lo_u, u0, xtol=1e-4))
    hi = math.inf if excess(hi_u) <= 0.0 else math.exp(brentq(excess, u0, hi_u, xtol=1e-4))
    return (lo, hi)


def _tau_column(pred, tau: float, T: float) -> np.ndarray:
    """d(prediction)/dτ by a central difference (one-sided at τ = 0)."""
    if tau == 0.0:
        h = 1e-3 * T
        return (pred(h) - pred(0.0)) / h
    h = 1e-4 * tau
    return (pred(tau + h) - pred(tau - h)) / (2.0 * h)


def _marginal(J: np.ndarray, s2: float) -> np.ndarray:
    """The contact parameters' covariance with τ free too: σ² (JᵀJ)⁻¹ less τ's row."""
    return (s2 * np.linalg.inv(J.T @ J))[:-1, :-1]


def _kv_linear(g: _Grid, f: np.ndarray, rows: np.ndarray, d: int, tau: float,
               start: KelvinVoigtFit) -> tuple[KelvinVoigtFit, float, float, float]:
    """Kelvin–Voigt through a sensor held (d, τ): one linear solve on the basis at the
    start's mask, the covariance the joint one with τ (as :func:`_kv_joint`'s)."""
    kv = (start.ke, start.be, start.surface)
    for _ in range(3):  # the mask at the surface just fitted (two repeats settle it)
        xs0 = kv[2]
        prof = _Profile(g, _kv_basis(g, xs0, kv), f, int(rows[0]))
        # unconstrained: b_e >= 0 guards the search against a lag in disguise, but at a
        # held sensor it would bias k_e (by about the noise, where b_e is near 0) and
        # void the interval
        A = g.filtered(prof.Z, tau)[rows - d]
        theta, _, rank, _ = np.linalg.lstsq(A, f[rows], rcond=None)
        kv = (float(theta[0]), float(theta[2]), xs0 - float(theta[1]) / float(theta[0]))
    r = f[rows] - A @ theta
    rss = float(r @ r)
    if rank < 3:
        raise ValueError("the log does not determine k_e, b_e and the surface through "
                         "the sensor (rank < 3)")  # fmt: skip
    k, c, b = (float(v) for v in theta)
    if not k > 0.0:
        raise ValueError(f"the stiffness fitted through the sensor is not positive "
                         f"(k_e = {k:.6g} N/m)")  # fmt: skip
    Zp = prof.Z @ theta
    dtau = _tau_column(lambda tt: g.filtered(Zp[:, None], tt)[rows - d, 0], tau, g.T)
    s2 = rss / (rows.size - 4)
    C = s2 * np.linalg.inv(np.column_stack([A, dtau]).T @ np.column_stack([A, dtau]))
    G = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [c / k**2, -1.0 / k, 0.0]])
    fit = KelvinVoigtFit(k, b, xs0 - c / k, G @ C[:3, :3] @ G.T, math.sqrt(s2), rows.size, rss)
    return fit, tau, math.sqrt(C[3, 3]), rss


def _joint_covariance(r: np.ndarray, J: np.ndarray, scale: np.ndarray,
                      who: str) -> tuple[float, float, np.ndarray]:
    """A joint fit's residual sum, σ² = RSS/(m - p) and covariance σ² (JᵀJ)⁻¹ in the
    parameters' own units (J is in the scaled ones)."""
    rss = float(r @ r)
    s2 = rss / (r.size - J.shape[1])
    try:
        C = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        raise ValueError(f"{who} parameters are not determined through the sensor (a "
                         "singular fit)") from None  # fmt: skip
    D = np.diag(scale)
    return rss, s2, D @ C @ D


def _kv_joint(g: _Grid, f: np.ndarray, rows: np.ndarray, d: int,
              starts) -> tuple[KelvinVoigtFit, float, float, float]:  # fmt: skip
    """Kelvin–Voigt and τ fitted together through a sensor of delay d (nonlinear LS).

    (k_e, b_e >= 0, x_s, τ), the surface in the contact mask too (its column by a
    central difference: the mask moves with it).  Returns the fit (its covariance the
    marginal of the joint one), τ, τ's standard deviation and the residual sum.  From
    each of ``starts`` (k_e, b_e, x_s, τ); the smallest residual sum is kept.
    """
    from scipy.optimize import least_squares

    y = f[rows]
    T = g.T
    ke0, be0, xs0, _ = starts[0]
    span = max(float(np.ptp(g.x)), 1e-9)
    scale = np.array([ke0, max(be0, 1e-3 * ke0 * T), span, T])

    def force(p):
        ke, be, xs = p[:3] * scale[:3]
        lin = ke * (g.x - xs) + be * g.xd
        c = _mask(g, xs) * (lin > 0.0)
        return lin * c, c

    def pred(fm, tau):
        return g.filtered(fm[:, None], tau)[rows - d, 0]

    def fun(p):
        return pred(force(p)[0], p[3] * T) - y

    def jac(p):
        fm, c = force(p)
        tau = p[3] * T
        xs = p[2] * scale[2]
        A = g.filtered(np.column_stack([scale[0] * (g.x - xs) * c, scale[1] * g.xd * c]),
                       tau)[rows - d]  # fmt: skip
        e = 1e-6
        q1, q2 = p.copy(), p.copy()
        q1[2] += e
        q2[2] -= e
        jx = (fun(q1) - fun(q2)) / (2 * e)
        jt = T * _tau_column(lambda tt: pred(fm, tt), tau, T)
        return np.column_stack([A, jx, jt])

    lo = [1e-12, 0.0, -np.inf, 1e-6]
    hi = [np.inf, np.inf, np.inf, _TAU_HI]
    sol = None
    for ke_s, be_s, xs_s, tau_s in starts:
        p0 = np.array([ke_s, max(be_s, 0.0), xs_s, max(tau_s, 1e-3 * T)]) / scale
        p0 = np.clip(p0, np.array(lo) * (1 + 1e-9), hi)
        one = least_squares(fun, p0, jac=jac, method="trf", x_scale="jac", xtol=1e-10,
                            ftol=1e-10, gtol=1e-10, max_nfev=200, bounds=(lo, hi))  # fmt: skip
        if sol is None or one.cost < sol.cost:
            sol = one
    m = rows.size
    rss, s2, C = _joint_covariance(sol.fun, jac(sol.x), scale, "Kelvin-Voigt's")
    ke, be, xs, tau = (float(v) for v in sol.x * scale)
    if not ke > 0.0:
        raise ValueError(f"the stiffness fitted through the sensor is not positive "
                         f"(k_e = {ke:.6g} N/m)")  # fmt: skip
    if tau <= 1e-6 * T * (1 + 1e-6):
        tau = 0.0
    fit = KelvinVoigtFit(ke, be, xs, C[:3, :3], math.sqrt(s2), m, rss)
    return fit, tau, math.sqrt(C[3, 3]), rss


def _hc_joint(g: _Grid, f: np.ndarray, rows: np.ndarray, d: int, tau0: float,
              start: HuntCrossleyFit, lam_starts,
              fix_tau: bool = False) -> tuple[HuntCrossleyFit, float, float, float]:  # fmt: skip
    """Hunt–Crossley and τ fitted together through a sensor of delay d (nonlinear LS).

    A joint fit, not an alternation: λ (a lead) and τ (a lag) trade along a ridge that
    coordinate steps crawl along.  From each λ of ``lam_starts`` (λ >= 0, as b_e >= 0);
    the smallest residual sum is kept.  Returns the fit (its covariance the marginal of
    the joint one), τ, τ's standard deviation and the residual sum.
    """
    from scipy.optimize import least_squares

    y = f[rows]
    T = g.T
    lam_scale = max(max(lam_starts), 1e-6)
    scale = np.array([start.k, 1.0, lam_scale, max(abs(start.surface), 1e-3), T])

    gx, gv = g.x, g.xd
    cache: dict = {}

    def model(p):
        key = p[:4].tobytes()
        if key not in cache:  # fun and jac at the same point share one evaluation
            cache.clear()
            cache[key] = _model(p)
        return cache[key]

    def _model(p):
        k, n, lam, xs = p[:4] * scale[:4]
        dd = gx - xs
        gg = 1.0 + lam * gv
        on = (dd > 0.0) & (gg > 0.0)
        ds = np.where(on, dd, 1.0)
        ld = np.log(ds)
        dn = np.exp(n * ld)
        dn *= on
        base = dn * gg
        fm = k * base
        J = np.empty((gx.size, 4))
        J[:, 0] = scale[0] * base
        J[:, 1] = k * base * ld
        J[:, 2] = scale[2] * k * dn * gv
        J[:, 3] = -scale[3] * k * n * base / ds
        return fm, J

    def pred(fm, tau):
        return g.filtered(fm[:, None], tau)[rows - d, 0]

    def fun(p):
        return pred(model(p)[0], p[4] * T) - y

    def jac(p):
        fm, J = model(p)
        tau = p[4] * T
        Jf = g.filtered(J, tau)[rows - d]
        return np.column_stack([Jf, T * _tau_column(lambda tt: pred(fm, tt), tau, T)])

    lo = [1e-12, 0.2, 0.0, -np.inf, 1e-6]
    hi = [np.inf, 5.0, np.inf, np.inf, _TAU_HI]
    p_tau = max(tau0, 1e-3 * T) / T
    if fix_tau:  # τ held (the whole log after the window): (k, n, λ, x_s) only
        lo, hi = lo[:4], hi[:4]

        def fun4(p):
            return fun(np.append(p, p_tau))

        def jac4(p):
            fm, J = model(np.append(p, p_tau))
            return g.filtered(J, p_tau * T)[rows - d]

    best = None
    for lam0 in lam_starts:
        p0 = np.array([start.k, start.n, lam0, start.surface, max(tau0, 1e-3 * T)]) / scale
        p0 = np.clip(p0[:len(lo)], np.array(lo) * (1 + 1e-9), hi)
        tol = 1e-8 if fix_tau else 1e-10  # held τ: from the window's optimum, a few steps
        sol = least_squares(fun4 if fix_tau else fun, p0, jac=jac4 if fix_tau else jac,
                            method="trf", x_scale="jac", xtol=tol, ftol=tol, gtol=tol,
                            max_nfev=200, bounds=(lo, hi))  # fmt: skip
        if best is None or sol.cost < best.cost:
            best = sol
    if fix_tau:
        best.x = np.append(best.x, p_tau)
    m = rows.size
    rss, s2, C = _joint_covariance(best.fun, jac(best.x), scale, "Hunt-Crossley's")
    k, n, lam, xs, tau = (float(v) for v in best.x * scale)
    if tau <= 1e-6 * T * (1 + 1e-6):
        tau = 0.0
    fit = HuntCrossleyFit(k, n, lam, xs, C[:4, :4], math.sqrt(s2), m, rss)
    return fit, tau, math.sqrt(C[4, 4]), rss


def fit_sensor(t, f, x, xd, contact, *, max_delay: int = 10, confidence: float = 0.95,
               window: float | None = 2.0) -> SensorFit:  # fmt: skip
    """The sensor's cut-off and delay in ticks, fitted through a contact model.

    Parameters
    ----------
    t, f, x, xd : numpy.ndarray
        The whole log (free space included): times (s, uniformly sampled), measured
        force (N), position (m) and velocity (m/s) along the axis.
    contact : KelvinVoigtFit or HuntCrossleyFit
        The contact model fitted on the measured force: the start, and the model
        whose basis the sensor is fitted with (its parameters finite, the stiffness
        and Hunt-Crossley's exponent positive).
    max_delay : int, optional
        The largest delay tried (ticks), 0 ... :data:`MAX_FIT_DELAY`; default 10.
    confidence : float, optional
        The level of the cut-off's interval and of the delay's test (default 0.95).
    window : float or None, optional
        The delay and τ are fitted on the transients only: from 50 ticks before the
        first crossing of the contact model's surface to ``window`` s (default 2;
        at least 100 ticks) after the last; then the contact model on the whole log
        through that sensor (its covariance still the joint one with τ).  None:
        everything on the whole log.  (A window shorter than 80 % of the log only;
        ``rss_by_delay`` and the delay's test are the window's.)

    Returns
    -------
    SensorFit
        With the contact model refitted through the sensor in ``contact``.

    Raises
    ------
    ValueError
        A log that is not uniformly sampled (naming the first odd tick) or whose
        times do not increase, too short for ``max_delay``, a ``max_delay`` out of
        range, a force or position that does not vary, a contact model with a
        parameter that is not finite, or one that does not determine the fit.
    TypeError
        A ``contact`` that is not one of the two fits, arrays that are not real
        numbers.

    Notes
    -----
    Accuracy, against truths the fit does not see:

    * synthetic touches through scipy's ``lsim`` (tests/test_identify_sensor.py):
      noise-free, the delay exact and the cut-off within 0.5 %; at 0.1 N of noise, on
      every one of 20 seeds, the delay exact and the cut-off within 10 %, the intervals
      covering on at least 17;
    * the Sec. VIII PUMA 560 through ROS 2 bags, 100 seeds a configuration
      (tests/test_identify_validation.py, the table in docs/guide/identify.md): the
      delay exact on every seed of every configuration; at 200 Hz on a 2e4 N/m wall
      (31.25 Hz, one tick, 0.1 N) the cut-off within 7.6 %, its interval covering on
      96; short of that on a 2e5 N/m wall at 200 Hz (the impact within two or three
      ticks: the interval covers on 60) and for Hunt–Crossley at 200 Hz.

    Examples
    --------
    >>> from fti_analysis.identify import fit_kelvin_voigt
    >>> from scipy.signal import lsim
    >>> T, tau, d, up = 1e-3, 5e-3, 2, 50
    >>> tf = np.arange(3000 * up) * (T / up)
    >>> xf = 0.002 * np.sin(2 * np.pi * 2.0 * tf)             # in and out of contact
    >>> vf = 0.008 * np.pi * np.cos(2 * np.pi * 2.0 * tf)
    >>> true = np.maximum(4e4 * xf + 30.0 * vf, 0.0) * (xf > 0)
    >>> y = lsim(([1.0], [tau, 1.0]), true, tf)[1][::up]    # filtered, sampled each tick
    >>> meas = np.r_[np.zeros(d), y[:-d]]                   # and read two ticks late
    >>> t, x, xd = tf[::up], xf[::up], vf[::up]
    >>> kv = fit_kelvin_voigt(x[meas > 1], xd[meas > 1], meas[meas > 1])
    >>> s = fit_sensor(t, meas, x, xd, kv)
    >>> s.delay_samples, round(s.cutoff_hz), round(s.contact.ke, -1), round(s.contact.be)
    (2, 32, 40000.0, 30)
    """
    from ._contact import _arrays, _increasing

    t, f, x, xd = _arrays(("t", t), ("f", f), ("x", x), ("xd", xd))
    _increasing(t)
    if isinstance(max_delay, bool) or not isinstance(max_delay, int | np.integer):
        raise TypeError(f"max_delay must be an int, got {max_delay!r}")
    max_delay = int(max_delay)
    if not 0 <= max_delay <= MAX_FIT_DELAY:
        raise ValueError(f"max_delay must be in 0 ... {MAX_FIT_DELAY} ticks, got {max_delay!r}")
    if f.size < max_delay + 20:
        raise ValueError(f"the sensor fit needs at least max_delay + 20 = {max_delay + 20} "
                         f"samples, got {f.size}")  # fmt: skip
    for name, a in (("f", f), ("x", x)):
        if a.min() == a.max():
            raise ValueError(f"{name} does not vary (every sample is {float(a[0])!r}): the "
                             "contact model does not determine the sensor")  # fmt: skip
    _check_fit("contact", contact, (KelvinVoigtFit, HuntCrossleyFit))
    level = _confidence(confidence)
    T = _uniform_tick(t)
    window = positive_float("window", window) if window is not None else None
    notes = []
    kind = "kv" if isinstance(contact, KelvinVoigtFit) else "hc"
    n = f.size
    span = None if window is None else _span(x, contact.surface, T, window, max_delay)
    if span is not None and span[1] - span[0] < 0.8 * n and span[1] - span[0] >= max_delay + 20:
        # the search on the transients' window, then one joint fit on the whole log
        a, b = span
        d, tau, _, rss_w, by_d, fit, _ = _delay_and_tau(
            _Grid(x[a:b], xd[a:b], T), f[a:b], max_delay, contact, kind)
        rows_w = b - a - max_delay
        g = _Grid(x, xd, T)
        rows = np.arange(max_delay, n)
        if kind == "kv":
            fit, tau, tau_sd, rss = _kv_linear(g, f, rows, d, tau, fit)
        else:
            fit, tau, tau_sd, rss = _hc_joint(g, f, rows, d, tau, fit, [fit.lam],
                                              fix_tau=True)  # fmt: skip
        prof = _Profile(g, _kv_basis(g, fit.surface, (fit.ke, fit.be, fit.surface)), f,
                        max_delay) if kind == "kv" else None  # fmt: skip
    else:
        g = _Grid(x, xd, T)
        d, tau, tau_sd, rss, by_d, fit, prof = _delay_and_tau(g, f, max_delay, contact, kind)
        rss_w, rows_w = rss, n - max_delay
        if kind == "kv":
            fit, tau, tau_sd, rss = _kv_linear(g, f, np.arange(max_delay, n), d, tau, fit)
    if kind == "kv":
        taus = T * np.geomspace(_TAU_LO, _TAU_HI, _TAU_GRID)
        tau_iv = _tau_interval(prof, d, tau, prof.solve(tau, d)[0], taus, None, level)
    else:
        h = tau_sd * _t_ppf(n - max_delay - 5, level)
        tau_iv = (max(tau - h, 0.0), tau + h)
    from scipy.stats import chi2

    # the delay's test on the rows it was chosen on (the window's, where there is one)
    s2 = rss_w / (rows_w - (4 if kind == "kv" else 5))
    rss_for_test = rss_w
    others = [r for i, r in enumerate(by_d) if i != d]
    determined = bool(not others or min(others) - rss_for_test > chi2.ppf(level, 1) * s2)
    if not determined:
        notes.append("the delay is not determined: the next best delay fits within the "
                     f"{level:g} test (a log without a sharp transient)")  # fmt: skip
    if tau_iv[1] == math.inf and tau > 0.0:
        notes.append("the filter's time constant has no upper limit within 200 ticks")
    if d == max_delay and max_delay > 0:
        notes.append(f"the delay is the largest tried (max_delay = {max_delay}): try more")
    return SensorFit(T, d, float(tau), tau_iv, level, tuple(float(v) for v in by_d),
                     float(rss), int(n - max_delay), determined, fit, tuple(notes))  # fmt: skip


def _span(x: np.ndarray, xs: float, T: float, window: float, max_delay: int):
    """The samples from before the first crossing of xs going in to ``window`` s after
    the last (50 ticks and ``max_delay`` before); None if x never crosses xs."""
    inside = x >= xs
    on = np.flatnonzero(inside[1:] & ~inside[:-1]) + 1
    if inside[0]:
        on = np.concatenate([[0], on])
    if on.size == 0:
        return None
    a = max(int(on[0]) - 50 - max_delay, 0)
    b = min(int(on[-1]) + max(int(round(window / T)), _MIN_WINDOW_TICKS) + 1, x.size)
    return a, b


def _delay_and_tau(g: _Grid, f: np.ndarray, max_delay: int, contact, kind: str):
    """The search and the joint fits on one stretch: (d, τ, sd(τ), rss, rss by d, fit,
    the profile at the fit (Kelvin–Voigt) or None)."""
    T = g.T
    if kind == "kv":
        kv = (contact.ke, max(contact.be, 0.0), contact.surface)
        tried = {}
        for _ in range(4):  # the basis at the last fit: d until it repeats
            prof = _Profile(g, _kv_basis(g, kv[2], kv), f, max_delay)
            d, tau, _, by_d, taus, R = _search(prof, T)
            if d in tried:
                break
            tried[d] = _kv_joint(g, f, prof.rows, d, [(*kv, tau), (kv[0], 0.0, kv[2], tau)])
            fit = tried[d][0]
            kv = (fit.ke, fit.be, fit.surface)
        best = min(tried.values(), key=lambda r: r[3])[0]
        for dn in (d - 1, d + 1):  # the neighbours: from the best fit, its τ on the grid
            if 0 <= dn <= max_delay and dn not in tried:
                t0 = float(taus[int(np.argmin(R[:, dn]))])
                tried[dn] = _kv_joint(g, f, prof.rows, dn,
                                      [(best.ke, best.be, best.surface, t0),
                                       (best.ke, 0.0, best.surface, t0)])  # fmt: skip
    else:
        hc = contact
        vmax = max(float(np.max(np.abs(g.xd))), 1e-9)
        starts = sorted({max(hc.lam, 0.0), 0.05 / vmax, 0.3 / vmax})
        fit, tried = hc, {}
        for _ in range(4):  # the basis at the last fit's (x_s, n, λ): d until it repeats
            prof = _Profile(g, _hc_basis(g, (fit.k, fit.n, fit.lam, fit.surface)), f,
                            max_delay)  # fmt: skip
            d, tau, _, by_d, taus, R = _search(prof, T)
            if d in tried:
                break
            tried[d] = _hc_joint(g, f, prof.rows, d, tau, fit, starts if not tried else
                                 [fit.lam])  # fmt: skip
            fit = tried[d][0]
        best = min(tried.values(), key=lambda r: r[3])[0]
        for dn in (d - 1, d + 1):  # the neighbours: from the best fit, its τ on the grid
            if 0 <= dn <= max_delay and dn not in tried:
                t0 = float(taus[int(np.argmin(R[:, dn]))])
                tried[dn] = _hc_joint(g, f, prof.rows, dn, t0, best, [best.lam])
    by_d = np.array(by_d, float)
    for dn, r in tried.items():
        by_d[dn] = min(by_d[dn], r[3])
    d = min(tried, key=lambda k: tried[k][3])
    fit, tau, tau_sd, rss = tried[d]
    prof = None
    if kind == "kv":
        prof = _Profile(g, _kv_basis(g, fit.surface, (fit.ke, fit.be, fit.surface)), f,
                        max_delay)  # fmt: skip
    return d, tau, tau_sd, rss, by_d, fit, prof

