"""Figs. 2-17 checked by the numbers they draw (:func:`fti_analysis.paper.figures.figure_data`),
against the runs and the metrics the simulators compute, not by the PNG files."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from fti_analysis.paper import figures
from fti_analysis.paper.experiments import EXPERIMENTS
from fti_analysis.paper.figures import FIGURE_RUNS, figure_data

#: Figure -> (runs, labels of their curves) of the force plots of Sec. VII.
FORCE = {
    "fig2": (
        ("fig2_tdc", "compensated (robust position control)"),
        ("fig2_ct", "uncompensated (computed torque, nominal model)"),
    ),
    "fig3": tuple((f"fig3_eta{e}", f"$\\eta$ = {e}") for e in ("0.75", "0.2", "0.05")),
    "fig6": tuple((f"fig6_dxe{d}", f"$\\delta x_e$ = {d} m") for d in ("0.03", "0.06", "0.1")),
    "fig7": (("fig7", "actual force"),),
    "fig8": (("fig8", "actual force, $\\eta$ = 0.3"),),
    "fig10": (("fig10_b200", "b = 200"), ("fig10_b400", "b = 400")),
    "fig11": tuple((f"fig11_eta{e}", f"$\\eta$ = {e}") for e in ("0.67", "0.8")),
    "fig12": tuple((f"fig12_eta{e}", f"$\\eta$ = {e}") for e in ("0.05", "0.2", "0.5")),
    "fig13": (("fig13", "actual force"),),
}
POSITION = {"fig4": "fig3_eta0.05", "fig5": "fig8", "fig9": "fig12_eta0.2"}


@pytest.fixture(scope="module")
def results(section7_runs, experiment_runs):
    return {**section7_runs, **experiment_runs}


def test_every_figure_but_the_diagram_has_data_and_fig1_says_why():
    assert set(FORCE) | set(POSITION) | {"fig14", "fig15", "fig16", "fig17"} == (
        set(FIGURE_RUNS) - {"fig1"}
    )
    with pytest.raises(ValueError, match="diagram"):
        figure_data("fig1")
    with pytest.raises(ValueError, match="unknown figure 'fig99'"):
        figure_data("fig99")


@pytest.mark.parametrize("name", list(FORCE))
def test_force_figure_draws_each_run_and_its_impact_peak(results, name):
    data = figure_data(name, results)
    runs = FORCE[name]
    assert data.labels == [label for _, label in runs] + ["desired force"]
    first = results[runs[0][0]]
    assert data.xlim == (0.0, first.t[-1])
    assert np.array_equal(data.get("desired force").y, first.fd)
    for key, label in runs:
        res, curve = results[key], data.get(label)
        assert np.array_equal(curve.x, res.t) and np.array_equal(curve.y, res.fe)
        # the peak drawn within 0.5 s of contact is the simulator's overshoot metric
        tc = res.metrics["t_contact"]
        w = (curve.x >= tc) & (curve.x < tc + 0.5)
        peak = float(np.max(curve.y[w] - res.fd[w]))
        assert peak == pytest.approx(res.metrics["overshoot"], abs=1e-12)


def test_fig7_draws_the_b_times_wall_speed_deviation_on_both_flanks(results):
    data, res = figure_data("fig7", results), results["fig7"]
    curve = data.get("actual force")
    for (t0, t1), sign in (((3.5, 4.5), 1.0), ((4.5, 5.5), -1.0)):
        w = (curve.x >= t0) & (curve.x < t1)
        mean_err = float(np.mean(data.get("desired force").y[w] - curve.y[w]))
        assert sign * mean_err == pytest.approx(440 * 0.02, rel=0.1)  # b x_e' = 8.8 N
    assert mean_err == pytest.approx(res.metrics["mean_err_flank2"], abs=1e-12)


def test_fig13_draws_the_desired_force_step_to_40_n(results):
    data = figure_data("fig13", results)
    fd = data.get("desired force")
    assert fd.y[0] == 20.0 and fd.y[-1] == 40.0 and data.ylim == (0.0, 60.0)
    t_step = fd.x[np.argmax(fd.y > 30.0)]
    assert t_step == pytest.approx(results["fig13"].params["t_burr_detected"], abs=0.006)


@pytest.mark.parametrize("name", list(POSITION))
def test_position_figure_draws_robot_wall_and_estimate(results, name):
    data, res = figure_data(name, results), results[POSITION[name]]
    assert data.labels == [
        "robot position x",
        "environment position $x_e$",
        "estimated position $x_e'$",
    ]
    x, xe = data.series[0].y, data.series[1].y
    assert np.array_equal(x, res.X[:, 0]) and np.array_equal(xe, res.xe)
    assert np.array_equal(data.series[2].y, res.xe_est)
    # the gap drawn from 0.5 s after contact is the position-tracking claim's <= 1 mm
    w = data.series[0].x >= res.metrics["t_contact"] + 0.5
    assert 0.0 < np.max(np.abs(x[w] - xe[w])) <= 1e-3
    assert data.ylim[0] < min(x.min(), xe.min()) and data.ylim[1] > max(x.max(), xe.max())


@pytest.mark.parametrize("name,fig", [("exp_flat", "fig15"), ("exp_curved", "fig17")])
def test_experiment_figure_draws_the_sensor_force_band_and_traverse(results, name, fig):
    data, res, exp = figure_data(fig, results), results[name], EXPERIMENTS[name]
    assert data.labels == ["+-20 %", "measured force f_z (simulated)", "desired force"]
    assert data.spans == (("traverse, 25 cm along x", exp.t_move, exp.t_end),)
    band = data.get("+-20 %")
    assert band.x.tolist() == [exp.t_move, exp.t_end]
    assert band.y.tolist() == [[-24.0, -24.0], [-16.0, -16.0]]  # f_d = -20 N +- 20 %
    fz = data.get("measured force f_z (simulated)")
    assert np.array_equal(fz.y, -res.f)
    # the drawn impact peak is the overshoot metric of Sec. VIII
    tc = res.metrics["t_contact"]
    w = (fz.x >= tc) & (fz.x <= tc + 1.0)
    assert -np.min(fz.y[w]) == pytest.approx(20.0 * (1 + res.metrics["overshoot_pct"] / 100))
    # and the largest deviation drawn during the traverse is the band metric
    m = (fz.x >= exp.t_move) & (fz.x <= exp.t_end)
    dev = 100.0 * np.max(np.abs(fz.y[m] + 20.0)) / 20.0
    assert dev == pytest.approx(res.metrics["band_motion_pct"])
    assert data.ylim[0] <= np.min(fz.y) and data.xlim == (0.0, exp.duration)


@pytest.mark.parametrize("name,fig", [("exp_flat", "fig14"), ("exp_curved", "fig16")])
def test_setup_figure_draws_the_arm_above_the_surface(name, fig):
    data, exp = figure_data(fig), EXPERIMENTS[name]
    assert data.labels[:4] == [
        "start pose",
        "tool, start pose",
        "end of the traverse",
        "tool, end of the traverse",
    ]
    surface = data.series[4]
    assert np.allclose(surface.y, exp.surface.profile(surface.x), atol=0.0)
    z0 = float(exp.surface.height(exp.x0, exp.y0))
    tip0, tip1 = data.get("tool, start pose"), data.get("tool, end of the traverse")
    assert (tip0.x[-1], tip0.y[-1]) == pytest.approx((exp.x0, z0 + exp.gap), abs=1e-9)
    z1 = float(exp.surface.height(exp.x0 + 0.25, exp.y0))
    assert (tip1.x[-1], tip1.y[-1]) == pytest.approx((exp.x0 + 0.25, z1), abs=1e-9)
    # the links end at the wrist centre, 0.20 m above the tip
    assert data.get("start pose").y[-1] == pytest.approx(z0 + exp.gap + 0.20, abs=1e-9)


@pytest.mark.parametrize("name", sorted(set(FIGURE_RUNS) - {"fig1"}))
def test_drawn_figure_shows_the_data_series(results, name):
    data = figure_data(name, results)
    fig = figures.FIGURES[name](results)
    ax = fig.axes[0]
    assert ax.get_title() == data.title
    lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    curves = [c for c in data.series if c.style != "band" and not c.label.startswith("tool")]
    # every curve of the data is drawn, with its data, in order (the set-up figures draw
    # the tool segments unlabelled, in the tool's colour)
    assert [ln.get_label() for ln in lines] == [c.label for c in curves]
    for ln, c in zip(lines, curves, strict=True):
        assert np.array_equal(ln.get_xdata(), c.x) and np.array_equal(ln.get_ydata(), c.y)
    assert ax.get_xlim() == data.xlim and ax.get_ylim() == data.ylim
    plt.close(fig)
