"""The histogram figure of a Monte Carlo sweep."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["histogram_figure"]


def histogram_figure(
    rows: Sequence[Mapping],
    metrics: Sequence[str],
    labels: Mapping[str, str] | None = None,
    bins: int = 20,
):
    """One histogram per metric over the rows that did not fail, with the median and
    the 5-95 % range marked.

    Parameters
    ----------
    rows : sequence of mapping
        Sweep rows.
    metrics : sequence of str
        Metric columns, one panel each.
    labels : mapping, optional
        Axis label per metric (default the column name).
    bins : int
        Histogram bins (>= 1).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from .._validation import as_count
    from ._vary import _finite, summarize

    bins = as_count("bins", bins, 1)
    if not metrics:
        raise ValueError("metrics must name at least one column, got none")
    labels = dict(labels or {})
    stats = summarize(rows, metrics)
    fig = Figure(figsize=(4.0 * len(metrics), 3.2), layout="constrained")
    axes = fig.subplots(1, len(metrics), squeeze=False)[0]
    ran = [r for r in rows if r.get("status") != "failed"]
    for ax, m in zip(axes, metrics, strict=True):
        x = np.array([_finite(r.get(m)) for r in ran], dtype=float)
        x = x[np.isfinite(x)]
        s = stats[m]
        if x.size:
            ax.hist(x, bins=bins, color="0.6", edgecolor="0.3")
            ax.axvline(s["median"], color="C0", label=f"median {s['median']:.3g}")
            ax.axvspan(s["p5"], s["p95"], color="C0", alpha=0.15, label="5-95 %")
            ax.legend(loc="best", fontsize="small")
        else:
            ax.text(0.5, 0.5, "no finite values", ha="center", transform=ax.transAxes)
        ax.set_xlabel(labels.get(m, m))
        ax.set_ylabel("runs")
        ax.set_title(f"{s['n']} of {len(rows)} runs with a value", fontsize="medium")
    n = stats["runs"]["n"]
    fig.suptitle(
        f"{n} runs: {100 * stats['runs']['diverged']:.0f} % diverged, "
        f"{100 * stats['runs']['failed']:.0f} % failed"
    )
    return fig
