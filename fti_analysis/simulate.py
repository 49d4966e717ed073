"""Sampled-data simulation of the controlled arm in contact: the loop, its result, metrics.

The controller runs every ``T`` seconds and its torque is held between samples (zero
order hold).  Between samples the true plant, Eq. (1)
``D q'' + h + tau_f = tau - J^T F_e``, is integrated by classical fourth-order
Runge-Kutta with ``n_sub`` fixed substeps per period.  Two non-smooth parts get
special care:

* **Coulomb friction** ``c sgn(q')``: the friction torque is fixed for each substep
  by a stick/slip test at its start.  A joint that is at rest, or whose velocity
  would change sign during the substep, is tested for sticking: the friction torque
  that brings its velocity to zero at the end of the substep is computed from the
  coupled dynamics; if it is within ``+-c`` the joint sticks, otherwise it slips with
  friction ``c`` opposing the net torque.  Velocity sign changes are thus resolved
  to within one substep, with no regularisation stiffness.
* **Contact** starting or ending inside a step: the contact force
  ``ke max(0, x - xe(z))`` is evaluated at every Runge-Kutta stage; with the default
  substeps its kink costs less than the tolerance that the convergence test
  (``tests/test_simulate.py``) checks against a run with 8 times finer substeps.

A run that diverges (NaN, joint speed or contact force beyond sane bounds, a joint
limit) stops at the first bad sample; the result says when and why, or
:class:`SimulationDiverged` is raised on request.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._fastarm import inv3, raw_functions, solve3
from ._validation import as_callback, as_count, as_finite, as_positive

if TYPE_CHECKING:
    from .arm import Arm
    from .controllers import ForceTrackingController
    from .environment import Environment

__all__ = ["SimulationResult", "SimulationDiverged", "simulate", "force_metrics"]

#: Divergence bounds: joint speed (rad/s) and contact force (N) beyond which a run stops.
QD_MAX = 20.0
FE_MAX = 5_000.0


class SimulationDiverged(RuntimeError):
    """Raised by :func:`simulate` with ``raise_on_divergence=True`` when a run diverges."""

    def __init__(self, t: float, reason: str) -> None:
        super().__init__(f"simulation diverged at t = {t:.4f} s: {reason}")
        self.t = t
        self.reason = reason


@dataclass
class SimulationResult:
    """One simulation run, sampled at the controller period.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times (s).
    q, qd : numpy.ndarray, shape (N, 3)
        Joint angles (rad) and velocities (rad/s).
    X, Xd : numpy.ndarray, shape (N, 3)
        Tool position (m) and velocity (m/s) in the base frame.
    fe, fd : numpy.ndarray, shape (N,)
        Measured and desired contact force along x (N).
    omega : numpy.ndarray, shape (N,)
        Adaptive term Omega of Eqs. (16)/(17) (m/s).
    contact : numpy.ndarray of bool, shape (N,)
        Contact flag (fe > 0) at each sample.
    tau : numpy.ndarray, shape (N, 3)
        Joint torque applied over the period starting at each sample (N m).
    xe, xe_est : numpy.ndarray, shape (N,)
        Surface position at the tool's z and the controller's estimate x_e' (m).
    params : dict
        The parameters of the run (scenario name, periods, gains, ...).
    diverged : bool
        True when the run stopped early; ``t_diverged`` and ``reason`` say when/why.
    metrics : dict
        Filled by the caller (see :func:`force_metrics`).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    X: np.ndarray
    Xd: np.ndarray
    fe: np.ndarray
    fd: np.ndarray
    omega: np.ndarray
    contact: np.ndarray
    tau: np.ndarray
    xe: np.ndarray
    xe_est: np.ndarray
    params: dict
    diverged: bool = False
    t_diverged: float | None = None
    reason: str | None = None
    metrics: dict = field(default_factory=dict)


def _solve_small(M: list, v: list) -> list:
    """Solve an n x n system, n <= 3, given as nested lists (Cramer / adjugate)."""
    n = len(v)
    if n == 1:
        return [v[0] / M[0][0]]
    if n == 2:
        (a, b), (c, d) = M
        det = a * d - b * c
        return [(d * v[0] - b * v[1]) / det, (a * v[1] - c * v[0]) / det]
    return list(solve3([x for row in M for x in row], v))


