"""The general simulator (fti_analysis.sim) and environment (fti_analysis.env).

* The Sec. VIII runs (``experiments.run_experiment``) are the general controller and
  simulator on the PUMA 560 (``experiments.build``); a run built here from the same
  pieces repeats them bit for bit, over the full 20 s with the same Sec. VIII metrics
  (82.76 % overshoot on the flat surface, a number pinned since the six-axis stack of
  its own, which the general stack replaced bit for bit on both 20-s runs).
* A diverging run (a huge eta) stops, says when and why, and its metrics on the part
  that ran are finite.
* Bad input is a ValueError/TypeError naming the parameter.
* The result's API: read-only signals, to_dict, to_pandas (pandas is not installed in
  this venv: an ImportError naming it), plot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis.controller import ForceTrackingController
from fti_analysis.env import Environment, FlatSurface, SurfaceEnvironment, Wall, fast_force
from fti_analysis.paper import experiments as ex
from fti_analysis.paper.experiments import experiment_metrics
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
from fti_analysis.sensor import ForceSensor
from fti_analysis.sim import (
    SimulationDiverged,
    SimulationResult,
    coulomb_torque,
    force_metrics,
    simulate,
)


def _general(exp, **changes):
    """The plant, the experiment's general controller (with ``changes``), q0."""
    plant, ctrl, q0 = ex.build(exp)
    if changes:
        kw = dict(
            direction=ctrl.direction,
            fd=ctrl.fd_value,
            T=ctrl.T,
            lam=ctrl.lam,
            eta=ctrl.eta,
            contact_threshold=ctrl.contact_threshold,
        )
        kw.update(changes)
        ctrl = ForceTrackingController(ctrl.model, IMPEDANCE_EXPERIMENT, ctrl.reference, **kw)
    return plant, ctrl, q0


def _wall(exp):
    return Wall((0.0, 0.0, 1.0), (0.0, 0.0, exp.surface.z0), exp.surface.ke)


def test_general_stack_repeats_run_experiment_exp_flat_and_its_metrics(experiment_runs):
    exp = ex.experiment("exp_flat")
    ref = experiment_runs["exp_flat"]  # run_experiment's (the compiled loop's, the same floats)
    plant, ctrl, q0 = _general(exp)
    # the bare FlatSurface is accepted too (wrapped in SurfaceEnvironment)
    res = simulate(plant, ctrl, exp.surface, q0, exp.duration, sensor=exp.sensor)
    np.testing.assert_array_equal(res.f, ref.f)
    np.testing.assert_array_equal(res.tau, ref.tau)
    # one set of names: the Sec. VIII metrics read a general run as they read the view
    assert experiment_metrics(res, exp.t_move, exp.t_end) == ref.metrics
    # plain-float arithmetic throughout: the same numbers on every machine
    assert round(ref.metrics["overshoot_pct"], 2) == 82.76


def test_huge_eta_diverges_with_time_reason_and_finite_metrics_on_the_part_that_ran():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = _general(exp, eta=1e3)
    res = simulate(plant, ctrl, _wall(exp), q0, 3.0, sensor=ForceSensor())
    assert res.diverged and "exceeds" in res.reason
    assert 0.79 < res.t_diverged < 0.9  # just after contact at about 0.8 s
    assert res.t[-1] < res.t_diverged and res.t.size == round(res.t_diverged / 0.005)
    m = res.metrics()
    assert m["t_diverged"] == res.t_diverged and m["t_end"] == res.t[-1]
    for key in ("t_contact", "overshoot_pct", "mean_abs_error", "max_abs_error", "rms_error"):
        assert math.isfinite(m[key]), key
    assert m["settling_time"] is None and m["settled"] is False  # it never settled
    assert m["settling_reason"] == "outside the band at the end of the run"
    with pytest.raises(SimulationDiverged, match="exceeds"):
        plant, ctrl, q0 = _general(exp, eta=1e3)
        simulate(plant, ctrl, _wall(exp), q0, 3.0, raise_on_divergence=True)


def test_huge_stiffness_diverges_and_reports_the_errors_of_the_part_that_ran():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = _general(exp)
    res = simulate(plant, ctrl, Wall((0, 0, 1), (0, 0, 0.4), 1e10), q0, 2.0)
    assert res.diverged and res.reason.startswith("joint speed")
    assert 0.8 < res.t_diverged < 1.0
    m = res.metrics()
    for key in ("t_end", "mean_abs_error", "max_abs_error", "rms_error", "peak_force"):
        assert math.isfinite(m[key]), key


def test_a_run_that_stops_at_its_first_sample_with_a_record_says_why():
    """The TCP starts inside a wall (its surface 1 m above the experiment's): the force
    exceeds f_max at t = 0, and the result (with ``record``) is empty, diverged, with its
    reason (numpy's reshape of no rows raised here before)."""
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = _general(exp)
    wall = Wall((0, 0, 1), (0, 0, exp.surface.z0 + 1.0), 1e6)
    res = simulate(plant, ctrl, wall, q0, 1.0, f_max=500.0, record=lambda t, c: (t, 1.0))
    assert res.diverged and res.t_diverged == 0.0 and "exceeds" in res.reason
    assert res.t.size == 0 and res.extra.shape == (0, 0)


