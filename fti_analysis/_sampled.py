"""Z-domain models of the adaptive law (17): exact discretization, crossing η, Jury test.

Mechanism behind :mod:`fti_analysis.stability` for the models ``"sampled"`` and
``"digital"``.  Everything here works in the dimensionless groups

    β = bλ/m,   κ = k_e λ²/m,   time measured in samples (τ = t/λ),

and on numpy arrays of any (broadcast) shape, so that one call evaluates a whole
grid.  Public names, input checks and documentation live in ``stability``.

The loop, in contact with the flat wall of Eq. (15), in deviation variables
y = x - x_e - f_d/k_e and u = bΩ/k_e (both lengths) reads

    y'' + β y' + κ y = κ u                       (impedance (16), "sampled")
    u_{k+1} = u_k - η y_k                        (adaptive law (17))

where u_{k+1} is applied over [t_{k+1}, t_{k+2}) and uses the force of t_k: the
one-sample delay of (17) is absorbed in the state ξ_k = (y_k, y'_k, u_k).  With
the held-input map ξ -> (Φ (y, y') + Γ u, u - η y) the characteristic polynomial
is affine in η:

    p(z) = (z - 1) D(z) + η N(z),    D(z) = det(zI - Φ),   N(z) = e1ᵀ adj(zI - Φ) Γ.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import gammainc

__all__: list[str] = []

MODELS = ("sampled", "digital")

#: Candidate crossing values of η below this are the η = 0 root of the Ω integrator
#: (z = 1) or a pole already on the circle at η = 0, not a crossing for η > 0.
ETA_ZERO_TOL = 1e-12

#: A leading bilinear coefficient below this fraction of the coefficient sum is taken
#: as zero: a pole on z = -1 up to rounding, i.e. marginal, not stable.
MARGINAL_RTOL = 1e-12

#: The range of β = bλ/m (``BETA_RANGE``) and of κ = k_e λ²/m (``KAPPA_RANGE``) on
#: which the closed forms here are accurate; :mod:`fti_analysis.stability` refuses
#: groups outside it.  Measured against an independent 80-digit mpmath evaluation of
#: the same loop (Φ = e^A from its eigenvalues, Γ = (I - Φ) e1, the characteristic
#: cubic's roots by ``mpmath.polyroots``, η* by bisection of their largest modulus) on
#: a half-decade grid β in [1e-10, 1e10] x κ in [1e-20, 1e10], at 600 log-uniform
#: random points of the box and its corners (both models), and at 400 more in its
#: least accurate corner β in [1e-8, 1e-6], κ in [1e-3, 1e8].  Inside the box: η*
#: within 3.4e-8 relative (worst at β ~ 1e-8 with κ >~ 1, a lightly damped loop; the
#: error grows like ~4e-16/β), poles and spectral radius within 1.6e-8 of max(1, |z|)
#: (worst where two poles meet near z = 1: the sqrt(eps) sensitivity of a double
#: eigenvalue).  Outside it: η* loses accuracy below β = 1e-8 (1e-6 at β = 1e-10),
#: and η* ≈ β falls under ETA_ZERO_TOL at β ~ 1e-12 and reads 0.0; above β ~ 1e15 η*
#: is 0.0 or 1.0 at random (the limit is ≈ 1), and near 1e300 the matrices hold inf
#: and NaN (the upper limit 1e8 keeps a wide margin: η* is still right to 1e-14 at
#: 1e15); below κ = 1e-12, Φ = I + O(κ) loses κ to rounding and the pole and radius
#: errors reach 2e-6 at κ = 1e-16 (η* itself, from Φ - I, holds to κ ~ 1e-100);
#: above κ = 1e8 the phase √κ per sample carries an error ~1e-16 √κ and η* errors
#: pass 1e-8 at small β.  For scale: the test suite uses β >= 7e-8, κ >= 6e-12; the
#: paper's points have β ~ 0.1-10, κ ~ 0.05-10.
BETA_RANGE = (1e-8, 1e8)
KAPPA_RANGE = (1e-12, 1e8)

# Eigenvalues s1, s2 count as close when |s1 - s2| <= 2 _CLOSE max(1, β/2); the
# Taylor series of the divided difference then converges like _CLOSE^(2k).
_CLOSE = 0.25
_SERIES_TERMS = 14


def _moments(k: int, mu: np.ndarray) -> np.ndarray:
    """M_k(μ) = ∫_0^1 τ^k e^{-μτ} dτ for μ >= 0 (series for μ < 1, incomplete gamma above)."""
    mu = np.asarray(mu, float)
    small = mu < 1.0
    ms = np.where(small, mu, 0.0)
    ser = np.zeros_like(mu)
    term = np.ones_like(mu)
    for j in range(30):
        ser = ser + term / (k + j + 1)
        term = term * (-ms) / (j + 1)
    ml = np.where(small, 1.0, mu)
    big = math.factorial(k) * gammainc(k + 1, ml) / ml ** (k + 1)
    return np.where(small, ser, big)


def _phi1(s: np.ndarray) -> np.ndarray:
    """φ1(s) = (e^s - 1)/s for complex s ≠ 0 (expm1 keeps it accurate near 0)."""
    return np.expm1(s) / s


def plant_increments(beta, kappa, model: str) -> tuple[np.ndarray, np.ndarray]:
    """E = Φ - I and Γ of the held-input one-sample map, shapes (..., 2, 2) and (..., 2).

    Computing Φ - I rather than Φ keeps full relative accuracy when β, κ -> 0
    (fast sampling), where every entry of Φ - I is small.

    ``"sampled"``: the contact dynamics y'' + β y' + κ y = κ u, Eq. (15)-(16) with
    u held, in state space A = [[0, 1], [-κ, -β]]: Φ - I = A Ψ1 with
    Ψ1 = ∫_0^1 e^{Aτ} dτ = I_C I + I_S (A + μ I), μ = β/2, eigenvalues s_{1,2} =
    -μ ± √(μ² - κ), I_C = (φ1(s1) + φ1(s2))/2 and I_S = (φ1(s1) - φ1(s2))/(s1 - s2)
    (a divided difference, summed as a Taylor series in (s1 - s2)²/4 with the
    moments ∫ τ^k e^{-μτ} dτ when the eigenvalues are close);
    Γ = (I - Φ) e1 because the equilibrium for constant u is y = u.
    ``"digital"``: the command V_k = -κ y_k - β y'_k + κ u_k of (41), held, with
    y'' = V: Φ - I = [[-κ/2, 1 - β/2], [-κ, -β]], Γ = (κ/2, κ).
    """
    beta, kappa = np.broadcast_arrays(np.asarray(beta, float), np.asarray(kappa, float))
    if model == "sampled":
        mu = 0.5 * beta
        q = mu * mu - kappa
        x = np.sqrt(q.astype(complex))
        # s1 is the slow eigenvalue; the form -κ/(μ + x) avoids cancellation for q > 0.
        s1 = np.where(q > 0, -kappa / (mu + x), -mu + x)
        s2 = -mu - x
        f1, f2 = _phi1(s1), _phi1(s2)
        i_c = (0.5 * (f1 + f2)).real
        close = np.abs(x) <= _CLOSE * np.maximum(1.0, mu)
        with np.errstate(divide="ignore", invalid="ignore"):
            i_s = ((f1 - f2) / np.where(close, 1.0, s1 - s2)).real
        if np.any(close):
            # divided difference of φ1 at -μ ± x: Σ_k φ1^{(2k+1)}(-μ) x^{2k} / (2k+1)!,
            # with φ1^{(n)}(-μ) = ∫_0^1 τ^n e^{-μτ} dτ; the terms shrink by ≤ _CLOSE².
            mu_c, x2 = mu[close], (x[close] ** 2).real
            series = np.zeros_like(mu_c)
            xk = np.ones_like(mu_c)
            for k in range(_SERIES_TERMS):
                series = series + _moments(2 * k + 1, mu_c) * xk / math.factorial(2 * k + 1)
                xk = xk * x2
            i_s = np.array(i_s, copy=True)
            i_s[close] = series
        # A, A^2 + μA entrywise
        e11 = i_c * 0.0 + i_s * (-kappa)
        e12 = i_c * 1.0 + i_s * (-beta + mu)
        e21 = i_c * (-kappa) + i_s * (kappa * beta - mu * kappa)
        e22 = i_c * (-beta) + i_s * (beta * beta - kappa - mu * beta)
        gam = np.stack([-e11, -e21], axis=-1)
    elif model == "digital":
        e11 = -0.5 * kappa
        e12 = 1.0 - 0.5 * beta
        e21 = -kappa
        e22 = -beta
        gam = np.stack([0.5 * kappa, kappa], axis=-1)
    else:  # pragma: no cover - validated by the caller
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    inc = np.stack([np.stack([e11, e12], axis=-1), np.stack([e21, e22], axis=-1)], axis=-2)
    return inc, gam


def closed_loop_matrix(eta, beta, kappa, model: str) -> np.ndarray:
    """The 3 × 3 closed-loop map ξ_k -> ξ_{k+1}, ξ = (y, y', u), broadcast over inputs."""
    eta, beta, kappa = np.broadcast_arrays(*(np.asarray(v, float) for v in (eta, beta, kappa)))
    inc, gam = plant_increments(beta, kappa, model)
    out = np.zeros(eta.shape + (3, 3))
    out[..., :2, :2] = inc + np.eye(2)
    out[..., :2, 2] = gam
    out[..., 2, 0] = -eta
    out[..., 2, 2] = 1.0
    return out


def loop_coefficients(beta, kappa, model: str) -> tuple[np.ndarray, ...]:
    """(g1, g0, n1, n0) with D(z) = w² + g1 w + g0 and N(z) = n1 w + n0, w = z - 1.

    g1 = -tr(Φ - I), g0 = det(Φ - I) = D(1), n1 = Γ1, n0 = N(1); n0 = g0 because the
    loop's DC gain from u to y is one.
    """
    inc, gam = plant_increments(beta, kappa, model)
    g1 = -(inc[..., 0, 0] + inc[..., 1, 1])
    g0 = inc[..., 0, 0] * inc[..., 1, 1] - inc[..., 0, 1] * inc[..., 1, 0]
    n1 = gam[..., 0]
    n0 = inc[..., 0, 1] * gam[..., 1] - inc[..., 1, 1] * gam[..., 0]
    return g1, g0, n1, n0


def z_polynomials(beta, kappa, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Ascending z-coefficients of p0(z) = (z - 1) D(z) (4 of them) and p1(z) = N(z) (2)."""
    g1, g0, n1, n0 = loop_coefficients(beta, kappa, model)
    # D(z) = z² + (g1 - 2) z + (1 - g1 + g0);  N(z) = n1 z + (n0 - n1)
    d1 = g1 - 2.0
    d0 = 1.0 - g1 + g0
    p0 = np.stack([-d0, d0 - d1, d1 - 1.0, np.ones_like(d0)], axis=-1)
    p1 = np.stack([n0 - n1, n1], axis=-1)
    return p0, p1


def bilinear_polynomials(beta, kappa, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Ascending coefficients (4 each) of P0, P1 with P(s) = (1 - s)³ p((1 + s)/(1 - s)).

    The bilinear map z = (1 + s)/(1 - s) sends the unit circle to the imaginary
    axis and the open unit disc to the open left half-plane; w = z - 1 = 2s/(1 - s).
    P0(s) = 2s [4s² + 2 g1 s (1 - s) + g0 (1 - s)²],
    P1(s) = (1 - s)² [2 n1 s + n0 (1 - s)].
    """
    g1, g0, n1, n0 = loop_coefficients(beta, kappa, model)
    zero = np.zeros_like(g1)
    P0 = np.stack([zero, 2 * g0, 4 * g1 - 4 * g0, 8 - 4 * g1 + 2 * g0], axis=-1)
    # (1 - 2s + s²)(n0 + (2 n1 - n0) s)
    c = 2 * n1 - n0
    P1 = np.stack([n0, c - 2 * n0, n0 - 2 * c, c], axis=-1)
    return P0, P1


def _polyval_asc(coef: np.ndarray, z):
    out = np.zeros(np.broadcast_shapes(coef.shape[:-1], np.shape(z)), dtype=np.result_type(z, 1.0))
    for k in range(coef.shape[-1] - 1, -1, -1):
        out = out * z + coef[..., k]
    return out


def hurwitz_cubic(coef: np.ndarray) -> np.ndarray:
    """Routh-Hurwitz test of c0 + c1 s + c2 s² + c3 s³ (ascending): all roots in Re s < 0.

    After normalising c3 > 0: every coefficient positive and c2 c1 > c3 c0.  A zero
    leading coefficient (a root at s = ∞, i.e. z = -1), or one within MARGINAL_RTOL
    of the coefficients' size, counts as not stable.
    """
    sign = np.sign(coef[..., 3])[..., None]
    c = coef * sign
    c0, c1, c2, c3 = c[..., 0], c[..., 1], c[..., 2], c[..., 3]
    # |c3| within rounding of 0 is a pole on z = -1 (e.g. the digital model at bλ/m = 2)
    lead = c3 > MARGINAL_RTOL * np.sum(np.abs(c), axis=-1)
    return lead & (c2 > 0) & (c1 > 0) & (c0 > 0) & (c2 * c1 > c3 * c0)


def crossing_etas(P0: np.ndarray, P1: np.ndarray) -> np.ndarray:
    """Every η at which P0 + η P1 has a root on the imaginary axis (|z| = 1), shape (..., 3).

    NaN marks "no crossing".  s = jν with ν > 0 requires Im(P0(jν) conj P1(jν)) = 0,
    i.e. Σ a_k b_l sin((k - l)π/2) ν^{k+l} = 0 (only odd k + l survive), which divided
    by ν is a quadratic in ν²; each positive root gives η = -Re(P0/P1)(jν).  ν = ∞
    (z = -1) gives η = -a3/b3.  ν = 0 (z = 1) is excluded: P0(0) = 0 and P1(0) = n0 =
    D(1) > 0, so the Ω integrator's pole sits at z = 1 only for η = 0.
    """
    sin_half = {1: 1.0, 3: -1.0, -1: -1.0, -3: 1.0}
    qc = [np.zeros(P0.shape[:-1]) for _ in range(3)]
    for k in range(4):
        for l in range(4):
            if (k + l) % 2 == 1:
                qc[(k + l - 1) // 2] = (
                    qc[(k + l - 1) // 2] + sin_half[k - l] * P0[..., k] * P1[..., l]
                )
    q0, q1, q2 = qc
    scale = np.abs(q0) + np.abs(q1) + np.abs(q2)
    scale = np.where(scale > 0, scale, 1.0)
    q0, q1, q2 = q0 / scale, q1 / scale, q2 / scale
    quad = np.abs(q2) > 1e-14
    disc = q1 * q1 - 4 * q0 * q2
    sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
    qq = -0.5 * (q1 + np.copysign(sq, q1))
    out = np.full(P0.shape[:-1] + (3,), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        x1 = np.where(quad, qq / q2, -q0 / q1)
        x2 = np.where(quad, q0 / qq, np.nan)
        out[..., 0] = np.where(P1[..., 3] != 0, -P0[..., 3] / P1[..., 3], np.nan)
        for col, x in ((1, x1), (2, x2)):
            ok = np.isfinite(x) & (x > 0)
            s = 1j * np.sqrt(np.where(ok, x, 1.0))
            ratio = -_polyval_asc(P0, s) / _polyval_asc(P1, s)
            out[..., col] = np.where(ok, ratio.real, np.nan)
    return out


def eta_bound_groups(beta, kappa, model: str) -> np.ndarray:
    """η* on broadcast arrays of β, κ (no input checks): the first crossing η, or 0.

    Between consecutive crossing values the number of poles inside the circle is
    constant, so the loop is stable on all of (0, η1) iff it is stable at η1/2
    (Routh-Hurwitz on the bilinear image); then η* = η1, otherwise the loop is
    unstable (or marginal) for all small η > 0 and η* = 0.
    """
    P0, P1 = bilinear_polynomials(beta, kappa, model)
    cand = crossing_etas(P0, P1)
    cand = np.where(cand > ETA_ZERO_TOL, cand, np.inf)
    eta1 = np.min(cand, axis=-1)
    finite = np.isfinite(eta1)
    probe = np.where(finite, 0.5 * eta1, 1.0)
    stable = hurwitz_cubic(P0 + probe[..., None] * P1)
    return np.where(stable & finite, eta1, 0.0)


def physical_closed_loop(eta: float, m: float, b: float, ke: float, lam: float, model: str):
    """Closed-loop one-sample map in physical units built with python-control's ``c2d``.

    State (x - x_ss, ẋ, Ω) in m, m/s, m/s.  An independent construction from
    :func:`closed_loop_matrix` (no dimensionless groups, no closed forms): the
    reference used by the naive bound and the tests.  ``"sampled"``: ZOH of
    m ẍ + b ẋ + k_e x = b Ω.  ``"digital"``: ZOH of ẍ = V with the law (41),
    V_k = (-k_e x_k - b ẋ_k + b Ω_k)/m, closed at the samples.  Both with
    Ω_{k+1} = Ω_k - η k_e x_k / b, Eq. (17).
    """
    import control

    if model == "sampled":
        sys = control.ss([[0.0, 1.0], [-ke / m, -b / m]], [[0.0], [b / m]], np.eye(2), 0.0)
        d = control.c2d(sys, lam, method="zoh")
        ad, bd = np.asarray(d.A), np.asarray(d.B)[:, 0]
    elif model == "digital":
        sys = control.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], np.eye(2), 0.0)
        d = control.c2d(sys, lam, method="zoh")
        a0, b0 = np.asarray(d.A), np.asarray(d.B)[:, 0]
        gain = np.array([-ke / m, -b / m])
        ad = a0 + np.outer(b0, gain)
        bd = b0 * (b / m)
    else:  # pragma: no cover - validated by the caller
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    out = np.zeros((3, 3))
    out[:2, :2] = ad
    out[:2, 2] = bd
    out[2, 0] = -eta * ke / b
    out[2, 2] = 1.0
    return out


def naive_eta_bound(
    m: float, b: float, ke: float, lam: float, model: str, eta_max: float = 4.0, steps: int = 400
) -> float:
    """Reference η*: scan η with a general eigenvalue call at each step, then bisect.

    Deliberately simple and slow (the benchmark's baseline): discretizes once with
    ``control.c2d``, then scans η on a uniform
    grid of ``steps`` points in (0, eta_max], then bisects between the last stable
    and the first unstable grid point to 1e-12.  Returns 0.0 when the smallest grid
    value (and η = 1e-9) is already unstable.
    """

    base = physical_closed_loop(0.0, m, b, ke, lam, model)  # c2d once; η only enters one entry

    def rho(eta):
        mat = base.copy()
        mat[2, 0] = -eta * ke / b
        return float(np.max(np.abs(np.linalg.eigvals(mat))))

    if rho(1e-9) >= 1.0:
        return 0.0
    grid = np.linspace(0.0, eta_max, steps + 1)[1:]
    lo = 1e-9
    for eta in grid:
        if rho(eta) >= 1.0:
            hi = eta
            break
        lo = eta
    else:
        return float("inf")
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        if rho(mid) >= 1.0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)
