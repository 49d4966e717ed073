"""The general controller in the Sec. VIII configuration: its laws on hand-computed numbers.

The PUMA 560's impedance of Sec. VIII, a :class:`TraverseReference`, the force along
-z, literal (17), time-delay control: the controller the experiments run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis.controller import ForceTrackingController, Impedance6, TraverseReference
from fti_analysis.controller import orientation_error as _orientation_error
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

EYE9 = tuple(np.eye(3).ravel())


class UnitModel:
    """A fake arm whose D^, J are the identity and J' q' = 0, TCP at p."""

    n = 6

    def __init__(self, p=(0.5, -0.15, 0.40), R=EYE9):
        self.p, self.R = tuple(p), tuple(R)

    def unchecked_functions(self):
        eye36 = tuple(np.eye(6).ravel())

        def terms(q, qd):
            return eye36, (0.0,) * 6

        def kin(q, qd):
            return self.p, self.R, eye36, (0.0,) * 6

        return terms, kin


def _ref(**kw):
    args = dict(x0=0.5, y0=-0.15, z_start=0.41, z_est=0.395, R0=EYE9, t_approach=1.5, t_move=4.0)
    args.update(kw)
    return TraverseReference(**args)


def SixAxisController(model, impedance, reference, fd=20.0, **kw):  # noqa: N802
    """The Sec. VIII configuration: force along -z (the rest as given)."""
    return ForceTrackingController(model, impedance, reference, (0.0, 0.0, -1.0), fd=fd, **kw)


def orientation_error(R_d, R):
    return np.array(_orientation_error(np.ravel(R_d).tolist(), np.ravel(R).tolist()))


def _ctrl(eta=0.0, p=(0.5, -0.15, 0.40), **kw):
    return SixAxisController(UnitModel(p), IMPEDANCE_EXPERIMENT, _ref(**kw), fd=20.0, eta=eta)


def test_orientation_error_is_sin_phi_times_axis_for_rotations_about_each_axis():
    rng = np.random.default_rng(7)
    for _ in range(20):
        k = rng.normal(size=3)
        k /= np.linalg.norm(k)
        phi = rng.uniform(-1.0, 1.0)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        Rk = np.eye(3) + math.sin(phi) * K + (1 - math.cos(phi)) * K @ K  # Rodrigues
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        R *= np.sign(np.linalg.det(R))
        # R_d = Rk R: a rotation by phi about k (base frame) takes R to R_d
        assert np.allclose(orientation_error(Rk @ R, R), math.sin(phi) * k, atol=1e-12)


def test_traverse_covers_25_cm_in_15_s_with_rest_at_both_ends():
    ref = _ref(distance=0.25, duration=15.0, t_move=4.0)
    (x0, *_), (v0, *_), _ = ref.floats(4.0)
    (x1, *_), (v1, *_), (a1, *_) = ref.floats(19.0)
    assert (x0, v0) == (0.5, 0.0)
    assert x1 == pytest.approx(0.75) and v1 == 0.0 and a1 == 0.0
    # minimum jerk: peak speed 1.875 x the mean speed at mid-traverse
    (_, _, _), (vm, *_), (am, *_) = ref.floats(11.5)
    assert vm == pytest.approx(1.875 * 0.25 / 15.0)
    assert am == pytest.approx(0.0, abs=1e-12)
    # velocity is the derivative of position (central difference)
    h = 1e-5
    xp, xm = ref.floats(8.0 + h)[0][0], ref.floats(8.0 - h)[0][0]
    assert (xp - xm) / (2 * h) == pytest.approx(ref.floats(8.0)[1][0], rel=1e-7)


def test_approach_goes_from_start_to_the_point_beyond_the_surface():
    ref = _ref(z_start=0.41, z_est=0.395, t_approach=1.5)
    assert ref.floats(0.0)[0][2] == 0.41
    assert ref.floats(1.5)[0][2] == 0.395 and ref.floats(3.0)[1][2] == 0.0
    assert ref.floats(0.75)[1][2] == pytest.approx(-1.875 * 0.015 / 1.5)


def test_free_space_law_is_eq13_with_fd_driving_the_approach():
    ctrl = _ctrl(p=(0.5, -0.15, 0.40))
    tau = ctrl.step(2.0, (0.0,) * 6, (0.0,) * 6, (0.0, 0.0, -0.5))  # 0.5 N < threshold
    assert not ctrl.contact
    m, k = IMPEDANCE_EXPERIMENT.m, IMPEDANCE_EXPERIMENT.k
    # z: reference 0.395 below the tip at 0.40; F_d,z = -20 N
    vz = (k[2] * (0.395 - 0.40) - 20.0) / m[2]
    assert tau[2] == pytest.approx(vz, rel=1e-12)
    assert tau[0] == pytest.approx(0.0, abs=1e-12) and tau[1] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("t", [0.75, 2.0])  # during the approach (reference moving) and after
def test_contact_law_is_the_1d_force_line_of_eq41_in_u_equals_minus_z(t):
    ctrl = _ctrl(p=(0.5, -0.15, 0.40))
    ctrl.omega = 0.002  # eta = 0: Omega stays as set
    assert ctrl.reference.floats(0.75)[1][2] != 0.0
    qd = (0.0, 0.0, -0.01, 0.0, 0.0, 0.0)  # J = I: tip moving down at 1 cm/s
    tau = ctrl.step(t, (0.0,) * 6, qd, (0.0, 0.0, -12.0))  # pressing with 12 N
    assert ctrl.contact and ctrl.f_press_meas == 12.0
    # the one-dimensional law in u = -z with x_e' fixed: u' = +0.01, fe = 12, K -> 0
    # V_u = (fd - fe + b (-u' + Omega)) / m, written out
    vu = (20.0 - 12.0 + 1571.0 * (-0.01 + 0.002)) / 50.0
    # TDC with D^ = I, tau(t - T) = 0 and q''(t - T) = (qd - 0)/T
    assert tau[2] == pytest.approx(-vu - qd[2] / 0.005, rel=1e-12)


def test_adaptive_law_17_updates_omega_with_the_previous_error_in_contact_only():
    ctrl = _ctrl(eta=0.02)
    zero = (0.0,) * 6
    ctrl.step(0.0, zero, zero, (0.0, 0.0, 0.0))  # free space: error 20 stored, no update
    assert ctrl.omega == 0.0
    ctrl.step(0.005, zero, zero, (0.0, 0.0, -15.0))  # contact: uses the stored 20 N
    assert ctrl.omega == pytest.approx(0.02 * 20.0 / 1571.0)
    ctrl.step(0.010, zero, zero, (0.0, 0.0, -15.0))  # then the 5 N error of the last sample
    assert ctrl.omega == pytest.approx(0.02 * 25.0 / 1571.0)


def test_orientation_impedance_turns_back_toward_the_held_orientation():
    c, s = math.cos(0.05), math.sin(0.05)
    Rz = (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)  # tool turned +0.05 rad about z
    ctrl = SixAxisController(UnitModel(R=Rz), IMPEDANCE_EXPERIMENT, _ref(), fd=20.0)
    tau = ctrl.step(0.0, (0.0,) * 6, (0.0,) * 6, (0.0, 0.0, 0.0))
    assert tau[5] == pytest.approx(-237.0 * s, rel=1e-12)
    assert tau[3] == pytest.approx(0.0, abs=1e-12) and tau[4] == pytest.approx(0.0, abs=1e-12)


def test_bad_arguments_are_named():
    with pytest.raises(TypeError, match="impedance"):
        SixAxisController(UnitModel(), (1, 2), _ref())
    with pytest.raises(ValueError, match="lam"):
        SixAxisController(UnitModel(), IMPEDANCE_EXPERIMENT, _ref(), T=0.005, lam=0.007)
    with pytest.raises(ValueError, match="eta"):
        SixAxisController(UnitModel(), IMPEDANCE_EXPERIMENT, _ref(), eta=-1.0)
    with pytest.raises(ValueError, match="R0"):
        _ref(R0=(1.0,) * 9)
    with pytest.raises(ValueError, match="R0"):  # a reflection is not a rotation
        _ref(R0=(1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0))
    with pytest.raises(ValueError, match="t must be finite"):
        _ref().floats(float("nan"))
    with pytest.raises(ValueError, match="duration"):
        _ref(duration=0.0)
    with pytest.raises(ValueError, match="m must be positive"):
        Impedance6(m=(0, 1, 1, 1, 1, 1), b=(1,) * 6, k=(1,) * 6)
    with pytest.raises(ValueError, match="6 finite"):
        Impedance6(m=(1,) * 5, b=(1,) * 6, k=(1,) * 6)


def test_singular_jacobian_raises_linalg_error_with_the_time():
    class Singular(UnitModel):
        def unchecked_functions(self):
            terms, _ = super().unchecked_functions()
            J = np.eye(6)
            J[4, 4] = 0.0  # a wrist singularity: one joint moves the TCP not at all

            def kin(q, qd):
                return self.p, self.R, tuple(J.ravel()), (0.0,) * 6

            return terms, kin

    ctrl = SixAxisController(Singular(), IMPEDANCE_EXPERIMENT, _ref(), fd=20.0)
    with pytest.raises(np.linalg.LinAlgError, match="singular Jacobian at t = 2.0000 s"):
        ctrl.step(2.0, (0.0,) * 6, (0.0,) * 6, (0.0, 0.0, 0.0))


def test_step_matches_the_numpy_form_of_the_law_on_a_coupled_model():
    # the plain-float step against the same law written with numpy (solve, @), on a model
    # whose D^ and J are dense: the row-major conventions of D^, J and R agree
    rng = np.random.default_rng(5)
    M = rng.normal(size=(6, 6))
    D = M @ M.T + np.eye(6)
    J = np.eye(6) + 0.3 * rng.normal(size=(6, 6))
    c, s_ = math.cos(0.02), math.sin(0.02)
    R = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
    jdqd = rng.normal(size=6)

    class Dense(UnitModel):
        def unchecked_functions(self):
            def terms(q, qd):
                return tuple(D.ravel()), (0.0,) * 6

            def kin(q, qd):
                return self.p, tuple(R.ravel()), tuple(J.ravel()), tuple(jdqd)

            return terms, kin

    ctrl = SixAxisController(Dense(), IMPEDANCE_EXPERIMENT, _ref(), fd=20.0)
    qd = rng.normal(size=6) * 0.01
    tau = np.array(ctrl.step(2.0, (0.0,) * 6, tuple(qd), (0.0, 0.0, -25.0)))  # in contact
    m, b, k = (np.array(v) for v in (IMPEDANCE_EXPERIMENT.m, IMPEDANCE_EXPERIMENT.b,
                                     IMPEDANCE_EXPERIMENT.k))  # fmt: skip
    vel = J @ qd
    Xr, Xrd, Xrdd = ctrl.reference.floats(2.0)
    V = np.array(Xrdd[:3]) + (b[:3] * (np.array(Xrd[:3]) - vel[:3])
                              + k[:3] * (np.array(Xr) - np.array(ctrl.x))) / m[:3]  # fmt: skip
    V[2] = -(20.0 - 25.0 + b[2] * (vel[2] + 0.0)) / m[2]
    eo = orientation_error(np.eye(3), R)
    V = np.concatenate([V, (k[3:] * eo - b[3:] * vel[3:]) / m[3:]])
    u = np.linalg.solve(J, V - jdqd)
    expected = D @ (u - qd / ctrl.T)  # the time-delay memory starts at rest with tau = 0
    assert np.allclose(tau, expected, rtol=1e-10, atol=1e-10)
