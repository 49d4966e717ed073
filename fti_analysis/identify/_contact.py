"""The contact identified from a log: onset and loss, the surface, Kelvin–Voigt and Hunt–Crossley.

The log is the measured pressing force f along the force axis (N, > 0 pressing), the
tool's position x along the axis into the wall (m) and its velocity ẋ (m/s), at the
times t (s).  The models, with δ = x - x_s the penetration beyond the surface x_s:

* Kelvin–Voigt: f = k_e δ + b_e ẋ;
* Hunt–Crossley (Hunt & Crossley 1975, J. Appl. Mech. 42(2), 440-445; the form of
  Marhefka & Orin 1999, IEEE SMC-A 29(6)): f = k δ^n (1 + λ ẋ), the damping growing
  with the penetration so that the force is continuous at the impact.

Each is fitted in batch by least squares on the samples in contact, with confidence
intervals from the residual variance and the fit's Jacobian (the Gauss–Newton
covariance σ² (JᵀJ)⁻¹, Student's t), and recursively (:class:`RecursiveLeastSquares`)
for online use.  Kelvin–Voigt is linear in (k_e, -k_e x_s, b_e): one linear solve
gives the surface too.  Hunt–Crossley is nonlinear in (k, n, λ, x_s): a trust-region
least squares (scipy) started from the Kelvin–Voigt fit.  Which model the data
support: the one with the smaller AIC, and Kelvin–Voigt whenever Hunt–Crossley's
interval of n at 0.99 (:data:`MODEL_CONFIDENCE`) holds 1 (the linear spring then is not
rejected).

The sensor's low-pass and delay make the measured force lag the position: by default
:func:`identify_contact` fits them too (:func:`~fti_analysis.identify.fit_sensor`) and
refits both models through them.  A sensor bias moves x_s (not modelled: remove it
from the free-space readings first).
"""

from __future__ import annotations

import math
import reprlib
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .._validation import _as_real_array, as_count, finite_float, positive_float

__all__ = [
    "ContactSegment",
    "detect_contact",
    "KelvinVoigtFit",
    "HuntCrossleyFit",
    "fit_kelvin_voigt",
    "fit_hunt_crossley",
    "RecursiveLeastSquares",
    "ContactEstimate",
    "identify_contact",
    "identify",
    "noise_std",
]


#: The level of the test that rejects the linear spring (n = 1) for Hunt-Crossley: a
#: wall is Kelvin-Voigt unless n's interval at this level (or ``confidence``, if
#: higher) excludes 1.  At 0.95 a linear wall read as Hunt-Crossley on 5 % of logs, and
#: the tangent stiffness's interval of a wrong model misses the truth (the validation:
#: 4 of 5 such seeds); at 0.99 on about 1 %.
MODEL_CONFIDENCE = 0.99
#: Fewest free-approach samples that give a bias estimate.
MIN_BIAS_SAMPLES = 20
#: The largest magnitude a log's array may hold: the fits square and multiply the
#: samples, and beyond it their squares overflow (1e150 squared is 1e300).
MAX_MAGNITUDE = 1e150
#: A given ``bias`` may exceed the log's largest |force| by this factor at most.
MAX_BIAS_RATIO = 1e6
#: The most parameters a :class:`RecursiveLeastSquares` holds (its P has n² entries).
MAX_RLS_PARAMETERS = 1000


