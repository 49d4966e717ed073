"""The explorer: driven through its widgets, its numbers against ForceLoop and the robot.

References: :class:`fti_analysis.design.ForceLoop` built from the values the
widgets show (the explorer must show exactly its numbers), a dense scan of the
spectral radius for the verdict, the paper's Taylor bound (32) for Fig. 8
(0.6875, printed in Sec. VII-C), and the robot simulations run directly
(``scenarios.run``, ``sim.simulate``) for the robot button.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis.design import ForceLoop, Sensor
from fti_analysis.explore import (
    CONTACT_THRESHOLD,
    DELAY_SEARCH,
    IMPACT_SPEEDS,
    ArmTask,
    Explorer,
    LoopSettings,
    ScenarioTask,
    evaluate,
)
from fti_analysis.paper import experiments as ex
from fti_analysis.paper import scenarios
from fti_analysis.sim import simulate
from fti_analysis.stability import ZETA_OSCILLATORY

CONTROL_NAMES = {
    "m", "b", "ke_min", "ke_max", "ke", "rate_hz", "n_lam", "update", "filter",
    "cutoff_hz", "delay", "eta", "fd", "inner", "approach_speed", "simulate",
}  # fmt: skip


@pytest.fixture(scope="module")
def fig8():
    return Explorer.preset("fig8")


def _loop_from_widgets(exp: Explorer) -> ForceLoop:
    c = {k: w.value for k, w in exp.controls.items() if k != "simulate"}
    base = exp._base
    tdc = c["inner"] == "tdc"
    return ForceLoop(
        c["m"], c["b"], c["n_lam"] / c["rate_hz"], T=1.0 / c["rate_hz"], update=c["update"],
        sensor=Sensor(c["cutoff_hz"] if c["filter"] else None, c["delay"]), inner=c["inner"],
        robot_mass=base.robot_mass if tdc else None, model_mass=base.model_mass if tdc else None,
    )  # fmt: skip


def _check_state_is_forceloops(exp: Explorer) -> None:
    c = {k: w.value for k, w in exp.controls.items() if k != "simulate"}
    loop = _loop_from_widgets(exp)
    st = exp.state
    assert st["error"] is None
    eta, ke = c["eta"], c["ke"]
    eta_star, ke_worst = loop.eta_bound_over(c["ke_min"], c["ke_max"])
    assert st["eta_bound"] == eta_star and st["ke_worst"] == ke_worst
    assert st["eta_bound_nominal"] == loop.eta_bound(ke)
    assert st["taylor_bound"] == loop.taylor_bound()
    np.testing.assert_array_equal(st["poles"], loop.poles(eta, ke))
    np.testing.assert_array_equal(st["eta_curve"], loop.eta_bound(st["ke_grid"]))
    assert st["ke_limit"] == loop.ke_limit(eta)
    assert st["eta_margin"] == eta_star / eta
    if st["verdict"] != "unstable":
        assert st["delay_margin"] == loop.delay_margin(eta, ke_worst, max_extra=DELAY_SEARCH)
    step = loop.step_response(eta, ke, duration=exp._opts["response_time"])
    np.testing.assert_array_equal(st["step"].force, step.force)
    crack = loop.crack_response(eta, ke, fd=c["fd"], depth=exp._opts["crack_depth"],
                                flank_time=exp._opts["crack_flank"])  # fmt: skip
    np.testing.assert_array_equal(st["crack"].force_error, crack.force_error)
    # the page shows the same eta*
    assert f'<span class="fti-eta-star">{eta_star:.4f}</span>' in st["message"]
    _check_approach_is_forceloops(exp, loop)


def _approach_html(exp: Explorer) -> str:
    msg = exp.state["message"]
    return msg.split('<span class="fti-approach">', 1)[1].split("</span></td>", 1)[0]


def _check_approach_is_forceloops(exp: Explorer, loop: ForceLoop) -> None:
    """The approach view: ForceLoop's approach_response and approach_speed_limit at the
    widgets' eta, nominal ke, f_d and approach speed (the library's own defaults of
    contact threshold and phase), drawn and written on the page."""
    c = {k: w.value for k, w in exp.controls.items() if k != "simulate"}
    st, v, fd = exp.state, c["approach_speed"], c["fd"]
    if not fd > 1.0:  # approach_response refuses it (1 N: its default contact threshold)
        assert st["approach"] is st["approach_limit"] is st["approach_margin"] is None
        assert "not computed" in _approach_html(exp)
        return
    ref = loop.approach_response(
        c["eta"], c["ke"], speed=v, fd=fd, duration=exp._opts["approach_time"]
    )
    a = st["approach"]
    np.testing.assert_array_equal(a.t, ref.t)
    np.testing.assert_array_equal(a.force, ref.force)
    np.testing.assert_array_equal(a.contact_loss_times, ref.contact_loss_times)
    assert (a.impact_time, a.peak_force, a.outcome) == (
        ref.impact_time, ref.peak_force, ref.outcome
    )  # fmt: skip
    limit = loop.approach_speed_limit(c["eta"], c["ke"], c["ke"], fd=fd)
    assert st["approach_limit"] == limit and st["approach_margin"] == limit / v
    assert st["approach_error"] is None
    # drawn: the force trace, and one dashed segment at each contact loss
    views = exp._views
    np.testing.assert_array_equal(views.approach.get_xdata(), ref.t)
    np.testing.assert_array_equal(views.approach.get_ydata(), ref.force)
    x = np.asarray(views.losses.get_xdata(), float)
    np.testing.assert_array_equal(x[0::3], ref.contact_loss_times)
    np.testing.assert_array_equal(x[1::3], ref.contact_loss_times)
    assert np.isnan(x[2::3]).all()
    # written: the peak, the losses, the outcome and the limit
    text = _approach_html(exp)
    assert f"at {1e3 * v:.3g} mm/s" in text
    if ref.outcome != "diverges":
        assert f"peak {ref.peak_force:.4g} N" in text and ref.outcome in text
        assert ("contact lost</b> " in text) == (ref.contact_losses > 0)
        if ref.contact_losses:
            assert f"{ref.contact_losses}×" in text
        if 0.0 < limit < math.inf:
            assert f"{1e3 * limit:.4g} mm/s ({limit / v:.3g}× the approach)" in text


def test_controls_are_the_documented_widgets_and_the_start_is_the_papers_fig8(fig8):
    assert set(fig8.controls) == CONTROL_NAMES
    c = fig8.controls
    sc = scenarios.scenario("fig8")
    assert (c["m"].value, c["b"].value, c["eta"].value) == pytest.approx((1.0, 440.0, 0.3))
    assert (c["rate_hz"].value, c["n_lam"].value) == (pytest.approx(1 / sc.T), 5)
    # (32) for Sec. VII-C as printed: 0.6875 = (440 * 0.005)/(440 * 0.005 + 1)
    assert fig8.state["taylor_bound"] == pytest.approx(0.6875, abs=1e-12)
    # the exact bound of the 1 kHz loop with lam = 5 ms lies above the Taylor one
    assert fig8.state["eta_bound"] == pytest.approx(0.78795, abs=5e-5)
    assert fig8.state["verdict"] == "stable"
    _check_state_is_forceloops(fig8)


@pytest.mark.parametrize(
    "changes",
    [
        {"b": 800.0},
        {"m": 2.0, "ke": 1.2e5},
        {"rate_hz": 500.0, "n_lam": 3},
        {"update": "immediate", "eta": 0.5},
        {"filter": True, "cutoff_hz": 80.0, "delay": 2},
        {"ke_min": 1e4, "ke_max": 2.5e5},
    ],
)
def test_moving_controls_gives_forceloops_numbers(changes):
    exp = Explorer.preset("fig8")
    for name, value in changes.items():
        exp.controls[name].value = value
    _check_state_is_forceloops(exp)


def test_exp_flat_preset_is_the_sec_viii_z_axis_with_the_sensor_and_tdc():
    exp = Explorer.preset("exp_flat")
    c = exp.controls
    assert (c["m"].value, c["b"].value, c["rate_hz"].value) == pytest.approx((50, 1571, 200))
    assert c["filter"].value and c["cutoff_hz"].value == pytest.approx(31.25)
    assert c["delay"].value == 1 and c["inner"].value == "tdc"
    assert (exp._base.robot_mass, exp._base.model_mass) == pytest.approx(
        ex.force_axis_inertia("exp_flat")
    )
    _check_state_is_forceloops(exp)
    # the experiment's eta = 0.001 is far inside: a margin of about a hundred
    assert 50 < exp.state["eta_margin"] < 500 and exp.state["verdict"] == "stable"


def test_verdict_agrees_with_a_dense_spectral_radius_scan(fig8):
    exp = Explorer.preset("fig8")
    eta_star = exp.state["eta_bound"]
    kes = np.geomspace(4e4, 8e4, 401)
    loop = _loop_from_widgets(exp)
    for factor in (0.98, 1.02):
        exp.controls["eta"].value = factor * eta_star
        rho = np.max(np.asarray(loop.spectral_radius(exp.controls["eta"].value, kes)))
        assert (exp.state["verdict"] == "unstable") == (rho >= 1.0)
    assert exp.state["verdict"] == "unstable" and exp.state["delay_margin"] == -1
    # an oscillatory setting: stable, but the least damped pole below zeta_min
    exp.controls["eta"].value = 0.7
    st = exp.state
    assert st["verdict"] == "oscillatory"
    zeta = np.min(np.asarray(loop.damping(exp.controls["eta"].value, st["ke_range_grid"])))
    assert st["damping"] == zeta < ZETA_OSCILLATORY and "zeta = " in st["reason"]


def test_a_value_beyond_a_slider_is_kept_and_widens_its_range_not_clamped():
    # ipywidgets' sliders clamp to their range (b = 1e5 became 10**max = 13 914) and
    # IntSlider truncates: the explorer's keep the value and widen the range instead
    exp = Explorer.preset("fig8")
    for name, value in (("b", 1e5), ("eta", 1e-6), ("ke_max", 3e6), ("n_lam", 40),
                        ("approach_speed", 5.0), ("approach_speed", 1e-5)):  # fmt: skip
        before = exp.controls[name].max
        with exp.hold():
            exp.controls[name].value = value
        c = exp.controls[name]
        assert c.value == value and type(c.value) is type(value)
        lo, hi = (10**c.min, 10**c.max) if name != "n_lam" else (c.min, c.max)
        assert lo <= value <= hi and c.max >= before
        assert exp.state["error"] is None
        _check_state_is_forceloops(exp)


@pytest.mark.parametrize(
    ("name", "value", "error", "pattern"),
    [
        ("b", -5.0, ValueError, r"^b must be positive, got -5\.0"),
        ("b", 0.0, ValueError, r"^b must be positive"),
        ("m", float("nan"), ValueError, r"^m must be finite"),
        ("ke", float("inf"), ValueError, r"^ke must be finite"),
        ("eta", 0.0, ValueError, r"^eta must be positive"),
        ("rate_hz", "1000", TypeError, r"^rate_hz must be a real number, got '1000'"),
        ("cutoff_hz", True, TypeError, r"^cutoff_hz must be a real number, got True"),
        ("ke_min", None, TypeError, r"^ke_min must be a real number"),
        ("m", 1 + 2j, TypeError, r"^m must be a real number"),
        ("n_lam", 2.7, ValueError, r"^n_lam must be an integer, got 2\.7"),
        ("n_lam", 0, ValueError, r"^n_lam must be >= 1, got 0"),
        ("delay", -1, ValueError, r"^delay must be >= 0, got -1"),
        ("fd", float("nan"), ValueError, r"^fd must be finite"),
        ("fd", "20", TypeError, r"^fd must be a real number"),
        ("approach_speed", 0.0, ValueError, r"^approach_speed must be positive, got 0\.0"),
        ("approach_speed", -0.04, ValueError, r"^approach_speed must be positive"),
        ("approach_speed", float("nan"), ValueError, r"^approach_speed must be finite"),
        ("approach_speed", float("inf"), ValueError, r"^approach_speed must be finite"),
        ("approach_speed", "fast", TypeError, r"^approach_speed must be a real number"),
        ("approach_speed", True, TypeError, r"^approach_speed must be a real number"),
    ],
)  # fmt: skip
def test_a_value_a_control_cannot_hold_is_refused_by_name_and_nothing_changes(
    fig8, name, value, error, pattern
):
    before = fig8.controls[name].value
    state = dict(fig8.state)
    with pytest.raises(error, match=pattern):
        fig8.controls[name].value = value
    assert fig8.controls[name].value == before
    assert fig8.state["eta_bound"] == state["eta_bound"] and fig8.state["error"] is None


def test_a_non_positive_force_in_the_box_is_kept_and_refused_visibly_by_the_loop():
    exp = Explorer.preset("fig8")
    exp.controls["fd"].value = -3.0  # BoundedFloatText made this 0.01 silently
    assert exp.controls["fd"].value == -3.0
    assert exp.state["error"] == "fd must be positive, got -3.0"
    assert "setting refused" in exp.state["message"]
    exp.controls["fd"].value = 2e5  # above the old box's max of 1e5: kept
    assert exp.controls["fd"].value == 2e5 and exp.state["error"] is None
    _check_state_is_forceloops(exp)


def test_a_refused_combination_is_a_message_and_the_views_keep_the_last_good_numbers():
    exp = Explorer.preset("fig8")
    before = exp.state["eta_bound"]
    image = exp._image.value
    exp.controls["ke_min"].value = 2e5  # above ke_max = 8e4
    assert "ke_min must not exceed ke_max" in exp.state["error"]
    assert "setting refused" in exp.state["message"] and "Traceback" not in exp.state["message"]
    assert exp.state["eta_bound"] == before and exp._image.value == image
    exp.controls["ke_max"].value = 3e5  # consistent again
    assert exp.state["error"] is None
    _check_state_is_forceloops(exp)


def test_hold_batches_changes_into_one_update():
    exp = Explorer.preset("fig8")
    calls = []
    original = exp.update
    exp.update = lambda: (calls.append(1), original())
    with exp.hold():
        exp.controls["ke_min"].value = 1e4
        exp.controls["ke_max"].value = 2e5
    assert len(calls) == 1
    _check_state_is_forceloops(exp)


def test_evaluate_and_settings_refuse_bad_input():
    with pytest.raises(ValueError, match="ke_min must not exceed"):
        LoopSettings(1.0, 440.0, 8e4, 4e4, 5e4, 1000.0)
    with pytest.raises(ValueError, match="rate_hz"):
        LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, -1.0)
    with pytest.raises(ValueError, match="robot_mass"):
        LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, 1000.0, inner="tdc")
    with pytest.raises(ValueError, match="update"):
        LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, 1000.0, update="late")
    with pytest.raises(TypeError, match="settings"):
        Explorer({"m": 1.0})
    with pytest.raises(ValueError, match="name must be one of"):
        Explorer.preset("fig99")
    s = LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, 1000.0, n_lam=5, eta=0.3)
    # a cut-off far above the rate is refused by ForceLoop, by name
    with pytest.raises(ValueError, match="cutoff_hz"):
        evaluate(s.replace(cutoff_hz=1e12))


@pytest.mark.parametrize(
    ("zeta_min", "error", "pattern"),
    [
        (2.0, ValueError, r"^zeta_min must be a damping ratio below 1"),
        (1.0, ValueError, r"^zeta_min must be a damping ratio below 1"),
        (float("nan"), ValueError, r"^zeta_min must be finite"),
        (0.0, ValueError, r"^zeta_min must be positive"),
        (-0.1, ValueError, r"^zeta_min must be positive"),
        (float("inf"), ValueError, r"^zeta_min must be finite"),
        ("0.3", TypeError, r"^zeta_min must be a real number"),
        ([0.3], TypeError, r"^zeta_min must be a single number"),
    ],
)  # fmt: skip
def test_zeta_min_is_refused_outside_0_1_in_evaluate_the_explorer_and_its_presets(
    zeta_min, error, pattern
):
    # zeta_min = 2 called every stable setting "oscillatory", NaN every one "stable"
    s = LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, 1000.0, n_lam=5, eta=0.3)
    with pytest.raises(error, match=pattern):
        evaluate(s, zeta_min=zeta_min)
    with pytest.raises(error, match=pattern):
        Explorer(s, task=None, zeta_min=zeta_min)
    with pytest.raises(error, match=pattern):
        Explorer.preset("fig8", zeta_min=zeta_min)


def test_zeta_min_inside_0_1_gives_the_verdicts_it_did():
    s = LoopSettings(1.0, 440.0, 4e4, 8e4, 8e4, 1000.0, n_lam=5, eta=0.7)
    zeta = evaluate(s)["damping"]
    assert evaluate(s, zeta_min=0.3)["verdict"] == "oscillatory" and zeta < 0.3
    assert evaluate(s, zeta_min=0.99 * zeta)["verdict"] == "stable"


@pytest.mark.parametrize(
    ("option", "value", "pattern"),
    [
        ("response_time", -1.0, r"^response_time must be positive"),
        ("response_time", float("nan"), r"^response_time must be finite"),
        ("response_time", 1e300, r"^response_time=1e\+300 s: duration .* more than 2e6 ticks"),
        ("crack_depth", 0.0, r"^crack_depth must be positive"),
        ("crack_flank", float("inf"), r"^crack_flank must be finite"),
        ("crack_flank", 1e300, r"^crack_depth=0\.02 m, crack_flank=1e\+300 s: duration"),
        ("approach_time", -1.0, r"^approach_time must be positive"),
        ("approach_time", float("nan"), r"^approach_time must be finite"),
        ("approach_time", 1e300, r"^approach_time=1e\+300 s: duration .* 2000000 ticks"),
        ("approach_time", 1e-3, r"^approach_time=0\.001 s ends before the impact at t = 0\.0025"),
    ],
)  # fmt: skip
def test_evaluate_names_its_own_options(option, value, pattern):
    # these were refused by ForceLoop as "duration" / "depth" / "flank_time"
    s = LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, 1000.0, n_lam=5, eta=0.3)
    with pytest.raises(ValueError, match=pattern):
        evaluate(s, **{option: value})


def test_a_refusal_by_forceloop_names_the_explorers_own_fields():
    # ForceLoop speaks of "ke" and "T"; the explorer's fields are ke_min/ke_max and rate_hz
    s = LoopSettings(1.0, 440.0, 4e4, 8e4, 5e4, 1000.0, n_lam=5, eta=0.3)
    pattern = r"^ke_min=40000\.0, ke_max=1e\+300 N/m: ke_max = 1e\+300: ke \(with m"
    with pytest.raises(ValueError, match=pattern):
        evaluate(s.replace(ke_max=1e300))
    with pytest.raises(ValueError, match=r"T=1e-300.*\(T = 1/rate_hz, .*rate_hz=1e\+300 Hz"):
        evaluate(s.replace(rate_hz=1e300))


def test_a_range_near_the_edge_of_forceloops_groups_is_drawn_not_refused():
    # the eta*(ke) curve spans the range widened 2x; beyond kappa_T = ke T^2/m = 1e6 the
    # loop is not computed, so the curve stops there (it refused this range before)
    s = LoopSettings(1.0, 440.0, 1e11, 6e11, 3e11, 1000.0, n_lam=1, eta=1e-3)
    out = evaluate(s)
    assert out["ke_grid"][-1] == pytest.approx(1e12, rel=1e-9) and out["ke_grid"][-1] < 1e12
    assert out["eta_bound"] == s.loop().eta_bound_over(1e11, 6e11)[0]
    # an ordinary range keeps its 2x widening
    grid = evaluate(s.replace(ke_min=4e4, ke_max=8e4, ke=5e4, n_lam=5, eta=0.3))["ke_grid"]
    assert (grid[0], grid[-1]) == pytest.approx((4e4 / 1.5, 1.6e5))


def test_settings_check_the_masses_and_evaluate_and_explorer_check_their_arguments():
    base = dict(m=1.0, b=440.0, ke_min=4e4, ke_max=8e4, ke=5e4, rate_hz=1000.0, n_lam=5)
    for kw, error, pattern in (
        (dict(inner="tdc", robot_mass=float("nan")), ValueError, r"^robot_mass must be finite"),
        (dict(robot_mass=-3.0), ValueError, r"^robot_mass must be positive"),
        (dict(inner="tdc", robot_mass=3.0, model_mass="x"), TypeError, r"^model_mass must be"),
        (dict(update=["literal"]), ValueError, r"^update must be one of"),
        (dict(inner=["ideal"]), ValueError, r"^inner must be one of"),
        (dict(approach_speed=0.0), ValueError, r"^approach_speed must be positive"),
        (dict(approach_speed="0.04"), TypeError, r"^approach_speed must be a real number"),
    ):
        with pytest.raises(error, match=pattern):
            LoopSettings(**base, **kw)
    with pytest.raises(TypeError, match=r"^s must be a LoopSettings, got dict"):
        evaluate({"m": 1.0})
    s = LoopSettings(**base, eta=0.3)
    with pytest.raises(TypeError, match=r"^title must be a str or None, got int"):
        Explorer(s, task=None, title=5)
    with pytest.raises(ValueError, match=r"^approach_time must be positive"):
        Explorer(s, task=None, approach_time=0.0)
    # the eta slider is logarithmic: eta = 0 was shown and computed as 1e-4 silently
    with pytest.raises(ValueError, match=r"^eta must be > 0 in the explorer"):
        Explorer(s.replace(eta=0.0), task=None)
    assert evaluate(s.replace(eta=0.0))["eta_margin"] == math.inf


def test_robot_button_runs_fig8_in_a_thread_equal_to_the_scenario_and_to_the_1d_crack():
    exp = Explorer.preset("fig8")
    exp.controls["eta"].value = 0.3
    thread = exp.run_robot()
    assert thread.is_alive() or exp.state["robot"] is not None  # it returned at once
    thread.join()
    run = exp.state["robot"]
    ref = scenarios.run("fig8", eta=exp.controls["eta"].value)
    np.testing.assert_array_equal(run.force, ref.f_press)
    assert exp.progress_log[-1][1] == 1.0
    fr = [p for _, p in exp.progress_log]
    assert fr == sorted(fr)
    assert exp._robot_image.value and "done" in exp._robot_status.value
    # the three-link arm over the crack (t >= 3.5 s, k_e = 8e4) follows the exact
    # 1-D crack response: 0.12 N rms here against a 17.7 N peak deviation
    i0 = int(np.searchsorted(run.t, run.t_pred[0] - 1e-9))
    np.testing.assert_allclose(run.t[i0 : i0 + len(run.t_pred)], run.t_pred, atol=1e-12)
    d = run.force[i0 : i0 + len(run.t_pred)] - run.f_pred
    assert math.sqrt(np.mean(d**2)) < 0.25
    assert np.max(np.abs(run.f_pred - run.fd[0])) > 15.0


def test_robot_run_notes_what_the_sec_vii_arm_cannot_honour():
    s = Explorer.preset("fig8").settings().replace(update="immediate", cutoff_hz=50.0)
    run = ScenarioTask("fig8").run(s.replace(fd=20.0))
    assert any("immediate" in n for n in run.notes) and any("sensor" in n for n in run.notes)


def test_arm_task_equals_the_experiments_own_pieces_run_directly_and_reports_progress():
    task = ArmTask.from_experiment("exp_flat", duration=1.5)
    s = Explorer.preset("exp_flat").settings()
    seen = []
    run = task.run(s, progress=lambda t, d: seen.append(t))
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)  # its surface, not the task's Wall
    old = simulate(plant, ctrl, exp.surface, q0, 1.5, sensor=exp.sensor, n_sub=exp.n_sub)
    np.testing.assert_array_equal(run.result.f, old.f)
    assert len(seen) == len(run.t) == 301 and not run.diverged
    # contact happens in the window, and the prediction starts at the first contact
    assert run.t_pred.size and run.t_pred[0] == run.t[np.argmax(run.result.contact)]
    # a different nominal stiffness is noted
    other = task.run(s.replace(ke=5e4))
    assert any("1e+05" in n and "5e+04" in n for n in other.notes)


def test_cancel_stops_a_robot_run_and_the_button_comes_back():
    exp = Explorer(Explorer.preset("exp_flat").settings(), ArmTask.from_experiment("exp_flat"))
    exp.run_robot()
    exp.cancel()
    assert "cancelled" in exp._robot_status.value and exp.state["robot"] is None
    assert exp.controls["simulate"].disabled is False


def test_no_task_means_a_message_not_an_error_and_the_default_robot_is_the_puma560():
    exp = Explorer(Explorer.preset("fig8").settings(), task=None)
    assert exp.run_robot() is None and "no robot task" in exp._robot_status.value
    assert exp.controls["simulate"].disabled
    default = Explorer(Explorer.preset("exp_flat").settings())
    assert default.task == "puma560" and not default.controls["simulate"].disabled
    default.run_robot()
    default.cancel()  # builds the Sec. VIII arm task, then stops the run at once
    assert isinstance(default.task, ArmTask) and "exp_flat" in default.task.name
    with pytest.raises(TypeError, match="task"):
        Explorer(Explorer.preset("fig8").settings(), task="ur5")


def test_the_explorer_displays_as_a_widget_and_blits_after_the_first_draw(fig8):
    bundle = fig8._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    exp = Explorer.preset("fig8")
    assert exp._views.last_render == "full"
    exp.controls["b"].value = 450.0  # a small move: the ranges hold, only the lines move
    assert exp._views.last_render == "blit"
    assert exp._image.value[:8] == b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------ the approach view
def test_preset_approach_speeds_are_the_tools_speed_at_the_first_contact_of_their_runs():
    # Fig. 8: the three-link arm along x; Sec. VIII: the six-axis PUMA 560 along -z
    r = scenarios.run("fig8")
    i = int(np.argmax(r.f_press > 0))
    assert IMPACT_SPEEDS["fig8"] == pytest.approx(r.xd[i - 1, 0], abs=5e-4)
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    res = simulate(plant, ctrl, exp.surface, q0, 1.6, sensor=exp.sensor, n_sub=exp.n_sub)
    i = int(np.argmax(res.f_press > 0))
    v = (res.x[i - 1] - res.x[i - 2]) @ np.asarray(res.direction) / (res.t[i - 1] - res.t[i - 2])
    assert IMPACT_SPEEDS["exp_flat"] == pytest.approx(v, abs=5e-4)
    for name in ("fig8", "exp_flat"):
        explorer = Explorer.preset(
            name,
        )
        assert explorer.controls["approach_speed"].value == IMPACT_SPEEDS[name]
        assert explorer.settings().approach_speed == IMPACT_SPEEDS[name]
        _check_state_is_forceloops(explorer)


def test_approach_view_marks_the_losses_above_the_speed_limit_and_none_below_it():
    exp = Explorer.preset("exp_flat")
    limit = exp.state["approach_limit"]
    assert 0.0 < limit < math.inf and exp.state["approach"].contact_losses == 0
    for factor, lost in ((0.9, False), (1.1, True), (3.0, True)):
        exp.controls["approach_speed"].value = factor * limit
        a = exp.state["approach"]
        assert (a.contact_losses > 0) == lost, factor
        assert exp.state["approach_margin"] == pytest.approx(1.0 / factor, rel=1e-12)
        _check_state_is_forceloops(exp)
    # above eta* the loop bounces to the end of the window, its force bounded
    exp.controls["eta"].value = 1.2 * exp.state["eta_bound_nominal"]
    a = exp.state["approach"]
    assert a.outcome == "bounces" and not a.equilibrium_stable and a.bounce_peak < 10 * a.fd
    assert "bounces" in _approach_html(exp)
    _check_state_is_forceloops(exp)


def test_approach_view_is_drawn_with_the_other_views_and_blits_on_a_small_move():
    exp = Explorer.preset("fig8")
    assert exp._views.ax_approach.get_xlim() == (0.0, float(exp.state["approach"].t[-1]))
    exp.controls["approach_speed"].value = 1.02 * exp.controls["approach_speed"].value
    assert exp._views.last_render == "blit"
    _check_state_is_forceloops(exp)


def test_a_force_not_above_the_contact_threshold_leaves_the_approach_out_and_says_why():
    exp = Explorer.preset("fig8")
    exp.controls["fd"].value = 0.5
    st = exp.state
    # the other views are computed; the approach is not, and the page says why
    assert st["error"] is None and st["approach"] is None
    assert st["approach_error"].startswith(
        f"fd = 0.5 N is not above the contact threshold of {CONTACT_THRESHOLD:g} N"
    )
    assert "not computed" in _approach_html(exp)
    assert len(exp._views.approach.get_xdata()) == len(exp._views.losses.get_xdata()) == 0
    # ForceLoop refuses the approach there for the same reason
    with pytest.raises(ValueError, match="fd must exceed contact_threshold"):
        _loop_from_widgets(exp).approach_response(0.3, 8e4, speed=0.066, fd=0.5)
    _check_state_is_forceloops(exp)
    exp.controls["fd"].value = 20.0
    assert st is not exp.state and exp.state["approach"] is not None
    _check_state_is_forceloops(exp)


def test_an_approach_forceloop_cannot_run_is_left_out_by_name_and_the_other_views_stand():
    exp = Explorer.preset("fig8")
    before = exp.state["eta_bound"]
    exp.controls["approach_speed"].value = 1e300  # the control holds it; ForceLoop cannot
    st = exp.state
    assert exp.controls["approach_speed"].value == 1e300 and st["error"] is None
    assert st["approach"] is None and st["eta_bound"] == before
    assert st["approach_error"].startswith(
        "ForceLoop.approach_response at approach_speed=1e+300 m/s, fd=20.0 N: "
    )
    assert "not computed" in _approach_html(exp)
    exp.controls["approach_speed"].value = 0.05
    assert exp.state["error"] is None and exp.state["approach_error"] is None
    _check_state_is_forceloops(exp)
