"""Roots of the quasi-polynomial (28) in a rectangle, with an argument-principle certificate.

Mechanism behind :func:`fti_analysis.stability.quasipolynomial_roots`.  Works in
samples: s = λ s_phys, β = bλ/m, κ = k_e λ²/m, and on the entire function

    F(s) = e^{s} Q(s) = P(s) (e^{s} - 1) + κη,    P(s) = s² + βs + κ,

which has the zeros of Q(s) = P(s)(1 - e^{-s}) + κη e^{-s} (Eq. (28) multiplied
by (1 - e^{-λs}) λ²/m and written in samples) and no others, because e^{s} never
vanishes.  Unlike Q, F does not overflow on the left of the plane, where e^{-s}
is huge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

__all__: list[str] = []

#: Distance (in samples⁻¹) between the proven root-free bounds and the contour's
#: vertical edges, so that |F| is bounded away from zero on them.
EDGE_MARGIN = 1.0
#: Newton's method: iterations and relative step at which a root counts as polished.
NEWTON_ITER = 60
NEWTON_RTOL = 1e-15
#: Two polished roots closer than this (relative to 1 + |s|) are the same root.
DEDUP_RTOL = 1e-8
#: Largest number of contour points before the refinement gives up.
MAX_CONTOUR_POINTS = 400_000


def F(s, beta, kappa, eta):
    """e^{s} Q(s) = P(s) expm1(s) + κη."""
    return (s * s + beta * s + kappa) * np.expm1(s) + kappa * eta


def dF(s, beta, kappa, eta):
    """F'(s) = P'(s) expm1(s) + P(s) e^{s}."""
    return (2 * s + beta) * np.expm1(s) + (s * s + beta * s + kappa) * np.exp(s)


def residual(s, beta, kappa, eta):
    """|F(s)| relative to the size of its terms: |F| / ((|s|² + β|s| + κ)(|e^s| + 1) + κη)."""
    a = np.abs(s)
    p = a * a + beta * a + kappa
    return np.abs(F(s, beta, kappa, eta)) / (p * (np.exp(s.real) + 1.0) + kappa * eta)


def _lipschitz(za, zb, beta, kappa):
    """Upper bound of |F'| on the segment [za, zb] (|s| and Re s peak at an endpoint)."""
    r = np.maximum(np.abs(za), np.abs(zb))
    es = np.exp(np.maximum(za.real, zb.real))
    return (2 * r + beta) * (es + 1.0) + (r * r + beta * r + kappa) * es


def real_part_bounds(beta: float, kappa: float, eta: float) -> tuple[float, float]:
    """(σ_lo, σ_hi) with σ_lo <= Re s <= σ_hi for every zero of F.

    Let r_min, r_max be the smallest and largest real parts of the roots of P.  A
    zero with σ = Re s < min(r_min, 0) has |P(s)| >= (r_min - σ)² and |e^s - 1| >=
    1 - e^σ, so (r_min - σ)² (1 - e^σ) <= κη; the left side grows without bound as σ
    decreases, hence σ >= σ_lo, its root.  Likewise for σ > max(r_max, 0):
    (σ - r_max)² (e^σ - 1) <= κη gives σ <= σ_hi.  With η = 0 the bounds are the
    roots of P and the chain s = j2πn on the imaginary axis.
    """
    roots = np.roots([1.0, beta, kappa])
    r_min, r_max = float(np.min(roots.real)), float(np.max(roots.real))
    c = kappa * eta
    lo_edge = min(r_min, 0.0)
    hi_edge = max(r_max, 0.0)
    if c == 0:
        return lo_edge, hi_edge

    def f_lo(sig):
        return (r_min - sig) ** 2 * (-np.expm1(sig)) - c

    def f_hi(sig):
        return (sig - r_max) ** 2 * np.expm1(sig) - c

    step = 1.0
    a = lo_edge - step
    while f_lo(a) < 0:
        step *= 2
        a = lo_edge - step
    sig_lo = brentq(f_lo, a, lo_edge, xtol=1e-14, rtol=1e-14)
    step = 1.0
    bnd = hi_edge + step
    while f_hi(bnd) < 0:
        step *= 2
        bnd = hi_edge + step
    sig_hi = brentq(f_hi, hi_edge, bnd, xtol=1e-14, rtol=1e-14)
    return float(sig_lo), float(sig_hi)