def _finite_float(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _brief(value) -> str:
    """A short repr of ``value`` for a message (with its dtype and shape if an array)."""
    text = " ".join(reprlib.repr(value).split())
    if isinstance(value, np.ndarray):
        return f"{text} (dtype {value.dtype}, shape {value.shape})"
    return text


def _arrays(*named):
    """The named arrays as 1-D finite floats of one length (``("t", t), ("f", f), ...``).

    TypeError naming the array for what is not real numbers (complex, strings, None,
    booleans); ValueError for a NaN or an infinity (its index), for a magnitude beyond
    :data:`MAX_MAGNITUDE` (the fits' squares would overflow) and for lengths that differ.
    """
    out = []
    for name, v in named:
        try:
            a = _as_real_array(name, v)
        except TypeError as exc:  # complex, strings, None, booleans: named, briefly
            head = str(exc).split(", got ", 1)[0]
            raise TypeError(f"{head}, got {_brief(v)}") from None
        except ValueError:  # NaN or infinity (or an int past the float range): find where
            try:
                a = np.asarray(v, dtype=float)
            except OverflowError as exc:
                raise ValueError(f"{name} holds a number beyond the float range") from exc
        if a.ndim != 1:
            raise ValueError(f"{name} must be 1-D, got shape {a.shape}")
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise ValueError(f"{name} has a non-finite value at index {bad[0]}: {a[bad[0]]!r}")
        big = np.flatnonzero(np.abs(a) > MAX_MAGNITUDE)
        if big.size:
            i = int(big[0])
            raise ValueError(
                f"{name} holds {float(a[i])!r} at index {i}: beyond {MAX_MAGNITUDE:g} in "
                "magnitude the fits' squares overflow (give it in other units)"
            )
        out.append(a)
    if len({a.size for a in out}) != 1:
        names = ", ".join(n for n, _ in named)
        raise ValueError(f"{names} must have one length, got {[a.size for a in out]}")
    return out


def _increasing(t: np.ndarray) -> None:
    """ValueError naming the first sample where the times ``t`` do not increase."""
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise ValueError(
            f"t must be strictly increasing: t[{i}] = {float(t[i])!r} does not follow "
            f"t[{i - 1}] = {float(t[i - 1])!r}"
        )


def noise_std(f: ArrayLike) -> float:
    """A robust estimate of the force's white-noise standard deviation (N).

    1.4826 MAD(Δf)/√2: the differences of successive samples remove the slow signal,
    the median absolute deviation ignores the impact's few large steps, 1.4826 makes it
    a Gaussian standard deviation and √2 undoes the difference's doubling of the
    variance.

    Parameters
    ----------
    f : array_like
        The force samples (N): at least 3, finite real numbers.

    Returns
    -------
    float

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> f = 20.0 + 0.1 * rng.standard_normal(20000)
    >>> round(noise_std(f), 2)
    0.1
    """
    (f,) = _arrays(("f", f))
    d = np.diff(f)
    if d.size < 2:
        raise ValueError(f"f needs at least 3 samples, got {d.size + 1}")
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


@dataclass(frozen=True)
class ContactSegment:
    """One stretch of contact in a log.

    Attributes
    ----------
    start, stop : int
        Sample indices: in contact for ``start <= i < stop``.
    t_onset, t_loss : float
        The times of the first sample in contact and of the first one out (the log's
        end, ``nan``, if contact lasts to it).
    """

    start: int
    stop: int
    t_onset: float
    t_loss: float


def detect_contact(t: ArrayLike, f: ArrayLike, threshold: float | None = None,
                   min_samples: int = 5) -> tuple[list[ContactSegment], float]:  # fmt: skip
    """The stretches of contact: the measured force above a threshold.

    Parameters
    ----------
    t, f : array_like
        Times (s) and the measured pressing force (N).
    threshold : float, optional
        Contact while f > threshold (N).  Default: 6 :func:`noise_std` above the
        free-space reading (a sensor bias included: the median of the forces within 6
        noise deviations of the log's 1 % quantile), and at least 2 % of the largest
        force above it.  The default needs some free space in the log (at least 1 % of
        its samples).
    min_samples : int, optional
        Stretches shorter than this are dropped (noise spikes); default 5.

    Returns
    -------
    (list of ContactSegment, float)
        The stretches, in time order, and the threshold used.

    Raises
    ------
    ValueError
        For bad arrays (a NaN, lengths that differ, times that do not increase), a
        threshold that is not finite, a ``min_samples`` below 1, or a log without
        contact (the message gives the largest force and the threshold).
    TypeError
        Arrays that are not real numbers, a threshold or ``min_samples`` that is not a
        number.

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> f = np.where((t > 0.2) & (t < 0.7), 20.0, 0.0)
    >>> segs, thr = detect_contact(t, f, threshold=1.0)
    >>> [(s.start, s.stop) for s in segs], round(segs[0].t_onset, 3), round(segs[0].t_loss, 3)
    ([(201, 700)], 0.201, 0.7)
    """
    t, f = _arrays(("t", t), ("f", f))
    if t.size < 3:
        raise ValueError(f"a log needs at least 3 samples, got {t.size}")
    _increasing(t)
    min_samples = as_count("min_samples", min_samples)
    if threshold is not None:
        thr = finite_float("threshold", threshold)
    else:
        sigma = noise_std(f)
        q = float(np.quantile(f, 0.01))
        base = float(np.median(f[f <= q + 6.0 * sigma]))  # the free-space cluster
        thr = base + max(6.0 * sigma, 0.02 * (float(f.max()) - base))
    on = f > thr
    edges = np.flatnonzero(np.diff(np.concatenate([[False], on, [False]]).astype(np.int8)))
    segs = []
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if b - a >= min_samples:
            segs.append(ContactSegment(int(a), int(b), float(t[a]),
                                       float(t[b]) if b < t.size else math.nan))  # fmt: skip
    if not segs:
        raise ValueError(
            f"the log has no contact: the largest force is {float(f.max()):.6g} N, the "
            f"threshold {thr:.6g} N (for {min_samples} samples or more)"
        )
    return segs, thr


def _t_quantile(dof: int, confidence: float) -> float:
    from scipy.stats import t as student

    return float(student.ppf(0.5 + confidence / 2.0, dof))


def _confidence(confidence: float) -> float:
    c = positive_float("confidence", confidence)
    if not c < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    return c


def _interval(fit, names: tuple[str, ...], samples: int, name: str,
              confidence: float) -> tuple[float, float]:  # fmt: skip
    """A fit's two-sided interval of ``name``: value ± t_{dof} sqrt(cov[i, i]), with
    dof = samples - the number of parameters (the order of ``names`` is that of cov)."""
    if name not in names:
        raise ValueError(f"name must be one of {names}, got {name!r}")
    i = names.index(name)
    h = _t_quantile(samples - len(names), _confidence(confidence)) * math.sqrt(fit.cov[i, i])
    v = getattr(fit, name)
    return (v - h, v + h)


@dataclass(frozen=True)
class KelvinVoigtFit:
    """A Kelvin–Voigt contact f = k_e (x - x_s) + b_e ẋ fitted by least squares.

    Attributes
    ----------
    ke, be, surface : float
        Stiffness (N/m), damping (N s/m), surface position x_s (m).
    cov : numpy.ndarray, shape (3, 3)
        Covariance of (ke, be, surface) (delta method for the surface).
    sigma : float
        The residuals' standard deviation (N).
    n : int
        Samples fitted.
    rss : float
        Residual sum of squares (N²).
    """

    ke: float
    be: float
    surface: float
    cov: np.ndarray = field(repr=False)
    sigma: float
    n: int
    rss: float

    @property
    def aic(self) -> float:
        """Akaike's criterion n ln(RSS/n) + 2·3 (Gaussian residuals)."""
        return self.n * math.log(self.rss / self.n) + 6.0

    def interval(self, name: str, confidence: float = 0.95) -> tuple[float, float]:
        """The two-sided ``confidence`` interval of ``"ke"``, ``"be"`` or ``"surface"``.

        Parameters
        ----------
        name : str
            The parameter.
        confidence : float, optional
            The level, in (0, 1) (default 0.95).

        Returns
        -------
        (float, float)
        """
        return _interval(self, ("ke", "be", "surface"), self.n, name, confidence)

    def predict(self, x: ArrayLike, xd: ArrayLike) -> np.ndarray:
        """The model's force (N) at positions ``x`` and velocities ``xd`` (never pulling).

        Parameters
        ----------
        x, xd : array_like
            Position (m) and velocity (m/s) along the axis.

        Returns
        -------
        numpy.ndarray
        """
        x, xd = np.asarray(x, float), np.asarray(xd, float)
        return np.maximum(self.ke * (x - self.surface) + self.be * xd, 0.0)


def fit_kelvin_voigt(x: ArrayLike, xd: ArrayLike, f: ArrayLike) -> KelvinVoigtFit:
    """Kelvin–Voigt by linear least squares on samples in contact.

    f = k_e x + c + b_e ẋ with c = -k_e x_s: one linear solve (QR), the covariance
    σ² (AᵀA)⁻¹ with σ² = RSS/(n - 3), the surface's variance by the delta method.

    Parameters
    ----------
    x, xd, f : array_like
        Position (m), velocity (m/s) and measured force (N) of samples in contact.

    Returns
    -------
    KelvinVoigtFit

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> x = 0.01 + 2e-4 * rng.random(2000)
    >>> xd = 0.01 * rng.standard_normal(2000)
    >>> f = 5e4 * (x - 0.01) + 300.0 * xd + 0.1 * rng.standard_normal(2000)
    >>> r = fit_kelvin_voigt(x, xd, f)
    >>> round(r.ke, -2), round(r.be), round(r.surface, 5)
    (50000.0, 300, 0.01)
    """
    x, xd, f = _arrays(("x", x), ("xd", xd), ("f", f))
    n = f.size
    if n < 6:
        raise ValueError(f"Kelvin-Voigt needs at least 6 samples in contact, got {n}")
    A = np.column_stack([x, np.ones(n), xd])
    theta, _, rank, _ = np.linalg.lstsq(A, f, rcond=None)
    if rank < 3:
        raise ValueError(
            "the contact samples do not determine k_e, b_e and the surface: the position "
            "or the velocity does not vary (rank < 3)"
        )
    k, c, b = (float(v) for v in theta)
    r = f - A @ theta
    rss = float(r @ r)
    s2 = rss / (n - 3)
    C = s2 * np.linalg.inv(A.T @ A)
    if not k > 0.0:
        raise ValueError(f"the fitted stiffness is not positive (k_e = {k:.6g} N/m): no "
                         "spring in the contact samples")  # fmt: skip
    xs = -c / k
    # (k, b, x_s = -c/k): Jacobian of the map from (k, c, b)
    G = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [c / k**2, -1.0 / k, 0.0]])
    cov = G @ C @ G.T
    return KelvinVoigtFit(k, b, xs, cov, math.sqrt(s2), n, rss)


