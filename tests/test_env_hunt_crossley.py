"""The Hunt-Crossley wall (fti_analysis.env.HuntCrossleyWall).

* Its force is the closed form ``F = -max(k δ^n (1 + lam δ̇), 0) normal`` (δ > 0),
  computed here independently with numpy, at 400 seeded random points on random
  planes (to 1e-12 relative); inside, outside and withdrawing-fast points all occur.
* At n = 1: with lam = 0 it is ``Wall(ke=k)`` bit for bit; with lam > 0 it is, at each
  penetration δ, ``Wall(ke=k, damping=lam k δ)`` (the Hunt-Crossley damping grows with
  δ, so no constant Kelvin-Voigt damping equals it), and unlike a damped Wall its
  force is continuous at the contact edge.
* It never pulls, it is zero outside, ``fast()`` is ``force()`` exactly.
* Bad input is a ValueError/TypeError naming the parameter.
* Pressed by the paper's force-tracking law (PUMA 560, general simulator), the
  steady contact force is f_d and the penetration (f_d / k)^(1/n).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fti_analysis.env import Environment, HuntCrossleyWall, Wall, fast_force


def _unit(rng: np.random.Generator) -> np.ndarray:
    u = rng.normal(size=3)
    return u / np.linalg.norm(u)


def _closed_form(normal, point, k, n, lam, p, v) -> np.ndarray:
    """``-f_n normal`` written out with numpy, apart from the module's plain floats."""
    normal, point, p, v = (np.asarray(a, dtype=float) for a in (normal, point, p, v))
    delta = normal @ (point - p)
    rate = -normal @ v
    if delta <= 0.0:
        return np.zeros(3)
    fn = max(k * np.power(delta, n) * (1.0 + lam * rate), 0.0)
    return -fn * normal


def test_force_is_the_closed_form_at_seeded_random_points():
    rng = np.random.default_rng(20240515)
    kinds = {"outside": 0, "pressing": 0, "withdrawing fast": 0}
    for _ in range(400):
        normal = _unit(rng)
        point = rng.uniform(-1.0, 1.0, 3)
        k = 10.0 ** rng.uniform(3.0, 8.0)
        n = rng.uniform(0.5, 3.0)
        lam = rng.choice([0.0, rng.uniform(0.0, 2.0)])
        delta = rng.uniform(-1e-3, 3e-3)
        tangent = np.cross(normal, _unit(rng))
        p = point - delta * normal + rng.uniform(-0.5, 0.5) * tangent
        v = rng.uniform(-1.5, 1.5) * normal + rng.normal(size=3)
        wall = HuntCrossleyWall(normal, point, k, n, lam)
        want = _closed_form(normal, point, k, n, lam, p, v)
        got = wall.force(0.0, p, v)
        scale = k * max(delta, 0.0) ** n * (1.0 + lam * 1.5)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * scale + 1e-300)
        assert wall.depth(p) == pytest.approx(delta, rel=1e-9, abs=1e-14)
        if delta <= 0.0:
            kinds["outside"] += 1
        elif np.any(want != 0.0):
            kinds["pressing"] += 1
        else:
            kinds["withdrawing fast"] += 1
    assert min(kinds.values()) >= 10, kinds  # every branch drawn (measured 103, 268, 29)


def test_the_examples_numbers_by_hand():
    # 2e6 N/m^1.5 * (1e-4 m)^1.5 = 2 N; moving in at 0.1 m/s with lam = 0.5 s/m: x 1.05
    w = HuntCrossleyWall((0, 0, 1), (0, 0, 0), k=2e6, n=1.5, lam=0.5)
    assert w.force(0.0, (0, 0, -1e-4), (0, 0, 0))[2] == pytest.approx(-2.0, rel=1e-12)
    assert w.force(0.0, (0, 0, -1e-4), (0, 0, -0.1))[2] == pytest.approx(-2.1, rel=1e-12)
    assert w.force(0.0, (0, 0, -1e-4), (0, 0, 0.1))[2] == pytest.approx(-1.9, rel=1e-12)


