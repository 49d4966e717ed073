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
writes ``figN.png`` files (or ``.svg``, ``.pdf``).

The charts of notebooks 02 (exact stability of the adaptive law) and 05 (the PUMA-model
loop) are drawn here too, from the results of :mod:`fti_analysis.stability` and
:mod:`fti_analysis.closed_loop`: :func:`stability_chart_figure`,
:func:`eta_bound_curves_figure`, :func:`root_locus_figure`,
:func:`quasipolynomial_roots_figure`, :func:`loop_poles_figure`,
:func:`eta_bound_rate_figure`, :func:`validation_figure`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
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
    "PEAK_WINDOW",
    "contact_window",
    "figure_names",
    "runs_needed",
    "make_figure",
    "save_figures",
    "gallery_markdown",
    "markdown_table",
    "CAPTIONS",
    "DPI",
    "POLE_STYLES",
    "stability_chart_figure",
    "eta_bound_curves_figure",
    "root_locus_figure",
    "quasipolynomial_roots_figure",
    "loop_poles_figure",
    "eta_bound_rate_figure",
    "validation_figure",
]

#: Resolution of the saved PNG files (dots per inch); SVG and PDF are vector graphics.
DPI = 150

#: The file formats :func:`save_figures` writes, and the metadata each gets so that the
#: same figure gives the same bytes (no creation date in it).
_SAVE_METADATA: dict[str, dict] = {
    "png": {},
    "svg": {"Date": None},
    "pdf": {"CreationDate": None},
}

Results = Mapping[str, ScenarioResult]


