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
shifted by d.  For Kelvin–Voigt the force is linear in (k_e, k_e (x_s0 - x_s), b_e)
given the contact mask: a linear solve per (τ, d), whose residual sum is profiled over
τ (a 25-point log grid, then a bounded scalar search) for every d = 0 ...
``max_delay``.  The mask is rebuilt from the new surface and the search repeated
around the first τ (7 grid points, every d).  For
Hunt–Crossley the basis is (δ^n, δ^n ẋ) at the current (x_s, n); its (k, n, λ, x_s)
are then refitted through the sensor by nonlinear least squares.

The delay is the d of the smallest residual sum; the cut-off's interval is the
profile-likelihood one (an F test on the residual sum over τ at that d).  Every row
from ``max_delay`` on enters each fit, so the residual sums of different d and τ
compare the same samples.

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

from ._contact import (
    HuntCrossleyFit,
    KelvinVoigtFit,
    _confidence,
)

__all__ = ["SensorFit", "fit_sensor", "hunt_crossley_through", "UPSAMPLE", "MAX_FIT_DELAY"]

#: Grid points a tick on which the position is interpolated and the filter run.
UPSAMPLE = 8
#: The largest delay (ticks) the fit tries.
MAX_FIT_DELAY = 64
# τ searched over [T/20, 200 T] on a log grid, then refined
_TAU_LO, _TAU_HI, _TAU_GRID = 0.05, 200.0, 25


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


def _kv_basis(g: _Grid, xs0: float, kv: tuple[float, float, float]) -> np.ndarray:
    ke, be, xs = kv
    d = g.x - xs
    c = (d > 0.0) & (ke * d + be * g.xd > 0.0)
    c = c.astype(float)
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


def _search(prof: _Profile, T: float, around: float | None = None):
    """The best (d, τ): every d, τ on the log grid (or its 7 points around ``around``)."""
    taus = T * np.geomspace(_TAU_LO, _TAU_HI, _TAU_GRID)
    if around is not None:
        i = int(np.argmin(np.abs(np.log(taus / max(around, taus[0])))))
        taus = taus[max(i - 3, 0): i + 4]
    R = np.array([prof.all_delays(float(tau)) for tau in taus])  # (tau, d)
    best = R.min(axis=0)
    d = int(np.argmin(best))
    tau, rss = prof.best_tau(d, taus, R[:, d])
    by_d = best.copy()
    by_d[d] = min(by_d[d], rss)
    return d, tau, rss, by_d, taus, R[:, d]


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
        hi = math.inf if excess(hi_u) <= 0.0 else math.exp(brentq(excess, lo_u, hi_u, xtol=1e-6))
        return (0.0, hi)
    u0 = math.log(tau)
    lo = 0.0 if excess(lo_u) <= 0.0 else math.exp(brentq(excess, lo_u, u0, xtol=1e-6))
    hi = math.inf if excess(hi_u) <= 0.0 else math.exp(brentq(excess, u0, hi_u, xtol=1e-6))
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


def _kv_from(theta, A, rss, rows, xs0, dtau) -> KelvinVoigtFit:
    k, c, b = (float(v) for v in theta)
    if not k > 0.0:
        raise ValueError(f"the stiffness fitted through the sensor is not positive "
                         f"(k_e = {k:.6g} N/m)")  # fmt: skip
    s2 = rss / (rows - 4)
    C = _marginal(np.column_stack([A, dtau]), s2)
    G = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [c / k**2, -1.0 / k, 0.0]])
    return KelvinVoigtFit(k, b, xs0 - c / k, G @ C @ G.T, math.sqrt(s2), rows, rss)