def test_wall_equals_flatsurface_and_any_normal_pushes_back_along_it():
    surf = FlatSurface(z0=0.4, ke=1e5)
    wall = Wall((0, 0, 1), (0.3, -0.2, 0.4), 1e5)
    f_s, f_w = surf.fast(), wall.fast()
    for p in ((0.5, 0.1, 0.3998), (0.0, 0.0, 0.41), (0.2, 0.0, 0.39)):
        assert f_w(0.0, p, (0, 0, 0)) == f_s(*p, 0.0, 0.0, 0.0)
    n = np.array([1.0, 2.0, -2.0]) / 3.0
    oblique = Wall(n, (0.0, 0.0, 0.0), 2e4, damping=100.0)
    F = oblique.force(0.0, -0.001 * n, (0.0, 0.0, 0.0))  # 1 mm in
    np.testing.assert_allclose(F, -20.0 * n, rtol=1e-12)
    F = oblique.force(0.0, -0.001 * n, -0.1 * n)  # moving in at 0.1 m/s: + 10 N damping
    np.testing.assert_allclose(F, -30.0 * n, rtol=1e-12)
    assert oblique.force(0.0, -0.001 * n, 0.5 * n).tolist() == [0.0, 0.0, 0.0]  # never pulls
    assert isinstance(wall, Environment) and isinstance(SurfaceEnvironment(surf), Environment)


def test_environment_with_only_force_is_wrapped():
    class Floor:
        def force(self, t, p, v):
            return np.array([0.0, 0.0, -1e4 * max(-p[2], 0.0)])

    assert fast_force(Floor())(0.0, (0.0, 0.0, -0.002), (0.0, 0.0, 0.0)) == (0.0, 0.0, -20.0)


def test_asymmetric_coulomb_sticks_within_its_own_level_per_direction():
    # one joint, D = 1: a push of 2.5 N m against a level of 3 (positive) sticks,
    # against 2 (negative side) it breaks away at the negative level
    assert coulomb_torque([1.0], [2.5], [0.0], (3.0,), (2.0,), 1e-3) == [2.5]
    assert coulomb_torque([1.0], [-2.5], [0.0], (3.0,), (2.0,), 1e-3) == [-2.0]
    assert coulomb_torque([1.0], [0.0], [1.0], (3.0,), (2.0,), 1.0) == [1.0]  # stops


def test_bad_input_names_the_parameter():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = _general(exp)
    wall = _wall(exp)
    with pytest.raises(ValueError, match="duration"):
        simulate(plant, ctrl, wall, q0, -1.0)
    with pytest.raises(ValueError, match="q0 must have 6 entries"):
        simulate(plant, ctrl, wall, q0[:5], 1.0)
    with pytest.raises(ValueError, match="n_sub"):
        simulate(plant, ctrl, wall, q0, 1.0, n_sub=0)
    with pytest.raises(ValueError, match="tau0"):
        simulate(plant, ctrl, wall, q0, 1.0, tau0=[0.0] * 7)
    with pytest.raises(ValueError, match="q0 must lie within the joint limits"):
        simulate(plant, ctrl, wall, q0 + np.array([10.0, 0, 0, 0, 0, 0]), 1.0)
    with pytest.raises(TypeError, match="environment"):
        simulate(plant, ctrl, object(), q0, 1.0)
    with pytest.raises(TypeError, match="sensor must be a ForceSensor"):
        simulate(plant, ctrl, wall, q0, 1.0, sensor="JR3")
    with pytest.raises(TypeError, match="plant"):
        simulate(object(), ctrl, wall, q0, 1.0)
    with pytest.raises(ValueError, match="normal must be a unit 3-vector"):
        Wall((0, 0, 2), (0, 0, 0), 1e4)
    with pytest.raises(ValueError, match="ke"):
        Wall((0, 0, 1), (0, 0, 0), -1.0)
    with pytest.raises(ValueError, match="band"):
        force_metrics(simulate(plant, ctrl, wall, q0, 0.01), band=1.5)


def test_result_is_frozen_and_exports_named_columns_and_a_figure():
    exp = ex.experiment("exp_flat", friction=0.0)
    plant, ctrl, q0 = _general(exp)
    res = simulate(plant, ctrl, _wall(exp), q0, 1.0, n_sub=2)
    assert isinstance(res, SimulationResult) and "completed" in repr(res)
    with pytest.raises(ValueError):
        res.f[0, 0] = 1.0  # read-only
    with pytest.raises(AttributeError):
        res.diverged = True  # frozen
    d = res.to_dict()
    assert {"t", "q0", "q5", "x_z", "f_z", "f_meas_z", "f_press", "fd", "omega"} <= set(d)
    assert all(len(v) == res.t.size for v in d.values())
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            res.to_pandas()
    else:  # pragma: no cover - pandas is not installed in the project venv
        assert list(res.to_pandas().columns) == [k for k in d if k != "t"]
    from matplotlib.figure import Figure

    fig = res.plot()
    assert isinstance(fig, Figure) and len(fig.axes) == 3


