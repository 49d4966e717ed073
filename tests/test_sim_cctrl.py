"""The compiled simulator's controller and linear algebra (sim._cctrl, sim._clinalg) against
the Python, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis import _smalllinalg as sl
from fti_analysis.controller import (
    ApproachReference,
    BurrForceStep,
    ConstantForce,
    ForceTrackingController,
    ImpedanceGains,
    TravelReference,
    TraverseReference,
)
from fti_analysis.env import Wall
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
from fti_analysis.paper.puma560 import LINKS6, Q_NOMINAL6
from fti_analysis.robot import DHLink, SerialArm, Tool
from fti_analysis.sim import simulate
from fti_analysis.sim._cbuild import CompiledUnavailable, build_library
from fti_analysis.sim._cctrl import c_controller
from fti_analysis.sim._ckernels import c_kernel
from fti_analysis.sim._clinalg import LINALG_C

# ---------------------------------------------------------------- the linear algebra

_LA_WRAP = """
int la_t_cholesky(const double *D, int n, double *L) { return la_cholesky(D, n, L); }
int la_t_cho_solve(const double *L, const double *b, int n, double *x)
{ return la_cho_solve(L, b, n, x); }
int la_t_cho_inverse(const double *L, int n, double *A) { return la_cho_inverse(L, n, A); }
int la_t_solve(const double *M, const double *b, int n, double *x)
{ return la_solve(M, b, n, x); }
int la_t_matvec(const double *A, const double *x, int n, int m, double *out)
{ return la_matvec(A, x, n, m, out); }
int la_t_matmul(const double *A, const double *B, int n, int k, int m, double *out)
{ return la_matmul(A, B, n, k, m, out); }
int la_t_dot(const double *x, const double *y, int n, double *out)
{ return la_dot(x, y, n, out); }
int la_t_inv3(const double *A, double *out) { return la_inv3(A, out); }
int la_t_solve3(const double *A, const double *v, double *x) { return la_solve3(A, v, x); }
int la_t_solve_closed(const double *M, const double *b, int n, double *x)
{ return la_solve_closed(M, b, n, x); }
"""


@pytest.fixture(scope="module")
def la():
    cdef = " ".join(_LA_WRAP.split())
    cdef = ";\n".join(d.split("{")[0].strip() for d in cdef.split("}") if d.strip()) + ";"
    ffi, lib, _ = build_library(LINALG_C + _LA_WRAP, cdef, "test-cctrl-la")
    return ffi, lib


def _bits(x) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(-1).view(np.uint64)


def _same(a, b) -> bool:
    return np.array_equal(_bits(a), _bits(b))


class _C:
    """Call one la_t_ function on numpy copies; (status, outputs)."""

    def __init__(self, la):
        self.ffi, self.lib = la

    def buf(self, a):
        return self.ffi.from_buffer("double[]", a)

    def __call__(self, name, ins, ints, outs):
        arrs = [np.array(v, dtype=float).reshape(-1) for v in ins]
        res = [np.full(m, np.nan) for m in outs]
        args = [self.buf(a) for a in arrs] + list(ints) + [self.buf(r) for r in res]
        st = getattr(self.lib, "la_t_" + name)(*args)
        return st, res


def _spd(rng, n):
    B = rng.standard_normal((n, n))
    return (B @ B.T + 0.1 * np.eye(n)).reshape(-1).tolist()


def _general(rng, n, kind):
    if kind == "normal":
        return rng.standard_normal(n * n).tolist()
    if kind == "ints":  # ties of |pivot|, exact zeros (the f != 0 skip), -0.0
        A = rng.integers(-2, 3, n * n).astype(float)
        A[rng.random(n * n) < 0.2] = -0.0
        return A.tolist()
    raise AssertionError(kind)


def test_cholesky_family(la):
    c = _C(la)
    rng = np.random.default_rng(32)
    checked = raised = 0
    cases = [_spd(rng, n) for n in range(1, 8) for _ in range(40)]
    cases += [rng.standard_normal(n * n).tolist() for n in range(1, 8) for _ in range(20)]
    cases += [[0.0] * 9, [-0.0] * 4, [math.nan] * 4, [4.0, 2.0, 2.0, 1.0], [1.0, 0.0, 0.0, -0.0]]
    for D in cases:
        n = math.isqrt(len(D))
        st, (L,) = c("cholesky", [D], [n], [n * n])
        try:
            ref = sl.cholesky(D, n)
        except ValueError:
            assert st != 0
            raised += 1
            continue
        assert st == 0 and _same(L, ref)
        b = rng.standard_normal(n).tolist()
        st, (x,) = c("cho_solve", [ref, b], [n], [n])
        assert st == 0 and _same(x, sl.cho_solve(ref, b, n))
        st, (A,) = c("cho_inverse", [ref], [n], [n * n])
        assert st == 0 and _same(A, sl.cho_inverse(ref, n))
        checked += 1
    assert checked > 280 and raised > 50
    # a zero diagonal entry of L: ZeroDivisionError in Python, nonzero in C
    Lz = [1.0, 0.0, 0.5, 0.0]
    with pytest.raises(ZeroDivisionError):
        sl.cho_solve(Lz, [1.0, 1.0], 2)
    assert c("cho_solve", [Lz, [1.0, 1.0]], [2], [2])[0] != 0
    assert c("cho_inverse", [Lz], [2], [4])[0] != 0


def test_solve(la):
    c = _C(la)
    rng = np.random.default_rng(7)
    checked = raised = 0
    for n in range(1, 8):
        for kind in ("normal", "ints"):
            for _ in range(60):
                M = _general(rng, n, kind)
                b = _general(rng, 1, kind) * n if n == 1 else rng.standard_normal(n).tolist()
                st, (x,) = c("solve", [M, b], [n], [n])
                try:
                    ref = sl.solve(M, b, n)
                except ZeroDivisionError:
                    assert st != 0
                    raised += 1
                    continue
                assert st == 0 and _same(x, ref), (M, b)
                checked += 1
    # singular; a NaN pivot; the f == 0.0 skip (-0.0 - (0.0 * -1.0) would be 0.0; 0.0 * inf NaN)
    for M, b in (
        ([0.0, 1.0, 0.0, 1.0], [1.0, 1.0]),
        ([1.0, 2.0, 2.0, 4.0], [1.0, 1.0]),
        ([-0.0], [1.0]),
        ([math.nan, 1.0, 0.0, 0.0], [1.0, 1.0]),
        ([2.0, 1.0, 0.0, 1.0], [-1.0, -0.0]),
        ([1.0, math.inf, 0.0, 1.0], [1.0, 1.0]),
    ):
        n = len(b)
        st, (x,) = c("solve", [M, b], [n], [n])
        try:
            ref = sl.solve(M, b, n)
        except ZeroDivisionError:
            assert st != 0
        else:
            assert st == 0 and _same(x, ref)
    assert checked > 600 and raised > 30


def test_products(la):
    c = _C(la)
    rng = np.random.default_rng(3)
    for _ in range(100):
        n, k, m = (int(v) for v in rng.integers(1, 8, 3))
        A = rng.standard_normal(n * k).tolist()
        B = rng.standard_normal(k * m).tolist()
        x = rng.standard_normal(k).tolist()
        st, (o,) = c("matvec", [A, x], [n, k], [n])
        assert st == 0 and _same(o, sl.matvec(A, x, n))
        st, (o,) = c("matmul", [A, B], [n, k, m], [n * m])
        assert st == 0 and _same(o, sl.matmul(A, B, n, k, m))
        st, (o,) = c("dot", [x, x[::-1]], [k], [1])
        assert st == 0 and _same(o, [sl.dot(x, x[::-1])])


def test_closed_forms(la):
    c = _C(la)
    rng = np.random.default_rng(11)
    raised = 0
    for i in range(600):
        n = 1 + i % 3
        M = _general(rng, n, "ints" if i % 2 else "normal")
        b = rng.standard_normal(n).tolist()
        if n == 3:
            st, (o,) = c("inv3", [M], [], [9])
            try:
                ref = sl.inv3(M)
            except ZeroDivisionError:
                assert st != 0
            else:
                assert st == 0 and _same(o, ref)
            st, (o,) = c("solve3", [M, b], [], [3])
            try:
                ref = sl.solve3(M, b)
            except ZeroDivisionError:
                assert st != 0
            else:
                assert st == 0 and _same(o, ref)
        st, (o,) = c("solve_closed", [M, b], [n], [n])
        try:
            ref = sl.solve_closed(M, b, n)
        except ZeroDivisionError:
            assert st != 0
            raised += 1
        else:
            assert st == 0 and _same(o, ref)
    assert raised > 20
    with pytest.raises(ValueError):
        sl.solve_closed([1.0] * 16, [1.0] * 4, 4)
    assert c("solve_closed", [[1.0] * 16, [1.0] * 4], [4], [4])[0] != 0


# ---------------------------------------------------------------- the controller

_CTRL_WRAP = """
int ctrl_t_step(const double *P, double *X, const double *KM, double *MM, double t,
                const double *q, const double *qd, const double *F, double *tau)
{ return ctrl_step(P, X, KM, MM, t, q, qd, F, tau); }
int ctrl_t_reference(const double *P, double t, double *r)
{ return ctrl_reference(P, t, r, r + 3, r + 6); }
"""
_CTRL_CDEF = (
    "int ctrl_t_step(const double *P, double *X, const double *KM, double *MM, double t, "
    "const double *q, const double *qd, const double *F, double *tau);\n"
    "int ctrl_t_reference(const double *P, double t, double *r);"
)
_FAILS = (np.linalg.LinAlgError, FloatingPointError, ValueError, OverflowError)


class _CStep:
    """ctrl_step of one controller, compiled with LINALG_C and the model's kernels; the
    state X starts at CController.X0 (the controller's state when this was built)."""

    def __init__(self, ctrl):
        self.km = c_kernel(ctrl.model, "model", (ctrl._terms, ctrl._kin))
        self.cc = c_controller(ctrl, self.km)
        src = LINALG_C + self.km.source + self.cc.source + _CTRL_WRAP
        self.ffi, self.lib, _ = build_library(src, _CTRL_CDEF, "test-cctrl")
        self.P = np.array(self.cc.P)
        self.X = np.array(self.cc.X0)
        self.KM = np.array(self.km.K or [0.0])
        self.MM = np.array(self.km.memo_initial() or [0.0])
        self.n = self.cc.n

    def __call__(self, t, q, qd, F):
        b = self.ffi.from_buffer
        tau = np.full(self.n, np.nan)
        args = [np.array(v, dtype=float) for v in (q, qd, F)]
        arrays = (self.P, self.X, self.KM, self.MM)
        ins = [b("double[]", a) for a in (*arrays, *args)]
        st = self.lib.ctrl_t_step(*ins[:4], float(t), *ins[4:], b("double[]", tau))
        return st, tau


def _py_state(ctrl, t) -> dict:
    """The controller's state, in the fields of CController.offsets (from state() and
    the attributes); xr = reference.floats(t)[0]."""
    tau_prev, qd_prev, omega, err_prev, k = ctrl.state()
    s = {"tau_prev": tau_prev, "qd_prev": qd_prev, "omega": [omega], "err_prev": [err_prev]}
    s.update(law_k=[ctrl.law.k], k=[k], fd=[ctrl.fd], f_press_meas=[ctrl.f_press_meas])
    s.update(contact=[1.0 if ctrl.contact else 0.0], x=ctrl.x, xd=ctrl.xd, eo=ctrl.eo)
    s["xr"] = ctrl.reference.floats(t)[0]
    prof = ctrl.fd_profile
    if isinstance(prof, BurrForceStep):
        td = prof.t_detected
        s.update(xmax=[prof._xmax], detected=[float(td is not None)], t_detected=[td or 0.0])
    return s


def _c_state(cs: _CStep, keys) -> dict:
    o, n = cs.cc.offsets, cs.n
    size = {"tau_prev": n, "qd_prev": n, "x": 3, "xd": 3, "eo": 3, "xr": 3}
    return {key: cs.X[o[key] : o[key] + size.get(key, 1)] for key in keys}


def _record(plant, ctrl, env, q0, duration, n_sub=1):
    """(t, q, qd, F) of every sample of a pure-Python run (the controller's inputs)."""
    res = simulate(plant, ctrl, env, q0, duration, n_sub=n_sub)
    assert not res.diverged, res.reason
    return [
        (float(t), res.q[i].tolist(), res.qd[i].tolist(), tuple(res.f_meas[i].tolist()))
        for i, t in enumerate(res.t)
    ]


def _perturbed(seq, seed, count, direction, threshold):
    """Synthetic inputs near a run's: perturbed states and forces, zero and -0.0 forces,
    a force exactly at the contact threshold."""
    rng = np.random.default_rng(seed)
    out = []
    nvec = np.array(direction)
    for j in range(count):
        t, q, qd, F = seq[int(rng.integers(len(seq)))]
        q = (np.array(q) + 1e-3 * rng.standard_normal(len(q))).tolist()
        qd = (np.array(qd) + 0.05 * rng.standard_normal(len(qd))).tolist()
        kind = j % 5
        if kind == 0:
            F = (0.0, 0.0, 0.0)
        elif kind == 1:
            F = (-0.0, -0.0, -0.0)
        elif kind == 2:
            F = tuple((threshold * nvec).tolist())  # f == threshold: no contact
        else:
            F = tuple((np.array(F) + 3.0 * rng.standard_normal(3)).tolist())
        out.append((t + float(rng.uniform(-0.5, 0.5)), q, qd, F))
    return out


def _compare(ctrl, seq, cs=None) -> tuple[_CStep, int]:
    """Step the Python controller and the C on ``seq``: tau and the whole state equal bit
    for bit after every step; where Python raises, C returns nonzero (and its state
    stays), and the comparison stops there.  Returns the C stepper and the number of
    steps compared (the raising one not counted)."""
    cs = _CStep(ctrl) if cs is None else cs
    steps = 0
    for t, q, qd, F in seq:
        X_before = cs.X.copy()
        try:
            tau = ctrl.step(t, q, qd, F)
        except _FAILS:
            st, _ = cs(t, q, qd, F)
            assert st != 0
            assert _same(cs.X, X_before)  # the C left its state as it was
            return cs, steps
        st, tau_c = cs(t, q, qd, F)
        assert st == 0, (t, st)
        assert _same(tau_c, tau), (t, tau_c, tau)
        py = _py_state(ctrl, t)
        c = _c_state(cs, py)
        for key in py:
            assert _same(c[key], py[key]), (t, key, c[key], py[key])
        steps += 1
    return cs, steps


def _snapshot(ctrl) -> dict:
    prof = ctrl.fd_profile
    return {
        "state": ctrl.state(),
        "law": ctrl.law.state(),
        "attrs": (ctrl.fd, ctrl.f_press_meas, ctrl.contact, ctrl.x, ctrl.xd, ctrl.eo),
        "types": (
            type(ctrl._tau_prev),
            type(ctrl._qd_prev),
            type(ctrl.contact),
            type(ctrl.x),
            type(ctrl.k),
            type(ctrl.law.k),
        ),  # fmt: skip
        "profile": None
        if prof is None
        else (getattr(prof, "_xmax", None), getattr(prof, "t_detected", None)),  # fmt: skip
    }


def _check_write_back(ctrl, cs: _CStep):
    """write_back leaves on the objects what the Python steps left (from another state)."""
    want = _snapshot(ctrl)
    ctrl.reset([1.0] * ctrl.n, [2.0] * ctrl.n)
    assert _snapshot(ctrl) != want
    cs.cc.write_back(ctrl, cs.X)
    got = _snapshot(ctrl)
    assert got == want
    assert _same(got["state"][0], want["state"][0]) and _same(got["attrs"][3], want["attrs"][3])


# --- Sec. VIII: the PUMA 560, six axes, the pose task


@pytest.fixture(scope="module")
def puma_run():
    arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)))
    T0 = arm.fkine(Q_NOMINAL6)
    wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.005), ke=1e5)

    def make(**kw):
        ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)
        return ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), **kw)

    seq = _record(arm, make(fd=20.0, eta=0.3), wall, Q_NOMINAL6, 1.0, n_sub=2)
    return arm, make, seq


