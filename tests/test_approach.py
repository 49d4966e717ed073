"""The one-axis loop with unilateral contact: its contact mode, its cycles, its limits.

The brute-force comparison (an ODE reference written from the semantics alone) is
in ``test_approach_brute.py`` and the full-robot one in ``test_approach_robot.py``.
Here: the hybrid engine's contact mode against the design engine's period map (a
different construction: dimensionless, from ``_loopmap``), the bouncing cycle's
fixed point and multipliers against finite differences and a long simulation, the
speed limit's two sides, the design with an approach speed and an impedance
search, and bad input.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis.design import ApproachResponse, ForceLoop, Sensor
from fti_analysis.design import _approach as A

SEED = 20261224

#: The KR210-like loop of the contact-transition story (the one-axis loop only):
#: m = 200, b = 6000, 500 Hz, the JR3-like sensor.
KR = dict(m=200.0, b=6000.0, lam=0.002, sensor=Sensor(31.25, 1))


def random_loops(n: int, rng) -> list[ForceLoop]:
    out = []
    for _ in range(n):
        m = float(rng.uniform(2.0, 300.0))
        T = float(rng.choice([0.0005, 0.001, 0.002, 0.005]))
        N = int(rng.choice([1, 2, 3, 5]))
        cut = None if rng.random() < 0.3 else float(rng.uniform(15.0, 300.0))
        sen = Sensor(cut, int(rng.integers(0, 3)))
        kw = {}
        if rng.random() < 0.5:
            mr = m * float(rng.uniform(0.3, 3.0))
            kw = dict(inner="tdc", robot_mass=mr, model_mass=mr * float(rng.uniform(0.7, 1.3)))
        out.append(
            ForceLoop(
                m, m * float(rng.uniform(5.0, 80.0)), N * T, T=T,
                update=str(rng.choice(["literal", "immediate"])), sensor=sen, **kw,
            )
        )  # fmt: skip
    return out


def test_contact_mode_is_the_design_engines_loop():
    """In contact with the flag on, the hybrid loop's period map has the poles of
    ForceLoop.poles (built independently, in dimensionless form, by _loopmap), and
    its equilibrium is the set-point on the wall: p = f_d/k_e, every force f_d."""
    rng = np.random.default_rng(SEED)
    worst = 0.0
    for loop in random_loops(40, rng):
        ke = float(10 ** rng.uniform(3.0, 6.0))
        eta = float(rng.uniform(0.0, 0.5))
        hl = A.HybridLoop(loop, eta, ke, 20.0, 1.0, 20.0 / loop.b)
        M, xeq = A.contact_period_map(hl)
        ref = loop.poles(eta, ke)
        got = np.linalg.eigvals(M)
        # the poles that matter; the cluster at z = 0 (the delay line, e_prev, a
        # fast filter) is a multiple eigenvalue, ill conditioned in both (a
        # perturbation ε moves it by ε^(1/k)): both only have to keep it near 0
        big_ref, big_got = ref[np.abs(ref) > 1e-2], got[np.abs(got) > 1e-2]
        assert big_ref.size == big_got.size, (loop, ke, eta, ref, got)
        assert np.all(np.abs(ref[np.abs(ref) <= 1e-2]) < 1e-2)
        for z in big_ref:
            err = float(np.min(np.abs(big_got - z)))
            worst = max(worst, err)
            assert err < 1e-9, (loop, ke, eta, z, got)
        assert xeq[0] == pytest.approx(20.0 / ke, rel=1e-9)
        if hl.i_s is not None:
            assert xeq[hl.i_s] == pytest.approx(20.0, rel=1e-9)
        assert abs(xeq[1]) < 1e-12 * 20.0 / ke / loop.T + 1e-15
    assert worst < 1e-9


def test_free_approach_is_exact_before_the_impact():
    """Before the wall the steady approach is a straight line; the impact is at phase λ."""
    loop = ForceLoop(**KR, T=0.001)
    r = loop.approach_response(0.003, 1e5, speed=0.05, phase=0.3, duration=0.2)
    assert r.impact_time == pytest.approx(0.3 * loop.lam, abs=1e-15)
    before = r.t < r.impact_time
    p0 = -0.05 * 0.3 * loop.lam
    np.testing.assert_allclose(r.position[before], p0 + 0.05 * r.t[before], atol=1e-18)
    assert np.all(r.force[before] == 0.0) and not np.any(r.contact[before])


def test_contact_is_detected_as_the_controller_does():
    """The flag is the measured (filtered, one tick late) force above the threshold:
    with a 31.25 Hz filter and a 1-tick delay it rises ticks after the impact."""
    loop = ForceLoop(**KR)
    r = loop.approach_response(0.003, 2e5, speed=0.01, duration=0.3, cycle=False)
    first = int(np.argmax(r.contact))
    assert r.measured[first] > 1.0 >= r.measured[first - 1]
    # one tick late: the measured force is the previous tick's filter output, which
    # at the impact tick's successor is still below the true force
    k_imp = int(np.ceil(r.impact_time / loop.T))
    assert r.measured[k_imp] == 0.0
    assert first > k_imp + 1


def test_bounce_cycle_is_a_verified_fixed_point():
    """The KR210-like loop with the return speed of a free-space spring (the full
    robot's persistent bounce): a stable periodic orbit beside a stable equilibrium.
    Its fixed point is verified by the residual, its multipliers by a central
    finite-difference Jacobian of the return map, its stability by a long run."""
    loop = ForceLoop(**KR, inner="tdc", robot_mass=276.0, model_mass=271.0)
    r = loop.approach_response(0.00337, 2e5, speed=0.0396, return_speed=0.02, duration=6.0)
    assert r.outcome == "bounces" and r.equilibrium_stable and r.coexists
    c = r.cycle
    assert c is not None
    assert c.residual < 1e-12
    assert c.periods * loop.lam == pytest.approx(c.period, rel=1e-12)
    assert 0.10 < c.period < 0.16  # the full robot's 0.126 s (test_approach_robot)
    assert c.contact_losses == 1 and 20.0 < c.peak_force < 50.0
    assert c.stable and c.coexists
    hl = A.HybridLoop(loop, 0.00337, 2e5, 20.0, 1.0, 0.02)
    sc = A._scale(hl)
    dyn = hl.dyn
    x = c.state
    q = c.periods
    jfd = np.zeros((dyn.size, dyn.size))
    for i, k in enumerate(dyn):
        h = 1e-6 * sc[k]
        xp, xm = x.copy(), x.copy()
        xp[k] += h
        xm[k] -= h
        _, ep, _ = A.run(hl, xp, q, seen=True, record=False, jacobian=True)
        _, em, _ = A.run(hl, xm, q, seen=True, record=False, jacobian=True)
        jfd[:, i] = (ep[dyn] - em[dyn]) / (2 * h)
    mu = np.linalg.eigvals(jfd)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    np.testing.assert_allclose(np.abs(mu[:3]), np.abs(c.multipliers[:3]), rtol=1e-4)
    # a small kick decays back onto the orbit
    xk = x.copy()
    xk[0] += 1e-3 * sc[0]
    for _ in range(10):
        _, xk, _ = A.run(hl, xk, 10 * q, seen=True, record=False, jacobian=True)
    assert np.linalg.norm((xk[dyn] - x[dyn]) / sc[dyn]) < 1e-6


def test_unstable_contact_loop_bounces_without_blowing_up():
    """Above η* the contact equilibrium is unstable, and the unilateral wall turns
    the growth into bouncing: the outcome is "bounces", not "diverges"."""
    loop = ForceLoop(**KR)
    eta = 1.3 * float(loop.eta_bound(2e5))
    r = loop.approach_response(eta, 2e5, speed=0.005, duration=4.0)
    assert not r.equilibrium_stable
    assert r.outcome == "bounces" and not r.coexists
    assert r.contact_losses > 3 and r.peak_force < 1e4


@pytest.mark.parametrize("ke", [2e4, 2e5])
def test_speed_limit_has_a_loss_just_above(ke):
    loop = ForceLoop(**KR)
    lim = loop.approach_speed_limit(0.00337, ke, ke, full_output=True)
    assert 0.0 < lim.speed < math.inf and lim.ke == ke
    assert loop.approach_response(0.00337, ke, speed=lim.speed, cycle=False).contact_losses == 0
    up = loop.approach_response(0.00337, ke, speed=lim.speed * (1 + 2 * A.SPEED_RTOL), cycle=False)
    assert up.contact_losses >= 1
    for f in (0.9, 0.5, 0.25):
        r = loop.approach_response(0.00337, ke, speed=f * lim.speed, cycle=False)
        assert r.contact_losses == 0


def test_speed_limit_over_a_range_is_the_least():
    loop = ForceLoop(**KR)
    lim = loop.approach_speed_limit(0.00337, 2e4, 2e5, num=5, full_output=True)
    assert lim.speed == pytest.approx(float(np.min(lim.speeds)), rel=1e-12)
    assert lim.speed == pytest.approx(loop.approach_speed_limit(0.00337, 2e5, 2e5), rel=1e-9)
    assert lim.ke == pytest.approx(2e5, rel=1e-9)


def test_speed_limit_of_an_unstable_loop_is_zero():
    loop = ForceLoop(**KR)
    eta = 1.2 * float(loop.eta_bound(2e5))
    lim = loop.approach_speed_limit(eta, 2e5, 2e5, full_output=True)
    assert lim.speed == 0.0 and "not stable" in lim.reason


def test_speed_limit_without_adaptation():
    """η = 0: the integrator of (17) is marginal, so there is no certificate and the
    no-loss runs end at the horizon.  On the soft wall the contact is overdamped
    (ζ = b/(2√(m k_e)) = 1.5): no speed makes the tip leave; on the stiff one (ζ =
    0.47) it rebounds, and the limit has a loss just above it."""
    loop = ForceLoop(**KR)
    soft = loop.approach_speed_limit(0.0, 2e4, 2e4, full_output=True)
    assert soft.speed == math.inf and "no contact loss up to 100 m/s" in soft.reason
    r = loop.approach_response(0.0, 2e4, speed=10.0, duration=3.0, cycle=False)
    assert r.contact_losses == 0
    stiff = loop.approach_speed_limit(0.0, 2e5, 2e5, full_output=True)
    assert 0.0 < stiff.speed < 1.0 and "horizon" in stiff.reason
    below = loop.approach_response(0.0, 2e5, speed=0.9 * stiff.speed, cycle=False)
    above = loop.approach_response(0.0, 2e5, speed=1.1 * stiff.speed, cycle=False)
    assert below.contact_losses == 0 and above.contact_losses >= 1


def test_design_keeps_contact_at_the_approach_speed():
    """A design asked for 5 mm/s keeps contact at it over the range; one asked for
    40 mm/s is infeasible, and its slower-approach remedy keeps contact."""
    loop = ForceLoop(**KR)
    d = loop.design(2e4, 2e5, approach_speed=0.005)
    assert d.feasible and d.approach_speed == 0.005
    assert d.approach_speed_limit > 0.005
    for ke in (2e4, 2e5, d.approach_ke):
        assert loop.approach_response(d.eta, ke, speed=0.005, cycle=False).contact_losses == 0
    row = dict(d.rows())["approach speed limit"]
    assert f"{1e3 * d.approach_speed_limit:.4g} mm/s" in row
    assert d.as_dict()["approach_speed_limit"] == d.approach_speed_limit


def test_design_with_an_impedance_search_finds_a_b_that_keeps_contact():
    loop = ForceLoop(**KR)
    d = loop.design(2e4, 2e5, approach_speed=0.04, b_range=(2000.0, 30000.0))
    assert d.feasible and d.loop.b != loop.b and d.loop.m == loop.m
    assert len(d.impedance_search) == 7
    assert d.approach_speed_limit > 0.04
    chosen = [row for row in d.impedance_search if row["b"] == d.loop.b]
    assert chosen and chosen[0]["feasible"]
    # no feasible b of the grid with a faster worst-case decay kept contact
    faster = [
        row for row in d.impedance_search
        if row["feasible"] and row["decay_rate"] > d.decay_rate * (1 + 1e-12)
    ]  # fmt: skip
    assert all(row["approach_speed_limit"] <= 0.04 for row in faster)
    r = d.loop.approach_response(d.eta, d.approach_ke, speed=0.04, cycle=False)
    assert r.contact_losses == 0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(speed=0.0), "speed"),
        (dict(speed=-1.0), "speed"),
        (dict(speed=math.nan), "speed"),
        (dict(speed="fast"), "speed"),
        (dict(speed=[0.1]), "speed"),
        (dict(speed=1e300), "speed"),
        (dict(speed=1e-300), "speed"),
        (dict(speed=0.01, fd=1e300), "fd"),
        (dict(speed=0.01, phase=1.0), "phase"),
        (dict(speed=0.01, phase=-0.1), "phase"),
        (dict(speed=0.01, fd=1.0), "fd"),
        (dict(speed=0.01, fd=0.0), "fd"),
        (dict(speed=0.01, contact_threshold=-1.0), "contact_threshold"),
        (dict(speed=0.01, return_speed=-0.01), "return_speed"),
        (dict(speed=0.01, phase=0.9, duration=0.001), "duration"),
        (dict(speed=0.01, duration=1e9), "duration"),
        (dict(speed=0.01, cycle=1), "cycle"),
    ],
)
def test_approach_response_bad_input(kwargs, match):
    loop = ForceLoop(**KR, T=0.0005)
    with pytest.raises((ValueError, TypeError), match=match):
        loop.approach_response(0.003, 2e5, **kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(approach_speed=0.0), "approach_speed"),
        (dict(approach_speed=math.inf), "approach_speed"),
        (dict(approach_speed="slow"), "approach_speed"),
        (dict(b_range=(0.0, 1e4)), "b_range"),
        (dict(b_range=(2e4, 1e4)), "b_range"),
        (dict(b_range=5000.0), "b_range"),
        (dict(m_range=(-1.0, 10.0)), "m_range"),
        (dict(approach_speed=0.01, fd=0.5), "fd"),
    ],
)
def test_design_bad_input(kwargs, match):
    loop = ForceLoop(**KR)
    with pytest.raises((ValueError, TypeError), match=match):
        loop.design(2e4, 2e5, **kwargs)


def test_speed_limit_bad_input():
    loop = ForceLoop(**KR)
    for kwargs, match in [
        (dict(num=0), "num"),
        (dict(full_output="yes"), "full_output"),
        (dict(phase=2.0), "phase"),
    ]:
        with pytest.raises((ValueError, TypeError), match=match):
            loop.approach_speed_limit(0.003, 2e4, 2e5, **kwargs)
    with pytest.raises(ValueError, match="ke_min"):
        loop.approach_speed_limit(0.003, 2e5, 2e4)


def test_response_type():
    r = ForceLoop(**KR).approach_response(0.003, 2e5, speed=0.004)
    assert isinstance(r, ApproachResponse)
    assert r.outcome in A.OUTCOMES
    assert r.t.shape == r.force.shape == r.measured.shape == r.position.shape == r.contact.shape
