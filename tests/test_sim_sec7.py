"""The general simulator on Sec. VII's objects: exactness on an ideal plant, friction,
convergence, divergence (three joints: the closed-form 3 x 3 path of the plant)."""

import math

import numpy as np
import pytest

from fti_analysis.controller import (
    ConstantForce,
    ForceTrackingController,
    ImpedanceGains,
    TravelReference,
)
from fti_analysis.paper.environment import Environment, StepStiffness, Wall
from fti_analysis.paper.scenarios import run
from fti_analysis.sim import SimulationDiverged, simulate, window_metrics

X_AXIS = (1.0, 0.0, 0.0)


class PointMass:
    """A Cartesian point mass (q = X, J = I): the plant on which Eq. (41) is exact."""

    def __init__(self, mass=1.0, g0=0.0, coulomb=0.0, viscous=0.0):
        self.mass, self.g0, self.coulomb, self.viscous = mass, g0, coulomb, viscous
        self.qlim = np.array([[-10.0, 10.0]] * 3)

    def fkine(self, q):
        return np.array(q, dtype=float)

    def gravity(self, q):
        return np.array([0.0, 0.0, self.mass * self.g0])

    def terms(self, q, qd):
        return self.mass * np.eye(3), self.gravity(q), np.eye(3), np.zeros(3)

    def unchecked_functions(self):
        m, g = self.mass, self.mass * self.g0
        eye = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)

        def terms(q, qd):
            return tuple(m * v for v in eye), (0.0, 0.0, g)

        def kin(q, qd):
            return tuple(q), None, eye, (0.0, 0.0, 0.0)

        return terms, kin


class ConstantTorque:
    """A controller stub holding a constant torque (for the friction tests)."""

    def __init__(self, tau, T=0.001):
        self.tau, self.T = tuple(tau), T
        self.fd = self.omega = 0.0
        self.contact = False
        self.direction = X_AXIS

    def reset(self, tau0, qd0):
        pass

    def step(self, t, q, qd, F):
        return self.tau


def _free_space_run(T):
    # ideal plant, exact model, no friction: x obeys (13), m x'' + b x' + k (x - x'_e) = fd
    plant = model = PointMass(mass=5.0)
    env = Environment(Wall(x0=1.0), StepStiffness(values=(40_000.0,), switch_times=()))
    g = ImpedanceGains(b=(40, 40, 40), k=(300, 100, 100), k_contact=(0, 100, 100))
    ref = TravelReference(xe_est=0.1, y=0.0, z0=0.0)
    c = ForceTrackingController(model, g, ref, X_AXIS, ConstantForce(20.0), T, 0.005,
                                contact_threshold=0.0)  # fmt: skip
    return simulate(plant, c, env, np.zeros(3), 1.0, n_sub=1)


def test_free_space_approach_follows_the_closed_form_of_eq_13():
    res = _free_space_run(0.0005)
    # x'' + 40 x' + 300 x = 300 x_eq, x_eq = 0.1 + 20/300, x(0) = x'(0) = 0: poles -10, -30
    x_eq = 0.1 + 20.0 / 300.0
    t = res.t
    exact = x_eq * (1 - 1.5 * np.exp(-10 * t) + 0.5 * np.exp(-30 * t))
    # zero-order hold + TDC's one-sample delay: error O(T), below 1 % of x_eq at T = 0.5 ms
    assert np.max(np.abs(res.x[:, 0] - exact)) < 0.01 * x_eq
    # and it shrinks with T (first order)
    res2 = _free_space_run(0.001)
    exact2 = x_eq * (1 - 1.5 * np.exp(-10 * res2.t) + 0.5 * np.exp(-30 * res2.t))
    e1 = np.max(np.abs(res.x[:, 0] - exact))
    e2 = np.max(np.abs(res2.x[:, 0] - exact2))
    assert 1.5 < e2 / e1 < 2.5