def test_n1_without_damping_is_the_linear_wall_bit_for_bit():
    rng = np.random.default_rng(1)
    for _ in range(200):
        normal, point = _unit(rng), rng.uniform(-1.0, 1.0, 3)
        k = 10.0 ** rng.uniform(3.0, 7.0)
        hc, lin = HuntCrossleyWall(normal, point, k, 1.0), Wall(normal, point, ke=k)
        p = point - rng.uniform(-2e-3, 2e-3) * normal + 0.1 * rng.normal(size=3)
        v = rng.normal(size=3)
        assert hc.fast()(0.0, tuple(p), tuple(v)) == lin.fast()(0.0, tuple(p), tuple(v))
        assert hc.force(0.0, p, v).tolist() == lin.force(0.0, p, v).tolist()
        assert hc.depth(p) == lin.depth(p)


def test_n1_with_damping_is_a_wall_whose_damping_is_lam_k_delta():
    """Hunt-Crossley at n = 1: f_n = k δ + (lam k δ) δ̇, a Kelvin-Voigt wall only at each
    fixed δ.  A constant damping lam k (the tempting map) is off by the factor δ."""
    rng = np.random.default_rng(2)
    for _ in range(200):
        normal, point = _unit(rng), rng.uniform(-1.0, 1.0, 3)
        k, lam = 10.0 ** rng.uniform(3.0, 7.0), rng.uniform(0.1, 2.0)
        delta = rng.uniform(1e-5, 3e-3)
        p = point - delta * normal
        v = rng.uniform(-1.0, 1.0) * normal  # never faster out than 1/lam: never clamped
        hc = HuntCrossleyWall(normal, point, k, 1.0, lam)
        same = Wall(normal, point, ke=k, damping=lam * k * hc.depth(p))
        np.testing.assert_allclose(hc.force(0.0, p, v), same.force(0.0, p, v),
                                   rtol=1e-12, atol=1e-12 * k * delta)  # fmt: skip
    hc = HuntCrossleyWall((0, 0, 1), (0, 0, 0), 1e4, 1.0, lam=1.0)
    kv = Wall((0, 0, 1), (0, 0, 0), ke=1e4, damping=1e4)
    p, v = (0, 0, -1e-3), (0, 0, -0.1)  # 1 mm in, moving in at 0.1 m/s
    assert hc.force(0.0, p, v)[2] == pytest.approx(-11.0, rel=1e-12)  # 10 N + 1 1e4 1e-3 0.1
    assert kv.force(0.0, p, v)[2] == pytest.approx(-1010.0, rel=1e-12)  # 10 N + 1e4 0.1: x 100


def test_force_is_continuous_at_the_contact_edge_unlike_the_damped_wall():
    hc = HuntCrossleyWall((0, 0, 1), (0, 0, 0), 1e5, 1.0, lam=2.0)
    kv = Wall((0, 0, 1), (0, 0, 0), ke=1e5, damping=2e5 * 1e-3)
    v_in = (0.0, 0.0, -0.5)  # hitting the wall at 0.5 m/s
    for delta in (1e-6, 1e-9, 1e-12):
        assert abs(hc.force(0.0, (0, 0, -delta), v_in)[2]) <= 2.0 * 1e5 * delta
        assert abs(kv.force(0.0, (0, 0, -delta), v_in)[2]) >= 100.0  # c δ̇ = 100 N jump


@given(
    st.floats(-5e-3, 5e-3),
    st.floats(-10.0, 10.0),
    st.floats(-10.0, 10.0),
    st.floats(0.5, 3.0),
    st.floats(0.0, 5.0),
)
def test_never_pulls(delta, v_normal, v_tangent, n, lam):
    normal = np.array([1.0, 2.0, -2.0]) / 3.0
    w = HuntCrossleyWall(normal, (0.1, 0.2, 0.3), 5e5, n, lam)
    p = np.array([0.1, 0.2, 0.3]) - delta * normal
    v = v_normal * normal + v_tangent * np.array([2.0, -1.0, 0.0]) / np.sqrt(5.0)
    F = w.force(0.0, p, v)
    assert F @ normal <= 0.0  # the robot presses on the wall, never is pulled into it
    np.testing.assert_allclose(np.cross(F, normal), 0.0, atol=1e-12 * max(1.0, abs(F).max()))


