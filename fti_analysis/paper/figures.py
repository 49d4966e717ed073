"""The paper's figures (Figs. 1-17), one plotting function per figure.

Figs. 1-13 are the simulations of Section VII.  Figs. 14-17 are the experiments of
Section VIII, of which no data exist: Figs. 15 and 17 here are their simulated
counterparts (:mod:`fti_analysis.paper.experiments`), labelled as simulations, and
Figs. 14 and 16, photographs of the set-ups in the paper, are drawn from the model
(the arm in its start pose over each surface).

Each function takes the simulation results it needs (a mapping run name -> result,
from :func:`fti_analysis.paper.runs.results_for`; :data:`FIGURE_RUNS` says which) and
returns a matplotlib Figure with the paper's quantities, axes, units, time span and
legend entries.  Fig. 1, the control structure, is drawn from code.  Figures never
start simulations: a missing run is a ValueError naming it.  :func:`save_figures`
writes ``figN.png`` files.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle

from .scenarios import ScenarioResult

__all__ = [
    "Series",
    "FigureData",
    "figure_data",
    "FIGURES",
    "FIGURE_RUNS",
    "figure_names",
    "runs_needed",
    "make_figure",
    "save_figures",
    "gallery_markdown",
    "CAPTIONS",
    "DPI",
]

#: Resolution of the saved PNG files (dots per inch).
DPI = 100

Results = Mapping[str, ScenarioResult]


@dataclass(frozen=True)
class Series:
    """One curve of a figure: its legend label, its data and its line style."""

    label: str
    x: np.ndarray
    y: np.ndarray
    style: str = "-"


@dataclass(frozen=True)
class FigureData:
    """The numbers a figure draws (:func:`figure_data`), kept apart from the drawing.

    Attributes
    ----------
    name, title, xlabel, ylabel : str
    series : tuple of Series
        The curves, in drawing order.
    xlim, ylim : tuple of float
        The axis limits.
    spans : tuple of (str, float, float)
        Shaded time windows ``(label, t0, t1)`` (the traverse of Figs. 15/17).
    """

    name: str
    title: str
    xlabel: str
    ylabel: str
    series: tuple[Series, ...]
    xlim: tuple[float, float]
    ylim: tuple[float, float]
    spans: tuple[tuple[str, float, float], ...] = ()

    @property
    def labels(self) -> list[str]:
        """The curves' legend labels."""
        return [c.label for c in self.series]

    def get(self, label: str) -> Series:
        """The curve labelled ``label``.

        Raises
        ------
        KeyError
            If no curve has that label.
        """
        for c in self.series:
            if c.label == label:
                return c
        raise KeyError(f"{self.name} has no curve {label!r}; it has {self.labels}")


#: Scenario runs each figure needs (Fig. 1 needs none).
FIGURE_RUNS: dict[str, tuple[str, ...]] = {
    "fig1": (),
    "fig2": ("fig2_tdc", "fig2_ct"),
    "fig3": ("fig3_eta0.75", "fig3_eta0.2", "fig3_eta0.05"),
    "fig4": ("fig3_eta0.05",),
    "fig5": ("fig8",),
    "fig6": ("fig6_dxe0.03", "fig6_dxe0.06", "fig6_dxe0.1"),
    "fig7": ("fig7",),
    "fig8": ("fig8",),
    "fig9": ("fig12_eta0.2",),
    "fig10": ("fig10_b200", "fig10_b400"),
    "fig11": ("fig11_eta0.67", "fig11_eta0.8"),
    "fig12": ("fig12_eta0.05", "fig12_eta0.2", "fig12_eta0.5"),
    "fig13": ("fig13",),
    "fig14": (),
    "fig15": ("exp_flat",),
    "fig16": (),
    "fig17": ("exp_curved",),
}