def test_contact_settles_at_fd_on_a_flat_wall_for_any_stiffness():
    for ke in (20_000.0, 80_000.0):
        plant = PointMass(mass=8.0, g0=9.81)
        model = PointMass(mass=5.0, g0=0.0)  # wrong mass, no gravity: TDC must absorb it
        env = Environment(Wall(x0=0.05), StepStiffness(values=(ke,), switch_times=()))
        g = ImpedanceGains(b=(440, 40, 440), k=(300, 100, 300), k_contact=(0, 100, 100))
        ref = TravelReference(xe_est=0.08, y=0.0, z0=0.0)
        c = ForceTrackingController(model, g, ref, X_AXIS, ConstantForce(20.0), 0.001, 0.005,
                                    contact_threshold=0.0)  # fmt: skip
        res = simulate(plant, c, env, np.zeros(3), 3.0, n_sub=1)
        assert not res.diverged
        assert res.f[-1, 0] == pytest.approx(20.0, abs=0.01)
        assert res.x[-1, 0] == pytest.approx(0.05 + 20.0 / ke, abs=1e-6)  # penetration fd/ke


def test_coulomb_friction_holds_a_joint_below_breakaway_and_slides_above():
    # no gravity, 2 kg point mass, Coulomb 5 N: 4 N along x sticks, 9 N slides at 2 m/s^2
    plant = PointMass(mass=2.0, coulomb=5.0)
    env = Environment(Wall(x0=5.0), StepStiffness(values=(1.0,), switch_times=()))
    stuck = simulate(plant, ConstantTorque((4.0, 0.0, 0.0)), env, np.zeros(3), 0.5, n_sub=1)
    assert np.all(stuck.qd == 0.0) and np.all(stuck.q == 0.0)
    slide = simulate(plant, ConstantTorque((9.0, -3.0, 0.0)), env, np.zeros(3), 0.5, n_sub=1)
    assert slide.qd[-1, 0] == pytest.approx(2.0 * 0.5, rel=1e-9)
    assert slide.qd[-1, 1] == 0.0  # the -3 N axis stays stuck


def test_a_sliding_joint_stops_and_sticks_instead_of_chattering():
    # start at 0.1 m/s with no drive: Coulomb 5 N on 2 kg decelerates at 2.5 m/s^2 and
    # must stop at t = 0.04 s, x = 0.1^2 / (2 * 2.5) = 2 mm, then stay exactly at rest
    plant = PointMass(mass=2.0, coulomb=5.0)
    env = Environment(Wall(x0=5.0), StepStiffness(values=(1.0,), switch_times=()))

    class Kick(ConstantTorque):
        def step(self, t, q, qd, F):
            return (200.0 + 5.0, 0.0, 0.0) if t < 0.0005 else (0.0, 0.0, 0.0)

    res = simulate(plant, Kick((0, 0, 0), T=0.0005), env, np.zeros(3), 0.2, n_sub=1)
    v0 = res.qd[1, 0]
    assert v0 == pytest.approx(0.05, rel=1e-9)  # 200 N on 2 kg for 0.5 ms
    stop = v0 / 2.5
    after = res.t > res.t[1] + stop + 0.001
    assert np.all(res.qd[after, 0] == 0.0)
    assert res.q[-1, 0] == pytest.approx(0.5 * 200 / 2 * 0.0005**2 + v0**2 / 5.0, rel=1e-3)


def test_rk4_substeps_converge_on_the_puma_crack_scenario():
    a = run("fig8", duration=4.0)
    b = run("fig8", duration=4.0, n_sub=4)
    # one RK4 step per 1-ms period vs four: force traces agree within 0.2 N everywhere
    assert np.max(np.abs(a.f_press - b.f_press)) < 0.2
    assert np.sqrt(np.mean((a.f_press - b.f_press) ** 2)) < 0.02


def test_divergence_stops_the_run_and_reports_when_and_why():
    # b = 600 at 200 Hz with an exact inner loop: the velocity pole 1 - bT/m = -2
    res = run("fig3_eta0.2", T=0.005, model="exact")
    assert res.diverged and res.t_diverged < 1.0
    assert "exceeds" in res.reason or "not finite" in res.reason
    assert len(res.t) == round(res.t_diverged / 0.005)
    assert math.isnan(window_metrics(res)["t_contact"]) or res.metrics["t_diverged"] > 0
    with pytest.raises(SimulationDiverged, match="diverged at t ="):
        run("fig3_eta0.2", T=0.005, model="exact", raise_on_divergence=True)