def test_puma_pose_task_approach_reference(puma_run):
    arm, make, seq = puma_run
    contact = [s for s in seq if -s[3][2] > 1.0]
    assert 50 < len(contact) < len(seq)  # free space and contact
    total = 0
    for kw in ({"fd": 20.0, "eta": 0.3}, {"fd": 15.0, "eta": 0.5, "update": "immediate",
                                          "inner": "ct", "lam": 0.015}):  # fmt: skip
        ctrl = make(**kw)
        ctrl.reset(arm.gravity(Q_NOMINAL6), [0.0] * 6)
        cs, steps = _compare(ctrl, seq + _perturbed(seq, 1, 60, (0, 0, -1), 1.0))
        assert steps == len(seq) + 60
        assert ctrl.law.omega != 0.0
        _check_write_back(ctrl, cs)
        total += steps
    assert total == 2 * (len(seq) + 60)


def test_puma_position_task_six_joints(puma_run):
    """The position task (3 rows) on six joints: the redundant resolution, J 6 x 6."""
    arm, _, seq = puma_run
    T0 = arm.fkine(Q_NOMINAL6)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)
    gains = ImpedanceGains(b=(400, 400, 300), k=(300, 300, 200), k_contact=(300, 300, 0))
    for kw in ({"damping": 0.02}, {"inner": "ct", "null_damping": 0.0}):
        ctrl = ForceTrackingController(arm, gains, ref, (0, 0, -1), fd=20.0, eta=0.3, **kw)
        ctrl.reset(arm.gravity(Q_NOMINAL6), [0.0] * 6)
        cs, steps = _compare(ctrl, seq + _perturbed(seq, 4, 40, (0, 0, -1), 1.0))
        assert steps == len(seq) + 40 and ctrl.rows == 3
        _check_write_back(ctrl, cs)