def _coulomb(A, r, qd, c: float, hs: float) -> tuple[float, float, float]:
    """Coulomb torque for one substep: slip where moving, stick where the joint stops.

    ``A`` is D^{-1} (9 row-major floats), ``r`` the torque balance without Coulomb
    friction, so that ``q'' = A (r - f)``.
    """
    f = [c * ((v > 0.0) - (v < 0.0)) for v in qd]
    if c == 0.0:
        return tuple(f)
    w = [r[i] - f[i] for i in range(3)]
    a = [A[3 * i] * w[0] + A[3 * i + 1] * w[1] + A[3 * i + 2] * w[2] for i in range(3)]
    S = [i for i in range(3) if qd[i] == 0.0 or (qd[i] + hs * a[i]) * qd[i] <= 0.0]
    if not S:
        return tuple(f)
    Ar = [A[3 * i] * r[0] + A[3 * i + 1] * r[1] + A[3 * i + 2] * r[2] for i in range(3)]
    while S:
        # choose f_S so that q''_S = -q'_S / hs: the joints in S stop at the substep end
        N = [i for i in range(3) if i not in S]
        rhs = [Ar[i] + qd[i] / hs - sum(A[3 * i + j] * f[j] for j in N) for i in S]
        fS = _solve_small([[A[3 * i + j] for j in S] for i in S], rhs)
        over = [n for n in range(len(S)) if abs(fS[n]) > c]
        if not over:
            for n, i in enumerate(S):
                f[i] = fS[n]
            break
        for n in over:
            f[S[n]] = math.copysign(c, fS[n])
        S = [S[n] for n in range(len(S)) if n not in over]
    return tuple(f)


class _Plant:
    """The true plant's right-hand side in tuples of floats."""

    def __init__(self, plant, env) -> None:
        self.terms, self.fkine = raw_functions(plant)
        self.force = env.force
        self.c = float(plant.coulomb)
        self.v = float(plant.viscous)

    def balance(self, t, q, qd, tau):
        """(D^{-1}, r): q'' = D^{-1}(r - f_coulomb), r = tau - h - v q' - J^T F_e."""
        r = self.terms(q, qd)
        fe = self.force(t, self.fkine(q))
        v = self.v
        bal = (
            tau[0] - r[9] - v * qd[0] - r[12] * fe,
            tau[1] - r[10] - v * qd[1] - r[13] * fe,
            tau[2] - r[11] - v * qd[2] - r[14] * fe,
        )
        return inv3(r[:9]), bal

    def accel(self, t, q, qd, tau, f):
        A, r = self.balance(t, q, qd, tau)
        w0, w1, w2 = r[0] - f[0], r[1] - f[1], r[2] - f[2]
        return (
            A[0] * w0 + A[1] * w1 + A[2] * w2,
            A[3] * w0 + A[4] * w1 + A[5] * w2,
            A[6] * w0 + A[7] * w1 + A[8] * w2,
        )

    def period(self, t, q, qd, tau, T, n_sub):
        """Integrate over one control period with the torque held (RK4, n_sub substeps)."""
        hs = T / n_sub
        h2, h6 = 0.5 * hs, hs / 6.0
        for i in range(n_sub):
            ts = t + i * hs
            A, r = self.balance(ts, q, qd, tau)
            f = _coulomb(A, r, qd, self.c, hs)
            w0, w1, w2 = r[0] - f[0], r[1] - f[1], r[2] - f[2]
            a1 = (
                A[0] * w0 + A[1] * w1 + A[2] * w2,
                A[3] * w0 + A[4] * w1 + A[5] * w2,
                A[6] * w0 + A[7] * w1 + A[8] * w2,
            )
            v1 = qd
            q2 = (q[0] + h2 * v1[0], q[1] + h2 * v1[1], q[2] + h2 * v1[2])
            v2 = (qd[0] + h2 * a1[0], qd[1] + h2 * a1[1], qd[2] + h2 * a1[2])
            a2 = self.accel(ts + h2, q2, v2, tau, f)
            q3 = (q[0] + h2 * v2[0], q[1] + h2 * v2[1], q[2] + h2 * v2[2])
            v3 = (qd[0] + h2 * a2[0], qd[1] + h2 * a2[1], qd[2] + h2 * a2[2])
            a3 = self.accel(ts + h2, q3, v3, tau, f)
            q4 = (q[0] + hs * v3[0], q[1] + hs * v3[1], q[2] + hs * v3[2])
            v4 = (qd[0] + hs * a3[0], qd[1] + hs * a3[1], qd[2] + hs * a3[2])
            a4 = self.accel(ts + hs, q4, v4, tau, f)
            q = tuple(q[j] + h6 * (v1[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]) for j in range(3))
            qd = tuple(qd[j] + h6 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]) for j in range(3))
        return q, qd


