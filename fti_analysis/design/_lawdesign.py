"""The design of any law's gain over a stiffness range: LawLoop.design and its LawDesign report."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import positive_float
from ._forceloop import StepResponse, _min_damping_batch

__all__ = ["LawDesign", "design_law"]

#: Gains tried on (0, γ*) (the same grid as ForceLoop.design's η), then refined around the
#: best of them on a grid this many times finer.
GAIN_GRID = 200
GAIN_REFINE = 40
#: Stiffnesses, log-spaced over the interval plus the bound's worst one.
KE_GRID = 33
#: Without any crossing (γ* = inf) the gain is searched in (0, this x the law's own]
#: (or x 1 for a law built with gain 0).
GAIN_CAP = 10.0


@dataclass(frozen=True)
class LawDesign:
    """The design of a law's gain for a stiffness range: ForceLoop.design's rule, any law.

    The recommended gain is, of the gains on (0, γ*) whose every pole keeps a
    damping ratio >= ``zeta_min`` at every stiffness of the range (33 log-spaced
    points and the bound's worst one), the one with the fastest worst-case decay;
    γ* is the certified bound over the range.  A law without a gain is assessed as
    it stands.

    Attributes
    ----------
    law : str
        The law's name.
    gain_name : str or None
        The gain designed (None for a law without one).
    ke_min, ke_max, zeta_min : float
        The request.
    gain_bound : float
        The gain's certified bound over the range (nan without a gain).
    ke_worst : float
        Where the bound is reached (nan without a gain).
    feasible : bool
        Whether some gain (or the law as it stands) meets ``zeta_min`` over the range.
    gain : float or None
        The recommended gain; None if infeasible or for a law without one.
    decay_rate : float
        Worst-case decay rate over the range at ``gain`` (1/s): -ln ρ per second, ρ
        the period map's spectral radius (nan if infeasible).
    zeta : float
        Worst-case damping ratio over the range at ``gain`` (the best found if
        infeasible).
    ke_limit : float
        The largest stiffness up to which the loop is stable at ``gain`` (N/m).
    step_worst : StepResponse or None
        The step of f_d at the stiffness of the range with the slowest decay.
    reason : str
        Why not, for an infeasible design ("" otherwise).
    """

    law: str
    gain_name: str | None
    ke_min: float
    ke_max: float
    zeta_min: float
    gain_bound: float
    ke_worst: float
    feasible: bool
    gain: float | None
    decay_rate: float
    zeta: float
    ke_limit: float
    step_worst: StepResponse | None
    reason: str = ""


def _worst(st, m0, g, gains: np.ndarray, period: float):
    """Worst-case decay (1/s), damping and radius over the stiffness batch, per gain."""
    t = gains / st.scale
    mats = m0[None] + t[:, None, None, None] * g[None, :, :, None] * st.r
    z = np.linalg.eigvals(mats)
    rho = np.max(np.abs(z), axis=-1)
    with np.errstate(divide="ignore"):
        decay = -np.log(np.max(rho, axis=-1)) / period
    zeta = np.min(_min_damping_batch(z), axis=-1)
    return decay, zeta, rho


def design_law(loop, ke_min: float, ke_max: float, zeta_min: float) -> LawDesign:
    """The :class:`LawDesign` of ``loop``'s law over [ke_min, ke_max] (see the class)."""
    from ._lawloop import _interval

    lo, hi = _interval(ke_min, ke_max)
    lo, hi = loop._ke_named("ke_min", lo), loop._ke_named("ke_max", hi)
    if np.ndim(zeta_min):
        raise TypeError(f"zeta_min must be a number, got {zeta_min!r}")
    zmin = positive_float("zeta_min", zeta_min)
    if not zmin < 1.0:
        raise ValueError(f"zeta_min must be below 1, got {zeta_min!r}")
    st, law = loop._st, loop.law
    period = st.N * loop.T
    kes = np.geomspace(lo, hi, KE_GRID)
    if law.gain_name is None:
        z = np.linalg.eigvals(st.period_matrix_at(law, kes))
        rho = np.max(np.abs(z), axis=-1)
        zeta = float(np.min(_min_damping_batch(z)))
        stable = bool(np.all(rho < 1.0))
        ok = stable and zeta >= zmin
        with np.errstate(divide="ignore"):
            decay = float(-np.log(np.max(rho)) / period)
        reason = "" if ok else (
            f"the {law.name} law is unstable on the range" if not stable else
            f"its worst damping over the range is {zeta:.3f} < {zmin:g}"
        )  # fmt: skip
        ks = float(kes[int(np.argmax(rho))])
        return LawDesign(
            law.name, None, lo, hi, zmin, math.nan, math.nan, ok, None,
            decay if ok else math.nan, zeta, loop.ke_limit(),
            loop.step_response(ks) if stable else None, reason,
        )  # fmt: skip
    bound, ke_worst = loop.gain_bound_over(lo, hi)
    kes = np.unique(np.concatenate([kes, [ke_worst]]))
    m0, g = st.period_maps(None, kes)
    if bound == 0.0:
        return LawDesign(
            law.name, law.gain_name, lo, hi, zmin, bound, ke_worst, False, None, math.nan,
            math.nan, 0.0, None,
            f"the loop is unstable for every {law.gain_name} > 0 at ke = {ke_worst:.4g} N/m",
        )  # fmt: skip
    top = bound if math.isfinite(bound) else GAIN_CAP * st.scale
    gains = top * np.arange(1, GAIN_GRID) / GAIN_GRID
    decay, zeta, _ = _worst(st, m0, g, gains, period)
    feas = zeta >= zmin
    if not np.any(feas):
        best = int(np.argmax(zeta))
        return LawDesign(
            law.name, law.gain_name, lo, hi, zmin, bound, ke_worst, False, None, math.nan,
            float(zeta[best]), loop.ke_limit(gain=float(gains[best])), None,
            f"no {law.gain_name} in (0, {bound:.4g}) keeps every pole's damping >= {zmin:g} "
            f"over {lo:g} .. {hi:g} N/m: the best worst-case damping is {float(zeta[best]):.3f}",
        )  # fmt: skip
    j = int(np.argmax(np.where(feas, decay, -np.inf)))
    fine = np.linspace(gains[max(j - 1, 0)], gains[min(j + 1, len(gains) - 1)],
                       2 * GAIN_REFINE + 1)  # fmt: skip
    d2, z2, _ = _worst(st, m0, g, fine, period)
    ok2 = z2 >= zmin
    if np.any(ok2):
        k = int(np.argmax(np.where(ok2, d2, -np.inf)))
        gain, dec, zet = float(fine[k]), float(d2[k]), float(z2[k])
    else:
        gain, dec, zet = float(gains[j]), float(decay[j]), float(zeta[j])
    _, _, rho = _worst(st, m0, g, np.array([gain]), period)
    ks = float(kes[int(np.argmax(rho[0]))])
    return LawDesign(
        law.name, law.gain_name, lo, hi, zmin, bound, ke_worst, True, gain, dec, zet,
        loop.ke_limit(gain=gain), loop.step_response(ks, gain=gain),
    )  # fmt: skip
