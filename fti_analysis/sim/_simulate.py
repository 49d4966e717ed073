"""simulate(): the sampled-data force loop for any serial arm, environment and sensor.

The loop of Fig. 1 for n joints:
the controller runs every ``T = controller.T`` seconds, its torque is held (zero-order
hold), and the true plant ``D q'' + h + tau_f = tau - J_v^T F`` (Eq. (1); ``F`` the
force the TCP exerts on the environment) is integrated by classical fourth-order
Runge-Kutta with ``n_sub`` fixed substeps per period, Coulomb friction resolved by a
stick/slip test at the start of each substep (:mod:`fti_analysis.sim._plant`).  The
environment's force is evaluated at every stage; a sensor
(:class:`fti_analysis.sensor.ForceSensor`) is driven at every substep with the
stage-weighted mean force and read once per period; without one the controller gets
the exact force at the sample.

A run that diverges (non-finite state, a joint speed or force beyond the bounds, a
joint limit, a controller failure, a failed integration) stops at the first bad
sample and the result says when and why.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_callback, as_count, as_finite, positive_float
from ..env import fast_force
from ._plant import Plant
from ._result import SimulationDiverged, SimulationResult

__all__ = ["simulate", "QD_MAX", "F_MAX", "MAX_SUBSTEPS", "BACKENDS", "CompiledFallbackWarning"]

#: Divergence bounds (defaults): joint speed (rad/s) and contact force (N).
QD_MAX = 20.0
F_MAX = 5_000.0
#: Most RK4 substeps a run may take (``max_substeps``): minutes of work on this
#: project's machine (a 6-s Sec. VII run takes 6 000, a 20-s Sec. VIII run 32 000).
MAX_SUBSTEPS = 2_000_000
#: The loops :func:`simulate` can run (``backend=``).
BACKENDS = ("python", "compiled", "auto")


def _joints(plant: object) -> int:
    n = getattr(plant, "n", None)
    if n is None:
        qlim = getattr(plant, "qlim", None)
        if qlim is None:
            raise TypeError(f"plant must have n or qlim (its number of joints), got {plant!r}")
        n = len(qlim)
    return int(n)


def _vec(name: str, value: ArrayLike, n: int) -> np.ndarray:
    arr = as_finite(name, value)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have {n} entries (one per joint), got shape {arr.shape}")
    return arr


def simulate(
    plant: object,
    controller: object,
    environment: object,
    q0: ArrayLike,
    duration: float,
    sensor: object | None = None,
    n_sub: int = 8,
    *,
    tau0: ArrayLike | None = None,
    params: dict | None = None,
    qd_max: float = QD_MAX,
    f_max: float = F_MAX,
    raise_on_divergence: bool = False,
    progress=None,
    record=None,
    max_substeps: int = MAX_SUBSTEPS,
    backend: str = "python",
) -> SimulationResult:
    """Run the force loop from rest at ``q0`` for ``duration`` seconds.

    Parameters
    ----------
    plant
        The true arm: ``unchecked_functions()`` (see
        :meth:`fti_analysis.robot.SerialArm.unchecked_functions`), ``n`` or ``qlim``,
        optionally ``qlim`` (joint limits), friction (``joint_friction`` or
        ``coulomb``/``viscous``) and ``gravity(q)``; a
        :class:`~fti_analysis.robot.SerialArm`.
    controller
        ``T``, ``n``, ``reset(tau0, qd0)``, ``step(t, q, qd, F) -> tau`` and the
        attributes ``fd``, ``omega``, ``contact`` (optionally ``direction``), e.g.
        :class:`fti_analysis.controller.ForceTrackingController`.
    environment
        ``force(t, p, v)`` (:class:`fti_analysis.env.Environment`).
    q0 : array_like, shape (n,)
        Initial joint angles (rad) within the plant's limits; the arm starts at rest.
    duration : float
        Simulated time (s), > 0.
    sensor : fti_analysis.sensor.ForceSensor, optional
        Started afresh (its seed fixes the noise); default ideal: the exact force at
        the sample, no delay.
    n_sub : int
        Runge-Kutta substeps per control period, >= 1 (default 8, as the Sec. VIII runs: with
        Coulomb friction the break-away needs them).
    tau0 : array_like, shape (n,), optional
        Torque before t = 0 (the time-delay memory); default ``plant.gravity(q0)``, or
        ``h(q0, 0)`` for a plant without ``gravity``.
    params : dict, optional
        Stored in the result.
    qd_max, f_max : float
        Divergence bounds on ``max |q'|`` (rad/s) and ``|F|`` (N), > 0.
    raise_on_divergence : bool
        Raise :class:`~fti_analysis.sim.SimulationDiverged` instead of returning
        the part that ran.
    progress : callable, optional
        Called as ``progress(t, duration)`` after every control period (for a
        progress bar; it may raise to stop the run).
    record : callable, optional
        Called as ``record(t, controller)`` after the controller's step at every
        sample; it returns a tuple of floats (the same length each time), kept as
        the result's ``extra`` (e.g. the reference, or an orientation error).
    max_substeps : int
        The most RK4 substeps, ``(duration / T) n_sub``, the run may take (default
        :data:`MAX_SUBSTEPS`): more is refused before anything runs.
    backend : {"python", "compiled", "auto"}
        ``"python"`` (default): this module's loop, the reference.  ``"compiled"``: the
        whole loop in C (:mod:`fti_analysis.sim._compiled`; the optional extra ``fast``
        and a C compiler), the same floats bit for bit; where the case is not covered
        (another law, environment or arm backend, a ``record`` that is not a
        :class:`RecordFields`) or cffi or the compiler is missing, a
        :class:`CompiledFallbackWarning` says why and the Python loop runs.  ``"auto"``:
        the compiled loop where it can run, else the Python loop without a warning
        (the Python loop where the environment variable ``FTI_ANALYSIS_SIM_BACKEND`` is
        ``python``: for a comparison, or to rule the compiled loop out).  A
        run the C stops (a divergence, a value Python would refuse) is made again by
        the Python loop, which gives the reference's reason.  The result's
        ``backend`` says which ran (and the compile, load and run times).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        A non-positive duration, a bad ``n_sub``, a ``q0``/``tau0`` of the wrong
        length or not finite, ``q0`` outside the limits, a controller for another
        number of joints, more work than ``max_substeps``.
    TypeError
        A plant, controller or environment without the interface.
    SimulationDiverged
        Only with ``raise_on_divergence=True``.

    Examples
    --------
    >>> from fti_analysis.controller import ApproachReference, ForceTrackingController
    >>> from fti_analysis.env import Wall
    >>> from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
    >>> from fti_analysis.paper.puma560 import LINKS6, Q_NOMINAL6
    >>> from fti_analysis.robot import SerialArm, Tool
    >>> arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)))
    >>> T0 = arm.fkine(Q_NOMINAL6)
    >>> wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.005), ke=1e5)   # 5 mm below the TCP
    >>> ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)
    >>> ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=20.0)
    >>> res = simulate(arm, ctrl, wall, Q_NOMINAL6, 1.5, n_sub=2)
    >>> res.diverged, round(float(res.f_press[-1]), 1)
    (False, 20.0)
    """
    inp = _check_inputs(
        plant, controller, environment, q0, duration, sensor, n_sub, tau0, qd_max, f_max,
        progress, record, max_substeps,
    )  # fmt: skip
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "auto" and os.environ.get("FTI_ANALYSIS_SIM_BACKEND") == "python":
        backend = "python"
    info = {"name": "python"}
    if backend != "python":
        reported = [-math.inf]  # the last sample the compiled loop reported to progress
        tracked = None
        if progress is not None:

            def tracked(t, d, _progress=progress):
                _progress(t, d)
                reported[0] = t

        out = _try_compiled(plant, controller, environment, sensor, inp, record, tracked,
                            backend)  # fmt: skip
        if isinstance(out, str):
            info["fallback"] = out
            if reported[0] > -math.inf:
                # the Python loop runs again from t = 0: progress sees each sample once
                t_last = reported[0]

                def progress(t, d, _progress=progress):  # noqa: F811
                    if t > t_last:
                        _progress(t, d)
        else:
            rows, extra, info = out
            return _assemble(rows, inp.n, inp.direction, None, None, params, extra, info)
    rhs, state, q, qd, lo, hi = _start(plant, controller, sensor, inp)
    rows, extra, reason, t_div = _run_periods(
        rhs, controller, state, inp, q, qd, lo, hi, record, progress
    )
    if reason is not None and raise_on_divergence:
        raise SimulationDiverged(t_div, reason)
    return _assemble(
        rows,
        inp.n,
        inp.direction,
        reason,
        t_div,
        params,
        None if record is None else extra,
        info,
    )


class CompiledFallbackWarning(UserWarning):
    """``simulate(..., backend="compiled")`` ran the pure-Python loop instead (why: the
    message)."""


def _try_compiled(plant, controller, environment, sensor, inp, record, progress, backend):
    """The compiled run's ``(rows, extra, info)``, or the sentence saying why the Python
    loop runs instead (warned for ``backend="compiled"`` where the case is not covered)."""
    from ._cbuild import CompiledUnavailable
    from ._compiled import run_compiled

    try:
        out = run_compiled(
            plant, controller, environment, sensor, inp, record, progress,
            lambda: _start(plant, controller, sensor, inp)[1],
        )  # fmt: skip
    except CompiledUnavailable as exc:
        why = str(exc)
        if backend == "compiled":
            warnings.warn(
                f"{why}; running the pure-Python simulator", CompiledFallbackWarning, stacklevel=3
            )
        return why
    if out is None:
        return "the compiled loop stopped (a divergence or a value it cannot decide as Python)"
    return out


@dataclass(frozen=True)
class _Inputs:
    """The arguments of :func:`simulate`, checked, with their defaults resolved."""

    duration: float
    n_sub: int
    qd_max: float
    f_max: float
    force: Callable  # the environment's fast force(t, p, v) (env.fast_force)
    n: int
    q0: np.ndarray
    qlim: np.ndarray  # (n, 2), +-inf where the plant has none
    tau0: np.ndarray
    T: float
    direction: tuple
    steps: int  # samples, t = 0 .. duration


def _check_inputs(
    plant, controller, environment, q0, duration, sensor, n_sub, tau0, qd_max, f_max,
    progress, record, max_substeps,
) -> _Inputs:  # fmt: skip
    """Validate the inputs of :func:`simulate` (in this order: the first bad one is
    reported) and resolve the defaults (the limits, ``tau0``); nothing runs yet."""
    duration = positive_float("duration", duration)
    n_sub = as_count("n_sub", n_sub, 1)
    qd_max = positive_float("qd_max", qd_max)
    f_max = positive_float("f_max", f_max)
    as_callback("progress", progress)
    as_callback("record", record)
    if not callable(getattr(plant, "unchecked_functions", None)):
        raise TypeError(f"plant must have unchecked_functions(), got {plant!r}")
    for attr in ("step", "reset"):
        if not callable(getattr(controller, attr, None)):
            raise TypeError(f"controller must have {attr}(), got {controller!r}")
    force = fast_force(environment)
    if sensor is not None and not callable(getattr(sensor, "start", None)):
        raise TypeError(f"sensor must be a ForceSensor (with start(f0, T)) or None, got {sensor!r}")
    n = _joints(plant)
    q = _vec("q0", q0, n)
    nc = getattr(controller, "n", n)
    if nc != n:
        raise ValueError(f"controller is for {nc} joints, the plant has {n}")
    qlim = getattr(plant, "qlim", None)
    qlim = np.full((n, 2), [-np.inf, np.inf]) if qlim is None else np.asarray(qlim, dtype=float)
    bad = np.nonzero((q < qlim[:, 0]) | (q > qlim[:, 1]))[0]
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"q0 must lie within the joint limits: joint {j + 1} at {q[j]!r} rad is outside "
            f"[{qlim[j, 0]!r}, {qlim[j, 1]!r}]"
        )
    if tau0 is None:
        if callable(getattr(plant, "gravity", None)):
            tau0 = np.asarray(plant.gravity(q), dtype=float)
        else:
            tau0 = np.array(plant.unchecked_functions()[0](q.tolist(), [0.0] * n)[1])
    tau0 = _vec("tau0", tau0, n)
    T = float(controller.T)
    direction = tuple(float(v) for v in getattr(controller, "direction", (0.0, 0.0, -1.0)))
    max_substeps = as_count("max_substeps", max_substeps, 1)
    work = duration / T * n_sub
    if not work <= max_substeps:
        raise ValueError(
            f"duration / T * n_sub = {work:.3g} RK4 substeps exceeds max_substeps = "
            f"{max_substeps} (duration={duration!r} s, controller T={T!r} s, n_sub={n_sub}); "
            "shorten the run or raise max_substeps"
        )
    steps = int(round(duration / T)) + 1
    return _Inputs(duration, n_sub, qd_max, f_max, force, n, q, qlim, tau0, T, direction, steps)


def _start(plant, controller, sensor, inp: _Inputs) -> tuple:
    """Set up the run at rest at ``q0``: the plant's right-hand side, the sensor started
    on the force at t = 0, the controller reset; ``(rhs, state, q, qd, lo, hi)``, the
    state and the joint limits as lists of floats."""
    n = inp.n
    rhs = Plant(plant, inp.force, n)
    q, qd = inp.q0.tolist(), [0.0] * n
    lo, hi = inp.qlim[:, 0].tolist(), inp.qlim[:, 1].tolist()
    F0, _ = rhs.force(0.0, q, qd)
    state = None if sensor is None else sensor.start(F0, inp.T)
    controller.reset(inp.tau0, qd)
    return rhs, state, q, qd, lo, hi


def _run_periods(rhs, controller, state, inp: _Inputs, q, qd, lo, hi, record, progress):
    """The loop: at every sample the divergence tests, the sensor's read, the
    controller's step and the recorded row, then one period of the plant.

    Returns ``(rows, extra, reason, t_diverged)``: the rows of :func:`_assemble` (one
    per sample that passed the tests), the ``record`` tuples, and why and when the run
    stopped (None, None when it ran to the end).  The whole loop is this one function,
    its names bound to locals: no call per period beyond the plant, the sensor, the
    controller and the callbacks.
    """
    T, n_sub, n, steps = inp.T, inp.n_sub, inp.n, inp.steps
    qd_max, f_max, duration = inp.qd_max, inp.f_max, inp.duration
    rec: list[tuple] = []
    extra: list[tuple] = []
    reason = None
    t_div = None
    isfinite = math.isfinite
    for k in range(steps):
        t = k * T
        F, p, start = rhs.sample(t, q, qd)
        if not (all(map(isfinite, q)) and all(map(isfinite, qd))):
            reason = "state is not finite (NaN or infinity)"
        elif max(map(abs, qd)) > qd_max:
            reason = f"joint speed {max(map(abs, qd)):.3g} rad/s exceeds {qd_max:g} rad/s"
        elif math.hypot(*F) > f_max:
            reason = f"contact force {math.hypot(*F):.4g} N exceeds {f_max:g} N"
        else:
            for j in range(n):
                if not lo[j] <= q[j] <= hi[j]:
                    reason = f"joint {j + 1} left its limits ({q[j]:.4f} rad)"
                    break
        if reason is None:
            # read after the divergence tests: a diverged state may have fed the sensor
            # a non-finite force, which its read refuses
            try:
                Fm = F if state is None else state.read()
            except ValueError as exc:
                reason = f"sensor failed: {exc}"
            else:
                try:
                    tau = controller.step(t, q, qd, Fm)
                except (
                    np.linalg.LinAlgError,
                    FloatingPointError,
                    ValueError,
                    OverflowError,
                ) as exc:
                    reason = f"controller failed: {exc}"
        if reason is not None:
            t_div = t
            break
        rec.append(
            (
                t,
                *q,
                *qd,
                *tau,
                *p,
                *F,
                *Fm,
                controller.fd,
                controller.omega,
                float(controller.contact),
            )
        )
        if record is not None:
            extra.append(tuple(record(t, controller)))
        if progress is not None:
            progress(t, duration)
        if k < steps - 1:
            try:
                q, qd = rhs.period(t, q, qd, tau, T, n_sub, state, start)
            except (ValueError, ZeroDivisionError, OverflowError) as exc:
                # the inertia is no longer positive definite (a non-finite state within
                # the period): stop at the next sample and say why
                reason = f"plant integration failed in the period after t = {t:.4f} s: {exc}"
                t_div = t + T
                break
    return rec, extra, reason, t_div


def _extra_rows(extra) -> np.ndarray:
    """The rows of ``record`` as an (N, k) array; (0, 0) where the run stopped before its
    first sample (``reshape(0, -1)`` cannot infer k)."""
    a = np.array(extra, dtype=float)
    return a.reshape(0, 0) if a.size == 0 else a.reshape(len(extra), -1)


def _assemble(
    rows,
    n: int,
    direction: tuple,
    reason: str | None,
    t_diverged: float | None,
    params: dict | None,
    extra,
    backend: dict | None = None,
) -> SimulationResult:
    """The :class:`SimulationResult` of a run's recorded rows.

    Shared by every backend of the loop.  ``rows``: one row per sample (a sequence of
    tuples or an array of shape (N, width)), ``width = 1 + 3 n + 12`` columns in the
    order ``t, q (n), qd (n), tau (n), x (3), f (3), f_meas (3), fd, omega, contact``
    (``contact`` > 0.5 for true); ``extra``: the rows of ``record`` (tuples of one
    length), or None without ``record``; ``reason`` and ``t_diverged`` None for a run
    that did not diverge.
    """
    width = 1 + 3 * n + 9 + 3
    a = np.array(rows, dtype=float).reshape(-1, width)
    i = 1 + 3 * n
    return SimulationResult(
        t=a[:, 0],
        q=a[:, 1 : 1 + n],
        qd=a[:, 1 + n : 1 + 2 * n],
        tau=a[:, 1 + 2 * n : i],
        x=a[:, i : i + 3],
        f=a[:, i + 3 : i + 6],
        f_meas=a[:, i + 6 : i + 9],
        fd=a[:, i + 9],
        omega=a[:, i + 10],
        contact=a[:, i + 11] > 0.5,
        direction=direction,
        diverged=reason is not None,
        t_diverged=t_diverged,
        reason=reason,
        params=dict(params or {}),
        extra=None if extra is None else _extra_rows(extra),
        backend=dict(backend or {}),
    )
