"""Design: the certified η/b report of :meth:`ForceLoop.design`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import positive_float
from . import _loopmap
from ._forceloop import ForceLoop, StepResponse, _min_damping

__all__ = ["Design"]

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


@dataclass(frozen=True, repr=False)
class Design:
    """A certified design of the force loop over a stiffness interval.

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
    eta : float or None
        The recommended η: the one that maximises the worst-case decay rate over
        the interval while every pole keeps a damping ratio >= ``zeta_min``; if no
        η in (0, η*) meets the damping, the one with the best worst-case decay, and
        ``zeta_met`` is False.  None when η* = 0.
    decay_rate : float
        Worst-case decay rate -ln(ρ)/λ (1/s) over the interval at ``eta``.
    zeta : float
        Worst damping ratio over the poles and the interval at ``eta``.
    zeta_met : bool
        Whether ``zeta >= zeta_min``.
    b_range : (float, float)
        The damping b (N s/m) for which the loop stays stable over the interval at
        the recommended η, the other parameters fixed.
    ke_slowest, ke_fastest : float
        The stiffnesses of the interval with the slowest and the fastest decay at
        ``eta`` (the step responses are at these).
    step_slowest, step_fastest : StepResponse
        The force step at those stiffnesses, from the exact discrete loop.
    eta_grid, decay_grid, zeta_grid : numpy.ndarray
        The candidate η scanned and their worst-case decay rate and damping.
    notes : tuple of str
        Remarks computed from the numbers (an infeasible damping, a Taylor bound
        above η*).
    """

    loop: ForceLoop
    ke_min: float
    ke_max: float
    zeta_min: float
    eta_star: float
    ke_worst: float
    taylor: float
    eta: float | None
    decay_rate: float
    zeta: float
    zeta_met: bool
    b_range: tuple[float, float]
    ke_slowest: float
    ke_fastest: float
    step_slowest: StepResponse | None
    step_fastest: StepResponse | None
    eta_grid: np.ndarray = field(repr=False)
    decay_grid: np.ndarray = field(repr=False)
    zeta_grid: np.ndarray = field(repr=False)
    notes: tuple[str, ...] = ()

    def __repr__(self) -> str:
        eta = "None" if self.eta is None else f"{self.eta:.4g}"
        return (
            f"Design(eta_star={self.eta_star:.4g}, eta={eta}, ke={self.ke_min:g}..{self.ke_max:g}, "
            f"zeta={self.zeta:.3f}, zeta_met={self.zeta_met}, "
            f"b_range=({self.b_range[0]:.4g}, {self.b_range[1]:.4g}))"
        )

    def as_dict(self) -> dict:
        """The numbers of the report as plain Python values (for JSON)."""
        loop = self.loop

        def num(v):
            return None if v is None else (v if math.isfinite(v) else str(v))

        def step(s: StepResponse | None):
            return (
                None
                if s is None
                else {"overshoot_pct": num(s.overshoot), "settling_s": num(s.settling)}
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
            "eta_star": num(self.eta_star),
            "ke_worst": self.ke_worst,
            "taylor_bound": self.taylor,
            "eta": num(self.eta),
            "decay_rate_per_s": num(self.decay_rate),
            "zeta": num(self.zeta),
            "zeta_met": self.zeta_met,
            "b_range": [num(self.b_range[0]), num(self.b_range[1])],
            "ke_slowest": self.ke_slowest,
            "ke_fastest": self.ke_fastest,
            "step_slowest": step(self.step_slowest),
            "step_fastest": step(self.step_fastest),
            "notes": list(self.notes),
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
        if self.eta is None:
            rows.append(("recommended eta", "none: unstable for every eta"))
            return rows
        rows += [
            ("stable eta range", f"0 < eta < {self.eta_star:.4g}"),
            ("recommended eta", f"{self.eta:.4g}"),
            ("worst decay rate", f"{self.decay_rate:.4g} 1/s"),
            (
                "worst damping",
                f"{self.zeta:.3f} (required {self.zeta_min:g}: "
                + ("met)" if self.zeta_met else "NOT met)"),
            ),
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

    def plot(self, fig=None):
        """Decay rate and damping over η (left) and the two force steps (right).

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            The figure to draw in; default a new 10 x 3.8 in figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(10, 3.8))
        ax1, ax2 = fig.subplots(1, 2)
        ax1.plot(self.eta_grid, self.decay_grid, label="worst decay rate (1/s)")
        ax1.set_xlabel("eta")
        ax1.set_ylabel("decay rate (1/s)")
        axz = ax1.twinx()
        axz.plot(self.eta_grid, self.zeta_grid, color="C1", label="worst damping")
        axz.axhline(self.zeta_min, color="C1", ls=":", lw=1)
        axz.set_ylabel("damping ratio")
        if self.eta is not None:
            ax1.axvline(self.eta, color="k", ls="--", lw=1, label=f"eta = {self.eta:.3g}")
        ax1.axvline(self.eta_star, color="r", lw=1, label=f"eta* = {self.eta_star:.3g}")
        ax1.legend(loc="center right", fontsize=8)
        for label, ke, s in (
            ("slowest", self.ke_slowest, self.step_slowest),
            ("fastest", self.ke_fastest, self.step_fastest),
        ):
            if s is not None:
                ax2.plot(s.t, s.force, label=f"{label}: ke = {ke:.3g} N/m")
        ax2.axhspan(0.98, 1.02, color="0.9")
        ax2.set_xlabel("t (s)")
        ax2.set_ylabel("force / step")
        ax2.legend(fontsize=8)
        fig.tight_layout()
        return fig