@dataclass(frozen=True)
class Winding:
    """Result of the certified argument-principle count."""

    count: int
    phase: float
    points: int


def winding_number(vertices, beta, kappa, eta, initial_step=0.25) -> Winding:
    """Zeros of F inside the closed polygon ``vertices`` (counter-clockwise), certified.

    Each edge is sampled and refined until every segment [za, zb] satisfies
    L·|zb - za| < max(|F(za)|, |F(zb)|), L a bound of |F'| on the segment.  Then
    F(segment) lies in a disc around F(za) (or F(zb)) that excludes 0, so F has no
    zero on the segment and the change of arg F along it is the principal value of
    arg(F(zb)/F(za)), of modulus < π/2.  The sum over the contour divided by 2π is
    the number of zeros inside (argument principle).  Raises RuntimeError when the
    refinement exceeds MAX_CONTOUR_POINTS (a zero on or very near the contour).
    """
    vertices = np.asarray(vertices, complex)
    total_phase = 0.0
    total_points = 0
    for za, zb in zip(vertices, np.roll(vertices, -1), strict=True):
        n0 = max(2, int(np.ceil(abs(zb - za) / initial_step)) + 1)
        pts = za + (zb - za) * np.linspace(0.0, 1.0, n0)
        vals = F(pts, beta, kappa, eta)
        while True:
            a, b = pts[:-1], pts[1:]
            ok = _lipschitz(a, b, beta, kappa) * np.abs(b - a) < np.maximum(
                np.abs(vals[:-1]), np.abs(vals[1:])
            )
            if np.all(ok):
                break
            if pts.size > MAX_CONTOUR_POINTS:
                raise RuntimeError(
                    "argument-principle refinement did not converge: a root lies on or "
                    "very near the contour"
                )
            bad = np.flatnonzero(~ok)
            mids = 0.5 * (a[bad] + b[bad])
            pts = np.insert(pts, bad + 1, mids)
            vals = np.insert(vals, bad + 1, F(mids, beta, kappa, eta))
        total_phase += float(np.sum(np.angle(vals[1:] / vals[:-1])))
        total_points += pts.size
    count = total_phase / (2 * np.pi)
    rounded = int(round(count))
    if abs(count - rounded) > 1e-6:  # pragma: no cover - guaranteed by the refinement
        raise RuntimeError(f"winding number {count} is not an integer")
    return Winding(count=rounded, phase=total_phase, points=total_points)


def newton(s0, beta, kappa, eta):
    """Vectorised Newton iteration on F from the starting points ``s0``."""
    s = np.array(s0, complex, copy=True)
    for _ in range(NEWTON_ITER):
        with np.errstate(all="ignore"):
            step = F(s, beta, kappa, eta) / dF(s, beta, kappa, eta)
        step = np.where(np.isfinite(step), step, 0.0)
        s = s - step
        if np.all(np.abs(step) <= NEWTON_RTOL * (1.0 + np.abs(s))):
            break
    return s