@dataclass(frozen=True)
class HuntCrossleyFit:
    """A Hunt–Crossley contact f = k δ^n (1 + λ ẋ), δ = x - x_s, fitted by least squares.

    Attributes
    ----------
    k : float
        Stiffness coefficient (N/m^n).
    n : float
        The exponent (1: a linear spring; 1.5: Hertz).
    lam : float
        λ (s/m): the damping k λ δ^n grows with the penetration.
    surface : float
        x_s (m).
    cov : numpy.ndarray, shape (4, 4)
        Covariance of (k, n, lam, surface).
    sigma, n_samples, rss
        The residuals' standard deviation (N), samples fitted, residual sum (N²).
    """

    k: float
    n: float
    lam: float
    surface: float
    cov: np.ndarray = field(repr=False)
    sigma: float
    n_samples: int
    rss: float

    @property
    def aic(self) -> float:
        """Akaike's criterion n ln(RSS/n) + 2·4 (Gaussian residuals)."""
        return self.n_samples * math.log(self.rss / self.n_samples) + 8.0

    def interval(self, name: str, confidence: float = 0.95) -> tuple[float, float]:
        """The two-sided ``confidence`` interval of ``"k"``, ``"n"``, ``"lam"`` or ``"surface"``.

        Parameters
        ----------
        name : str
            The parameter.
        confidence : float, optional
            The level, in (0, 1) (default 0.95).

        Returns
        -------
        (float, float)
        """
        return _interval(self, ("k", "n", "lam", "surface"), self.n_samples, name, confidence)

    def stiffness_at(self, force: float) -> float:
        """The tangent stiffness df/dδ = n k δ^(n-1) at rest under ``force`` (N/m).

        Parameters
        ----------
        force : float
            The pressing force (N), > 0.

        Returns
        -------
        float
        """
        fd = positive_float("force", force)
        d = (fd / self.k) ** (1.0 / self.n)
        return self.n * self.k * d ** (self.n - 1.0)

    def predict(self, x: ArrayLike, xd: ArrayLike) -> np.ndarray:
        """The model's force (N) at positions ``x`` and velocities ``xd`` (never pulling).

        Parameters
        ----------
        x, xd : array_like
            Position (m) and velocity (m/s) along the axis.

        Returns
        -------
        numpy.ndarray
        """
        d = np.maximum(np.asarray(x, float) - self.surface, 0.0)
        return np.maximum(self.k * d**self.n * (1.0 + self.lam * np.asarray(xd, float)), 0.0)


#: The fields of each contact fit that a further fit starts from, and those of them
#: that must be positive (a stiffness, Hunt-Crossley's exponent).
_FIELDS = {KelvinVoigtFit: (("ke", "be", "surface"), ("ke",)),
           HuntCrossleyFit: (("k", "n", "lam", "surface"), ("k", "n"))}  # fmt: skip