#: What the paper says of each figure (Secs. VII and VIII), shown next to it in the gallery.
CAPTIONS: dict[str, str] = {
    "fig1": "Force control structure: impedance law (41) with the adaptive law (17) "
    "outside the robust (time-delay) position controller (42).",
    "fig2": "Flat wall, ke steps (49): 'force overshoots ... due to sudden changes of "
    "environment stiffness'; the robust position controller's force tracking 'is "
    "excellent compared with uncompensated force'.",
    "fig3": "Sinusoidal wall, ke (50): eta = 0.75 (the Taylor bound) 'quite oscillatory', "
    "eta = 0.2 'excellent', eta = 0.05 minimizes the impact overshoot with a slightly "
    "larger error.",
    "fig4": "Position tracking on x for eta = 0.05: the tool follows the unknown wall.",
    "fig5": "Position tracking over the 2-cm triangular crack with the adaptive law.",
    "fig6": "Larger dxe: shorter time to contact but larger force overshoot at contact.",
    "fig7": "Crack without adaptation: force deviation on the flanks of about "
    "b xe' = 440 x 0.02 = 8.8 N.",
    "fig8": "Crack with the adaptive law, eta = 0.3: 'excellent' force tracking.",
    "fig9": "Position tracking on the burr; the estimated wall x_e' lies inside the workpiece.",
    "fig10": "Burr without adaptation: b = 200 (under-damped) chatters; b = 400 does not "
    "but errs on the burr.",
    "fig11": "eta = 0.67 (the Taylor bound) and 0.8: both oscillatory, 0.67 less.",
    "fig12": "eta inside the bound (0.05, 0.2, 0.5 here): larger eta converges faster but "
    "oscillates more; eta = 0.2 best.",
    "fig13": "Desired force raised from 20 N to 40 N when the burr is detected: "
    "'it works quite well'.",
    "fig14": "Experimental set-up, flat hard surface (the paper shows a photograph; drawn "
    "here from the model: the six-axis PUMA 560 in its start pose and at the end of the "
    "25-cm traverse).  The paper's caption says 'curved', its text 'flat'.",
    "fig15": "Experiment, flat surface, eta = 0.001 (SIMULATED counterpart): 'the initial "
    "overshoot is approximately 60% and the force settles to -20 N in approximately 2 s. "
    "During the motion the force is controlled to within +-20%.'",
    "fig16": "Experimental set-up, curved sheet of galvanized steel (drawn from the model). "
    "The paper's caption says 'flat', its text 'curved'.",
    "fig17": "Experiment, curved sheet, eta = 0.02 (SIMULATED counterpart): the same "
    "overshoot, settling and +-20% band are reported for both surfaces.",
}


def gallery_markdown(folder: str = "figures") -> str:
    """Markdown gallery: each figure's PNG next to what the paper says of it.

    Parameters
    ----------
    folder : str
        Folder of the PNG files, relative to the markdown file.

    Returns
    -------
    str
        A two-column markdown table, one row per figure (Figs. 1-17), with the
        captions of :data:`CAPTIONS`.

    Examples
    --------
    >>> gallery_markdown().splitlines()[0]
    '| figure | the paper says |'
    """
    lines = ["| figure | the paper says |", "|---|---|"]
    for n in FIGURE_RUNS:
        lines.append(f"| ![{n}]({folder}/{n}.png) | **Fig. {n[3:]}.** {CAPTIONS[n]} |")
    return "\n".join(lines)


def figure_names() -> list[str]:
    """``["fig1", ..., "fig17"]``."""
    return list(FIGURE_RUNS)


def runs_needed(names: Iterable[str] | None = None) -> list[str]:
    """The runs (:mod:`fti_analysis.paper.runs`) the figures ``names`` draw, each once.

    Parameters
    ----------
    names : iterable of str, optional
        Figure names; default every figure.

    Returns
    -------
    list of str

    Raises
    ------
    ValueError
        For an unknown figure name.

    Examples
    --------
    >>> runs_needed(["fig5", "fig8", "fig7"])
    ['fig8', 'fig7']
    """
    names = figure_names() if names is None else list(names)
    out: list[str] = []
    for fig in names:
        _check_name(fig)
        out += [r for r in FIGURE_RUNS[fig] if r not in out]
    return out


def _require(name: str, results: Mapping | None) -> Mapping:
    """``results`` if it holds every run figure ``name`` draws (figures never run them)."""
    _check_name(name)
    results = {} if results is None else results
    missing = [r for r in FIGURE_RUNS[name] if r not in results]
    if missing:
        raise ValueError(
            f"{name} draws the runs {missing}, not in results: compute them with "
            f"fti_analysis.paper.runs.results_for({missing!r})"
        )
    return results


