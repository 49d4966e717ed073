"""The robot's effective mass along the force axis, from a log with the actuation force.

Along the pressing axis the robot is taken as one mass m_r driven by the actuation force
u (N, > 0 into the wall) and held back by the contact force f (N, > 0 pressing):

    m_r ẍ = u - f + c,

with c a constant bias (residual gravity, Coulomb friction of one sign, an offset of the
force command).  The model is linear in (m_r, c): :func:`fit_effective_mass` solves it by
least squares over every sample, with the acceleration ẍ from the logged velocity by
fourth-order finite differences (from the position where no velocity was logged), and
gives intervals from the residual variance (Student's t, as the contact fits do).
:func:`effective_mass` does it on a :class:`~fti_analysis.identify.ContactLog` that has
the ``u`` column.  Positions and forces alone do not determine the mass: without u,
any m_r fits the same log.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .._validation import _as_real_array
from ._contact import _confidence, _interval
from ._log import MIN_SAMPLES, ContactLog

__all__ = ["MassFit", "fit_effective_mass", "effective_mass"]

#: The parameters of a :class:`MassFit`, in the order of its ``cov``.
_NAMES = ("mass", "bias")

#: Nodes of the finite differences: five, for fourth order in the sample period.
_NODES = 5

#: An acceleration varying by less than this many rounding errors of its own finite
#: differences does not vary at all (a constant velocity, a constant acceleration).
_ROUNDING = 100.0


@dataclass(frozen=True)
class MassFit:
    """The effective mass m_r and bias c of m_r ẍ = u - f + c, fitted by least squares.

    Attributes
    ----------
    mass : float
        The effective mass along the force axis, m_r (kg), > 0.
    bias : float
        The constant force c (N), > 0 pushing into the wall.
    cov : numpy.ndarray, shape (2, 2)
        Covariance of (mass, bias): σ² (AᵀA)⁻¹ with σ² = RSS / (n_samples - 2), read-only.
    sigma : float
        The residuals' standard deviation (N): the noise of u - f where the model holds.
    rss : float
        Residual sum of squares (N²).
    n_samples : int
        Samples fitted.
    confidence : float
        The default level of :meth:`interval`, in (0, 1).
    """

    mass: float
    bias: float
    cov: np.ndarray = field(repr=False, compare=False)
    sigma: float
    rss: float
    n_samples: int
    confidence: float = 0.95

    def interval(self, name: str = "mass", confidence: float | None = None) -> tuple[float, float]:
        """The two-sided interval of ``"mass"`` or ``"bias"``: value ± t sqrt(cov[i, i]).

        Parameters
        ----------
        name : {"mass", "bias"}, optional
            The parameter; default ``"mass"``.
        confidence : float, optional
            The level, in (0, 1); default the fit's :attr:`confidence`.

        Returns
        -------
        (float, float)
            Student's t with n_samples - 2 degrees of freedom.
        """
        level = self.confidence if confidence is None else confidence
        return _interval(self, _NAMES, self.n_samples, name, level)


def _series(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a 1-D float array, or an error naming ``name`` (and the first bad index)."""
    if value is None:
        raise TypeError(f"{name} is required, got None")
    try:
        arr = _as_real_array(name, value)
    except ValueError:  # a NaN or infinity (or an int past the float range): find where
        try:
            arr = np.asarray(value, dtype=float)
        except OverflowError as exc:
            raise ValueError(f"{name} holds a number beyond the float range") from exc
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one value per sample), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(
            f"{name} is not finite at index {bad[0]} ({arr[bad[0]]}); {bad.size} NaN or "
            f"infinite value(s) in all"
        )
    return arr