def _hc_through(g: _Grid, f: np.ndarray, rows: np.ndarray, d: int, tau: float,
                start: HuntCrossleyFit) -> HuntCrossleyFit:  # fmt: skip
    from scipy.optimize import least_squares

    y = f[rows]
    scale = np.array([start.k, 1.0, max(abs(start.lam), 1e-6), max(abs(start.surface), 1e-3)])

    def model(p):
        k, n, lam, xs = p * scale
        dd = np.maximum(g.x - xs, 0.0)
        inside = dd > 0.0
        ds = np.where(inside, dd, 1.0)
        dn = np.where(inside, ds**n, 0.0)
        gg = 1.0 + lam * g.xd
        on = (inside & (gg > 0.0)).astype(float)
        fm = k * dn * gg * on
        J = np.column_stack([
            scale[0] * dn * gg * on,
            k * dn * np.log(ds) * gg * on,
            scale[2] * k * dn * g.xd * on,
            -scale[3] * k * n * np.where(inside, ds ** (n - 1.0), 0.0) * gg * on,
        ])  # fmt: skip
        return fm, J

    def fun(p):
        return g.filtered(model(p)[0][:, None], tau)[rows - d, 0] - y

    def jac(p):
        return g.filtered(model(p)[1], tau)[rows - d]

    # λ >= 0: as b_e >= 0 for Kelvin-Voigt (a negative one is a lag in disguise)
    p0 = np.array([start.k, start.n, max(start.lam, 0.0), start.surface]) / scale
    bounds = ([1e-12, 0.2, 0.0, -np.inf], [np.inf, 5.0, np.inf, np.inf])
    sol = least_squares(fun, p0, jac=jac, method="trf", x_scale="jac", xtol=1e-10,
                        ftol=1e-10, gtol=1e-10, max_nfev=200, bounds=bounds)  # fmt: skip
    r = sol.fun
    fm = model(sol.x)[0][:, None]
    dtau = _tau_column(lambda tt: g.filtered(fm, tt)[rows - d, 0], tau, g.T)
    J = np.column_stack([jac(sol.x), dtau])
    rss = float(r @ r)
    m = rows.size
    s2 = rss / (m - 5)
    try:
        Cs = _marginal(J, s2)
    except np.linalg.LinAlgError:
        raise ValueError("Hunt-Crossley's parameters are not determined through the "
                         "sensor (a singular fit)") from None  # fmt: skip
    D = np.diag(scale)
    k, n, lam, xs = (float(v) for v in sol.x * scale)
    return HuntCrossleyFit(k, n, lam, xs, D @ Cs @ D, math.sqrt(s2), m, rss)


