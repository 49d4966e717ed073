"""Sampled-data simulation of the six-axis arm on a surface, read through a force sensor.

The same loop as :mod:`fti_analysis.simulate` (Fig. 1), for the experiments of
Sec. VIII: the controller runs every ``T`` seconds, its torque is held (zero-order
hold) and the true six-axis plant ``D q'' + h + tau_f = tau - J^T F`` (Eq. (1), with
``F`` the force the probe tip exerts on the surface) is integrated by classical
fourth-order Runge-Kutta with ``n_sub`` fixed substeps per period.

* Coulomb friction (joint-side, per joint) is resolved exactly as in the three-link
  simulator: a stick/slip test at the start of each substep fixes the friction torque
  for that substep, with the sticking set found from the coupled dynamics.
* The surface force is evaluated at every Runge-Kutta stage at the probe tip.
* The force sensor is driven between samples: after each substep its filter advances
  with the substep's Runge-Kutta-weighted mean force ``(F1 + 2 F2 + 2 F3 + F4) / 6``;
  at each control instant the controller gets ``sensor.read()`` (delay, noise,
  quantisation as the sensor model says).

A run that diverges (non-finite state, joint speed or force beyond sane bounds, a
joint limit, a singular Jacobian in the controller) stops at the first bad sample and
the result says when and why (:class:`~fti_analysis.simulate.SimulationDiverged` on
request).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._smalllinalg import cho_inverse, cho_solve, cholesky, matvec, solve
from ._validation import as_count, as_finite, as_nonnegative, as_positive
from .simulate import SimulationDiverged

if TYPE_CHECKING:
    from .arm6 import Arm6
    from .controller6 import SixAxisController
    from .sensor import ForceSensor
    from .surfaces import CurvedSheet, FlatSurface

__all__ = ["ExperimentResult", "simulate6", "experiment_metrics", "QD_MAX6", "F_MAX6"]

#: Divergence bounds: joint speed (rad/s) and contact force (N) beyond which a run stops.
QD_MAX6 = 20.0
F_MAX6 = 5_000.0


@dataclass
class ExperimentResult:
    """One six-axis run, sampled at the controller period.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times (s).
    q, qd, tau : numpy.ndarray, shape (N, 6)
        Joint angles (rad), velocities (rad/s), torque held over the next period (N m).
    X, Xr : numpy.ndarray, shape (N, 3)
        Probe-tip position and its reference (m), base frame (``Xr[:, 2]`` is the
        estimated surface height z_e').
    eo : numpy.ndarray, shape (N, 3)
        Orientation error of the controller (rad, small-angle), base frame.
    F, F_meas : numpy.ndarray, shape (N, 3)
        True force the tip exerts on the surface and the sensor's reading (N).
    f, f_true : numpy.ndarray, shape (N,)
        Measured and true pressing force ``-F_z`` (N): the paper's force axis with
        its sign flipped (the paper plots f_z = -f).
    fd : numpy.ndarray, shape (N,)
        Desired pressing force (N).
    omega : numpy.ndarray, shape (N,)
        Adaptive term Omega of (17) along u = -z (m/s).
    contact : numpy.ndarray of bool, shape (N,)
        The controller's contact flag.
    z_surface : numpy.ndarray, shape (N,)
        Surface height under the tip (m).
    params : dict
        The parameters of the run.
    diverged, t_diverged, reason
        Whether, when and why the run stopped early.
    metrics : dict
        Filled by the caller (see :func:`experiment_metrics`).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    X: np.ndarray
    Xr: np.ndarray
    eo: np.ndarray
    F: np.ndarray
    F_meas: np.ndarray
    f: np.ndarray
    f_true: np.ndarray
    fd: np.ndarray
    omega: np.ndarray
    contact: np.ndarray
    z_surface: np.ndarray
    params: dict
    diverged: bool = False
    t_diverged: float | None = None
    reason: str | None = None
    metrics: dict = field(default_factory=dict)


def _coulomb(A: list, r: list, qd: list, c: tuple, hs: float) -> list:
    """Coulomb torque for one substep (n joints): slip where moving, stick where it stops.

    ``A`` is D^{-1} (row major), ``r`` the torque balance without Coulomb friction, so
    that ``q'' = A (r - f)``; the n-joint form of ``fti_analysis.simulate._coulomb``, in
    plain floats (``fti_analysis._smalllinalg``: the same bits on every machine).
    """
    n = len(qd)
    f = [c[i] * ((qd[i] > 0.0) - (qd[i] < 0.0)) for i in range(n)]
    a = matvec(A, [r[i] - f[i] for i in range(n)], n)
    S = [
        i for i in range(n) if c[i] != 0.0 and (qd[i] == 0.0 or (qd[i] + hs * a[i]) * qd[i] <= 0.0)
    ]
    if not S:
        return f
    Ar = matvec(A, r, n)
    while S:
        # choose f_S so that q''_S = -q'_S / hs: the joints in S stop at the substep end
        N = [j for j in range(n) if j not in S]
        rhs = [Ar[i] + qd[i] / hs - sum(A[i * n + j] * f[j] for j in N) for i in S]
        ns = len(S)
        fS = solve([A[i * n + j] for i in S for j in S], rhs, ns)
        over = [k for k in range(ns) if abs(fS[k]) > c[S[k]]]
        if not over:
            for k, i in enumerate(S):
                f[i] = fS[k]
            break
        for k in over:
            f[S[k]] = math.copysign(c[S[k]], fS[k])
        S = [S[k] for k in range(ns) if k not in over]
    return f


class _Plant6:
    """The true plant's right-hand side with the surface force at the probe tip.

    Plain-float arithmetic in a fixed order throughout (no BLAS or LAPACK call), so that
    a run gives the same floats whatever OpenBLAS kernel the machine selects.
    """

    def __init__(self, plant, surface) -> None:
        self.terms, self.kin = plant.unchecked_functions()
        self.contact = surface.fast()
        self.c = tuple(float(v) for v in np.ravel(plant.coulomb))
        self.v = tuple(float(v) for v in np.ravel(plant.viscous))
        self.has_coulomb = any(v != 0.0 for v in self.c)

    def _tip(self, q, qd):
        """Tip position, tip velocity and the rows J_v of the TCP Jacobian (floats)."""
        p, _, J, _ = self.kin(q, qd)
        v = tuple(sum(J[6 * i + j] * qd[j] for j in range(6)) for i in range(3))
        return p, v, J

    def force(self, q, qd) -> tuple[np.ndarray, np.ndarray]:
        """(F, tip position): force the tip exerts on the surface, and where the tip is."""
        p, v, _ = self._tip(list(q), list(qd))
        return np.array(self.contact(p[0], p[1], p[2], v[0], v[1], v[2])), np.array(p)

    def balance(self, q: list, qd: list, tau: list):
        """(D, r, F): D q'' = r - f_coulomb, r = tau - h - v q' - J_v^T F (floats)."""
        D, h = self.terms(q, qd)
        p, v, J = self._tip(q, qd)
        F = self.contact(p[0], p[1], p[2], v[0], v[1], v[2])
        vv = self.v
        r = [tau[j] - h[j] - vv[j] * qd[j] for j in range(6)]
        if F[0] != 0.0 or F[1] != 0.0 or F[2] != 0.0:
            r = [r[j] - (J[j] * F[0] + J[6 + j] * F[1] + J[12 + j] * F[2]) for j in range(6)]
        return D, r, F

    def period(self, q, qd, tau, T, n_sub, sensor):
        """One control period with the torque held: RK4, ``n_sub`` substeps."""
        hs = T / n_sub
        h2, h6 = 0.5 * hs, hs / 6.0
        q, qd, tau = [float(v) for v in q], [float(v) for v in qd], [float(v) for v in tau]
        R6 = range(6)
        for _ in range(n_sub):
            D, r, F1 = self.balance(q, qd, tau)
            L = cholesky(D, 6)
            if self.has_coulomb:
                f = _coulomb(cho_inverse(L, 6), r, qd, self.c, hs)
            else:
                f = [0.0] * 6
            a1 = cho_solve(L, [r[j] - f[j] for j in R6], 6)
            v1 = qd
            q2 = [q[j] + h2 * v1[j] for j in R6]
            v2 = [qd[j] + h2 * a1[j] for j in R6]
            D, r, F2 = self.balance(q2, v2, tau)
            a2 = cho_solve(cholesky(D, 6), [r[j] - f[j] for j in R6], 6)
            q3 = [q[j] + h2 * v2[j] for j in R6]
            v3 = [qd[j] + h2 * a2[j] for j in R6]
            D, r, F3 = self.balance(q3, v3, tau)
            a3 = cho_solve(cholesky(D, 6), [r[j] - f[j] for j in R6], 6)
            q4 = [q[j] + hs * v3[j] for j in R6]
            v4 = [qd[j] + hs * a3[j] for j in R6]
            D, r, F4 = self.balance(q4, v4, tau)
            a4 = cho_solve(cholesky(D, 6), [r[j] - f[j] for j in R6], 6)
            q = [q[j] + h6 * (v1[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]) for j in R6]
            qd = [qd[j] + h6 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]) for j in R6]
            Fm = tuple((F1[i] + 2.0 * F2[i] + 2.0 * F3[i] + F4[i]) / 6.0 for i in range(3))
            sensor.advance(Fm, hs)
        return np.array(q), np.array(qd)