def test_puma_experiment_traverse_reference(puma_run):
    from fti_analysis.paper.experiments import build, experiment

    _, _, seq = puma_run
    plant, ctrl, q0 = build(experiment("exp_flat"))
    assert isinstance(ctrl.reference, TraverseReference)
    ctrl.reset(plant.gravity(q0), [0.0] * 6)
    # the recorded inputs at times that cover the approach and the traverse's blend
    t_move = ctrl.reference.t_move
    shifted = [(t * 5.0 + (t_move - 1.0 if i % 2 else 0.0), q, qd, F)
               for i, (t, q, qd, F) in enumerate(seq)]  # fmt: skip
    cs, steps = _compare(ctrl, shifted)
    assert steps == len(seq)
    _check_write_back(ctrl, cs)


# --- a 7-joint arm: more joints than task rows (damped least squares, null space)


def _arm7() -> SerialArm:
    I = (0.02, 0.02, 0.01, 0.0, 0.0, 0.0)  # noqa: E741
    rows = [(0.333, 0.0, 0.0), (0.0, 0.0, -math.pi / 2), (0.316, 0.0, math.pi / 2),
            (0.0, 0.0825, math.pi / 2), (0.384, -0.0825, -math.pi / 2),
            (0.0, 0.0, math.pi / 2), (0.0, 0.088, math.pi / 2)]  # fmt: skip
    masses = (4.97, 0.65, 3.23, 3.59, 1.23, 1.67, 0.74)
    links = [DHLink(d=d, a=a, alpha=al, convention="modified", m=m, r=(0.0, 0.01, 0.02), I=I)
             for (d, a, al), m in zip(rows, masses, strict=True)]  # fmt: skip
    return SerialArm(links, tool=Tool(mass=0.5, com=(0.0, 0.0, 0.1), tcp=(0.0, 0.0, 0.2)))