def fit_sensor(t, f, x, xd, contact, *, max_delay: int = 10,
               confidence: float = 0.95) -> SensorFit:  # fmt: skip
    """The sensor's cut-off and delay in ticks, fitted through a contact model.

    Parameters
    ----------
    t, f, x, xd : numpy.ndarray
        The whole log (free space included): times (s, uniformly sampled), measured
        force (N), position (m) and velocity (m/s) along the axis.
    contact : KelvinVoigtFit or HuntCrossleyFit
        The contact model fitted on the measured force: the start, and the model
        whose basis the sensor is fitted with.
    max_delay : int, optional
        The largest delay tried (ticks), 0 ... :data:`MAX_FIT_DELAY`; default 10.
    confidence : float, optional
        The level of the cut-off's interval and of the delay's test (default 0.95).

    Returns
    -------
    SensorFit
        With the contact model refitted through the sensor in ``contact``.

    Raises
    ------
    ValueError
        A log that is not uniformly sampled (naming the first odd tick), too short
        for ``max_delay``, a ``max_delay`` out of range, or a contact model that does
        not determine the fit.
    TypeError
        A ``contact`` that is not one of the two fits.

    Notes
    -----
    Accuracy (tests/test_identify_sensor.py): on full-robot logs through a ROS 2
    bag at 1 kHz with a 31.25 Hz sensor and 0.1 N noise, the cut-off within 10 % and
    the delay exact, every seed of the validation.

    Examples
    --------
    >>> from fti_analysis.identify import fit_kelvin_voigt
    >>> T, tau, d = 1e-3, 5e-3, 2
    >>> t = np.arange(3000) * T
    >>> x = 0.002 * np.sin(2 * np.pi * 2.0 * t)                  # in and out of contact
    >>> xd = 0.008 * np.pi * np.cos(2 * np.pi * 2.0 * t)
    >>> from scipy.signal import lfilter
    >>> true = np.maximum(4e4 * x + 30.0 * xd, 0.0) * (x > 0)
    >>> y = lfilter([1 - math.exp(-T / tau)], [1, -math.exp(-T / tau)], np.r_[0.0, true[:-1]])
    >>> meas = np.r_[np.zeros(d), y[:-d]]
    >>> kv = fit_kelvin_voigt(x[meas > 1], xd[meas > 1], meas[meas > 1])
    >>> s = fit_sensor(t, meas, x, xd, kv)
    >>> s.delay_samples, round(s.cutoff_hz, 0), round(s.contact.ke, -2)
    (2, 32.0, 40000.0)
    """
    from ._contact import _arrays

    t, f, x, xd = _arrays(("t", t), ("f", f), ("x", x), ("xd", xd))
    if isinstance(max_delay, bool) or not isinstance(max_delay, int | np.integer):
        raise TypeError(f"max_delay must be an int, got {max_delay!r}")
    max_delay = int(max_delay)
    if not 0 <= max_delay <= MAX_FIT_DELAY:
        raise ValueError(f"max_delay must be in 0 ... {MAX_FIT_DELAY} ticks, got {max_delay!r}")
    if f.size < max_delay + 20:
        raise ValueError(f"the sensor fit needs at least max_delay + 20 = {max_delay + 20} "
                         f"samples, got {f.size}")  # fmt: skip
    if not isinstance(contact, KelvinVoigtFit | HuntCrossleyFit):
        raise TypeError(f"contact must be a KelvinVoigtFit or a HuntCrossleyFit, got {contact!r}")
    level = _confidence(confidence)
    T = _uniform_tick(t)
    g = _Grid(x, xd, T)
    notes = []
    if isinstance(contact, KelvinVoigtFit):
        kv = (contact.ke, max(contact.be, 0.0), contact.surface)
        tau = None
        for _ in range(2):
            xs0 = kv[2]
            prof = _Profile(g, _kv_basis(g, xs0, kv), f, max_delay)
            d, tau, rss, by_d, taus, Rd = _search(prof, T, tau)
            rss, theta, A, rank = prof.solve(tau, d)
            if rank < 3:
                raise ValueError("the log does not determine k_e, b_e and the surface "
                                 "through the sensor (rank < 3)")  # fmt: skip
            Zp = prof.Z @ theta
            dtau = _tau_column(lambda tt, Zp=Zp, d=d, prof=prof:
                               g.filtered(Zp[:, None], tt)[prof.rows - d, 0], tau, T)  # fmt: skip
            fit = _kv_from(theta, A, rss, prof.rows.size, xs0, dtau)
            kv = (fit.ke, fit.be, fit.surface)
    else:
        hc = contact
        tau = None
        for _ in range(2):
            prof = _Profile(g, _hc_basis(g, (hc.k, hc.n, hc.lam, hc.surface)), f, max_delay)
            d, tau, rss, by_d, taus, Rd = _search(prof, T, tau)
            hc = _hc_through(g, f, prof.rows, d, tau, hc)
        fit = hc
    tau_iv = _tau_interval(prof, d, tau, rss, taus, Rd, level)
    from scipy.stats import chi2

    s2 = rss / (prof.rows.size - prof.Z.shape[1] - 1)
    others = [r for i, r in enumerate(by_d) if i != d]
    determined = bool(not others or min(others) - rss > chi2.ppf(level, 1) * s2)
    if not determined:
        notes.append("the delay is not determined: the next best delay fits within the "
                     f"{level:g} test (a log without a sharp transient)")  # fmt: skip
    if tau_iv[1] == math.inf and tau > 0.0:
        notes.append("the filter's time constant has no upper limit within 200 ticks")
    if d == max_delay and max_delay > 0:
        notes.append(f"the delay is the largest tried (max_delay = {max_delay}): try more")
    return SensorFit(T, d, float(tau), tau_iv, level, tuple(float(v) for v in by_d),
                     float(rss), int(prof.rows.size), determined, fit, tuple(notes))  # fmt: skip


def hunt_crossley_through(t, f, x, xd, sensor: SensorFit,
                          start: HuntCrossleyFit) -> HuntCrossleyFit:  # fmt: skip
    """Hunt–Crossley refitted through a fitted sensor (its delay and filter held).

    The rows are those of the sensor's fit (from its ``max_delay`` on), so the
    residual sum and AIC compare with its Kelvin–Voigt fit's.

    Parameters
    ----------
    t, f, x, xd : numpy.ndarray
        The log, as :func:`fit_sensor`'s.
    sensor : SensorFit
        The sensor.
    start : HuntCrossleyFit
        The start (the fit on the measured force).

    Returns
    -------
    HuntCrossleyFit
    """
    g = _Grid(np.asarray(x, float), np.asarray(xd, float), sensor.T)
    f = np.asarray(f, float)
    rows = np.arange(f.size - sensor.rows, f.size)
    return _hc_through(g, f, rows, sensor.delay_samples, sensor.tau, start)
