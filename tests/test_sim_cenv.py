"""The compiled simulator's environment force and sensor (sim._cenv) against the Python, bit for
bit.

References: ``fti_analysis.env.fast_force(environment)(t, p, v)`` for every environment
the C covers (each branch: outside and inside the contact, the damper's release,
friction off and on, its small-velocity limit and its overflow branch, every Sec. VII
wall shape and stiffness schedule), and :class:`fti_analysis.sensor.SensorState` itself
over a few thousand advance/read steps.  Floats are compared as ``view(np.uint64)``
(-0.0 against 0.0 and NaN count).  Where the Python raises (ZeroDivisionError,
ValueError, OverflowError) or gives a force that is not finite, the C must return
nonzero.  A missing compiler or cffi fails these tests (both are in the dev extra).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from fti_analysis.env import CurvedSheet, FlatSurface, SurfaceEnvironment, Wall, fast_force
from fti_analysis.env._hunt_crossley import HuntCrossleyWall
from fti_analysis.paper import environment as penv
from fti_analysis.paper.scenarios import _KE, SCENARIOS
from fti_analysis.sensor import ForceSensor
from fti_analysis.sim._cbuild import CompiledUnavailable, build_library
from fti_analysis.sim._cenv import SENSOR_S_HEAD, c_environment, c_sensor

_ENV_WRAP = r"""
int test_env_many(const double *P, long N, const double *t, const double *p, const double *v,
                  double *F, int *st)
{
    long i;
    for (i = 0; i < N; i++)
        st[i] = env_force(P, t[i], p + 3 * i, v + 3 * i, F + 3 * i);
    return 0;
}
"""
_ENV_CDEF = (
    "int test_env_many(const double *P, long N, const double *t, const double *p, "
    "const double *v, double *F, int *st);"
)

_SENSOR_WRAP = r"""
/* the simulator's order: read at the sample, then n_sub substeps of the period */
long test_sensor_run(const double *P, double *S, const double *noise, long nper, long n_sub,
                     const double *f, double *Fm)
{
    long k, j;
    for (k = 0; k < nper; k++) {
        if (sensor_read(P, S, noise, k, Fm + 3 * k))
            return k;
        for (j = 0; j < n_sub; j++)
            sensor_advance(P, S, f + 3 * (k * n_sub + j));
    }
    return -1;
}
"""
_SENSOR_CDEF = (
    "long test_sensor_run(const double *P, double *S, const double *noise, long nper, "
    "long n_sub, const double *f, double *Fm);"
)


def _bits(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).view(np.uint64)


# -- environments -----------------------------------------------------------------------


def _c_env(env, t, p, v):
    ce = c_environment(env)
    ffi, lib, _ = build_library(ce.source + _ENV_WRAP, _ENV_CDEF, "test_cenv")
    n = len(t)
    P = np.array(ce.P + (0.0,), dtype=np.float64)  # never empty
    F = np.full((n, 3), np.nan)
    st = np.zeros(n, dtype=np.intc)
    t, p, v = (np.ascontiguousarray(a, dtype=np.float64) for a in (t, p, v))
    buf = ffi.from_buffer
    lib.test_env_many(
        buf("double[]", P),
        n,
        buf("double[]", t),
        buf("double[]", p),
        buf("double[]", v),
        buf("double[]", F),
        buf("int[]", st),
    )
    return F, st


def _py_env(env, t, p, v):
    f = fast_force(env)
    F = np.full((len(t), 3), np.nan)
    bad = np.zeros(len(t), dtype=bool)
    for i in range(len(t)):
        try:
            out = f(float(t[i]), p[i].tolist(), v[i].tolist())
        except (ZeroDivisionError, OverflowError, ValueError):
            bad[i] = True
            continue
        assert all(type(c) is float for c in out)
        F[i] = out
    bad |= ~np.isfinite(F).all(axis=1)
    return F, bad


def _check(env, t, p, v) -> tuple[np.ndarray, np.ndarray]:
    """C and Python on every row: equal bits where Python returns a finite force, else
    a nonzero status; the Python forces and failures for the caller's coverage checks."""
    F_py, bad = _py_env(env, t, p, v)
    F_c, st = _c_env(env, t, p, v)
    np.testing.assert_array_equal(st != 0, bad)
    ok = ~bad
    mism = np.nonzero((_bits(F_c[ok]) != _bits(F_py[ok])).any(axis=1))[0]
    assert mism.size == 0, (env, np.nonzero(ok)[0][mism[:5]], F_c[ok][mism[:5]], F_py[ok][mism[:5]])
    return F_py, bad


