"""Stability bounds of the adaptive law (17): the paper's Taylor bound (32) and exact ones."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._validation import as_positive, scalar_or_array

__all__ = ["taylor_eta_bound"]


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
        bλ/(bλ + m), broadcast over the inputs; a float for scalar inputs.

    Raises
    ------
    ValueError
        If any of m, b, lam is not finite and positive.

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
    blam = b_ * lam_
    return scalar_or_array(blam / (blam + m_))
