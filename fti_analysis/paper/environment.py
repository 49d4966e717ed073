"""The environment of Section VII: wall profiles, stiffness schedules (49)-(52), contact force.

The force-controlled direction is the base x axis (Sec. VII-A, "in this case the x
axis") and the tool travels along z (Sec. VII-D, "follow the trajectory in z
direction").  A wall is the surface ``x = xe(z)``: the tool at ``X = (x, y, z)``
penetrates it by ``x - xe(z)`` and feels the force ``fe = ke(t) * max(0, x - xe(z))``
along x, exactly zero when it does not touch (a wall never pulls).

Profiles (all in metres, as functions of the travel coordinate z):

* flat (Figs. 2, 6): ``xe = x0``;
* sinusoidal (Figs. 3, 4): ``xe = x0 + amplitude * sin(2 pi (z - z0) / length)``,
  "variation of environment position is 2 cm" read as 2 cm peak to peak;
* crack (Figs. 5, 7, 8): flat with a triangular crack ``depth`` deep, the surface
  receding (xe grows) linearly over ``length`` and coming back over ``length``;
* burr (Figs. 9-13): flat with a triangular burr ``depth`` high, the surface coming
  toward the tool (xe shrinks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_finite,
    as_nonnegative,
    as_positive,
    finite_float,
    nonnegative_float,
    positive_float,
)

__all__ = [
    "Wall",
    "StepStiffness",
    "SineStiffness",
    "Environment",
    "contact_force",
    "KE_FIG2",
    "KE_FIG3",
    "KE_CRACK",
    "KE_BURR",
]

_SHAPES = ("flat", "sine", "crack", "burr")


@dataclass(frozen=True)
class Wall:
    """A wall ``x = xe(z)`` facing a tool that approaches from ``x < xe``.

    Parameters
    ----------
    x0 : float
        Position of the flat part of the surface along x (m).
    shape : {"flat", "sine", "crack", "burr"}
        Profile, see the module docstring.
    depth : float
        Sine: peak-to-peak variation; crack: depth; burr: height (m).  Ignored for flat.
    z0 : float
        Sine: z where the sine starts; crack/burr: z where the triangle starts (m).
    length : float
        Sine: wavelength; crack/burr: length of one flank along z (m).

    Examples
    --------
    >>> wall = Wall(x0=0.5, shape="crack", depth=0.02, z0=0.1, length=0.05)
    >>> round(wall.xe(0.15), 6), round(wall.xe(0.0), 6)
    (0.52, 0.5)
    """

    x0: float
    shape: str = "flat"
    depth: float = 0.0
    z0: float = 0.0
    length: float = 1.0

    def __post_init__(self) -> None:
        if self.shape not in _SHAPES:
            raise ValueError(f"shape must be one of {_SHAPES}, got {self.shape!r}")
        object.__setattr__(self, "x0", finite_float("x0", self.x0))
        object.__setattr__(self, "depth", nonnegative_float("depth", self.depth))
        object.__setattr__(self, "z0", finite_float("z0", self.z0))
        object.__setattr__(self, "length", positive_float("length", self.length))

    def xe(self, z: float) -> float:
        """Surface position along x at travel coordinate ``z`` (m).

        Parameters
        ----------
        z : float
            Travel coordinate (m).
        """
        if self.shape == "flat":
            return self.x0
        s = (z - self.z0) / self.length
        if self.shape == "sine":
            return self.x0 + 0.5 * self.depth * math.sin(2.0 * math.pi * s)
        tri = max(0.0, 1.0 - abs(s - 1.0))  # 0 .. 1 .. 0 over 0 <= s <= 2
        sign = 1.0 if self.shape == "crack" else -1.0
        return self.x0 + sign * self.depth * tri

    def slope(self, z: float) -> float:
        """``d xe / d z`` at ``z`` (one-sided at the corners of the triangle).

        Parameters
        ----------
        z : float
            Travel coordinate (m).
        """
        if self.shape == "flat":
            return 0.0
        s = (z - self.z0) / self.length
        if self.shape == "sine":
            return math.pi * self.depth / self.length * math.cos(2.0 * math.pi * s)
        if s < 0.0 or s >= 2.0:
            return 0.0
        sign = 1.0 if self.shape == "crack" else -1.0
        return sign * self.depth / self.length * (1.0 if s < 1.0 else -1.0)

    def xe_array(self, z: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`xe` for plotting and metrics.

        Parameters
        ----------
        z : numpy.ndarray
            Travel coordinates (m), any shape.
        """
        return np.array([self.xe(float(zi)) for zi in np.ravel(z)]).reshape(np.shape(z))