_SPECIAL = (0.0, -0.0, math.inf, -math.inf, math.nan)


def _inputs(rng, n, center, scale, vscale=0.1, t_hi=8.0):
    """``n`` rows of ``(t, p, v)``: p around ``center`` by ``scale``, v of several sizes
    (zero, -0.0, 1e-13 for friction's small-velocity limit, 1e160 and 1e200 whose
    squares overflow, NaN), and a few rows with non-finite p or t."""
    c = np.asarray(center, dtype=float)
    p = c + scale * rng.uniform(-1.0, 1.0, (n, 3))
    kind = rng.integers(0, 8, n)
    v = vscale * rng.standard_normal((n, 3))
    v[kind == 1] = 0.0
    v[kind == 2] = -0.0
    v[kind == 3] *= 1e-12
    v[kind == 4] *= 1e161
    v[kind == 5] *= 1e201
    m = rng.random((n, 3)) < 0.1
    v[m] = 0.0
    t = rng.uniform(0.0, t_hi, n)
    k = n // 50
    rows = rng.choice(n, size=3 * k, replace=False)
    for j, r in enumerate(rows):
        what = rng.choice(_SPECIAL)
        if j < k:
            p[r, rng.integers(0, 3)] = what
        elif j < 2 * k:
            v[r, rng.integers(0, 3)] = what
        else:
            t[r] = what
    return t, p, v


def _plane_points(rng, n, normal, point, depth_scale):
    """Points near a plane: depths in +-depth_scale, some exactly on it."""
    normal = np.asarray(normal, dtype=float)
    t, p, v = _inputs(rng, n, point, 0.05)
    d = depth_scale * rng.uniform(-1.0, 1.0, n)
    d[rng.random(n) < 0.05] = 0.0
    with np.errstate(invalid="ignore"):
        proj = (p - np.asarray(point)) @ normal
        p = p - np.outer(proj, normal) - np.outer(d, normal)
    return t, p, v


@pytest.mark.parametrize("damping", [0.0, 300.0])
@pytest.mark.parametrize("normal", [(0.0, 0.0, 1.0), (-1.0, 0.0, 0.0), (0.6, 0.0, 0.8)])
def test_wall(normal, damping):
    rng = np.random.default_rng(1)
    wall = Wall(normal, (0.1, -0.2, 0.4), 1e5, damping)
    t, p, v = _plane_points(rng, 1500, wall.normal, wall.point, 2e-3)
    F, bad = _check(wall, t, p, v)
    contact = (F != 0.0).any(axis=1)
    assert contact.sum() > 300 and (~contact & ~bad).sum() > 300
    if damping:  # the damper releases a fast withdrawal: inside, yet zero
        d = np.array([wall.depth(pi) if np.isfinite(pi).all() else -1.0 for pi in p])
        assert ((d > 0.0) & ~contact & ~bad).sum() > 50


@pytest.mark.parametrize("lam", [0.0, 0.5])
@pytest.mark.parametrize("n", [1.0, 1.5, 3.0])
def test_hunt_crossley(n, lam):
    rng = np.random.default_rng(2)
    wall = HuntCrossleyWall((0.0, 0.0, 1.0), (0.0, 0.0, 0.4), 2e6, n, lam)
    t, p, v = _plane_points(rng, 1500, wall.normal, wall.point, 2e-3)
    p[:40, :2] = 0.0
    v[:40] = 0.0
    p[:20, 2] = 0.4 - 10.0 ** rng.uniform(-320, -200, 20)  # tiny depths: subnormal powers
    p[20:40, 2] = -(10.0 ** rng.uniform(110, 150, 20))  # d ** 3 overflows: OverflowError
    F, bad = _check(wall, t, p, v)
    assert (F[:, 2] < 0.0).sum() > 300
    assert bad[20:40].all() == (n == 3.0)