def _check_name(name: str) -> None:
    if name not in FIGURE_RUNS:
        raise ValueError(f"unknown figure {name!r}; known: {', '.join(FIGURE_RUNS)}")


_STYLES = ("-", "--", "-.", ":")


def _force_data(
    name: str, title: str, runs: list[tuple[ScenarioResult, str]], ylim=(0.0, 50.0)
) -> FigureData:
    """Contact force f_e of each run and the desired force of the first."""
    series = [Series(label, res.t, res.fe, _STYLES[i % 4]) for i, (res, label) in enumerate(runs)]
    res0 = runs[0][0]
    series.append(Series("desired force", res0.t, res0.fd, "k:"))
    return FigureData(
        name, title, "time (s)", "force (N)", tuple(series), (0.0, float(res0.t[-1])), ylim
    )


def _position_data(name: str, title: str, res: ScenarioResult) -> FigureData:
    """Robot position x, the true wall x_e and the controller's estimate x_e'."""
    series = (
        Series("robot position x", res.t, res.X[:, 0], "-"),
        Series("environment position $x_e$", res.t, res.xe, "--"),
        Series("estimated position $x_e'$", res.t, res.xe_est, ":"),
    )
    lo = float(min(np.min(c.y) for c in series))
    hi = float(max(np.max(c.y) for c in series))
    pad = 0.05 * (hi - lo) + 1e-6
    return FigureData(
        name, title, "time (s)", "position x (m)", series, (0.0, float(res.t[-1])),
        (lo - pad, hi + pad),
    )  # fmt: skip


def _draw_curves(data: FigureData, legend_loc: str = "upper right") -> Figure:
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for label, t0, t1 in data.spans:
        ax.axvspan(t0, t1, color="C2", alpha=0.08, label=label)
    for c in data.series:
        if c.style == "band":  # y holds the lower and the upper edge
            ax.fill_between(c.x, c.y[0], c.y[1], color="C1", alpha=0.15, label=c.label)
        else:
            ax.plot(c.x, c.y, c.style, lw=0.9, label=c.label)
    ax.set_xlabel(data.xlabel)
    ax.set_ylabel(data.ylabel)
    ax.set_title(data.title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.set_xlim(*data.xlim)
    ax.set_ylim(*data.ylim)
    ax.legend(fontsize=8, loc=legend_loc)
    fig.tight_layout()
    return fig


def fig1(results: Results | None = None) -> Figure:
    """Fig. 1: force control structure with the robust position control algorithm."""
    fig, ax = plt.subplots(figsize=(8.0, 3.4))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 4.2)
    ax.axis("off")
    boxes = {
        "adapt": (0.3, 2.7, "adaptive law (17)\n$\\Omega$"),
        "imp": (2.4, 2.7, "impedance law (41)\nV = $\\ddot X$ command"),
        "tdc": (
            4.7,
            2.7,
            "robust position control\n(42): $\\hat D J^{-1}(V-\\dot J\\dot q)$\n"
            "$+\\tau(t-\\lambda)-\\hat D\\ddot q(t-\\lambda)$",
        ),
        "robot": (7.3, 2.7, "robot (1)\n10 kg tool, friction"),
        "env": (7.3, 0.5, "environment\n$f_e = k_e(x - x_e)$"),
        "kin": (4.7, 0.5, "kinematics\nX = f(q), $\\dot X = J\\dot q$"),
    }
    w, h = 2.0, 1.0
    for x, y, text in boxes.values():
        ax.add_patch(
            FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc="#eef3fb", ec="k", lw=1)
        )
        ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=7.5)

    def arrow(p, q, text="", off=(0, 0.12)):
        ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-|>", mutation_scale=10, lw=1))
        if text:
            ax.text(
                (p[0] + q[0]) / 2 + off[0],
                (p[1] + q[1]) / 2 + off[1],
                text,
                ha="center",
                fontsize=7.5,
            )

    arrow((2.3, 3.2), (2.4, 3.2), "")
    arrow((4.4, 3.2), (4.7, 3.2), "V")
    arrow((6.7, 3.2), (7.3, 3.2), "$\\tau$")
    arrow((8.3, 2.7), (8.3, 1.5), "q, $\\dot q$", off=(0.35, 0))
    arrow((7.3, 1.0), (6.7, 1.0), "$f_e$")
    arrow((4.7, 1.0), (3.4, 1.0), "")
    ax.plot([3.4, 3.4], [1.0, 2.7], "k-", lw=1)
    arrow((3.4, 2.55), (3.4, 2.7), "X, $\\dot X$, $f_e$", off=(-0.75, -0.6))
    ax.plot([1.3, 1.3], [1.0, 2.7], "k-", lw=1)
    ax.plot([1.3, 3.4], [1.0, 1.0], "k-", lw=1)
    arrow((1.3, 2.55), (1.3, 2.7), "$f_d - f_e$", off=(-0.5, -0.6))
    ax.text(0.3, 4.05, "$f_d$, $x_e' = x_e + \\delta x_e$", fontsize=8)
    arrow((1.0, 4.0), (1.0, 3.75))
    arrow((3.4, 4.0), (3.4, 3.75))
    ax.set_title(
        "Fig. 1. Force control structure with robust position control algorithm", fontsize=10
    )
    fig.tight_layout()
    return fig


