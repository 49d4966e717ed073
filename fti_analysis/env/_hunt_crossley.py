"""A Hunt-Crossley wall: a plane whose normal force is nonlinear in the penetration.

The paper's environment is a linear spring (``f_e = k_e (x - x_e)``, Sec. II), and
:class:`~fti_analysis.env.Wall` adds a Kelvin-Voigt damper to it.  Real contacts are
often closer to the model of Hunt and Crossley (1975), whose spring is ``k δ^n``
(``n = 3/2`` for Hertz's elastic sphere) and whose damping grows with the
penetration, so the force starts from zero at impact instead of jumping by the
damper's ``c δ̇``.  :class:`HuntCrossleyWall` is that contact on a plane of any
normal, for the general simulator (:func:`fti_analysis.sim.simulate`), so that logs
of a Hunt-Crossley contact can be simulated and Kelvin-Voigt and Hunt-Crossley models
fitted to them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from .._validation import finite_float, nonnegative_float, positive_float
from ._environment import _ZERO, FastEnvForce, _plane_depth, _set_plane, _vec3

__all__ = ["HuntCrossleyWall"]


@dataclass(frozen=True)
class HuntCrossleyWall:
    """A plane wall with the Hunt-Crossley contact force along its normal.

    The wall is the half-space behind the plane through ``point`` with the unit
    outward ``normal`` (pointing toward the robot), as :class:`~fti_analysis.env.Wall`.
    With the penetration ``δ = normal . (point - p)`` and its rate
    ``δ̇ = -normal . v``, the normal force is, for ``δ > 0``,

    ``f_n = max(k δ^n (1 + lam δ̇), 0)``,

    and ``f_n = 0`` outside (``δ <= 0``).  The robot exerts ``F = -f_n normal`` on the
    wall (the sign convention of :mod:`fti_analysis.env`: pressing on a floor gives
    ``F_z < 0``).  Frictionless.

    The parameterisation: ``f_n = k δ^n + lam k δ^n δ̇``, the damping written
    relative to the stiffness, so ``lam`` (s/m) is a property of the material and
    the impact, not of its size.  Hunt & Crossley (1975) write
    ``f = λ_HC δ^n δ̇ + k δ^n`` with ``λ_HC = (3/2) α k`` and ``α`` (s/m) from the
    coefficient of restitution ``e ≈ 1 - α v_in`` at impact speed ``v_in``; the same
    form is Marhefka & Orin (1999)'s, where ``λ_MO = (3/2) α k``.  Here
    ``lam = λ_HC / k = (3/2) α``.

    * The damping is ``lam k δ^n δ̇``, zero at ``δ = 0``: the force is continuous at
      the contact edge (Kelvin-Voigt's jumps by ``c δ̇`` there).
    * ``max(., 0)``: the wall never pulls.  While the tool withdraws faster than
      ``1 / lam`` (``lam δ̇ < -1``) the force is 0, where Hunt-Crossley would be
      adhesive.
    * At ``n = 1`` and ``lam = 0`` it is ``Wall(normal, point, ke=k)``, force for
      force.  At ``n = 1`` and ``lam > 0`` it is **not** a Kelvin-Voigt wall: its
      damping ``lam k δ`` grows with the penetration; at one penetration ``δ`` it is
      ``Wall(normal, point, ke=k, damping=lam * k * δ)``.  No constant ``damping``
      matches it at every ``δ``.
    * Under a constant pressing force ``f`` at rest the penetration is
      ``(f / k)^(1/n)``, the contact stiffness there ``df_n/dδ = n k δ^(n-1)``.

    Parameters
    ----------
    normal : array_like, shape (3,)
        Unit outward normal (base frame); its norm must be 1 (not renormalised).
    point : array_like, shape (3,)
        A point of the plane (m).
    k : float
        Stiffness coefficient (N/m^n), > 0.
    n : float
        Exponent of the penetration, within ``N_RANGE`` = [0.5, 3] (1: linear,
        1.5: Hertz).
    lam : float, optional
        Damping relative to the stiffness (s/m), >= 0 (default 0: a nonlinear spring);
        ``lam = (3/2) α`` of Hunt & Crossley.

    Raises
    ------
    ValueError, TypeError
        For a parameter that is not a finite real number in its range, naming it (a
        zero or non-unit ``normal`` included).

    References
    ----------
    K. H. Hunt and F. R. E. Crossley, "Coefficient of restitution interpreted as
    damping in vibroimpact", J. Appl. Mech. 42(2), 440-445, 1975.
    D. W. Marhefka and D. E. Orin, "A compliant contact model with nonlinear damping
    for simulation of robotic systems", IEEE Trans. SMC-A 29(6), 566-572, 1999.

    Examples
    --------
    >>> w = HuntCrossleyWall((0, 0, 1), (0, 0, 0.4), k=2e6, n=1.5, lam=0.5)
    >>> round(w.depth((0.5, 0.0, 0.3999)), 12)  # 0.1 mm in
    0.0001
    >>> w.force(0.0, (0.5, 0.0, 0.3999), (0, 0, 0)).round(9).tolist()  # 2e6 * 1e-6 = 2 N
    [-0.0, -0.0, -2.0]
    >>> w.force(0.0, (0.5, 0.0, 0.3999), (0, 0, -0.1)).round(9).tolist()  # moving in: x 1.05
    [-0.0, -0.0, -2.1]
    >>> w.force(0.0, (0.5, 0.0, 0.3999), (0, 0, 3.0)).tolist()  # withdrawing fast: never pulls
    [0.0, 0.0, 0.0]
    """

    #: The exponents ``n`` accepted, inclusive.  Contact models use 1 (linear) to 3/2
    #: (Hertz) and up to about 2 (soft materials; Marhefka & Orin 1999); 0.5 and 3
    #: bound that with margin, and beyond them a ``k`` in N/m^n is no longer a number
    #: one could guess or fit.
    N_RANGE: ClassVar[tuple[float, float]] = (0.5, 3.0)

    normal: tuple
    point: tuple
    k: float
    n: float
    lam: float = 0.0

    def __post_init__(self) -> None:
        _set_plane(self)  # Wall's checks of the normal and the point
        object.__setattr__(self, "k", positive_float("k", self.k))
        n = finite_float("n", self.n)
        lo, hi = self.N_RANGE
        if not lo <= n <= hi:
            raise ValueError(f"n must be within [{lo:g}, {hi:g}], got {self.n!r}")
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "lam", nonnegative_float("lam", self.lam))

    def depth(self, p: ArrayLike) -> float:
        """Penetration ``δ = normal . (point - p)`` (m): > 0 inside the wall.

        Parameters
        ----------
        p : array_like, shape (3,)
            Position (m).

        Returns
        -------
        float

        Examples
        --------
        >>> w = HuntCrossleyWall((1, 0, 0), (0.5, 0, 0), k=1e4, n=1.0)
        >>> round(w.depth((0.52, 0, 0)), 12)  # 2 cm in front of the wall
        -0.02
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
            ``-f_n normal``.

        Examples
        --------
        >>> w = HuntCrossleyWall((0, 0, 1), (0, 0, 0), k=1e3, n=2.0)
        >>> w.force(0.0, (0, 0, -0.1), (0, 0, 0)).round(9).tolist()  # 1e3 * 0.1**2
        [-0.0, -0.0, -10.0]
        """
        t = finite_float("t", t)
        return np.array(self.fast()(t, _vec3("p", p), _vec3("v", v)))

    def fast(self) -> FastEnvForce:
        """The force as an unchecked closure ``(t, p, v) -> (Fx, Fy, Fz)`` (plain floats).

        Returns
        -------
        callable
            For the simulator's inner loop (:func:`fti_analysis.env.fast_force`): no
            validation, no numpy.

        Examples
        --------
        >>> f = HuntCrossleyWall((1, 0, 0), (0.5, 0, 0), 100.0, n=1.0).fast()
        >>> f(0.0, (0.25, 0.0, 0.0), (0.0, 0.0, 0.0))
        (-25.0, -0.0, -0.0)
        """
        n0, n1, n2 = self.normal
        c0, c1, c2 = self.point
        k, n, lam = self.k, self.n, self.lam

        if lam == 0.0:

            def force(t, p, v):
                d = n0 * (c0 - p[0]) + n1 * (c1 - p[1]) + n2 * (c2 - p[2])
                if d <= 0.0:
                    return _ZERO
                fn = k * d**n
                return (-fn * n0, -fn * n1, -fn * n2)

            return force

        def force_damped(t, p, v):
            d = n0 * (c0 - p[0]) + n1 * (c1 - p[1]) + n2 * (c2 - p[2])
            if d <= 0.0:
                return _ZERO
            g = 1.0 - lam * (n0 * v[0] + n1 * v[1] + n2 * v[2])  # 1 + lam * rate
            if g <= 0.0:
                return _ZERO
            fn = k * d**n * g
            return (-fn * n0, -fn * n1, -fn * n2)

        return force_damped
