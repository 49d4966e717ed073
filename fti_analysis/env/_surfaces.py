"""Surfaces of the experiments of Section VIII (Figs. 14-17): a flat hard surface, a curved sheet.

Section VIII presses the tool of a PUMA 560 down (base z up, the tool moving in -z)
onto two surfaces with ``f_d = [0 0 -20 N 0 0 0]`` and then slides it 25 cm along x in
15 s: "a flat hard surface" (:class:`FlatSurface`) and a "stiff curved sheet of
galvanized steel" that is "more compliant" (:class:`CurvedSheet`).  The paper gives
neither location nor stiffness ("The exact location and stiffness of each surface is
unknown"), so both are parameters of these models, and the controller never reads
them: only the simulator evaluates the contact force, the controller sees it through
the force sensor (:mod:`fti_analysis.sensor`).

Sign convention: the force ``F`` returned here is the force the robot exerts ON the
environment (the paper's ``f_e``; ``f_d = -20 N`` in z means pressing down with
20 N), so in contact on a flat surface ``F_z = -ke * depth < 0``.  The force on the
robot is ``-F``.

Modelling assumptions, each with its reason:

* **Point contact at the probe tip.**  The experiments touch the surface with the
  tool tip; the contact patch of a rigid probe is small compared to the 25 cm
  travel and to the curvature radius, and the paper models the environment as a
  point spring (Sec. II).  The caller passes the tool-tip position ``p``.
* **Linear spring normal force** ``|f_n| = ke * max(depth, 0)`` along the outward
  normal: the environment model of the paper (``f_e = k_e (x - x_e)``, Sec. II),
  zero when not touching (a surface never pulls), continuous at the contact edge.
* **Effective stiffness.**  ``ke`` stands for the surface in series with the
  tool, the JR3 sensor and the arm's own structural and drive compliance, which a
  rigid-link arm model lacks.  A real "hard" surface is much stiffer than the
  chain it is pressed by, so the effective value is set by that chain, not by the
  material; it is the parameter to sweep when comparing with the measured plots.
* **No contact damping.**  The paper's environment is a pure spring; a damping
  term would add an unknown parameter without a measurement to fix it.
* **Regularised Coulomb friction, default ``mu = 0``.**  The paper reports only
  the normal force, so the default slide is frictionless (stated in
  :meth:`FlatSurface.describe`).  With ``mu > 0`` the tangential force is
  ``mu |f_n| tanh(|v_t| / v_eps)`` along the tangential velocity ``v_t`` of the tip
  (the robot drags the surface along), which is smooth for the integrator and
  reaches Coulomb's ``mu |f_n|`` for ``|v_t| >> v_eps``; stiction is not modelled.
* **Geometry.**  The flat surface is the plane ``z = z0``.  The curved sheet is an
  arch: a cylinder of radius ``radius`` with its axis along y, convex up, its crest
  at ``(x_crest, z_crest)``; the sheet's stated curvature is ``1 / radius``.  Both
  surfaces are independent of y.  The paper gives no radius for the sheet (its
  set-up photographs are not reproducible data), so the radius is a parameter.
  (The paper's text puts the flat surface in Fig. 14 and the sheet in Fig. 16,
  while the captions say the opposite; the text's numbering is followed here.)

Each surface has a validated API (:meth:`~FlatSurface.force`, ``depth``, ``normal``,
``height``, ``profile``) for tests and plots, and :meth:`~FlatSurface.fast`, a plain
``math`` closure ``(px, py, pz, vx, vy, vz) -> (Fx, Fy, Fz)`` with no validation, for
the simulator's inner loop.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_finite,
    finite_float,
    nonnegative_float,
    positive_float,
    scalar_or_array,
)

__all__ = ["FlatSurface", "CurvedSheet", "FastForce", "TANH_SMALL"]

#: Signature of the hot-loop force function returned by ``fast()``.
FastForce = Callable[[float, float, float, float, float, float], tuple[float, float, float]]

#: Below this |v_t| / v_eps the friction factor tanh(s) / s is replaced by its limit 1
#: (relative error s**2 / 3 < 1e-16): avoids 0 / 0 at rest, keeps the force continuous.
#: The compiled loop of :mod:`fti_analysis.sim` uses the same threshold.
TANH_SMALL = 1e-8


def _point(name: str, p: ArrayLike) -> np.ndarray:
    arr = as_finite(name, p)
    if arr.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector (x, y, z), got shape {arr.shape}: {p!r}")
    return arr


def _unit(x: float, y: float, z: float) -> tuple[float, float, float]:
    """The unit vector along a finite non-zero ``(x, y, z)`` of any size (scaled first:
    ``x * x`` overflows above 1.3e154)."""
    m = max(abs(x), abs(y), abs(z))
    x, y, z = x / m, y / m, z / m
    h = math.sqrt(x * x + y * y + z * z)
    return x / h, y / h, z / h


def _friction(mu: float, fn: float, v_t: np.ndarray, v_eps: float) -> np.ndarray:
    """``mu fn tanh(|v_t| / v_eps) v_t / |v_t|``, with its limit ``mu fn v_t / v_eps`` at rest."""
    if mu == 0.0 or fn == 0.0:
        return np.zeros(3)
    with np.errstate(over="ignore"):
        s = float(np.linalg.norm(v_t)) / v_eps
    if s == math.inf:  # |v_t| or |v_t| / v_eps overflows: tanh is 1, friction mu fn along v_t
        return mu * fn * np.array(_unit(*v_t.tolist()))
    c = mu * fn / v_eps if s < TANH_SMALL else mu * fn * math.tanh(s) / (s * v_eps)
    return c * v_t


def _check_common(obj: FlatSurface | CurvedSheet) -> None:
    object.__setattr__(obj, "ke", positive_float("ke", obj.ke))
    object.__setattr__(obj, "mu", nonnegative_float("mu", obj.mu))
    object.__setattr__(obj, "v_eps", positive_float("v_eps", obj.v_eps))


def _friction_text(mu: float, v_eps: float) -> str:
    if mu == 0.0:
        return "frictionless (mu = 0: the paper reports only the normal force)"
    return f"Coulomb friction mu = {mu:g} regularised by tanh(|v_t| / {v_eps:g} m/s)"


@dataclass(frozen=True)
class FlatSurface:
    """The flat hard surface of Sec. VIII: the plane ``z = z0``, pressed from above.

    Parameters
    ----------
    z0 : float
        Height of the surface (m).
    ke : float
        Effective contact stiffness (N/m), > 0: the surface in series with the tool,
        sensor and arm compliance (see the module docstring).
    mu : float, optional
        Coulomb friction coefficient of the sliding contact, >= 0 (default 0,
        frictionless).
    v_eps : float, optional
        Velocity scale (m/s) of the tanh-regularised friction, > 0 (default 1 mm/s).

    Raises
    ------
    ValueError, TypeError
        For a parameter that is not a finite real number in its range (the message
        names it).

    Examples
    --------
    >>> s = FlatSurface(z0=0.1, ke=50_000.0)
    >>> round(s.depth([0.4, 0.0, 0.099]), 12)  # 1 mm below the surface
    0.001
    >>> s.force([0.4, 0.0, 0.099]).round(9).tolist()  # the robot presses down with 50 N
    [0.0, 0.0, -50.0]
    """

    z0: float
    ke: float
    mu: float = 0.0
    v_eps: float = 1e-3

    def __post_init__(self) -> None:
        object.__setattr__(self, "z0", finite_float("z0", self.z0))
        _check_common(self)

    def height(self, x: ArrayLike, y: ArrayLike = 0.0) -> float | np.ndarray:
        """Surface height ``z0`` above the point ``(x, y)`` (m), broadcast to their shape.

        Parameters
        ----------
        x, y : float or array_like
            Position in the base frame (m).

        Examples
        --------
        >>> FlatSurface(z0=0.1, ke=1e4).height([0.0, 0.5])
        array([0.1, 0.1])
        """
        xa, _ = np.broadcast_arrays(as_finite("x", x), as_finite("y", y))
        return scalar_or_array(np.full(xa.shape, self.z0))

    def normal(self, x: ArrayLike = 0.0, y: ArrayLike = 0.0) -> np.ndarray:
        """Outward unit normal ``(0, 0, 1)`` (toward the robot) at ``(x, y)``.

        Parameters
        ----------
        x, y : float or array_like
            Position in the base frame (m).

        Examples
        --------
        >>> FlatSurface(z0=0.1, ke=1e4).normal(0.3, 0.0).tolist()
        [0.0, 0.0, 1.0]
        """
        as_finite("x", x)
        as_finite("y", y)
        return np.array([0.0, 0.0, 1.0])

    def depth(self, p: ArrayLike) -> float:
        """Penetration ``z0 - p_z`` of the point ``p`` (m): > 0 inside, <= 0 outside.

        Parameters
        ----------
        p : array_like, shape (3,)
            The point (m), base frame.

        Raises
        ------
        ValueError, TypeError
            Unless ``p`` is a finite 3-vector.
        """
        return self.z0 - float(_point("p", p)[2])

    def force(self, p: ArrayLike, v: ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
        """Force (N) the robot exerts on the surface at tip position ``p``, velocity ``v``.

        ``-ke max(depth, 0) n`` plus, for ``mu > 0``, the regularised friction
        ``mu |f_n| tanh(|v_t| / v_eps)`` along ``+v_t``, ``v_t = (v_x, v_y, 0)``.

        Parameters
        ----------
        p : array_like, shape (3,)
            Tool-tip position (m).
        v : array_like, shape (3,), optional
            Tool-tip velocity (m/s), default at rest.

        Returns
        -------
        numpy.ndarray, shape (3,)
            ``(F_x, F_y, F_z)``; ``F_z = -ke * depth`` in contact, zero outside.

        Examples
        --------
        >>> s = FlatSurface(z0=0.0, ke=20_000.0, mu=0.5)
        >>> s.force([0.0, 0.0, -0.001], [1.0, 0.0, 0.0]).round(6).tolist()
        [10.0, 0.0, -20.0]
        """
        p_ = _point("p", p)
        v_ = _point("v", v)
        fn = self.ke * max(self.z0 - float(p_[2]), 0.0)
        v_t = np.array([v_[0], v_[1], 0.0])
        out = _friction(self.mu, fn, v_t, self.v_eps)
        out[2] -= fn
        return out

    def fast(self) -> FastForce:
        """The force as a plain closure ``(px, py, pz, vx, vy, vz) -> (Fx, Fy, Fz)``.

        Python floats and :mod:`math` only, no validation: for the simulator's inner
        loop.  Equal to :meth:`force` (to rounding).

        Examples
        --------
        >>> f = FlatSurface(z0=0.0, ke=20_000.0).fast()
        >>> f(0.0, 0.0, -0.001, 0.0, 0.0, 0.0)
        (0.0, 0.0, -20.0)
        """
        z0, ke, mu, v_eps = self.z0, self.ke, self.mu, self.v_eps
        sqrt, tanh, inf = math.sqrt, math.tanh, math.inf
        zero = (0.0, 0.0, 0.0)

        if mu == 0.0:

            def force(px, py, pz, vx, vy, vz):
                d = z0 - pz
                if d <= 0.0:
                    return zero
                return (0.0, 0.0, -ke * d)

            return force

        def force_mu(px, py, pz, vx, vy, vz):
            d = z0 - pz
            if d <= 0.0:
                return zero
            fn = ke * d
            s = sqrt(vx * vx + vy * vy) / v_eps
            if s < TANH_SMALL:
                c = mu * fn / v_eps
            elif s < inf:
                c = mu * fn * tanh(s) / (s * v_eps)
            else:  # |v_t| or |v_t| / v_eps overflows: tanh is 1, friction mu fn along v_t
                ux, uy, _ = _unit(vx, vy, 0.0)
                return (mu * fn * ux, mu * fn * uy, -fn)
            return (c * vx, c * vy, -fn)

        return force_mu

    def profile(self, x: ArrayLike) -> float | np.ndarray:
        """Surface height along x (the surface does not depend on y), for drawing.

        Parameters
        ----------
        x : float or array_like
            Position along x in the base frame (m).
        """
        return self.height(x, 0.0)

    def describe(self) -> str:
        """One line with the model and its stated assumptions, for captions.

        Examples
        --------
        >>> FlatSurface(z0=0.1, ke=50_000.0).describe()[:40]
        'flat surface z = 0.1 m, ke = 50000 N/m ('
        """
        return (
            f"flat surface z = {self.z0:g} m, ke = {self.ke:g} N/m (effective: surface in series "
            "with tool, sensor and arm compliance), point contact, linear spring, no damping, "
            f"{_friction_text(self.mu, self.v_eps)}"
        )


@dataclass(frozen=True)
class CurvedSheet:
    """The curved galvanized-steel sheet of Sec. VIII: an arch, a cylinder along y, convex up.

    The cylinder has radius ``radius`` and its axis along y at ``x = x_crest``,
    ``z = z_crest - radius``; its top line (the crest) is at ``(x_crest, z_crest)``.
    The penetration of a point is ``radius - (distance to the axis)`` and the normal
    is radial outward.  ``height``, ``normal`` and ``profile`` exist only above the
    sheet's footprint ``|x - x_crest| <= radius`` and raise ValueError outside it;
    ``depth`` and ``force`` are defined everywhere except on the axis itself (the
    solid cylinder; a tool approaching from above meets only its upper half, and
    outside the cylinder the force is zero).

    Parameters
    ----------
    x_crest, z_crest : float
        Position of the crest of the arch (m).
    radius : float
        Radius of curvature (m), > 0.
    ke : float
        Effective contact stiffness (N/m), > 0; lower than the flat surface's
        ("the surface is more compliant", Sec. VIII).
    mu : float, optional
        Coulomb friction coefficient, >= 0 (default 0, frictionless).
    v_eps : float, optional
        Velocity scale (m/s) of the tanh-regularised friction, > 0 (default 1 mm/s).

    Raises
    ------
    ValueError, TypeError
        For a parameter that is not a finite real number in its range (the message
        names it).

    Examples
    --------
    >>> s = CurvedSheet(x_crest=0.5, z_crest=0.1, radius=1.0, ke=10_000.0)
    >>> round(s.height(0.5 + 0.6), 12)  # 0.1 - 1 + sqrt(1 - 0.36)
    -0.1
    >>> s.normal(0.5 + 0.6).round(12).tolist()
    [0.6, 0.0, 0.8]
    """

    x_crest: float
    z_crest: float
    radius: float
    ke: float
    mu: float = 0.0
    v_eps: float = 1e-3

    def __post_init__(self) -> None:
        object.__setattr__(self, "x_crest", finite_float("x_crest", self.x_crest))
        object.__setattr__(self, "z_crest", finite_float("z_crest", self.z_crest))
        object.__setattr__(self, "radius", positive_float("radius", self.radius))
        _check_common(self)

    @property
    def z_axis(self) -> float:
        """Height of the cylinder axis, ``z_crest - radius`` (m)."""
        return self.z_crest - self.radius

    def _dx(self, x: ArrayLike) -> np.ndarray:
        dx = as_finite("x", x) - self.x_crest
        if np.any(np.abs(dx) > self.radius):
            raise ValueError(
                f"x must lie over the sheet, |x - x_crest| <= radius = {self.radius!r}, got {x!r}"
            )
        return dx

    def height(self, x: ArrayLike, y: ArrayLike = 0.0) -> float | np.ndarray:
        """Height ``z_crest - radius + sqrt(radius**2 - (x - x_crest)**2)`` of the sheet (m).

        Parameters
        ----------
        x : float or array_like
            Position along x in the base frame (m).
        y : float or array_like, optional
            Position along y (m), on which the sheet does not depend; default 0.

        Raises
        ------
        ValueError
            For ``|x - x_crest| > radius`` (no sheet there) or a non-finite input.
        """
        dx, _ = np.broadcast_arrays(self._dx(x), as_finite("y", y))
        return scalar_or_array(self.z_axis + np.sqrt(self.radius**2 - dx**2))

    def normal(self, x: ArrayLike, y: ArrayLike = 0.0) -> np.ndarray:
        """Outward unit normal ``(dx, 0, sqrt(r**2 - dx**2)) / r`` of the sheet above ``x``.

        Parameters
        ----------
        x : float or array_like
            Position along x in the base frame (m).
        y : float or array_like, optional
            Position along y (m), on which the sheet does not depend; default 0.

        Returns
        -------
        numpy.ndarray
            Shape ``(3,)`` for scalar ``x``, ``x.shape + (3,)`` otherwise.

        Raises
        ------
        ValueError
            For ``|x - x_crest| > radius`` or a non-finite input.
        """
        as_finite("y", y)
        dx = self._dx(x)
        r = self.radius
        return np.stack([dx / r, np.zeros_like(dx), np.sqrt(r**2 - dx**2) / r], axis=-1)

    def _radial(self, p: np.ndarray) -> tuple[float, float, float]:
        dx = float(p[0]) - self.x_crest
        dz = float(p[2]) - self.z_axis
        dist = math.hypot(dx, dz)
        if dist == 0.0:
            raise ValueError(f"p lies on the axis of the sheet (normal undefined): {p!r}")
        return dx, dz, dist

    def depth(self, p: ArrayLike) -> float:
        """Penetration ``radius - |p - axis|`` of the point ``p`` (m): > 0 inside.

        Parameters
        ----------
        p : array_like, shape (3,)
            The point (m), base frame.

        Raises
        ------
        ValueError, TypeError
            Unless ``p`` is a finite 3-vector off the axis.

        Examples
        --------
        >>> s = CurvedSheet(x_crest=0.0, z_crest=0.0, radius=0.5, ke=1e4)
        >>> # 4 mm inward along the normal (0.6, 0, 0.8) of the surface point (0.3, -0.1)
        >>> round(s.depth([0.3 - 0.0024, 0.0, -0.1 - 0.0032]), 12)
        0.004
        """
        _, _, dist = self._radial(_point("p", p))
        return self.radius - dist

    def force(self, p: ArrayLike, v: ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
        """Force (N) the robot exerts on the sheet at tip position ``p``, velocity ``v``.

        ``-ke max(depth, 0) n`` with ``n`` the radial outward unit vector at ``p``,
        plus, for ``mu > 0``, ``mu |f_n| tanh(|v_t| / v_eps)`` along ``+v_t``,
        ``v_t = v - (v . n) n``.

        Parameters
        ----------
        p : array_like, shape (3,)
            Tool-tip position (m), off the axis.
        v : array_like, shape (3,), optional
            Tool-tip velocity (m/s), default at rest.

        Returns
        -------
        numpy.ndarray, shape (3,)
            ``(F_x, F_y, F_z)``, zero outside the sheet.

        Examples
        --------
        >>> s = CurvedSheet(x_crest=0.0, z_crest=0.0, radius=0.5, ke=1e4)
        >>> s.force([0.0, 0.0, -0.002]).round(9).tolist()  # at the crest: straight down
        [0.0, 0.0, -20.0]
        """
        p_ = _point("p", p)
        v_ = _point("v", v)
        dx, dz, dist = self._radial(p_)
        fn = self.ke * max(self.radius - dist, 0.0)
        n = np.array([dx / dist, 0.0, dz / dist])
        v_t = v_ - float(v_ @ n) * n
        return _friction(self.mu, fn, v_t, self.v_eps) - fn * n

    def fast(self) -> FastForce:
        """The force as a plain closure ``(px, py, pz, vx, vy, vz) -> (Fx, Fy, Fz)``.

        Python floats and :mod:`math` only, no validation (a point on the axis gives
        ZeroDivisionError): for the simulator's inner loop.  Equal to :meth:`force`
        (to rounding).

        Examples
        --------
        >>> f = CurvedSheet(x_crest=0.0, z_crest=0.0, radius=0.5, ke=1e4).fast()
        >>> round(f(0.0, 0.0, -0.002, 0.0, 0.0, 0.0)[2], 9)  # 2 mm deep at the crest
        -20.0
        """
        xc, za, r = self.x_crest, self.z_axis, self.radius
        ke, mu, v_eps = self.ke, self.mu, self.v_eps
        sqrt, tanh, inf = math.sqrt, math.tanh, math.inf
        zero = (0.0, 0.0, 0.0)

        def force(px, py, pz, vx, vy, vz):
            dx = px - xc
            dz = pz - za
            dist = sqrt(dx * dx + dz * dz)
            d = r - dist
            if d <= 0.0:
                return zero
            nx = dx / dist
            nz = dz / dist
            fn = ke * d
            if mu == 0.0:
                return (-fn * nx, 0.0, -fn * nz)
            vn = vx * nx + vz * nz
            tx = vx - vn * nx
            tz = vz - vn * nz
            s = sqrt(tx * tx + vy * vy + tz * tz) / v_eps
            if s < TANH_SMALL:
                c = mu * fn / v_eps
            elif s < inf:
                c = mu * fn * tanh(s) / (s * v_eps)
            else:  # |v_t| or |v_t| / v_eps overflows: tanh is 1, friction mu fn along v_t
                ux, uy, uz = _unit(tx, vy, tz)
                return (mu * fn * ux - fn * nx, mu * fn * uy, mu * fn * uz - fn * nz)
            return (c * tx - fn * nx, c * vy, c * tz - fn * nz)

        return force

    def profile(self, x: ArrayLike) -> float | np.ndarray:
        """Sheet height along x (the sheet does not depend on y), for drawing.

        Parameters
        ----------
        x : float or array_like
            Position along x in the base frame (m).

        Raises
        ------
        ValueError
            For ``|x - x_crest| > radius``.
        """
        return self.height(x, 0.0)

    def describe(self) -> str:
        """One line with the model and its stated assumptions, for captions.

        Examples
        --------
        >>> CurvedSheet(x_crest=0.5, z_crest=0.1, radius=1.0, ke=1e4).describe()[:42]
        'curved sheet: cylinder along y, radius 1 m'
        """
        return (
            f"curved sheet: cylinder along y, radius {self.radius:g} m "
            f"(curvature {1.0 / self.radius:g} 1/m), crest at x = {self.x_crest:g} m, "
            f"z = {self.z_crest:g} m, ke = {self.ke:g} N/m (effective: sheet in series with "
            "tool, sensor and arm compliance), point contact, linear spring, no damping, "
            f"{_friction_text(self.mu, self.v_eps)}"
        )