def _data_fig2(results: Results) -> FigureData:
    return _force_data(
        "fig2",
        "Fig. 2. Dynamic uncertainty effects on force tracking",
        [
            (results["fig2_tdc"], "compensated (robust position control)"),
            (results["fig2_ct"], "uncompensated (computed torque, nominal model)"),
        ],
    )


def _data_fig3(results: Results) -> FigureData:
    return _force_data(
        "fig3",
        "Fig. 3. Force tracking with different adaptive rates",
        [(results[f"fig3_eta{e}"], f"$\\eta$ = {e}") for e in ("0.75", "0.2", "0.05")],
    )


def _data_fig4(results: Results) -> FigureData:
    return _position_data(
        "fig4", "Fig. 4. Position tracking on x axis when $\\eta$ = 0.05", results["fig3_eta0.05"]
    )


def _data_fig5(results: Results) -> FigureData:
    return _position_data(
        "fig5",
        "Fig. 5. Position tracking for a flat wall with a triangle crack (adaptive law)",
        results["fig8"],
    )


def _data_fig6(results: Results) -> FigureData:
    return _force_data(
        "fig6",
        "Fig. 6. Force tracking with different position inaccuracies $\\delta x_e$",
        [(results[f"fig6_dxe{d}"], f"$\\delta x_e$ = {d} m") for d in ("0.03", "0.06", "0.1")],
    )


def _data_fig7(results: Results) -> FigureData:
    return _force_data(
        "fig7",
        "Fig. 7. Force tracking for a flat wall with a triangle crack ($\\dot x_e$ = 0)",
        [(results["fig7"], "actual force")],
    )


def _data_fig8(results: Results) -> FigureData:
    return _force_data(
        "fig8",
        "Fig. 8. Force tracking for a flat wall with a triangle crack (adaptive law)",
        [(results["fig8"], "actual force, $\\eta$ = 0.3")],
    )


def _data_fig9(results: Results) -> FigureData:
    return _position_data(
        "fig9", "Fig. 9. Position tracking on a burr ($\\eta$ = 0.2)", results["fig12_eta0.2"]
    )


def _data_fig10(results: Results) -> FigureData:
    return _force_data(
        "fig10",
        "Fig. 10. Force tracking without adaptive method",
        [(results["fig10_b200"], "b = 200"), (results["fig10_b400"], "b = 400")],
    )


def _data_fig11(results: Results) -> FigureData:
    return _force_data(
        "fig11",
        "Fig. 11. Force tracking on a burr with adaptive gains outside stability bounds",
        [(results[f"fig11_eta{e}"], f"$\\eta$ = {e}") for e in ("0.67", "0.8")],
    )


def _data_fig12(results: Results) -> FigureData:
    return _force_data(
        "fig12",
        "Fig. 12. Force tracking on a burr with adaptive gains inside stability bounds",
        [(results[f"fig12_eta{e}"], f"$\\eta$ = {e}") for e in ("0.05", "0.2", "0.5")],
    )