def _vec3(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a finite float array of shape (3,), or ValueError naming ``name``."""
    arr = as_finite(name, value)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have 3 entries (one per joint), got {value!r}")
    return arr


def simulate(
    plant: Arm,
    controller: ForceTrackingController,
    env: Environment,
    q0: ArrayLike,
    duration: float,
    n_sub: int = 1,
    tau0: ArrayLike | None = None,
    params: dict | None = None,
    raise_on_divergence: bool = False,
    progress=None,
) -> SimulationResult:
    """Run the sampled-data loop of Fig. 1 from rest at ``q0`` for ``duration`` seconds.

    Parameters
    ----------
    plant : fti_analysis.arm.Arm
        The true arm (``true_arm()``); any object with ``terms``, ``fkine``,
        ``gravity``, ``qlim``, ``coulomb`` and ``viscous`` will do.
    controller : fti_analysis.controllers.ForceTrackingController
        Called once per period ``controller.T`` (any object with ``T``, ``reset``,
        ``step``, ``reference``, ``fd``, ``omega``, ``contact`` and ``Xd``).
    env : fti_analysis.environment.Environment
        Wall and stiffness schedule.
    q0 : array_like, shape (3,)
        Initial joint angles (rad), finite and within ``plant.qlim``; the arm starts
        at rest.
    duration : float
        Simulated time (s).
    n_sub : int
        Runge-Kutta substeps per control period, >= 1.
    tau0 : array_like, shape (3,), optional
        Torque applied before t = 0 (the time-delay controller's memory), finite;
        default: the plant's gravity torque at ``q0`` (the arm was held at rest).
    params : dict, optional
        Stored in the result.
    raise_on_divergence : bool
        Raise :class:`SimulationDiverged` instead of returning a truncated result.
    progress : callable, optional
        Called as ``progress(t, duration)`` after every control period (for a
        progress bar; it may raise to stop the run).

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationDiverged
        Only with ``raise_on_divergence=True``.
    ValueError
        For a non-positive duration, a bad ``n_sub``, a ``q0`` or ``tau0`` that is not a
        finite 3-vector, or a ``q0`` outside the joint limits.
    TypeError
        For a non-integer ``n_sub`` or non-numeric ``q0``/``tau0``.
    """
    duration = float(as_positive("duration", duration))
    n_sub = as_count("n_sub", n_sub, 1)
    as_callback("progress", progress)
    q0 = _vec3("q0", q0)
    qlo, qhi = np.asarray(plant.qlim, dtype=float).T.tolist()
    for j in range(3):
        if not qlo[j] <= q0[j] <= qhi[j]:
            raise ValueError(
                f"q0 must lie within the joint limits: joint {j + 1} at {q0[j]!r} rad "
                f"is outside [{qlo[j]!r}, {qhi[j]!r}]"
            )
    T = controller.T
    n = int(round(duration / T)) + 1
    q = tuple(float(v) for v in q0)
    qd = (0.0, 0.0, 0.0)
    if tau0 is None:
        tau0 = plant.gravity(np.array(q))
    else:
        tau0 = _vec3("tau0", tau0)
    controller.reset(tau0, qd)
    rhs = _Plant(plant, env)
    xe_of = env.wall.xe
    rec: list[tuple] = []
    reason = None
    t_div = None
    for k in range(n):
        t = k * T
        X = rhs.fkine(q)
        fe = env.force(t, X)
        if not all(math.isfinite(v) for v in (*q, *qd)):
            reason = "state is not finite (NaN or infinity)"
        elif max(abs(v) for v in qd) > QD_MAX:
            reason = f"joint speed {max(abs(v) for v in qd):.3g} rad/s exceeds {QD_MAX:g} rad/s"
        elif fe > FE_MAX:
            reason = f"contact force {fe:.4g} N exceeds {FE_MAX:g} N"
        else:
            for j in range(3):
                if not qlo[j] <= q[j] <= qhi[j]:
                    reason = f"joint {j + 1} left its limits ({q[j]:.4f} rad)"
                    break
        if reason is not None:
            t_div = t
            break
        tau = controller.step(t, q, qd, fe)
        rec.append(
            (
                t,
                *q,
                *qd,
                *X,
                *controller.Xd,
                fe,
                controller.fd,
                controller.omega,
                float(controller.contact),
                *tau,
                xe_of(X[2]),
            )
        )
        if progress is not None:
            progress(t, duration)
        if k < n - 1:
            q, qd = rhs.period(t, q, qd, tau, T, n_sub)
    if reason is not None and raise_on_divergence:
        raise SimulationDiverged(t_div, reason)
    a = np.array(rec, dtype=float).reshape(-1, 21)
    return SimulationResult(
        t=a[:, 0],
        q=a[:, 1:4],
        qd=a[:, 4:7],
        X=a[:, 7:10],
        Xd=a[:, 10:13],
        fe=a[:, 13],
        fd=a[:, 14],
        omega=a[:, 15],
        contact=a[:, 16] > 0.5,
        tau=a[:, 17:20],
        xe=a[:, 20],
        xe_est=np.full(len(a), controller.reference.xe_est),
        params=dict(params or {}),
        diverged=reason is not None,
        t_diverged=t_div,
        reason=reason,
    )


def force_metrics(
    res: SimulationResult,
    settle: float = 0.5,
    band: float = 2.0,
    windows: dict[str, tuple[float, float]] | None = None,
) -> dict[str, float]:
    """Force-tracking metrics of a run.

    Parameters
    ----------
    res : SimulationResult
    settle : float
        Time after first contact after which the error counts as steady (s).
    band : float
        Error band (N) for the settling time.
    windows : dict, optional
        Named time windows ``(t0, t1)``; for each, ``max_dev_<name>`` (largest
        ``|fd - fe|``), ``mean_err_<name>`` (mean of ``fd - fe``), ``osc_<name>``
        (half the peak-to-peak of the error) and ``rms_<name>`` are reported.

    Returns
    -------
    dict
        ``t_contact`` (first contact, s), ``overshoot`` (peak ``fe - fd`` in the
        first 0.5 s of contact, N), ``settling_time`` (time after contact until the
        error stays within ``band``, s), ``rms_error`` (RMS of ``fd - fe`` from
        ``t_contact + settle`` on, N), ``max_error`` (largest ``|fd - fe|`` there),
        ``contact_losses`` (how often contact was lost after first contact), plus the
        window metrics.  NaN where undefined (no contact).
    """
    out: dict[str, float] = {}
    t, err = res.t, res.fd - res.fe
    idx = np.nonzero(res.contact)[0]
    if idx.size == 0:
        out.update(
            t_contact=math.nan,
            overshoot=math.nan,
            settling_time=math.nan,
            rms_error=math.nan,
            max_error=math.nan,
            contact_losses=math.nan,
        )
    else:
        tc = float(t[idx[0]])
        out["t_contact"] = tc
        w = (t >= tc) & (t < tc + 0.5)
        out["overshoot"] = float(np.max(res.fe[w] - res.fd[w]))
        outside = np.nonzero((t >= tc) & (np.abs(err) > band))[0]
        out["settling_time"] = float(t[outside[-1]] - tc) if outside.size else 0.0
        s = t >= tc + settle
        out["rms_error"] = float(np.sqrt(np.mean(err[s] ** 2))) if s.any() else math.nan
        out["max_error"] = float(np.max(np.abs(err[s]))) if s.any() else math.nan
        c = res.contact[idx[0] :].astype(int)
        out["contact_losses"] = float(np.sum(np.diff(c) < 0))
    for name, (t0, t1) in (windows or {}).items():
        w = (t >= t0) & (t < t1)
        if not w.any():
            for key in ("max_dev", "mean_err", "osc", "rms"):
                out[f"{key}_{name}"] = math.nan
            continue
        e = err[w]
        out[f"max_dev_{name}"] = float(np.max(np.abs(e)))
        out[f"mean_err_{name}"] = float(np.mean(e))
        out[f"osc_{name}"] = float(0.5 * (np.max(e) - np.min(e)))
        out[f"rms_{name}"] = float(np.sqrt(np.mean(e**2)))
    if res.diverged:
        out["t_diverged"] = float(res.t_diverged)
    return out
