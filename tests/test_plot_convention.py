"""The ``plot()`` methods follow python-control's convention.

They draw into pyplot's current figure (so that ``plt.savefig`` writes what was drawn,
not a blank page) or into the ``ax``/``fig`` given, return that figure, and put every
curve in a legend.  Covered: ``SimulationResult.plot``, ``Design.plot`` and
``LawComparison.plot``.
"""

import io

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.lines import Line2D

from fti_analysis.controller.laws import JungLaw
from fti_analysis.design import ForceLoop, LawLoop, compare_laws
from fti_analysis.sim import SimulationResult


@pytest.fixture(autouse=True)
def _no_figures_left():
    plt.close("all")
    yield
    plt.close("all")


def _result(diverged=False):
    """A small synthetic run: contact at 0.1 s, the force settling onto f_d = 20 N."""
    t = np.linspace(0.0, 1.0, 201)
    f = np.zeros((t.size, 3))
    f[:, 2] = -20.0 * (1.0 - np.exp(-np.clip(t - 0.1, 0.0, None) / 0.05)) * (t > 0.1)
    x = np.zeros((t.size, 3))
    x[:, 2] = -1e-3 * t
    q = np.zeros((t.size, 2))
    return SimulationResult(
        t, q, q, q, x, f, f + 0.1, np.full(t.size, 20.0), 1e-3 * t, t > 0.1,
        diverged=diverged, t_diverged=1.0 if diverged else None,
        reason="a test" if diverged else None,
    )  # fmt: skip


@pytest.fixture(scope="module")
def design():
    return ForceLoop(50.0, 1571.0, 0.005).design(1e4, 1e5)


@pytest.fixture(scope="module")
def comparison():
    return compare_laws({"Jung": LawLoop(JungLaw(50.0, 1571.0, 0.0, 0.005))}, 1e4, 1e5, 0.2)


def _plots(design, comparison):
    return {
        "SimulationResult": (_result().plot, 3),
        "Design": (design.plot, 2),
        "LawComparison": (comparison.plot, 2),
    }


def _saved_pixels(fig=None):
    """The PNG ``plt.savefig`` writes (or ``fig.savefig``), as an RGBA array."""
    buf = io.BytesIO()
    (fig or plt).savefig(buf, format="png", dpi=50)
    buf.seek(0)
    return plt.imread(buf, format="png")


def _axes_pixels(fig, img, ax):
    """The part of the saved image inside ``ax`` (rows counted from the top)."""
    h = img.shape[0]
    (x0, y0), (x1, y1) = (
        ax.get_window_extent().get_points() * img.shape[0] / (fig.get_figheight() * fig.dpi)
    )
    return img[int(h - y1) : int(h - y0), int(x0) : int(x1), :3]


def _legend_texts(fig):
    legends = [a.get_legend() for a in fig.axes] + list(fig.legends)
    return {t.get_text() for lg in legends if lg is not None for t in lg.get_texts()}


@pytest.mark.parametrize("kind", ["SimulationResult", "Design", "LawComparison"])
def test_plot_draws_into_the_current_figure_and_savefig_writes_it(kind, design, comparison):
    plot, _ = _plots(design, comparison)[kind]
    fig = plot()
    assert fig is plt.gcf()
    img = _saved_pixels()
    # not a blank page: the pixels of every panel with a curve vary
    drawn = [a for a in fig.axes if any(len(ln.get_xdata()) for ln in a.get_lines())]
    assert drawn
    fig.canvas.draw()
    for a in drawn:
        assert np.var(_axes_pixels(fig, img, a)) > 0.0, (kind, a.get_ylabel())


@pytest.mark.parametrize("kind", ["SimulationResult", "Design", "LawComparison"])
def test_every_curve_of_a_plot_is_labelled_and_in_a_legend(kind, design, comparison):
    plot, _ = _plots(design, comparison)[kind]
    fig = plot()
    texts = _legend_texts(fig)
    lines = [ln for a in fig.axes for ln in a.get_lines() if len(ln.get_xdata())]
    assert lines
    for ln in lines:
        assert isinstance(ln, Line2D)
        label = ln.get_label()
        assert label and not label.startswith("_"), (kind, label)
        assert label in texts, (kind, label, texts)


@pytest.mark.parametrize("kind", ["SimulationResult", "Design", "LawComparison"])
def test_plot_with_ax_draws_there_and_makes_no_figure(kind, design, comparison):
    plot, n = _plots(design, comparison)[kind]
    fig, axs = plt.subplots(n, 1)
    before = plt.get_fignums()
    got = plot(ax=axs)
    assert got is fig and plt.get_fignums() == before
    assert all(a.get_lines() for a in axs)


@pytest.mark.parametrize("kind", ["SimulationResult", "Design", "LawComparison"])
def test_plot_with_fig_draws_there_and_refuses_a_figure_of_other_axes(kind, design, comparison):
    plot, n = _plots(design, comparison)[kind]
    mine = plt.figure()
    other = plt.figure()  # now the current figure, left alone
    assert plot(fig=mine) is mine and plt.gcf() is other and not other.axes
    assert len(mine.axes) >= n
    crowded = plt.figure()
    crowded.subplots(1, n + 2)
    with pytest.raises(ValueError, match="fig must have no axes or exactly"):
        plot(fig=crowded)
    with pytest.raises(ValueError, match=f"ax must be {n} matplotlib Axes"):
        plot(ax=crowded.axes[: n + 1])


def test_plot_leaves_a_current_figure_with_other_axes_alone():
    user = plt.figure()
    user.subplots(1, 2)[0].plot([0, 1], [1, 0])
    fig = _result().plot()
    assert fig is not user and fig is plt.gcf() and len(user.axes) == 2
    assert len(user.axes[0].lines) == 1


def test_a_second_run_is_drawn_over_the_first_in_the_same_axes():
    first = _result().plot()
    again = _result(diverged=True).plot()
    assert again is first and len(first.axes) == 3
    assert [len(a.lines) for a in first.axes] == [6, 2, 2]
    assert first.axes[0].get_title().startswith("diverged at t = 1 s")


def test_a_figure_made_by_plot_has_the_methods_size():
    fig = _result().plot()
    assert tuple(fig.get_size_inches()) == (7.0, 6.0)
    plt.close(fig)
    fig = ForceLoop(50.0, 1571.0, 0.005).design(1e4, 1e5).plot()
    assert tuple(fig.get_size_inches()) == (10.0, 3.8)