@dataclass(frozen=True)
class StepStiffness:
    """Piecewise-constant stiffness ``ke(t) = values[i]`` for ``times[i] <= t < times[i+1]``.

    Eq. (49): values (40 000, 80 000, 40 000) N/m switching at 2 s and 4 s;
    Eq. (51): values (40 000, 80 000) N/m switching at 3 s.

    Parameters
    ----------
    values : tuple of float
        The stiffnesses ke (N/m), at least one, each positive.
    switch_times : tuple of float
        The ``len(values) - 1`` switching times (s), finite and strictly increasing.

    Raises
    ------
    ValueError
        For an empty ``values``, a ke <= 0, a wrong number of switch times, or switch
        times that are not finite or not increasing.

    Examples
    --------
    >>> KE_FIG2(1.0), KE_FIG2(2.0), KE_FIG2(5.9)
    (40000.0, 80000.0, 40000.0)
    """

    values: tuple[float, ...]
    switch_times: tuple[float, ...]

    def __post_init__(self) -> None:
        if isinstance(self.values, str | bytes) or not hasattr(self.values, "__len__"):
            raise TypeError(f"values must be a sequence of stiffnesses (N/m), got {self.values!r}")
        if len(self.values) == 0:
            raise ValueError(f"values must hold at least one stiffness, got {self.values!r}")
        as_positive("values", np.asarray(self.values))
        if isinstance(self.switch_times, str | bytes) or not hasattr(self.switch_times, "__len__"):
            raise TypeError(f"switch_times must be a sequence of times, got {self.switch_times!r}")
        if len(self.switch_times) != len(self.values) - 1:
            raise ValueError(
                f"switch_times needs len(values) - 1 = {len(self.values) - 1} entries, "
                f"got {len(self.switch_times)}"
            )
        ts = as_finite("switch_times", np.asarray(self.switch_times))
        if np.any(np.diff(ts) <= 0):
            raise ValueError(f"switch_times must increase, got {self.switch_times!r}")

    def __call__(self, t: float) -> float:
        i = 0
        for ts in self.switch_times:
            if t >= ts:
                i += 1
        return float(self.values[i])


@dataclass(frozen=True)
class SineStiffness:
    """``ke(t) = k0 + k1 sin(w t)``: Eqs. (50) and (52), k0 = 40 000, k1 = 5000 N/m, w = pi/2.

    Parameters
    ----------
    k0 : float
        Mean stiffness (N/m), positive.
    k1 : float
        Amplitude (N/m), ``0 <= k1 < k0`` so that ke stays positive.
    w : float
        Angular frequency (rad/s), finite.

    Raises
    ------
    ValueError
        For a field outside these ranges (the message names it).

    Examples
    --------
    >>> KE_FIG3(1.0)
    45000.0
    """

    k0: float = 40_000.0
    k1: float = 5_000.0
    w: float = math.pi / 2.0

    def __post_init__(self) -> None:
        as_positive("k0", self.k0)
        as_nonnegative("k1", self.k1)
        as_finite("w", self.w)
        if self.k1 >= self.k0:
            raise ValueError(f"k1 must be below k0 so that ke stays positive, got {self.k1!r}")

    def __call__(self, t: float) -> float:
        return self.k0 + self.k1 * math.sin(self.w * t)


#: Eq. (49), Fig. 2.
KE_FIG2 = StepStiffness(values=(40_000.0, 80_000.0, 40_000.0), switch_times=(2.0, 4.0))
#: Eq. (50), Figs. 3-4.
KE_FIG3 = SineStiffness()
#: Eq. (51), Figs. 5-8.
KE_CRACK = StepStiffness(values=(40_000.0, 80_000.0), switch_times=(3.0,))
#: Eq. (52), Figs. 9-13 (the same expression as (50)).
KE_BURR = SineStiffness()