def _data_fig13(results: Results) -> FigureData:
    return _force_data(
        "fig13",
        "Fig. 13. Force tracking on a burr with increased force",
        [(results["fig13"], "actual force")],
        ylim=(0.0, 60.0),
    )


def fig2(results: Results) -> Figure:
    """Fig. 2: dynamic uncertainty effects on force tracking (flat wall, ke (49))."""
    return _draw_curves(_data_fig2(results))


def fig3(results: Results) -> Figure:
    """Fig. 3: force tracking with different adaptive rates (sinusoidal wall, ke (50))."""
    return _draw_curves(_data_fig3(results))


def fig4(results: Results) -> Figure:
    """Fig. 4: position tracking on the x axis when eta = 0.05."""
    return _draw_curves(_data_fig4(results), "lower right")


def fig5(results: Results) -> Figure:
    """Fig. 5: position tracking for a flat wall with a triangle crack, adaptive law."""
    return _draw_curves(_data_fig5(results), "lower right")


def fig6(results: Results) -> Figure:
    """Fig. 6: force tracking with different environment position inaccuracies dxe."""
    return _draw_curves(_data_fig6(results))


def fig7(results: Results) -> Figure:
    """Fig. 7: force tracking on the crack without adaptation (x_e' unknown)."""
    return _draw_curves(_data_fig7(results))


def fig8(results: Results) -> Figure:
    """Fig. 8: force tracking on the crack with the adaptive law (eta = 0.3)."""
    return _draw_curves(_data_fig8(results))


def fig9(results: Results) -> Figure:
    """Fig. 9: position tracking on a burr."""
    return _draw_curves(_data_fig9(results), "lower right")


def fig10(results: Results) -> Figure:
    """Fig. 10: force tracking on the burr without adaptation, b = 200 and 400."""
    return _draw_curves(_data_fig10(results))


def fig11(results: Results) -> Figure:
    """Fig. 11: force tracking on the burr with eta at and above the Taylor bound."""
    return _draw_curves(_data_fig11(results))


def fig12(results: Results) -> Figure:
    """Fig. 12: force tracking on the burr with eta inside the bound."""
    return _draw_curves(_data_fig12(results))


def fig13(results: Results) -> Figure:
    """Fig. 13: force tracking on the burr with the desired force raised to 40 N."""
    return _draw_curves(_data_fig13(results))


def _setup_data(name: str, fig: str, title: str) -> FigureData:
    """Side view (x-z) of the six-axis arm over the surface of experiment ``name``.

    Curves: the links (base to wrist centre) and the tool (wrist centre to tip) in the
    start pose and at the end of the traverse, and the surface profile.
    """
    from .experiments import R_DOWN, experiment, start_pose
    from .parameters import TRAVEL_EXPERIMENT
    from .puma560 import true_arm6

    exp = experiment(name)
    arm = true_arm6()
    q0 = start_pose(exp, arm)
    L = TRAVEL_EXPERIMENT["distance"]
    z_end = float(exp.surface.height(exp.x0 + L, exp.y0))
    T1 = np.eye(4)
    T1[:3, :3] = np.reshape(R_DOWN, (3, 3))
    T1[:3, 3] = (exp.x0 + L, exp.y0, z_end)
    q1 = arm.ikine(T1, q0)
    series = []
    for q, style, label in ((q0, "-", "start pose"), (q1, ":", "end of the traverse")):
        P = arm.frames(q)
        series.append(Series(label, P[:7, 0], P[:7, 2], "o" + style))
        series.append(Series(f"tool, {label}", P[6:, 0], P[6:, 2], style))
    x = np.linspace(exp.x0 - 0.15, exp.x0 + L + 0.15, 200)
    series.append(
        Series(
            f"surface, k_e = {exp.surface.ke:.0e} N/m (assumed)",
            x,
            np.asarray(exp.surface.profile(x), dtype=float),
            "k-",
        )
    )
    return FigureData(fig, title, "x (m)", "z (m)", tuple(series), (-0.2, 1.0), (0.0, 1.1))


