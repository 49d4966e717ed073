"""Design: the certified η/b report of :meth:`ForceLoop.design`, and its remedies."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .._validation import positive_float
from . import _loopmap
from ._forceloop import ForceLoop, StepResponse, _min_damping_batch
from ._sensor import Sensor

__all__ = ["Design", "Remedy", "json_number"]

#: Update rates tried on (0, η*) for the recommendation, then refined around the
#: best of them on a grid this many times finer.
_ETA_GRID = 200
_ETA_REFINE = 40
#: Stiffnesses (log-spaced over the interval, plus the worst one of η*) on which the
#: decay rate and damping of a candidate η are evaluated.
_KE_GRID = 33
#: The b range is scanned over b·10^[-3, 3] on this many points, then its edges
#: are bisected to 1e-9 relative.
_B_GRID = 121
#: Without any crossing (η* = inf) the recommendation searches η in (0, this].
_ETA_CAP = 10.0
#: The remedies of an infeasible design: each parameter is searched upwards from its
#: value on the grid value·2^k up to value·_REMEDY_SPAN[parameter], and the first
#: feasible cell is bisected (geometrically) until its ends are within _REMEDY_TOL
#: relative.  The rate goes to 100 times the present one (a 200 Hz loop to 20 kHz):
#: far beyond, the period map is so close to the identity that its bounds lose accuracy.
_REMEDY_SPAN = {"b": 1000.0, "rate_hz": 100.0, "cutoff_hz": 1000.0}
_REMEDY_TOL = 1e-3
#: The most steps of (1 - tol) by which the exact design moves the value the search's
#: guide found, before the search is done again with the exact design alone.
_POLISH_STEPS = 8
#: Every how many-th stiffness of the design's grid (and both ends) a candidate η is
#: checked on first: a damping below ζ_min there rules it out without the full grid.
_KE_PRUNE = 4

#: The parameters a remedy changes: (label, unit, what the rest keeps).
_REMEDY_KINDS = {
    "b": ("a larger b", "N s/m"),
    "rate_hz": ("a faster rate", "Hz"),
    "cutoff_hz": ("a faster sensor", "Hz"),
    "approach_speed": ("a slower approach", "m/s"),
}


@dataclass(frozen=True, repr=False)
class Remedy:
    """One change of the loop, the rest fixed, that makes an infeasible design feasible.

    Computed by :meth:`ForceLoop.design` when no η keeps ζ_min.  The parameter is
    searched upwards from its present value on the grid value·2^k, k = 1, 2, ..., up
    to 1000 times the value for b and the cut-off and 100 times for the rate (or the
    last value within the loop map's limits before that); the first grid cell whose
    upper end makes the design feasible is bisected geometrically until its ends are
    within ``tol`` (0.1 %) of each other.  The scan and the bisection decide
    feasibility as the design does, but with η* the smallest bound on the design's
    stiffness grid rather than the certified one over the interval (ten times
    cheaper, and most often the same number); the value they find is then checked,
    and moved by steps of ``tol`` where needed, with the design itself.

    Accuracy: ``value`` makes the design feasible (``loop.design`` over the same range
    has ``feasible`` True) and value·(1 - tol) does not; so ``value`` is the smallest
    feasible one to ``tol`` wherever feasibility changes once near it.  Feasible is
    meant as :class:`Design` decides it, on its η grid from η*/200: the damping of
    smaller η (η → 0) can reach ζ_min at a slightly smaller value (0.1 % smaller b
    for the Sec. VIII example).  A feasible window narrower than a factor 2 below the
    first feasible grid value is not seen.

    Attributes
    ----------
    parameter : {"b", "rate_hz", "cutoff_hz"}
        What changes: the damping b of (41) (N s/m); the controller rate 1/T (Hz),
        with λ = N T scaled with it (N and the sensor's delay in ticks kept); or the
        sensor's low-pass cut-off (Hz), its delay kept.
    current : float or None
        The parameter's present value (None: a sensor without a filter).
    value : float or None
        The smallest feasible value found; None when no value searched is feasible
        (or the parameter does not apply).
    search : (float, float)
        The values searched: the present one and the largest tried (both nan when
        the parameter does not apply).
    tol : float
        The relative accuracy of ``value``.
    loop : ForceLoop or None, optional
        The loop with ``value`` (None without a value).

    Raises
    ------
    ValueError
        For a ``parameter`` other than those three.
    """

    parameter: str
    current: float | None
    value: float | None
    search: tuple[float, float]
    tol: float
    loop: ForceLoop | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.parameter not in _REMEDY_KINDS:
            raise ValueError(
                f"parameter must be one of {tuple(_REMEDY_KINDS)}, got {self.parameter!r}"
            )

    @property
    def found(self) -> bool:
        """Whether a feasible value was found in the search."""
        return self.value is not None

    @property
    def label(self) -> str:
        """What the remedy is, in words: "a larger b", "a faster rate", "a faster sensor"."""
        return _REMEDY_KINDS[self.parameter][0]

    @property
    def rounded(self) -> float | None:
        """``value`` rounded up to 4 significant digits, as :meth:`describe` shows it.

        Examples
        --------
        >>> Remedy("b", 1571.0, 2552.3, (1571.0, 1.571e6), 1e-3).rounded
        2553.0
        """
        if self.value is None:
            return None
        if not 0.0 < self.value < math.inf:
            return self.value
        step = 10.0 ** (math.floor(math.log10(self.value)) - 3)
        if self.parameter == "approach_speed":  # an upper limit: rounded down
            return float(f"{math.floor(self.value / step + 1e-9) * step:.4g}")
        return float(f"{math.ceil(self.value / step - 1e-9) * step:.4g}")

    def describe(self) -> str:
        """One line: the value found (rounded up to 4 significant digits), or the range
        searched in vain.

        Examples
        --------
        >>> Remedy("b", 1571.0, 2552.3, (1571.0, 1.571e6), 1e-3).describe()
        'b >= 2553 N s/m (now 1571)'
        >>> Remedy("cutoff_hz", 31.25, None, (31.25, 31250.0), 1e-3).describe()
        'none up to cut-off = 3.125e+04 Hz'
        """
        unit = _REMEDY_KINDS[self.parameter][1]
        if self.parameter == "cutoff_hz" and self.current is None:
            return "not applicable: the sensor has no filter"
        name = {"b": "b", "rate_hz": "1/T", "cutoff_hz": "cut-off",
                "approach_speed": "approach speed"}[self.parameter]  # fmt: skip
        if self.parameter == "approach_speed":
            if self.value is None or self.value == 0.0:
                return "none: contact is lost at every approach speed"
            return f"{name} <= {self.rounded:.4g} {unit} (now {self.current:.4g})"
        if self.value is None:
            return f"none up to {name} = {self.search[1]:.4g} {unit}"
        text = f"{name} >= {self.rounded:.4g} {unit} (now {self.current:.4g})"
        if self.parameter == "rate_hz" and self.loop is not None:
            text = (
                f"{name} >= {self.rounded:.4g} {unit}, lam = {1e3 * self.loop.N / self.rounded:.4g}"
                f" ms (now {self.current:.4g} Hz)"
            )
        return text

    def __repr__(self) -> str:
        return f"Remedy({self.parameter}: {self.describe()})"

    def as_dict(self) -> dict:
        """The remedy as plain Python values (for JSON)."""
        return {
            "parameter": self.parameter,
            "current": self.current,
            "value": self.value,
            "rounded": self.rounded,
            "search": [json_number(self.search[0]), json_number(self.search[1])],
            "tol": self.tol,
            "text": self.describe(),
        }


def json_number(v):
    """A number for JSON: None for None and nan, "inf"/"-inf" for infinities.

    The convention of :meth:`Design.as_dict` and of the command line's ``--json``
    output (JSON has no NaN or infinity).

    Parameters
    ----------
    v : float, int or None
        The number.

    Returns
    -------
    float, int, str or None
        ``v`` itself when finite.

    Examples
    --------
    >>> json_number(1.5), json_number(float("nan")), json_number(float("-inf"))
    (1.5, None, '-inf')
    """
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return None
    return v if math.isfinite(v) else str(v)


@dataclass(frozen=True, repr=False)
class Design:
    """A certified design of the force loop over a stiffness interval.

    The design is *feasible* when some η of the scan over (0, η*) keeps every
    pole's damping ratio at or above ``zeta_min`` for every stiffness of the grid
    over the interval; then ``eta`` is the recommended η.  Otherwise ``eta`` is
    None, ``reason`` says why, and ``remedies`` gives, for b, the controller rate
    and the sensor's cut-off, each changed alone, the smallest value that makes the
    design feasible (:class:`Remedy`), or the range searched without one.

    Attributes
    ----------
    loop : ForceLoop
        The loop as implemented (m, b, λ, T, update timing, sensor).
    ke_min, ke_max : float
        The stiffness interval (N/m).
    zeta_min : float
        The damping every pole must keep at the recommended η.
    eta_star : float
        η* certified over the interval (:meth:`ForceLoop.eta_bound_over`): the loop
        is stable for every stiffness of the interval when 0 < η < η*.
    ke_worst : float
        The stiffness at which η* is reached.
    taylor : float
        The paper's Taylor bound (32), for comparison.
    feasible : bool
        Whether an η in (0, η*) keeps every pole's damping >= ``zeta_min`` over the
        interval (on the scan's 199 η and the interval's 34 stiffnesses).
    eta : float or None
        The recommended η: of the η that keep every pole's damping ratio >=
        ``zeta_min`` over the interval, the one that maximises the worst-case decay
        rate.  None when the design is not feasible.
    decay_rate : float
        Worst-case decay rate -ln(ρ)/λ (1/s) over the interval at ``eta``; nan
        without ``eta``.
    zeta : float
        Worst damping ratio over the poles and the interval at ``eta``; nan without
        ``eta``.
    zeta_best : float
        The best worst-case damping ratio of any scanned η (>= ``zeta`` where
        feasible; below ``zeta_min`` where not); nan when η* = 0.
    b_range : (float, float)
        The damping b (N s/m) for which the loop stays stable over the interval at
        the recommended η, the other parameters fixed; nan without ``eta``.
    ke_slowest, ke_fastest : float
        The stiffnesses of the interval with the slowest and the fastest decay at
        ``eta`` (the step responses are at these); nan without ``eta``.
    step_slowest, step_fastest : StepResponse or None
        The force step at those stiffnesses, from the exact discrete loop; None
        without ``eta``.
    eta_grid, decay_grid, zeta_grid : numpy.ndarray
        The candidate η scanned and their worst-case decay rate and damping (empty
        when η* = 0).
    reason : str or None
        Why the design is not feasible; None when it is.
    remedies : tuple of Remedy
        What would make an infeasible design feasible, one change at a time: a
        larger b, a faster rate, a faster sensor; empty when feasible.
    notes : tuple of str
        Remarks computed from the numbers (an infeasible damping and its remedies, a
        Taylor bound above η*).
    approach_speed : float or None
        The approach speed asked for (m/s), or None: the design then says nothing
        about the contact transition.
    approach_speed_limit : float or None
        With ``approach_speed``: the largest approach speed with no contact loss
        over the interval at the recommended η
        (:meth:`ForceLoop.approach_speed_limit`, > ``approach_speed`` for a
        feasible design); None otherwise.
    approach_ke : float or None
        The stiffness at which that limit is reached.
    impedance_search : tuple of dict
        With ``b_range`` (or ``m_range``): every (m, b) tried, with its design's
        feasibility, worst decay rate and (where computed) approach speed limit.
    """

    loop: ForceLoop
    ke_min: float
    ke_max: float
    zeta_min: float
    eta_star: float
    ke_worst: float
    taylor: float
    feasible: bool
    eta: float | None
    decay_rate: float
    zeta: float
    zeta_best: float
    b_range: tuple[float, float]
    ke_slowest: float
    ke_fastest: float
    step_slowest: StepResponse | None
    step_fastest: StepResponse | None
    eta_grid: np.ndarray = field(repr=False)
    decay_grid: np.ndarray = field(repr=False)
    zeta_grid: np.ndarray = field(repr=False)
    reason: str | None = None
    remedies: tuple[Remedy, ...] = ()
    notes: tuple[str, ...] = ()
    approach_speed: float | None = None
    approach_speed_limit: float | None = None
    approach_ke: float | None = None
    impedance_search: tuple = ()

    @property
    def zeta_met(self) -> bool:
        """Whether the damping ``zeta_min`` is met at the recommended η: ``feasible``."""
        return self.feasible

    def __repr__(self) -> str:
        head = f"Design(eta_star={self.eta_star:.4g}, "
        span = f"ke={self.ke_min:g}..{self.ke_max:g}"
        if self.eta is None:
            return f"{head}eta=None, {span}, feasible=False, zeta_best={self.zeta_best:.3f})"
        return (
            f"{head}eta={self.eta:.4g}, {span}, zeta={self.zeta:.3f}, feasible=True, "
            f"b_range=({self.b_range[0]:.4g}, {self.b_range[1]:.4g}))"
        )

    def as_dict(self) -> dict:
        """The numbers of the report as plain Python values (for JSON; nan is None)."""
        loop = self.loop

        def step(s: StepResponse | None):
            return (
                None
                if s is None
                else {
                    "overshoot_pct": json_number(s.overshoot),
                    "settling_s": json_number(s.settling),
                }
            )

        return {
            "loop": {
                "m": loop.m,
                "b": loop.b,
                "lam": loop.lam,
                "T": loop.T,
                "update": loop.update,
                "sensor_cutoff_hz": loop.sensor.cutoff_hz,
                "sensor_delay_samples": loop.sensor.delay_samples,
                "inner": loop.inner,
                "robot_mass": loop.robot_mass,
                "model_mass": loop.model_mass,
            },
            "ke_range": [self.ke_min, self.ke_max],
            "zeta_min": self.zeta_min,
            "eta_star": json_number(self.eta_star),
            "ke_worst": self.ke_worst,
            "taylor_bound": self.taylor,
            "feasible": self.feasible,
            "eta": json_number(self.eta),
            "decay_rate_per_s": json_number(self.decay_rate),
            "zeta": json_number(self.zeta),
            "zeta_best": json_number(self.zeta_best),
            "zeta_met": self.zeta_met,
            "b_range": [json_number(self.b_range[0]), json_number(self.b_range[1])],
            "ke_slowest": json_number(self.ke_slowest),
            "ke_fastest": json_number(self.ke_fastest),
            "step_slowest": step(self.step_slowest),
            "step_fastest": step(self.step_fastest),
            "reason": self.reason,
            "remedies": [r.as_dict() for r in self.remedies],
            "notes": list(self.notes),
            "approach_speed": json_number(self.approach_speed),
            "approach_speed_limit": json_number(self.approach_speed_limit),
            "approach_ke": json_number(self.approach_ke),
            "impedance_search": [
                {k: (json_number(v) if isinstance(v, float) else v) for k, v in row.items()}
                for row in self.impedance_search
            ],
        }

    def rows(self) -> list[tuple[str, str]]:
        """(quantity, value) rows of the report, formatted to 4 significant digits."""
        loop = self.loop
        rows = [
            (
                "loop",
                f"m = {loop.m:g} kg, b = {loop.b:g} N s/m, lam = {loop.lam:g} s, "
                f"T = {loop.T:g} s ({1 / loop.T:g} Hz), update {loop.update}",
            ),
            ("sensor", loop.sensor.describe()),
            (
                "inner loop",
                "ideal (command realised exactly)"
                if loop.inner == "ideal"
                else f"time-delay control (42) on {loop.robot_mass:g} kg, "
                f"model {loop.model_mass:g} kg",
            ),
            ("stiffness range", f"{self.ke_min:g} .. {self.ke_max:g} N/m"),
            (
                "exact eta* over the range",
                f"{self.eta_star:.4g} (worst at ke = {self.ke_worst:.4g} N/m)",
            ),
            (
                "Taylor bound (32)",
                f"{self.taylor:.4g}"
                + ("  (UNSAFE: above eta*)" if self.taylor > self.eta_star else ""),
            ),
        ]
        if self.eta_star > 0.0:
            rows.append(("stable eta range", f"0 < eta < {self.eta_star:.4g}"))
        if self.eta is None:
            if self.reason is not None and self.reason.startswith("no eta keeps contact"):
                rows.append(("recommended eta", "none: " + self.reason))
            elif self.eta_star == 0.0:
                rows.append(("recommended eta", "none: unstable for every eta"))
            else:
                rows.append(
                    (
                        "recommended eta",
                        f"none: no eta keeps damping >= {self.zeta_min:g} "
                        f"(the best worst case is {self.zeta_best:.3f})",
                    )
                )
            rows += [(f"feasible with {r.label}", r.describe()) for r in self.remedies]
            return rows
        if self.impedance_search:
            rows.append(
                ("impedance searched", f"{len(self.impedance_search)} (m, b) pairs: "
                 f"m = {loop.m:.4g} kg, b = {loop.b:.4g} N s/m chosen")
            )  # fmt: skip
        rows += [
            ("recommended eta", f"{self.eta:.4g}"),
            ("worst decay rate", f"{self.decay_rate:.4g} 1/s"),
            ("worst damping", f"{self.zeta:.3f} (required {self.zeta_min:g}: met)"),
            ("stable b range at eta", f"{self.b_range[0]:.4g} .. {self.b_range[1]:.4g} N s/m"),
        ]
        for label, ke, s in (
            ("slowest", self.ke_slowest, self.step_slowest),
            ("fastest", self.ke_fastest, self.step_fastest),
        ):
            rows.append(
                (
                    f"force step, {label} (ke = {ke:.4g})",
                    f"overshoot {s.overshoot:.3g} %, 2 % settling {s.settling:.4g} s",
                )
            )
        if self.approach_speed_limit is not None:
            rows.append(
                (
                    "approach speed limit",
                    f"{1e3 * self.approach_speed_limit:.4g} mm/s without contact loss "
                    f"(worst at ke = {self.approach_ke:.4g} N/m; asked "
                    f"{1e3 * self.approach_speed:.4g} mm/s)",
                )
            )
        return rows

    def _repr_markdown_(self) -> str:
        lines = ["| quantity | value |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in self.rows()]
        lines += [f"\n- {n}" for n in self.notes]
        return "\n".join(lines)

    def __str__(self) -> str:
        width = max(len(k) for k, _ in self.rows())
        out = [f"{k:<{width}}  {v}" for k, v in self.rows()]
        out += [f"note: {n}" for n in self.notes]
        return "\n".join(out)

    def plot(self, fig=None, *, ax=None):
        """Decay rate and damping over η (left) and the two force steps (right).

        As python-control's plots: draws into ``ax``, else into ``fig``, else into
        pyplot's current figure (``plt.gcf()``, so that ``plt.savefig`` and
        ``plt.show`` see it) when it has no axes or exactly two; a current figure with
        other axes is left alone and a new pyplot figure (10 x 3.8 in) is made.  Every
        curve (the worst decay rate and damping, ``zeta_min``, η and η*, the steps) is
        labelled and in a legend.

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            The figure to draw in, without axes (or with exactly two).
        ax : sequence of 2 matplotlib Axes, optional
            Where to draw, instead: the η scan (a twin axis is added for the damping)
            and the steps.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn in.

        Raises
        ------
        ValueError
            If ``ax`` is not two Axes, or ``fig`` has axes but not two.

        Examples
        --------
        >>> import matplotlib.pyplot as plt
        >>> fig = ForceLoop(50.0, 1571.0, 0.005).design(1e4, 1e5).plot()
        >>> fig is plt.gcf(), len(fig.axes)      # the two panels and the damping's twin
        (True, 3)
        >>> plt.close(fig)
        """
        fig, (ax1, ax2) = _figure_axes(ax, fig, 2, figsize=(10.0, 3.8))
        ax1.plot(self.eta_grid, self.decay_grid, label="worst decay rate (1/s)")
        ax1.set_xlabel("eta")
        ax1.set_ylabel("decay rate (1/s)")
        axz = ax1.twinx()
        axz.plot(self.eta_grid, self.zeta_grid, color="C1", label="worst damping")
        axz.axhline(self.zeta_min, color="C1", ls=":", lw=1, label=f"zeta_min = {self.zeta_min:g}")
        axz.set_ylabel("damping ratio")
        if self.eta is not None:
            ax1.axvline(self.eta, color="k", ls="--", lw=1, label=f"eta = {self.eta:.3g}")
        ax1.axvline(self.eta_star, color="r", lw=1, label=f"eta* = {self.eta_star:.3g}")
        # one legend for both y axes, on top of the twin (which is drawn over ax1)
        handles = ax1.get_lines() + axz.get_lines()
        axz.legend(handles, [h.get_label() for h in handles], loc="center right", fontsize=8)
        for label, ke, s in (
            ("slowest", self.ke_slowest, self.step_slowest),
            ("fastest", self.ke_fastest, self.step_fastest),
        ):
            if s is not None:
                ax2.plot(s.t, s.force, label=f"{label}: ke = {ke:.3g} N/m")
        ax2.axhspan(0.98, 1.02, color="0.9", label="+-2 % band")
        ax2.set_xlabel("t (s)")
        ax2.set_ylabel("force / step")
        if self.step_slowest is not None:
            ax2.legend(fontsize=8)
        else:
            ax2.set_title("no recommended eta: no force step", fontsize=9)
        return fig


def _figure_axes(ax, fig, n: int, figsize: tuple[float, float], **subplots):
    """:func:`fti_analysis._plotting.figure_axes`, side by side."""
    from .._plotting import figure_axes

    return figure_axes(ax, fig, n, figsize, stacked=False, layout="tight", **subplots)


def _worst(loop: ForceLoop, etas: np.ndarray, kes: np.ndarray, b=None):
    """Worst-case decay rate and damping over kes, for each η (shapes (len(etas),))."""
    mats = loop._matrices(etas[:, None], kes[None, :], b)
    z = np.linalg.eigvals(mats)
    rho = np.max(np.abs(z), axis=-1)
    with np.errstate(divide="ignore"):
        decay = -np.log(np.max(rho, axis=-1)) / loop.lam
    zeta = np.min(_min_damping_batch(z), axis=-1)
    return decay, zeta, rho


def _stable_over(loop: ForceLoop, eta: float, kes: np.ndarray, bs: np.ndarray) -> np.ndarray:
    mats = loop._matrices(np.array(eta), kes[None, :], bs[:, None])
    return np.all(_loopmap.spectral_radius_of(mats) < 1.0, axis=-1)


def _b_edge(loop, eta, kes, inside: float, outside: float) -> float:
    lo, hi = math.log(inside), math.log(outside)
    while abs(hi - lo) > 1e-9:
        mid = 0.5 * (lo + hi)
        if _stable_over(loop, eta, kes, np.array([math.exp(mid)]))[0]:
            lo = mid
        else:
            hi = mid
    return math.exp(lo)


def _b_range(loop: ForceLoop, eta: float, kes: np.ndarray) -> tuple[float, float]:
    bs = loop.b * np.logspace(-3, 3, _B_GRID)
    ok = _stable_over(loop, eta, kes, bs)
    i0 = _B_GRID // 2  # b itself
    lo_i = i0
    while lo_i > 0 and ok[lo_i - 1]:
        lo_i -= 1
    hi_i = i0
    while hi_i < _B_GRID - 1 and ok[hi_i + 1]:
        hi_i += 1
    b_lo = 0.0 if lo_i == 0 else _b_edge(loop, eta, kes, bs[lo_i], bs[lo_i - 1])
    b_hi = math.inf if hi_i == _B_GRID - 1 else _b_edge(loop, eta, kes, bs[hi_i], bs[hi_i + 1])
    return b_lo, b_hi


def _scan_grid(eta_star: float) -> np.ndarray:
    """The candidate η of the recommendation: 199 points of (0, min(η*, cap))."""
    return min(eta_star, _ETA_CAP) * np.arange(1, _ETA_GRID) / _ETA_GRID


def _ke_grid(lo: float, hi: float, ke_worst: float) -> np.ndarray:
    return np.unique(np.concatenate([np.geomspace(lo, hi, _KE_GRID), [ke_worst]]))


def _damped_on_grid(
    loop: ForceLoop, eta_star: float, ke_worst: float, lo: float, hi: float, zmin: float
) -> bool:
    """Whether an η of the design's grid over (0, ``eta_star``) keeps damping >= ``zmin``.

    The same η grid, stiffness grid and test as :func:`make_design`, checked first at
    the ends and the worst stiffness, then on every ``_KE_PRUNE``-th one: the worst
    damping over a subset is at least that over the whole grid, so an η below
    ``zmin`` there is out, and only the rest go on to the whole grid.
    """
    if eta_star == 0.0:
        return False
    cand, kes = _scan_grid(eta_star), _ke_grid(lo, hi, ke_worst)
    ends = np.unique([kes[0], kes[-1], ke_worst])
    for sub in (ends, np.unique(np.concatenate([kes[::_KE_PRUNE], ends])), kes):
        _, zeta, _ = _worst(loop, cand, sub)
        cand = cand[zeta >= zmin]
        if cand.size == 0:
            return False
    return True


def _is_feasible(loop: ForceLoop, lo: float, hi: float, zmin: float) -> bool:
    """Whether :func:`make_design` of ``loop`` is feasible, without the report.

    A loop whose period map overflows (far outside stability) is not feasible.
    """
    try:
        eta_star, ke_worst = loop.eta_bound_over(lo, hi)
        return _damped_on_grid(loop, eta_star, ke_worst, lo, hi, zmin)
    except ValueError:
        return False


def _is_feasible_on_grid(loop: ForceLoop, lo: float, hi: float, zmin: float) -> bool:
    """:func:`_is_feasible` with η* the smallest bound on the stiffness grid.

    The smallest :meth:`ForceLoop.eta_bound` of the design's 33 log-spaced
    stiffnesses in place of the certified :meth:`ForceLoop.eta_bound_over` (at least
    as large, and most often equal): the guide of the remedies' search, about ten
    times cheaper; the value found is then checked with :func:`_is_feasible`.
    """
    try:
        kes = np.geomspace(lo, hi, _KE_GRID)
        bounds = np.asarray(loop.eta_bound(kes))
        i = int(np.argmin(bounds))
        return _damped_on_grid(loop, float(bounds[i]), float(kes[i]), lo, hi, zmin)
    except ValueError:
        return False


def _scan_and_bisect(
    start: float, top: float, feasible: Callable[[float], bool]
) -> tuple[float | None, float, float]:
    """Up the grid start·2^k to ``top``, then the first feasible cell bisected.

    Returns (the smallest feasible x found or None, the largest infeasible x below it,
    the largest x tried); ``start`` is known to be infeasible.  ``feasible(x)`` builds
    the loop with ``make``: its ValueError (a loop outside the limits of the loop map)
    ends the search before that x.
    """
    lo, x = start, start
    while x < top:
        x = min(2.0 * x, top)
        try:
            now = feasible(x)
        except ValueError:  # from make(x): beyond the limits of the loop map
            return None, lo, lo
        if now:
            hi = x
            while hi / lo > 1.0 + _REMEDY_TOL:
                mid = math.sqrt(lo * hi)
                if feasible(mid):
                    hi = mid
                else:
                    lo = mid
            return hi, lo, x
        lo = x
    return None, top, top


def _smallest_feasible(
    make: Callable[[float], ForceLoop],
    start: float,
    span: float,
    guide: Callable[[ForceLoop], bool],
    exact: Callable[[ForceLoop], bool],
) -> tuple[float | None, float, ForceLoop | None]:
    """The smallest x > ``start`` with ``exact(make(x))``, searched as :class:`Remedy` says.

    The scan and the bisection follow the cheap ``guide``; the value it finds is then
    moved by factors (1 - tol) until ``exact`` holds there and not at value·(1 - tol)
    (most often at once: two exact calls).  Where that takes more than
    ``_POLISH_STEPS`` steps, the search is done again with ``exact`` alone from the
    last value it rejected.  Returns (x or None, the largest x tried, the loop at x).
    """
    top = start * span
    cache: dict[float, bool] = {}

    def ok(x: float) -> bool:
        if x not in cache:
            cache[x] = exact(make(x))
        return cache[x]

    value, _, tried = _scan_and_bisect(start, top, lambda x: guide(make(x)))
    if value is None:
        return None, tried, None
    v, rejected = value, start
    for _ in range(_POLISH_STEPS):
        if not ok(v):
            rejected, v = v, v / (1.0 - _REMEDY_TOL)
        elif v * (1.0 - _REMEDY_TOL) > start and ok(v * (1.0 - _REMEDY_TOL)):
            v = v * (1.0 - _REMEDY_TOL)
        else:
            return v, max(tried, v), make(v)
    value, _, tried = _scan_and_bisect(rejected, top, ok)
    return value, tried, None if value is None else make(value)


def _remedies(loop: ForceLoop, lo: float, hi: float, zmin: float) -> tuple[Remedy, ...]:
    """A larger b, a faster rate and a faster sensor, each alone: see :class:`Remedy`."""

    def same(**change) -> ForceLoop:
        args = {
            "m": loop.m,
            "b": loop.b,
            "lam": loop.lam,
            "T": loop.T,
            "update": loop.update,
            "sensor": loop.sensor,
            "inner": loop.inner,
        }
        if loop.inner != "ideal":
            args |= {"robot_mass": loop.robot_mass, "model_mass": loop.model_mass}
        changed = ForceLoop(**(args | change))
        changed._interval(lo, hi)  # the stiffness range within the loop map's limits
        return changed

    def guide(lp: ForceLoop) -> bool:
        return _is_feasible_on_grid(lp, lo, hi, zmin)

    def exact(lp: ForceLoop) -> bool:
        return _is_feasible(lp, lo, hi, zmin)

    makers = {
        "b": (loop.b, lambda b: same(b=b)),
        "rate_hz": (1.0 / loop.T, lambda r: same(T=1.0 / r, lam=loop.N / r)),
    }
    cut = loop.sensor.cutoff_hz
    if cut is not None:
        delay = loop.sensor.delay_samples
        makers["cutoff_hz"] = (cut, lambda f: same(sensor=Sensor(f, delay)))
    out = []
    for name, (now, make) in makers.items():
        value, top, at = _smallest_feasible(make, now, _REMEDY_SPAN[name], guide, exact)
        out.append(Remedy(name, now, value, (now, top), _REMEDY_TOL, at))
    if cut is None:
        out.append(Remedy("cutoff_hz", None, None, (math.nan, math.nan), _REMEDY_TOL))
    return tuple(out)


def _remedy_note(remedies: tuple[Remedy, ...]) -> str:
    parts = [f"{r.label}, {r.describe()}" for r in remedies]
    return (
        "what would make it feasible, one change at a time (the rest fixed; a faster "
        "rate scales T and lam together and keeps the sensor's delay in ticks; each "
        f"smallest value to {100 * _REMEDY_TOL:g} %): " + "; ".join(parts)
    )


def make_design(loop: ForceLoop, ke_min, ke_max, zeta_min, with_remedies: bool = True) -> Design:
    if np.ndim(zeta_min):
        raise TypeError(f"zeta_min must be a number, got {zeta_min!r}")
    zmin = positive_float("zeta_min", zeta_min)
    if zmin >= 1.0:
        raise ValueError(f"zeta_min must be below 1, got {zeta_min!r}")
    lo, hi = loop._interval(ke_min, ke_max)
    eta_star, ke_worst = loop.eta_bound_over(lo, hi)
    taylor = loop.taylor_bound()
    notes = []
    if taylor > eta_star > 0:
        notes.append(
            f"the Taylor bound (32), {taylor:.4g}, exceeds the exact eta* {eta_star:.4g} "
            f"by {100 * (taylor / eta_star - 1):.3g} %: it is not safe for this loop"
        )
    kes = _ke_grid(lo, hi, ke_worst)
    nan2 = (math.nan, math.nan)
    if eta_star == 0.0:
        reason = (
            f"the loop is unstable for every eta > 0 at ke = {ke_worst:.4g} N/m, the softest "
            f"such stiffness of the range {lo:g} .. {hi:g} N/m"
        )
        notes.append(f"{reason}; the Taylor bound (32), {taylor:.4g}, does not see this")
        remedies = _remedies(loop, lo, hi, zmin) if with_remedies else ()
        if with_remedies:
            notes.append(_remedy_note(remedies))
        empty = np.empty(0)
        return Design(
            loop, lo, hi, zmin, 0.0, ke_worst, taylor,
            feasible=False, eta=None, decay_rate=math.nan, zeta=math.nan,
            zeta_best=math.nan, b_range=nan2, ke_slowest=math.nan, ke_fastest=math.nan,
            step_slowest=None, step_fastest=None,
            eta_grid=empty, decay_grid=empty, zeta_grid=empty,
            reason=reason, remedies=remedies, notes=tuple(notes),
        )  # fmt: skip
    etas = _scan_grid(eta_star)
    decay, zeta, _ = _worst(loop, etas, kes)
    feas = zeta >= zmin
    if not np.any(feas):
        best = int(np.argmax(zeta))
        zeta_best = float(zeta[best])
        reason = (
            f"no eta in (0, {eta_star:.4g}) keeps every pole's damping >= {zmin:g} over the "
            f"range {lo:g} .. {hi:g} N/m: the best worst-case damping is {zeta_best:.3f}, at "
            f"eta = {etas[best]:.4g}"
        )
        notes.append(reason)
        remedies = _remedies(loop, lo, hi, zmin) if with_remedies else ()
        if with_remedies:
            notes.append(_remedy_note(remedies))
        return Design(
            loop, lo, hi, zmin, eta_star, ke_worst, taylor,
            feasible=False, eta=None, decay_rate=math.nan, zeta=math.nan,
            zeta_best=zeta_best, b_range=nan2, ke_slowest=math.nan, ke_fastest=math.nan,
            step_slowest=None, step_fastest=None,
            eta_grid=etas, decay_grid=decay, zeta_grid=zeta,
            reason=reason, remedies=remedies, notes=tuple(notes),
        )  # fmt: skip
    # the best feasible grid point, refined between its neighbours
    j = int(np.argmax(np.where(feas, decay, -np.inf)))
    fine = np.linspace(etas[max(j - 1, 0)], etas[min(j + 1, len(etas) - 1)], 2 * _ETA_REFINE + 1)
    d2, z2, _ = _worst(loop, fine, kes)
    ok2 = z2 >= zmin
    if np.any(ok2):
        k = int(np.argmax(np.where(ok2, d2, -np.inf)))
        eta, dec, zet = float(fine[k]), float(d2[k]), float(z2[k])
    else:
        eta, dec, zet = float(etas[j]), float(decay[j]), float(zeta[j])
    _, _, rho = _worst(loop, np.array([eta]), kes)
    ks, kf = float(kes[int(np.argmax(rho[0]))]), float(kes[int(np.argmin(rho[0]))])
    return Design(
        loop, lo, hi, zmin, eta_star, ke_worst, taylor,
        feasible=True, eta=eta, decay_rate=dec, zeta=zet,
        zeta_best=float(max(np.max(zeta), np.max(z2))), b_range=_b_range(loop, eta, kes),
        ke_slowest=ks, ke_fastest=kf,
        step_slowest=loop.step_response(eta, ks), step_fastest=loop.step_response(eta, kf),
        eta_grid=etas, decay_grid=decay, zeta_grid=zeta, notes=tuple(notes),
    )  # fmt: skip


# ---------------------------------------------------------------- approach and impedance
#: Feasible update rates, besides the recommended one, whose approach speed limit is
#: tried when the recommended one's is too low (spread over the feasible range).
_APPROACH_ETAS = 4
#: A faster rate or sensor for the approach is searched on value·2^k up to this
#: factor, then its first good cell is bisected this many times (a factor 2^(1/8)).
_APPROACH_SPAN = 16.0
_APPROACH_BISECT = 3
#: The impedance grid: b (and m) log-spaced over the ranges asked for.
_B_SEARCH = 7
_M_SEARCH = 5


def _same(loop: ForceLoop, **change) -> ForceLoop:
    args = {
        "m": loop.m, "b": loop.b, "lam": loop.lam, "T": loop.T, "update": loop.update,
        "sensor": loop.sensor, "inner": loop.inner,
    }  # fmt: skip
    if loop.inner != "ideal":
        args |= {"robot_mass": loop.robot_mass, "model_mass": loop.model_mass}
    return ForceLoop(**(args | change))


def _at_eta(d: Design, eta: float) -> Design:
    """The feasible design ``d`` with its recommendation moved to ``eta``."""
    from dataclasses import replace

    loop = d.loop
    kes = _ke_grid(d.ke_min, d.ke_max, d.ke_worst)
    dec, zet, rho = _worst(loop, np.array([eta]), kes)
    ks, kf = float(kes[int(np.argmax(rho[0]))]), float(kes[int(np.argmin(rho[0]))])
    return replace(
        d, eta=float(eta), decay_rate=float(dec[0]), zeta=float(zet[0]),
        b_range=_b_range(loop, eta, kes), ke_slowest=ks, ke_fastest=kf,
        step_slowest=loop.step_response(eta, ks), step_fastest=loop.step_response(eta, kf),
    )  # fmt: skip


def _approach_ok(d: Design, v: float, fd: float, thr: float, spread: bool = True):
    """(the design at the best η that keeps contact at v, or None; the limits tried).

    ``spread`` False: the recommended η alone is tried."""
    from ._approach import SpeedLimit, speed_limit_at

    loop, lo, hi = d.loop, d.ke_min, d.ke_max
    tried = []

    def limit(eta: float, ke_probe: float) -> SpeedLimit:
        # the limit at one stiffness bounds the one over the interval from above:
        # where it is already too low, the interval's search is not needed
        v1, why = speed_limit_at(loop, eta, ke_probe, fd, thr, 0.5, fd / loop.b)
        if not v1 > v:
            return SpeedLimit(v1, ke_probe, why, np.array([v1]), np.array([ke_probe]))
        return loop.approach_speed_limit(eta, lo, hi, fd=fd, contact_threshold=thr,
                                         full_output=True)  # fmt: skip

    lim = limit(d.eta, hi)
    tried.append((d.eta, lim))
    if lim.speed > v:
        return d, lim, tried
    if not spread:
        return None, None, tried
    ok = d.zeta_grid >= d.zeta_min
    etas, decay = d.eta_grid[ok], d.decay_grid[ok]
    if etas.size == 0:
        return None, None, tried
    picks = np.unique(np.quantile(np.arange(etas.size), np.linspace(0, 1, _APPROACH_ETAS))
                      .round().astype(int))  # fmt: skip
    good = []
    for i in picks:
        lim_i = limit(float(etas[i]), lim.ke)
        tried.append((float(etas[i]), lim_i))
        if lim_i.speed > v:
            good.append((float(decay[i]), float(etas[i]), lim_i))
    if not good:
        return None, None, tried
    _, eta, lim_b = max(good, key=lambda g: g[0])
    return _at_eta(d, eta), lim_b, tried


def _approach_remedies(loop, lo, hi, zmin, v, fd, thr, best_limit) -> tuple[Remedy, ...]:
    """A slower approach, a larger b, a faster rate, a faster sensor: each alone keeps contact.

    The slower approach is the largest limit found; the others are searched on
    value·2^k up to 16 times the present value (the design's recommended η alone
    tried at each, its limit at the interval's two ends as the guide), the first
    good cell bisected three times (to a factor 2^(1/8)); the value found is then
    checked over the whole interval (and moved up by steps of 2^(1/16) if needed).
    """
    from ._approach import speed_limit_at

    out = [Remedy("approach_speed", v, best_limit, (v, 0.0), 1e-9)]

    def design_of(lp: ForceLoop):
        try:
            d = make_design(lp, lo, hi, zmin)
        except ValueError:
            return None
        return d if d.feasible else None

    def guide(lp: ForceLoop) -> bool:
        # the limit at the interval's ends only (the worst stiffness is most often
        # the stiffest); the value found is checked over the interval below
        d = design_of(lp)
        if d is None:
            return False
        return all(
            speed_limit_at(lp, d.eta, k, fd, thr, 0.5, fd / lp.b)[0] > v for k in (hi, lo)
        )

    def good(lp: ForceLoop) -> bool:
        d = design_of(lp)
        return d is not None and _approach_ok(d, v, fd, thr, spread=False)[0] is not None

    makers = {
        "b": (loop.b, lambda b: _same(loop, b=b)),
        "rate_hz": (1.0 / loop.T, lambda r: _same(loop, T=1.0 / r, lam=loop.N / r)),
    }
    if loop.sensor.cutoff_hz is not None:
        delay = loop.sensor.delay_samples
        makers["cutoff_hz"] = (
            loop.sensor.cutoff_hz, lambda f: _same(loop, sensor=Sensor(f, delay))
        )
    for name, (now, make) in makers.items():
        lo_x, x, value = now, now, None
        while x < now * _APPROACH_SPAN:
            x = 2.0 * x
            try:
                lp = make(x)
            except ValueError:
                break
            if guide(lp):
                hi_x = x
                for _ in range(_APPROACH_BISECT):
                    mid = math.sqrt(lo_x * hi_x)
                    if guide(make(mid)):
                        hi_x = mid
                    else:
                        lo_x = mid
                # checked over the whole interval; a step of the last cell up if not
                step = math.sqrt(hi_x / lo_x)
                for _ in range(3):
                    if good(make(hi_x)):
                        value = hi_x
                        break
                    hi_x *= step
                break
            lo_x = x
        tol = 2.0 ** (1.0 / 2**_APPROACH_BISECT) - 1.0
        out.append(Remedy(name, now, value, (now, x), tol, None if value is None else make(value)))
    if loop.sensor.cutoff_hz is None:
        out.append(Remedy("cutoff_hz", None, None, (math.nan, math.nan), _REMEDY_TOL))
    return tuple(out)


def _with_approach(d: Design, v: float | None, fd: float, thr: float, remedies: bool = True):
    from dataclasses import replace

    if v is None:
        return d
    if not d.feasible:
        return replace(d, approach_speed=v)
    got, lim, tried = _approach_ok(d, v, fd, thr)
    if got is not None:
        return replace(got, approach_speed=v, approach_speed_limit=lim.speed,
                       approach_ke=lim.ke)  # fmt: skip
    best_eta, best = max(tried, key=lambda t: t[1].speed)
    reason = (
        f"no eta keeps contact at an approach speed of {1e3 * v:.4g} mm/s over "
        f"{d.ke_min:g} .. {d.ke_max:g} N/m: the largest approach speed limit of the damped "
        f"etas tried is {1e3 * best.speed:.4g} mm/s (eta = {best_eta:.4g}, worst at "
        f"ke = {best.ke:.4g} N/m)"
    )
    notes = list(d.notes) + [reason]
    rem = ()
    if remedies:
        rem = _approach_remedies(d.loop, d.ke_min, d.ke_max, d.zeta_min, v, fd, thr, best.speed)
        notes.append(
            "what would keep contact, one change at a time: "
            + "; ".join(f"{r.label}, {r.describe()}" for r in rem)
        )
    return replace(
        d, feasible=False, eta=None, decay_rate=math.nan, zeta=math.nan,
        b_range=(math.nan, math.nan), ke_slowest=math.nan, ke_fastest=math.nan,
        step_slowest=None, step_fastest=None, reason=reason, remedies=rem,
        notes=tuple(notes), approach_speed=v, approach_speed_limit=best.speed,
        approach_ke=best.ke,
    )  # fmt: skip


def _range(name: str, value, now: float) -> tuple[float, float] | None:
    if value is None:
        return None
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a pair (lo, hi), got {value!r}") from None
    lo, hi = positive_float(f"{name}[0]", lo), positive_float(f"{name}[1]", hi)
    if lo > hi:
        raise ValueError(f"{name} must have lo <= hi, got {value!r}")
    return lo, hi


def make_design_full(
    loop: ForceLoop, ke_min, ke_max, zeta_min, approach_speed, fd, thr, b_range, m_range
) -> Design:
    from ._approach import one_blas_thread

    return one_blas_thread(_make_design_full)(
        loop, ke_min, ke_max, zeta_min, approach_speed, fd, thr, b_range, m_range
    )


def _make_design_full(
    loop: ForceLoop, ke_min, ke_max, zeta_min, approach_speed, fd, thr, b_range, m_range
) -> Design:
    """:func:`make_design`, with the approach and the impedance search when asked for."""
    from dataclasses import replace

    from ._forceloop import check_speed

    v = None if approach_speed is None else check_speed("approach_speed", approach_speed)
    lo, hi = loop._interval(ke_min, ke_max)
    _, _, fd_, thr_, _, _ = loop._approach_args(0.0, lo, fd, thr, 0.5, None)
    br = _range("b_range", b_range, loop.b)
    mr = _range("m_range", m_range, loop.m)
    if br is None and mr is None:
        return _with_approach(make_design(loop, lo, hi, zeta_min), v, fd_, thr_)
    bs = np.geomspace(*br, _B_SEARCH) if br is not None else np.array([loop.b])
    ms = np.geomspace(*mr, _M_SEARCH) if mr is not None else np.array([loop.m])
    rows, cands = [], []
    for m in ms:
        for b in bs:
            row = {"m": float(m), "b": float(b), "feasible": False, "decay_rate": math.nan,
                   "eta": math.nan, "approach_speed_limit": math.nan}  # fmt: skip
            try:
                # the grid's own infeasible points need no remedies (the search is one)
                d = make_design(
                    _same(loop, m=float(m), b=float(b)), lo, hi, zeta_min, with_remedies=False
                )
            except ValueError as exc:
                row["error"] = str(exc)
                rows.append(row)
                continue
            row.update(feasible=d.feasible, decay_rate=d.decay_rate,
                       eta=math.nan if d.eta is None else d.eta)  # fmt: skip
            rows.append(row)
            if d.feasible:
                cands.append((d.decay_rate, len(rows) - 1, d))
    cands.sort(key=lambda c: -c[0])
    chosen = None
    # branch and bound: keeping contact can only move a design to a slower-decaying
    # eta, so a candidate's damping-only decay bounds what it can reach
    for decay, i, d in cands:
        if chosen is not None and not decay > chosen.decay_rate:
            break
        got = _with_approach(d, v, fd_, thr_, remedies=False)
        if v is not None:
            rows[i]["approach_speed_limit"] = got.approach_speed_limit
            rows[i]["eta_with_approach"] = math.nan if got.eta is None else got.eta
            rows[i]["decay_with_approach"] = got.decay_rate
        if got.feasible and (chosen is None or got.decay_rate > chosen.decay_rate):
            chosen = got
    search = tuple(rows)
    if chosen is not None:
        return replace(chosen, impedance_search=search)
    # nothing feasible: the present loop's report, with the search and its remedies
    base = make_design(loop, lo, hi, zeta_min)
    span = (f"b in {br[0]:g} .. {br[1]:g} N s/m" if br else "") + (
        (", " if br and mr else "") + (f"m in {mr[0]:g} .. {mr[1]:g} kg" if mr else "")
    )
    if not cands:
        reason = f"no impedance of the grid ({span}) keeps every pole's damping >= {zeta_min:g}"
        return replace(base, feasible=False, eta=None, reason=reason,
                       notes=base.notes + (reason,), impedance_search=search)  # fmt: skip
    best = max(cands, key=lambda c: c[0])[2]
    out = _with_approach(best, v, fd_, thr_)
    reason = f"over the impedance grid ({span}): " + (out.reason or "")
    return replace(out, reason=reason, impedance_search=search)
