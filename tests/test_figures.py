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
        assert np.array_equal(curve.x, res.t) and np.array_equal(curve.y, res.f_press)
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
    assert np.array_equal(x, res.x[:, 0]) and np.array_equal(xe, res.xe)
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
    assert np.array_equal(fz.y, -res.f_press_meas)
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


# --- Readability, measured in display coordinates after drawing -----------------------------


def _densify(xy: np.ndarray, step: float = 1.0) -> np.ndarray:
    """Points every ``step`` pixels along the polyline ``xy`` (display coordinates)."""
    xy = np.asarray(xy, float)
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if len(xy) < 2:
        return xy
    out = [xy[:1]]
    for p, q in zip(xy[:-1], xy[1:], strict=True):
        n = max(int(np.ceil(np.hypot(*(q - p)) / step)), 1)
        out.append(p + np.linspace(0.0, 1.0, n + 1)[1:, None] * (q - p))
    return np.concatenate(out)


def _path_points(path, transform) -> np.ndarray:
    """Every pixel along a matplotlib Path in display coordinates, subpath by subpath
    (a jump between subpaths is not drawn)."""
    from matplotlib.path import Path

    xy = transform.transform(path.vertices)
    codes = np.full(len(xy), Path.LINETO) if path.codes is None else path.codes
    parts, cur = [], []
    for v, c in zip(xy, codes, strict=True):
        if c == Path.MOVETO and cur:
            parts.append(cur)
            cur = []
        if c == Path.CLOSEPOLY:  # its vertex is ignored: back to the subpath's start
            cur.append(cur[0])
        elif c != Path.STOP:
            cur.append(v)
    parts.append(cur)
    return np.concatenate([_densify(np.array(q)) for q in parts if q])


def _line_points(line, along: bool) -> np.ndarray:
    """A Line2D's data points in display coordinates; ``along``: also every pixel of its
    segments (a drawn line, not only its markers)."""
    xy = np.column_stack([line.get_xdata(), line.get_ydata()]).astype(float)
    pts = line.get_transform().transform(xy)
    drawn_as_line = line.get_linestyle() not in ("None", "none", "", " ")
    return _densify(pts) if along and drawn_as_line else pts


def _inside(bbox, pts: np.ndarray, margin: float = 0.0) -> int:
    """How many of the display points ``pts`` lie in ``bbox`` (grown by ``margin`` px)."""
    if len(pts) == 0:
        return 0
    x, y = pts[:, 0], pts[:, 1]
    return int(
        np.sum(
            (x >= bbox.x0 - margin)
            & (x <= bbox.x1 + margin)
            & (y >= bbox.y0 - margin)
            & (y <= bbox.y1 + margin)
        )
    )


def _covered(bbox, axes, along: bool = True) -> int:
    """Data points (and, ``along``, pixels of drawn lines) of ``axes`` inside ``bbox``."""
    return sum(_inside(bbox, _line_points(ln, along)) for ax in axes for ln in ax.get_lines())


def test_the_overlap_check_flags_a_legend_placed_on_the_data():
    fig, ax = plt.subplots()
    ax.plot([0.0, 2.0], [0.5, 0.5], "o-", label="data")  # a line through the middle
    fig.canvas.draw()
    legend = ax.legend(loc="center")  # on the data's line, over nothing else
    fig.canvas.draw()
    assert _covered(legend.get_window_extent(), [ax]) > 0
    assert _covered(legend.get_window_extent(), [ax], along=False) == 0  # no marker under it
    legend = ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.canvas.draw()
    assert _covered(legend.get_window_extent(), [ax]) == 0
    plt.close(fig)


@pytest.mark.parametrize("fig", ["fig14", "fig16"])
def test_setup_figure_legend_is_off_the_arm_and_the_surface(fig):
    drawn = figures.FIGURES[fig]()
    drawn.canvas.draw()
    ax = drawn.axes[0]
    legend = ax.get_legend()
    # every pixel of every line (links, tool, surface) is outside the legend box
    assert _covered(legend.get_window_extent(), [ax]) == 0
    # and the check would see the legend where it was, over the upper arm
    ax.legend(fontsize=8, loc="upper right")
    drawn.canvas.draw()
    assert _covered(ax.get_legend().get_window_extent(), [ax]) > 0
    plt.close(drawn)


