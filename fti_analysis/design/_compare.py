"""The same benchmark for every law: each tuned by LawLoop.design, then measured alike."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._validation import positive_float
from ._report import _figure_axes

__all__ = ["LawComparison", "compare_laws"]

#: The columns of :meth:`LawComparison.rows`, with their units.
COLUMNS = (
    ("law", ""),
    ("gain_name", ""),
    ("gain", ""),
    ("gain_bound", ""),
    ("ke_limit", "N/m"),
    ("decay_rate", "1/s"),
    ("zeta", ""),
    ("crack_rms", "N"),
    ("crack_peak", "N"),
    ("crack_lost_at", "s"),
    ("approach", ""),
    ("impact_peak", "N"),
    ("impact_losses", ""),
    ("overshoot", "%"),
    ("settling", "s"),
)


@dataclass(frozen=True)
class LawComparison:
    """The benchmark table of several laws on one rate, sensor and stiffness range.

    Attributes
    ----------
    ke_min, ke_max, zeta_min : float
        The range and the damping each law is designed for.
    fd, depth, flank_time : float
        The desired force (N) and the crack (m, s) of the crack run.
    speed : float
        The approach run's arrival speed (m/s).
    approaches : dict
        Law label -> the :class:`~fti_analysis.design.LawApproach` of the table's
        approach run (feasible designs only).
    designs : dict
        Law label -> :class:`~fti_analysis.design.LawDesign`.
    cracks : dict
        Law label -> the :class:`~fti_analysis.design.CrackResponse` of the table's
        crack run (feasible designs only).
    table : list of dict
        One row per law, the keys of :data:`COLUMNS`: the designed gain and its
        certified bound; ``ke_limit`` the largest stiffness the loop tolerates at that
        gain; ``decay_rate`` and ``zeta`` the worst over the range; ``crack_rms`` and
        ``crack_peak`` the force error over the crack at the range's stiffest wall,
        ``crack_lost_at`` where the tool would leave the wall there (f_d + error <= 0;
        nan if it stays on); ``impact_peak`` and ``impact_losses`` the largest force and
        the contact losses of the approach onto the stiffest wall: the tool arrives at
        ``speed``, one tick away from the wall with its law at rest
        (:meth:`LawLoop.approach_response`, ``gap = speed T``, ``v0 = speed``: every law
        meets the wall at the same speed, from its own state at rest), ``approach`` its
        outcome ("settles",
        "bounces", "diverges" or "no contact": the tool did not reach the wall in
        ``duration``, whose impact numbers are then nan);
        ``overshoot`` and ``settling`` of a step of f_d at the range's slowest
        stiffness.  A row of an infeasible design has nan from ``decay_rate`` on.
    """

    ke_min: float
    ke_max: float
    zeta_min: float
    fd: float
    depth: float
    flank_time: float
    speed: float
    designs: dict
    cracks: dict
    approaches: dict
    table: list

    def to_pandas(self):
        """The table as a pandas DataFrame, one row per law.

        Raises
        ------
        ImportError
            If pandas is not installed (it is not a dependency; :attr:`table` holds
            the same rows as dicts).
        """
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError(
                "LawComparison.to_pandas needs pandas, which is not installed (pip install "
                "pandas); the table attribute holds the same rows as dicts"
            ) from exc
        return pd.DataFrame(self.table).set_index("label")

    def plot(self, ax=None, *, fig=None):
        """The crack's force error and the step of f_d of every feasible design.

        As python-control's plots: draws into the two axes ``ax`` (a pair), else into
        ``fig``, else into pyplot's current figure (``plt.gcf()``): into its axes if
        it has exactly two, into two new side-by-side ones if it has none; a current
        figure with other axes is left alone and a new pyplot figure is made.  Every
        curve is labelled with its law and in the legend of its panel.

        Parameters
        ----------
        ax : sequence of 2 matplotlib Axes, optional
            Where to draw: the crack and the step.
        fig : matplotlib.figure.Figure, optional
            The figure to draw in, when ``ax`` is not given: one without axes, or
            with exactly two.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn in.

        Raises
        ------
        ValueError
            If ``ax`` is not two Axes, or ``fig`` has axes but not two.
        """
        fig, (a0, a1) = _figure_axes(ax, fig, 2, figsize=(11.0, 4.0))
        for label, crack in self.cracks.items():
            a0.plot(crack.t, crack.force_error, lw=1, label=label)
            step = self.designs[label].step_worst
            a1.plot(step.t, step.force, lw=1, label=label)
        title = f"crack {self.depth:g} m, {self.flank_time:g} s a flank, k_e = {self.ke_max:g} N/m"
        a0.set(xlabel="t (s)", ylabel="f_e - f_d (N), symlog", title=title)
        a0.set_yscale("symlog", linthresh=self.fd)
        a1.set(xlabel="t (s)", ylabel="force / final", title="step of f_d, slowest k_e")
        a1.set_xlim(0.0, max((self.designs[k].step_worst.t[-1] for k in self.cracks), default=1.0))
        for a in (a0, a1):
            a.grid(True, alpha=0.3)
            if self.cracks:
                a.legend(fontsize=7)
        return fig

    def markdown(self, digits: int = 3) -> str:
        """The table as Markdown, numbers to ``digits`` significant figures.

        Parameters
        ----------
        digits : int
            Significant figures (default 3).

        Returns
        -------
        str
        """
        head = ["label"] + [c for c, _ in COLUMNS if c != "law"]
        return markdown_rows(self.table, head, dict(COLUMNS), digits)


def markdown_rows(rows, head, units: dict | None = None, digits: int = 3) -> str:
    """Rows of dicts as a Markdown table of the columns ``head``: floats to ``digits``
    significant figures, nan, None and "" as "–", a column's unit (``units``) in its title.
    """
    units = units or {}
    lines = [
        "| " + " | ".join(h + (f" ({units[h]})" if units.get(h) else "") for h in head) + " |",
        "|" + "---|" * len(head),
    ]
    for row in rows:
        cells = []
        for h in head:
            v = row[h]
            if isinstance(v, float):
                cells.append("–" if math.isnan(v) else f"{v:.{digits}g}")
            else:
                cells.append("–" if v is None or v == "" else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def compare_laws(
    loops: Mapping[str, object],
    ke_min: float,
    ke_max: float,
    zeta_min: float,
    *,
    fd: float = 20.0,
    depth: float = 0.02,
    flank_time: float = 1.0,
    speed: float = 0.01,
    duration: float = 2.0,
) -> LawComparison:
    """Design every law for the same range and damping, then measure each alike.

    Parameters
    ----------
    loops : mapping of str to LawLoop
        A label for each law's loop (its rate, sensor and plant).
    ke_min, ke_max : float
        The stiffness range (N/m).
    zeta_min : float
        The damping each design keeps over the range, in (0, 1).
    fd : float
        The desired force (N), > 0, for the crack run's contact check.
    depth, flank_time : float
        The crack (m, s), as :meth:`LawLoop.crack_response`.
    speed, duration : float
        The approach run's arrival speed (m/s, > 0; default 10 mm/s) and length (s).

    Returns
    -------
    LawComparison

    Examples
    --------
    >>> from fti_analysis.controller.laws import JungLaw
    >>> from fti_analysis.design import LawLoop
    >>> c = compare_laws({"Jung": LawLoop(JungLaw(50.0, 1571.0, 0.0, 0.005))}, 1e4, 1e5, 0.2)
    >>> row = c.table[0]
    >>> round(row["gain"], 5), round(row["ke_limit"])
    (0.01655, 571099)
    """
    from ._lawloop import LawLoop

    if not isinstance(loops, Mapping) or not loops:
        raise TypeError(f"loops must be a non-empty mapping of labels to LawLoop, got {loops!r}")
    for label, loop in loops.items():
        if not isinstance(loop, LawLoop):
            raise TypeError(f"loops[{label!r}] must be a LawLoop, got {loop!r}")
    fd_ = positive_float("fd", fd)
    speed_ = positive_float("speed", speed)
    designs, cracks, approaches, table = {}, {}, {}, []
    for label, loop in loops.items():
        d = loop.design(ke_min, ke_max, zeta_min)
        designs[label] = d
        row = {
            "label": label,
            "law": d.law,
            "gain_name": d.gain_name,
            "gain": math.nan if d.gain is None else d.gain,
            "gain_bound": d.gain_bound,
            "ke_limit": d.ke_limit,
        }
        nan = dict.fromkeys(("decay_rate", "zeta", "crack_rms", "crack_peak", "crack_lost_at",
                             "impact_peak", "impact_losses", "overshoot", "settling"),
                            math.nan) | {"approach": None}  # fmt: skip
        if not d.feasible:
            row.update(nan)
            row["zeta"] = d.zeta
            table.append(row)
            continue
        crack = loop.crack_response(d.ke_max, gain=d.gain, fd=fd_, depth=depth,
                                    flank_time=flank_time)  # fmt: skip
        cracks[label] = crack
        hit = loop.approach_response(d.ke_max, gain=d.gain, gap=speed_ * loop.T, v0=speed_,
                                     fd=fd_, duration=duration)  # fmt: skip
        approaches[label] = hit
        step = d.step_worst
        row.update(
            decay_rate=d.decay_rate,
            zeta=d.zeta,
            crack_rms=float(np.sqrt(np.mean(crack.force_error**2))),
            crack_peak=crack.peak,
            crack_lost_at=math.nan if crack.contact_lost_at is None else crack.contact_lost_at,
            approach=hit.outcome,
            impact_peak=hit.peak_force if hit.outcome != "no contact" else math.nan,
            impact_losses=hit.contact_losses if hit.outcome != "no contact" else math.nan,
            overshoot=step.overshoot,
            settling=step.settling,
        )
        table.append(row)
    return LawComparison(float(ke_min), float(ke_max), float(zeta_min), fd_, float(depth),
                         float(flank_time), speed_, designs, cracks, approaches,
                         table)  # fmt: skip
