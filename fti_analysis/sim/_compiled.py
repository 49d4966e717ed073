"""The compiled backend of :func:`fti_analysis.sim.simulate`: the whole loop in C (private).

One C translation unit per configuration runs the loop of
:func:`fti_analysis.sim._simulate._run_periods` -- at every sample the plant's TCP and
the environment's force, the divergence tests, the sensor's read, the controller's step
and the recorded row, then one plant period -- from parts that each give the pure-Python
floats bit for bit:

* the arm kernels of the plant and of the controller's model
  (:mod:`fti_analysis.sim._ckernels`);
* the plant period, translated from the generated Python period
  (:mod:`fti_analysis.sim._cperiod`);
* the environment and the sensor (:mod:`fti_analysis.sim._cenv`);
* the controller and its small linear algebra (:mod:`fti_analysis.sim._cctrl`,
  :mod:`fti_analysis.sim._clinalg`).

Where the Python would raise, diverge or take a branch the C cannot prove equal (a
non-finite value, a zero divisor, a divergence test, a force within 1e-9 of ``f_max``,
whose test Python makes with its own ``math.hypot``), the C stops with a nonzero status
and the whole run is made again by the pure-Python loop, so that the reason, the time and
the numbers of a diverging run are the reference's own.  The numeric parameters are data,
not text, so runs that differ only in them (a Monte Carlo) share one library.

Why C through cffi and not numba: the equality with CPython rests on documented compiler
flags (:data:`~fti_analysis.sim._cbuild.SIM_CFLAGS`: no contraction into fused
multiply-adds, library calls kept as libm calls).  numba has no switch for the second:
LLVM rewrites ``x ** 2.0`` as ``x * x`` (155 of 200 000 arguments differed from CPython's
``pow`` on this project's machine) and an integer power as repeated products (``s ** 3``:
23 754 of 100 000), and the references' minimum-jerk profile uses both.  The generators
already print C-valid expressions, gcc builds a six-axis library in about a second (numba
took 1.7 s to compile the kernels alone, and again in every Dask worker), a library on disk
is opened in milliseconds, and the project already compiles and loads its exported C with
cffi.  The cost is a C compiler at run time (Debian's gcc); without one, or without cffi
(the extra ``fast``), the Python loop runs.
"""

from __future__ import annotations

import time

import numpy as np

from ._cbuild import CompiledUnavailable, build_library
from ._record import RECORD_FIELDS, RecordFields

__all__ = ["run_compiled"]

_CHUNK = 256  # periods between progress calls

_LOOP = r"""
static int fti_sample(const double *KP, double *MP, const double *PE, double t,
                      const double *q, const double *qd, double *p, double *J, double *F) {
    double R_[9], jd_[6], v[3];
    if (plant_kin(KP, MP, q, qd, p, R_, J, jd_)) return 1;
#if FTI_NEEDS_V
    for (int i = 0; i < 3; i++) {
        double s = 0.0;
        for (int j = 0; j < FTI_N; j++) s += J[FTI_N * i + j] * qd[j];
        v[i] = s;
    }
#else
    v[0] = v[1] = v[2] = 0.0;
#endif
    return env_force(PE, t, p, v, F);
}

int fti_sim_run(const double *KP, double *MP, const double *KM, double *MM,
                const double *PE, const double *PF, const double *PS, double *S,
                const double *noise, const double *PC, double *X, const double *LIM,
                const int64_t *XI, long n_extra, double *q, double *qd, double T, long n_sub,
                long k0, long k1, long steps, double *rec, double *extra) {
    const double *lo = LIM, *hi = LIM + FTI_N;
    const double qd_max = LIM[2 * FTI_N], f_near = LIM[2 * FTI_N + 1];
    double p[3], J[6 * FTI_N], F[3], Fm[3], tau[FTI_N];
    for (long k = k0; k < k1; k++) {
        double t = (double)k * T;
        if (fti_sample(KP, MP, PE, t, q, qd, p, J, F)) return 1;
        double m = 0.0;
        for (int j = 0; j < FTI_N; j++) {
            if (!isfinite(q[j]) || !isfinite(qd[j])) return 2;
            double a = fabs(qd[j]);
            if (a > m) m = a;
        }
        if (m > qd_max) return 2;
        if (!isfinite(F[0]) || !isfinite(F[1]) || !isfinite(F[2])) return 2;
        {   /* |F| scaled by its largest component (no underflow of the squares), against
               f_max (1 - 1e-9): a candidate, which Python decides with math.hypot */
            double a0 = fabs(F[0]), a1 = fabs(F[1]), a2 = fabs(F[2]);
            double mx = a0 > a1 ? a0 : a1;
            if (a2 > mx) mx = a2;
            if (mx > 0.0) {
                double b0 = a0 / mx, b1 = a1 / mx, b2 = a2 / mx;
                if (mx * sqrt(b0 * b0 + b1 * b1 + b2 * b2) > f_near) return 2;
            }
        }
        for (int j = 0; j < FTI_N; j++) if (!(lo[j] <= q[j] && q[j] <= hi[j])) return 2;
#if FTI_SENSOR
        if (sensor_read(PS, S, noise, k, Fm)) return 1;
#else
        Fm[0] = F[0]; Fm[1] = F[1]; Fm[2] = F[2];
        (void)PS; (void)S; (void)noise;
#endif
        if (ctrl_step(PC, X, KM, MM, t, q, qd, Fm, tau)) return 1;
        double *row = rec + k * FTI_WIDTH;
        int c = 0;
        row[c++] = t;
        for (int j = 0; j < FTI_N; j++) row[c++] = q[j];
        for (int j = 0; j < FTI_N; j++) row[c++] = qd[j];
        for (int j = 0; j < FTI_N; j++) row[c++] = tau[j];
        for (int i = 0; i < 3; i++) row[c++] = p[i];
        for (int i = 0; i < 3; i++) row[c++] = F[i];
        for (int i = 0; i < 3; i++) row[c++] = Fm[i];
        row[c++] = X[FTI_X_FD];
        row[c++] = X[FTI_X_OMEGA];
        row[c++] = X[FTI_X_CONTACT];
        for (long i = 0; i < n_extra; i++) extra[k * n_extra + i] = X[XI[i]];
        if (k < steps - 1) {
            if (pp_period(KP, MP, PE, PF, PS, FTI_SENSOR ? S : NULL, t, q, qd, tau, T,
                          (int)n_sub, F, J)) return 1;
        }
    }
    return 0;
}
"""

