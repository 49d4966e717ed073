"""The six-axis PUMA 560 of Sec. VIII: pose, Jacobian and joint-space dynamics on floats.

:class:`Arm6` evaluates, for a chain of revolute links in standard Denavit-Hartenberg
form (default: the six links of :data:`fti_analysis.puma560.LINKS6`),

    D(q) q'' + C(q, q') q' + g(q) + tau_f(q') = tau - J(q)^T w            (Eq. (1))

with the pose, geometric Jacobian ``J`` and ``J'(q, q') q'`` of the tool centre point
(TCP), where ``w`` is the wrench the robot exerts on the environment at the TCP.  A
symbolic Lagrangian (as for the three-link :class:`fti_analysis.arm.Arm`) is too heavy
for six axes, so the terms come from the two classical recursions, written out once
per arm as straight-line Python on floats (the per-link constants baked in, exact
zeros folded away, twist cosines and sines within 1e-15 of 0 or +-1 taken exactly)
and compiled with :func:`exec` -- the generator of :mod:`fti_analysis.robot`, which
this class uses (its :class:`~fti_analysis.robot.SerialArm` for these links gives the
same code, bit for bit):

* the recursive Newton-Euler algorithm (Luh, Walker & Paul 1980) for ``h = C q' + g``
  (the torques at ``q'' = 0``), in the frames ``i'`` = DH frame ``i - 1`` turned by
  the joint angle ``theta_i`` (joint axis ``z``, link constants fixed);
* the composite-rigid-body algorithm (Walker & Orin 1982) for ``D``;
* a forward recursion in the base frame for the TCP pose, ``J`` and ``J' q'`` (the
  TCP acceleration at ``q'' = 0``).

:func:`nominal_arm6` is the controller's model (no tool, no friction), :func:`true_arm6`
the simulated plant: the tool (JR3 wrist force sensor and probe) as a point mass and
the joint friction of the toolbox's PUMA 560 (:func:`fti_analysis.puma560.joint_friction6`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from . import puma560
from ._validation import as_finite, as_nonnegative, check_joint_limits
from .puma560 import GRAVITY, LINKS6, DHLink

__all__ = [
    "Arm6",
    "nominal_arm6",
    "true_arm6",
    "TOOL_LENGTH",
    "TOOL_MASS",
    "TOOL_COM_Z",
]

#: Wrist centre to probe tip along z6 (m).  Assumed: the paper gives no tool geometry;
#: a JR3 wrist force/torque sensor (about 40 mm thick) plus a probe of about 160 mm.
TOOL_LENGTH = 0.20

#: Mass of the tool (JR3 sensor with its mounting plates and the probe), kg.  Assumed.
TOOL_MASS = 1.0

#: Centre of mass of the tool on z6 (m), assumed half way along the tool.
TOOL_COM_Z = 0.10


# --- the kernels: those of fti_analysis.robot.SerialArm ----------------------------
def _functions(links, tool_mass, tool_com, tcp, motor_inertia, g0) -> dict[str, Callable]:
    """``terms``, ``kin``, ``origins`` and ``rne(q, qd, qdd, g)`` of the six-axis chain.

    The kernels are :class:`fti_analysis.robot.SerialArm`'s, generated from the same
    recursions in the same order (bit for bit the code this module generated before,
    ``tests/test_robot.py``); ``rne`` takes the gravitational acceleration ``g``
    (0 or ``g0``) as before, mapped to SerialArm's gravity scale ``g / g0``.
    """
    from .robot import JointFriction, SerialArm, Tool

    arm = SerialArm(
        links,
        tool=Tool(mass=tool_mass, com=tuple(tool_com.tolist()), tcp=tuple(tcp.tolist())),
        friction=(JointFriction(),) * len(links),
        armature=motor_inertia,
        gravity=(0.0, 0.0, -g0),
    )
    f = arm._f
    rne = f["rne"]

    def rne_g(q, qd, qdd, g):
        return rne(q, qd, qdd, g / g0 if g0 else 0.0)

    return {"terms": f["terms"], "kin": f["kin"], "origins": f["origins"], "rne": rne_g}


# --- input checks ------------------------------------------------------------------
def _vec(name: str, value: ArrayLike, n: int) -> tuple[float, ...]:
    """A finite n-vector as a tuple of floats, or ValueError/TypeError naming ``name``."""
    arr = as_finite(name, value)
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a {n}-vector (shape ({n},)), got shape {arr.shape}")
    return tuple(arr.tolist())


def _sgn(v: float) -> float:
    return (v > 0.0) - (v < 0.0)


class Arm6:
    """A six-axis revolute arm (default: the PUMA 560) with a point-mass tool and a TCP.

    Parameters
    ----------
    links : tuple of DHLink, optional
        Six links in standard DH form (default :data:`fti_analysis.puma560.LINKS6`).
    tool_mass : float, optional
        Mass of the point-mass tool (kg), default 0.
    tool_com : array_like, shape (3,), optional
        Where the tool mass sits, in frame 6 (m); default the origin of frame 6.
    tcp : array_like, shape (3,), optional
        The tool centre point in frame 6 (m), where the pose, the Jacobian and the
        contact wrench are taken; default the origin of frame 6 (the wrist centre).
    coulomb, viscous : array_like, shape (6,), optional
        Joint-side friction ``tau_f = coulomb sgn(q') + viscous q'`` (N m, N m s/rad);
        default zeros.
    g0 : float, optional
        Gravitational acceleration along -z of the base frame (m/s^2), default 9.81.
    motor_inertia : array_like, shape (6,), optional
        Armature inertia added to the diagonal of D (kg m^2); default ``G**2 Jm``
        of each link, as in the toolbox (:func:`fti_analysis.puma560.motor_inertia`).
    name : str, optional
        A label.

    Attributes
    ----------
    n : int
        Number of joints (6).
    qlim : numpy.ndarray
        Joint limits, shape (6, 2), rad.
    tool_mass, g0 : float
        As given.
    tool_com, tcp, coulomb, viscous, motor_inertia : numpy.ndarray
        As given (read-only).

    Notes
    -----
    Conventions are the toolbox's: base frame z up with its origin at the mounting
    surface, link frame ``i`` at the distal end of link ``i``, gravity ``-g0 z``; the
    gravity torque ``g(q)`` is the torque that holds the arm (the toolbox's
    ``gravload``).  Joint-space states are 6-vectors (rad, rad/s); wrong shapes, NaN or
    infinity raise ``ValueError`` naming the argument.

    Examples
    --------
    >>> from fti_analysis.puma560 import Q_NOMINAL6
    >>> arm = nominal_arm6()
    >>> T = arm.fkine(Q_NOMINAL6)
    >>> T[:3, 3].round(3), float(T[2, 2].round(12))   # probe tip 0.2 m below the wrist
    (array([ 0.596, -0.15 ,  0.457]), -1.0)
    """

    n: int = 6

    def __init__(
        self,
        links: tuple[DHLink, ...] = LINKS6,
        tool_mass: float = 0.0,
        tool_com: ArrayLike = (0.0, 0.0, 0.0),
        tcp: ArrayLike = (0.0, 0.0, 0.0),
        coulomb: ArrayLike | None = None,
        viscous: ArrayLike | None = None,
        g0: float = GRAVITY,
        motor_inertia: ArrayLike | None = None,
        name: str = "puma560-6",
    ) -> None:
        links = tuple(links)
        if len(links) != 6 or not all(isinstance(link, DHLink) for link in links):
            raise ValueError(f"links must be six DHLink, got {links!r}")
        self.links = links
        self.tool_mass = float(as_nonnegative("tool_mass", tool_mass))
        self.tool_com = self._frozen(_vec("tool_com", tool_com, 3))
        self.tcp = self._frozen(_vec("tcp", tcp, 3))
        zeros = (0.0,) * 6
        self.coulomb = self._frozen(
            zeros if coulomb is None else _vec("coulomb", as_nonnegative("coulomb", coulomb), 6)
        )
        self.viscous = self._frozen(
            zeros if viscous is None else _vec("viscous", as_nonnegative("viscous", viscous), 6)
        )
        self.g0 = float(as_nonnegative("g0", g0))
        im = (
            puma560.motor_inertia(links)
            if motor_inertia is None
            else as_nonnegative("motor_inertia", motor_inertia)
        )
        self.motor_inertia = self._frozen(_vec("motor_inertia", im, 6))
        self.name = str(name)
        self.qlim = puma560.qlim(links)
        self.qlim.flags.writeable = False
        self._f = _functions(
            links, self.tool_mass, self.tool_com, self.tcp, self.motor_inertia, self.g0
        )
        self._has_friction = bool(np.any(self.coulomb) or np.any(self.viscous))

    @staticmethod
    def _frozen(values: Sequence[float]) -> np.ndarray:
        arr = np.array(values, dtype=float)
        arr.flags.writeable = False
        return arr

    def __repr__(self) -> str:
        return (
            f"Arm6({self.name!r}, tool_mass={self.tool_mass:g}, "
            f"tool_com={self.tool_com.tolist()}, tcp={self.tcp.tolist()}, "
            f"coulomb={self.coulomb.round(4).tolist()}, viscous={self.viscous.round(4).tolist()})"
        )

    # --- fast path ------------------------------------------------------------------
    def unchecked_functions(self) -> tuple[Callable[..., tuple], Callable[..., tuple]]:
        """``(terms, kin)`` on sequences of six floats, without input checks, for hot loops.

        Returns
        -------
        terms : callable
            ``terms(q, qd) -> (D, h)``: ``D`` the inertia matrix as a flat row-major
            tuple of 36 floats, ``h = C(q, q') q' + g(q)`` a tuple of 6 floats (no
            friction).
        kin : callable
            ``kin(q, qd) -> (p, R, J, jdqd)``: the TCP position (3 floats), its
            rotation matrix row-major (9), the geometric Jacobian ``[v; omega]``
            row-major (36) and ``J'(q, q') q'`` (6), all in the base frame.

        Notes
        -----
        Pass tuples or lists of Python floats: numpy scalars work but are several
        times slower in the generated scalar code.

        Examples
        --------
        >>> terms, kin = nominal_arm6().unchecked_functions()
        >>> D, h = terms((0.0,) * 6, (0.0,) * 6)
        >>> len(D), len(h), [len(x) for x in kin((0.0,) * 6, (0.0,) * 6)]
        (36, 6, [3, 9, 36, 6])
        """
        return self._f["terms"], self._f["kin"]

    # --- kinematics -----------------------------------------------------------------
    def fkine(self, q: ArrayLike) -> np.ndarray:
        """Pose of the TCP frame: the rotation of frame 6, the origin at :attr:`tcp`.

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (4, 4), the homogeneous transform from the base frame.

        Raises
        ------
        ValueError
            Wrong shape or non-finite input.
        """
        p, rot, _, _ = self._f["kin"](_vec("q", q, 6), (0.0,) * 6)
        out = np.eye(4)
        out[:3, :3] = np.reshape(rot, (3, 3))
        out[:3, 3] = p
        return out

    def frames(self, q: ArrayLike) -> np.ndarray:
        """Origins of the base frame, frames 1-6 and the TCP (for drawing the arm).

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (8, 3), metres, base frame.
        """
        return np.reshape(self._f["origins"](_vec("q", q, 6)), (8, 3))

    def wrist_centre(self, q: ArrayLike) -> np.ndarray:
        """The wrist centre, where the axes of joints 4-6 meet (origin of frames 4, 5, 6).

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (3,), metres, base frame (the origin of frame 4).

        Examples
        --------
        >>> from fti_analysis.puma560 import Q_NOMINAL6
        >>> nominal_arm6().wrist_centre(Q_NOMINAL6).round(3)
        array([ 0.596, -0.15 ,  0.657])
        """
        return self.frames(q)[4].copy()

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian of the TCP in the base frame, rows ``[v; omega]``.

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (6, 6): TCP velocity (m/s) and angular velocity (rad/s) per unit
            joint rate.
        """
        return np.reshape(self._f["kin"](_vec("q", q, 6), (0.0,) * 6)[2], (6, 6))

    def jdot_qdot(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """``J'(q, q') q'``, so that the TCP acceleration is ``[a; alpha] = J q'' + J' q'``.

        Parameters
        ----------
        q, qd : array_like, shape (6,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (6,): m/s^2 and rad/s^2.
        """
        return np.array(self._f["kin"](_vec("q", q, 6), _vec("qd", qd, 6))[3])

    # --- dynamics -------------------------------------------------------------------
    def inertia(self, q: ArrayLike) -> np.ndarray:
        """Joint-space inertia D(q), with the armature inertia and the tool mass.

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (6, 6), symmetric positive definite, kg m^2.
        """
        return np.reshape(self._f["terms"](_vec("q", q, 6), (0.0,) * 6)[0], (6, 6))

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Coriolis and centrifugal torques C(q, q') q' (N m), shape (6,).

        Parameters
        ----------
        q, qd : array_like, shape (6,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (6,).
        """
        return np.array(self._f["rne"](_vec("q", q, 6), _vec("qd", qd, 6), (0.0,) * 6, 0.0))

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Gravity torques g(q), the torque that holds the arm still (toolbox ``gravload``).

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (6,), N m.
        """
        zero = (0.0,) * 6
        return np.array(self._f["rne"](_vec("q", q, 6), zero, zero, self.g0))

    def h(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """h(q, q') = C(q, q') q' + g(q) (N m), shape (6,).

        Parameters
        ----------
        q, qd : array_like, shape (6,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (6,).
        """
        return np.array(self._f["terms"](_vec("q", q, 6), _vec("qd", qd, 6))[1])

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        """Joint torques ``D q'' + C q' + g`` (no friction), by Newton-Euler directly.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (6,)
            Joint angles (rad), velocities (rad/s) and accelerations (rad/s^2).

        Returns
        -------
        numpy.ndarray
            Shape (6,), N m.
        """
        return np.array(
            self._f["rne"](_vec("q", q, 6), _vec("qd", qd, 6), _vec("qdd", qdd, 6), self.g0)
        )

    def friction(self, qd: ArrayLike) -> np.ndarray:
        """Joint friction ``tau_f = coulomb sgn(q') + viscous q'`` (N m), shape (6,).

        Parameters
        ----------
        qd : array_like, shape (6,)
            Joint velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (6,); zeros for the nominal arm.
        """
        v = np.array(_vec("qd", qd, 6))
        return self.coulomb * np.sign(v) + self.viscous * v

    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, wrench: ArrayLike | None = None
    ) -> np.ndarray:
        """Joint accelerations from ``D q'' + h + tau_f = tau - J^T w`` (Eq. (1)).

        Parameters
        ----------
        q, qd : array_like, shape (6,)
            Joint angles (rad) and velocities (rad/s).
        tau : array_like, shape (6,)
            Actuator torques (N m).
        wrench : array_like, shape (6,), optional
            Force (N) and moment (N m) that the robot exerts on the environment at the
            TCP, in the base frame; the environment pushes back with ``-wrench``.

        Returns
        -------
        numpy.ndarray
            q'', shape (6,), rad/s^2.

        Examples
        --------
        >>> from fti_analysis.puma560 import Q_NOMINAL6
        >>> arm = true_arm6()
        >>> qdd = arm.forward_dynamics(Q_NOMINAL6, np.zeros(6), arm.gravity(Q_NOMINAL6))
        >>> bool(np.allclose(qdd, 0.0, atol=1e-12))
        True
        """
        qv, qdv = _vec("q", q, 6), _vec("qd", qd, 6)
        rhs = np.array(_vec("tau", tau, 6))
        D, h = self._f["terms"](qv, qdv)
        rhs -= h
        if wrench is not None:
            w = np.array(_vec("wrench", wrench, 6))
            rhs -= np.reshape(self._f["kin"](qv, qdv)[2], (6, 6)).T @ w
        if self._has_friction:
            rhs -= self.friction(qdv)
        return np.linalg.solve(np.reshape(D, (6, 6)), rhs)

    def energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """Kinetic plus potential energy (J); the potential is zero at z = 0.

        Parameters
        ----------
        q, qd : array_like, shape (6,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        float
        """
        v = np.array(_vec("qd", qd, 6))
        return 0.5 * float(v @ self.inertia(q) @ v) + self.potential_energy(q)

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravitational potential energy ``g0 sum m_i z_i`` of the links and the tool (J).

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Returns
        -------
        float
        """
        qv = _vec("q", q, 6)
        pose = np.eye(4)
        height = 0.0
        for i, (link, qi) in enumerate(zip(self.links, qv, strict=True)):
            c, s = math.cos(qi), math.sin(qi)
            ca, sa = math.cos(link.alpha), math.sin(link.alpha)
            pose = pose @ np.array(
                [
                    [c, -s * ca, s * sa, link.a * c],
                    [s, c * ca, -c * sa, link.a * s],
                    [0.0, sa, ca, link.d],
                    [0.0, 0.0, 0.0, 1.0],
                ]
            )
            height += link.m * (pose[2, :3] @ np.asarray(link.r, dtype=float) + pose[2, 3])
            if i == 5:
                height += self.tool_mass * (pose[2, :3] @ self.tool_com + pose[2, 3])
        return self.g0 * float(height)

    # --- limits and inverse kinematics ----------------------------------------------
    def check_limits(self, q: ArrayLike) -> None:
        """Raise ValueError naming the first joint whose angle is outside :attr:`qlim`.

        Parameters
        ----------
        q : array_like, shape (6,)
            Joint angles (rad).

        Raises
        ------
        ValueError
            A joint is out of its limits (or bad input).

        Examples
        --------
        >>> nominal_arm6().check_limits([0.0, 0.5, -2.0, 0.0, 2.0, 0.0])  # doctest: +ELLIPSIS
        Traceback (most recent call last):
            ...
        ValueError: joint 5 (wrist pitch) angle 2.0000 rad (114.6 deg) is outside its limits ...
        """
        check_joint_limits(_vec("q", q, 6), self.qlim, [link.name for link in self.links])

    def ikine(self, T: ArrayLike, q0: ArrayLike, *, tol: float = 1e-10) -> np.ndarray:
        """Joint angles that put the TCP frame at pose ``T``, iterating from the seed ``q0``.

        Least squares (``scipy.optimize.least_squares``, analytic Jacobian) on the
        position error and the rotation error ``R(q) - R_T`` (9 entries, weighted by
        1 m); the seed picks the branch (shoulder left/right, elbow up/down, wrist
        flip).  Angles out of the limits are wrapped by 2 pi when that brings them in.

        Parameters
        ----------
        T : array_like, shape (4, 4)
            Target pose of the TCP frame (homogeneous transform, base frame).
        q0 : array_like, shape (6,)
            Seed joint angles (rad).
        tol : float, optional
            Largest accepted residual (position in m, rotation entries), default 1e-10.

        Returns
        -------
        numpy.ndarray
            Joint angles, shape (6,), within the limits.

        Raises
        ------
        ValueError
            ``T`` is not a rigid transform, the pose is not reached from ``q0`` (out
            of reach or no convergence), or the solution leaves the joint limits.

        Examples
        --------
        >>> from fti_analysis.puma560 import Q_NOMINAL6
        >>> arm = nominal_arm6()
        >>> T = arm.fkine(Q_NOMINAL6)
        >>> T[2, 3] -= 0.05   # 5 cm lower, same orientation
        >>> q = arm.ikine(T, Q_NOMINAL6)
        >>> bool(np.allclose(arm.fkine(q), T, atol=1e-10))
        True
        """
        target = as_finite("T", T)
        if target.shape != (4, 4):
            raise ValueError(f"T must be a 4x4 homogeneous transform, got shape {target.shape}")
        rot_t = target[:3, :3]
        if not np.allclose(rot_t @ rot_t.T, np.eye(3), atol=1e-9) or np.linalg.det(rot_t) < 0:
            raise ValueError("T must hold a rotation matrix in its upper-left 3x3 block")
        seed = np.array(_vec("q0", q0, 6))
        tol = float(as_nonnegative("tol", tol))
        kin = self._f["kin"]
        zero = (0.0,) * 6
        from scipy.optimize import least_squares

        def residual(qv: np.ndarray) -> np.ndarray:
            p, rot, _, _ = kin(tuple(qv.tolist()), zero)
            return np.concatenate([np.array(p) - target[:3, 3], np.array(rot) - rot_t.ravel()])

        def jac(qv: np.ndarray) -> np.ndarray:
            _, rot, j, _ = kin(tuple(qv.tolist()), zero)
            j = np.reshape(j, (6, 6))
            rot = np.reshape(rot, (3, 3))
            out = np.empty((12, 6))
            out[:3] = j[:3]
            for k in range(6):  # dR/dq_k = [omega_k]x R
                out[3:, k] = np.cross(j[3:, k][:, None], rot, axis=0).ravel()
            return out

        sol = least_squares(residual, seed, jac=jac, method="lm", xtol=1e-15, ftol=1e-15)
        q = sol.x
        err = float(np.max(np.abs(residual(q))))
        if not err <= tol:
            raise ValueError(
                f"inverse kinematics did not reach the pose from q0 = {seed.round(4).tolist()}: "
                f"residual {err:.3g} > tol = {tol:g} (out of reach, or a seed too far away)"
            )
        for i in range(6):
            lo, hi = self.qlim[i]
            for shift in (0.0, -2 * math.pi, 2 * math.pi):
                if lo <= q[i] + shift <= hi:
                    q[i] += shift
                    break
        self.check_limits(q)
        return q


def nominal_arm6() -> Arm6:
    """The controller's model of Sec. VIII: the PUMA 560, no tool mass, no friction.

    The TCP is the probe tip, ``(0, 0, TOOL_LENGTH)`` in frame 6, as for the plant:
    the controller knows the tool geometry but not its mass or the joint friction.

    Returns
    -------
    Arm6

    Examples
    --------
    >>> arm = nominal_arm6()
    >>> arm.tool_mass, arm.tcp.tolist(), bool(np.any(arm.coulomb))
    (0.0, [0.0, 0.0, 0.2], False)
    """
    return Arm6(tcp=(0.0, 0.0, TOOL_LENGTH), name="nominal PUMA 560")


def true_arm6(
    tool_mass: float = TOOL_MASS,
    coulomb: ArrayLike | None = None,
    viscous: ArrayLike | None = None,
) -> Arm6:
    """The simulated plant: the tool as a point mass on link 6 and the joint friction.

    Parameters
    ----------
    tool_mass : float, optional
        Mass of the JR3 sensor and probe (kg), at ``(0, 0, TOOL_COM_Z)`` in frame 6;
        default :data:`TOOL_MASS`.
    coulomb, viscous : array_like, shape (6,), optional
        Joint-side friction; default :func:`fti_analysis.puma560.joint_friction6`
        (the toolbox's motor friction reflected through the gears, Coulomb averaged).

    Returns
    -------
    Arm6

    Examples
    --------
    >>> arm = true_arm6()
    >>> arm.tool_mass, arm.viscous.round(2).tolist()
    (1.0, [5.8, 9.5, 3.98, 0.41, 0.43, 0.22])
    """
    c_default, v_default = puma560.joint_friction6()
    return Arm6(
        tool_mass=tool_mass,
        tool_com=(0.0, 0.0, TOOL_COM_Z),
        tcp=(0.0, 0.0, TOOL_LENGTH),
        coulomb=c_default if coulomb is None else coulomb,
        viscous=v_default if viscous is None else viscous,
        name="true PUMA 560 with tool and friction",
    )
