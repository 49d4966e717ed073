"""The compiled simulator (``simulate(..., backend="compiled")``) against the Python loop.

The reference is the pure-Python loop: every array of every run is compared as its bit
pattern (``view(np.uint64)``: -0.0 against 0.0 and NaN count), for

* the 19 Sec. VII runs the claims use, with their metrics and parameters;
* both 20-s Sec. VIII experiments, JR3-like sensor with noise;
* a seven-joint arm (roboticstoolbox's Panda, the code-generating backend) with
  asymmetric Coulomb friction, a sensor with noise, a three-sample delay and
  quantisation, null-space damping and the computed-torque inner loop.

The session's shared runs (``section7_runs``, ``experiment_runs`` in ``conftest.py``) are
compiled runs (``backend="auto"``), so the Python references here are run here.

A run the C cannot finish as Python would (a divergence) is made again by the Python
loop, which gives its reason; a case the C does not cover runs the Python loop with a
warning that says why.  The tests fail (never skip) without cffi or a compiler: both are
in the ``dev`` extra and on CI.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from fti_analysis.controller import ForceTrackingController
from fti_analysis.env import Wall
from fti_analysis.paper import experiments as ex
from fti_analysis.paper.claims import CLAIM_RUNS
from fti_analysis.paper.runs import run
from fti_analysis.sensor import ForceSensor
from fti_analysis.sim import CompiledFallbackWarning, RecordFields, simulate


def _bits(a) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    return a.view(np.uint64)


def _same(a, b, what: str) -> None:
    """Every array field of two results equal bit for bit, the rest equal."""
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name in ("backend", "sim"):
            continue
        if isinstance(x, np.ndarray):
            assert x.shape == y.shape, (what, f.name)
            if x.dtype == bool:
                assert np.array_equal(x, y), (what, f.name)
            else:
                bad = np.nonzero(_bits(x) != _bits(y))
                assert bad[0].size == 0, (what, f.name, bad[0][:5])
        else:
            assert x == y, (what, f.name)


def test_every_section7_run_is_the_python_run_bit_for_bit(section7_runs):
    for name in CLAIM_RUNS:
        with warnings.catch_warnings():
            warnings.simplefilter("error", CompiledFallbackWarning)
            res = run(name, backend="compiled")
        _same(res, run(name, backend="python"), name)
        _same(section7_runs[name], res, name)  # the session's runs are these


def test_both_section8_experiments_are_the_python_runs_bit_for_bit(experiment_runs):
    for name in ("exp_flat", "exp_curved"):
        with warnings.catch_warnings():
            warnings.simplefilter("error", CompiledFallbackWarning)
            res = ex.run_experiment(name, backend="compiled")
        _same(res, ex.run_experiment(name, backend="python"), name)
        _same(experiment_runs[name], res, name)


def _panda():
    import roboticstoolbox as rtb

    from fti_analysis.robot import JointFriction, Tool, from_roboticstoolbox

    base = from_roboticstoolbox(rtb.models.DH.Panda())
    friction = [JointFriction(1.0 + 0.2 * j, 0.3, 0.7 + 0.1 * j) for j in range(7)]
    return base.replace(tool=Tool(tcp=(0.0, 0.0, 0.1), mass=0.5), friction=friction)


def test_a_seven_joint_arm_with_friction_sensor_and_null_space_is_bit_for_bit():
    from fti_analysis.controller import ApproachReference
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

    arm = _panda()
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    T0 = arm.fkine(q0)
    wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.004), ke=3e4)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.008, 0.4)
    sensor = ForceSensor(noise_std=0.2, delay_samples=3, resolution=0.01, seed=11)
    runs = []
    for backend in ("python", "compiled"):
        ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=10.0,
                                       eta=0.02, inner="ct", damping=0.01)  # fmt: skip
        runs.append(simulate(arm, ctrl, wall, q0, 1.2, sensor=sensor, n_sub=4,
                             record=RecordFields("xr", "eo", "xd"), backend=backend))  # fmt: skip
        runs[-1] = (runs[-1], ctrl.state())
    (py, py_state), (cc, cc_state) = runs
    assert cc.backend["name"] == "compiled", cc.backend
    assert py.contact.any() and not py.diverged
    _same(cc, py, "panda")
    assert cc_state == py_state  # the controller left as the Python steps leave it


def test_a_diverging_run_is_made_again_by_python_with_its_reason():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    wall = Wall((0, 0, 1), (0, 0, 0.4), 1e10)
    res = simulate(plant, ctrl, wall, q0, 2.0, backend="compiled")
    plant, ctrl, q0 = ex.build(exp)
    ref = simulate(plant, ctrl, wall, q0, 2.0)
    assert res.diverged and res.reason == ref.reason and res.t_diverged == ref.t_diverged
    assert res.backend["name"] == "python" and "stopped" in res.backend["fallback"]
    _same(res, ref, "diverged")


def test_an_uncovered_case_warns_and_runs_python_and_auto_is_silent():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    with pytest.warns(CompiledFallbackWarning, match="RecordFields"):
        res = simulate(plant, ctrl, exp.surface, q0, 0.05, record=lambda t, c: (t,),
                       backend="compiled")  # fmt: skip
    assert res.backend["name"] == "python"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = simulate(plant, ctrl, exp.surface, q0, 0.05, record=lambda t, c: (t,),
                       backend="auto")  # fmt: skip
    assert res.backend["name"] == "python" and "RecordFields" in res.backend["fallback"]
    with pytest.raises(ValueError, match="backend must be one of"):
        simulate(plant, ctrl, exp.surface, q0, 0.05, backend="numba")


def test_progress_sees_every_sample_and_a_second_run_opens_the_same_library():
    exp = ex.experiment("exp_flat")
    seen = []
    plant, ctrl, q0 = ex.build(exp)
    a = simulate(plant, ctrl, exp.surface, q0, 1.0, sensor=exp.sensor, backend="compiled",
                 progress=lambda t, d: seen.append(t))  # fmt: skip
    assert a.backend["name"] == "compiled"
    assert seen == [k * 0.005 for k in range(201)]
    plant, ctrl, q0 = ex.build(exp)
    b = simulate(plant, ctrl, exp.surface, q0, 1.0, sensor=exp.sensor, backend="compiled")
    assert b.backend["cache"] == "process" and b.backend["compile_s"] == 0.0
    _same(a, b, "again")


def test_record_fields_are_what_the_callbacks_recorded():
    rec = RecordFields("xr", "eo")
    assert rec.width == 6 and rec == RecordFields("xr", "eo")
    with pytest.raises(ValueError, match="names must be among"):
        RecordFields("x")
    with pytest.raises(ValueError, match="must not repeat"):
        RecordFields("xd", "xd")
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    res = simulate(plant, ctrl, exp.surface, q0, 0.2, record=rec)
    plant, ctrl, q0 = ex.build(exp)
    old = simulate(plant, ctrl, exp.surface, q0, 0.2,
                   record=lambda t, c: (*c.reference.floats(t)[0], *c.eo))  # fmt: skip
    assert np.array_equal(_bits(res.extra), _bits(old.extra))
