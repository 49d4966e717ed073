"""The three-link PUMA 560 arm of Sec. VII: kinematics, dynamics (Eq. (1)) and the two plants.

:class:`Arm` evaluates the wrist-centre kinematics and the joint-space dynamics

    D(q) q'' + C(q, q') q' + g(q) + tau_f(q') = tau - tau_e            (Eq. (1))

from code that :mod:`fti_analysis._arm_codegen` derived symbolically and cached in
``fti_analysis/_generated/puma560_arm3.py`` (importing this module does not import
sympy).  :func:`nominal_arm` is the model the controller knows, :func:`true_arm` the
simulated plant with the model uncertainty of Sec. VII-A: a 10 kg tool and joint
friction ``tau_f = 5.0 sgn(q') + 8.0 q'``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._generated import puma560_arm3 as _cached
from .._smalllinalg import solve3
from .._validation import (
    as_count,
    as_finite,
    check_joint_limits,
    finite_float,
    nonnegative_float,
    positive_float,
)
from ..robot.dh import DHLink
from . import puma560
from .puma560 import D4, GRAVITY, LINKS

__all__ = [
    "Arm",
    "nominal_arm",
    "true_arm",
    "plot_arm",
    "display_equations",
    "toolbox_errors",
]

_FUNCTIONS = (
    "fkine",
    "jacobian",
    "jdot_qdot",
    "inertia",
    "coriolis",
    "coriolis_matrix",
    "gravity",
    "h",
    "energy",
    "tool_position",
    "tool_jacobian",
    "frames",
    "terms",
    "h_at_wrist",
    "terms_at_wrist",
    "terms_fkine",
    "terms_fkine_at_wrist",
)


@lru_cache(maxsize=8)
def _functions(links: tuple[DHLink, ...], d4: float) -> dict[str, Callable[..., tuple]]:
    """The compiled functions: the cached module, or a fresh derivation (slow)."""
    if puma560.parameter_digest(links, d4) == _cached.PARAMETER_DIGEST:
        namespace: dict[str, Any] = vars(_cached)
    else:
        from .._arm_codegen import compile_functions

        namespace = compile_functions(links, d4)
    return {name: namespace[name] for name in _FUNCTIONS}


_FLOAT64 = np.dtype(np.float64)  # the native float64 descriptor (a singleton in numpy)


def _vec3(name: str, value: ArrayLike) -> tuple[float, float, float]:
    """A finite 3-vector as a tuple of floats, or ValueError/TypeError naming ``name``
    (the shared validator: complex, bool and string entries are TypeErrors).

    The common inputs of the hot calls, a float64 array of shape (3,) or a list/tuple of
    three Python floats, are checked directly (finite, or the shared validator's error);
    anything else goes through the shared validator.
    """
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == (3,):
        x, y, z = value.tolist()
    elif type(value) in (list, tuple) and len(value) == 3 and all(type(v) is float for v in value):
        x, y, z = value
    else:
        x = y = z = None
    # one test for all three: a sum of finite floats is finite unless it overflows, and
    # an overflowing (finite) input falls through to the validator, which returns it
    if x is not None and math.isfinite(x + y + z):
        return x, y, z
    arr = as_finite(name, value)  # raises for a non-finite entry, naming ``name``
    if arr.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector (shape (3,)), got shape {arr.shape}")
    x, y, z = arr.tolist()
    return x, y, z


def _mat(flat: Sequence[float]) -> np.ndarray:
    return np.array(flat).reshape(3, 3)


class Arm:
    """A three-link revolute arm (default: PUMA 560 links 1-3) with a point-mass tool.

    Parameters
    ----------
    links : tuple of fti_analysis.robot.DHLink, optional
        Link parameters (default :data:`fti_analysis.paper.puma560.LINKS`): standard DH,
        revolute, without joint offset or flip.  Other values are derived afresh with
        sympy on first use (seconds), then cached.
    d4 : float, optional
        Offset of the end point (wrist centre) along z3 (m), default ``D4 = 0.4318``.
    tool_mass : float, optional
        Mass of the point-mass tool (kg), default 0.
    tool_offset : array_like, optional
        Location of the tool in frame 3 (m); default the wrist centre ``(0, 0, d4)``.
    coulomb, viscous : float, optional
        Joint friction ``tau_f = coulomb sgn(q') + viscous q'`` (N m, N m s/rad),
        the same for every joint (Sec. VII-A); default 0.
    motor_inertia : bool, optional
        Add the armature inertia ``G**2 Jm`` to the diagonal of D (default True, as
        the toolbox's PUMA 560 model does).
    g0 : float, optional
        Gravitational acceleration along -z (m/s^2), default ``GRAVITY = 9.81``.
    name : str, optional
        A label.

    Attributes
    ----------
    qlim : numpy.ndarray
        Joint limits, shape (3, 2), rad.
    tool_mass, coulomb, viscous, g0 : float
        As given.
    tool_offset : numpy.ndarray
        Tool location in frame 3, shape (3,).

    Notes
    -----
    All state arguments are 3-vectors of floats (``q`` in rad, ``qd`` in rad/s);
    wrong shapes, NaN or infinity raise ``ValueError``.  The end point and the task
    space are the wrist centre in the base frame (z up, origin at the mounting
    surface).

    Examples
    --------
    >>> arm = nominal_arm()
    >>> arm.fkine([0.0, 0.0, 0.0]).round(4)   # L-shaped zero pose: arm out along x
    array([ 0.4521, -0.15  ,  1.1036])
    """

    def __init__(
        self,
        links: tuple[DHLink, ...] = LINKS,
        *,
        d4: float = D4,
        tool_mass: float = 0.0,
        tool_offset: ArrayLike | None = None,
        coulomb: float = 0.0,
        viscous: float = 0.0,
        motor_inertia: bool = True,
        g0: float = GRAVITY,
        name: str = "PUMA 560 links 1-3",
    ) -> None:
        links = tuple(links)
        if len(links) != 3 or not all(isinstance(link, DHLink) for link in links):
            raise ValueError(f"links must be three DHLink, got {links!r}")
        self.links = links
        self.d4 = finite_float("d4", d4)
        self.tool_mass = nonnegative_float("tool_mass", tool_mass)
        offset = (0.0, 0.0, self.d4) if tool_offset is None else tool_offset
        self.tool_offset = np.array(_vec3("tool_offset", offset))
        self.tool_offset.flags.writeable = False
        self.coulomb = nonnegative_float("coulomb", coulomb)
        self.viscous = nonnegative_float("viscous", viscous)
        self.motor_inertia = bool(motor_inertia)
        self.g0 = nonnegative_float("g0", g0)
        self.name = str(name)
        self.qlim = puma560.qlim(links)
        self.qlim.flags.writeable = False
        im = puma560.motor_inertia(links) if self.motor_inertia else np.zeros(3)
        self._p = (self.tool_mass, *self.tool_offset.tolist(), *im.tolist(), self.g0)
        self._f = _functions(links, self.d4)
        if self.tool_offset.tolist() == [0.0, 0.0, self.d4]:  # J_t = J: cheaper code
            self._f = self._f | {
                "terms": self._f["terms_at_wrist"],
                "terms_fkine": self._f["terms_fkine_at_wrist"],
                "h": self._f["h_at_wrist"],
            }
        self._has_friction = self.coulomb != 0.0 or self.viscous != 0.0

    def __repr__(self) -> str:
        return (
            f"Arm({self.name!r}, tool_mass={self.tool_mass:g}, "
            f"tool_offset={self.tool_offset.tolist()}, coulomb={self.coulomb:g}, "
            f"viscous={self.viscous:g}, motor_inertia={self.motor_inertia})"
        )

    # --- kinematics -----------------------------------------------------------------
    def fkine(self, q: ArrayLike) -> np.ndarray:
        """Wrist-centre position X(q) in the base frame.

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3,), metres.

        Raises
        ------
        ValueError
            Wrong shape or non-finite input.

        Examples
        --------
        >>> from fti_analysis.paper.puma560 import Q_READY
        >>> nominal_arm().fkine(Q_READY).round(3)
        array([ 0.596, -0.15 ,  0.657])
        """
        return np.array(self._f["fkine"](_vec3("q", q), self._p))

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Jacobian J(q) = dX/dq of the wrist centre.

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3, 3), m/rad.

        Raises
        ------
        ValueError
            Wrong shape or non-finite input.
        """
        return _mat(self._f["jacobian"](_vec3("q", q), self._p))

    def jdot_qdot(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """The velocity-product term J'(q, q') q' of the task acceleration X'' = J q'' + J' q'.

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (3,), m/s^2.

        Raises
        ------
        ValueError
            Wrong shape or non-finite input.
        """
        return np.array(self._f["jdot_qdot"](_vec3("q", q), _vec3("qd", qd), self._p))

    def tool_position(self, q: ArrayLike) -> np.ndarray:
        """Position of the point-mass tool in the base frame (m), shape (3,).

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3,).
        """
        return np.array(self._f["tool_position"](_vec3("q", q), self._p))

    def tool_jacobian(self, q: ArrayLike) -> np.ndarray:
        """Jacobian J_t(q) of the tool point, shape (3, 3).

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3, 3).
        """
        return _mat(self._f["tool_jacobian"](_vec3("q", q), self._p))

    def frames(self, q: ArrayLike) -> np.ndarray:
        """Origins of frames 0-3 and the wrist centre, for drawing the arm.

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (5, 3): base, frame 1 (shoulder), frame 2 (elbow), frame 3, wrist centre.
        """
        return np.array(self._f["frames"](_vec3("q", q), self._p)).reshape(5, 3)

    # --- dynamics -------------------------------------------------------------------
    def inertia(self, q: ArrayLike) -> np.ndarray:
        """Joint-space inertia matrix D(q) of Eq. (1), including the tool.

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3, 3), symmetric positive definite, kg m^2.

        Raises
        ------
        ValueError
            Wrong shape or non-finite input.
        """
        return _mat(self._f["inertia"](_vec3("q", q), self._p))

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Coriolis and centrifugal torques C(q, q') q' of Eq. (1).

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (3,), N m.
        """
        return np.array(self._f["coriolis"](_vec3("q", q), _vec3("qd", qd), self._p))

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """The matrix C(q, q') from the Christoffel symbols of D (so D' - 2C is skew).

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (3, 3), N m s.
        """
        return _mat(self._f["coriolis_matrix"](_vec3("q", q), _vec3("qd", qd), self._p))

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Gravity torques g(q) = dV/dq (the torque that holds the arm still).

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3,), N m.
        """
        return np.array(self._f["gravity"](_vec3("q", q), self._p))

    def h(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """h(q, q') = C(q, q') q' + g(q), Eq. (2).

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (3,), N m.
        """
        qdv = _vec3("qd", qd)
        return _finite_result("h", np.array(self._f["h"](_vec3("q", q), qdv, self._p)), qdv)

    def friction(self, qd: ArrayLike) -> np.ndarray:
        """Joint friction tau_f = coulomb sgn(q') + viscous q' (Sec. VII-A).

        Parameters
        ----------
        qd : array_like, shape (3,)
            Joint velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (3,), N m; zeros for the nominal arm.

        Examples
        --------
        >>> true_arm().friction([1.0, -0.5, 0.0])
        array([13., -9.,  0.])
        """
        v = np.array(_vec3("qd", qd))
        return self.coulomb * np.sign(v) + self.viscous * v

    def energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """Total mechanical energy: kinetic q'^T D q' / 2 plus potential (zero at z = 0).

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        float
            Joules.
        """
        kin, pot = self._f["energy"](_vec3("q", q), _vec3("qd", qd), self._p)
        return kin + pot

    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """Kinetic energy q'^T D(q) q' / 2 (J).

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        float
        """
        return self._f["energy"](_vec3("q", q), _vec3("qd", qd), self._p)[0]

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravitational potential energy, zero at the mounting surface z = 0 (J).

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        float
        """
        return self._f["energy"](_vec3("q", q), (0.0, 0.0, 0.0), self._p)[1]

    def terms(
        self, q: ArrayLike, qd: ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """D(q), h(q, q'), J(q) and J'(q, q') q' in one call (the controller's hot loop).

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        D : numpy.ndarray
            Shape (3, 3).
        h : numpy.ndarray
            Shape (3,), ``C q' + g``.
        J : numpy.ndarray
            Shape (3, 3).
        jdot_qdot : numpy.ndarray
            Shape (3,).

        Examples
        --------
        >>> D, h, J, jdq = nominal_arm().terms([0.0, 0.5, -2.0], [0.0, 0.0, 0.0])
        >>> bool(np.allclose(D, D.T)), bool(np.allclose(jdq, 0.0))
        (True, True)
        """
        # the 24 outputs as 8 rows of 3: D (rows 0-2), h (3), J (4-6), J' q' (7)
        r = self._f["terms"](_vec3("q", q), _vec3("qd", qd), self._p)
        out = np.fromiter(r, _FLOAT64, 24).reshape(8, 3)
        return out[:3], out[3], out[4:7], out[7]

    def unchecked_functions(self) -> tuple[Callable[..., tuple], Callable[..., tuple]]:
        """``(terms, kin)`` on sequences of floats, without input checks, for hot loops.

        The contract of :meth:`fti_analysis.robot.SerialArm.unchecked_functions`, so that
        the general controller (:class:`fti_analysis.controller.ForceTrackingController`,
        position task) and simulator (:func:`fti_analysis.sim.simulate`) run this arm
        as they run any other.  :meth:`terms` validates its input and builds numpy
        arrays, which costs more than the dynamics themselves when a simulation calls
        it every RK4 stage; these call the generated code directly.

        Returns
        -------
        terms : callable
            ``terms(q, qd) -> (D, h)``: D row major (9 floats) and h = C q' + g (3).
        kin : callable
            ``kin(q, qd) -> (p, R, J, jdqd)``: the wrist-centre position (3), ``None``
            for the orientation (the arm's task is the position only), the
            position Jacobian (3 x 3, row major) and J' q' (3).

        Notes
        -----
        The generated kernel computes D, h, J, J' q' and the wrist centre together (the
        same numbers, bit for bit, as :meth:`terms` and :meth:`fkine`); ``terms`` and
        ``kin`` called with the same ``(q, qd)`` values as the call before reuse its
        evaluation (the values are compared, so a sequence changed in place is
        evaluated afresh), and a controller step or an RK4 stage costs one kernel call.

        Examples
        --------
        >>> arm = nominal_arm()
        >>> terms, kin = arm.unchecked_functions()
        >>> D, h = terms((0.0, 0.5, -2.0), (0.0, 0.0, 0.0))
        >>> p, R, J, jdqd = kin((0.0, 0.5, -2.0), (0.0, 0.0, 0.0))
        >>> len(D), len(h), len(p), R, len(J), [abs(v) for v in jdqd]
        (9, 3, 3, None, 9, [0.0, 0.0, 0.0])
        """
        terms_raw, p = self._f["terms_fkine"], self._p  # D, h, J, J' q' and X (27)
        # the state and the evaluation of the last terms() call, compared by value
        a0 = a1 = a2 = b0 = b1 = b2 = math.nan
        last: tuple = ()

        def evaluate(q, qd) -> tuple:
            nonlocal a0, a1, a2, b0, b1, b2, last
            if (
                q[0] == a0
                and q[1] == a1
                and q[2] == a2
                and qd[0] == b0
                and qd[1] == b1
                and qd[2] == b2
            ):
                return last
            r = terms_raw(q, qd, p)
            a0, a1, a2 = q
            b0, b1, b2 = qd
            last = r
            return r

        def terms(q, qd) -> tuple:
            r = evaluate(q, qd)
            return r[:9], r[9:12]

        def kin(q, qd) -> tuple:
            r = evaluate(q, qd)
            return r[24:27], None, r[12:21], r[21:24]

        return terms, kin

    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, tau_ext: ArrayLike | None = None
    ) -> np.ndarray:
        """Joint accelerations from Eq. (1): D q'' + h + tau_f = tau - tau_ext.

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and velocities (rad/s).
        tau : array_like, shape (3,)
            Actuator torques (N m).
        tau_ext : array_like, shape (3,), optional
            External joint torques, e.g. ``J^T f_e`` of a contact force (N m).

        Returns
        -------
        numpy.ndarray
            q'', shape (3,), rad/s^2.

        Examples
        --------
        >>> arm = nominal_arm()
        >>> q = [0.0, 0.5, -2.0]
        >>> qdd = arm.forward_dynamics(q, [0, 0, 0], arm.gravity(q))  # holding torque
        >>> bool(np.allclose(qdd, 0.0, atol=1e-12))
        True
        """
        qv = _vec3("q", q)
        qdv = _vec3("qd", qd)
        t1, t2, t3 = _vec3("tau", tau)
        if tau_ext is not None:
            e1, e2, e3 = _vec3("tau_ext", tau_ext)
            t1, t2, t3 = t1 - e1, t2 - e2, t3 - e3
        r = self._f["terms"](qv, qdv, self._p)
        b1, b2, b3 = t1 - r[9], t2 - r[10], t3 - r[11]
        if self._has_friction:
            c, v = self.coulomb, self.viscous
            b1 -= c * _sgn(qdv[0]) + v * qdv[0]
            b2 -= c * _sgn(qdv[1]) + v * qdv[1]
            b3 -= c * _sgn(qdv[2]) + v * qdv[2]
        return _finite_result("forward_dynamics", np.array(solve3(r[:9], (b1, b2, b3))), qdv)

    # --- limits and inverse kinematics ----------------------------------------------
    def within_limits(self, q: ArrayLike) -> bool:
        """True when every joint angle lies within :attr:`qlim` (inclusive).

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Returns
        -------
        bool
        """
        v = np.array(_vec3("q", q))
        return bool(np.all((v >= self.qlim[:, 0]) & (v <= self.qlim[:, 1])))

    def check_limits(self, q: ArrayLike) -> None:
        """Raise ValueError naming the first joint whose angle is outside :attr:`qlim`.

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).

        Raises
        ------
        ValueError
            A joint is out of its limits (or bad input).

        Examples
        --------
        >>> nominal_arm().check_limits([0.0, 4.0, 0.0])  # doctest: +ELLIPSIS
        Traceback (most recent call last):
            ...
        ValueError: joint 2 (shoulder) angle 4.0000 rad (229.2 deg) is outside its limits ...
        """
        check_joint_limits(_vec3("q", q), self.qlim, [link.name for link in self.links])

    def ikine(
        self,
        x: ArrayLike,
        q0: ArrayLike,
        *,
        tol: float = 1e-10,
        max_cond: float = 1e4,
    ) -> np.ndarray:
        """Joint angles that put the wrist centre at ``x``, by Newton's method from ``q0``.

        The closed-form reach test of the PUMA geometry (``a1 = d2 = 0``, joint 2 and 3
        axes parallel) runs first, so a point out of reach is reported as such; then
        MINPACK's hybrid Newton method (``scipy.optimize.root``) with the analytic
        Jacobian converges to the solution branch of the seed.  Angles out of the limits
        are wrapped by 2 pi when that brings them inside.

        Parameters
        ----------
        x : array_like, shape (3,)
            Target wrist-centre position in the base frame (m).
        q0 : array_like, shape (3,)
            Seed joint angles (rad); picks the branch (elbow up/down, left/right).
        tol : float, optional
            Position tolerance (m), default 1e-10.
        max_cond : float, optional
            Largest accepted condition number of J at the solution, default 1e4.

        Returns
        -------
        numpy.ndarray
            Joint angles, shape (3,), within the limits.

        Raises
        ------
        ValueError
            ``x`` out of reach, the solution at or near a singular configuration, no
            convergence from the seed, or the solution outside the joint limits.

        Examples
        --------
        >>> from fti_analysis.paper.puma560 import Q_READY, X_READY
        >>> arm = nominal_arm()
        >>> q = arm.ikine(X_READY + [0.0, 0.0, 0.1], Q_READY)
        >>> bool(np.allclose(arm.fkine(q), X_READY + [0.0, 0.0, 0.1], atol=1e-10))
        True
        """
        target = np.array(_vec3("x", x))
        seed = np.array(_vec3("q0", q0))
        tol = positive_float("tol", tol)
        max_cond = positive_float("max_cond", max_cond)
        if max_cond < 1.0:
            raise ValueError(f"max_cond must be at least 1 (a condition number), got {max_cond!r}")
        self._check_reach(target)
        from scipy.optimize import root

        def residual(qv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            t = tuple(qv.tolist())
            return (
                np.array(self._f["fkine"](t, self._p)) - target,
                _mat(self._f["jacobian"](t, self._p)),
            )

        sol = root(residual, seed, jac=True, method="hybr", options={"xtol": 1e-14})
        q = sol.x
        err = float(np.linalg.norm(residual(q)[0]))
        cond = float(np.linalg.cond(self.jacobian(q)))
        if not math.isfinite(cond) or cond > max_cond:
            raise ValueError(
                f"x = {target.tolist()} is at or near a singular configuration "
                f"(condition number of J {cond:.3g} > max_cond = {max_cond:g})"
            )
        if err > tol:
            raise ValueError(
                f"inverse kinematics did not converge from q0 = {seed.tolist()} to "
                f"x = {target.tolist()}: residual {err:.3g} m > tol = {tol:g} m"
            )
        for i in range(3):
            lo, hi = self.qlim[i]
            for shift in (0.0, -2 * math.pi, 2 * math.pi):
                if lo <= q[i] + shift <= hi:
                    q[i] += shift
                    break
        self.check_limits(q)
        return q

    def _check_reach(self, x: np.ndarray) -> None:
        """Closed-form reachability of the wrist centre for the PUMA geometry."""
        l1, l2, l3 = self.links
        d1, d3, a2, a3 = l1.d, l2.d + l3.d, l2.a, l3.a
        rho2 = x[0] ** 2 + x[1] ** 2 - d3**2
        if rho2 < 0:
            raise ValueError(
                f"x = {x.tolist()} is out of reach: it is {math.hypot(x[0], x[1]):.4f} m "
                f"from the waist axis, closer than the shoulder offset {abs(d3):.4f} m"
            )
        dist = math.hypot(math.sqrt(rho2), x[2] - d1)
        l_fore = math.hypot(a3, self.d4)
        lo, hi = abs(a2 - l_fore), a2 + l_fore
        if not lo <= dist <= hi:
            raise ValueError(
                f"x = {x.tolist()} is out of reach: its distance {dist:.4f} m from the "
                f"shoulder lies outside [{lo:.4f}, {hi:.4f}] m"
            )


def _finite_result(method: str, out: np.ndarray, qd) -> np.ndarray:
    """``out``, or a ValueError when finite input overflowed (the velocity terms)."""
    if not np.all(np.isfinite(out)):
        raise ValueError(
            f"{method}: the result overflows for finite input (qd = {list(qd)!r} rad/s: the "
            "velocity terms exceed the float range)"
        )
    return out


def _sgn(v: float) -> float:
    return (v > 0.0) - (v < 0.0)


def display_equations(digits: int = 4) -> dict[str, Any]:
    """Compact trigonometric forms of a few derived terms of the nominal arm, for display.

    The tool is removed; the armature inertias stay as the symbols ``im1, im2, im3``
    and gravity as ``g0``; the numbers are rounded to ``digits`` significant digits.
    Keys: ``"D11"``, ``"D12"``, ``"D22"``, ``"D23"``, ``"D33"``, ``"g2"``, ``"g3"``,
    ``"X"`` (the wrist centre, a 3 x 1 matrix).  Imports sympy and derives the model
    (a few seconds); the arm's own evaluation never does.

    Parameters
    ----------
    digits : int
        Significant digits of the printed coefficients.

    Returns
    -------
    dict of sympy expressions
    """
    from .._arm_codegen import display_equations as derived

    return derived(digits)


def toolbox_errors(n_states: int = 200, seed: int = 20260412) -> dict[str, float]:
    """The nominal arm against roboticstoolbox-python, term by term, at random states.

    The reference is an independent implementation: a three-link ``DHRobot`` of
    ``Puma560().links[:3]`` with friction removed and the tool transform ``Tz(d4)``, so
    that its end point is the wrist centre.  Its ``gravload``/``rne`` give the torque
    that *holds* the arm, which is g(q) of Eq. (1) with the same sign.  The states are
    drawn by ``numpy.random.default_rng(seed)``: joint angles uniform within the joint
    limits, velocities uniform in +-2 rad/s.

    Parameters
    ----------
    n_states : int
        How many random states, >= 1.
    seed : int
        The generator's seed.

    Returns
    -------
    dict of str to float
        For D(q), C(q, qd) qd, g(q), X(q), J(q) and J'(q, qd) qd: the largest relative
        error over the states, max |ours - toolbox| / max |toolbox| at each state.

    Raises
    ------
    ImportError
        Without roboticstoolbox-python (the ``lab`` and ``dev`` extras).
    ValueError
        For ``n_states`` < 1.
    """
    n_states = as_count("n_states", n_states, minimum=1)
    import roboticstoolbox as rtb
    from spatialmath import SE3

    puma = rtb.models.DH.Puma560()
    ref = rtb.DHRobot(puma.links[:3], tool=SE3.Tz(puma.links[3].d)).nofriction(True, True)
    arm = nominal_arm()
    rng = np.random.default_rng(seed)
    lim = puma560.qlim()
    qs = rng.uniform(lim[:, 0], lim[:, 1], size=(n_states, 3))
    qds = rng.uniform(-2.0, 2.0, size=(n_states, 3))
    zero = np.zeros(3)

    def rel(a, b):
        return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))

    checks = {
        "D(q)": lambda q, v: rel(arm.inertia(q), ref.inertia(q)),
        "C(q, qd) qd": lambda q, v: rel(arm.coriolis(q, v), ref.rne(q, v, zero, gravity=zero)),
        "g(q)": lambda q, v: rel(arm.gravity(q), ref.gravload(q)),
        "X(q)": lambda q, v: rel(arm.fkine(q), ref.fkine(q).t),
        "J(q)": lambda q, v: rel(arm.jacobian(q), ref.jacob0(q)[:3]),
        "J'(q, qd) qd": lambda q, v: rel(arm.jdot_qdot(q, v), ref.jacob0_dot(q, v)[:3] @ v),
    }
    return {
        name: max(err(q, v) for q, v in zip(qs, qds, strict=True)) for name, err in checks.items()
    }


def nominal_arm() -> Arm:
    """The model the controller knows (Sec. VII-A): PUMA 560 links 1-3, no tool, no friction.

    Returns
    -------
    Arm

    Examples
    --------
    >>> arm = nominal_arm()
    >>> arm.tool_mass, arm.coulomb, arm.viscous
    (0.0, 0.0, 0.0)
    """
    return Arm(name="nominal PUMA 560 links 1-3")


def true_arm(
    tool_mass: float = 10.0,
    coulomb: float = 5.0,
    viscous: float = 8.0,
    tool_offset: ArrayLike | None = None,
) -> Arm:
    """The simulated plant of Sec. VII-A: a 10 kg tool and tau_f = 5.0 sgn(q') + 8.0 q'.

    Parameters
    ----------
    tool_mass : float, optional
        Tool mass (kg), a point mass "attached to the third link"; default 10.
    coulomb, viscous : float, optional
        Friction coefficients of every joint (N m, N m s/rad); default 5.0, 8.0.
    tool_offset : array_like, optional
        Tool location in frame 3 (m); default the wrist centre ``(0, 0, d4)``.

    Returns
    -------
    Arm

    Examples
    --------
    >>> arm = true_arm()
    >>> arm.tool_mass, arm.coulomb, arm.viscous
    (10.0, 5.0, 8.0)
    """
    return Arm(
        tool_mass=tool_mass,
        tool_offset=tool_offset,
        coulomb=coulomb,
        viscous=viscous,
        name="true PUMA 560 links 1-3 with tool and friction",
    )


def plot_arm(
    arm: Arm,
    qs: ArrayLike,
    ax: Any = None,
    *,
    labels: Sequence[str] | None = None,
    wall_x: float | None = None,
) -> Any:
    """Draw the arm as a 3-D stick figure (base, shoulder, elbow, wrist centre).

    Parameters
    ----------
    arm : Arm
        The arm.
    qs : array_like, shape (3,) or (k, 3)
        One or several configurations (rad).
    ax : matplotlib 3-D axes, optional
        Where to draw; a new figure is made when omitted.
    labels : sequence of str, optional
        One legend label per configuration.
    wall_x : float, optional
        Draw the plane x = wall_x (the environment of Sec. VII) as a translucent wall.

    Returns
    -------
    matplotlib 3-D axes
    """
    import matplotlib.pyplot as plt

    qs = np.atleast_2d(np.asarray(qs, dtype=float))
    if ax is None:
        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="3d")
    for k, q in enumerate(qs):
        pts = arm.frames(q)
        label = None if labels is None else labels[k]
        (line,) = ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "o-", lw=3, ms=4, label=label)
        ax.plot(*pts[-1], "*", ms=12, color=line.get_color())
    if wall_x is not None:
        yy, zz = np.meshgrid([-0.5, 0.3], [0.0, 1.2])
        ax.plot_surface(np.full_like(yy, wall_x), yy, zz, alpha=0.2, color="grey")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_xlim(-0.2, 0.9)
    ax.set_ylim(-0.55, 0.55)
    ax.set_zlim(0.0, 1.2)
    ax.set_box_aspect((1.1, 1.1, 1.2))
    if labels is not None:
        ax.legend(loc="upper left")
    return ax