def _check_fit(name: str, fit: object, kinds: tuple) -> None:
    """TypeError unless ``fit`` is one of ``kinds``; ValueError naming ``name.field`` for a
    field that is not a finite real number (or not positive where it must be)."""
    if not isinstance(fit, kinds):
        want = " or a ".join(k.__name__ for k in kinds)
        raise TypeError(f"{name} must be a {want}, got {type(fit).__name__}: {fit!r}")
    fields, positive = next(v for k, v in _FIELDS.items() if isinstance(fit, k))
    for field_name in fields:
        v = finite_float(f"{name}.{field_name}", getattr(fit, field_name))
        if field_name in positive and not v > 0.0:
            raise ValueError(f"{name}.{field_name} must be positive, got {v!r}")


def _hc_residual(p, x, xd, f, scale):
    # Levenberg-Marquardt's trial steps may overflow d**n (a huge n): an infinite
    # residual, which it rejects -- not a warning for the user
    with np.errstate(over="ignore", invalid="ignore"):
        return _hc_residual_raw(p, x, xd, f, scale)


def _hc_residual_raw(p, x, xd, f, scale):
    k, n, lam, xs = p[0] * scale[0], p[1], p[2] * scale[2], p[3] * scale[3]
    d = np.maximum(x - xs, 1e-300)
    dn = d**n
    g = 1.0 + lam * xd
    r = k * dn * g - f
    ln = np.log(d)
    J = np.column_stack([
        scale[0] * dn * g,
        k * dn * ln * g,
        scale[2] * k * dn * xd,
        -scale[3] * k * n * d ** (n - 1.0) * g,
    ])  # fmt: skip
    return r, J


def fit_hunt_crossley(x: ArrayLike, xd: ArrayLike, f: ArrayLike,
                      start: KelvinVoigtFit | None = None) -> HuntCrossleyFit:  # fmt: skip
    """Hunt–Crossley by nonlinear least squares (scipy) on samples in contact.

    Started from the Kelvin–Voigt fit (n = 1, k = k_e, λ = b_e/k_e, x_s its
    surface), by Levenberg–Marquardt, or, where that leaves the bounds (the surface
    below every sample's position, δ > 0; 0.2 <= n <= 5; k > 0), the bounded trust
    region.  The
    covariance is σ² (JᵀJ)⁻¹ at the solution, σ² = RSS/(n - 4).

    Parameters
    ----------
    x, xd, f : array_like
        Position (m), velocity (m/s) and measured force (N) of samples in contact.
    start : KelvinVoigtFit, optional
        The start (default: :func:`fit_kelvin_voigt` of the same samples): its
        ``ke`` (> 0), ``be`` and ``surface`` finite.

    Returns
    -------
    HuntCrossleyFit

    Examples
    --------
    >>> rng = np.random.default_rng(2)
    >>> x = 0.01 + 1e-3 * rng.random(3000)
    >>> xd = 0.02 * rng.standard_normal(3000)
    >>> f = 2e6 * (x - 0.01) ** 1.5 * (1 + 0.5 * xd) + 0.1 * rng.standard_normal(3000)
    >>> r = fit_hunt_crossley(x, xd, f)
    >>> round(r.n, 2), round(r.lam, 1)
    (1.5, 0.5)
    """
    from scipy.optimize import least_squares

    x, xd, f = _arrays(("x", x), ("xd", xd), ("f", f))
    if start is not None:
        _check_fit("start", start, (KelvinVoigtFit,))
    if f.size < 8:
        raise ValueError(f"Hunt-Crossley needs at least 8 samples in contact, got {f.size}")
    kv = fit_kelvin_voigt(x, xd, f) if start is None else start
    xmin = float(x.min())
    span = max(float(x.max()) - xmin, 1e-12)
    xs0 = min(kv.surface, xmin - 1e-3 * span)
    # refit k at n = 1 from the start's surface, then scale every parameter to O(1)
    scale = np.array([kv.ke, 1.0, max(kv.be / kv.ke, 1e-6), span])
    p0 = np.array([1.0, 1.0, (kv.be / kv.ke) / scale[2], xs0 / scale[3]])
    ub_xs = (xmin - 1e-9 * span) / scale[3]

    def fun(p):
        return _hc_residual(p, x, xd, f, scale)[0]

    def jac(p):
        return _hc_residual(p, x, xd, f, scale)[1]

    lb = [1e-12, 0.2, -np.inf, -np.inf]
    ub = [np.inf, 5.0, np.inf, ub_xs]
    p0[3] = min(p0[3], ub_xs - 1e-9)
    # Levenberg-Marquardt first (unbounded, as scipy's curve_fit: the fastest here); the
    # bounded trust region where it leaves the bounds (a surface beyond a sample, n
    # outside [0.2, 5], k <= 0) or fails
    sol = least_squares(fun, p0, jac=jac, method="lm", x_scale="jac", xtol=1e-12,
                        ftol=1e-12, gtol=1e-12, max_nfev=2000)  # fmt: skip
    inside = all(lo <= v <= hi for v, lo, hi in zip(sol.x, lb, ub, strict=True))
    if not (sol.success and inside):
        sol = least_squares(fun, p0, jac=jac, bounds=(lb, ub), method="trf", x_scale="jac",
                            xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=500)  # fmt: skip
    r, J = _hc_residual(sol.x, x, xd, f, scale)
    rss = float(r @ r)
    m = f.size
    s2 = rss / (m - 4)
    try:
        Cs = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        raise ValueError(
            "the contact samples do not determine Hunt-Crossley's k, n, lambda and the "
            "surface (a singular fit): the penetration barely varies"
        ) from None
    D = np.diag(scale)
    cov = D @ Cs @ D
    k, n, lam, xs = (float(v) for v in sol.x * scale)
    return HuntCrossleyFit(k, n, lam, xs, cov, math.sqrt(s2), m, rss)