def _inset_problems(sub, t_contact: float, t_settle: float, t_peak: float, peak: float):
    """What the inset ``sub`` misses of the contact transient (empty: nothing)."""
    (x0, x1), (y0, y1) = sub.get_xlim(), sub.get_ylim()
    out = []
    if not (x0 <= t_contact and x1 >= t_settle):
        out.append(f"x-range {x0:.3f}-{x1:.3f} s misses contact-to-settle {t_contact}-{t_settle}")
    if not x0 <= t_peak <= x1:
        out.append(f"the peak at {t_peak} s is outside {x0:.3f}-{x1:.3f} s")
    if not y0 <= peak <= y1:
        out.append(f"the peak {peak:.2f} N is outside {y0:.2f}-{y1:.2f} N")
    return out


@pytest.mark.parametrize("name,fig", [("exp_flat", "fig15"), ("exp_curved", "fig17")])
def test_experiment_figure_zooms_on_the_contact_transient_and_its_peak(experiment_runs, name, fig):
    res, exp = experiment_runs[name], EXPERIMENTS[name]
    drawn = figures.FIGURES[fig]({name: res})
    drawn.canvas.draw()
    ax = drawn.axes[0]
    (sub,) = ax.child_axes
    tc, ts = res.metrics["t_contact"], res.metrics["settling_time"]
    # a run that never settles before the traverse (None, or NaN) is shown up to it
    t_settle = tc + ts if ts is not None and np.isfinite(ts) else exp.t_move
    # the peak of the Sec. VIII overshoot metric: f_z = -f_d (1 + overshoot) within 1 s
    peak = -20.0 * (1.0 + res.metrics["overshoot_pct"] / 100.0)
    w = (res.t >= tc) & (res.t <= tc + 1.0)
    t_peak = float(res.t[w][np.argmin(-res.f_press_meas[w])])
    assert float(np.min(-res.f_press_meas[w])) == pytest.approx(peak)
    assert _inset_problems(sub, tc, t_settle, t_peak, peak) == []
    # the inset draws the run's own samples, and is narrow enough to be a zoom
    (main, fd) = [ln for ln in sub.get_lines()]
    assert np.array_equal(main.get_ydata(), -res.f_press_meas)
    assert np.array_equal(fd.get_ydata(), -res.fd)
    assert sub.get_xlim()[1] - sub.get_xlim()[0] < 0.3 * exp.duration
    # neither the legend nor the inset covers a sample of the main axes' curves
    assert _covered(ax.get_legend().get_window_extent(), [ax]) == 0
    assert _covered(sub.get_window_extent(), [ax]) == 0
    # the check sees a window that stops before settling or misses the peak
    sub.set_xlim(tc, tc + 0.5 * (t_peak - tc))
    assert len(_inset_problems(sub, tc, t_settle, t_peak, peak)) == 2
    sub.set_xlim(tc - 0.1, t_settle + 0.1)
    sub.set_ylim(peak + 5.0, 5.0)
    assert len(_inset_problems(sub, tc, t_settle, t_peak, peak)) == 1
    plt.close(drawn)


def test_contact_window_without_settling_reaches_the_traverse():
    t = np.linspace(0.0, 5.0, 501)
    fz = np.where(t < 1.0, 0.0, -20.0 - 12.0 * np.sin(8.0 * (t - 1.0)) * (t >= 1.0))
    for ts in (None, float("nan")):
        t0, t1, y0, y1 = figures.contact_window(t, fz, {"t_contact": 1.0, "settling_time": ts}, 4.0)
        assert t0 < 1.0 and t1 >= 4.0 and y0 <= -32.0 and y1 >= 0.0
    assert figures.contact_window(t, fz, {"t_contact": float("nan")}, 4.0) is None