def _vec6(name: str, value: ArrayLike) -> np.ndarray:
    arr = as_finite(name, value)
    if arr.shape != (6,):
        raise ValueError(f"{name} must have 6 entries (one per joint), got {value!r}")
    return arr


def simulate6(
    plant: Arm6,
    controller: SixAxisController,
    surface: FlatSurface | CurvedSheet,
    sensor: ForceSensor,
    q0: ArrayLike,
    duration: float,
    n_sub: int = 8,
    tau0: ArrayLike | None = None,
    params: dict | None = None,
    raise_on_divergence: bool = False,
) -> ExperimentResult:
    """Run the six-axis loop from rest at ``q0`` for ``duration`` seconds.

    Parameters
    ----------
    plant : fti_analysis.arm6.Arm6
        The true arm (``true_arm6()``).
    controller : fti_analysis.controller6.SixAxisController
        Called once per period ``controller.T`` with the sensor's reading.
    surface : fti_analysis.surfaces.FlatSurface or CurvedSheet
        The environment (unknown to the controller).
    sensor : fti_analysis.sensor.ForceSensor
        The force sensor model; started afresh (its seed fixes the noise).
    q0 : array_like, shape (6,)
        Initial joint angles (rad) within ``plant.qlim``; the arm starts at rest.
    duration : float
        Simulated time (s), > 0.
    n_sub : int
        Runge-Kutta substeps per control period, >= 1 (default 8: with Coulomb
        friction the joints' break-away needs them, see ``experiments.Experiment``).
    tau0 : array_like, shape (6,), optional
        Torque before t = 0 (the time-delay controller's memory); default the plant's
        gravity torque at ``q0``.
    params : dict, optional
        Stored in the result.
    raise_on_divergence : bool
        Raise :class:`~fti_analysis.simulate.SimulationDiverged` instead of returning
        a truncated result.

    Returns
    -------
    ExperimentResult

    Raises
    ------
    ValueError
        For a non-positive duration, a bad ``n_sub``, a ``q0``/``tau0`` that is not a
        finite 6-vector, or ``q0`` outside the joint limits.
    SimulationDiverged
        Only with ``raise_on_divergence=True``.
    """
    duration = float(as_positive("duration", duration))
    n_sub = as_count("n_sub", n_sub, 1)
    q = _vec6("q0", q0)
    qlim = np.asarray(plant.qlim, dtype=float)
    bad = np.nonzero((q < qlim[:, 0]) | (q > qlim[:, 1]))[0]
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"q0 must lie within the joint limits: joint {j + 1} at {q[j]!r} rad is outside "
            f"[{qlim[j, 0]!r}, {qlim[j, 1]!r}]"
        )
    qd = np.zeros(6)
    tau0 = plant.gravity(q) if tau0 is None else _vec6("tau0", tau0)
    T = controller.T
    n = int(round(duration / T)) + 1
    rhs = _Plant6(plant, surface)
    F0, _ = rhs.force(q, qd)
    state = sensor.start(tuple(F0.tolist()), T)
    controller.reset(tau0, qd)
    rec: list[tuple] = []
    reason = None
    t_div = None
    for k in range(n):
        t = k * T
        F, p = rhs.force(q, qd)
        Fm = state.read()
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            reason = "state is not finite (NaN or infinity)"
        elif np.max(np.abs(qd)) > QD_MAX6:
            reason = f"joint speed {np.max(np.abs(qd)):.3g} rad/s exceeds {QD_MAX6:g} rad/s"
        elif np.linalg.norm(F) > F_MAX6:
            reason = f"contact force {np.linalg.norm(F):.4g} N exceeds {F_MAX6:g} N"
        else:
            bad = np.nonzero((q < qlim[:, 0]) | (q > qlim[:, 1]))[0]
            if bad.size:
                j = int(bad[0])
                reason = f"joint {j + 1} left its limits ({q[j]:.4f} rad)"
        if reason is None:
            try:
                tau = np.array(controller.step(t, q.tolist(), qd.tolist(), Fm))
            except (np.linalg.LinAlgError, FloatingPointError) as exc:
                reason = f"controller failed: {exc}"
        if reason is not None:
            t_div = t
            break
        Xr = controller.reference.floats(t)[0]
        rec.append(
            (
                t,
                *q,
                *qd,
                *tau,
                *p,
                *Xr,
                *controller.eo,
                *F,
                *Fm,
                controller.fd,
                controller.omega,
                float(controller.contact),
                surface.height(p[0], p[1]),
            )
        )
        if k < n - 1:
            try:
                q, qd = rhs.period(q, qd, tau, T, n_sub, state)
            except (ValueError, ZeroDivisionError, OverflowError) as exc:
                # the plant's inertia is no longer positive definite (a non-finite
                # state within the period): stop at the next sample and say why
                reason = f"plant integration failed in the period after t = {t:.4f} s: {exc}"
                t_div = t + T
                break
    if reason is not None and raise_on_divergence:
        raise SimulationDiverged(t_div, reason)
    a = np.array(rec, dtype=float).reshape(-1, 38)
    return ExperimentResult(
        t=a[:, 0],
        q=a[:, 1:7],
        qd=a[:, 7:13],
        tau=a[:, 13:19],
        X=a[:, 19:22],
        Xr=a[:, 22:25],
        eo=a[:, 25:28],
        F=a[:, 28:31],
        F_meas=a[:, 31:34],
        f=-a[:, 33],
        f_true=-a[:, 30],
        fd=a[:, 34],
        omega=a[:, 35],
        contact=a[:, 36] > 0.5,
        z_surface=a[:, 37],
        params=dict(params or {}),
        diverged=reason is not None,
        t_diverged=t_div,
        reason=reason,
    )