def test_progress_is_called_every_period_and_may_stop_the_run():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = _general(exp)
    seen = []
    res = simulate(
        plant,
        ctrl,
        _wall(exp),
        q0,
        0.5,
        sensor=exp.sensor,
        n_sub=1,
        progress=lambda t, d: seen.append((t, d)),
    )
    assert len(seen) == len(res.t) == 101
    assert seen[-1] == (pytest.approx(0.5), 0.5) and seen[0][0] == 0.0

    class Stop(Exception):
        pass

    def stop(t, d):
        if t >= 0.1:
            raise Stop

    with pytest.raises(Stop):
        simulate(plant, ctrl, _wall(exp), q0, 0.5, n_sub=1, progress=stop)
    with pytest.raises(TypeError, match="progress"):
        simulate(plant, ctrl, _wall(exp), q0, 0.5, progress=3)


def test_record_keeps_what_the_caller_asks_and_the_experiment_result_needs_it():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = _general(exp)
    res = simulate(plant, ctrl, _wall(exp), q0, 0.2, n_sub=1, record=lambda t, c: (t, c.omega))
    assert res.extra.shape == (41, 2) and not res.extra.flags.writeable
    np.testing.assert_array_equal(res.extra[:, 0], res.t)
    plain = simulate(plant, ctrl, _wall(exp), q0, 0.2, n_sub=1)
    assert plain.extra is None
    with pytest.raises(ValueError, match="recorded"):
        ex.experiment_result(plain, exp.surface)
    with pytest.raises(TypeError, match="record"):
        simulate(plant, ctrl, _wall(exp), q0, 0.2, record=1.0)
    # the experiments record (X_r, e_o): X_r is the reference, e_o the controller's
    full = ex.simulate_experiment(exp, 0.2)
    ref = [ctrl.reference.floats(t)[0] for t in full.t]
    np.testing.assert_array_equal(full.x_ref, np.array(ref))
    from fti_analysis.controller import orientation_error

    kin = ctrl.model.unchecked_functions()[1]
    for k in (0, 20, 40):
        R = kin(full.q[k].tolist(), full.qd[k].tolist())[1]
        assert tuple(full.eo[k]) == orientation_error(ctrl.reference.R0, R)
    assert np.max(np.abs(full.eo[-1])) > 1e-5 and np.all(full.z_surface == exp.surface.z0)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7])
def test_the_generated_period_is_classical_rk4_of_the_plant(n):
    """One control period of sim.Plant (generated straight-line code; closed-form algebra
    for n = 3, Cholesky otherwise) against RK4 written here with numpy on the arm's
    public forward dynamics: viscous friction, a damped wall (the TCP velocity enters),
    four substeps.  Agreement to rounding (1e-12 of the state's size)."""
    from fti_analysis.robot import DHLink, JointFriction, SerialArm
    from fti_analysis.sim import Plant

    rng = np.random.default_rng(n)
    links = [
        DHLink(a=float(rng.uniform(0.1, 0.4)), alpha=float(rng.uniform(-1.5, 1.5)),
               d=float(rng.uniform(0.0, 0.2)), m=float(rng.uniform(1.0, 4.0)),
               r=tuple(rng.uniform(-0.05, 0.05, 3)), I=(0.02, 0.03, 0.01, 0.0, 0.0, 0.0))
        for _ in range(n)
    ]  # fmt: skip
    arm = SerialArm(links, friction=[JointFriction(viscous=2.0)] * n)
    q = rng.uniform(-1.0, 1.0, n)
    qd = rng.uniform(-0.5, 0.5, n)
    tau = rng.uniform(-5.0, 5.0, n)
    p0 = arm.fkine(q)[:3, 3]
    wall = Wall((0, 0, 1), p0 + (0, 0, 0.002), ke=2e4, damping=50.0)  # in contact
    T, n_sub = 0.004, 4
    got_q, got_qd = Plant(arm, fast_force(wall), n).period(0.0, q, qd, tau, T, n_sub, None)

    def accel(q, qd):
        p = arm.fkine(q)[:3, 3]
        Jv = arm.jacobian(q)[:3]
        F = wall.force(0.0, p, Jv @ qd)
        return arm.forward_dynamics(q, qd, tau - Jv.T @ F)

    hs = T / n_sub
    for _ in range(n_sub):
        k1q, k1v = qd, accel(q, qd)
        k2q, k2v = qd + hs / 2 * k1v, accel(q + hs / 2 * k1q, qd + hs / 2 * k1v)
        k3q, k3v = qd + hs / 2 * k2v, accel(q + hs / 2 * k2q, qd + hs / 2 * k2v)
        k4q, k4v = qd + hs * k3v, accel(q + hs * k3q, qd + hs * k3v)
        q = q + hs / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + hs / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    np.testing.assert_allclose(got_q, q, rtol=0, atol=1e-12 * max(1.0, np.abs(q).max()))
    np.testing.assert_allclose(got_qd, qd, rtol=0, atol=1e-11 * max(1.0, np.abs(qd).max()))