def _worst(loop: ForceLoop, etas: np.ndarray, kes: np.ndarray, b=None):
    """Worst-case decay rate and damping over kes, for each η (shapes (len(etas),))."""
    mats = loop._matrices(etas[:, None], kes[None, :], b)
    z = np.linalg.eigvals(mats)
    rho = np.max(np.abs(z), axis=-1)
    with np.errstate(divide="ignore"):
        decay = -np.log(np.max(rho, axis=-1)) / loop.lam
    zeta = np.min(_min_damping(z), axis=-1)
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


def make_design(loop: ForceLoop, ke_min, ke_max, zeta_min) -> Design:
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
    kes = np.unique(np.concatenate([np.geomspace(lo, hi, _KE_GRID), [ke_worst]]))
    empty = np.empty(0)
    if eta_star == 0.0:
        notes.append(
            f"the loop is unstable for every eta > 0 at ke = {ke_worst:.4g} N/m, the softest "
            f"such stiffness of the range {lo:g} .. {hi:g}; the Taylor bound (32), "
            f"{taylor:.4g}, does not see this"
        )
        return Design(
            loop,
            lo,
            hi,
            zmin,
            0.0,
            ke_worst,
            taylor,
            None,
            math.nan,
            math.nan,
            False,
            (math.nan, math.nan),
            ke_worst,
            ke_worst,
            None,
            None,
            empty,
            empty,
            empty,
            tuple(notes),
        )
    top = min(eta_star, _ETA_CAP)
    etas = top * np.arange(1, _ETA_GRID) / _ETA_GRID
    decay, zeta, _ = _worst(loop, etas, kes)

    def pick(d, z):
        feas = z >= zmin
        if np.any(feas):
            return int(np.argmax(np.where(feas, d, -np.inf))), True
        return int(np.argmax(d)), False

    j, met = pick(decay, zeta)
    # refine between the neighbours of the best grid value
    a = etas[max(j - 1, 0)]
    b = etas[min(j + 1, len(etas) - 1)]
    fine = np.linspace(a, b, 2 * _ETA_REFINE + 1)
    d2, z2, _ = _worst(loop, fine, kes)
    k, met2 = pick(d2, z2)
    if met2 or not met:
        eta, dec, zet, met = float(fine[k]), float(d2[k]), float(z2[k]), met2 or met
    else:
        eta, dec, zet = float(etas[j]), float(decay[j]), float(zeta[j])
    if not met:
        best = int(np.argmax(zeta))
        notes.append(
            f"no eta in (0, {eta_star:.4g}) keeps every pole's damping >= {zmin:g} over the "
            f"range: the best worst-case damping is {zeta[best]:.3f} at eta = {etas[best]:.4g}; "
            "the recommendation maximises the decay rate alone"
        )
    _, _, rho = _worst(loop, np.array([eta]), kes)
    ks, kf = float(kes[int(np.argmax(rho[0]))]), float(kes[int(np.argmin(rho[0]))])
    steps = []
    for ke in (ks, kf):
        steps.append(loop.step_response(eta, ke))
    b_rng = _b_range(loop, eta, kes)
    return Design(
        loop,
        lo,
        hi,
        zmin,
        eta_star,
        ke_worst,
        taylor,
        eta,
        dec,
        zet,
        met,
        b_rng,
        ks,
        kf,
        steps[0],
        steps[1],
        etas,
        decay,
        zeta,
        tuple(notes),
    )