_CDEF = """
int fti_sim_run(const double *KP, double *MP, const double *KM, double *MM,
                const double *PE, const double *PF, const double *PS, double *S,
                const double *noise, const double *PC, double *X, const double *LIM,
                const int64_t *XI, long n_extra, double *q, double *qd, double T, long n_sub,
                long k0, long k1, long steps, double *rec, double *extra);
"""


#: Methods that, set on an instance, would replace what the C runs (the run goes to Python).
_METHODS = {
    "controller": ("step", "reset", "_desired", "_command"),
    "law": ("adapt", "reset", "step"),
    "reference": ("floats", "__call__"),
    "environment": ("force", "fast", "depth"),
    "sensor": ("start",),
}


def _covered(plant, controller, environment, sensor, record, inp):
    """The parts that need no run state, once every object is known to be covered (before
    anything is started: a case the C does not cover runs the Python loop untouched)."""
    from ..sensor import ForceSensor
    from ._cctrl import c_controller
    from ._cenv import c_environment
    from ._ckernels import c_kernel

    if record is not None and type(record) is not RecordFields:
        raise CompiledUnavailable(
            "the compiled simulator records only fti_analysis.sim.RecordFields "
            f"(controller fields {sorted(RECORD_FIELDS)}), got record={record!r}"
        )
    if sensor is not None and type(sensor) is not ForceSensor:
        raise CompiledUnavailable(
            f"the compiled simulator covers fti_analysis.sensor.ForceSensor, got {sensor!r}"
        )
    objects = {
        "controller": controller,
        "law": getattr(controller, "law", None),
        "reference": getattr(controller, "reference", None),
        "environment": environment,
        "sensor": sensor,
    }
    for role, obj in objects.items():
        own = getattr(obj, "__dict__", {})
        patched = [name for name in _METHODS[role] if callable(own.get(name))]
        if patched:
            raise CompiledUnavailable(
                f"the {role}'s {', '.join(patched)} is set on the instance (the compiled "
                "simulator runs the class's own)"
            )
    if not inp.f_max >= 1e-290:
        raise CompiledUnavailable(
            f"the compiled simulator's force test needs f_max >= 1e-290 N, got {inp.f_max!r}"
        )
    kp = c_kernel(plant, "plant", plant.unchecked_functions())
    km = c_kernel(controller.model, "model", (controller._terms, controller._kin))
    env = c_environment(environment)
    c_controller(controller, km)  # its type, law, profile and reference covered
    return kp, km, env


def _source(n, kp, km, env, cs, ctrl, closed, coulomb, needs_v) -> str:
    from ._clinalg import LINALG_C
    from ._cperiod import c_period_source

    width = 1 + 3 * n + 12
    off = ctrl.offsets
    head = [
        "#include <math.h>",
        "#include <stddef.h>",
        "#include <stdint.h>",
        "#include <float.h>",
        "#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0",
        '#error "double arithmetic with excess precision (x87): not the floats of CPython"',
        "#endif",
        f"#define FTI_N {n}",
        f"#define FTI_WIDTH {width}",
        f"#define FTI_SENSOR {0 if cs is None else 1}",
        f"#define FTI_NEEDS_V {1 if needs_v else 0}",
        f"#define FTI_X_FD {off['fd']}",
        f"#define FTI_X_OMEGA {off['omega']}",
        f"#define FTI_X_CONTACT {off['contact']}",
    ]
    parts = [
        "\n".join(head),
        LINALG_C,
        kp.source,
        km.source,
        env.source,
        "" if cs is None else cs.source,
        ctrl.source,
        c_period_source(n, closed, coulomb, needs_v),
        _LOOP,
    ]
    return "\n".join(parts)


