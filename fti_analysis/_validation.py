"""Input checks shared by the public functions: clear errors that name the parameter."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["as_positive", "as_nonnegative", "as_finite", "scalar_or_array"]


def _as_real_array(name: str, value: ArrayLike) -> np.ndarray:
    if isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real number or array of them, got {value!r}") from exc
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or infinity), got {value!r}")
    return arr


def as_finite(name: str, value: ArrayLike) -> np.ndarray:
    """Return ``value`` as a float array, or raise if it holds NaN or infinity."""
    return _as_real_array(name, value)


def as_positive(name: str, value: ArrayLike) -> np.ndarray:
    """Return ``value`` as a float array, or raise unless every entry is finite and > 0."""
    arr = _as_real_array(name, value)
    if np.any(arr <= 0):
        raise ValueError(f"{name} must be positive, got {value!r}")
    return arr


def as_nonnegative(name: str, value: ArrayLike) -> np.ndarray:
    """Return ``value`` as a float array, or raise unless every entry is finite and >= 0."""
    arr = _as_real_array(name, value)
    if np.any(arr < 0):
        raise ValueError(f"{name} must be non-negative, got {value!r}")
    return arr


def scalar_or_array(arr: np.ndarray) -> float | np.ndarray:
    """Return a Python float for 0-d arrays, the array otherwise."""
    return float(arr) if arr.ndim == 0 else arr