#: The types of regressors and outputs :meth:`RecursiveLeastSquares.update` takes as
#: they are (exactly these: not bool); any other is checked and converted first.
_PLAIN = frozenset({float, int, np.float64})


class RecursiveLeastSquares:
    """Recursive least squares θ ← θ + K (y - φᵀθ), with forgetting, for online fits.

    P starts at ``p0`` I (a vague prior); each :meth:`update` costs O(p²) for p
    parameters, in plain floats (no numpy call per sample).  With forgetting 1 the
    estimate after N samples equals the batch least squares with the prior's weight
    1/p0 (the tests compare them).

    Parameters
    ----------
    n : int
        The number of parameters, 1 ... :data:`MAX_RLS_PARAMETERS` (1000).
    forgetting : float, optional
        ρ in (0, 1]: the weight of a sample k steps old is ρ^k (default 1: none).
    p0 : float, optional
        The initial covariance scale, > 0 (default 1e8).
    theta0 : sequence of float, optional
        The initial estimate, n finite numbers (default zeros).

    Examples
    --------
    >>> rls = RecursiveLeastSquares(2)
    >>> for u in range(1, 50):
    ...     _ = rls.update((u, 1.0), 3.0 * u + 2.0)
    >>> [round(v, 6) for v in rls.theta]
    [3.0, 2.0]

    The Kelvin-Voigt regressors are (x, 1, ẋ): θ = (k_e, -k_e x_s, b_e).
    """

    def __init__(self, n: int, forgetting: float = 1.0, p0: float = 1e8,
                 theta0=None) -> None:  # fmt: skip
        if isinstance(n, bool | np.bool_) or not isinstance(n, int | np.integer):
            raise TypeError(f"n must be an integer (the number of parameters), got {n!r}")
        if not 1 <= n <= MAX_RLS_PARAMETERS:
            raise ValueError(f"n must be 1 ... {MAX_RLS_PARAMETERS} parameters, got {n!r}")
        n = int(n)
        rho = positive_float("forgetting", forgetting)
        if rho > 1.0:
            raise ValueError(f"forgetting must be in (0, 1], got {forgetting!r}")
        p0 = positive_float("p0", p0)
        if not math.isfinite(p0):
            raise ValueError(f"p0 must be finite, got {p0!r}")
        self.n, self.forgetting = n, rho
        if theta0 is None:
            self.theta = [0.0] * n
        else:
            if isinstance(theta0, str | bytes):
                raise TypeError(f"theta0 must be {n} finite numbers, got {theta0!r}")
            th = _as_real_array("theta0", theta0)
            if th.shape != (n,):
                raise ValueError(f"theta0 must be {n} finite numbers (1-D), got {theta0!r}")
            self.theta = [float(v) for v in th]
        self.P = [[p0 if i == j else 0.0 for j in range(n)] for i in range(n)]
        self.samples = 0

    def update(self, phi, y: float) -> float:
        """One sample; the residual before it (y - φᵀθ with the old θ).

        Parameters
        ----------
        phi : sequence of float
            The regressors (n of them), finite real numbers.
        y : float
            The output, a finite real number.

        Returns
        -------
        float

        Raises
        ------
        TypeError
            ``phi`` not a sequence of real numbers (a string, booleans, complex
            numbers, ...), ``y`` not one real number.
        ValueError
            ``phi`` of another length or not 1-D, a NaN or an infinity in ``phi`` or
            ``y``, or a sample so large that the update overflows (the estimate is then
            left as it was).
        """
        n = self.n
        try:
            m = len(phi)
        except TypeError:
            raise TypeError(f"phi must be a sequence of {n} real numbers, "
                            f"got {_brief(phi)}") from None  # fmt: skip
        if m != n:
            raise ValueError(f"phi must have {n} entries, got {m}")
        # plain floats (and ints) go straight on, their finiteness checked by the update's
        # own denominator and residual; anything else is checked and converted first
        if n == 3:
            a, b, c = phi
            plain = type(a) in _PLAIN and type(b) in _PLAIN and type(c) in _PLAIN
        else:
            plain = all(type(v) in _PLAIN for v in phi)
        if not (plain and type(y) in _PLAIN):
            phi, y = self._checked(phi, y)
        try:
            return self._update3(phi, y) if n == 3 else self._update(phi, y)
        except OverflowError:  # an int beyond the float range, met before any change
            self._refuse(phi, y, "input", math.inf)

    def _checked(self, phi, y) -> tuple[list, float]:
        """``phi`` as n floats and ``y`` as a float, or an error naming the one at fault."""
        n = self.n
        if isinstance(phi, str | bytes) or any(
            isinstance(v, bool | np.bool_ | str | bytes) for v in phi
        ):  # numpy would read True as 1.0 beside floats
            raise TypeError(f"phi must be a sequence of {n} real numbers, got {_brief(phi)}")
        try:
            arr = _as_real_array("phi", phi)
        except TypeError as exc:
            head = str(exc).split(", got ", 1)[0]
            raise TypeError(f"{head}, got {_brief(phi)}") from None
        except ValueError:
            raise ValueError(f"phi must be finite: {_brief(phi)} is not finite (a NaN, an "
                             "infinity or a number beyond the float range)") from None  # fmt: skip
        if arr.shape != (n,):
            raise ValueError(f"phi must be {n} real numbers (1-D), got {_brief(phi)}")
        try:
            yv = finite_float("y", y)
        except TypeError as exc:
            head = str(exc).split(", got ", 1)[0]
            raise TypeError(f"{head}, got {_brief(y)}") from None
        except ValueError:
            raise ValueError(f"y must be finite: {_brief(y)} is not finite") from None
        return [float(v) for v in arr], yv

    def _refuse(self, phi, y, what: str, value: float):
        """The error for a sample the update could not take (the state unchanged)."""
        self._checked(phi, y)  # a NaN or an infinity in phi or y: named
        why = ("the sample overflows it (rescale phi and y)" if not math.isfinite(value)
               else "P is no longer positive definite")  # fmt: skip
        raise ValueError(f"the update's {what} is {value!r} for phi = {_brief(phi)} and "
                         f"y = {_brief(y)}: {why}")  # fmt: skip

    def _update(self, phi, y: float) -> float:
        """:meth:`update` for any n, on checked input."""
        n, P, th = self.n, self.P, self.theta
        Pphi = [sum(P[i][j] * phi[j] for j in range(n)) for i in range(n)]
        den = self.forgetting + sum(phi[i] * Pphi[i] for i in range(n))
        if not (den > 0.0 and math.isfinite(den)):
            self._refuse(phi, y, "denominator", den)
        e = y - sum(phi[i] * th[i] for i in range(n))
        if not math.isfinite(e):
            self._refuse(phi, y, "residual", e)
        K = [v / den for v in Pphi]
        for i in range(n):
            th[i] += K[i] * e
        inv = 1.0 / self.forgetting
        for i in range(n):
            Ki = K[i]
            row = P[i]
            for j in range(n):
                row[j] = (row[j] - Ki * Pphi[j]) * inv
        self.samples += 1
        return e

    def _update3(self, phi, y: float) -> float:
        """:meth:`update` unrolled for three parameters (Kelvin-Voigt's): the same
        operations on P's rows without the loops (P stays as the general update keeps
        it, row by row)."""
        a, b, c = phi
        P0, P1, P2 = self.P
        th = self.theta
        u0 = P0[0] * a + P0[1] * b + P0[2] * c
        u1 = P1[0] * a + P1[1] * b + P1[2] * c
        u2 = P2[0] * a + P2[1] * b + P2[2] * c
        den = self.forgetting + (a * u0 + b * u1 + c * u2)
        if not (den > 0.0 and math.isfinite(den)):
            self._refuse(phi, y, "denominator", den)
        e = y - (a * th[0] + b * th[1] + c * th[2])
        if not math.isfinite(e):
            self._refuse(phi, y, "residual", e)
        k0, k1, k2 = u0 / den, u1 / den, u2 / den
        th[0] += k0 * e
        th[1] += k1 * e
        th[2] += k2 * e
        inv = 1.0 / self.forgetting
        P0[0] = (P0[0] - k0 * u0) * inv
        P0[1] = (P0[1] - k0 * u1) * inv
        P0[2] = (P0[2] - k0 * u2) * inv
        P1[0] = (P1[0] - k1 * u0) * inv
        P1[1] = (P1[1] - k1 * u1) * inv
        P1[2] = (P1[2] - k1 * u2) * inv
        P2[0] = (P2[0] - k2 * u0) * inv
        P2[1] = (P2[1] - k2 * u1) * inv
        P2[2] = (P2[2] - k2 * u2) * inv
        self.samples += 1
        return e