def initial_guesses(beta, kappa, eta, n_chain):
    """Starting points: the chains near j2πn and the low-frequency roots.

    Chain n: F = 0 reads e^s - 1 = -κη/P(s), so s = j2πn + log(1 - κη/P(s)), iterated
    from j2πn (for large |n| the correction is ≈ κη/(2πn)², Re > 0).  Low frequency:
    the roots of the Taylor cubic (29), s³ + βs² + κ(1 - η)s + κη, and of the Padé
    (1,1) cubic s³ + βs² + κ(1 - η/2)s + κη (e^{-s} ≈ (1 - s/2)/(1 + s/2)).
    """
    n = np.arange(-n_chain, n_chain + 1)
    s = 2j * np.pi * n
    for _ in range(6):
        with np.errstate(all="ignore"):
            s = 2j * np.pi * n + np.log(1.0 - kappa * eta / (s * s + beta * s + kappa))
    s = np.where(np.isfinite(s), s, 2j * np.pi * n)
    low = np.concatenate(
        [
            np.roots([1.0, beta, kappa * (1 - eta), kappa * eta]),
            np.roots([1.0, beta, kappa * (1 - eta / 2), kappa * eta]),
            np.roots([1.0, beta, kappa]),
        ]
    )
    return np.concatenate([s, low])


def dedupe(roots):
    """Merge roots closer than DEDUP_RTOL (1 + |s|)."""
    kept: list[complex] = []
    for r in roots[np.argsort(-roots.real, kind="stable")]:
        if all(abs(r - k) > DEDUP_RTOL * (1 + abs(r)) for k in kept):
            kept.append(r)
    return np.array(kept, complex)


@dataclass(frozen=True)
class RootSet:
    """Zeros of F in the rectangle sig_lo < Re s < sig_hi, |Im s| < height (samples)."""

    roots: np.ndarray
    count: int
    sig_lo: float
    sig_hi: float
    height: float
    max_residual: float
    points: int


#: Largest accepted relative residual of a polished root.
RESIDUAL_TOL = 1e-10


def find_roots(beta: float, kappa: float, eta: float, band: float) -> RootSet:
    """All zeros of F with |Im s| <= band (samples), certified by the argument principle.

    The rectangle's vertical edges sit EDGE_MARGIN outside the proven bounds of
    :func:`real_part_bounds`, so no zero lies outside it in Re; its horizontal edges
    sit half-way between the chains s ≈ j2πn, at height 2π(n_b + 1/2) >= band, moved
    up by π/8 at a time if a zero lies too near them.  Roots come from Newton's
    method started at :func:`initial_guesses`, then at a grid over the rectangle if
    their number falls short of the certified count.
    """
    sig_lo, sig_hi = real_part_bounds(beta, kappa, eta)
    left, right = sig_lo - EDGE_MARGIN, sig_hi + EDGE_MARGIN
    n_b = max(0, int(np.ceil(band / (2 * np.pi) - 0.5)))
    height = 2 * np.pi * (n_b + 0.5)
    wind = None
    for _attempt in range(8):
        verts = [left - 1j * height, right - 1j * height, right + 1j * height, left + 1j * height]
        try:
            wind = winding_number(verts, beta, kappa, eta)
            break
        except RuntimeError:
            height += np.pi / 8
    if wind is None:
        raise RuntimeError("no root-free contour found near the requested band")

    def inside(r):
        return (r.real > left) & (r.real < right) & (np.abs(r.imag) < height)

    def polish(starts):
        r = newton(starts, beta, kappa, eta)
        good = np.isfinite(r) & inside(r)
        r = r[good]
        return r[residual(r, beta, kappa, eta) < RESIDUAL_TOL]

    roots = dedupe(polish(initial_guesses(beta, kappa, eta, int(height // (2 * np.pi)) + 1)))
    if roots.size != wind.count:
        xs = np.arange(left + 0.25, right, 0.5)
        ys = np.arange(-height + 0.25, height, 0.5)
        grid = (xs[None, :] + 1j * ys[:, None]).ravel()
        roots = dedupe(np.concatenate([roots, polish(grid)]))
    if roots.size != wind.count:
        raise RuntimeError(
            f"found {roots.size} roots but the argument principle counts {wind.count}"
        )
    res = float(np.max(residual(roots, beta, kappa, eta))) if roots.size else 0.0
    return RootSet(
        roots=roots,
        count=wind.count,
        sig_lo=left,
        sig_hi=right,
        height=height,
        max_residual=res,
        points=wind.points,
    )
