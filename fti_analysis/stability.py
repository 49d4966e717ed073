"""Stability bounds of the adaptive law (17): the paper's Taylor bound (32) and exact ones.

Three exact models of the force loop in contact with the flat wall of Eq. (15),
none of which uses the Taylor step e^{-λs} ≈ 1 - λs of (29):

* the quasi-polynomial (28) taken literally as a delay equation
  (:func:`quasipolynomial_roots`);
* ``"sampled"``: the impedance (16) acts in continuous time, Ω is updated at the
  samples t_k = kλ by (17) from f_e(t_{k-1}) and held (:func:`closed_loop_poles`);
* ``"digital"``: the impedance law (41) is also evaluated only at t_k and its
  acceleration command is held (a 200 Hz controller), with the same Ω update.

The poles of both discrete models depend only on η and the dimensionless groups
β = bλ/m and κ = k_e λ²/m (time measured in samples), hence
:func:`stability_chart` over (β, κ).  The closed forms are accurate for β in
:data:`BETA_RANGE` and κ in :data:`KAPPA_RANGE` (1e-8 <= β <= 1e8,
1e-12 <= κ <= 1e8, measured against 80-digit arithmetic, see ``_sampled``); the
functions of the discrete models (and :func:`stable_periods` at the ends of its λ
range) raise ValueError outside them, naming the group and the parameters, and
:func:`quasipolynomial_roots` outside the narrower :data:`QP_BETA_RANGE`,
:data:`QP_KAPPA_RANGE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import _quasipoly, _sampled
from ._validation import (
    as_count,
    as_finite,
    as_nonnegative,
    as_positive,
    broadcast_named,
    nonnegative_float,
    positive_float,
    scalar_or_array,
)

__all__ = [
    "MAX_BAND_BRANCHES",
    "taylor_eta_bound",
    "MODELS",
    "BETA_RANGE",
    "KAPPA_RANGE",
    "QP_BETA_RANGE",
    "QP_KAPPA_RANGE",
    "ZETA_OSCILLATORY",
    "min_damping_ratio",
    "closed_loop_poles",
    "spectral_radius",
    "exact_eta_bound",
    "stability_chart",
    "StabilityChart",
    "stability_verdict",
    "loop_transfer",
    "stable_periods",
    "StablePeriods",
    "quasipolynomial_roots",
    "QuasiPolynomialRoots",
    "chain_root_estimate",
]

#: The most root branches (bands of height 2 pi / lam) :func:`quasipolynomial_roots`
#: searches: the default band is 10 of them; 1000 take seconds, 8000 took 22 s.
MAX_BAND_BRANCHES = 1000

#: The discrete-time models of the loop: see the module docstring.
MODELS = _sampled.MODELS

#: Accepted range of β = bλ/m: the closed forms are accurate on it (η* to 3.4e-8
#: relative, poles to 1.6e-8) -- how it was measured is in ``_sampled.BETA_RANGE``.
BETA_RANGE = _sampled.BETA_RANGE
#: Accepted range of κ = k_e λ²/m, measured as :data:`BETA_RANGE`.
KAPPA_RANGE = _sampled.KAPPA_RANGE

#: :func:`quasipolynomial_roots` accepts β and κ in these narrower ranges, set by its
#: cost: the contour and the fallback Newton grid grow with the strip width
#: ≈ β + sqrt(κη) (samples⁻¹).  Measured on a decade grid β in [1e-8, 1e4] x κ in
#: [1e-12, 1e8] x η in {0, 1e-8, 1e-3, 0.3, 1, 3}, default band: every call inside
#: returns (or raises RuntimeError) within 25 s on one core, most within 0.1 s
#: (the slow ones have κη >~ 1e5);
#: β = 1e4 takes > 30 s where the fallback grid is needed, and at β = 1e8 the contour
#: alone would need ~1e9 points (> 10 GB); κ = 1e7 with η >= 1 takes > 30 s.
QP_BETA_RANGE = (BETA_RANGE[0], 1e3)
QP_KAPPA_RANGE = (KAPPA_RANGE[0], 1e6)

#: The one damping threshold of the package: a stable loop is "oscillatory" when one of
#: its poles, mapped to s = ln(z)/λ, has a damping ratio ζ = -Re s/|s| below this, and
#: a design meets "not oscillatory" when every pole keeps ζ >= it.  It is the default
#: ``zeta_min`` of :func:`stability_verdict`, :func:`fti_analysis.closed_loop.loop_verdict`,
#: :meth:`fti_analysis.design.ForceLoop.design` and the explorer
#: (:func:`fti_analysis.explore.evaluate`, :class:`~fti_analysis.explore.Explorer`).
#:
#: ζ = 0.2 is a step-response overshoot of about 53 % for a second-order mode, and a
#: negative real pole z = -r (sample-to-sample ringing, "chattering") gets ζ < 0.2 for
#: r > 0.53.  Why 0.2 and not 0.3 (which the explorer and the design used before): it
#: separates what the paper calls oscillatory from what it calls good in every model
#: here (the least damping over each figure's stiffness schedule).  That of the
#: paper's "oscillatory" rates (Fig. 3's η = 0.75, Fig. 11's η = 0.67; its η = 0.8 is
#: unstable here) is at most 0.13 (1-D sampled model 0.013-0.023, robot loop at 1 kHz
#: 0.04-0.05, at 200 Hz 0.10-0.13); that of its good ones (Fig. 3's η = 0.2 and
#: 0.05, Fig. 8's 0.3, Fig. 12's 0.2) at least 0.21 (sampled 0.36-1, robot loop at
#: 1 kHz 0.32-0.75, at 200 Hz 0.21-0.25, Fig. 8 at 200 Hz aside: 0.04).  With 0.3 the
#: 200-Hz robot loop would call Fig. 3's η = 0.2 and 0.05 and Fig. 12's η = 0.2
#: oscillatory, against the paper, and Fig. 8 at 1 kHz (ζ = 0.317) would keep the
#: paper's verdict by 0.017 only.
ZETA_OSCILLATORY = 0.2


def taylor_eta_bound(m: ArrayLike, b: ArrayLike, lam: ArrayLike) -> float | np.ndarray:
    """Upper bound on the update rate η from the Taylor-approximated loop, Eq. (32).

    The paper replaces e^{-λs} by 1 - λs in the quasi-polynomial (28), obtains the
    cubic (29), and from its Routh-Hurwitz conditions (31) the bound

        0 < η < bλ / (bλ + m).

    Parameters
    ----------
    m : float or array_like
        Target inertia in the force-controlled direction (kg), > 0.
    b : float or array_like
        Target damping in the force-controlled direction (N s/m), > 0.
    lam : float or array_like
        Sampling (adaptation) period λ (s), > 0.

    Returns
    -------
    float or numpy.ndarray
        bλ/(bλ + m), broadcast over the inputs; a float for scalar inputs.  Computed
        without intermediate overflow or underflow, so that it is in [0, 1] for every
        finite positive input (1.0 for m = 1, b = λ = 1e200; 0.0 where the true value
        is below the smallest float, e.g. 1e-900 for m = 1e300, b = λ = 1e-300).

    Raises
    ------
    ValueError
        If any of m, b, lam is not finite and positive, or their shapes do not
        broadcast (the message names two of them and their shapes).
    TypeError
        If any of them is not a real number (complex and boolean values included).

    Examples
    --------
    >>> round(taylor_eta_bound(1.0, 600.0, 0.005), 4)   # Fig. 3
    0.75
    >>> round(taylor_eta_bound(1.0, 440.0, 0.005), 4)   # Fig. 8
    0.6875
    """
    m_ = as_positive("m", m)
    b_ = as_positive("b", b)
    lam_ = as_positive("lam", lam)
    broadcast_named(("m", m_), ("b", b_), ("lam", lam_))
    with np.errstate(all="ignore"):
        blam = b_ * lam_
        direct = blam / (blam + m_)
        # q = bλ/m from mantissas and exponents, so that no intermediate product or
        # quotient overflows (b λ = inf for b = λ = 1e200) or underflows (b λ = 0 for
        # b = λ = 1e-300); q/(1 + q) = 1/(1 + 1/q) is then evaluated on the side that
        # stays finite.
        fm, em = np.frexp(m_)
        fb, eb = np.frexp(b_)
        fl, el = np.frexp(lam_)
        q = np.ldexp(fb * fl / fm, eb + el - em)
        robust = np.where(q <= 1.0, q / (1.0 + q), 1.0 / (1.0 + 1.0 / q))
    # the plain formula wherever b λ is a normal float and b λ + m finite (it is then
    # accurate to a few ulps; kept so that ordinary results do not change)
    plain = (blam >= np.finfo(float).tiny) & np.isfinite(blam + m_)
    return scalar_or_array(np.where(plain, direct, robust))


def _check_model(model: str) -> str:
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    return model


def _check_groups(
    beta: np.ndarray,
    kappa: np.ndarray,
    where: str = "",
    ranges: tuple = (
        BETA_RANGE,
        KAPPA_RANGE,
        "BETA_RANGE, KAPPA_RANGE",
        "the range where the closed forms are accurate",
    ),
    **params,
) -> None:
    """Raise ValueError unless every β and κ is in its range (default BETA_RANGE, KAPPA_RANGE).

    ``params`` are the physical inputs m, b, ke, lam (broadcastable to the groups'
    shape): the message names the group(s) out of range and gives β, κ and the
    parameters at the first such entry; ``where`` is appended to it.  ``ranges`` is
    (β range, κ range, the names of the constants that hold them, what they are).
    """
    (b_lo, b_hi), (k_lo, k_hi), label, reason = ranges
    bad_b = ~((beta >= b_lo) & (beta <= b_hi))
    bad_k = ~((kappa >= k_lo) & (kappa <= k_hi))
    shape = np.broadcast_shapes(bad_b.shape, bad_k.shape)
    bad_b, bad_k = np.broadcast_to(bad_b, shape), np.broadcast_to(bad_k, shape)
    bad = bad_b | bad_k
    if not np.any(bad):
        return
    i = np.unravel_index(int(np.argmax(bad)), shape)
    names = [n for n, flag in (("beta", bad_b[i]), ("kappa", bad_k[i])) if flag]
    vals = ", ".join(
        f"{p}={float(np.broadcast_to(params[p], shape)[i])!r}" for p in ("m", "b", "ke", "lam")
    )
    raise ValueError(
        f"{' and '.join(names)} outside {reason} "
        f"({b_lo:g} <= beta <= {b_hi:g}, {k_lo:g} <= kappa <= {k_hi:g}: {label}): "
        f"beta = b*lam/m = {float(np.broadcast_to(beta, shape)[i]):.6g}, "
        f"kappa = ke*lam**2/m = {float(np.broadcast_to(kappa, shape)[i]):.6g} "
        f"at {vals}{where}"
    )


def _groups(m: ArrayLike, b: ArrayLike, ke: ArrayLike, lam: ArrayLike, ranges=None, others=()):
    """β = bλ/m and κ = k_e λ²/m from validated inputs, checked against their ranges.

    ``others`` are ``(name, array)`` pairs of the caller's other array parameters
    (validated), which must broadcast with m, b, ke, lam: a ValueError names two
    parameters and their shapes where they do not.
    """
    m_ = as_positive("m", m)
    b_ = as_positive("b", b)
    ke_ = as_positive("ke", ke)
    lam_ = as_positive("lam", lam)
    broadcast_named(*others, ("m", m_), ("b", b_), ("ke", ke_), ("lam", lam_))
    with np.errstate(over="ignore", under="ignore"):  # inf or 0 fail the range check
        beta, kappa = b_ * lam_ / m_, ke_ * lam_ * lam_ / m_
    extra = {} if ranges is None else {"ranges": ranges}
    _check_groups(beta, kappa, m=m_, b=b_, ke=ke_, lam=lam_, **extra)
    return beta, kappa


def closed_loop_poles(
    eta: ArrayLike,
    m: ArrayLike,
    b: ArrayLike,
    ke: ArrayLike,
    lam: ArrayLike,
    model: str = "sampled",
) -> np.ndarray:
    """Z-plane poles of the adaptive force loop (16)-(17) on a flat wall, exactly discretized.

    The closed-loop state at sample k is (x(t_k) - x_ss, ẋ(t_k), Ω_k); Ω_k, computed
    by (17) from f_e(t_{k-1}), is held over [t_k, t_{k+1}).

    * ``"sampled"``: m ẍ + b ẋ + k_e (x - x_e) = f_d + bΩ in continuous time (Eq.
      (15)-(16)); its zero-order-hold map is the matrix exponential, in closed form.
    * ``"digital"``: the law (41), V_k = (f_d - f_e(t_k) - b ẋ(t_k) + bΩ_k)/m, is
      computed at t_k and held (ideal inner loop ẍ = V).

    Parameters
    ----------
    eta : float or array_like
        Update rate η of (17), >= 0.
    m, b : float or array_like
        Target inertia (kg) and damping (N s/m) in the force direction, > 0.
    ke : float or array_like
        Environment stiffness k_e (N/m), > 0.
    lam : float or array_like
        Sampling period λ (s), > 0.
    model : {"sampled", "digital"}
        Which discrete model.

    Returns
    -------
    numpy.ndarray
        Complex poles, shape ``broadcast_shape + (3,)``, sorted by decreasing |z|.

    Raises
    ------
    ValueError
        If a parameter is out of range or NaN (the message names it), the shapes of
        eta, m, b, ke, lam do not broadcast (the message names two of them and their
        shapes), β = bλ/m is outside :data:`BETA_RANGE` or κ = k_e λ²/m outside
        :data:`KAPPA_RANGE` (the message names beta or kappa and m, b, ke, lam), or
        the model is unknown.
    TypeError
        If a parameter is not a real number (complex included).

    Examples
    --------
    >>> z = closed_loop_poles(0.2, 1.0, 600.0, 40_000.0, 0.005)   # Fig. 3, eta = 0.2
    >>> bool(np.all(np.abs(z) < 1))
    True
    >>> round(float(np.max(np.abs(closed_loop_poles(0.0, 1.0, 600.0, 40_000.0, 0.005,
    ...                                               model="digital")))), 3)
    2.186
    """
    _check_model(model)
    eta_ = as_nonnegative("eta", eta)
    beta, kappa = _groups(m, b, ke, lam, others=(("eta", eta_),))
    mat = _sampled.closed_loop_matrix(eta_, beta, kappa, model)
    z = np.linalg.eigvals(mat)
    order = np.argsort(-np.abs(z), axis=-1, kind="stable")
    return np.take_along_axis(z, order, axis=-1)


def spectral_radius(
    eta: ArrayLike,
    m: ArrayLike,
    b: ArrayLike,
    ke: ArrayLike,
    lam: ArrayLike,
    model: str = "sampled",
) -> float | np.ndarray:
    """Largest |z| over the poles of :func:`closed_loop_poles` (< 1: asymptotically stable).

    Parameters
    ----------
    eta, m, b, ke, lam : float or array_like
        As in :func:`closed_loop_poles`.
    model : {"sampled", "digital"}
        Which discrete model.

    Returns
    -------
    float or numpy.ndarray
        Spectral radius of the closed-loop map; a float for scalar inputs.

    Raises
    ------
    ValueError
        As :func:`closed_loop_poles`.

    Examples
    --------
    >>> spectral_radius(0.2, 1.0, 600.0, 40_000.0, 0.005) < 1
    True
    """
    return scalar_or_array(np.max(np.abs(closed_loop_poles(eta, m, b, ke, lam, model)), axis=-1))


def exact_eta_bound(
    m: ArrayLike, b: ArrayLike, ke: ArrayLike, lam: ArrayLike, model: str = "sampled"
) -> float | np.ndarray:
    """The exact update-rate bound η*: every pole strictly inside |z| = 1 for 0 < η < η*.

    No Taylor step.  The characteristic polynomial of the discrete model is affine
    in η, p(z) = (z - 1) D(z) + η N(z) (D: the held impedance, N: its numerator; the
    Ω integrator of (17) contributes the pole z = 1 at η = 0, which moves inside as
    z ≈ 1 - η).  A pole can reach the unit circle only where η = -p0/p1 is real.
    Through the bilinear map z = (1 + s)/(1 - s) this gives η at z = -1 and the
    roots of a quadratic in ν² for z = e^{±jθ}, ν = tan(θ/2); η* is the smallest
    positive of these, provided the loop is stable just below it (Routh-Hurwitz at
    half of it; the pole count inside is constant between crossing values), and 0.0
    when the loop is unstable or marginal for every small η > 0.

    Parameters
    ----------
    m, b : float or array_like
        Target inertia (kg) and damping (N s/m) in the force direction, > 0.
    ke : float or array_like
        Environment stiffness k_e (N/m), > 0.
    lam : float or array_like
        Sampling period λ (s), > 0.
    model : {"sampled", "digital"}
        Which discrete model (see :func:`closed_loop_poles`).

    Returns
    -------
    float or numpy.ndarray
        η*, broadcast over the inputs; it depends on (m, b, k_e, λ) only through
        β = bλ/m and κ = k_e λ²/m.

    Raises
    ------
    ValueError
        If m, b, ke or lam is not finite and positive, their shapes do not broadcast
        (the message names two of them and their shapes), β = bλ/m is outside
        :data:`BETA_RANGE` or κ = k_e λ²/m outside :data:`KAPPA_RANGE` (the message
        names beta or kappa and m, b, ke, lam), or the model is unknown.
    TypeError
        If a parameter is not a real number (complex included).

    Examples
    --------
    >>> round(exact_eta_bound(1.0, 600.0, 40_000.0, 0.005), 4)   # Fig. 3; Taylor: 0.75
    0.7931
    >>> exact_eta_bound(1.0, 600.0, 40_000.0, 0.005, model="digital")   # b*lam/m = 3 > 2
    0.0
    """
    _check_model(model)
    beta, kappa = _groups(m, b, ke, lam)
    return scalar_or_array(_sampled.eta_bound_groups(beta, kappa, model))


@dataclass(frozen=True)
class StabilityChart:
    """η* on a grid of the dimensionless groups, from :func:`stability_chart`.

    Attributes
    ----------
    beta : numpy.ndarray
        β = bλ/m, shape (nb,).
    kappa : numpy.ndarray
        κ = k_e λ²/m, shape (nk,).
    eta_star : numpy.ndarray
        η*, shape (nk, nb): row i is kappa[i], column j is beta[j] (the layout of
        ``matplotlib.pyplot.pcolormesh(beta, kappa, eta_star)``).
    taylor : numpy.ndarray
        The Taylor bound (32) in these groups, β/(β + 1), shape (nb,).
    model : str
        The discrete model.
    """

    beta: np.ndarray
    kappa: np.ndarray
    eta_star: np.ndarray
    taylor: np.ndarray
    model: str


def stability_chart(beta: ArrayLike, kappa: ArrayLike, model: str = "sampled") -> StabilityChart:
    """η* of :func:`exact_eta_bound` over a grid of β = bλ/m and κ = k_e λ²/m.

    Parameters
    ----------
    beta : array_like
        1-D values of β, in :data:`BETA_RANGE` ([1e-8, 1e8]).
    kappa : array_like
        1-D values of κ, in :data:`KAPPA_RANGE` ([1e-12, 1e8]).
    model : {"sampled", "digital"}
        Which discrete model.

    Returns
    -------
    StabilityChart
        The grid, η* (rows: κ, columns: β) and the Taylor curve β/(β + 1).

    Raises
    ------
    ValueError
        If beta or kappa holds a value outside :data:`BETA_RANGE` / :data:`KAPPA_RANGE`
        (non-positive and NaN included), is not 1-D, or the model is unknown.

    Examples
    --------
    >>> chart = stability_chart([1.0, 3.0], [0.5, 1.0, 2.0])
    >>> chart.eta_star.shape
    (3, 2)
    >>> round(float(chart.eta_star[1, 1]), 4)   # beta = 3, kappa = 1: Fig. 3
    0.7931
    """
    _check_model(model)
    beta_ = as_positive("beta", beta)
    kappa_ = as_positive("kappa", kappa)
    for name, arr, (lo, hi) in (("beta", beta_, BETA_RANGE), ("kappa", kappa_, KAPPA_RANGE)):
        if arr.ndim != 1:
            raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
        bad = (arr < lo) | (arr > hi)
        if np.any(bad):
            raise ValueError(
                f"{name} must be within [{lo:g}, {hi:g}] (BETA_RANGE/KAPPA_RANGE: where "
                f"the closed forms are accurate), got {float(arr[np.argmax(bad)])!r}"
            )
    eta = _sampled.eta_bound_groups(beta_[None, :], kappa_[:, None], model)
    return StabilityChart(
        beta=beta_, kappa=kappa_, eta_star=eta, taylor=beta_ / (beta_ + 1.0), model=model
    )


def stability_verdict(
    eta: float,
    m: float,
    b: float,
    ke: ArrayLike,
    lam: float,
    model: str = "sampled",
    zeta_min: float = ZETA_OSCILLATORY,
) -> str:
    """Classify the loop as "stable", "oscillatory" or "unstable" from its z-plane poles.

    "unstable": spectral radius >= 1 (a pole on or outside the unit circle, which
    includes the marginal case).  With η = 0 (no adaptation) the frozen Ω's pole at
    z = 1 is left out and the impedance poles alone are judged.  "oscillatory":
    stable, but some pole z, mapped to s = ln(z)/λ, has damping ratio
    ζ = -Re s/|s| < ``zeta_min`` (poles on the positive real axis have ζ = 1).
    Otherwise "stable".

    Parameters
    ----------
    eta, m, b, lam : float
        As in :func:`closed_loop_poles`, scalars.
    ke : float or sequence of float
        Stiffness k_e (N/m); with several values (a stiffness schedule), the worst
        verdict over them.
    model : {"sampled", "digital"}
        Which discrete model.
    zeta_min : float
        Damping-ratio threshold, 0 < zeta_min < 1; default :data:`ZETA_OSCILLATORY`
        (0.2, the package's one threshold).

    Returns
    -------
    str
        "stable", "oscillatory" or "unstable".

    Raises
    ------
    ValueError
        As :func:`closed_loop_poles`, or if zeta_min is not in (0, 1).
    TypeError
        If eta, m, b or lam is not a single real number (the message names it), or
        ke is not a real number or a sequence of them.

    Examples
    --------
    >>> stability_verdict(0.2, 1.0, 600.0, 40_000.0, 0.005)
    'stable'
    >>> stability_verdict(0.2, 1.0, 600.0, 40_000.0, 0.005, model="digital")
    'unstable'
    >>> stability_verdict(0.75, 1.0, 600.0, [35_000.0, 45_000.0], 0.005)   # Fig. 3
    'oscillatory'
    """
    _check_model(model)
    zmin = positive_float("zeta_min", zeta_min)
    if zmin >= 1:
        raise ValueError(f"zeta_min must be below 1, got {zeta_min!r}")
    # one loop per call: eta, m, b and lam are single numbers (ke may be a schedule)
    eta_ = nonnegative_float("eta", eta)
    m_, b_, lam_ = (positive_float(n, v) for n, v in (("m", m), ("b", b), ("lam", lam)))
    ke_ = as_positive("ke", ke)
    if ke_.ndim:
        order = ("stable", "oscillatory", "unstable")
        verdicts = [stability_verdict(eta_, m_, b_, k, lam_, model, zmin) for k in ke_.ravel()]
        return max(verdicts, key=order.index)
    z = closed_loop_poles(eta_, m_, b_, float(ke_), lam_, model)
    if eta_ == 0.0:
        # No adaptation: Ω is frozen, its pole sits at z = 1 and is not a mode of the
        # force loop; judge the impedance poles alone.
        z = np.delete(z, np.argmin(np.abs(z - 1.0)))
    if np.max(np.abs(z)) >= 1.0:
        return "unstable"
    return "oscillatory" if min_damping_ratio(z) < zmin else "stable"


def min_damping_ratio(z: ArrayLike) -> float:
    """Smallest damping ratio of the discrete poles ``z`` (inside the circle), via s = ln z.

    Each pole's ζ is ``-ln|z| / hypot(ln|z|, |arg z|)``; a pole on the positive real
    axis counts as ζ = 1 and one at the origin is left out.  This is the damping that
    :func:`stability_verdict` compares with ``zeta_min`` (the period is the unit: ζ is
    scale-free).

    Parameters
    ----------
    z : array_like of complex, 1-D
        The poles, all with ``|z| < 1`` (one loop's poles, not a batch of them).

    Returns
    -------
    float
        The smallest ζ; 1.0 when no pole is left.

    Examples
    --------
    >>> round(min_damping_ratio([0.5 + 0.5j, 0.5 - 0.5j, 0.2]), 4)
    0.4037
    """
    z = np.asarray(z)
    r = np.abs(z)
    zeta = []
    for zi, ri in zip(z, r, strict=True):
        if ri == 0.0:
            continue
        ang = abs(math.atan2(zi.imag, zi.real))
        lr = math.log(ri)
        zeta.append(1.0 if ang == 0.0 else -lr / math.hypot(lr, ang))
    return min(zeta, default=1.0)


def loop_transfer(m: float, b: float, ke: float, lam: float, model: str = "sampled"):
    """The open loop L(z) = N(z)/((z - 1) D(z)) whose closed loop 1 + η L(z) = 0 has the poles.

    Meant for python-control's root locus in the update rate η
    (``control.root_locus_map(loop_transfer(...), gains=etas)``).

    Parameters
    ----------
    m, b, ke, lam : float
        As in :func:`exact_eta_bound`, scalars.
    model : {"sampled", "digital"}
        Which discrete model.

    Returns
    -------
    control.TransferFunction
        Discrete-time, with ``dt = lam``.

    Raises
    ------
    ValueError
        As :func:`exact_eta_bound`.
    TypeError
        If m, b, ke or lam is not a single real number (the message names it).

    Examples
    --------
    >>> L = loop_transfer(1.0, 600.0, 40_000.0, 0.005)
    >>> L.dt
    0.005
    """
    import control

    _check_model(model)
    # one transfer function: every parameter a single number
    m_, b_, ke_, lam_ = (
        positive_float(n, v) for n, v in (("m", m), ("b", b), ("ke", ke), ("lam", lam))
    )
    beta, kappa = _groups(m_, b_, ke_, lam_)
    p0, p1 = _sampled.z_polynomials(beta, kappa, model)
    return control.tf(p1[::-1], p0[::-1], lam_)


@dataclass(frozen=True)
class StablePeriods:
    """Sampling periods λ for which the loop is stable, from :func:`stable_periods`.

    Attributes
    ----------
    intervals : tuple of (float, float)
        Disjoint open intervals (lo, hi) of λ in seconds, increasing.
    eta : float
        The update rate.
    model : str
        The discrete model.
    truncated_low, truncated_high : bool
        True when the loop is still stable at the lower / upper end of the search
        range: that end of the first / last interval is the range's end, not a
        stability boundary.
    """

    intervals: tuple[tuple[float, float], ...]
    eta: float
    model: str
    truncated_low: bool = False
    truncated_high: bool = False

    @property
    def largest(self) -> float:
        """The largest stable period (upper end of the last interval); 0.0 if none.

        Check :attr:`truncated_high`: when True this is the end of the search range.
        """
        return self.intervals[-1][1] if self.intervals else 0.0


def stable_periods(
    eta: float,
    m: float,
    b: float,
    ke: ArrayLike,
    model: str = "digital",
    lam_range: tuple[float, float] = (1e-6, 0.1),
    num: int = 4000,
) -> StablePeriods:
    """Periods λ (controller period = adaptation period) at which η keeps the loop stable.

    Stability at a given η is tested exactly (Routh-Hurwitz on the bilinear image of
    the characteristic polynomial) for every stiffness in ``ke`` at once, on a
    logarithmic grid of ``num`` periods; each end of a stable run is refined by
    bisection to a relative 1e-10.  With η fixed, λ -> 0 is unstable too (the
    integral gain η/λ of (17) grows), so the answer is an interval, not a ray.

    Parameters
    ----------
    eta : float
        Update rate η, > 0.
    m, b : float
        Target inertia (kg) and damping (N s/m), > 0.
    ke : float or array_like
        Stiffness(es) k_e (N/m), > 0; λ counts as stable only if it is for all.
    model : {"sampled", "digital"}
        Which discrete model; default "digital".
    lam_range : (float, float)
        Search range (lo, hi) of λ in seconds: finite, positive, lo < hi, with β and κ
        in :data:`BETA_RANGE`, :data:`KAPPA_RANGE` at both ends.
    num : int
        Grid points, an integer >= 3; intervals narrower than the grid spacing may be
        missed.

    Returns
    -------
    StablePeriods
        The stable intervals of λ.

    Raises
    ------
    ValueError
        If a parameter is out of range or NaN, lam_range is not a pair (lo, hi) of
        positive finite numbers with lo < hi, β = bλ/m or κ = k_e λ²/m at an end of
        lam_range is outside :data:`BETA_RANGE` / :data:`KAPPA_RANGE` (the message
        names them), or the model is unknown.

    Examples
    --------
    >>> sp = stable_periods(0.2, 1.0, 600.0, [35_000.0, 45_000.0])   # Fig. 3, digital
    >>> round(sp.largest * 1e3, 3)   # ms; 2m/b: at b*lam/m = 2 a pole sits at z = -1
    3.333
    """
    _check_model(model)
    eta_ = positive_float("eta", eta)
    m_ = positive_float("m", m)
    b_ = positive_float("b", b)
    ke_ = np.atleast_1d(as_positive("ke", ke)).ravel()
    rng = as_positive("lam_range", lam_range)
    if rng.shape != (2,):
        raise ValueError(f"lam_range must be a pair (lo, hi) of periods in s, got {lam_range!r}")
    lo, hi = (float(v) for v in rng)
    if not lo < hi:
        raise ValueError(f"lam_range must be increasing, got {lam_range!r}")
    # β and κ grow with λ: both ends of the range in BETA_RANGE/KAPPA_RANGE cover the grid
    ends = np.array([lo, hi])[:, None]
    with np.errstate(over="ignore", under="ignore"):
        _check_groups(
            b_ * ends / m_,
            ke_ * ends * ends / m_,
            where=f" (an end of lam_range={lam_range!r})",
            m=m_,
            b=b_,
            ke=ke_,
            lam=ends,
        )

    def stable(lam):
        lam = np.asarray(lam, float)[..., None]
        P0, P1 = _sampled.bilinear_polynomials(b_ * lam / m_, ke_ * lam * lam / m_, model)
        return np.all(_sampled.hurwitz_cubic(P0 + eta_ * P1), axis=-1)

    grid = np.geomspace(lo, hi, as_count("num", num, minimum=3))
    ok = stable(grid)

    def edge(a, c):  # a, c adjacent grid points with stable(a) != stable(c)
        sa = bool(stable(a))
        while c - a > 1e-10 * c:
            mid = 0.5 * (a + c)
            if bool(stable(mid)) == sa:
                a = mid
            else:
                c = mid
        return 0.5 * (a + c)

    intervals = []
    change = np.flatnonzero(ok[1:] != ok[:-1])
    start = grid[0] if ok[0] else None
    for i in change:
        e = edge(grid[i], grid[i + 1])
        if ok[i]:
            intervals.append((start, e))
            start = None
        else:
            start = e
    if start is not None:
        intervals.append((start, grid[-1]))
    return StablePeriods(
        intervals=tuple((float(a), float(c)) for a, c in intervals),
        eta=eta_,
        model=model,
        truncated_low=bool(ok[0]),
        truncated_high=bool(ok[-1]),
    )


@dataclass(frozen=True)
class QuasiPolynomialRoots:
    """Roots of the quasi-polynomial (28) in a rectangle, from :func:`quasipolynomial_roots`.

    Attributes
    ----------
    roots : numpy.ndarray
        Complex roots s (1/s), Newton-polished, sorted by decreasing real part.
    count : int
        Number of zeros inside the rectangle by the argument principle (certificate);
        equals ``roots.size``.
    strip : (float, float)
        The rectangle's real-part range (1/s); no root of (28) lies outside it.
    band : float
        The rectangle's half-height |Im s| (rad/s), >= the requested band.
    rightmost : complex
        The root of largest real part in the rectangle.
    max_residual : float
        Largest relative residual |F(s)| / Σ|terms| over the roots.
    contour_points : int
        Points the certified contour needed.
    """

    roots: np.ndarray
    count: int
    strip: tuple[float, float]
    band: float
    rightmost: complex
    max_residual: float
    contour_points: int

    @property
    def stable(self) -> bool:
        """True when every root in the rectangle has Re s < 0 (see the caveat in the docs)."""
        return bool(self.rightmost.real < 0)


def quasipolynomial_roots(
    eta: float, m: float, b: float, ke: float, lam: float, band: float | None = None
) -> QuasiPolynomialRoots:
    """All roots of the quasi-polynomial (28) with |Im s| <= band, with a completeness certificate.

    Eq. (28) multiplied by (1 - e^{-λs}),

        (m s² + b s + k_e)(1 - e^{-λs}) + k_e η e^{-λs} = 0,

    is the characteristic equation of the adaptive law (17) taken literally in
    continuous time, Ω(t) = Ω(t - λ) + η ε(t - λ)/b for every t: a neutral delay
    equation.  Its zeros are those of the entire function F(σ) = P(σ)(e^σ - 1) + κη,
    σ = λs, P(σ) = σ² + βσ + κ.

    **Strip.**  Every zero has σ_lo <= Re σ <= σ_hi, proven as follows (r_min, r_max
    the extreme real parts of the roots of P): for Re σ < min(r_min, 0),
    |P(σ)| >= (r_min - Re σ)² and |e^σ - 1| >= 1 - e^{Re σ}, so a zero needs
    (r_min - Re σ)²(1 - e^{Re σ}) <= κη, false below the root σ_lo of that equality;
    symmetrically (Re σ - r_max)²(e^{Re σ} - 1) <= κη bounds Re σ above.  The
    rectangle's vertical edges lie one unit (1/λ) outside these bounds, so no root
    to the left or right of the strip is missed and none lies on those edges.

    **Certificate.**  The argument principle on the rectangle's boundary, sampled
    adaptively until every segment [za, zb] obeys L|zb - za| < max|F(za)|, |F(zb)|,
    with L an explicit bound of |F'| on the segment: F then has no zero on the
    segment and its phase changes by less than π/2 there, so the summed phase is
    exact.  The horizontal edges sit half-way between the root chains s ≈ j2πn/λ.
    Roots are found by Newton's method from asymptotic and Taylor/Padé guesses (a
    grid when these fall short) and deduplicated; their number must equal the count.

    For large |s| the roots approach s_n ≈ (j2πn + δ_n)/λ with
    δ_n ≈ -κη / P(j2πn), whose real part is ≈ κη/(2πn)² > 0 (see
    :func:`chain_root_estimate`): for every η > 0 (28) has roots in the right
    half-plane, so a finite band can prove instability but never stability.

    Parameters
    ----------
    eta : float
        Update rate η, >= 0.
    m, b : float
        Target inertia (kg) and damping (N s/m), > 0.
    ke : float
        Environment stiffness k_e (N/m), > 0.
    lam : float
        Delay / sampling period λ (s), > 0.
    band : float, optional
        Half-height of the region in rad/s; default 10·2π/λ (ten chains each side),
        at most :data:`MAX_BAND_BRANCHES` chains (1000·2π/λ).

    Returns
    -------
    QuasiPolynomialRoots
        Roots, certificate count, strip, band used, rightmost root, residual.

    Raises
    ------
    ValueError
        If a parameter is out of range or NaN (the message names it), or β = bλ/m
        is outside :data:`QP_BETA_RANGE` or κ = k_e λ²/m outside
        :data:`QP_KAPPA_RANGE` (the message names beta or kappa and m, b, ke, lam).
    TypeError
        If a parameter is not a real number (complex included).
    RuntimeError
        If the roots found do not match the certified count: Newton's method missed
        one, or two roots closer than ``_quasipoly.DEDUP_RTOL`` were merged (seen
        for κ/β below ~1e-8 at η ≈ 0, where the root -κ/β of P meets the chain
        root 0, and at isolated points such as β = 100, κ = 1e6, η = 1).

    Examples
    --------
    >>> qp = quasipolynomial_roots(0.2, 1.0, 600.0, 40_000.0, 0.005)   # Fig. 3
    >>> qp.count == qp.roots.size
    True
    >>> bool(qp.rightmost.real > 0), round(qp.rightmost.imag / (2 * np.pi))  # Hz
    (True, 200)
    """
    eta_ = nonnegative_float("eta", eta)
    m_ = positive_float("m", m)
    b_ = positive_float("b", b)
    ke_ = positive_float("ke", ke)
    lam_ = positive_float("lam", lam)
    band_ = 10 * 2 * np.pi / lam_ if band is None else positive_float("band", band)
    if band_ * lam_ > MAX_BAND_BRANCHES * 2 * np.pi:
        raise ValueError(
            f"band must be at most {MAX_BAND_BRANCHES} root branches, "
            f"{MAX_BAND_BRANCHES} * 2 pi / lam = {MAX_BAND_BRANCHES * 2 * np.pi / lam_:.4g} rad/s "
            f"(MAX_BAND_BRANCHES; the work grows with band * lam), got {band!r}"
        )
    qp_ranges = (
        QP_BETA_RANGE,
        QP_KAPPA_RANGE,
        "QP_BETA_RANGE, QP_KAPPA_RANGE",
        "the range that quasipolynomial_roots handles in seconds",
    )
    beta, kappa = (float(v) for v in _groups(m_, b_, ke_, lam_, qp_ranges))
    rs = _quasipoly.find_roots(beta, kappa, eta_, band_ * lam_)
    # Real parts below rounding (|Re| < 1e-12 |s|, dimensionless) are exactly zero: at
    # eta = 0 the chain roots sit on the imaginary axis and their computed real parts
    # are noise of either sign.  Ties sort by smallest |Im s|, so "rightmost" is stable.
    r = rs.roots
    r = np.where(np.abs(r.real) < 1e-12 * (1.0 + np.abs(r)), 0.0, r.real) + 1j * r.imag
    roots = r[np.lexsort((np.abs(r.imag), -r.real))] / lam_
    return QuasiPolynomialRoots(
        roots=roots,
        count=rs.count,
        strip=(rs.sig_lo / lam_, rs.sig_hi / lam_),
        band=rs.height / lam_,
        # roots come in conjugate pairs: report the one with Im >= 0
        rightmost=complex(roots[0].real, abs(roots[0].imag)) if roots.size else complex("nan"),
        max_residual=rs.max_residual,
        contour_points=rs.points,
    )


def chain_root_estimate(
    n: ArrayLike, eta: float, m: float, b: float, ke: float, lam: float
) -> np.ndarray:
    """First-order estimate of the n-th high-frequency root of (28), n ≠ 0.

    Write s = (j2πn + δ)/λ in (28) times (1 - e^{-λs}): e^δ - 1 = -κη/P(j2πn + δ).
    To first order in κη/(2πn)², δ ≈ -κη/P(j2πn) with P(σ) = σ² + βσ + κ, so

        Re δ ≈ κη (w² - κ) / ((w² - κ)² + β² w²),   w = 2πn,

    positive as soon as w² > κ: a chain of roots just to the right of the
    imaginary axis, approaching it like 1/n².

    Parameters
    ----------
    n : int or array_like of int
        Chain index (non-zero).
    eta, m, b, ke, lam : float
        As in :func:`quasipolynomial_roots`.

    Returns
    -------
    numpy.ndarray
        Estimated roots s_n (1/s), complex.

    Raises
    ------
    ValueError
        If a parameter is out of range or NaN (β and κ as in
        :func:`closed_loop_poles`), n holds 0 or a non-integer, or the shapes of n,
        m, b, ke, lam do not broadcast (the message names two of them and their
        shapes).
    TypeError
        If eta is not a single real number, or a parameter is not real.

    Examples
    --------
    >>> s1 = chain_root_estimate(1, 0.2, 1.0, 600.0, 40_000.0, 0.005)
    >>> round(float(s1.real), 2)   # 1/s, growth rate of the 200 Hz mode
    0.84
    """
    n_ = as_finite("n", n)
    if np.any(n_ != np.round(n_)):
        raise ValueError(f"n must hold integers, got {n!r}")
    if np.any(n_ == 0):
        raise ValueError(f"n must be non-zero, got {n!r}")
    eta_ = nonnegative_float("eta", eta)
    beta, kappa = _groups(m, b, ke, lam, others=(("n", n_),))
    lam_ = as_positive("lam", lam)
    w = 2 * np.pi * n_
    p = (1j * w) ** 2 + beta * 1j * w + kappa
    return (1j * w - kappa * eta_ / p) / lam_
