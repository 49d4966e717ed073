"""Bad input of the simulation side and the catalogue (issue 17's reproducers), each a
clear ValueError or TypeError naming the parameter, and a diverging run that returns."""

import math

import numpy as np
import pytest


def test_sensor_refuses_delays_and_resolutions_it_cannot_honour():
    from fti_analysis.sensor import MAX_DELAY_SAMPLES, MIN_RESOLUTION, ForceSensor

    with pytest.raises(ValueError, match="^delay_samples must be at most 256"):
        ForceSensor(delay_samples=10**9)  # was: an 8 GB allocation
    with pytest.raises(ValueError, match="^resolution must be 0 .none. or at least 1e-09 N"):
        ForceSensor(resolution=1e-310)  # was: accepted, every reading overflowed
    assert ForceSensor(delay_samples=MAX_DELAY_SAMPLES, resolution=MIN_RESOLUTION)


@pytest.mark.parametrize(
    "call",
    [
        lambda: __import__("fti_analysis.paper.scenarios", fromlist=["run"]).run("fig8", T=1e-9),
        lambda: __import__("fti_analysis.paper.experiments", fromlist=["x"]).run_experiment(
            "exp_flat", duration=1e300
        ),
    ],
    ids=["T=1e-9", "duration=1e300"],
)
def test_work_beyond_the_limit_is_refused_before_anything_runs(call):
    with pytest.raises(ValueError, match=r"RK4 substeps exceeds max_substeps = 2000000"):
        call()  # were: hangs


def test_a_diverging_experiment_returns_its_result_and_metrics():
    from fti_analysis.paper.experiments import run_experiment

    res = run_experiment("exp_flat", eta=50.0)  # was: IndexError, the result lost
    assert res.diverged and 0.5 < res.t_diverged < 1.5 and "exceeds" in res.reason
    assert res.metrics["t_diverged"] == res.t_diverged


def test_finite_input_that_overflows_is_an_error_not_nan():
    from fti_analysis.paper.arm import nominal_arm
    from fti_analysis.paper.environment import contact_force

    arm = nominal_arm()
    with pytest.raises(ValueError, match="^forward_dynamics: the result overflows"):
        arm.forward_dynamics([0, 0.5, -2], [1e200] * 3, [0, 0, 0])
    with pytest.raises(ValueError, match="^h: the result overflows"):
        arm.h([0, 0.5, -2], [1e200] * 3)
    with pytest.raises(ValueError, match="^contact_force overflows"):
        contact_force(1e300, -1e300, 1e300)
    assert np.all(np.isfinite(arm.forward_dynamics([0, 0.5, -2], [1.0] * 3, [0, 0, 0])))


def test_wrong_objects_are_type_errors_naming_the_parameter():
    from fti_analysis import closed_loop as cl
    from fti_analysis.paper.experiments import variant
    from fti_analysis.paper.scenarios import run

    with pytest.raises(TypeError, match="^name must be a scenario name"):
        run(None)  # was: AttributeError
    with pytest.raises(TypeError, match="^op must be a ClosedLoopPoint"):
        cl.linearize(None)
    with pytest.raises(ValueError, match="^x must hold the 14 loop states"):
        cl.loop_map(cl.operating_point("fig8"), [0.0] * 13)  # was: IndexError
    with pytest.raises(TypeError, match="^value must be a real number"):
        variant("exp_flat", "eta", "x")


@pytest.mark.parametrize("field", ["dxe", "t_feature", "fd_step", "feature_time", "duration"])
def test_scenario_overrides_are_blamed_on_their_own_names(field):
    from fti_analysis.paper.scenarios import run

    with pytest.raises(ValueError, match=rf"^{field} must be"):
        run("fig8", **{field: math.nan})  # were: blamed on xe_est, z0, f1


def test_ikine_options_are_checked():
    from fti_analysis.paper.arm import nominal_arm

    arm = nominal_arm()
    q = [0.0, 0.5, -2.0]
    with pytest.raises(ValueError, match="^max_cond must be finite"):
        arm.ikine(arm.fkine(q), q, max_cond=math.nan)  # was: the singularity guard off
    with pytest.raises(ValueError, match="^max_cond must be at least 1"):
        arm.ikine(arm.fkine(q), q, max_cond=0.5)
    with pytest.raises(ValueError, match="^tol must be positive"):
        arm.ikine(arm.fkine(q), q, tol=-1.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"skip": 5.0, "duration": 0.5}, "^skip must leave at least 8 adaptation periods"),
        ({"skip": -1.0}, "^skip must be non-negative"),
        ({"dx": 0.5}, "^dx must be a small perturbation"),
        ({"limit": 0.0}, "^limit must be positive"),
    ],
)
def test_validation_runs_refuse_windows_and_perturbations_they_cannot_fit(kwargs, message):
    from fti_analysis import closed_loop as cl

    op = cl.operating_point("fig8")
    with pytest.raises(ValueError, match=message):  # were: rho = NaN, a (-200, 101)
        cl.validate(op, 0.3, **kwargs)  # window, numpy's zero-size array error


def test_root_search_and_stiffness_schedules_refuse_what_they_cannot_do():
    from fti_analysis.paper.environment import StepStiffness
    from fti_analysis.stability import MAX_BAND_BRANCHES, quasipolynomial_roots

    with pytest.raises(ValueError, match="^band must be at most 1000 root branches"):
        quasipolynomial_roots(0.3, 1.0, 600.0, 4e4, 0.005, band=1e9)  # was: a hang
    r = quasipolynomial_roots(0.3, 1.0, 600.0, 4e4, 0.005, band=MAX_BAND_BRANCHES * 6.28 / 0.005)
    assert r.roots.size > 0
    with pytest.raises(TypeError, match="^values must be a sequence of stiffnesses"):
        StepStiffness(values=5, switch_times=())  # was: "object of type 'int' has no len()"
    with pytest.raises(ValueError, match="^values must be positive"):
        StepStiffness(values=(-1.0,), switch_times=())


def test_counts_complex_vectors_unreachable_starts_and_cli_options_are_named():
    from fti_analysis._validation import as_count
    from fti_analysis.cli import main
    from fti_analysis.paper.arm import nominal_arm
    from fti_analysis.paper.experiments import run_experiment
    from fti_analysis.sensor import ForceSensor

    assert as_count("n", 3.0) == 3 and as_count("n", 2**60) == 2**60
    with pytest.raises(ValueError, match=r"^seed must be an integer, got the float 1e\+300"):
        ForceSensor(seed=1e300)  # was: accepted, a count no float can hold
    with pytest.raises(TypeError, match="^q must be real, got a complex array"):
        nominal_arm().inertia(np.array([1j, 0.0, 0.0]))  # was: the real part, a warning
    with pytest.raises(ValueError, match=r"^x0, y0 = \(5.0, -0.15\): the start point .* out of"):
        run_experiment("exp_flat", x0=5.0)  # was: the solver's "TCP target" only
    assert main(["bounds", "--m", "-1"]) == 2


def test_cli_names_the_option_the_user_typed(capsys):
    from fti_analysis.cli import main

    for opt in ("--m", "--b", "--lam"):
        assert main(["bounds", opt, "nan"]) == 2
        assert f"fti-analysis: error: {opt} must be finite" in capsys.readouterr().err
