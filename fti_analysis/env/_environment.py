"""The environment protocol and its models: a plane wall of any normal, the Sec. VIII surfaces.

An environment is any object with ``force(t, p, v) -> 3-vector``: the force (N) the
robot exerts ON the environment at the TCP position ``p`` (m) and velocity ``v`` (m/s),
base frame, at time ``t`` (s) (the sign convention of :mod:`fti_analysis.env`:
pressing on a floor gives ``F_z < 0``; the force on the robot is ``-F``).  For the
simulator's inner loop it may also offer ``fast()``, an unchecked plain-float closure
``(t, p, v) -> (Fx, Fy, Fz)``; :func:`fast_force` returns it, or wraps ``force``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_finite, nonnegative_float, positive_float
from ._surfaces import CurvedSheet, FlatSurface

__all__ = ["Environment", "Wall", "SurfaceEnvironment", "fast_force", "FastEnvForce"]

#: Signature of an environment's hot-loop force: ``(t, p, v) -> (Fx, Fy, Fz)``.
FastEnvForce = Callable[[float, Sequence[float], Sequence[float]], tuple[float, float, float]]

_ZERO = (0.0, 0.0, 0.0)


@runtime_checkable
class Environment(Protocol):
    """What the simulator needs of an environment: the force the robot exerts on it."""

    def force(self, t: float, p: ArrayLike, v: ArrayLike) -> np.ndarray:
        """Force (N) the robot exerts on the environment at TCP position ``p``, velocity ``v``.

        Parameters
        ----------
        t : float
            Time (s).
        p, v : array_like, shape (3,)
            TCP position (m) and velocity (m/s) in the base frame.
        """
        ...  # pragma: no cover


def _vec3(name: str, value: ArrayLike) -> tuple[float, float, float]:
    arr = as_finite(name, value)
    if arr.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got shape {arr.shape}: {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _set_plane(wall) -> None:
    """Check and store a plane wall's ``normal`` (a unit 3-vector, the force direction's
    check) and ``point`` on the frozen dataclass ``wall``."""
    from ..controller import check_direction  # the same check as the force direction

    object.__setattr__(wall, "normal", check_direction("normal", wall.normal))
    object.__setattr__(wall, "point", _vec3("point", wall.point))


def _plane_depth(wall, p: ArrayLike) -> float:
    """A plane wall's penetration ``normal . (point - p)`` (m) at the checked ``p``."""
    p_ = _vec3("p", p)
    n, c = wall.normal, wall.point
    return n[0] * (c[0] - p_[0]) + n[1] * (c[1] - p_[1]) + n[2] * (c[2] - p_[2])


@dataclass(frozen=True)
class Wall:
    """A plane wall: a linear spring (and optional damper) along its normal.

    The wall is the half-space behind the plane through ``point`` with the unit
    outward ``normal`` (pointing toward the robot).  At penetration
    ``d = normal . (point - p) > 0`` the robot exerts ``F = -f_n normal`` with
    ``f_n = max(ke d - damping normal . v, 0)`` (the wall never pulls); outside,
    ``F = 0``.  Frictionless.  The Sec. VIII floor
    ``FlatSurface(z0, ke)`` is ``Wall((0, 0, 1), (0, 0, z0), ke)``, force for force
    (to the sign of a zero); Sec. VII's wall ahead along x is ``normal = (-1, 0, 0)``.

    Parameters
    ----------
    normal : array_like, shape (3,)
        Unit outward normal (base frame).
    point : array_like, shape (3,)
        A point of the plane (m).
    ke : float
        Stiffness (N/m), > 0.
    damping : float, optional
        Contact damping (N s/m), >= 0 (default 0: the paper's pure spring).

    Raises
    ------
    ValueError, TypeError
        For a parameter out of its range, naming it (a non-unit ``normal`` included).

    Examples
    --------
    >>> w = Wall((0, 0, 1), (0, 0, 0.4), 1e5)
    >>> w.force(0.0, (0.5, 0.0, 0.3998), (0, 0, 0)).round(9).tolist()  # 0.2 mm in: 20 N down
    [-0.0, -0.0, -20.0]
    """

    normal: tuple
    point: tuple
    ke: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        _set_plane(self)
        object.__setattr__(self, "ke", positive_float("ke", self.ke))
        object.__setattr__(self, "damping", nonnegative_float("damping", self.damping))

    def depth(self, p: ArrayLike) -> float:
        """Penetration ``normal . (point - p)`` (m): > 0 inside the wall.

        Parameters
        ----------
        p : array_like, shape (3,)
            Position (m).

        Returns
        -------
        float
        """
        return _plane_depth(self, p)

    def force(self, t: float, p: ArrayLike, v: ArrayLike) -> np.ndarray:
        """Force (N) the robot exerts on the wall at position ``p``, velocity ``v``.

        Parameters
        ----------
        t : float
            Time (s) (the wall does not move).
        p, v : array_like, shape (3,)
            TCP position (m) and velocity (m/s).

        Returns
        -------
        numpy.ndarray, shape (3,)
        """
        if not math.isfinite(float(t)):
            raise ValueError(f"t must be finite, got {t!r}")
        return np.array(self.fast()(float(t), _vec3("p", p), _vec3("v", v)))

    def fast(self) -> FastEnvForce:
        """The force as an unchecked closure ``(t, p, v) -> (Fx, Fy, Fz)`` (plain floats).

        Examples
        --------
        >>> Wall((1, 0, 0), (0.5, 0, 0), 100.0).fast()(0.0, (0.25, 0.0, 0.0), (0.0, 0.0, 0.0))
        (-25.0, -0.0, -0.0)
        """
        n0, n1, n2 = self.normal
        c0, c1, c2 = self.point
        ke, c = self.ke, self.damping

        if c == 0.0:

            def force(t, p, v):
                d = n0 * (c0 - p[0]) + n1 * (c1 - p[1]) + n2 * (c2 - p[2])
                if d <= 0.0:
                    return _ZERO
                fn = ke * d
                return (-fn * n0, -fn * n1, -fn * n2)

            return force

        def force_damped(t, p, v):
            d = n0 * (c0 - p[0]) + n1 * (c1 - p[1]) + n2 * (c2 - p[2])
            if d <= 0.0:
                return _ZERO
            fn = ke * d - c * (n0 * v[0] + n1 * v[1] + n2 * v[2])
            if fn <= 0.0:
                return _ZERO
            return (-fn * n0, -fn * n1, -fn * n2)

        return force_damped