@pytest.mark.parametrize("lam", [0.0, 0.7])
def test_zero_outside_and_on_the_plane_whatever_the_velocity(lam):
    w = HuntCrossleyWall((0, -1, 0), (0, 0.5, 0), 1e6, 1.5, lam)
    for y in (0.5, 0.5 - 1e-12, 0.4, -3.0):  # on the plane and in front of it (y <= 0.5)
        for v in ((0, 0, 0), (0, 5.0, 0), (0, -5.0, 0), (1.0, 1.0, 1.0)):
            assert w.force(0.0, (0.2, y, -0.1), v).tolist() == [0.0, 0.0, 0.0]
            assert w.fast()(0.0, (0.2, y, -0.1), v) == (0.0, 0.0, 0.0)
    assert w.force(0.0, (0.2, 0.5 + 1e-3, 0.0), (0, 0, 0))[1] > 0.0  # 1 mm in: pushes +y


def test_fast_is_force_exactly_and_is_what_the_simulator_calls():
    rng = np.random.default_rng(3)
    for lam in (0.0, 0.8):
        w = HuntCrossleyWall(_unit(rng), (0.0, 0.0, 0.3), 3e6, 1.7, lam)
        f, hot = w.fast(), fast_force(w)
        for _ in range(200):
            p = (0.0, 0.0, 0.3) - rng.uniform(-1e-3, 3e-3) * np.array(w.normal)
            p = p + 0.01 * rng.normal(size=3)
            v = rng.normal(size=3)
            pt, vt = tuple(p.tolist()), tuple(v.tolist())
            got = f(0.0, pt, vt)
            assert all(type(x) is float for x in got)  # plain floats, no numpy
            assert got == tuple(w.force(0.0, p, v).tolist()) == hot(0.0, pt, vt)


def test_is_a_frozen_environment_with_checked_fields():
    w = HuntCrossleyWall([0, 0, 1], np.array([0, 0, 0.4]), 2e6, 3 / 2)
    assert isinstance(w, Environment)
    assert w.normal == (0.0, 0.0, 1.0) and w.point == (0.0, 0.0, 0.4) and w.lam == 0.0
    assert type(w.k) is float and type(w.n) is float
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.k = 1.0
    HuntCrossleyWall((0, 0, 1), (0, 0, 0), 1.0, 0.5)  # both ends of N_RANGE accepted
    HuntCrossleyWall((0, 0, 1), (0, 0, 0), 1.0, 3.0)
    assert HuntCrossleyWall.N_RANGE == (0.5, 3.0)


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(normal=(0, 0, 2)), ValueError, "normal must be a unit 3-vector: its norm is 2"),
        (dict(normal=(1, 1, 0)), ValueError, "normal must be a unit 3-vector"),
        (dict(normal=(0, 0, 0)), ValueError, "normal must be a unit 3-vector, got the zero"),
        (dict(normal=(0, 1)), ValueError, "normal must be a unit 3-vector, got shape"),
        (dict(normal=(0, 0, np.nan)), ValueError, "normal must be finite"),
        (dict(point=(0, np.inf, 0)), ValueError, "point must be finite"),
        (dict(point=(0, 0)), ValueError, "point must be a 3-vector"),
        (dict(k=0.0), ValueError, "k must be positive, got 0.0"),
        (dict(k=-1e5), ValueError, "k must be positive"),
        (dict(k=np.nan), ValueError, "k must be finite"),
        (dict(k="1e5"), TypeError, "k must be a real number"),
        (dict(k=[1e5, 2e5]), TypeError, "k must be a single number"),
        (dict(n=0.49), ValueError, r"n must be within \[0.5, 3\], got 0.49"),
        (dict(n=3.01), ValueError, r"n must be within \[0.5, 3\], got 3.01"),
        (dict(n=0.0), ValueError, r"n must be within \[0.5, 3\]"),
        (dict(n=np.nan), ValueError, "n must be finite"),
        (dict(n=True), TypeError, "n must be a real number"),
        (dict(lam=-0.1), ValueError, "lam must be non-negative, got -0.1"),
        (dict(lam=np.nan), ValueError, "lam must be finite"),
        (dict(lam=None), TypeError, "lam must be a real number"),
    ],
)
def test_bad_parameters_are_refused_by_name(kwargs, error, match):
    args = dict(normal=(0, 0, 1), point=(0, 0, 0), k=1e5, n=1.5, lam=0.2)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        HuntCrossleyWall(**args)