@dataclass(frozen=True)
class ContactEstimate:
    """What a log says about the contact: the fits, the surface, the model supported.

    Attributes
    ----------
    segments : list of ContactSegment
        The stretches of contact found.
    threshold : float
        The detection threshold used (N).
    kelvin_voigt : KelvinVoigtFit
    hunt_crossley : HuntCrossleyFit or None
        None where the fit failed (its reason in ``notes``).
    model : {"kelvin-voigt", "hunt-crossley"}
        The model the data support: Hunt–Crossley where its AIC is smaller and its
        interval of n at :data:`MODEL_CONFIDENCE` (0.99, or ``confidence`` if higher)
        excludes 1, else Kelvin–Voigt.
    confidence : float
        The level of the intervals behind ``model``.
    fd : float
        The force (N) at which a Hunt–Crossley contact's tangent stiffness is taken
        (the median pressing force in contact).
    notes : tuple of str
    sensor_fit : SensorFit or None
        The sensor's cut-off and delay (:func:`~fti_analysis.identify.fit_sensor`)
        fitted through the model supported; then ``kelvin_voigt`` and
        ``hunt_crossley`` are each fitted through a sensor fitted with it (every
        sample from ``max_delay`` on: their AICs compare).  None where it was not
        fitted (the reason in ``notes``).
    bias : float
        The free-space reading (N) removed from the force before the fits.
    approach_speed : float
        The logged speed (m/s) at which the tool crossed the surface of the model
        supported on its first contact (linear between samples): the impact's.
    """

    segments: list
    threshold: float
    kelvin_voigt: KelvinVoigtFit
    hunt_crossley: HuntCrossleyFit | None
    model: str
    confidence: float
    fd: float
    notes: tuple = ()
    sensor_fit: object = None
    bias: float = 0.0
    approach_speed: float = math.nan

    def sensor(self):
        """The identified sensor for a design (:class:`fti_analysis.design.Sensor`).

        Returns
        -------
        fti_analysis.design.Sensor

        Raises
        ------
        ValueError
            The sensor was not fitted (``identify(..., sensor=False)``, or a log that
            does not allow it: the reason is in :attr:`notes`).
        """
        if self.sensor_fit is None:
            why = "; ".join(n for n in self.notes if n.startswith("sensor")) or (
                "identify(..., sensor=False)")
            raise ValueError(f"the sensor was not identified from this log ({why})")
        return self.sensor_fit.sensor()

    def design_inputs(self, confidence: float = 0.95) -> dict:
        """What :meth:`fti_analysis.design.ForceLoop.design` and ``pose_force_loop`` take.

        Parameters
        ----------
        confidence : float, optional
            The level of the stiffness range (default 0.95).

        Returns
        -------
        dict
            ``ke_min``, ``ke_max`` (:meth:`ke_range`), ``sensor`` (:meth:`sensor`, or
            None where it was not fitted) and ``T`` (the log's tick, or None).
        """
        lo, hi = self.ke_range(confidence)
        fit = self.sensor_fit
        return {"ke_min": lo, "ke_max": hi,
                "sensor": None if fit is None else fit.sensor(),
                "T": None if fit is None else fit.T}  # fmt: skip

    @property
    def surface(self) -> float:
        """The surface position x_s (m) of the model supported."""
        m = self.hunt_crossley if self.model == "hunt-crossley" else self.kelvin_voigt
        return m.surface

    def ke_range(self, confidence: float = 0.95) -> tuple[float, float]:
        """The stiffness range (N/m) for a design: the ``confidence`` interval of k_e.

        For Kelvin–Voigt, k_e's interval.  For Hunt–Crossley, the tangent stiffness
        n k δ^(n-1) at rest under :attr:`fd` over the interval of (k, n) (the ends
        of n's interval with k's, by the delta method on ln k_t): the stiffness the
        linear loop sees at the operating force.

        Parameters
        ----------
        confidence : float, optional
            The level, in (0, 1) (default 0.95).

        Returns
        -------
        (float, float)
        """
        c = _confidence(confidence)
        if self.model == "kelvin-voigt":
            lo, hi = self.kelvin_voigt.interval("ke", c)
            return (max(lo, 0.0), hi)
        hc = self.hunt_crossley
        kt = hc.stiffness_at(self.fd)
        # ln k_t = ln n + ln k + (n-1)/n (ln fd - ln k): gradient in (k, n)
        lf, lk = math.log(self.fd), math.log(hc.k)
        g = np.array([(1.0 - (hc.n - 1.0) / hc.n) / hc.k,
                      1.0 / hc.n + (lf - lk) / hc.n**2, 0.0, 0.0])  # fmt: skip
        s = math.sqrt(float(g @ hc.cov @ g))
        h = _t_quantile(hc.n_samples - 4, c) * s
        return (kt * math.exp(-h), kt * math.exp(h))