@dataclass(frozen=True)
class SurfaceEnvironment:
    """A Sec. VIII surface (:class:`~fti_analysis.env.FlatSurface` or
    :class:`~fti_analysis.env.CurvedSheet`) as an :class:`Environment`.

    Parameters
    ----------
    surface : FlatSurface or CurvedSheet

    Examples
    --------
    >>> from fti_analysis.env import FlatSurface
    >>> env = SurfaceEnvironment(FlatSurface(z0=0.0, ke=2e4))
    >>> env.force(0.0, (0, 0, -0.001), (0, 0, 0)).tolist()
    [0.0, 0.0, -20.0]
    """

    surface: FlatSurface | CurvedSheet

    def __post_init__(self) -> None:
        if not isinstance(self.surface, FlatSurface | CurvedSheet):
            raise TypeError(f"surface must be a FlatSurface or CurvedSheet, got {self.surface!r}")

    def force(self, t: float, p: ArrayLike, v: ArrayLike) -> np.ndarray:
        """Force (N) the robot exerts on the surface (see :meth:`FlatSurface.force`).

        Parameters
        ----------
        t : float
            Time (s).
        p, v : array_like, shape (3,)
            TCP position (m) and velocity (m/s) in the base frame.
        """
        if not math.isfinite(float(t)):
            raise ValueError(f"t must be finite, got {t!r}")
        return self.surface.force(p, v)

    def fast(self) -> FastEnvForce:
        """The surface's ``fast()`` closure with the ``(t, p, v)`` signature."""
        f = self.surface.fast()

        def force(t, p, v):
            return f(p[0], p[1], p[2], v[0], v[1], v[2])

        return force


def fast_force(environment: object) -> FastEnvForce:
    """The hot-loop force of an environment: its ``fast()``, or a wrapper of ``force``.

    Parameters
    ----------
    environment
        An :class:`Environment` (a bare FlatSurface or CurvedSheet is wrapped in
        :class:`SurfaceEnvironment`).

    Returns
    -------
    callable
        ``(t, p, v) -> (Fx, Fy, Fz)`` on plain floats.

    Raises
    ------
    TypeError
        If ``environment`` has no ``force(t, p, v)``.

    Examples
    --------
    >>> fast_force(Wall((0, 0, 1), (0, 0, 0), 1e3))(0.0, (0, 0, -0.01), (0, 0, 0))
    (-0.0, -0.0, -10.0)
    """
    if isinstance(environment, FlatSurface | CurvedSheet):  # fast() of another signature
        environment = SurfaceEnvironment(environment)
    fast = getattr(environment, "fast", None)
    if callable(fast):
        return fast()
    if not callable(getattr(environment, "force", None)):
        raise TypeError(f"environment must have force(t, p, v), got {environment!r}")
    slow = environment.force

    def force(t, p, v):
        F = slow(t, p, v)
        return (float(F[0]), float(F[1]), float(F[2]))

    return force
