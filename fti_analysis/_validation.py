"""Input checks shared by the public functions: clear errors that name the parameter."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "as_positive",
    "as_nonnegative",
    "as_finite",
    "positive_float",
    "nonnegative_float",
    "finite_float",
    "as_count",
    "samples_per_period",
    "check_joint_limits",
    "scalar_or_array",
    "as_perturbation",
    "broadcast_named",
]


def _as_real_array(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a float array, or raise naming ``name``.

    TypeError for what is not a real number or an array of them: booleans, strings,
    complex numbers and complex arrays (numpy would otherwise keep only their real
    part), arrays of strings or booleans, and object arrays holding something that is
    not a real number (None, a list, ...).  ValueError for NaN or infinity, including
    a Python integer too large for a float.
    """
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    if isinstance(value, complex | np.complexfloating):
        raise TypeError(f"{name} must be a real number, got the complex number {value!r}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:  # e.g. a ragged nested list
        raise TypeError(f"{name} must be a real number or array of them, got {value!r}") from exc
    if raw.dtype.kind == "c":
        raise TypeError(f"{name} must be real, got a complex array {value!r}")
    if raw.dtype.kind not in "iufO":  # bool, str, bytes, datetime, void, ...
        raise TypeError(
            f"{name} must be a real number or array of them, got dtype {raw.dtype}: {value!r}"
        )
    if raw.dtype.kind == "O" and any(
        x is None or isinstance(x, bool | np.bool_ | str | bytes | complex | np.complexfloating)
        for x in raw.flat
    ):  # numpy would turn None into NaN, "1" into 1.0 and drop an imaginary part
        raise TypeError(f"{name} must be a real number or array of them, got {value!r}")
    try:
        arr = raw.astype(float, copy=False)
    except OverflowError as exc:  # a Python int beyond the float range
        raise ValueError(f"{name} must be finite (no NaN or infinity), got {value!r}") from exc
    except (TypeError, ValueError) as exc:  # object arrays holding None, complex, ...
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


def broadcast_named(*named: tuple[str, np.ndarray]) -> tuple[int, ...]:
    """The shape that the named arrays broadcast to, or a ValueError naming two of them.

    ``named`` are ``(name, array)`` pairs, in the order of the function's parameters.
    Where they do not broadcast, the message names the first parameter that breaks it
    and an earlier one it does not broadcast with, each with its shape (numpy's own
    message says "arg 0" and "arg 1", or only the shapes).

    Examples
    --------
    >>> broadcast_named(("m", np.ones(2)), ("b", np.ones(())), ("lam", np.ones((3, 2))))
    (3, 2)
    >>> broadcast_named(("m", np.ones(2)), ("b", np.ones(3)))
    Traceback (most recent call last):
        ...
    ValueError: b with shape (3,) does not broadcast with m with shape (2,)
    """
    shape: tuple[int, ...] = ()
    for k, (name, arr) in enumerate(named):
        here = np.shape(arr)
        try:
            shape = np.broadcast_shapes(shape, here)
        except ValueError:
            for other, arr0 in named[:k]:
                try:
                    np.broadcast_shapes(np.shape(arr0), here)
                except ValueError:
                    raise ValueError(
                        f"{name} with shape {here} does not broadcast with {other} with "
                        f"shape {np.shape(arr0)}"
                    ) from None
            raise  # unreachable: a clash of shapes has an earlier operand to clash with
    return shape


def scalar_or_array(arr: np.ndarray) -> float | np.ndarray:
    """Return a Python float for 0-d arrays, the array otherwise."""
    return float(arr) if arr.ndim == 0 else arr


def as_count(name: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as an int >= ``minimum``, or raise naming ``name``.

    Integral floats (``3.0``) are accepted up to 2**53, where a float still counts one
    by one; ``2.7``, ``1e300``, NaN, booleans and strings are not.
    """
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, int | float | np.integer | np.floating
    ):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, int | np.integer):  # exact; np.isfinite overflows past 2**64
        if int(value) < minimum:
            raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
        return int(value)
    if not np.isfinite(value) or int(value) != value:
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, float | np.floating) and abs(value) > 2.0**53:
        raise ValueError(
            f"{name} must be an integer, got the float {value!r} (beyond 2**53 a float is "
            "not an exact count; pass an int)"
        )
    if int(value) < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def samples_per_period(T: float, lam: float) -> int:
    """The number n of controller periods T in one adaptation period λ = n T.

    Raises ValueError naming ``T`` or ``lam`` unless both are finite and positive and λ is
    an integer multiple of T (to 1e-9 relative).
    """
    T_ = float(as_positive("T", T))
    lam_ = float(as_positive("lam", lam))
    ratio = lam_ / T_
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9 * ratio:
        raise ValueError(f"lam must be an integer multiple of T, got lam={lam!r}, T={T!r}")
    return n


def check_joint_limits(q, qlim: np.ndarray, names) -> None:
    """Raise ValueError naming the first joint of ``q`` outside its ``(min, max)`` row of ``qlim``.

    ``q`` is an already validated sequence of angles (rad), ``names`` the joints' names.
    """
    import math

    for i, (qi, (lo, hi)) in enumerate(zip(q, qlim, strict=True)):
        if not lo <= qi <= hi:
            raise ValueError(
                f"joint {i + 1} ({names[i]}) angle {qi:.4f} rad "
                f"({math.degrees(qi):.1f} deg) is outside its limits "
                f"[{lo:.4f}, {hi:.4f}] rad"
            )


def as_perturbation(name: str, value: ArrayLike, n: int) -> np.ndarray:
    """A finite scalar or ``n``-vector as an ``n``-vector (a perturbation of a state)."""
    arr = _as_real_array(name, value)
    if arr.shape not in ((), (n,)):
        raise ValueError(
            f"{name} must be a number or {n} numbers, got shape {arr.shape}: {value!r}"
        )
    return np.broadcast_to(arr, (n,)).astype(float)


def as_callback(name: str, value: object):
    """``value`` if it is None or callable; else a TypeError naming ``name``."""
    if value is not None and not callable(value):
        raise TypeError(f"{name} must be callable or None, got {type(value).__name__}: {value!r}")
    return value


def _single(name: str, value: object, arr: np.ndarray) -> float:
    if arr.ndim != 0:
        raise TypeError(f"{name} must be a single number, got {value!r}")
    return float(arr)


def finite_float(name: str, value: object) -> float:
    """``value`` as a float: one finite real number, or an error naming ``name``.

    Examples
    --------
    >>> finite_float("x", 2)
    2.0
    >>> finite_float("x", [1.0, 2.0])
    Traceback (most recent call last):
        ...
    TypeError: x must be a single number, got [1.0, 2.0]
    """
    return _single(name, value, as_finite(name, value))


def positive_float(name: str, value: object) -> float:
    """``value`` as a float: one finite number > 0, or an error naming ``name``."""
    return _single(name, value, as_positive(name, value))


def nonnegative_float(name: str, value: object) -> float:
    """``value`` as a float: one finite number >= 0, or an error naming ``name``."""
    return _single(name, value, as_nonnegative(name, value))
