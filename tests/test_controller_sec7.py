"""The Sec. VII controller: the general ForceTrackingController on the three-link arm.

The position task (3-D translational impedance, force along x) with the laws (41), (17),
(42) and (4), checked against formulas written out here with numpy, independently of
the controller's plain-float laws.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fti_analysis.controller import (
    BurrForceStep,
    ConstantForce,
    ForceTrackingController,
    ImpedanceGains,
    TravelReference,
    adaptive_update,
    computed_torque,
    impedance_command,
    resolve_acceleration,
    tdc_torque,
)
from fti_analysis.paper.arm import nominal_arm
from fti_analysis.paper.puma560 import Q_READY

M, B, KC, KF = [1.0, 1.0, 1.0], [440.0, 40.0, 440.0], [0.0, 100.0, 100.0], [300.0, 100.0, 300.0]
X_AXIS = (1.0, 0.0, 0.0)
ZERO = (0.0, 0.0, 0.0)


def _v(X, Xd, Xr, Xrd, Xrdd, fd, fe, omega, k, contact):
    return impedance_command(X, Xd, ZERO, (Xr, Xrd, Xrdd), M, B, k, X_AXIS, fd, fe, omega, contact)


def test_contact_law_41_is_m_xdd_plus_b_xd_equals_fd_minus_fe_plus_b_omega():
    # x'_e constant, so (16) reads m x'' + b x' = fd - fe + b Omega (Eq. (15) with Omega)
    v = _v([0.6, 0.1, 0.5], [0.01, 0, 0], [0.63, 0.1, 0.5], ZERO, ZERO, 20.0, 15.0, 0.002, KC, True)
    assert len(v) == 3  # the position task: no rotation rows
    assert v[0] == pytest.approx((20.0 - 15.0 - 440.0 * 0.01 + 440.0 * 0.002) / 1.0)
    assert v[1] == 0.0 and v[2] == 0.0


def test_free_space_law_13_drives_toward_xe_est_plus_fd_over_k():
    # m e'' + b e' + k e' = -fd with e' = x'_e - x: at rest at x the command is (fd + k e')/m
    v = _v([0.6, 0.1, 0.5], ZERO, [0.63, 0.1, 0.5], ZERO, ZERO, 20.0, 0.0, 5.0, KF, False)
    assert v[0] == pytest.approx(20.0 + 300.0 * 0.03)  # Omega unused in free space
    x_eq = 0.63 + 20.0 / 300.0  # equilibrium of (13)
    v_eq = _v([x_eq, 0.1, 0.5], ZERO, [0.63, 0.1, 0.5], ZERO, ZERO, 20.0, 0.0, 0.0, KF, False)
    assert v_eq[0] == pytest.approx(0.0, abs=1e-12)


def test_position_axes_are_a_mass_spring_damper_on_the_reference():
    v = _v(
        [0.6, 0.1, 0.5], [0, 0.02, -0.05], [0.63, 0.11, 0.49], [0, 0, -0.05], [0, 0, 0.1],
        20.0, 20.0, 0.0, KC, True,
    )  # fmt: skip
    assert v[1] == pytest.approx(40.0 * (0 - 0.02) + 100.0 * 0.01)
    assert v[2] == pytest.approx(0.1 + 440.0 * 0.0 + 100.0 * (-0.01))


def test_adaptive_law_17_integrates_force_error_over_b():
    omega = 0.0
    for _ in range(10):
        omega = adaptive_update(omega, 20.0 - 11.2, 0.3, 440.0)
    assert omega == pytest.approx(10 * 0.3 * 8.8 / 440.0)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.floats(-5, 5), min_size=3, max_size=3),
    st.lists(st.floats(-50, 50), min_size=3, max_size=3),
)
def test_tdc_realizes_u_exactly_when_the_model_is_exact_and_hbar_constant(u, hbar):
    # plant D q'' + hbar = tau with constant hbar: TDC (42) estimates hbar from the previous
    # sample, so q'' = u exactly (Sec. VI, Eq. (43) with epsilon = 0)
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 3))
    D = A @ A.T + 3 * np.eye(3)
    hbar = np.array(hbar)
    qdd_prev = rng.normal(size=3)
    tau_prev = D @ qdd_prev + hbar
    J = np.eye(3) + 0.1 * rng.normal(size=(3, 3))
    jdqd = rng.normal(size=3)
    V = J @ np.array(u) + jdqd
    T = 0.001
    qd_prev = rng.normal(size=3)
    qd = qd_prev + T * qdd_prev
    ua = resolve_acceleration(J.ravel().tolist(), (V - jdqd).tolist(), qd.tolist(), 3)
    tau = np.array(tdc_torque(D.ravel().tolist(), ua, qd.tolist(), qd_prev.tolist(),
                              tau_prev.tolist(), T))  # fmt: skip
    assert np.allclose(np.linalg.solve(D, tau - hbar), u, atol=1e-7)


def test_computed_torque_4_on_the_exact_model_gives_task_acceleration_v():
    arm = nominal_arm()
    q, qd = np.array(Q_READY), np.array([0.05, -0.1, 0.2])
    D, h, J, jdqd = arm.terms(q, qd)
    V = np.array([1.0, -0.5, 0.3])
    Fe = np.array([20.0, 0.0, 0.0])
    u = resolve_acceleration(J.ravel().tolist(), (V - jdqd).tolist(), qd.tolist(), 3)
    tau = computed_torque(D.ravel().tolist(), h.tolist(), u, J.ravel().tolist(), Fe.tolist())
    qdd = arm.forward_dynamics(q, qd, tau, J.T @ Fe)
    assert np.allclose(J @ qdd + jdqd, V, atol=1e-9)


def _controller(inner="tdc", eta=0.3, fd=None):
    g = ImpedanceGains(b=B, k=KF, k_contact=KC)
    ref = TravelReference(xe_est=0.626, y=-0.15, z0=0.657, v=-0.05, t_start=1.0)
    return ForceTrackingController(
        nominal_arm(), g, ref, X_AXIS, ConstantForce(20.0) if fd is None else fd, 0.001, 0.005,
        eta=eta, inner=inner, contact_threshold=0.0,
    )  # fmt: skip


def _expected_torque(inner, q, qd, fe, omega, tau_prev, qd_prev, t, ref, T=0.001):
    """Eqs. (41) + (42)/(4) written out with numpy on the public arm API."""
    arm = nominal_arm()
    D, h, J, jdqd = arm.terms(q, qd)
    X, Xd = arm.fkine(q), J @ qd
    Xr, Xrd, Xrdd = ref(t)
    m, b, k = np.array(M), np.array(B), np.array(KC)
    V = Xrdd + (b * (Xrd - Xd) + k * (Xr - X)) / m
    V[0] = (20.0 - fe + b[0] * (-Xd[0] + omega)) / m[0]  # (41), the force line
    u = np.linalg.solve(J, V - jdqd)
    if inner == "tdc":
        return D @ (u - (qd - qd_prev) / T) + tau_prev
    return D @ u + h + J.T @ np.array([fe, 0.0, 0.0])


@pytest.mark.parametrize("inner", ["tdc", "ct"])
def test_controller_step_is_the_composition_of_the_laws(inner):
    c = _controller(inner)
    assert c.task == "position" and c.rows == 3
    q, qd = np.array(Q_READY) + 0.01, np.array([0.02, -0.03, 0.05])
    tau_prev, qd_prev = np.array([1.0, 80.0, 20.0]), np.array([0.01, -0.02, 0.04])
    c.reset(tau_prev, qd_prev)
    fe, t = 15.0, 1.5
    tau = np.array(c.step(t, tuple(q), tuple(qd), (fe, 0.0, 0.0)))
    # first adaptation instant uses the error before the first sample (0): Omega = 0
    expected = _expected_torque(inner, q, qd, fe, 0.0, tau_prev, qd_prev, t, c.reference)
    assert np.allclose(tau, expected, rtol=1e-10, atol=1e-9)
    assert c.contact and c.fd == 20.0 and c.f_press_meas == fe
    assert np.allclose(c.xd, nominal_arm().jacobian(q) @ qd, rtol=1e-12)


def test_adaptation_runs_every_lam_with_the_previous_samples_error():
    c = _controller(eta=0.3)
    c.reset((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    q, qd = tuple(np.array(Q_READY).tolist()), (0.0, 0.0, 0.0)
    for _ in range(11):  # samples 0..10 -> adaptation instants 0, 5, 10
        c.step(1.0, q, qd, (11.2, 0.0, 0.0))
    # instant 0 stores e = 8.8 (Omega stays 0); instants 5 and 10 add eta*8.8/b each
    assert c.omega == pytest.approx(2 * 0.3 * 8.8 / 440.0)


def test_burr_detector_steps_fd_once_the_tool_retreats_by_drop():
    fd = BurrForceStep(f0=20.0, f1=40.0, drop=0.002, t_arm=1.0)
    assert fd(0.5, 0.40, True) == 20.0  # before arming: ignored
    assert fd(1.1, 0.6005, True) == 20.0
    assert fd(2.0, 0.5990, True) == 20.0  # 1.5 mm back: not yet
    assert fd(2.1, 0.5984, True) == 40.0  # 2.1 mm back: detected
    assert fd.t_detected == 2.1
    assert fd(3.0, 0.7, True) == 40.0  # latched
    fd.reset()
    assert fd.t_detected is None and fd(1.5, 0.6, True) == 20.0


def test_the_controller_feeds_the_profile_the_tcp_position_along_the_force_direction():
    fd = BurrForceStep(f0=20.0, f1=40.0, drop=0.002, t_arm=1.0)
    c = _controller(fd=fd)
    q0 = np.array(Q_READY)
    x0 = float(nominal_arm().fkine(q0)[0])
    J = nominal_arm().jacobian(q0)
    c.step(1.1, tuple(q0), (0.0,) * 3, (20.0, 0.0, 0.0))
    back = tuple(q0 + np.linalg.solve(J, [-0.0021, 0.0, 0.0]))  # 2.1 mm back along x
    c.step(1.2, back, (0.0,) * 3, (20.0, 0.0, 0.0))
    # one linear step: 2.1 mm back to 5 um (the kinematics are curved)
    assert float(nominal_arm().fkine(back)[0]) == pytest.approx(x0 - 0.0021, abs=5e-6)
    assert fd.t_detected == 1.2 and c.fd == 40.0
    c.reset((0.0,) * 3, (0.0,) * 3)  # reset() resets the profile too
    assert fd.t_detected is None


def test_bad_gains_and_periods_raise_value_error_naming_the_parameter():
    with pytest.raises(ValueError, match="b"):
        ImpedanceGains(b=(-1, 40, 440), k=KF, k_contact=KC)
    with pytest.raises(ValueError, match="k"):
        ImpedanceGains(b=B, k=(300, -100, 300), k_contact=KC)
    with pytest.raises(ValueError, match="m"):
        ImpedanceGains(b=B, k=KF, k_contact=KC, m=(0, 1, 1))
    with pytest.raises(ValueError, match="3 entries"):
        ImpedanceGains(b=(1, 2), k=KF, k_contact=KC)
    g = ImpedanceGains(b=B, k=KF, k_contact=KC)
    ref = TravelReference(xe_est=0.6, y=0.0, z0=0.5)
    arm = nominal_arm()
    for T, lam, match in (
        (0.0, 0.005, "T"),
        (-0.001, 0.005, "T"),
        (0.001, 0.0, "lam"),
        (0.002, 0.005, "integer multiple"),
    ):
        with pytest.raises(ValueError, match=match):
            ForceTrackingController(arm, g, ref, X_AXIS, ConstantForce(), T, lam)
    with pytest.raises(ValueError, match="eta"):
        ForceTrackingController(arm, g, ref, X_AXIS, ConstantForce(), 0.001, 0.005, eta=-0.1)
    with pytest.raises(ValueError, match="inner"):
        ForceTrackingController(arm, g, ref, X_AXIS, ConstantForce(), 0.001, 0.005, inner="pd")
    with pytest.raises(ValueError, match="contact_threshold"):
        ForceTrackingController(arm, g, ref, X_AXIS, 20.0, 0.001, contact_threshold=-1.0)
    with pytest.raises(TypeError, match="fd must be a float or a profile"):
        ForceTrackingController(arm, g, ref, X_AXIS, lambda t, x, c: 20.0, 0.001)
    with pytest.raises(ValueError, match="fd"):
        ConstantForce(-1.0)


def test_the_pose_task_refuses_the_three_link_arm_and_a_reference_without_r0():
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

    ref = TravelReference(xe_est=0.6, y=0.0, z0=0.5)
    with pytest.raises(TypeError, match="R0"):
        ForceTrackingController(nominal_arm(), IMPEDANCE_EXPERIMENT, ref, X_AXIS, 20.0, 0.001)

    class WithR0(TravelReference):
        R0 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)

    ref6 = WithR0(xe_est=0.6, y=0.0, z0=0.5)
    with pytest.raises(ValueError, match="at least 6 joints for pose task-space control, got 3"):
        ForceTrackingController(nominal_arm(), IMPEDANCE_EXPERIMENT, ref6, X_AXIS, 20.0, 0.001)


@pytest.mark.parametrize("inner", ["tdc", "ct"])
def test_controller_step_with_nonzero_omega_matches_the_laws(inner):
    # hold q, qd and fe = 15 N in contact: samples 0..4, then the adaptation instant
    # k = 5 updates Omega with the error stored at k = 0, e = 20 - 15 = 5 N (Eq. (17))
    eta = 0.3
    c = _controller(inner, eta=eta)
    q, qd = np.array(Q_READY) + 0.01, np.array([0.02, -0.03, 0.05])
    c.reset(np.array([1.0, 80.0, 20.0]), np.array([0.01, -0.02, 0.04]))
    fe, t0 = 15.0, 1.5
    for k in range(5):
        tau_prev = np.array(c.step(t0 + k * 0.001, tuple(q), tuple(qd), (fe, 0.0, 0.0)))
    assert c.omega == 0.0
    t = t0 + 5 * 0.001
    tau = np.array(c.step(t, tuple(q), tuple(qd), (fe, 0.0, 0.0)))
    omega = eta * (20.0 - fe) / 440.0  # written out, not read back from the controller
    assert omega != 0.0 and c.omega == pytest.approx(omega, rel=1e-15)
    expected = _expected_torque(inner, q, qd, fe, omega, tau_prev, qd, t, c.reference)
    assert np.allclose(tau, expected, rtol=1e-10, atol=1e-9)


def test_controller_period_check_is_samples_per_period():
    g = ImpedanceGains(b=B, k=KF, k_contact=KC)
    ref = TravelReference(xe_est=0.6, y=0.0, z0=0.5)
    c = ForceTrackingController(nominal_arm(), g, ref, X_AXIS, ConstantForce(), 0.001, 0.005)
    assert (c.n_lam, c.T, c.lam) == (5, 0.001, 0.005)
    with pytest.raises(ValueError, match="lam must be an integer multiple of T"):
        ForceTrackingController(nominal_arm(), g, ref, X_AXIS, ConstantForce(), 0.001, 0.0033)
    with pytest.raises(ValueError, match="T must be finite"):
        ForceTrackingController(nominal_arm(), g, ref, X_AXIS, ConstantForce(), np.nan, 0.005)
