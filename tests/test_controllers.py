"""The control laws (41), (17), (42), (4) and the sampled-data controller built from them."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fti_analysis.arm import nominal_arm
from fti_analysis.controllers import (
    BurrForceStep,
    ConstantForce,
    ForceTrackingController,
    ImpedanceGains,
    TravelReference,
    adaptive_update,
    computed_torque,
    impedance_acceleration,
    tdc_torque,
)
from fti_analysis.puma560 import Q_READY

M, B, KC, KF = [1.0, 1.0, 1.0], [440.0, 40.0, 440.0], [0.0, 100.0, 100.0], [300.0, 100.0, 300.0]


def test_contact_law_41_is_m_xdd_plus_b_xd_equals_fd_minus_fe_plus_b_omega():
    # x'_e constant, so (16) reads m x'' + b x' = fd - fe + b Omega (Eq. (15) with Omega)
    v = impedance_acceleration(
        [0.6, 0.1, 0.5],
        [0.01, 0, 0],
        [0.63, 0.1, 0.5],
        [0, 0, 0],
        [0, 0, 0],
        20.0,
        15.0,
        0.002,
        M,
        B,
        KC,
        True,
    )
    assert v[0] == pytest.approx((20.0 - 15.0 - 440.0 * 0.01 + 440.0 * 0.002) / 1.0)
    assert v[1] == 0.0 and v[2] == 0.0


def test_free_space_law_13_drives_toward_xe_est_plus_fd_over_k():
    # m e'' + b e' + k e' = -fd with e' = x'_e - x: at rest at x the command is (fd + k e')/m
    v = impedance_acceleration(
        [0.6, 0.1, 0.5],
        [0, 0, 0],
        [0.63, 0.1, 0.5],
        [0, 0, 0],
        [0, 0, 0],
        20.0,
        0.0,
        5.0,
        M,
        B,
        KF,
        False,
    )
    assert v[0] == pytest.approx(20.0 + 300.0 * 0.03)  # Omega unused in free space
    x_eq = 0.63 + 20.0 / 300.0  # equilibrium of (13)
    v_eq = impedance_acceleration(
        [x_eq, 0.1, 0.5],
        [0, 0, 0],
        [0.63, 0.1, 0.5],
        [0, 0, 0],
        [0, 0, 0],
        20.0,
        0.0,
        0.0,
        M,
        B,
        KF,
        False,
    )
    assert v_eq[0] == pytest.approx(0.0, abs=1e-12)


def test_position_axes_are_a_mass_spring_damper_on_the_reference():
    v = impedance_acceleration(
        [0.6, 0.1, 0.5],
        [0, 0.02, -0.05],
        [0.63, 0.11, 0.49],
        [0, 0, -0.05],
        [0, 0, 0.1],
        20.0,
        20.0,
        0.0,
        M,
        B,
        KC,
        True,
    )
    assert v[1] == pytest.approx(40.0 * (0 - 0.02) + 100.0 * 0.01)
    assert v[2] == pytest.approx(0.1 + 440.0 * 0.0 + 100.0 * (-0.01))


def test_adaptive_law_17_integrates_force_error_over_b():
    omega = 0.0
    for _ in range(10):
        omega = adaptive_update(omega, 20.0, 11.2, 0.3, 440.0)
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
    tau = tdc_torque(D, J, jdqd, V, tau_prev, qdd_prev)
    assert np.allclose(np.linalg.solve(D, tau - hbar), u, atol=1e-9)


def test_computed_torque_4_on_the_exact_model_gives_task_acceleration_v():
    arm = nominal_arm()
    q, qd = np.array(Q_READY), np.array([0.05, -0.1, 0.2])
    D, h, J, jdqd = arm.terms(q, qd)
    V = np.array([1.0, -0.5, 0.3])
    Fe = np.array([20.0, 0.0, 0.0])
    tau = computed_torque(D, h, J, jdqd, V, Fe)
    qdd = arm.forward_dynamics(q, qd, tau, J.T @ Fe)
    assert np.allclose(J @ qdd + jdqd, V, atol=1e-9)


def _controller(inner="tdc", eta=0.3):
    g = ImpedanceGains(b=B, k=KF, k_contact=KC)
    ref = TravelReference(xe_est=0.626, y=-0.15, z0=0.657, v=-0.05, t_start=1.0)
    return ForceTrackingController(
        nominal_arm(), g, ref, ConstantForce(20.0), 0.001, 0.005, eta=eta, inner=inner
    )


@pytest.mark.parametrize("inner", ["tdc", "ct"])
def test_controller_step_is_the_composition_of_the_laws(inner):
    arm = nominal_arm()
    c = _controller(inner)
    q, qd = np.array(Q_READY) + 0.01, np.array([0.02, -0.03, 0.05])
    tau_prev, qd_prev = np.array([1.0, 80.0, 20.0]), np.array([0.01, -0.02, 0.04])
    c.reset(tau_prev, qd_prev)
    fe, t = 15.0, 1.5
    tau = np.array(c.step(t, tuple(q), tuple(qd), fe))
    D, h, J, jdqd = arm.terms(q, qd)
    Xr, Xrd, Xrdd = c.reference(t)
    omega = 0.0  # first adaptation instant uses the error before the first sample (0)
    V = impedance_acceleration(arm.fkine(q), J @ qd, Xr, Xrd, Xrdd, 20.0, fe, omega, M, B, KC, True)
    if inner == "tdc":
        expected = tdc_torque(D, J, jdqd, V, tau_prev, (qd - qd_prev) / 0.001)
    else:
        expected = computed_torque(D, h, J, jdqd, V, np.array([fe, 0, 0]))
    assert np.allclose(tau, expected, rtol=1e-10, atol=1e-9)


def test_adaptation_runs_every_lam_with_the_previous_samples_error():
    c = _controller(eta=0.3)
    c.reset((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    q, qd = tuple(np.array(Q_READY).tolist()), (0.0, 0.0, 0.0)
    for _ in range(11):  # samples 0..10 -> adaptation instants 0, 5, 10
        c.step(1.0, q, qd, 11.2)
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
    for T, lam, match in (
        (0.0, 0.005, "T"),
        (-0.001, 0.005, "T"),
        (0.001, 0.0, "lam"),
        (0.002, 0.005, "integer multiple"),
    ):
        with pytest.raises(ValueError, match=match):
            ForceTrackingController(nominal_arm(), g, ref, ConstantForce(), T, lam)
    with pytest.raises(ValueError, match="eta"):
        ForceTrackingController(nominal_arm(), g, ref, ConstantForce(), 0.001, 0.005, eta=-0.1)
    with pytest.raises(ValueError, match="inner"):
        ForceTrackingController(nominal_arm(), g, ref, ConstantForce(), 0.001, 0.005, inner="pd")
    with pytest.raises(ValueError, match="fd"):
        ConstantForce(-1.0)


@pytest.mark.parametrize("inner", ["tdc", "ct"])
def test_controller_step_with_nonzero_omega_matches_the_laws(inner):
    # hold q, qd and fe = 15 N in contact: samples 0..4, then the adaptation instant
    # k = 5 updates Omega with the error stored at k = 0, e = 20 - 15 = 5 N (Eq. (17))
    arm = nominal_arm()
    eta = 0.3
    c = _controller(inner, eta=eta)
    q, qd = np.array(Q_READY) + 0.01, np.array([0.02, -0.03, 0.05])
    c.reset(np.array([1.0, 80.0, 20.0]), np.array([0.01, -0.02, 0.04]))
    fe, t0 = 15.0, 1.5
    for k in range(5):
        tau_prev = np.array(c.step(t0 + k * 0.001, tuple(q), tuple(qd), fe))
    assert c.omega == 0.0
    t = t0 + 5 * 0.001
    tau = np.array(c.step(t, tuple(q), tuple(qd), fe))
    omega = eta * (20.0 - fe) / 440.0  # written out, not read back from the controller
    assert omega != 0.0 and c.omega == pytest.approx(omega, rel=1e-15)
    D, h, J, jdqd = arm.terms(q, qd)
    Xr, Xrd, Xrdd = c.reference(t)
    V = impedance_acceleration(arm.fkine(q), J @ qd, Xr, Xrd, Xrdd, 20.0, fe, omega, M, B, KC, True)
    V0 = impedance_acceleration(arm.fkine(q), J @ qd, Xr, Xrd, Xrdd, 20.0, fe, 0.0, M, B, KC, True)
    assert V[0] - V0[0] == pytest.approx(440.0 * omega, rel=1e-9)  # the b Omega / m term
    if inner == "tdc":
        expected = tdc_torque(D, J, jdqd, V, tau_prev, np.zeros(3))  # qd held: q'' = 0
    else:
        expected = computed_torque(D, h, J, jdqd, V, np.array([fe, 0, 0]))
    assert np.allclose(tau, expected, rtol=1e-10, atol=1e-9)


def _ia_args(**kw):
    args = dict(
        X=[0.5, 0, 0],
        Xd=[0, 0, 0],
        Xr=[0.53, 0, 0],
        Xrd=[0, 0, 0],
        Xrdd=[0, 0, 0],
        fd=20.0,
        fe=20.0,
        omega=0.0,
        m=M,
        b=B,
        k=KC,
        contact=True,
    )
    args.update(kw)
    return args


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"m": [0.0, 1.0, 1.0]}, "m"),
        ({"m": [-1.0, 1.0, 1.0]}, "m"),
        ({"b": [np.nan, 40.0, 440.0]}, "b"),
        ({"b": [-440.0, 40.0, 440.0]}, "b"),
        ({"k": [0.0, -100.0, 100.0]}, "k"),
        ({"X": [np.nan, 0, 0]}, "X"),
        ({"Xd": [0, 0]}, "Xd"),
        ({"Xrdd": [0, np.inf, 0]}, "Xrdd"),
        ({"fd": np.nan}, "fd"),
        ({"fe": np.inf}, "fe"),
        ({"omega": np.nan}, "omega"),
    ],
)
def test_impedance_acceleration_rejects_bad_inputs_naming_them(kw, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        impedance_acceleration(**_ia_args(**kw))


@pytest.mark.parametrize(
    "args, name",
    [
        ((0.0, 20.0, 11.2, 0.3, 0.0), "b"),  # was ZeroDivisionError
        ((0.0, 20.0, 11.2, 0.3, -440.0), "b"),
        ((0.0, 20.0, 11.2, -0.3, 440.0), "eta"),
        ((np.nan, 20.0, 11.2, 0.3, 440.0), "omega"),
        ((0.0, np.nan, 11.2, 0.3, 440.0), "fd_prev"),
        ((0.0, 20.0, np.inf, 0.3, 440.0), "fe_prev"),
    ],
)
def test_adaptive_update_rejects_bad_inputs_naming_them(args, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        adaptive_update(*args)


def test_controller_period_check_is_samples_per_period():
    g = ImpedanceGains(b=B, k=KF, k_contact=KC)
    ref = TravelReference(xe_est=0.6, y=0.0, z0=0.5)
    c = ForceTrackingController(nominal_arm(), g, ref, ConstantForce(), 0.001, 0.005)
    assert (c.n_lam, c.T, c.lam) == (5, 0.001, 0.005)
    with pytest.raises(ValueError, match="lam must be an integer multiple of T"):
        ForceTrackingController(nominal_arm(), g, ref, ConstantForce(), 0.001, 0.0033)
    with pytest.raises(ValueError, match="T must be finite"):
        ForceTrackingController(nominal_arm(), g, ref, ConstantForce(), np.nan, 0.005)