def test_hunt_crossley_overflow_of_the_product():
    wall = HuntCrossleyWall((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), 1e300, 3.0)
    t = np.zeros(3)
    p = np.array([[0.0, 0.0, -1e3], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    _, bad = _check(wall, t, p, np.zeros((3, 3)))
    assert bad.tolist() == [True, False, False]


@pytest.mark.parametrize("wrap", [False, True])
@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_flat_surface(mu, wrap):
    rng = np.random.default_rng(3)
    s = FlatSurface(z0=0.1, ke=1e5, mu=mu)
    env = SurfaceEnvironment(s) if wrap else s
    t, p, v = _plane_points(rng, 2000, (0.0, 0.0, 1.0), (0.3, 0.0, 0.1), 2e-3)
    F, bad = _check(env, t, p, v)
    contact = F[:, 2] < 0.0
    assert contact.sum() > 400
    if mu:
        with np.errstate(over="ignore", invalid="ignore"):
            vt = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]) / s.v_eps
        assert (contact & (vt < 1e-8)).sum() > 20  # the limit mu fn / v_eps
        assert (contact & (vt == np.inf)).sum() > 20  # the overflow branch: _unit
        assert (contact & (vt > 1e-8) & (vt < np.inf)).sum() > 200  # tanh


def test_flat_surface_tiny_v_eps():
    """v_eps = 1e-310: |v_t| / v_eps overflows from finite squares, and s * v_eps is
    subnormal."""
    rng = np.random.default_rng(4)
    s = FlatSurface(z0=0.0, ke=1e4, mu=0.3, v_eps=1e-310)
    t, p, v = _plane_points(rng, 800, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), 1e-3)
    v[:200] *= 1e-305
    _check(s, t, p, v)


@pytest.mark.parametrize("wrap", [False, True])
@pytest.mark.parametrize("mu", [0.0, 0.4])
def test_curved_sheet(mu, wrap):
    rng = np.random.default_rng(5)
    s = CurvedSheet(x_crest=0.5, z_crest=0.1, radius=0.3, ke=1e4, mu=mu)
    env = SurfaceEnvironment(s) if wrap else s
    n = 2000
    t, p, v = _inputs(rng, n, (0.0, 0.0, 0.0), 0.1)
    th = rng.uniform(-1.2, 1.2, n)
    r = s.radius + 3e-3 * rng.uniform(-1.0, 1.0, n)
    keep = np.isfinite(p).all(axis=1)
    p[keep, 0] = s.x_crest + r[keep] * np.sin(th[keep])
    p[keep, 2] = s.z_axis + r[keep] * np.cos(th[keep])
    p[:10, 0], p[:10, 2] = s.x_crest, s.z_axis  # on the axis: ZeroDivisionError
    normal = np.stack([np.sin(th), np.zeros(n), np.cos(th)], axis=1)
    v[10:60] = normal[10:60] * rng.standard_normal((50, 1))  # along the normal: v_t ~ 0
    F, bad = _check(env, t, p, v)
    assert bad[:10].all()
    contact = (F != 0.0).any(axis=1)
    assert contact.sum() > 400


# -- the Sec. VII environments -----------------------------------------------------------


def _paper_envs():
    envs = {}
    for name, sc in SCENARIOS.items():
        envs[name] = penv.Environment(sc.wall(0.5, 0.3), _KE[sc.stiffness])
    envs["const40000"] = penv.Environment(penv.Wall(x0=0.5), _KE["40000"])
    envs["int_schedule"] = penv.Environment(
        penv.Wall(x0=0.5, shape="crack", depth=0.02, z0=0.1, length=0.05),
        penv.StepStiffness(values=(40_000, 80_000), switch_times=(3,)),
    )
    envs["int_sine"] = penv.Environment(
        penv.Wall(x0=0.5, shape="sine", depth=0.02, z0=0.1, length=0.2),
        penv.SineStiffness(k0=40_000, k1=5_000, w=2),
    )
    return envs


