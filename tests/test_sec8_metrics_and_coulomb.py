"""The general simulator's n-joint Coulomb solver, and the Sec. VIII metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis._smalllinalg import solve_closed
from fti_analysis.paper.experiments import ExperimentResult, experiment_metrics
from fti_analysis.sim import coulomb_torque


def _coulomb(A, r, qd, c, hs):
    """Symmetric friction: the same level for both directions."""
    return coulomb_torque(A, r, qd, c, c, hs)


def test_coulomb_with_the_closed_form_subsolver_agrees_with_elimination():
    # the three-joint arm's stick/slip uses Cramer's rule / the adjugate on the sticking
    # subsystem, every other arm Gaussian elimination: the same friction to rounding
    rng = np.random.default_rng(11)
    n_stick = 0
    for _ in range(300):
        M = rng.normal(size=(3, 3))
        D = M @ M.T + 0.5 * np.eye(3)
        A = np.linalg.inv(D)
        r = rng.normal(scale=5.0, size=3)
        qd = rng.choice([0.0, 1e-4, -1e-4, 0.3], size=3) * rng.choice([1, -1], size=3)
        c, hs = 2.0, 1e-3
        ours = _coulomb(A.ravel().tolist(), r.tolist(), qd.tolist(), (c, c, c), hs)
        ref = coulomb_torque(A.ravel().tolist(), r.tolist(), qd.tolist(), (c,) * 3, (c,) * 3, hs,
                             solve_closed)  # fmt: skip
        assert np.allclose(ours, ref, rtol=1e-12, atol=1e-12)
        n_stick += int(np.any(np.abs(ours) < c - 1e-9))
    assert n_stick > 30  # the sticking branch was exercised


def test_sticking_joints_stop_at_the_end_of_the_substep():
    rng = np.random.default_rng(3)
    M = rng.normal(size=(6, 6))
    D = M @ M.T + np.eye(6)
    A = np.linalg.inv(D)
    qd = np.array([1e-4, 0.0, -2e-4, 0.5, 0.0, -0.4])
    r = np.array([0.1, -0.2, 0.05, 3.0, 0.1, -2.0])
    c, hs = np.full(6, 5.0), 1e-3
    f = np.array(_coulomb(A.ravel().tolist(), r.tolist(), qd.tolist(), tuple(c), hs))
    qdd = A @ (r - f)
    stuck = np.abs(np.abs(f) - c) > 1e-9
    assert stuck.any()
    assert np.allclose((qd + hs * qdd)[stuck], 0.0, atol=1e-12)
    assert np.all(np.abs(f) <= c + 1e-12)
    # slipping joints carry full friction opposing their motion
    assert np.allclose(f[~stuck], c[~stuck] * np.sign(qd[~stuck]))


def _fake(t, f, contact):
    n = len(t)
    z3, z6 = np.zeros((n, 3)), np.zeros((n, 6))
    fz = np.zeros((n, 3))
    fz[:, 2] = -f
    return ExperimentResult(
        t=t, q=z6, qd=z6, tau=z6, x=z3, x_ref=z3, eo=z3, f=fz, f_meas=fz, f_press=f,
        f_press_meas=f,
        fd=np.full(n, 20.0), omega=np.zeros(n), contact=contact, z_surface=np.zeros(n), params={},
    )  # fmt: skip


def test_metrics_on_a_hand_built_force_record():
    t = np.round(np.arange(0, 20.0001, 0.005), 10)
    f = np.zeros_like(t)
    on = t >= 1.0
    f[on] = 20.0
    f[(t >= 1.2) & (t < 1.3)] = 32.0  # 60 % overshoot
    f[(t >= 1.3) & (t < 3.0)] = 21.5  # outside a 5 % band until 3 s
    f[(t >= 10.0) & (t < 10.1)] = 17.0  # -15 % during the traverse
    m = experiment_metrics(_fake(t, f, f > 1.0), t_move=4.0, t_end=19.0)
    assert m["t_contact"] == 1.0
    assert m["overshoot_pct"] == pytest.approx(60.0)
    assert m["settling_time"] == pytest.approx(2.0)  # back inside at 3.0 s
    assert m["settled"] is True and m["settling_reason"] is None
    # inside the band only for the last 0.2 s before the traverse: not settled, and no
    # settling time (back inside at 3.8 s would read as 2.8 s)
    f2 = f.copy()
    f2[(t >= 1.3) & (t < 3.8)] = 21.5
    m2 = experiment_metrics(_fake(t, f2, f2 > 1.0), t_move=4.0, t_end=19.0)
    assert m2["settling_time"] is None and m2["settled"] is False
    assert m2["settling_reason"] == "back inside the band less than 0.5 s before the traverse"
    assert m["band_motion_pct"] == pytest.approx(15.0)
    assert m["rms_motion"] == pytest.approx(3.0 * math.sqrt(20 / 3001), rel=1e-9)
    assert m["contact_losses"] == 0.0


def test_metrics_of_a_run_that_stops_out_of_the_band_say_it_never_settled():
    # a diverged run ends during the hold with the force out of the band: no settling
    # time (None, not an index past the end), not settled, no traverse metrics
    t = np.round(np.arange(0, 2.0001, 0.005), 10)
    f = np.where(t >= 1.0, 35.0, 0.0)
    res = _fake(t, f, f > 1.0)
    res.diverged, res.t_diverged = True, 2.0
    m = experiment_metrics(res, t_move=4.0, t_end=19.0)
    assert m["settling_time"] is None and m["settled"] is False
    assert m["settling_reason"] == "the run stopped before the traverse"
    assert m["overshoot_pct"] == pytest.approx(75.0) and math.isnan(m["band_motion_pct"])
    assert m["t_diverged"] == 2.0


def test_metrics_without_contact_are_nan_and_not_settled():
    t = np.arange(0, 1, 0.005)
    m = experiment_metrics(_fake(t, np.zeros_like(t), np.zeros(len(t), bool)), 0.5, 0.9)
    assert m.pop("settled") is False and m.pop("settling_time") is None
    assert m.pop("settling_reason") == "no contact"
    assert all(math.isnan(v) for v in m.values())


def test_metrics_reject_bad_windows():
    t = np.arange(0, 2, 0.005)
    res = _fake(t, np.full(len(t), 20.0), np.ones(len(t), bool))
    with pytest.raises(ValueError, match="band"):
        experiment_metrics(res, 1.0, 2.0, band=1.5)
    with pytest.raises(ValueError, match="band"):
        experiment_metrics(res, 1.0, 2.0, band=float("nan"))
    with pytest.raises(ValueError, match="t_end"):
        experiment_metrics(res, 1.0, 0.5)
    with pytest.raises(ValueError, match="peak_window"):
        experiment_metrics(res, 1.0, 2.0, peak_window=0.0)
    res.fd[:] = 0.0
    with pytest.raises(ValueError, match="desired force"):
        experiment_metrics(res, 1.0, 2.0)


def test_written_out_three_joint_stick_slip_agrees_with_the_general_solver():
    """The generated period for three joints writes out the 3 x 3 inverse and the whole
    stick/slip solve (one branch per set of sticking joints); the general period
    (Cholesky, ``coulomb_torque``) is the reference.  On 2000 random periods of the true
    three-link arm on a wall, half the joints at rest and the torques near gravity, so
    that the sticking sets occur: the same state to rounding (1e-12) in at least 99.5 %
    of them.  The rest (4 of these 2000) choose another sticking set, and did so before
    the solve was written out (the commit before it gives the same 4): a joint's torque
    lands on its Coulomb level, where the two algebras round to either side."""
    from fti_analysis.env import fast_force
    from fti_analysis.paper.arm import true_arm
    from fti_analysis.paper.environment import KE_CRACK, Environment, Wall
    from fti_analysis.paper.puma560 import Q_READY
    from fti_analysis.sim._period import period_function
    from fti_analysis.sim._plant import plant_friction

    arm = true_arm()
    x0 = float(arm.fkine(Q_READY)[0])
    contact = fast_force(Environment(Wall(x0=x0 + 0.001), KE_CRACK))
    terms, kin = arm.unchecked_functions()
    cp, cn, v = plant_friction(arm, 3)
    make = {
        closed: period_function(terms, kin, contact, 3, v, cp, cn, closed=closed,
                                coulomb=True, needs_velocity=False)
        for closed in (True, False)
    }  # fmt: skip
    rng = np.random.default_rng(11)
    agree = stopped = 0
    for _ in range(2000):
        q = (np.array(Q_READY) + rng.normal(0, 0.05, 3)).tolist()
        qd = rng.normal(0, 10.0 ** rng.integers(-6, 0), 3)
        qd[rng.random(3) < 0.5] = 0.0
        qd = qd.tolist()
        tau = (arm.gravity(q) + rng.normal(0, 10.0 ** rng.integers(-1, 2), 3)).tolist()
        n_sub = int(rng.integers(1, 4))
        got = np.concatenate(make[True](0.0, q, qd, tau, 0.001, n_sub, None))
        ref = np.concatenate(make[False](0.0, q, qd, tau, 0.001, n_sub, None))
        agree += bool(np.max(np.abs(got - ref)) <= 1e-12)
        stopped += sum(w == 0.0 for w in qd)  # at rest: in the sticking set at the start
    assert agree >= 0.995 * 2000, agree
    assert stopped > 2500  # the sticking branches were exercised