def test_seven_joints_damped_least_squares():
    arm = _arm7()
    q0 = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4]
    T0 = arm.fkine(q0)
    wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.004), ke=1e5)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.4)
    total = 0
    for kw in ({"damping": 0.05, "null_damping": 10.0}, {"damping": 0.0, "null_damping": 3.0,
                                                         "inner": "ct"}):  # fmt: skip
        ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=20.0,
                                       eta=0.2, **kw)  # fmt: skip
        if not total:
            seq = _record(arm, ctrl, wall, q0, 0.6, n_sub=2)
            assert any(-s[3][2] > 1.0 for s in seq)
        ctrl.reset(arm.gravity(q0), [0.0] * 7)
        cs, steps = _compare(ctrl, seq + _perturbed(seq, 2, 40, (0, 0, -1), 1.0))
        assert steps == len(seq) + 40
        _check_write_back(ctrl, cs)
        total += steps
    assert total == 2 * (len(seq) + 40)


# --- Sec. VII: the three-link arm, the position task


@pytest.fixture(scope="module")
def sec7_run():
    from fti_analysis.paper.arm import nominal_arm, true_arm
    from fti_analysis.paper.environment import Environment
    from fti_analysis.paper.puma560 import Q_READY
    from fti_analysis.paper.scenarios import _KE, GAP, T_TRAVEL, V_TRAVEL, scenario

    sc = scenario("fig8")
    plant = true_arm()
    q0 = np.array(Q_READY, dtype=float)
    X0 = plant.fkine(q0)
    x_wall = float(X0[0]) + GAP
    env = Environment(sc.wall(x_wall, float(X0[2])), _KE[sc.stiffness])
    ref = TravelReference(xe_est=x_wall + sc.dxe, y=float(X0[1]), z0=float(X0[2]),
                          v=-V_TRAVEL, t_start=T_TRAVEL)  # fmt: skip

    def make(fd, **kw):
        kw = {"lam": sc.lam, "eta": sc.eta, "inner": sc.inner} | kw
        return ForceTrackingController(nominal_arm(), sc.gains, ref, direction=(1.0, 0.0, 0.0),
                                       fd=fd, T=sc.T, contact_threshold=0.0, **kw)  # fmt: skip

    seq = _record(plant, make(ConstantForce(sc.fd)), env, q0, 1.3)
    return plant, make, seq, q0