@pytest.mark.parametrize("name", sorted(_paper_envs()))
def test_paper_environment(name):
    env = _paper_envs()[name]
    assert c_environment(env).needs_velocity is False
    rng = np.random.default_rng(6)
    w = env.wall
    z_lo, z_hi = (0.0, 0.6) if w.shape == "flat" else (w.z0 - w.length, w.z0 + 3 * w.length)
    n = 1200
    t, p, v = _inputs(rng, n, (w.x0, 0.0, 0.5 * (z_lo + z_hi)), 1.0)
    keep = np.isfinite(p).all(axis=1)
    p[keep, 0] = w.x0 + 0.03 * rng.uniform(-1.0, 1.0, keep.sum())
    p[keep, 2] = rng.uniform(z_lo, z_hi, keep.sum())
    p[:5, 0] = w.x0  # exactly at the surface of the flat part
    t[5:30] = rng.choice([2.0, 3.0, 4.0, 0.0, -0.0], 25)  # exactly at the switches
    p[30:34] = (w.x0 + 1e-3, 0.0, 0.5 * (z_lo + z_hi))
    t[32:34] = 1.0
    t[30], t[31], p[32, 2], p[33, 2] = math.inf, math.nan, math.inf, math.nan
    F, bad = _check(env, t, p, v)
    assert (F[:, 0] > 0.0).sum() > 300 and (F[:, 0] == 0.0).sum() > 300
    assert bad[30] == isinstance(env.stiffness, penv.SineStiffness)  # sin(inf)
    assert bad[32] == (w.shape == "sine")


# -- one library per structure; what the C does not cover --------------------------------


def test_parameters_are_not_in_the_text():
    a = c_environment(Wall((0, 0, 1), (0, 0, 0.4), 1e5))
    b = c_environment(Wall((1, 0, 0), (0.3, 0, 0), 2.5e4))
    assert a.source == b.source and a.P != b.P
    assert c_environment(Wall((0, 0, 1), (0, 0, 0), 1e5, 10.0)).source != a.source
    assert "100000" not in a.source and "1e5" not in a.source
    e1 = penv.Environment(penv.Wall(0.5, "burr", 0.01, 0.1, 0.025), penv.KE_FIG3)
    e2 = penv.Environment(penv.Wall(0.7, "burr", 0.02, 0.2, 0.05), penv.SineStiffness(3e4, 1e3))
    assert c_environment(e1).source == c_environment(e2).source
    s1 = c_environment(penv.Environment(penv.Wall(0.5), penv.KE_FIG2))
    s2 = c_environment(penv.Environment(penv.Wall(0.6), penv.KE_CRACK))
    assert s1.source == s2.source and "40000" not in s1.source
    f1 = c_environment(FlatSurface(0.1, 1e5, mu=0.2))
    f2 = c_environment(SurfaceEnvironment(FlatSurface(0.0, 3e4, mu=0.7, v_eps=2e-3)))
    assert f1.source == f2.source


class _ForceOnly:
    def force(self, t, p, v):
        return np.zeros(3)


class _MyWall(Wall):
    pass


class _MyFlat(FlatSurface):
    pass


class _MyPaperEnv(penv.Environment):
    pass


class _MySine(penv.SineStiffness):
    pass


@pytest.mark.parametrize(
    "env",
    [
        _ForceOnly(),
        _MyWall((0, 0, 1), (0, 0, 0), 1e3),
        _MyFlat(0.0, 1e3),
        SurfaceEnvironment(_MyFlat(0.0, 1e3)),
        _MyPaperEnv(penv.Wall(0.5), penv.KE_FIG2),
        penv.Environment(penv.Wall(0.5), _MySine()),
        penv.Environment(penv.Wall(0.5), penv.SineStiffness(np.float32(4e4), 5e3)),
    ],
    ids=[
        "force_only",
        "wall_subclass",
        "flat_subclass",
        "surface_of_subclass",
        "paper_subclass",
        "schedule_subclass",
        "float32",
    ],  # fmt: skip
)
def test_unsupported(env):
    with pytest.raises(CompiledUnavailable, match="compiled simulator"):
        c_environment(env)


