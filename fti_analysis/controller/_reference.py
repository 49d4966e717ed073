"""Task references for the force-tracking controller: approach along the force direction.

A reference is any object with ``floats(t) -> ((x, y, z), (x', y', z'), (x'', y'', z''))``
(plain float tuples, base frame) and ``R0``, the reference orientation as 9 floats
row-major (the pose task only).  :class:`ApproachReference` approaches along the force
direction and holds; :class:`TraverseReference` approaches along z and then traverses
along x (the task of Sec. VIII); :class:`TravelReference` holds x_e' along x and
travels along z (the position task of Sec. VII).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_finite,
    finite_float,
    nonnegative_float,
    positive_float,
)
from ._laws import check_direction

__all__ = ["minimum_jerk", "ApproachReference", "TraverseReference", "TravelReference"]


def minimum_jerk(s: float) -> tuple[float, float, float]:
    """Minimum-jerk blend ``10 s^3 - 15 s^4 + 6 s^5`` on [0, 1] and its two derivatives.

    Parameters
    ----------
    s : float
        Normalised time; clamped to [0, 1].

    Returns
    -------
    tuple of 3 float

    Examples
    --------
    >>> minimum_jerk(0.5)
    (0.5, 1.875, 0.0)
    """
    if s <= 0.0:
        return 0.0, 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0, 0.0
    return (
        s**3 * (10.0 - 15.0 * s + 6.0 * s * s),
        30.0 * s * s * (1.0 - s) ** 2,
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )


def _rotation(name: str, value: ArrayLike) -> tuple[float, ...]:
    R = as_finite(name, value).reshape(-1)
    if (
        R.shape != (9,)
        or not np.allclose(R.reshape(3, 3) @ R.reshape(3, 3).T, np.eye(3))
        or np.linalg.det(R.reshape(3, 3)) <= 0.0
    ):
        raise ValueError(f"{name} must be a rotation matrix (3 x 3 or 9 row-major), got {value!r}")
    return tuple(float(v) for v in R)


@dataclass(frozen=True)
class ApproachReference:
    """Hold a pose, then move ``distance`` along the force direction in ``t_approach``.

    ``Xr(t) = p0 + distance w(t / t_approach) n`` with the minimum-jerk blend ``w``
    (:func:`minimum_jerk`); the orientation ``R0`` is held.  Put ``p0 + distance n``
    beyond the environment ("the end effector is commanded to move to a point
    beyond the surface", Sec. VIII): in contact the force line of (41) replaces the
    reference along ``n``.

    Parameters
    ----------
    p0 : array_like, shape (3,)
        Start position of the TCP (m), base frame.
    R0 : array_like, shape (3, 3) or (9,)
        Reference orientation (row-major when flat).
    direction : array_like, shape (3,)
        Unit force direction ``n`` (base frame).
    distance : float
        How far along ``n`` the reference goes (m), >= 0.
    t_approach : float
        Duration of the move (s), > 0.

    Examples
    --------
    >>> ref = ApproachReference((0.4, 0.0, 0.3), np.eye(3), (0, 0, -1), 0.02, 1.0)
    >>> [round(v, 6) for v in ref.floats(2.0)[0]]
    [0.4, 0.0, 0.28]
    """

    p0: tuple
    R0: tuple
    direction: tuple = (0.0, 0.0, -1.0)
    distance: float = 0.0
    t_approach: float = 1.0

    def __post_init__(self) -> None:
        p0 = as_finite("p0", self.p0)
        if p0.shape != (3,):
            raise ValueError(f"p0 must be a 3-vector, got {self.p0!r}")
        object.__setattr__(self, "p0", tuple(float(v) for v in p0))
        object.__setattr__(self, "R0", _rotation("R0", self.R0))
        object.__setattr__(self, "direction", check_direction("direction", self.direction))
        object.__setattr__(self, "distance", nonnegative_float("distance", self.distance))
        object.__setattr__(self, "t_approach", positive_float("t_approach", self.t_approach))

    def floats(self, t: float) -> tuple[tuple, tuple, tuple]:
        """Reference position, velocity and acceleration at ``t`` as float tuples.

        Parameters
        ----------
        t : float
            Time (s), finite.

        Returns
        -------
        tuple
            ``((x, y, z), (x', y', z'), (x'', y'', z''))`` (m, m/s, m/s^2).

        Raises
        ------
        ValueError
            For a time that is not finite.
        """
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t!r}")
        Ta = self.t_approach
        w, wd, wdd = minimum_jerk(t / Ta)
        L, n, p = self.distance, self.direction, self.p0
        return (
            tuple(p[i] + L * w * n[i] for i in range(3)),
            tuple(L * wd / Ta * n[i] for i in range(3)),
            tuple(L * wdd / (Ta * Ta) * n[i] for i in range(3)),
        )


@dataclass(frozen=True)
class TraverseReference:
    """The task of Sec. VIII: down onto the surface, then 25 cm along x in 15 s.

    The z reference moves from ``z_start`` to ``z_est`` in ``t_approach`` seconds, and
    the x reference from ``x0`` to ``x0 + distance`` between ``t_move`` and
    ``t_move + duration``, both by a minimum-jerk blend (zero speed and acceleration at
    the ends; the paper gives only the distance and the time of the traverse, and
    nothing of the approach); y and the orientation ``R0`` are held.  ``z_est`` is the
    controller's estimate of the surface height, put below the true surface ("the
    end effector is commanded to move to a point beyond the surface"); in contact the
    force line of (41) uses its derivatives as those of x_e'.

    Attributes
    ----------
    x0, y0 : float
        Start of the traverse (m).
    z_start, z_est : float
        Start height of the tip and estimated surface height z_e' (m).
    R0 : tuple of 9 float
        Reference orientation, row-major.
    t_approach : float
        Duration of the approach (s), > 0.
    distance, duration, t_move : float
        Length (m), duration (s) and start time (s) of the traverse.

    Examples
    --------
    >>> ref = TraverseReference(0.5, -0.15, 0.42, 0.40, tuple(np.eye(3).ravel()), t_move=3.0)
    >>> [round(v, 4) for v in ref.floats(10.5)[0]]
    [0.625, -0.15, 0.4]
    """

    x0: float
    y0: float
    z_start: float
    z_est: float
    R0: tuple
    t_approach: float = 1.5
    distance: float = 0.25
    duration: float = 15.0
    t_move: float = 3.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "t_approach", positive_float("t_approach", self.t_approach))
        for name in ("x0", "y0", "z_start", "z_est", "distance"):
            object.__setattr__(self, name, finite_float(name, getattr(self, name)))
        object.__setattr__(self, "duration", positive_float("duration", self.duration))
        object.__setattr__(self, "t_move", nonnegative_float("t_move", self.t_move))
        R0 = as_finite("R0", self.R0).reshape(-1)
        if (
            R0.shape != (9,)
            or not np.allclose(R0.reshape(3, 3) @ R0.reshape(3, 3).T, np.eye(3))
            or np.linalg.det(R0.reshape(3, 3)) <= 0.0
        ):
            raise ValueError(
                f"R0 must be a rotation matrix (9 entries, row-major), got {self.R0!r}"
            )
        object.__setattr__(self, "R0", tuple(float(v) for v in R0))

    def floats(self, t: float) -> tuple[tuple, tuple, tuple]:
        """Reference position, velocity and acceleration at ``t`` as float tuples.

        Parameters
        ----------
        t : float
            Time (s), finite.

        Returns
        -------
        tuple
            ``((x, y, z), (x', y', z'), (x'', y'', z''))`` (m, m/s, m/s^2).

        Raises
        ------
        ValueError
            For a time that is not finite.
        """
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t!r}")
        s, sd, sdd = minimum_jerk((t - self.t_move) / self.duration)
        L, D = self.distance, self.duration
        w, wd, wdd = minimum_jerk(t / self.t_approach)
        H, Ta = self.z_est - self.z_start, self.t_approach
        return (
            (self.x0 + L * s, self.y0, self.z_start + H * w),
            (L * sd / D, 0.0, H * wd / Ta),
            (L * sdd / (D * D), 0.0, H * wdd / (Ta * Ta)),
        )

    @property
    def t_end(self) -> float:
        """End of the traverse (s)."""
        return self.t_move + self.duration


@dataclass(frozen=True)
class TravelReference:
    """Reference trajectory: x_e' along x, fixed y, travel along z after ``t_start``.

    z ramps at constant speed ``v`` after a parabolic blend of ``t_blend`` seconds
    (so that the reference acceleration stays bounded).

    Parameters
    ----------
    xe_est : float
        The estimated wall position x_e' held along x (m).
    y : float
        The fixed y (m).
    z0 : float
        z before the travel (m).
    v : float, optional
        Travel speed along z (m/s); default 0 (no travel).
    t_start : float, optional
        Start of the travel (s); default 0.
    t_blend : float, optional
        Duration of the parabolic blend (s), > 0; default 0.2.

    Examples
    --------
    >>> ref = TravelReference(xe_est=0.53, y=0.1, z0=0.0, v=0.05, t_start=1.0, t_blend=0.2)
    >>> [round(float(c), 4) for c in ref(2.0)[0]]
    [0.53, 0.1, 0.045]
    """

    xe_est: float
    y: float
    z0: float
    v: float = 0.0
    t_start: float = 0.0
    t_blend: float = 0.2

    def __post_init__(self) -> None:
        for name in ("xe_est", "y", "z0", "v", "t_start"):
            object.__setattr__(self, name, finite_float(name, getattr(self, name)))
        object.__setattr__(self, "t_blend", positive_float("t_blend", self.t_blend))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        Xr, Xrd, Xrdd = self.floats(t)
        return np.array(Xr), np.array(Xrd), np.array(Xrdd)

    def floats(self, t: float) -> tuple[tuple, tuple, tuple]:
        """Like calling the reference, as tuples of floats (for the controller's hot loop).

        Parameters
        ----------
        t : float
            Time (s).
        """
        s = t - self.t_start
        if s <= 0.0:
            z, zd, zdd = self.z0, 0.0, 0.0
        elif s < self.t_blend:
            z = self.z0 + 0.5 * self.v * s * s / self.t_blend
            zd, zdd = self.v * s / self.t_blend, self.v / self.t_blend
        else:
            z, zd, zdd = self.z0 + self.v * (s - 0.5 * self.t_blend), self.v, 0.0
        return (self.xe_est, self.y, z), (0.0, 0.0, zd), (0.0, 0.0, zdd)

    def z_at(self, t: float) -> float:
        """Reference travel coordinate z(t) (m).

        Parameters
        ----------
        t : float
            Time (s).
        """
        return float(self(t)[0][2])
