"""The simulated experiments of Sec. VIII (Figs. 14-17): they run, stay stable, and their
numbers agree with what the laws predict independently of the code that produced them."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from fti_analysis.paper.claims import seed_key
from fti_analysis.paper.experiments import (
    EXPERIMENTS,
    R_DOWN,
    SWEEP,
    experiment,
    experiment_metrics,
    read_sensitivity,
    run_experiment,
    sensitivity,
    sensitivity_markdown,
    simulate_experiment,
    start_pose,
    variant,
    write_sensitivity,
)
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
from fti_analysis.paper.puma560 import true_arm6
from fti_analysis.spread import read_spread, reproducible, within

B_Z = IMPEDANCE_EXPERIMENT.b[2]
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def runs(experiment_runs):
    out = dict(experiment_runs)
    out["curved_eta0"] = run_experiment(variant("exp_curved", "eta", 0.0), backend="auto")
    return out


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_experiment_runs_to_the_end_without_losing_contact(runs, name):
    res = runs[name]
    assert not res.diverged, res.reason
    assert res.t[-1] == pytest.approx(EXPERIMENTS[name].duration)
    m = res.metrics
    assert 0.5 < m["t_contact"] < 1.5  # during the 1.5-s approach
    assert m["contact_losses"] == 0
    # the measured force never leaves (0, 100) N after contact: no bouncing, no blow-up
    after = res.t >= m["t_contact"] + 0.05
    assert res.f_press[after].min() > 0.0 and res.f_press[after].max() < 100.0


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_position_and_orientation_are_held_while_pressing_and_sliding(runs, name):
    res = runs[name]
    # x follows the 25 cm traverse, y and the orientation stay put (thresholds: 2 mm, 5 mrad)
    assert np.max(np.abs(res.x[:, 0] - res.x_ref[:, 0])) < 2e-3
    assert np.max(np.abs(res.x[:, 1] - res.x_ref[:, 1])) < 2e-3
    assert np.max(np.abs(res.eo)) < 5e-3
    assert res.x[-1, 0] == pytest.approx(EXPERIMENTS[name].x0 + 0.25, abs=1e-3)


def test_without_adaptation_the_sheet_error_is_b_times_the_surface_speed(runs):
    # Eq. (16) with Omega = 0 at quasi-static equilibrium: f - fd = b * dz_s/dt, where z_s
    # is the sheet height under the tip (rising toward the crest, then falling).
    res, exp = runs["curved_eta0"], EXPERIMENTS["exp_curved"]
    w = (res.t > exp.t_move + 2.0) & (res.t < exp.t_end - 2.0)
    zs_dot = np.gradient(res.z_surface, res.t)
    predicted = B_Z * zs_dot[w]
    measured = res.f_press[w] - res.fd[w]
    assert np.max(np.abs(predicted)) > 2.0  # a real effect, several newtons
    assert np.max(np.abs(measured - predicted)) < 0.15 * np.max(np.abs(predicted))


def test_adaptive_law_reduces_the_sheet_error_during_the_traverse(runs):
    with_eta = runs["exp_curved"].metrics["rms_motion"]
    without = runs["curved_eta0"].metrics["rms_motion"]
    assert with_eta < 0.7 * without


def test_flat_band_excursion_is_the_break_away_at_the_traverse_start(runs):
    # once sliding (1.5 s into the traverse) the flat-surface force stays within 5 % for
    # every noise seed; the largest deviation of the seed with the largest band lies in
    # the break-away of the joints at the start of the traverse, and it is several times
    # what the force does once sliding.  (Whether it crosses 20 % is a question for the
    # committed distribution: a 1e-12 perturbation moves seed 1 across it.)
    exp = EXPERIMENTS["exp_flat"]
    early_late = {}
    for key in ("exp_flat", seed_key("exp_flat", 1), seed_key("exp_flat", 2)):
        res = runs[key]
        dev = 100.0 * np.abs(res.f_press_meas - res.fd) / 20.0
        late = (res.t >= exp.t_move + 1.5) & (res.t <= exp.t_end)
        assert dev[late].max() < 5.0
        early = (res.t >= exp.t_move) & (res.t < exp.t_move + 1.5)
        early_late[key] = (dev[early].max(), dev[late].max())
        assert max(early_late[key]) == pytest.approx(res.metrics["band_motion_pct"])
    worst = max(early_late, key=lambda k: early_late[k][0])
    assert early_late[worst][0] > 10.0 and early_late[worst][0] > 3 * early_late[worst][1]
    seeds = read_sensitivity(ROOT / "figures" / "seeds.csv")
    bands = [r["band_motion_pct"] for r in seeds if r["experiment"] == "exp_flat"]
    assert max(bands) > max(10.0, 2.5 * np.median(bands))  # single seeds break away far


def test_start_pose_puts_the_tip_above_the_surface_pointing_down():
    arm = true_arm6()
    for exp in EXPERIMENTS.values():
        q0 = start_pose(exp, arm)
        T = arm.fkine(q0)
        z_s = float(exp.surface.height(exp.x0, exp.y0))
        assert np.allclose(T[:3, 3], (exp.x0, exp.y0, z_s + exp.gap), atol=1e-9)
        assert np.allclose(T[:3, :3], np.reshape(R_DOWN, (3, 3)), atol=1e-9)


def test_substeps_do_not_move_the_impact_metrics():
    # RK4 with 8 substeps per 5 ms period (the default) vs 16: impact overshoot within
    # 2 percentage points, force held while the joints stick within 0.3 N (stick-slip
    # events may shift by one substep, so pointwise forces are not compared)
    out = {}
    for n in (8, 16):
        res = simulate_experiment(experiment("exp_flat", n_sub=n), 3.0)
        out[n] = (experiment_metrics(res, 3.0, 3.0), res)
    assert abs(out[8][0]["overshoot_pct"] - out[16][0]["overshoot_pct"]) < 2.0
    w = out[8][1].t > 2.5
    assert abs(np.mean(out[8][1].f_press[w]) - np.mean(out[16][1].f_press[w])) < 0.3


def test_same_scenario_same_numbers():
    exp = EXPERIMENTS["exp_curved"]
    runs = []
    for _ in range(2):
        runs.append(simulate_experiment(exp, 1.5))
    a, b = runs
    assert np.array_equal(a.f_press_meas, b.f_press_meas) and np.array_equal(a.q, b.q)
    assert np.std(a.f_press_meas[: int(0.5 / 0.005)]) > 0.05  # the noise is there, and seeded


def test_bad_scenarios_are_named():
    with pytest.raises(ValueError, match="unknown experiment"):
        experiment("exp_wavy")
    with pytest.raises(ValueError, match="unknown Experiment field"):
        experiment("exp_flat", stiffness=1.0)
    with pytest.raises(ValueError, match="duration"):
        experiment("exp_flat", duration=10.0)
    with pytest.raises(ValueError, match="eta"):
        experiment("exp_flat", eta=-0.1)
    with pytest.raises(ValueError, match="sweep field"):
        variant("exp_flat", "colour", 1)
    with pytest.raises(ValueError, match="only with a scenario name"):
        run_experiment(EXPERIMENTS["exp_flat"], eta=0.0)
    with pytest.raises(ValueError, match="unknown sweep field 'colour'"):
        sensitivity(fields=("colour",))
    with pytest.raises(ValueError, match="unknown experiment"):
        sensitivity(names=("exp_wavy",))
    with pytest.raises(TypeError, match="surface"):
        experiment("exp_flat", surface="steel")
    with pytest.raises(TypeError, match="sensor"):
        experiment("exp_flat", sensor=None)
    with pytest.raises(ValueError, match="contact_threshold"):
        experiment("exp_flat", contact_threshold=0.0)


def test_noisier_sensor_variant_keeps_the_contact_threshold_at_ten_sigma():
    assert variant("exp_flat", "noise_std", 0.5).contact_threshold == 5.0
    assert variant("exp_flat", "noise_std", 0.0).contact_threshold == 1.0


def test_figures_15_and_17_plot_the_simulated_sensor_reading(runs):
    from fti_analysis.paper.figures import fig15, fig17

    for fig_fn, name in ((fig15, "exp_flat"), (fig17, "exp_curved")):
        fig = fig_fn(runs)
        ax = fig.axes[0]
        assert "simulation" in ax.get_title()
        (line,) = [ln for ln in ax.get_lines() if "measured" in ln.get_label()]
        assert np.array_equal(line.get_ydata(), -runs[name].f_press_meas)  # the paper's sign: f_z
        assert ax.get_xlim() == (0.0, runs[name].t[-1])
        plt.close(fig)


def test_setup_figures_draw_the_tip_above_the_surface():
    from fti_analysis.paper.figures import fig14, fig16

    for fig_fn, name in ((fig14, "exp_flat"), (fig16, "exp_curved")):
        exp = EXPERIMENTS[name]
        fig = fig_fn()
        start = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "start pose"][0]
        # the link polyline ends at the wrist centre, TOOL_LENGTH above the tip
        z_tip = float(exp.surface.height(exp.x0, exp.y0)) + exp.gap
        assert start.get_xdata()[-1] == pytest.approx(exp.x0, abs=1e-9)
        assert start.get_ydata()[-1] == pytest.approx(z_tip + 0.20, abs=1e-9)
        plt.close(fig)


SWEEP_ROWS = read_sensitivity(ROOT / "figures" / "sensitivity.csv")
SPREAD = read_spread(ROOT / "figures" / "spread.json")


def _row(name, field, value=None):
    (r,) = [
        r
        for r in SWEEP_ROWS
        if r["experiment"] == name
        and r["field"] == field
        and (value is None or r["value"] == value)
    ]
    return r


def test_committed_sensitivity_sweep_matches_the_nominal_runs(runs):
    assert len(SWEEP_ROWS) == 2 * (1 + sum(len(v) for _, v in SWEEP.values()))
    for name in EXPERIMENTS:
        nominal = _row(name, "nominal")
        for key in ("overshoot_pct", "settling_time", "band_motion_pct", "rms_motion"):
            fresh = runs[name].metrics[key]
            assert within(SPREAD, f"run/{name}/{key}", fresh, nominal[key]), (name, key)
    md = (ROOT / "figures" / "sensitivity.md").read_text(encoding="utf-8")
    assert md == sensitivity_markdown(SWEEP_ROWS) + "\n"


#: The sweep rows that notebook 06 and the claims rest on, re-run here.
ASSERTED = [
    ("exp_flat", "t_approach", 0.75),
    ("exp_flat", "t_approach", 3.0),
    ("exp_flat", "t_approach", 6.0),
    ("exp_flat", "ke", 0.3),
    ("exp_flat", "ke", 3.0),
    ("exp_curved", "friction", 0.0),
]


@pytest.fixture(scope="module")
def asserted_rows():
    # the compiled loop where it runs (the Python loop's floats: tests/test_sim_compiled.py)
    return {(n, f, v): run_experiment(variant(n, f, v), backend="auto") for n, f, v in ASSERTED}


@pytest.mark.parametrize("name,field,value", ASSERTED)
def test_committed_sweep_row_agrees_with_a_fresh_run(asserted_rows, name, field, value):
    res, row = asserted_rows[(name, field, value)], _row(name, field, value)
    assert not res.diverged and not row["diverged"]
    compared = 0
    for key in ("overshoot_pct", "settling_time", "band_motion_pct", "rms_motion"):
        spread_key = f"sweep/{name}/{field}={value:g}/{key}"
        if not reproducible(SPREAD, spread_key, row[key]):
            continue  # chaotic at this row (1e-12 moves it by over half): not a number
        assert within(SPREAD, spread_key, res.metrics[key], row[key]), (spread_key, row[key])
        compared += 1
    # the overshoot, on which the notebook's ranking rests, is always reproducible
    ov_key = f"sweep/{name}/{field}={value:g}/overshoot_pct"
    assert reproducible(SPREAD, ov_key, row["overshoot_pct"]) and compared >= 2
    if reproducible(SPREAD, f"sweep/{name}/{field}={value:g}/settling_time", row["settling_time"]):
        assert bool(res.metrics["settled"]) == bool(row["settled"])


def test_slower_approach_and_softer_contact_give_less_overshoot(runs, asserted_rows):
    # the ranking the notebook and the claims' reason state, on fresh runs: overshoot
    # falls with the approach time (0.75, 1.5 = nominal, 3, 6 s) and rises with k_e
    by_time = [asserted_rows[("exp_flat", "t_approach", 0.75)], runs["exp_flat"]] + [
        asserted_rows[("exp_flat", "t_approach", t)] for t in (3.0, 6.0)
    ]
    ov = [r.metrics["overshoot_pct"] for r in by_time]
    assert ov == sorted(ov, reverse=True) and ov[0] - ov[-1] > 100.0
    soft, stiff = (asserted_rows[("exp_flat", "ke", k)].metrics["overshoot_pct"] for k in (0.3, 3))
    assert soft < runs["exp_flat"].metrics["overshoot_pct"] < stiff


def test_sheet_without_joint_friction_settles(runs, asserted_rows):
    res = asserted_rows[("exp_curved", "friction", 0.0)]
    assert res.metrics["settled"] is True and runs["exp_curved"].metrics["settled"] is False
    assert res.metrics["settling_time"] < 1.5
    assert runs["exp_curved"].metrics["settling_time"] is None


def test_sensitivity_csv_round_trip(tmp_path):
    rows = [
        {"experiment": "exp_flat", "field": "nominal", "value": None, "overshoot_pct": 12.5,
         "settling_time": 1.25, "settled": True, "settling_reason": None,
         "band_motion_pct": 7.0, "rms_motion": 0.3, "diverged": False},
        {"experiment": "exp_flat", "field": "ke", "value": 0.3, "overshoot_pct": 1234567.0,
         "settling_time": None, "settled": False,
         "settling_reason": "the run stopped before the traverse", "band_motion_pct": 70.0,
         "rms_motion": 1.0, "diverged": True},
    ]  # fmt: skip
    write_sensitivity(rows, tmp_path / "s.csv")
    back = read_sensitivity(tmp_path / "s.csv")
    assert back[0] == rows[0]
    assert back[1]["overshoot_pct"] == 1.23457e6 and back[1]["diverged"] is True
    assert back[1]["settled"] is False and back[1]["settling_time"] is None
    table = sensitivity_markdown(back)
    assert "| exp_flat | surface stiffness k_e (x nominal) | 0.3 |" in table
    assert "diverged" in table and "1.25" in table