# -- the sensor ---------------------------------------------------------------------------


def _forces(rng, steps):
    f = np.empty((steps, 3))
    s = np.arange(steps) * 1e-3
    f[:, 0] = 2.0 * np.sin(3.0 * s)
    f[:, 1] = 0.0
    f[:, 2] = -20.0 * (1.0 - np.exp(-s)) + rng.standard_normal(steps)
    f[rng.random(steps) < 0.05, 0] = -0.0
    return f


def _py_sensor(state, f, nper, n_sub, h):
    out = np.full((nper, 3), np.nan)
    fail = -1
    for k in range(nper):
        try:
            out[k] = state.read()
        except ValueError:
            fail = k
            break
        for j in range(n_sub):
            state.advance(tuple(f[k * n_sub + j].tolist()), h)
    return out, fail


def _c_sensor_run(cs, f, nper, n_sub):
    ffi, lib, _ = build_library(cs.source + _SENSOR_WRAP, _SENSOR_CDEF, "test_csensor")
    P = np.array(cs.P, dtype=np.float64)
    S = np.array(cs.S0, dtype=np.float64)
    noise = np.ascontiguousarray(cs.noise, dtype=np.float64).reshape(-1)
    noise = noise if noise.size else np.zeros(3)
    f = np.ascontiguousarray(f, dtype=np.float64)
    Fm = np.full((nper, 3), np.nan)
    buf = ffi.from_buffer
    fail = lib.test_sensor_run(
        buf("double[]", P),
        buf("double[]", S),
        buf("double[]", noise),
        nper,
        n_sub,
        buf("double[]", f),
        buf("double[]", Fm),
    )
    return Fm, int(fail), S


def _rng_state(state):
    return copy.deepcopy(state._rng.bit_generator.state)


_SENSORS = [
    dict(noise_std=0.1, cutoff_hz=31.25, delay_samples=1, resolution=0.0, seed=3),
    dict(noise_std=0.1, cutoff_hz=31.25, delay_samples=3, resolution=0.05, seed=4),
    dict(noise_std=0.0, cutoff_hz=31.25, delay_samples=0, resolution=0.0, seed=0),
    dict(noise_std=0.0, cutoff_hz=math.inf, delay_samples=1, resolution=0.05, seed=0),
    dict(noise_std=0.3, cutoff_hz=math.inf, delay_samples=0, resolution=0.0, seed=7),
    dict(noise_std=0.02, cutoff_hz=7.81, delay_samples=3, resolution=1e-9, seed=8),
    dict(noise_std=0.1, cutoff_hz=100.0, delay_samples=256, resolution=0.025, seed=9),
]


@pytest.mark.parametrize("n_sub", [1, 8])
@pytest.mark.parametrize("kw", _SENSORS, ids=[str(i) for i in range(len(_SENSORS))])
def test_sensor(kw, n_sub):
    rng = np.random.default_rng(10)
    T, nper = 0.005, 2600
    sensor = ForceSensor(**kw)
    f0 = (0.5, -0.0, -3.0)
    f = _forces(rng, nper * n_sub)
    ref = sensor.start(f0, T)
    cs = c_sensor(ref, T, n_sub, nper)
    assert len(cs.S0) == SENSOR_S_HEAD + 3 * kw["delay_samples"]
    assert cs.noise.shape == (nper, 3)
    before = _rng_state(ref)
    Fm, fail, S = _c_sensor_run(cs, f, nper, n_sub)
    assert _rng_state(ref) == before  # c_sensor drew from a copy
    F_py, fail_py = _py_sensor(ref, f, nper, n_sub, T / n_sub)
    assert fail == fail_py == -1
    np.testing.assert_array_equal(_bits(Fm), _bits(F_py))
    if kw["resolution"] >= 0.01 and kw["delay_samples"] < 100:
        # round() gives the int 0 for -0.3: a reading of 0.0, never -0.0
        late = Fm[kw["delay_samples"] :]  # after the delay line's f0 (with its -0.0)
        assert (late == 0.0).sum() > 100 and not np.signbit(late[late == 0.0]).any()
    # the C state written back is the Python state: the runs go on equal
    st = sensor.start(f0, T)
    cs = c_sensor(st, T, n_sub, nper)
    _, _, S = _c_sensor_run(cs, f, nper, n_sub)
    cs.write_back(st, S)
    for name in ("reads", "_y0", "_y1", "_y2", "_h_last", "_a_last", "_i_noise"):
        assert getattr(st, name) == getattr(ref, name), name
    assert list(st._line) == list(ref._line)
    assert _rng_state(st) == _rng_state(ref)
    assert st._noise == ref._noise
    f2 = _forces(rng, 1100 * n_sub)
    a, _ = _py_sensor(ref, f2, 1100, n_sub, T / n_sub)
    b, _ = _py_sensor(st, f2, 1100, n_sub, T / n_sub)
    np.testing.assert_array_equal(_bits(a), _bits(b))


