"""Diagonal target impedances: 6-D for the pose task, 3-D (with K in contact) for the position.

:class:`Impedance6` (x, y, z, rx, ry, rz) makes
:class:`~fti_analysis.controller.ForceTrackingController` control the TCP pose;
:class:`ImpedanceGains` (x, y, z, and its own K in contact) the TCP position only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import as_nonnegative, as_positive

__all__ = ["Impedance6", "ImpedanceGains"]


@dataclass(frozen=True)
class ImpedanceGains:
    """Diagonal translational impedance (x, y, z): M, B, K in free space and K in contact.

    The impedance of the Sec. VII simulations; with it
    :class:`fti_analysis.controller.ForceTrackingController` runs the position task.

    Parameters
    ----------
    b : tuple of 3 float
        Diagonal of B (N s/m), >= 0; ``b[0]``, the force axis's, > 0.
    k : tuple of 3 float
        Diagonal of K in free space (N/m), >= 0.
    k_contact : tuple of 3 float
        Diagonal of K in contact (N/m), >= 0.
    m : tuple of 3 float, optional
        Diagonal of M (kg), > 0; default (1, 1, 1).

    Examples
    --------
    >>> g = ImpedanceGains(b=(440, 40, 440), k=(300, 100, 300), k_contact=(0, 100, 100))
    >>> g.m
    (1.0, 1.0, 1.0)
    """

    b: tuple[float, float, float]
    k: tuple[float, float, float]
    k_contact: tuple[float, float, float]
    m: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        for name in ("b", "k", "k_contact", "m"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (3,):
                raise ValueError(
                    f"{name} must have 3 entries (x, y, z), got {getattr(self, name)!r}"
                )
            if name == "m":
                as_positive("m", arr)
            else:
                as_nonnegative(name, arr)
        if self.b[0] <= 0:
            raise ValueError(f"b[0] (force-axis damping) must be positive, got {self.b[0]!r}")


@dataclass(frozen=True)
class Impedance6:
    """Diagonal target impedance of the six task-space axes (x, y, z, rx, ry, rz).

    Attributes
    ----------
    m, b, k : tuple of 6 float
        Diagonals of M (kg, kg m^2), B (N s/m, N m s/rad) and K (N/m, N m/rad).

    Examples
    --------
    >>> Impedance6(m=(50, 50, 50, 1, 1, 1), b=(3142, 3142, 1571, 31.4, 31.4, 31.4),
    ...            k=(31583, 31583, 11844, 237, 237, 237)).b[2]   # Sec. VIII's
    1571.0
    """

    m: tuple[float, float, float, float, float, float]
    b: tuple[float, float, float, float, float, float]
    k: tuple[float, float, float, float, float, float]

    def __post_init__(self) -> None:
        for name in ("m", "b", "k"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (6,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must hold 6 finite numbers, got {getattr(self, name)!r}")
            if name == "m" and np.any(arr <= 0):
                raise ValueError(f"m must be positive, got {self.m!r}")
            if np.any(arr < 0):
                raise ValueError(f"{name} must be non-negative, got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(v) for v in arr))