def _arrow_labels(ax, tol: float = 20.0):
    """Fig. 1: each signal label's nearest arrow, and the arrows with no label within
    ``tol`` pixels of their path or sharing one (display coordinates)."""
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    renderer = ax.figure.canvas.get_renderer()
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    boxes = [p.get_window_extent(renderer) for p in ax.patches if isinstance(p, FancyBboxPatch)]
    paths = [_path_points(a.get_path(), a.get_transform()) for a in arrows]

    def in_a_box(t):
        c = t.get_window_extent(renderer)
        x, y = 0.5 * (c.x0 + c.x1), 0.5 * (c.y0 + c.y1)
        return any(b.x0 <= x <= b.x1 and b.y0 <= y <= b.y1 for b in boxes)

    labels = [t for t in ax.texts if not in_a_box(t)]
    nearest = {}
    for t in labels:
        bb = t.get_window_extent(renderer)
        d = [
            float(
                np.min(
                    np.hypot(
                        np.maximum(0.0, np.maximum(bb.x0 - p[:, 0], p[:, 0] - bb.x1)),
                        np.maximum(0.0, np.maximum(bb.y0 - p[:, 1], p[:, 1] - bb.y1)),
                    )
                )
            )
            for p in paths
        ]
        i = int(np.argmin(d))
        if d[i] <= tol:
            nearest.setdefault(i, []).append(t.get_text())
    unlabelled = [i for i in range(len(arrows)) if len(nearest.get(i, [])) != 1]
    return arrows, labels, unlabelled


def test_fig1_labels_every_arrow_of_the_block_diagram():
    fig = figures.fig1()
    fig.canvas.draw()
    ax = fig.axes[0]
    arrows, labels, unlabelled = _arrow_labels(ax)
    assert len(arrows) == 9  # two inputs, seven signals between the six blocks
    assert len(labels) == len(arrows)  # one label per arrow, none left over
    assert unlabelled == []
    assert {t.get_text() for t in labels} >= {"$\\Omega$", "V", "$\\tau$", "$f_d$"}
    # the check sees an arrow that lost its label
    next(t for t in ax.texts if t.get_text() == "$\\Omega$").remove()
    fig.canvas.draw()
    assert len(_arrow_labels(ax)[2]) == 1
    plt.close(fig)


@pytest.fixture(scope="module")
def charts():
    from fti_analysis.stability import stability_chart

    beta, kappa = np.geomspace(0.02, 4.0, 200), np.geomspace(1e-3, 4.0, 200)
    return {mdl: stability_chart(beta, kappa, mdl) for mdl in ("sampled", "digital")}


def _label_distances(ax, ch) -> list[tuple[float, float, float]]:
    """Each contour label on ``ax``: (level, pixels from the label's position to its
    level's contour line recomputed from the chart by contourpy, pixels from the label's
    position to the nearest pixel of that level's line as drawn, after the cut that
    ``inline`` makes for the label, less half the label's diagonal)."""
    import contourpy
    from matplotlib.contour import ContourSet

    ratio = ch.eta_star / ch.taylor[None, :]
    gen = contourpy.contour_generator(ch.beta, ch.kappa, ratio)
    (cs,) = [c for c in ax.collections if isinstance(c, ContourSet)]
    renderer = ax.figure.canvas.get_renderer()
    out = []
    for t in ax.texts:
        try:
            level = float(t.get_text().split("×")[0])
        except ValueError:
            continue
        pos = t.get_transform().transform(t.get_position())
        lines = [_densify(ax.transData.transform(seg)) for seg in gen.lines(level) if len(seg) > 1]
        on_line = min(float(np.min(np.hypot(*(ln - pos).T))) for ln in lines)
        k = int(np.argmin(np.abs(np.asarray(cs.levels) - level)))
        drawn = _path_points(cs.get_paths()[k], cs.get_transform())
        bb = t.get_window_extent(renderer)
        gap = float(np.min(np.hypot(*(drawn - pos).T))) - 0.5 * float(np.hypot(bb.width, bb.height))
        out.append((level, on_line, gap))
    return out