@pytest.mark.parametrize(
    "inner, update, profile",
    [
        ("tdc", "literal", "constant"),
        ("ct", "immediate", "burr"),
        ("tdc", "immediate", "value"),
        ("ct", "literal", "burr"),
    ],  # fmt: skip
)
def test_sec7_position_task(sec7_run, inner, update, profile):
    plant, make, seq, q0 = sec7_run
    assert sum(s[3][0] > 0.0 for s in seq) > 100  # in contact for a part of the run
    if profile == "burr":
        fd = BurrForceStep(f0=20.0, f1=40.0, drop=2e-5, t_arm=0.25)
    else:
        fd = ConstantForce(20.0) if profile == "constant" else 20.0
    ctrl = make(fd, inner=inner, update=update, eta=0.3)
    ctrl.reset(plant.gravity(q0), [0.0] * 3)
    half = len(seq) // 2
    cs, steps = _compare(ctrl, seq[:half])
    # X0 read from a controller in mid-run (contact, Omega, the profile's record, the
    # kernel's memo) is the state the C run had reached (but xr, no Python attribute: 0.0)
    cs2 = _CStep(ctrl)
    xr = cs.cc.offsets["xr"]
    assert _same(cs2.X[xr : xr + 3], [0.0] * 3)
    cs2.X[xr : xr + 3] = cs.X[xr : xr + 3]
    assert _same(cs2.X, cs.X) and _same(cs2.MM, cs.MM)
    cs2, steps2 = _compare(ctrl, seq[half:] + _perturbed(seq, 3, 100, (1, 0, 0), 0.0), cs2)
    assert steps + steps2 == len(seq) + 100
    if profile == "burr":
        assert fd.t_detected is not None  # the detection ran (and matched)
    _check_write_back(ctrl, cs2)