def test_bad_simulation_input_raises_value_error():
    plant = PointMass()
    env = Environment(Wall(x0=5.0), StepStiffness(values=(1.0,), switch_times=()))
    with pytest.raises(ValueError, match="duration"):
        simulate(plant, ConstantTorque((0, 0, 0)), env, np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="n_sub"):
        simulate(plant, ConstantTorque((0, 0, 0)), env, np.zeros(3), 1.0, n_sub=0)


def test_the_arms_unchecked_functions_agree_with_the_public_api_and_share_one_evaluation():
    from fti_analysis.paper.arm import true_arm

    arm = true_arm()
    terms, kin = arm.unchecked_functions()
    rng = np.random.default_rng(3)
    for _ in range(5):  # alternating states: the shared evaluation must follow (q, qd)
        q, qd = np.array([0.1, 0.8, -2.9]) + 0.1 * rng.normal(size=3), rng.normal(size=3)
        D, h, J, jdqd = arm.terms(q, qd)
        Du, hu = terms(q.tolist(), qd.tolist())
        p, R, Ju, jdu = kin(q.tolist(), qd.tolist())
        np.testing.assert_allclose(np.reshape(Du, (3, 3)), D, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(hu, h, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(np.reshape(Ju, (3, 3)), J, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(jdu, jdqd, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(p, arm.fkine(q), rtol=1e-13)
        assert R is None  # the three-link arm's task is the position only
        # kin at another velocity (no terms call in between) is not the stale evaluation
        _, _, _, jd2 = kin(q.tolist(), (2 * qd).tolist())
        np.testing.assert_allclose(jd2, arm.jdot_qdot(q, 2 * qd), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"tau0": [0.0, np.nan, 0.0]}, "tau0"),
        ({"tau0": [0.0, 0.0]}, "tau0"),
        ({"q0": [0.0, 0.0, np.inf]}, "q0"),
        ({"q0": [0.0, 0.0]}, "q0"),
        ({"q0": [0.0, 11.0, 0.0]}, "q0"),  # PointMass limits are +-10
        ({"n_sub": 2.5}, "n_sub"),
    ],
)
def test_bad_initial_state_raises_value_error_naming_it(kw, name):
    plant = PointMass()
    env = Environment(Wall(x0=5.0), StepStiffness(values=(1.0,), switch_times=()))
    args = {"q0": np.zeros(3), "duration": 0.01, **kw}
    with pytest.raises(ValueError, match=rf"^{name} must"):
        simulate(plant, ConstantTorque((0, 0, 0)), env, **args)


def test_q0_outside_the_puma_joint_limits_raises_instead_of_a_zero_sample_run():
    from fti_analysis.paper.arm import true_arm
    from fti_analysis.paper.puma560 import Q_READY

    plant = true_arm()
    q0 = np.array(Q_READY, dtype=float)
    q0[1] = plant.qlim[1, 1] + 0.01
    env = Environment(Wall(x0=5.0), StepStiffness(values=(1.0,), switch_times=()))
    with pytest.raises(ValueError, match="q0 must lie within the joint limits: joint 2"):
        simulate(plant, ConstantTorque((0, 0, 0)), env, q0, 0.01)


def test_explicit_tau0_is_the_controllers_torque_memory():
    plant = PointMass()
    env = Environment(Wall(x0=5.0), StepStiffness(values=(1.0,), switch_times=()))
    seen = {}

    class Recorder(ConstantTorque):
        def reset(self, tau0, qd0):
            seen["tau0"] = tuple(float(v) for v in tau0)

    simulate(plant, Recorder((0, 0, 0)), env, np.zeros(3), 0.01, tau0=(1.0, 2.0, 3.0))
    assert seen["tau0"] == (1.0, 2.0, 3.0)