def experiment_metrics(
    res: ExperimentResult,
    t_move: float,
    t_end: float,
    band: float = 0.05,
    peak_window: float = 1.0,
    hold_in_band: float = 0.5,
) -> dict[str, float]:
    """The numbers Sec. VIII reports, measured on a run's sensor reading ``f``.

    Parameters
    ----------
    res : ExperimentResult
    t_move, t_end : float
        Start and end of the traverse (s).
    band : float
        Settling band, a fraction of f_d (default 5 %).
    peak_window : float
        Window after first contact in which the impact peak is taken (s), > 0.
    hold_in_band : float
        How long (s), >= 0, the force must have stayed inside the band before the
        traverse starts for the run to count as settled.

    Returns
    -------
    dict
        ``t_contact`` (s); ``overshoot_pct`` = 100 (peak f - f_d) / f_d within
        ``peak_window`` of contact (the paper: "approximately 60%"); ``settling_time``
        (s from contact to the first sample after which |f - f_d| stays within
        ``band`` f_d until the traverse starts; the paper: "approximately 2 s"),
        ``settled`` (1.0 when that sample is at least ``hold_in_band`` before
        ``t_move``); ``band_motion_pct`` = 100 max |f - f_d| / f_d during the traverse
        (the paper: "within +-20%"); ``rms_motion`` (N); ``contact_losses`` after first
        contact; NaN where undefined.

    Raises
    ------
    ValueError
        For ``band`` outside (0, 1), a non-positive ``peak_window``, a negative
        ``hold_in_band``, ``t_end < t_move`` or a desired force that is not positive
        at first contact.
    """
    band = float(as_positive("band", band))
    if band >= 1.0:
        raise ValueError(f"band must be a fraction of f_d in (0, 1), got {band!r}")
    peak_window = float(as_positive("peak_window", peak_window))
    hold_in_band = float(as_nonnegative("hold_in_band", hold_in_band))
    t_move = float(as_finite("t_move", t_move))
    t_end = float(as_finite("t_end", t_end))
    if t_end < t_move:
        raise ValueError(f"t_end must not be before t_move, got t_move={t_move!r}, t_end={t_end!r}")
    out: dict[str, float] = {}
    t, f, fd = res.t, res.f, res.fd
    idx = np.nonzero(res.contact)[0]
    nan = math.nan
    if idx.size == 0:
        return dict(
            t_contact=nan,
            overshoot_pct=nan,
            settling_time=nan,
            settled=nan,
            band_motion_pct=nan,
            rms_motion=nan,
            contact_losses=nan,
        )
    tc = float(t[idx[0]])
    fd0 = float(fd[idx[0]])
    if not fd0 > 0.0:
        raise ValueError(f"the desired force at first contact must be positive, got {fd0!r}")
    out["t_contact"] = tc
    w = (t >= tc) & (t <= tc + peak_window)
    out["overshoot_pct"] = float(100.0 * (np.max(f[w]) - fd0) / fd0)
    hold = (t >= tc) & (t < t_move)
    outside = np.nonzero(hold & (np.abs(f - fd) > band * fd0))[0]
    if outside.size and outside[-1] + 1 >= t.size:  # never back inside: the run stopped out
        back = math.inf  # of the band (a diverged run ends there)
    else:
        back = float(t[outside[-1] + 1]) if outside.size else tc  # first sample back inside
    out["settling_time"] = back - tc if math.isfinite(back) else nan
    # a run that stopped before the traverse has not shown that it stays in the band
    ended_early = bool(res.diverged) and float(t[-1]) < t_move
    out["settled"] = float(back <= t_move - hold_in_band and not ended_early)
    m = (t >= t_move) & (t <= t_end)
    if m.any():
        e = f[m] - fd[m]
        out["band_motion_pct"] = float(100.0 * np.max(np.abs(e)) / fd0)
        out["rms_motion"] = float(np.sqrt(np.mean(e**2)))
    else:
        out["band_motion_pct"] = out["rms_motion"] = nan
    c = res.contact[idx[0] :].astype(int)
    out["contact_losses"] = float(np.sum(np.diff(c) < 0))
    if res.diverged:
        out["t_diverged"] = float(res.t_diverged)
    return out