# --- the references on their own, at many times


def test_references_floats(puma_run, sec7_run):
    from fti_analysis.paper.experiments import build, experiment

    _, make6, _ = puma_run
    _, make3, _, _ = sec7_run
    ctrls = [make6(fd=20.0), build(experiment("exp_flat"))[1], make3(ConstantForce(20.0))]
    rng = np.random.default_rng(5)
    for ctrl in ctrls:
        cs = _CStep(ctrl)
        ref = ctrl.reference
        ends = [getattr(ref, "t_approach", 0.0), getattr(ref, "t_end", 0.0),
                getattr(ref, "t_start", 0.0) + getattr(ref, "t_blend", 0.0)]  # fmt: skip
        ts = np.concatenate([rng.uniform(-0.5, max(ends) + 0.5, 20000), ends, [0.0, -0.0]])
        r = np.empty(9)
        buf = cs.ffi.from_buffer
        for t in ts.tolist():
            assert cs.lib.ctrl_t_reference(buf("double[]", cs.P), t, buf("double[]", r)) == 0
            assert _same(r, [v for part in ref.floats(t) for v in part]), (type(ref), t)
        if not isinstance(ref, TravelReference):  # floats(t) refuses a time that is not finite
            for t in (math.inf, math.nan):
                with pytest.raises(ValueError):
                    ref.floats(t)
                assert cs.lib.ctrl_t_reference(buf("double[]", cs.P), t, buf("double[]", r)) != 0


# --- nonzero where the Python raises; the NaN force Python lets through