def contact_force(x: float, xe: float, ke: float) -> float:
    """Contact force along x: ``ke * (x - xe)`` while penetrating, exactly 0 otherwise.

    Parameters
    ----------
    x : float
        Tool position along the force-controlled axis (m).
    xe : float
        Surface position (m).
    ke : float
        Environment stiffness (N/m), positive.

    Returns
    -------
    float
        The force the tool exerts on the wall (N), never negative.

    Raises
    ------
    ValueError
        If ``x`` or ``xe`` is not finite or ``ke`` is not positive (a wall never pulls).
    TypeError
        If an argument is not a real number.

    Examples
    --------
    >>> round(contact_force(0.5005, 0.5, 40_000.0), 9)
    20.0
    >>> contact_force(0.49, 0.5, 40_000.0)
    0.0
    """
    x_ = finite_float("x", x)
    xe_ = finite_float("xe", xe)
    ke_ = positive_float("ke", ke)
    fe = _contact_force(x_, xe_, ke_)
    if not math.isfinite(fe):
        raise ValueError(
            f"contact_force overflows: ke (x - xe) = {ke_!r} * ({x_!r} - {xe_!r}) exceeds the "
            "float range"
        )
    return fe


def _contact_force(x: float, xe: float, ke: float) -> float:
    """:func:`contact_force` without the input checks (the simulator's hot loop)."""
    p = x - xe
    return ke * p if p > 0.0 else 0.0