def test_stability_chart_contour_labels_lie_on_their_lines(charts):
    fig = figures.stability_chart_figure(charts)
    fig.canvas.draw()
    for ax, ch in zip(fig.axes[:2], charts.values(), strict=True):
        dist = _label_distances(ax, ch)
        ratio = ch.eta_star / ch.taylor[None, :]
        present = [v for v in (0.9, 1.1, 2.0) if ratio.min() < v < ratio.max()]
        assert sorted(v for v, _, _ in dist) == present  # one label per drawn level
        assert max(d for _, d, _ in dist) <= 3.0  # pixels from the level's line
        # the drawn line resumes right after the label: within 10 pixels of its half
        # diagonal (clabel leaves 5 pixels each side; the layout rescales the axes after)
        assert max(g for _, _, g in dist) <= 10.0
    plt.close(fig)
    # the check sees labels placed before the axes turned logarithmic: the cut made for
    # them, measured on linear axes, removes decades of the line around them
    ch = charts["sampled"]
    fig, ax = plt.subplots()
    cs = ax.contour(ch.beta, ch.kappa, ch.eta_star / ch.taylor[None, :], levels=[1.1, 2.0])
    ax.clabel(cs, fmt={1.1: "1.1×Taylor", 2.0: "2×Taylor"})
    ax.set(xscale="log", yscale="log")
    fig.canvas.draw()
    assert max(g for _, _, g in _label_distances(ax, ch)) > 20.0
    plt.close(fig)


def test_stability_chart_legend_names_the_markers_off_the_data(charts):
    from fti_analysis.paper.parameters import DESIGN_POINTS, EXPERIMENT_POINTS

    fig = figures.stability_chart_figure(charts)
    fig.canvas.draw()
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == [
        "Sec. VII simulations",
        "Sec. VIII experiments (assumed $k_e$)",
    ]
    assert [h.get_marker() for h in legend.legend_handles] == ["o", "^"]
    box = legend.get_window_extent()
    panels = fig.axes[:2]
    assert all(not box.overlaps(ax.get_window_extent()) for ax in panels)
    assert _covered(box, panels) == 0
    # the markers are the design points' (beta, kappa) at each of their stiffnesses
    for ax in panels:
        sims, exps = ax.get_lines()
        want = [
            (p.b * p.lam / p.m, k * p.lam**2 / p.m) for p in DESIGN_POINTS.values() for k in p.ke
        ]
        assert np.allclose(np.column_stack([sims.get_xdata(), sims.get_ydata()]), want)
        n_exp = sum(len(p.ke) for p in EXPERIMENT_POINTS.values())
        assert len(exps.get_xdata()) == n_exp and exps.get_marker() == "^"
    plt.close(fig)


def _distinct_styles(a, b) -> bool:
    """Two series read apart: colours 0.3 apart in RGB and different markers."""
    from matplotlib.colors import to_rgb

    gap = float(np.linalg.norm(np.subtract(to_rgb(a.get_color()), to_rgb(b.get_color()))))
    return gap > 0.3 and a.get_marker() != b.get_marker()


def test_loop_poles_figure_tells_the_rates_apart_and_hides_no_pole():
    from fti_analysis import closed_loop as cl
    from fti_analysis.stability import closed_loop_poles

    lin = cl.linearize(cl.operating_point("fig8"))
    z1 = closed_loop_poles(0.3, 1.0, 440.0, 40_000.0, 0.005)
    fig = figures.loop_poles_figure(lin, (0.3, 0.78, 0.9), reference=("1-D sampled", z1))
    fig.canvas.draw()
    ax = fig.axes[0]
    series = {ln.get_label(): ln for ln in ax.get_lines()}
    for eta in (0.3, 0.78, 0.9):  # each series is the loop's poles at its rate
        ln = series[f"$\\eta$ = {eta:g}"]
        assert np.allclose(ln.get_xdata() + 1j * ln.get_ydata(), lin.poles(eta))
    a, b = series["$\\eta$ = 0.78"], series["$\\eta$ = 0.9"]
    assert _distinct_styles(a, b)
    # no pole marker and no pixel of the unit circle is under the legend
    assert _covered(ax.get_legend().get_window_extent(), [ax]) == 0
    # the check sees the old styles (orange and red crosses) as alike
    old_a, old_b = (
        plt.Line2D([], [], color="C1", marker="x"),
        plt.Line2D([], [], color="C3", marker="x"),
    )
    assert not _distinct_styles(old_a, old_b)
    # and a legend in the middle of the plot, as it was, over the poles near z = 0
    ax.legend(fontsize=7)
    fig.canvas.draw()
    assert _covered(ax.get_legend().get_window_extent(), [ax], along=False) > 0
    plt.close(fig)