@pytest.mark.parametrize("stop", [0, 1, 700, 1023, 1024, 1025, 2049])
def test_sensor_part_way(stop):
    """A state read part-way through a noise block; C runs ``stop`` reads from it, then
    Python goes on from the written-back state."""
    rng = np.random.default_rng(11)
    T, n_sub = 0.005, 4
    sensor = ForceSensor(noise_std=0.1, delay_samples=2, resolution=0.01, seed=12)
    f_pre = _forces(rng, 300 * n_sub)
    f = _forces(rng, 2400 * n_sub)
    ref = sensor.start((0.0, 0.0, 0.0), T)
    _py_sensor(ref, f_pre, 300, n_sub, T / n_sub)
    st = sensor.start((0.0, 0.0, 0.0), T)
    _py_sensor(st, f_pre, 300, n_sub, T / n_sub)
    cs = c_sensor(st, T, n_sub, 2400)
    F_c, fail, S = _c_sensor_run(cs, f, stop, n_sub)
    F_py, _ = _py_sensor(ref, f, stop, n_sub, T / n_sub)
    assert fail == -1
    np.testing.assert_array_equal(_bits(F_c), _bits(F_py))
    cs.write_back(st, S)
    rest = f[stop * n_sub :]
    a, _ = _py_sensor(ref, rest, 2400 - stop, n_sub, T / n_sub)
    b, _ = _py_sensor(st, rest, 2400 - stop, n_sub, T / n_sub)
    np.testing.assert_array_equal(_bits(a), _bits(b))
    assert st.reads == ref.reads == 2700


@pytest.mark.parametrize(
    "kw, bad",
    [
        (dict(noise_std=0.1, delay_samples=1), math.nan),
        (dict(noise_std=0.0, delay_samples=0, cutoff_hz=math.inf), math.inf),
        (dict(noise_std=0.1, delay_samples=3, resolution=1e-9), 1e300),  # count overflows
        (dict(noise_std=0.0, delay_samples=0, cutoff_hz=math.inf, resolution=0.5), -math.inf),
    ],
)
def test_sensor_nonzero_where_read_raises(kw, bad):
    rng = np.random.default_rng(13)
    T, n_sub, nper = 0.005, 2, 400
    sensor = ForceSensor(**kw)
    f = _forces(rng, nper * n_sub)
    f[2 * 123 + 1, 2] = bad
    ref = sensor.start((0.0, 0.0, 0.0), T)
    cs = c_sensor(ref, T, n_sub, nper)
    Fm, fail, S = _c_sensor_run(cs, f, nper, n_sub)
    F_py, fail_py = _py_sensor(ref, f, nper, n_sub, T / n_sub)
    assert fail_py >= 0 and fail == fail_py
    np.testing.assert_array_equal(_bits(Fm[:fail]), _bits(F_py[:fail]))
    # S is the state before the failing read: written back, Python's read raises again
    st = sensor.start((0.0, 0.0, 0.0), T)
    cs.write_back(st, S)
    assert st.reads == ref.reads == fail
    with pytest.raises(ValueError):
        st.read()


def test_sensor_unsupported():
    with pytest.raises(CompiledUnavailable, match="SensorState"):
        c_sensor(object(), 0.005, 8, 10)