def identify_contact(t: ArrayLike, f: ArrayLike, x: ArrayLike, xd: ArrayLike, *,
                     threshold: float | None = None, confidence: float = 0.95,
                     hunt_crossley: bool = True, sensor: bool = True,
                     max_delay: int = 10,
                     bias: float | None = None) -> ContactEstimate:  # fmt: skip
    """Detect contact in a log and fit both contact models to the samples in it.

    Parameters
    ----------
    t, f, x, xd : array_like
        Times (s), measured pressing force (N), position (m) and velocity (m/s) along
        the axis (into the wall).
    threshold : float, optional
        The contact detection threshold (N); default :func:`detect_contact`'s.
    confidence : float, optional
        The level of the intervals (default 0.95); the model is decided at
        :data:`MODEL_CONFIDENCE` (0.99) or this, if higher.
    hunt_crossley : bool, optional
        Also fit Hunt–Crossley (default True).
    sensor : bool, optional
        Also fit the sensor's cut-off and delay (:func:`fit_sensor`, default True),
        once through each model; the model is then chosen on those fits, and keeps
        its sensor.
        A log that is not uniformly sampled is fitted without it (noted).
    max_delay : int, optional
        The largest sensor delay tried (ticks; default 10).
    bias : float, optional
        The sensor's reading in free space (N), removed before the fits.  Default:
        the median reading of the free approach (the samples before the first contact
        whose position is short of Kelvin–Voigt's surface by the largest penetration,
        at least :data:`MIN_BIAS_SAMPLES` of them; else 0, noted).  Give 0 for none.
        At most :data:`MAX_BIAS_RATIO` (1e6) times the largest |force| of the log.

    Returns
    -------
    ContactEstimate

    Notes
    -----
    Without the sensor the fits take the measured force for the true one: a filter
    and a delay make the force lag the position, which reads as a negative damping
    (k_e x(t - Δ) ≈ k_e x(t) - k_e Δ ẋ) and a stiffness low by several per cent on
    a bouncing approach.

    Examples
    --------
    >>> rng = np.random.default_rng(3)
    >>> t = np.arange(4000) * 1e-3
    >>> x = 0.005 * np.sin(2 * np.pi * 0.5 * t) + 0.003
    >>> xd = 0.005 * np.pi * np.cos(2 * np.pi * 0.5 * t)
    >>> f = np.maximum(4e4 * x + 50.0 * xd, 0.0) * (x > 0) + 0.05 * rng.standard_normal(4000)
    >>> est = identify_contact(t, f, x, xd)
    >>> est.model, [round(v, -2) for v in est.ke_range()]
    ('kelvin-voigt', [40000.0, 40000.0])
    """
    t, f, x, xd = _arrays(("t", t), ("f", f), ("x", x), ("xd", xd))
    _increasing(t)
    c = _confidence(confidence)
    if not isinstance(hunt_crossley, bool):
        raise TypeError(f"hunt_crossley must be True or False, got {hunt_crossley!r}")
    if not isinstance(sensor, bool):
        raise TypeError(f"sensor must be True or False, got {sensor!r}")
    b0 = 0.0 if bias is None else _finite_float("bias", bias)
    segs, thr = detect_contact(t, f, threshold)
    notes = []
    idx = np.concatenate([np.arange(s.start, s.stop) for s in segs])
    if bias is not None:
        fmax = float(np.max(np.abs(f)))
        if abs(b0) > MAX_BIAS_RATIO * fmax:
            raise ValueError(
                f"bias = {bias!r} N is beyond {MAX_BIAS_RATIO:g} times the log's largest "
                f"force ({fmax:.6g} N): not a free-space reading of this log"
            )
    else:
        # the free approach: before the first contact and a whole penetration short of
        # Kelvin-Voigt's surface (a soft wall's first touch, below the threshold, and
        # a convex wall's intercept beyond its true surface stay out)
        kv = fit_kelvin_voigt(x[idx], xd[idx], f[idx])
        reach = float(x[idx].max()) - kv.surface
        free = np.flatnonzero(x[: segs[0].start] < kv.surface - abs(reach))
        if free.size < MIN_BIAS_SAMPLES:
            notes.append(f"no bias removed: {free.size} samples of free approach, a "
                         f"penetration short of the surface, before the first contact "
                         f"(fewer than {MIN_BIAS_SAMPLES})")  # fmt: skip
        else:
            b0 = float(np.median(f[free]))
    fb = f - b0
    kv = fit_kelvin_voigt(x[idx], xd[idx], fb[idx])
    hc = None
    if hunt_crossley:
        # through the sensor this is only the start: the first 2 s of contact suffice
        ih = idx
        if sensor and t.size > 1:
            ih = idx[t[idx] <= t[segs[0].start] + 2.0]
            ih = idx if ih.size < 50 else ih
        try:
            hc = fit_hunt_crossley(x[ih], xd[ih], fb[ih],
                                   kv if ih is idx else None)  # fmt: skip
        except ValueError as exc:
            notes.append(f"Hunt-Crossley not fitted: {exc}")
    f = fb
    sfit = sfit_hc = None
    if sensor:
        # the sensor fitted on each model's basis: the one the data support keeps it
        from ._sensor import fit_sensor

        try:
            sfit = fit_sensor(t, f, x, xd, kv, max_delay=max_delay, confidence=c)
        except ValueError as exc:
            if "uniformly sampled" not in str(exc):
                raise
            notes.append(f"sensor not fitted: {exc}")
        if sfit is not None:
            kv = sfit.contact
            if hc is not None:
                try:
                    sfit_hc = fit_sensor(t, f, x, xd, hc, max_delay=max_delay, confidence=c)
                    hc = sfit_hc.contact
                except ValueError as exc:
                    notes.append(f"Hunt-Crossley not fitted through the sensor: {exc}")
                    hc = None
    model = "kelvin-voigt"
    if hunt_crossley:
        if hc is not None:
            cm = max(c, MODEL_CONFIDENCE)
            lo, hi = hc.interval("n", cm)
            if hc.aic < kv.aic and not lo <= 1.0 <= hi:
                model = "hunt-crossley"
            elif lo <= 1.0 <= hi:
                notes.append(f"Hunt-Crossley's n = {hc.n:.4g}, interval [{lo:.4g}, {hi:.4g}]"
                             f" at {cm:g}: the linear spring is not rejected")  # fmt: skip
            else:
                notes.append(f"Kelvin-Voigt's AIC ({kv.aic:.6g}) is below Hunt-Crossley's "
                             f"({hc.aic:.6g}), n = {hc.n:.4g}")  # fmt: skip
    if sfit_hc is not None and model == "hunt-crossley":
        sfit = sfit_hc
    if sfit is not None:
        notes.extend(f"sensor: {n}" for n in sfit.notes)
    fd = float(np.median(f[idx]))
    xs = (hc if model == "hunt-crossley" else kv).surface
    return ContactEstimate(segs, thr, kv, hc, model, c, fd, tuple(notes), sfit, b0,
                           _crossing_speed(x, xd, xs, segs[0].start))  # fmt: skip