@dataclass(frozen=True)
class Series:
    """One curve of a figure: its legend label, its data and its line style.

    Parameters
    ----------
    label : str
        The legend label.
    x, y : numpy.ndarray
        The data.
    style : str, optional
        The matplotlib line style; default ``"-"``.
    """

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
    inset : tuple of float, optional
        ``(t0, t1, y0, y1)``: the window a zoomed inset shows (Figs. 15/17: the contact
        transient, from first contact to settling, with the impact peak), or None.
    """

    name: str
    title: str
    xlabel: str
    ylabel: str
    series: tuple[Series, ...]
    xlim: tuple[float, float]
    ylim: tuple[float, float]
    spans: tuple[tuple[str, float, float], ...] = ()
    inset: tuple[float, float, float, float] | None = None

    @property
    def labels(self) -> list[str]:
        """The curves' legend labels."""
        return [c.label for c in self.series]

    def get(self, label: str) -> Series:
        """The curve labelled ``label``.

        Parameters
        ----------
        label : str
            The legend label.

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


def _cell(value, spec: str) -> str:
    """One table cell: ``value`` formatted by ``spec``; sequences element-wise."""
    if value is None:
        return ""
    if isinstance(value, str):
        text = value
    elif isinstance(value, bool | np.bool_):
        text = "yes" if value else "no"
    elif isinstance(value, Iterable):
        return ", ".join(_cell(v, spec) for v in value)
    else:
        text = format(value, spec)
        if text.startswith("-") and text[1:].strip("0.e+-") == "":  # no "-0.000"
            text = text[1:]
    return text.replace("|", "\\|")


def markdown_table(
    header: Sequence[str], rows: Iterable[Sequence], formats: Sequence[str] | None = None
) -> str:
    """A markdown table of ``rows``, each cell formatted by its column's format spec.

    Parameters
    ----------
    header : sequence of str
        The column titles.
    rows : iterable of sequences
        One sequence of cell values per row, as many as ``header``.
    formats : sequence of str, optional
        One :func:`format` spec per column (``""``: ``str``) for its numbers; a
        string cell is shown as it is, a sequence element-wise joined with ``", "``,
        ``None`` empty, a bool as ``yes``/``no``; a negative zero loses its sign.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``formats`` or a row does not have one entry per column.

    Examples
    --------
    >>> print(markdown_table(["b", "eta <"], [(600.0, 0.75), (440.0, 0.6875)], ["g", ".4f"]))
    | b | eta < |
    |---|---|
    | 600 | 0.7500 |
    | 440 | 0.6875 |
    """
    header = list(header)
    formats = [""] * len(header) if formats is None else list(formats)
    if len(formats) != len(header):
        raise ValueError(f"formats must have {len(header)} entries, got {len(formats)}")
    lines = ["| " + " | ".join(_cell(h, "") for h in header) + " |", "|" + "---|" * len(header)]
    for k, row in enumerate(rows):
        row = list(row)
        if len(row) != len(header):
            raise ValueError(f"rows[{k}] must have {len(header)} cells, got {len(row)}")
        cells = [_cell(v, f) for v, f in zip(row, formats, strict=True)]
        lines.append("| " + " | ".join(cells) + " |")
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
    series = [
        Series(label, res.t, res.f_press, _STYLES[i % 4]) for i, (res, label) in enumerate(runs)
    ]
    res0 = runs[0][0]
    series.append(Series("desired force", res0.t, res0.fd, "k:"))
    return FigureData(
        name, title, "time (s)", "force (N)", tuple(series), (0.0, float(res0.t[-1])), ylim
    )


def _position_data(name: str, title: str, res: ScenarioResult) -> FigureData:
    """Robot position x, the true wall x_e and the controller's estimate x_e'."""
    series = (
        Series("robot position x", res.t, res.x[:, 0], "-"),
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


#: Fig. 1's signal arrows: name -> (path through the diagram, label, label position,
#: horizontal alignment).  Every arrow carries the label of the signal it draws.
_FIG1_ARROWS: dict[str, tuple[tuple[tuple[float, float], ...], str, tuple[float, float], str]] = {
    "fd": (((1.1, 4.05), (1.1, 3.8)), "$f_d$", (1.25, 3.92), "left"),
    "xe": (
        ((3.5, 4.05), (3.5, 3.8)),
        "$f_d$, $x_e' = x_e + \\delta x_e$",
        (3.65, 3.92),
        "left",
    ),
    "omega": (((2.15, 3.2), (2.45, 3.2)), "$\\Omega$", (2.3, 3.38), "center"),
    "v": (((4.55, 3.2), (4.85, 3.2)), "V", (4.7, 3.38), "center"),
    "tau": (((6.95, 3.2), (7.45, 3.2)), "$\\tau$", (7.2, 3.38), "center"),
    "q": (((8.5, 2.65), (8.5, 1.55)), "q, $\\dot q$", (8.62, 2.1), "left"),
    "fe": (((7.45, 1.0), (6.95, 1.0)), "$f_e$", (7.2, 1.15), "center"),
    "state": (
        ((4.85, 1.0), (3.5, 1.0), (3.5, 2.65)),
        "X, $\\dot X$, $f_e$",
        (3.62, 1.9),
        "left",
    ),
    "fe_adapt": (((3.5, 1.0), (1.1, 1.0), (1.1, 2.65)), "$f_e$", (1.22, 1.9), "left"),
}


def fig1(results: Results | None = None) -> Figure:
    """Fig. 1: force control structure with the robust position control algorithm.

    Every arrow is one :class:`~matplotlib.patches.FancyArrowPatch` along its whole
    path, labelled with the signal it carries (:data:`_FIG1_ARROWS`).
    """
    from matplotlib.path import Path as MplPath

    fig, ax = plt.subplots(figsize=(8.0, 3.4))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 4.2)
    ax.axis("off")
    boxes = {
        "adapt": (0.1, 2.7, "adaptive law (17)\n$\\Omega$"),
        "imp": (2.5, 2.7, "impedance law (41)\nV = $\\ddot X$ command"),
        "tdc": (
            4.9,
            2.7,
            "robust position control\n(42): $\\hat D J^{-1}(V-\\dot J\\dot q)$\n"
            "$+\\tau(t-\\lambda)-\\hat D\\ddot q(t-\\lambda)$",
        ),
        "robot": (7.5, 2.7, "robot (1)\n10 kg tool, friction"),
        "env": (7.5, 0.5, "environment\n$f_e = k_e(x - x_e)$"),
        "kin": (4.9, 0.5, "kinematics\nX = f(q), $\\dot X = J\\dot q$"),
    }
    w, h = 2.0, 1.0
    for x, y, text in boxes.values():
        ax.add_patch(
            FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc="#eef3fb", ec="k", lw=1)
        )
        ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=7.5)
    for name, (path, label, (tx, ty), ha) in _FIG1_ARROWS.items():
        ax.add_patch(
            FancyArrowPatch(
                path=MplPath(path), arrowstyle="-|>", mutation_scale=10, lw=1, gid=f"arrow:{name}"
            )
        )
        ax.text(tx, ty, label, ha=ha, va="center", fontsize=7.5, gid=f"label:{name}")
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
    ax.text(exp.x0 + 0.5 * L, z_end + 0.05, "25 cm\nin 15 s", color="C2", ha="center", fontsize=8)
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
    # the lower right corner is below the surface and right of the pedestal: no arm there
    ax.legend(fontsize=8, loc="lower right")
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
        Series("measured force f_z (simulated)", res.t, -res.f_press_meas, "-"),
        Series("desired force", res.t, -res.fd, "k:"),
    )
    ylim = (min(-70.0, 1.1 * float(np.min(-res.f_press_meas))), 10.0)
    return FigureData(
        name,
        title,
        "time (s)",
        "force f_z (N)",
        series,
        (0.0, float(res.t[-1])),
        ylim,
        spans=(("traverse, 25 cm along x", t_move, t_end),),
        inset=contact_window(res.t, -res.f_press_meas, res.metrics, t_move),
    )


#: Window (s) after first contact in which Sec. VIII's overshoot peak is taken (the
#: default ``peak_window`` of :func:`fti_analysis.paper.experiments.experiment_metrics`).
PEAK_WINDOW = 1.0


def contact_window(
    t: np.ndarray, fz: np.ndarray, metrics: Mapping, t_move: float
) -> tuple[float, float, float, float] | None:
    """The contact transient of an experiment run: first contact to settling, peak included.

    Parameters
    ----------
    t, fz : numpy.ndarray
        Time (s) and the drawn force f_z (N; negative pressing, the paper's sign).
    metrics : mapping
        The run's Sec. VIII metrics (:func:`~fti_analysis.paper.experiments.experiment_metrics`):
        ``t_contact`` and ``settling_time`` (s from contact; None or NaN for a run that
        never settles).
    t_move : float
        Start of the traverse (s): the window's end for a run that never settles.

    Returns
    -------
    tuple of float or None
        ``(t0, t1, y0, y1)``: from 10 % of the transient's length (at least 50 ms)
        before first contact to as much after settling (or after the impact peak, the
        extreme of ``fz`` within :data:`PEAK_WINDOW` of contact, when that comes later),
        and the force range drawn in it, padded by 10 % and 1 N.  None without contact.

    Examples
    --------
    >>> t = np.linspace(0.0, 5.0, 501)
    >>> fz = np.where(t < 1.0, 0.0, -20.0 - 12.0 * np.exp(-(t - 1.0) / 0.1))
    >>> [round(v, 2) for v in contact_window(t, fz, {"t_contact": 1.0, "settling_time": 0.5}, 4.0)]
    [0.95, 1.55, -36.2, 4.2]
    """
    tc = metrics.get("t_contact")
    if tc is None or not np.isfinite(tc):
        return None
    tc = float(tc)
    ts = metrics.get("settling_time")
    t_settle = tc + float(ts) if ts is not None and np.isfinite(ts) else float(t_move)
    w = (t >= tc) & (t <= tc + PEAK_WINDOW)
    t_peak = float(t[w][np.argmin(fz[w])]) if np.any(w) else tc
    t_last = max(t_settle, t_peak)
    pad = max(0.1 * (t_last - tc), 0.05)
    t0, t1 = tc - pad, t_last + pad
    m = (t >= t0) & (t <= t1)
    lo, hi = float(np.min(fz[m])), float(np.max(fz[m]))
    ypad = 0.1 * (hi - lo) + 1.0
    return (t0, t1, lo - ypad, hi + ypad)


#: Where the contact-transient inset of Figs. 15/17 sits, in axes fractions
#: ``(x0, y0, width, height)``: below the -20 N trace, right of the impact.
_INSET_BOUNDS = (0.24, 0.06, 0.36, 0.44)


def _draw_experiment(data: FigureData) -> Figure:
    """Figs. 15/17: the force over the run, and a zoomed inset of the contact transient."""
    fig = _draw_curves(data, "upper right")
    ax = fig.axes[0]
    if data.inset is not None:
        t0, t1, y0, y1 = data.inset
        sub = ax.inset_axes(_INSET_BOUNDS)
        for c in data.series:
            if c.style != "band":
                sub.plot(c.x, c.y, c.style, lw=0.9, label=f"_{c.label}")
        sub.set_xlim(t0, t1)
        sub.set_ylim(y0, y1)
        sub.tick_params(labelsize=7)
        sub.grid(True, alpha=0.3)
        sub.set_title("contact transient (zoom)", fontsize=7)
        ax.indicate_inset_zoom(sub, edgecolor="0.3")
    return fig


def _data_fig14(results: Results | None = None) -> FigureData:
    return _setup_data(
        "exp_flat", "fig14", "Fig. 14. Set-up (model): PUMA 560 over the flat hard surface"
    )


def _data_fig15(results: Results) -> FigureData:
    return _experiment_data(
        "fig15",
        "Fig. 15. Flat surface, $\\eta$ = 0.001 (simulation, not the measured data)",
        results["exp_flat"],
    )


def _data_fig16(results: Results | None = None) -> FigureData:
    return _setup_data(
        "exp_curved", "fig16", "Fig. 16. Set-up (model): PUMA 560 over the curved sheet"
    )


def _data_fig17(results: Results) -> FigureData:
    return _experiment_data(
        "fig17",
        "Fig. 17. Curved sheet, $\\eta$ = 0.02 (simulation, not the measured data)",
        results["exp_curved"],
    )


def fig14(results: Results | None = None) -> Figure:
    """Fig. 14: the flat-surface set-up, drawn from the model."""
    return _draw_setup(_data_fig14(), "exp_flat")


def fig15(results: Results) -> Figure:
    """Fig. 15: force on the flat surface, simulated counterpart of the experiment.

    With a zoomed inset of the contact transient, first contact to settling (to the
    traverse for a run that never settles), impact peak included (:func:`contact_window`).
    """
    return _draw_experiment(_data_fig15(results))


def fig16(results: Results | None = None) -> Figure:
    """Fig. 16: the curved-sheet set-up, drawn from the model."""
    return _draw_setup(_data_fig16(), "exp_curved")


def fig17(results: Results) -> Figure:
    """Fig. 17: force on the curved sheet, simulated counterpart of the experiment.

    With a zoomed inset of the contact transient, first contact to settling (to the
    traverse for a run that never settles), impact peak included (:func:`contact_window`).
    """
    return _draw_experiment(_data_fig17(results))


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
    format: str = "png",
) -> list[Path]:
    """Write ``<out>/<name>.<format>`` for each figure (all when ``names`` is None).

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
    format : {"png", "svg", "pdf"}
        The file format: PNG at :data:`DPI` dots per inch (default), or SVG or PDF
        (vector graphics).

    Returns
    -------
    list of Path

    Raises
    ------
    ValueError
        For an unknown figure name, a run missing from ``results`` or an unknown
        ``format``.
    """
    if format not in _SAVE_METADATA:
        raise ValueError(f"format must be one of {', '.join(_SAVE_METADATA)}, got {format!r}")
    names = figure_names() if names is None else list(names)
    results = {} if results is None else results
    for n in names:
        _require(n, results)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for n in names:
        fig = make_figure(n, results)
        path = out / f"{n}.{format}"
        # a fixed salt: the SVG's ids are the same on every call (random by default)
        with plt.rc_context({"svg.hashsalt": "fti-analysis"}):
            fig.savefig(path, dpi=DPI, format=format, metadata=_SAVE_METADATA[format])
        plt.close(fig)
        paths.append(path)
        if progress is not None:
            progress(n, path)
    return paths


# --- The figures of notebooks 02 (exact stability) and 05 (the PUMA-model loop) ----------

#: Marker colour and shape of the update rates η of :func:`loop_poles_figure`, in order:
#: colours apart in hue and lightness, and shapes apart, so no two read alike.
POLE_STYLES: tuple[tuple[str, str], ...] = (
    ("tab:blue", "x"),
    ("tab:orange", "^"),
    ("tab:purple", "s"),
    ("tab:green", "D"),
    ("tab:brown", "v"),
)


def _design_groups(points: Iterable) -> tuple[np.ndarray, np.ndarray]:
    """β = bλ/m and κ = k_e λ²/m of each design point at each of its stiffnesses."""
    pairs = [(p.b * p.lam / p.m, k * p.lam**2 / p.m) for p in points for k in p.ke]
    if not pairs:
        return np.empty(0), np.empty(0)
    beta, kappa = zip(*pairs, strict=True)
    return np.asarray(beta, float), np.asarray(kappa, float)


def _label_spots(cs, beta: np.ndarray, kappa: np.ndarray) -> list[tuple[float, float]]:
    """One label spot per contour level: the vertex of its longest line nearest (in
    log coordinates) to the chart's centre, away from the edges where the lines of the
    digital model run along the β = 2 discontinuity."""
    centre = np.array([np.mean(np.log(beta[[0, -1]])), np.mean(np.log(kappa[[0, -1]]))])
    spots = []
    for segs in cs.allsegs:
        segs = [s for s in segs if len(s) > 1]
        if not segs:
            continue
        line = max(segs, key=lambda s: float(np.sum(np.hypot(*np.diff(np.log(s), axis=0).T))))
        d = np.hypot(*(np.log(line) - centre).T)
        spots.append(tuple(float(v) for v in line[int(np.argmin(d))]))
    return spots


def stability_chart_figure(
    charts: Mapping,
    simulations: Iterable | None = None,
    experiments: Iterable | None = None,
    levels: Iterable[float] = (0.9, 1.1, 2.0),
) -> Figure:
    """η* over (β, κ), one panel per model, with the paper's design points (notebook 02).

    Parameters
    ----------
    charts : mapping
        Model name -> :class:`~fti_analysis.stability.StabilityChart`
        (:func:`~fti_analysis.stability.stability_chart`), one panel each.
    simulations, experiments : iterable of DesignPoint, optional
        The points marked (red circles: Sec. VII simulations, red triangles: Sec. VIII
        experiments at their assumed stiffnesses), each at every stiffness of its
        ``ke``; default :data:`~fti_analysis.paper.parameters.DESIGN_POINTS` and
        :data:`~fti_analysis.paper.parameters.EXPERIMENT_POINTS`.
    levels : iterable of float
        Contours of η*/η_Taylor drawn (white) and labelled on their lines.

    Returns
    -------
    matplotlib.figure.Figure
        The panels share the κ axis; the markers' legend sits below the panels, off
        the data.

    Examples
    --------
    >>> from fti_analysis.stability import stability_chart
    >>> beta, kappa = np.geomspace(0.02, 4.0, 40), np.geomspace(1e-3, 4.0, 40)
    >>> fig = stability_chart_figure({"sampled": stability_chart(beta, kappa)})
    >>> [t.get_text() for t in fig.legends[0].get_texts()]
    ['Sec. VII simulations', 'Sec. VIII experiments (assumed $k_e$)']
    """
    from .parameters import DESIGN_POINTS, EXPERIMENT_POINTS

    sims = _design_groups(DESIGN_POINTS.values() if simulations is None else simulations)
    exps = _design_groups(EXPERIMENT_POINTS.values() if experiments is None else experiments)
    levels = sorted(float(v) for v in levels)
    if not charts:
        raise ValueError("charts must hold at least one StabilityChart, got none")
    fig, axes = plt.subplots(
        1, len(charts), figsize=(5.5 * len(charts), 4.8), sharey=True, squeeze=False,
        layout="constrained",
    )  # fmt: skip
    axes = axes[0]
    for i, (ax, (model, ch)) in enumerate(zip(axes, charts.items(), strict=True)):
        # log scales first: clabel places its labels in the drawn coordinates
        ax.set(xscale="log", yscale="log")
        pc = ax.pcolormesh(
            ch.beta, ch.kappa, ch.eta_star, shading="auto", vmin=0, vmax=1, cmap="viridis"
        )
        cs = ax.contour(
            ch.beta, ch.kappa, ch.eta_star / ch.taylor[None, :], levels=levels,
            colors="w", linewidths=0.8,
        )  # fmt: skip
        ax.clabel(
            cs, fmt={v: f"{v:g}×Taylor" for v in levels}, fontsize=7, inline=True,
            use_clabeltext=True, manual=_label_spots(cs, ch.beta, ch.kappa),
        )  # fmt: skip
        for (bt, kp), marker, label in (
            (sims, "o", "Sec. VII simulations"),
            (exps, "^", "Sec. VIII experiments (assumed $k_e$)"),
        ):
            ax.plot(bt, kp, marker, color="r", ms=5, ls="none", label=label if i == 0 else "_")
        ax.set(xlabel=r"$\beta = b\lambda/m$", title=f"$\\eta^*$, model {model!r}")
    axes[0].set_ylabel(r"$\kappa = k_e\lambda^2/m$")
    fig.colorbar(pc, ax=axes, label=r"$\eta^*$")
    fig.legend(loc="outside lower center", ncol=2, fontsize=8)
    return fig


def eta_bound_curves_figure(
    charts: Mapping,
    kappas: Iterable[float] = (0.01, 0.1, 1.0, 2.0),
    points: Iterable | None = None,
) -> Figure:
    """η* against β at a few κ, with the Taylor curve and the paper's rates (notebook 02).

    Parameters
    ----------
    charts : mapping
        Model name -> :class:`~fti_analysis.stability.StabilityChart`, one panel each.
    kappas : iterable of float
        κ of the curves (the chart's nearest rows).
    points : iterable of DesignPoint, optional
        Their η are marked (red x) at their β; default
        :data:`~fti_analysis.paper.parameters.DESIGN_POINTS`.

    Returns
    -------
    matplotlib.figure.Figure
        The legend sits below the panels.
    """
    from .parameters import DESIGN_POINTS

    points = list(DESIGN_POINTS.values() if points is None else points)
    fig, axes = plt.subplots(
        1, len(charts), figsize=(5.5 * len(charts), 4.2), sharey=True, squeeze=False,
        layout="constrained",
    )  # fmt: skip
    axes = axes[0]
    for i, (ax, (model, ch)) in enumerate(zip(axes, charts.items(), strict=True)):
        for kv in kappas:
            j = int(np.argmin(np.abs(ch.kappa - kv)))
            ax.plot(ch.beta, ch.eta_star[j], label=f"$\\kappa$ = {ch.kappa[j]:.2g}")
        ax.plot(ch.beta, ch.taylor, "k--", label=r"Taylor $\beta/(\beta+1)$")
        first = True
        for p in points:
            for eta in p.etas:
                label = "paper's $\\eta$" if first and i == 0 else "_"
                ax.plot(p.b * p.lam / p.m, eta, "rx", label=label)
                first = False
        ax.set(xscale="log", xlabel=r"$\beta$", title=f"model {model!r}")
    axes[0].set_ylabel(r"$\eta^*$")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    return fig


def root_locus_figure(
    m: float,
    b: float,
    ke: float,
    lam: float,
    etas: Iterable[float] = (0.05, 0.2, 0.75),
    gains: np.ndarray | None = None,
    models: Iterable[str] = ("sampled", "digital"),
) -> Figure:
    """Root locus in η of the z-plane poles, one panel per model (notebook 02).

    Parameters
    ----------
    m, b, ke, lam : float
        The loop (:func:`~fti_analysis.stability.loop_transfer`).
    etas : iterable of float
        Rates whose poles are marked (with the exact bound η*, a black star, where
        positive).
    gains : numpy.ndarray, optional
        The locus' η values (python-control ``root_locus_map``); default 600 in [0, 1.5].
    models : iterable of str
        The discrete models, one panel each.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import control

    from ..stability import closed_loop_poles, exact_eta_bound, loop_transfer

    gains = np.linspace(0.0, 1.5, 600) if gains is None else np.asarray(gains, float)
    models = list(models)
    fig, axes = plt.subplots(1, len(models), figsize=(5.5 * len(models), 5), squeeze=False)
    th = np.linspace(0, 2 * np.pi, 400)
    marks = ("go", "g^", "rs", "mD", "cv")
    for ax, model in zip(axes[0], models, strict=True):
        rl = control.root_locus_map(loop_transfer(m, b, ke, lam, model), gains=gains)
        for j in range(rl.loci.shape[1]):
            ax.plot(rl.loci[:, j].real, rl.loci[:, j].imag, "b-", lw=1)
        ax.plot(np.cos(th), np.sin(th), "k:", lw=0.8)
        star = float(exact_eta_bound(m, b, ke, lam, model))
        rates = [(e, marks[k % len(marks)]) for k, e in enumerate(etas)]
        marked = [np.exp(1j * th)]
        for eta, mk in rates + ([(star, "k*")] if star > 0 else []):
            z = closed_loop_poles(eta, m, b, ke, lam, model)
            marked.append(z)
            ax.plot(z.real, z.imag, mk, ms=7, label=f"$\\eta$ = {eta:.3f}")
        # the window: the unit circle and the marked poles, 0.2 around them
        z = np.concatenate(marked)
        ax.set_xlim(float(np.min(z.real)) - 0.2, float(np.max(z.real)) + 0.2)
        ax.set_ylim(float(np.min(z.imag)) - 0.2, float(np.max(z.imag)) + 0.2)
        ax.set(
            aspect="equal", xlabel="Re z", ylabel="Im z", title=f"{model!r}, $\\eta^*$ = {star:.4f}"
        )
        ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    return fig


def quasipolynomial_roots_figure(qp, title: str = "roots of (28)") -> Figure:
    """The roots of the quasi-polynomial (28) in the s-plane (notebook 02).

    Parameters
    ----------
    qp : QuasiPolynomialRoots
        From :func:`~fti_analysis.stability.quasipolynomial_roots`.
    title : str
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
        Re s on a symlog axis, Im s / 2π in Hz.
    """
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(qp.roots.real, qp.roots.imag / (2 * np.pi), "bo", ms=4)
    ax.axvline(0, color="k", lw=0.8)
    ax.set(xlabel="Re s (1/s)", ylabel="Im s / 2π (Hz)", title=title, xscale="symlog")
    fig.tight_layout()
    return fig


def loop_poles_figure(
    lin,
    etas: Iterable[float] = (0.3, 0.78, 0.9),
    reference: tuple[str, np.ndarray] | None = None,
    title: str = "robot-loop poles per lambda",
) -> Figure:
    """The z-plane poles of the linearized robot loop at a few η (notebook 05).

    Parameters
    ----------
    lin : LoopLinearization
        From :func:`fti_analysis.closed_loop.linearize`.
    etas : iterable of float
        Update rates; each gets its own colour and marker shape (:data:`POLE_STYLES`).
    reference : (str, numpy.ndarray), optional
        A labelled set of poles drawn as open black circles (the 1-D model's, say).
    title : str
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
        The unit circle, the poles, and a legend outside the axes, to their right.
    """
    etas = list(etas)
    if len(etas) > len(POLE_STYLES):
        raise ValueError(f"etas may hold at most {len(POLE_STYLES)} rates, got {len(etas)}")
    fig, ax = plt.subplots(figsize=(6.6, 4.5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8, label="_unit circle")
    for eta, (colour, marker) in zip(etas, POLE_STYLES, strict=False):
        p = lin.poles(eta)
        ax.plot(
            p.real, p.imag, marker, color=colour, mfc="none", ms=7, mew=1.3, ls="none",
            label=f"$\\eta$ = {eta:g}",
        )  # fmt: skip
    if reference is not None:
        label, z = reference
        z = np.asarray(z)
        ax.plot(z.real, z.imag, "o", mfc="none", color="k", ms=10, ls="none", label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("Re z")
    ax.set_ylabel("Im z")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.03, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    return fig


def eta_bound_rate_figure(
    periods: Iterable[float], sweeps: Mapping, references: Mapping | None = None
) -> Figure:
    """Robot-loop η* against the controller rate 1/T, one curve per point (notebook 05).

    Parameters
    ----------
    periods : iterable of float
        The controller periods T (s) of the sweeps.
    sweeps : mapping
        Curve label -> :class:`~fti_analysis.closed_loop.LoopSweep` over ``"T"``,
        with ``eta_star``.
    references : mapping, optional
        Curve label -> the 1-D sampled model's η*, drawn dotted in the curve's colour.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rate = 1.0 / np.asarray(list(periods), float)
    references = {} if references is None else references
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for label, sw in sweeps.items():
        line = ax.semilogx(rate, sw.eta_star, "o-", label=label)
        if label in references:
            ax.axhline(references[label], color=line[0].get_color(), ls=":", lw=1)
    ax.set_xlabel("controller rate 1/T (Hz)")
    ax.set_ylabel("robot-loop eta*")
    ax.set_title("dotted: 1-D sampled model")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def validation_figure(validations: Mapping) -> Figure:
    """Force error of the simulator against the linear model, one panel each (notebook 05).

    Parameters
    ----------
    validations : mapping
        Panel title -> :class:`~fti_analysis.closed_loop.LoopValidation`
        (:func:`fti_analysis.closed_loop.validate`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(validations)
    fig, axs = plt.subplots(1, n, figsize=(4.5 * n, 3.2), squeeze=False)
    for ax, (title, v) in zip(axs[0], validations.items(), strict=True):
        ax.plot(v.t, v.force_error * 1e3, "-", label="simulator")
        ax.plot(v.t, v.force_error_linear * 1e3, "--", label="linear model")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("t (s)")
    axs[0][0].set_ylabel("fd - fe (mN)")
    axs[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig
