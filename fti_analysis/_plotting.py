"""Where a ``plot()`` method draws: python-control's convention, shared by every result."""

from __future__ import annotations

from typing import Any

import numpy as np


def figure_axes(ax, fig, n: int, figsize: tuple[float, float], *, stacked: bool,
                layout: str, **subplots: Any):  # fmt: skip
    """The figure and the ``n`` axes a ``plot()`` draws in (python-control's rule).

    ``ax`` given: those (they must be ``n``).  Else ``fig``, else pyplot's current
    figure: its axes if it has exactly ``n``, ``n`` new ones if it has none (stacked in
    a column, or side by side in a row, with the ``layout`` engine).  A current figure
    with other axes is left alone and a new pyplot figure is made; a given ``fig`` with
    other axes is refused.
    """
    if ax is not None:
        axs = list(np.ravel(np.asarray(ax, dtype=object)))
        if len(axs) != n:
            raise ValueError(f"ax must be {n} matplotlib Axes, got {len(axs)}")
        return axs[0].figure, axs
    import matplotlib.pyplot as plt

    given = fig is not None
    if not given:
        fig = plt.gcf() if plt.get_fignums() else plt.figure(figsize=figsize)
    axs = fig.get_axes()
    if len(axs) == n:
        return fig, axs
    if axs:
        if given:
            raise ValueError(f"fig must have no axes or exactly {n} to draw in, got {len(axs)}")
        fig = plt.figure(figsize=figsize)
    fig.set_layout_engine(layout)
    shape = (n, 1) if stacked else (1, n)
    return fig, list(np.ravel(fig.subplots(*shape, **subplots)))