def test_singular_jacobian_is_nonzero(puma_run, sec7_run):
    arm, make6, seq6 = puma_run
    ctrl = make6(fd=20.0, eta=0.3)
    ctrl.reset(arm.gravity(Q_NOMINAL6), [0.0] * 6)
    q_sing = list(Q_NOMINAL6)
    q_sing[4] = 0.0  # the wrist: J's columns 4 and 6 equal
    with pytest.raises(np.linalg.LinAlgError):
        make6(fd=20.0).step(0.0, q_sing, [0.0] * 6, (0.0, 0.0, 0.0))
    cs, steps = _compare(ctrl, seq6[:30] + [(0.15, q_sing, [0.0] * 6, (0.0, 0.0, -5.0))])
    assert steps == 30
    plant3, make3, seq3, q0 = sec7_run
    ctrl = make3(20.0)
    ctrl.reset(plant3.gravity(q0), [0.0] * 3)
    cs, steps = _compare(
        ctrl, seq3[:30] + [(0.03, [0.0, 0.0, math.pi / 2], [0.0] * 3, (1.0, 0, 0))]
    )
    assert steps == 30


def test_non_finite_torque_is_nonzero(puma_run, sec7_run):
    arm, make6, seq = puma_run
    for F in ((0.0, 0.0, -math.inf), (0.0, math.nan, 0.0)):
        ctrl = make6(fd=20.0, eta=0.3, inner="ct", update="immediate")
        ctrl.reset(arm.gravity(Q_NOMINAL6), [0.0] * 6)
        with pytest.raises((FloatingPointError, ValueError)):
            make6(fd=20.0, inner="ct").step(0.0, list(Q_NOMINAL6), [0.0] * 6, F)
        _, steps = _compare(ctrl, seq[:20] + [(0.1, list(Q_NOMINAL6), [0.0] * 6, F)])
        assert steps == 20
    # a NaN force along a free axis with time-delay control: Python goes on (contact is
    # False, the error NaN), and so does the C, to the same NaN
    ctrl = make6(fd=20.0, eta=0.3)
    ctrl.reset(arm.gravity(Q_NOMINAL6), [0.0] * 6)
    nan_seq = [(t, q, qd, (F[0], F[1], math.nan)) for t, q, qd, F in seq[:10]]
    cs, steps = _compare(ctrl, nan_seq + seq[10:40])
    assert steps == 40
    # math.fsum overflows on finite torques near the float range: OverflowError, nonzero
    ctrl = make6(fd=20.0)
    ctrl.set_state([1.5e308] * 6, [0.0] * 6, 0.0, 0.0, 0)
    c2 = make6(fd=20.0)
    c2.set_state([1.5e308] * 6, [0.0] * 6, 0.0, 0.0, 0)
    with pytest.raises(OverflowError):
        c2.step(0.0, list(Q_NOMINAL6), [0.0] * 6, (0.0, 0.0, 0.0))
    _, steps = _compare(ctrl, [(0.0, list(Q_NOMINAL6), [0.0] * 6, (0.0, 0.0, 0.0))])
    assert steps == 0


# --- what the C does not cover


def test_unsupported_cases_are_compiled_unavailable(puma_run, sec7_run):
    from fti_analysis.controller.laws import DuanLaw

    arm, make6, _ = puma_run
    _, make3, _, _ = sec7_run
    km = c_kernel(arm, "model")
    law = DuanLaw(m=50.0, b=1571.0, sigma=0.01, T=0.005)
    with pytest.raises(CompiledUnavailable, match="JungLaw.*got the duan law"):
        c_controller(make6(fd=20.0, law=law), km)

    class Ref(TravelReference):
        pass

    ctrl = make3(20.0)
    ctrl.reference = Ref(0.5, 0.0, 0.0)
    with pytest.raises(CompiledUnavailable, match="references.*got Ref"):
        c_controller(ctrl, c_kernel(ctrl.model, "model", (ctrl._terms, ctrl._kin)))

    class Profile:
        def reset(self):
            pass

        def __call__(self, t, x, contact):
            return 20.0

    ctrl = make3(Profile())
    with pytest.raises(CompiledUnavailable, match="ConstantForce or BurrForceStep; got Profile"):
        c_controller(ctrl, c_kernel(ctrl.model, "model", (ctrl._terms, ctrl._kin)))

    class Sub(ForceTrackingController):
        pass

    T0 = arm.fkine(Q_NOMINAL6)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)
    with pytest.raises(CompiledUnavailable, match="ForceTrackingController; got Sub"):
        c_controller(Sub(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1)), km)