def _crossing_speed(x: np.ndarray, xd: np.ndarray, xs: float, start: int) -> float:
    """ẋ where x first reaches xs going in, searched back from the contact's start."""
    i = min(start, x.size - 1)
    while i > 0 and x[i] >= xs:
        i -= 1
    if x[i] >= xs or i + 1 >= x.size:  # in contact from the log's start
        return float(xd[i])
    w = (xs - x[i]) / (x[i + 1] - x[i])
    return float(xd[i] + w * (xd[i + 1] - xd[i]))


def identify(log, *, threshold: float | None = None, confidence: float = 0.95,
             hunt_crossley: bool = True, sensor: bool = True,
             max_delay: int = 10, bias: float | None = None) -> ContactEstimate:  # fmt: skip
    """:func:`identify_contact` on a :class:`~fti_analysis.identify.ContactLog`.

    The log's velocity where it has one, else its estimate
    (:meth:`~fti_analysis.identify.ContactLog.velocity`).

    Parameters
    ----------
    log : ContactLog
        The log.
    threshold, confidence, hunt_crossley, sensor, max_delay, bias
        As :func:`identify_contact`.

    Returns
    -------
    ContactEstimate

    Examples
    --------
    >>> from fti_analysis.identify import ContactLog
    >>> t = np.arange(3000) * 1e-3
    >>> x = 0.4 + 4e-4 * np.clip(t - 0.5, 0.0, None) * (1 + 0.2 * np.sin(6 * t))
    >>> log = ContactLog.from_arrays(t, 5e4 * (x - 0.4), x)
    >>> est = identify(log, hunt_crossley=False)
    >>> est.model, round(est.kelvin_voigt.ke), round(est.surface, 6)
    ('kelvin-voigt', 50000, 0.4)
    """
    from ._log import ContactLog

    if not isinstance(log, ContactLog):
        raise TypeError(f"log must be a fti_analysis.identify.ContactLog, got {log!r}")
    return identify_contact(log.t, log.f, log.x, log.velocity(), threshold=threshold,
                            confidence=confidence, hunt_crossley=hunt_crossley,
                            sensor=sensor, max_delay=max_delay, bias=bias)  # fmt: skip