def _draw_setup(data: FigureData, name: str) -> Figure:
    from .experiments import experiment, start_pose
    from .parameters import FD_EXPERIMENT, TRAVEL_EXPERIMENT
    from .puma560 import true_arm6

    exp = experiment(name)
    arm = true_arm6()
    L = TRAVEL_EXPERIMENT["distance"]
    z0 = float(exp.surface.height(exp.x0, exp.y0))
    z_end = float(exp.surface.height(exp.x0 + L, exp.y0))
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    pedestal = float(arm.frames(start_pose(exp, arm))[1, 2])
    ax.add_patch(Rectangle((-0.12, 0.0), 0.24, pedestal, color="0.8"))
    for c in data.series:
        if c.label.startswith("tool"):
            ax.plot(c.x, c.y, c.style, color="C3", lw=2)
        elif c.label.startswith("surface"):
            ax.fill_between(c.x, c.y - 0.04, c.y, color="0.6", alpha=0.6, lw=0)
            ax.plot(c.x, c.y, c.style, lw=1.2, label=c.label)
        else:
            ax.plot(c.x, c.y, c.style, color="C0", lw=3, ms=4, label=c.label)
    ax.annotate(
        "",
        xy=(exp.x0 + L, z_end + 0.03),
        xytext=(exp.x0, z0 + 0.03),
        arrowprops=dict(arrowstyle="->", color="C2"),
    )
    ax.text(exp.x0 + 0.5 * L, z_end + 0.06, "25 cm in 15 s", color="C2", ha="center")
    ax.annotate(
        f"f_d = {FD_EXPERIMENT[2]:g} N",
        xy=(exp.x0, z0),
        xytext=(exp.x0 - 0.33, z0 + 0.05),
        arrowprops=dict(arrowstyle="->", color="C1"),
        color="C1",
    )
    ax.set_aspect("equal")
    ax.set_xlim(*data.xlim)
    ax.set_ylim(*data.ylim)
    ax.set_xlabel(data.xlabel)
    ax.set_ylabel(data.ylabel)
    ax.set_title(data.title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


def _experiment_data(name: str, title: str, res) -> FigureData:
    """Measured f_z (the sensor's reading, the paper's sign) of a simulated experiment,
    the desired force and the +-20 % band over the traverse."""
    from .parameters import TRAVEL_EXPERIMENT

    t_move = res.params["t_move"]
    t_end = t_move + TRAVEL_EXPERIMENT["duration"]
    fd = -float(res.fd[-1])
    band = np.array([[1.2 * fd] * 2, [0.8 * fd] * 2])
    series = (
        Series("+-20 %", np.array([t_move, t_end]), band, "band"),
        Series("measured force f_z (simulated)", res.t, -res.f, "-"),
        Series("desired force", res.t, -res.fd, "k:"),
    )
    ylim = (min(-70.0, 1.1 * float(np.min(-res.f))), 10.0)
    return FigureData(
        name,
        title,
        "time (s)",
        "force f_z (N)",
        series,
        (0.0, float(res.t[-1])),
        ylim,
        spans=(("traverse, 25 cm along x", t_move, t_end),),
    )


def _data_fig14(results: Results | None = None) -> FigureData:
    return _setup_data(
        "exp_flat", "fig14", "Fig. 14. Set-up (model): PUMA 560 over the flat hard surface"
    )


def _data_fig15(results: Results) -> FigureData:
    return _experiment_data(
        "fig15",
        "Fig. 15. Flat surface, eta = 0.001 (simulation, not the measured data)",
        results["exp_flat"],
    )


def _data_fig16(results: Results | None = None) -> FigureData:
    return _setup_data(
        "exp_curved", "fig16", "Fig. 16. Set-up (model): PUMA 560 over the curved sheet"
    )


def _data_fig17(results: Results) -> FigureData:
    return _experiment_data(
        "fig17",
        "Fig. 17. Curved sheet, eta = 0.02 (simulation, not the measured data)",
        results["exp_curved"],
    )


def fig14(results: Results | None = None) -> Figure:
    """Fig. 14: the flat-surface set-up, drawn from the model."""
    return _draw_setup(_data_fig14(), "exp_flat")


def fig15(results: Results) -> Figure:
    """Fig. 15: force on the flat surface, simulated counterpart of the experiment."""
    return _draw_curves(_data_fig15(results), "lower right")


def fig16(results: Results | None = None) -> Figure:
    """Fig. 16: the curved-sheet set-up, drawn from the model."""
    return _draw_setup(_data_fig16(), "exp_curved")


def fig17(results: Results) -> Figure:
    """Fig. 17: force on the curved sheet, simulated counterpart of the experiment."""
    return _draw_curves(_data_fig17(results), "lower right")


_DATA: dict[str, Callable[..., FigureData]] = {
    "fig2": _data_fig2,
    "fig3": _data_fig3,
    "fig4": _data_fig4,
    "fig5": _data_fig5,
    "fig6": _data_fig6,
    "fig7": _data_fig7,
    "fig8": _data_fig8,
    "fig9": _data_fig9,
    "fig10": _data_fig10,
    "fig11": _data_fig11,
    "fig12": _data_fig12,
    "fig13": _data_fig13,
    "fig14": _data_fig14,
    "fig15": _data_fig15,
    "fig16": _data_fig16,
    "fig17": _data_fig17,
}


def figure_data(name: str, results: Mapping | None = None) -> FigureData:
    """The series figure ``name`` draws (Figs. 2-17), from the results of its runs.

    Parameters
    ----------
    name : str
        ``"fig2"`` ... ``"fig17"`` (Fig. 1 is a diagram and draws no data).
    results : mapping, optional
        Run name -> result, holding at least ``FIGURE_RUNS[name]``
        (:func:`fti_analysis.paper.runs.results_for`); Figs. 14 and 16 need none.

    Returns
    -------
    FigureData

    Raises
    ------
    ValueError
        For an unknown figure name, ``"fig1"``, or a run missing from ``results``
        (figures never start simulations).

    Examples
    --------
    >>> data = figure_data("fig14")   # drawn from the model: no run needed
    >>> data.labels[0], data.xlim
    ('start pose', (-0.2, 1.0))
    """
    _check_name(name)
    if name not in _DATA:
        raise ValueError(f"{name!r} is a diagram drawn from code; it draws no data series")
    return _DATA[name](_require(name, results))


#: Figure name -> plotting function.
FIGURES: dict[str, Callable[..., Figure]] = {
    "fig1": fig1,
    "fig2": fig2,
    "fig3": fig3,
    "fig4": fig4,
    "fig5": fig5,
    "fig6": fig6,
    "fig7": fig7,
    "fig8": fig8,
    "fig9": fig9,
    "fig10": fig10,
    "fig11": fig11,
    "fig12": fig12,
    "fig13": fig13,
    "fig14": fig14,
    "fig15": fig15,
    "fig16": fig16,
    "fig17": fig17,
}


def make_figure(name: str, results: Mapping | None = None) -> Figure:
    """Figure ``name`` (``"fig1"`` ... ``"fig17"``), drawn from the results of its runs.

    Parameters
    ----------
    name : str
        Figure name, one of :func:`figure_names`.
    results : mapping, optional
        Run name -> result, holding at least ``FIGURE_RUNS[name]``
        (:func:`fti_analysis.paper.runs.results_for`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, with the paper's axes, units and legend entries.

    Raises
    ------
    ValueError
        For an unknown figure name, or a run missing from ``results``.

    Examples
    --------
    >>> fig = make_figure("fig1")
    >>> fig.axes[0].get_title()[:6]
    'Fig. 1'
    """
    return FIGURES[name](_require(name, results))


def save_figures(
    names: Iterable[str] | None = None,
    out: str | Path = "figures",
    results: Mapping | None = None,
    progress: Callable[[str, Path], None] | None = None,
) -> list[Path]:
    """Write ``<out>/<name>.png`` for each figure (all when ``names`` is None).

    Parameters
    ----------
    names : iterable of str, optional
        Figure names; default every figure.
    out : str or Path
        Output folder (created if missing).
    results : mapping, optional
        Run name -> result, holding the runs of every figure in ``names``
        (:func:`runs_needed`, :func:`fti_analysis.paper.runs.results_for`).
    progress : callable, optional
        Called as ``progress(name, path)`` after each figure is written.

    Returns
    -------
    list of Path
    """
    names = figure_names() if names is None else list(names)
    results = {} if results is None else results
    for n in names:
        _require(n, results)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for n in names:
        fig = make_figure(n, results)
        path = out / f"{n}.png"
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
        paths.append(path)
        if progress is not None:
            progress(n, path)
    return paths