def test_bad_force_and_depth_input_is_refused_by_name():
    w = HuntCrossleyWall((0, 0, 1), (0, 0, 0), 1e5, 1.5, 0.2)
    with pytest.raises(ValueError, match="t must be finite"):
        w.force(np.nan, (0, 0, 0), (0, 0, 0))
    with pytest.raises(TypeError, match="t must be a real number"):
        w.force("0", (0, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError, match="p must be finite"):
        w.force(0.0, (0, 0, np.nan), (0, 0, 0))
    with pytest.raises(ValueError, match="v must be a 3-vector"):
        w.force(0.0, (0, 0, 0), (0, 0))
    with pytest.raises(ValueError, match="p must be a 3-vector"):
        w.depth((0, 0, 0, 0))


@pytest.mark.parametrize("k, n, lam", [(2e6, 1.5, 0.5), (4e7, 2.0, 1.0)])
def test_force_tracking_presses_f_d_at_the_penetration_f_d_over_k_to_the_1_over_n(k, n, lam):
    """The PUMA 560 (six axes, plant = model, ideal sensor) approaching a Hunt-Crossley
    floor 5 mm below its tool under the paper's force-tracking law (impedance (41),
    adaptive law (17), f_d = 20 N) for 1.5 s at 200 Hz.  Over the last 0.3 s the
    pressing force is f_d within 1e-4 N and the penetration (f_d / k)^(1/n) within
    1e-6 of itself (measured: at most 8e-8 N and 2.5e-9).  The same run on the undamped
    wall (lam = 0) ends at the same rest point but differs on the way, by more than
    1e-3 N (measured 0.14 and 0.26 N): the damping acts."""
    from fti_analysis.controller import ApproachReference, ForceTrackingController
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
    from fti_analysis.paper.puma560 import LINKS6, Q_NOMINAL6
    from fti_analysis.robot import SerialArm, Tool
    from fti_analysis.sim import simulate

    arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)))
    T0 = arm.fkine(Q_NOMINAL6)
    fd = 20.0

    def run(lam_):
        wall = HuntCrossleyWall((0, 0, 1), T0[:3, 3] - (0, 0, 0.005), k=k, n=n, lam=lam_)
        ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)
        ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=fd)
        return wall, simulate(arm, ctrl, wall, Q_NOMINAL6, 1.5, n_sub=2)

    cpu = time.process_time()
    wall, res = run(lam)
    _, undamped = run(0.0)
    assert time.process_time() - cpu < 5.0
    assert not res.diverged and not undamped.diverged
    steady = res.t >= 1.2
    assert res.contact[steady].all()
    np.testing.assert_allclose(res.f_press_meas[steady], fd, rtol=0, atol=1e-4)
    np.testing.assert_allclose(res.f_press[steady], fd, rtol=0, atol=1e-4)
    depth = np.array([wall.depth(x) for x in res.x[steady]])
    np.testing.assert_allclose(depth, (fd / k) ** (1.0 / n), rtol=1e-6)
    np.testing.assert_allclose(undamped.f_press[-1], fd, rtol=0, atol=1e-4)
    assert np.max(np.abs(res.f_press - undamped.f_press)) > 1e-3