def _weights(t: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Five-point finite-difference weights of the ``order``-th derivative at each time.

    Returns ``(index, w)`` of shape (N, 5): the derivative at ``t[k]`` is
    ``w[k] @ v[index[k]]``.  The nodes are the sample and two either side (the first or
    last five at the two ends); the weights are exact for polynomials of degree 4 on
    those times, so uneven sampling is handled (Fornberg's weights, by a Vandermonde
    solve on times scaled to the stencil's span).
    """
    n = t.size
    start = np.clip(np.arange(n) - _NODES // 2, 0, n - _NODES)
    index = start[:, None] + np.arange(_NODES)
    span = t[index[:, -1]] - t[index[:, 0]]
    s = (t[index] - t[:, None]) / span[:, None]  # |s| <= 1: well conditioned
    V = s[:, None, :] ** np.arange(_NODES)[None, :, None]  # V[k, p, j] = s_j ** p
    rhs = np.zeros((n, _NODES, 1))
    rhs[:, order, 0] = math.factorial(order)  # d^order/ds^order s^p at s = 0
    w = np.linalg.solve(V, rhs)[..., 0] / span[:, None] ** order
    return index, w


def _acceleration(t: np.ndarray, xd: np.ndarray | None, x: np.ndarray) -> tuple[np.ndarray, float]:
    """ẍ at every sample (from ``xd``, else from ``x``), and its rounding-error scale."""
    v, order = (x, 2) if xd is None else (xd, 1)
    index, w = _weights(t, order)
    terms = w * v[index]
    a = terms.sum(axis=1)
    rounding = float(np.finfo(float).eps * np.abs(terms).sum(axis=1).max())
    return a, rounding


def fit_effective_mass(
    t: ArrayLike,
    x: ArrayLike,
    xd: ArrayLike | None,
    u: ArrayLike,
    f: ArrayLike,
    *,
    confidence: float = 0.95,
) -> MassFit:
    """The effective mass along the force axis: m_r ẍ = u - f + c by linear least squares.

    One solve over every sample of u - f = m_r ẍ - c in (m_r, c), the covariance
    σ² (AᵀA)⁻¹ with σ² = RSS / (n - 2).  The acceleration ẍ is taken from ``xd`` by
    five-point finite differences, fourth-order in the sample period (weights for each
    sample's own five times, centred inside, one-sided at the two first and last
    samples), or, with ``xd=None``, as the second derivative of ``x`` the same way.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), strictly increasing, not necessarily even.
    x : array_like, shape (N,)
        The tool's position along the axis (m, into the wall); the acceleration comes
        from it only where ``xd`` is None.
    xd : array_like, shape (N,), or None
        The tool's velocity along the axis (m/s); None takes ẍ from ``x`` (much
        noisier: see Notes).
    u : array_like, shape (N,)
        The actuation force along the axis (N, > 0 pushing into the wall).
    f : array_like, shape (N,)
        The contact force along the axis (N, > 0 pressing): the measured force, or a
        contact model's force where the sensor's lag matters.
    confidence : float, optional
        The default level of :meth:`MassFit.interval`, in (0, 1); default 0.95.

    Returns
    -------
    MassFit

    Raises
    ------
    ValueError
        A NaN or infinity (naming the parameter and the first index), a parameter that
        is not 1-D or has another length than ``t``, fewer than 5 samples, ``t`` not
        strictly increasing, an acceleration that does not vary over the log (m_r ẍ
        and c cannot be told apart: the mass is not identifiable), a fitted mass that
        is not positive (the log does not allow the effective mass), a confidence
        outside (0, 1).
    TypeError
        A parameter that is not numbers.

    Notes
    -----
    Accuracy.  With white noise in u and f only, the fit is unbiased and its interval
    exact for Gaussian noise, up to the finite differences' error: for motion at
    ω rad/s sampled every Δt the acceleration is off by the fraction (ωΔt)⁴/30
    (6e-6 at 18.5 Hz and 1 kHz; the central differences of :func:`numpy.gradient`
    are off by (ωΔt)²/6, 2.3e-3, which alone put the truth outside the 95 % interval
    on 20 of 20 seeds of the tests' 3.7-kg log).  Measured in
    ``tests/test_identify_mass.py`` on 2-s, 1-kHz presses in steady contact with a
    Kelvin–Voigt wall (solve_ivp reference, 0.1 N noise on f, 0.05 N on u, 20 seeds):
    the mass within 0.08 % (3.7 kg) and 0.6 % (1.5 kg) of the truth, the 95 %
    interval holding it on 19 and 19 of 20 seeds; noise-free, within 5e-6.

    What biases it:

    * noise in ``xd`` (σ_v) becomes noise σ_a ≈ 0.95 σ_v / Δt in ẍ, which pulls the
      mass down by the factor var(ẍ) / (var(ẍ) + σ_a²); from ``x`` alone
      σ_a ≈ 3.1 σ_x / Δt² (3 m/s² for 1 um at 1 kHz): log the velocity or filter;
    * a jump in the acceleration (an impact on a damped wall, whose force jumps by
      b_e ẋ at the first touch; stick–slip) defeats any finite difference at the four
      samples around it: on the tests' logs with the impact and bounces the mass
      stays within 0.4 %, but for 1.5 kg the interval holds it on 0 of 20 seeds;
      where the interval matters, fit a window in steady contact
      (:meth:`ContactLog.slice`);
    * what the model leaves out: the mass is one constant (a robot's operational-space
      inertia varies with its pose: the fit averages over the log's poses),
      velocity-dependent forces (viscous friction, Coriolis) and a lag between the
      command u and the drive's actual force.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(2000) * 1e-3
    >>> w = 2 * np.pi * 5.0
    >>> x, xd = -0.02 / w * np.cos(w * t), 0.02 * np.sin(w * t)  # m, m/s
    >>> f = 20.0 + 3.0 * np.sin(3 * w * t)                      # N, the contact force
    >>> u = 3.7 * 0.02 * w * np.cos(w * t) + f - 1.5            # m ẍ + f - c, c = 1.5 N
    >>> fit = fit_effective_mass(t, x, xd, u + 0.1 * rng.standard_normal(2000), f)
    >>> round(fit.mass, 2), round(fit.bias, 2), fit.n_samples
    (3.7, 1.5, 2000)
    >>> lo, hi = fit.interval("mass")
    >>> bool(lo < 3.7 < hi), round(hi - lo, 3)
    (True, 0.02)
    """
    c = _confidence(confidence)
    named = [("t", t), ("x", x), ("u", u), ("f", f)]
    if xd is not None:
        named.insert(2, ("xd", xd))
    arrays = {name: _series(name, value) for name, value in named}
    n = arrays["t"].size
    for name, arr in arrays.items():
        if arr.size != n:
            raise ValueError(
                f"{name} has {arr.size} samples but t has {n}: one value per sample each"
            )
    if n < MIN_SAMPLES:
        raise ValueError(f"the effective mass needs at least {MIN_SAMPLES} samples, got {n}")
    tt = arrays["t"]
    bad = np.diff(tt) <= 0.0
    if bad.any():
        i = int(np.argmax(bad)) + 1
        raise ValueError(
            f"t must be strictly increasing: t[{i}] = {float(tt[i])!r} does not follow "
            f"t[{i - 1}] = {float(tt[i - 1])!r}"
        )
    a, rounding = _acceleration(tt, arrays.get("xd"), arrays["x"])
    spread = float(np.std(a))
    if not spread > _ROUNDING * rounding:
        source = "xd" if xd is not None else "x"
        raise ValueError(
            f"the acceleration from {source} does not vary over the log (standard deviation "
            f"{spread:.3g} m/s^2): the effective mass is not identifiable from it (m_r * "
            f"acceleration and the bias c cannot be told apart); log a motion that speeds "
            f"up and slows down"
        )
    y = arrays["u"] - arrays["f"]
    A = np.column_stack([a, -np.ones(n)])
    theta, _, _, _ = np.linalg.lstsq(A, y, rcond=None)
    mass, bias = (float(v) for v in theta)
    r = y - A @ theta
    rss = float(r @ r)
    s2 = rss / (n - 2)
    cov = s2 * np.linalg.inv(A.T @ A)
    cov.flags.writeable = False
    if not mass > 0.0:
        raise ValueError(
            f"the fitted mass is not positive (m_r = {mass:.6g} kg, standard error "
            f"{math.sqrt(cov[0, 0]):.3g} kg): the log does not allow the effective mass; "
            f"check the signs (u pushes into the wall, f is the force on the wall) and "
            f"that u accelerates the robot"
        )
    return MassFit(mass, bias, cov, math.sqrt(s2), rss, n, c)


def effective_mass(
    log: ContactLog, f: ArrayLike | None = None, confidence: float = 0.95
) -> MassFit:
    """:func:`fit_effective_mass` on a :class:`~fti_analysis.identify.ContactLog` with ``u``.

    The acceleration comes from the log's ``xd`` where it was logged, else from its
    ``x`` directly (one fourth-order second derivative: not through
    :meth:`ContactLog.velocity`, whose second-order central differences would bias the
    mass by (ωΔt)²/6).

    Parameters
    ----------
    log : ContactLog
        The log; it must have the actuation force ``u``.
    f : array_like, shape (N,), optional
        The contact force per sample (N, > 0 pressing): a contact model's force, say,
        where the sensor lags; default the log's measured ``f``.
    confidence : float, optional
        The default level of the fit's intervals, in (0, 1); default 0.95.

    Returns
    -------
    MassFit

    Raises
    ------
    TypeError
        ``log`` is not a ContactLog.
    ValueError
        The log has no ``u``, and what :func:`fit_effective_mass` refuses.

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> w = 2 * np.pi * 4.0
    >>> xd = 0.01 * np.sin(w * t)
    >>> f = np.full(1000, 10.0)
    >>> u = 2.5 * 0.01 * w * np.cos(w * t) + f          # m ẍ + f, no bias
    >>> log = ContactLog.from_arrays(t, f, np.zeros(1000), xd=xd, u=u)
    >>> round(effective_mass(log).mass, 3)
    2.5
    """
    if not isinstance(log, ContactLog):
        raise TypeError(f"log must be a fti_analysis.identify.ContactLog, got {log!r}")
    if log.u is None:
        raise ValueError(
            "the log has no actuation force u: the effective mass is not identifiable from "
            "positions and forces alone"
        )
    force = log.f if f is None else f
    return fit_effective_mass(log.t, log.x, log.xd, log.u, force, confidence=confidence)