@dataclass(frozen=True)
class Environment:
    """A wall with its stiffness schedule, as an :class:`fti_analysis.env.Environment`.

    The force the tool exerts on the wall at time ``t`` and tool position
    ``p = (x, y, z)`` is ``(fe, 0, 0)``, ``fe = ke(t) max(0, x - xe(z))`` along x (the
    velocity ``v`` does not enter: the paper's walls are pure springs), so that the
    general simulator (:func:`fti_analysis.sim.simulate`) runs the Sec. VII walls as it
    runs any other environment.

    Parameters
    ----------
    wall : Wall
        The wall's shape along the travel.
    stiffness : StepStiffness or SineStiffness
        Its stiffness schedule ke(t).

    Examples
    --------
    >>> env = Environment(Wall(x0=0.5), KE_FIG2)
    >>> env.force(2.5, (0.5005, 0.0, 0.3), (0.0, 0.0, 0.0)).round(9).tolist()
    [40.0, 0.0, 0.0]
    """

    wall: Wall
    stiffness: StepStiffness | SineStiffness

    def force(self, t: float, p: ArrayLike, v: ArrayLike | None = None) -> np.ndarray:
        """Force (N) at time ``t`` (s) for tool position ``p`` (m): ``(fe, 0, 0)``.

        Parameters
        ----------
        t : float
            Time (s), finite.
        p : array_like, shape (3,)
            Tool position (m).
        v : array_like, shape (3,), optional
            Tool velocity (m/s); not used.

        Returns
        -------
        numpy.ndarray, shape (3,)

        Raises
        ------
        ValueError
            For a non-finite ``t`` or a ``p`` that is not a finite 3-vector.
        """
        t = finite_float("t", t)
        p = as_finite("p", p)
        if p.shape != (3,):
            raise ValueError(f"p must have 3 entries (x, y, z), got {p.tolist()!r}")
        return np.array(self.fast()(t, p.tolist(), None))

    def fast(self):
        """The force as an unchecked closure ``(t, p, v) -> (fe, 0.0, 0.0)`` (plain floats).

        The wall and the schedule were validated at construction; ``v`` may be None
        (the closure's ``velocity`` attribute is False).

        Examples
        --------
        >>> f = Environment(Wall(x0=0.5), KE_FIG2).fast()
        >>> fe, fy, fz = f(2.5, (0.5005, 0.0, 0.3), None)
        >>> round(fe, 9), fy, fz, f.velocity
        (40.0, 0.0, 0.0, False)
        """
        xe, ke = self.wall.xe, self.stiffness

        def force(t, p, v):
            return (_contact_force(p[0], xe(p[2]), ke(t)), 0.0, 0.0)

        force.velocity = False  # the simulator need not compute the TCP velocity
        return force

    def _c_force(self) -> tuple[str, tuple[float, ...]]:
        """The C twin of :meth:`fast` for the compiled simulator: ``(source, P)``.

        ``source`` defines ``env_force(P, t, p, v, F)`` (see
        :mod:`fti_analysis.sim._cenv`), the same operations in the same order as
        :meth:`fast`, :meth:`Wall.xe` and the schedule's ``__call__``; its branches are
        the wall's shape and the schedule's class, the numbers are in ``P``: the wall's
        ``x0`` (flat) or ``x0, z0, length, depth``, then ``m, t_1..t_m, ke_0..ke_m``
        (StepStiffness) or ``k0, k1, w`` (SineStiffness).

        Raises
        ------
        CompiledUnavailable
            For a subclass of this class, of :class:`Wall` or of a schedule (it may
            change the force), or a schedule holding numbers other than Python ints
            and floats.
        """
        from ..sim._cbuild import CompiledUnavailable
        from ..sim._cenv import ENV_HELPERS_C

        wall, ke = self.wall, self.stiffness
        kinds = (StepStiffness, SineStiffness)
        if type(self) is not Environment or type(wall) is not Wall or type(ke) not in kinds:
            raise CompiledUnavailable(
                "the compiled simulator covers paper.environment.Environment with a Wall "
                "and a StepStiffness or SineStiffness themselves; got "
                f"{type(self).__qualname__}({type(wall).__qualname__}, "
                f"{type(ke).__qualname__})"
            )
        if wall.shape == "flat":
            P = [wall.x0]
            xe = "    xe = P[0];\n"
        else:
            P = [wall.x0, wall.z0, wall.length, wall.depth]
            s = (
                "        if (P[2] == 0.0)\n            return 1;\n"
                "        s = (p[2] - P[1]) / P[2];\n"
            )
            if wall.shape == "sine":  # math.sin(inf) raises ValueError
                xe = (
                    "    {\n        double s, arg;\n"
                    + s
                    + f"        arg = 2.0 * {math.pi!r} * s;\n"
                    "        if (isinf(arg))\n            return 1;\n"
                    "        xe = P[0] + 0.5 * P[3] * sin(arg);\n    }\n"
                )
            else:
                sign = "1.0" if wall.shape == "crack" else "-1.0"
                xe = (
                    "    {\n        double s;\n"
                    + s
                    + f"        xe = P[0] + {sign} * P[3] * env_pymax(0.0, 1.0 - fabs(s - 1.0));\n"
                    "    }\n"
                )
        o = len(P)
        try:
            if type(ke) is StepStiffness:
                times = tuple(ke.switch_times)
                if not all(_c_number(x) for x in times):
                    raise TypeError
                P += [len(times), *times, *(float(v) for v in ke.values)]
                kes = (
                    f"    {{\n        long m = (long)P[{o}], i = 0, j;\n"
                    f"        for (j = 0; j < m; j++)\n"
                    f"            if (t >= P[{o} + 1 + j])\n                i++;\n"
                    f"        ke = P[{o} + 1 + m + i];\n    }}\n"
                )
            else:  # math.sin(inf) raises ValueError
                if not all(_c_number(x) for x in (ke.k0, ke.k1, ke.w)):
                    raise TypeError
                P += [ke.k0, ke.k1, ke.w]
                kes = (
                    f"    {{\n        double arg = P[{o + 2}] * t;\n"
                    "        if (isinf(arg))\n            return 1;\n"
                    f"        ke = P[{o}] + P[{o + 1}] * sin(arg);\n    }}\n"
                )
            P = tuple(float(x) for x in P)
        except (TypeError, OverflowError):
            raise CompiledUnavailable(
                f"the compiled simulator needs a stiffness schedule of Python floats; got {ke!r}"
            ) from None
        source = (
            ENV_HELPERS_C
            + "static int env_force(const double *P, double t, const double *p, "
            + "const double *v, double *F)\n{\n"
            + "    double xe, ke, pe, fe;\n    (void)v;\n"
            + xe
            + kes
            + "    pe = p[0] - xe;\n    fe = (pe > 0.0) ? ke * pe : 0.0;\n"
            + "    if (!isfinite(fe))\n        return 1;\n"
            + "    F[0] = fe;\n    F[1] = 0.0;\n    F[2] = 0.0;\n    return 0;\n}\n"
        )
        return source, P


def _c_number(x: object) -> bool:
    """A Python float, or an int a double holds exactly: compared and multiplied in C as
    Python does (not a numpy scalar of another precision)."""
    return type(x) in (float, np.float64) or (type(x) is int and abs(x) <= 2**53)