def _arr(values, size_min: int = 1) -> np.ndarray:
    a = np.array(values, dtype=np.float64).ravel()
    if a.size < size_min:
        a = np.zeros(size_min)
    return np.ascontiguousarray(a)


def run_compiled(plant, controller, environment, sensor, inp, record, progress, start):
    """Run the loop in C.

    Parameters
    ----------
    plant, controller, environment, sensor
        As :func:`~fti_analysis.sim.simulate` got them.
    inp
        The checked inputs (``_simulate._Inputs``).
    record
        None or a :class:`~fti_analysis.sim.RecordFields`.
    progress
        None or ``progress(t, duration)``, called after every sample (in chunks).
    start : callable
        ``start()`` sets up the run as the Python loop does (the sensor started on
        the force at t = 0, the controller reset) and returns the sensor's state.

    Returns
    -------
    tuple or None
        ``(rows, extra, info)``: the rows (an (N, width) array), the recorded fields
        (an (N, k) array, or None) and a dict of timings; None where the C stopped with
        a status (the run must be made again by the Python loop).

    Raises
    ------
    CompiledUnavailable
        For a case the compiled parts do not cover, or without cffi or a compiler.
    """
    from ._cctrl import c_controller
    from ._cenv import c_sensor
    from ._plant import plant_friction

    t_setup = time.perf_counter()
    n, steps = inp.n, inp.steps
    kp, km, env = _covered(plant, controller, environment, sensor, record, inp)
    state = start()
    cs = None if state is None else c_sensor(state, inp.T, inp.n_sub, steps)
    ctrl = c_controller(controller, km)  # the state after the reset
    if kp.n != n or km.n != n:
        raise CompiledUnavailable(f"the arm kernels are for {kp.n} joints, the plant has {n}")
    cp, cn, vv = plant_friction(plant, n)
    coulomb = any(c != 0.0 for c in cp + cn)
    closed = n == 3
    needs_v = bool(getattr(inp.force, "velocity", True))
    if env.needs_velocity != needs_v:
        raise CompiledUnavailable("the environment's C and Python disagree on the TCP velocity")
    source = _source(n, kp, km, env, cs, ctrl, closed, coulomb, needs_v)
    ffi, lib, binfo = build_library(source, _CDEF, f"fti-sim{n}")
    t_run = time.perf_counter()
    KP, MP = _arr(kp.K), _arr(kp.memo_initial())
    KM, MM = _arr(km.K), _arr(km.memo_initial())
    PE = _arr(env.P)
    PF = _arr(vv + cp + cn)
    if cs is None:
        PS, S, noise = _arr(()), _arr(()), _arr(())
    else:
        PS, S, noise = _arr(cs.P), _arr(cs.S0), _arr(cs.noise)
    PC, X = _arr(ctrl.P), _arr(ctrl.X0)
    f_near = inp.f_max * (1.0 - 1e-9)
    LIM = _arr(list(inp.qlim[:, 0]) + list(inp.qlim[:, 1]) + [inp.qd_max, f_near])
    names = () if record is None else record.names
    XI = np.array(
        [ctrl.offsets[name] + i for name in names for i in range(RECORD_FIELDS[name])] or [0],
        dtype=np.int64,
    )
    n_extra = sum(RECORD_FIELDS[name] for name in names)
    q = _arr(inp.q0)
    qd = _arr(np.zeros(n))
    width = 1 + 3 * n + 12
    rec = np.empty((steps, width))
    extra = np.empty((steps, max(n_extra, 1)))
    buf = ffi.from_buffer
    args = [buf("double[]", a) for a in (KP, MP, KM, MM, PE, PF, PS, S, noise, PC, X, LIM)]
    xi = ffi.cast("int64_t *", XI.ctypes.data)
    qa, qda = buf("double[]", q), buf("double[]", qd)
    reca, extraa = buf("double[]", rec), buf("double[]", extra)
    chunk = steps if progress is None else _CHUNK
    T, n_sub, duration = inp.T, inp.n_sub, inp.duration
    for k0 in range(0, steps, chunk):
        k1 = min(steps, k0 + chunk)
        status = lib.fti_sim_run(*args, xi, n_extra, qa, qda, T, n_sub, k0, k1, steps,
                                 reca, extraa)  # fmt: skip
        if status != 0:
            return None
        if progress is not None:
            try:
                for k in range(k0, k1):
                    progress(k * T, duration)
            except BaseException:
                # progress stops the run: the controller is left as after this chunk's last
                # step (up to _CHUNK samples past the one progress stopped at)
                ctrl.write_back(controller, X)
                km.memo_write_back(MM)
                raise
    ctrl.write_back(controller, X)
    km.memo_write_back(MM)
    info = {
        "name": "compiled",
        "cache": binfo.cache,
        "compile_s": binfo.compile_s,
        "load_s": binfo.load_s,
        "setup_s": t_run - t_setup,
        "run_s": time.perf_counter() - t_run,
    }
    return rec, (extra[:, :n_extra] if record is not None else None), info
