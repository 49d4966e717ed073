"""SerialArm: pose, Jacobian and joint-space dynamics of any serial arm of revolute joints.

:class:`SerialArm` evaluates, for ``n >= 1`` revolute joints described by
:class:`~fti_analysis.robot.DHLink` (standard or modified DH) or
:class:`~fti_analysis.robot.FrameLink` (general joint frames, as in a URDF),

    D(q) q'' + C(q, q') q' + g(q) + tau_f(q') = tau - J(q)^T w            (Eq. (1))

with the pose, the geometric Jacobian ``J`` and ``J'(q, q') q'`` of the tool centre point
(TCP), where ``w`` is the wrench the robot exerts on the environment at the TCP.  The
terms come from kernels generated once per arm as straight-line Python on floats
(:mod:`fti_analysis.robot._codegen`); the checked numpy methods sit on top of them and
:meth:`SerialArm.unchecked_functions` hands the kernels out for hot loops.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_finite, as_nonnegative, check_joint_limits, nonnegative_float
from ._codegen import build_chain, compile_chain
from ._inertial import require_nonsingular
from .dh import DHLink, FrameLink, JointFriction, Tool

__all__ = ["SerialArm"]

#: Default gravity vector (m/s^2) in the base (world) frame: the toolbox's default.
GRAVITY = (0.0, 0.0, -9.81)


def _vec(name: str, value: ArrayLike, n: int) -> tuple[float, ...]:
    """A finite n-vector as a tuple of floats, or ValueError/TypeError naming ``name``."""
    arr = as_finite(name, value)
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a {n}-vector (shape ({n},)), got shape {arr.shape}")
    return tuple(arr.tolist())


def _finite(values: Sequence[float]) -> bool:
    """Whether every float of a kernel's tuple is finite (no NaN, no infinity)."""
    return all(map(math.isfinite, values))


def _reflected(i: int, link: DHLink | FrameLink) -> float:
    """``G**2 Jm`` of a link, or a ValueError naming G and Jm where it overflows."""
    try:
        value = link.G**2 * link.Jm
    except OverflowError:  # G**2 beyond the float range: no motor inertia, none reflected
        value = 0.0 if link.Jm == 0.0 else math.inf
    if not math.isfinite(value):
        label = f" ({link.name!r})" if link.name else ""
        raise ValueError(
            f"link {i + 1}{label}: its reflected motor inertia G**2 Jm overflows the float "
            f"range (G = {link.G!r}, Jm = {link.Jm!r})"
        )
    return value


def _large_fields(links: Sequence[DHLink | FrameLink], tool: Tool) -> list[str]:
    """The fields, with their owner, whose size overflows when squared or multiplied by
    another field (beyond 1e150): the causes of constants that exceed the float range."""
    out = []
    for i, link in enumerate(links):
        where = f"link {i + 1}" + (f" ({link.name!r})" if link.name else "")
        fields = {"m": (link.m,), "r": link.r, "I": link.I}
        if isinstance(link, DHLink):
            fields |= {"d": (link.d,), "a": (link.a,)}
        else:
            fields["translation"] = link.translation
        for key, values in fields.items():
            if max(abs(v) for v in values) > _LARGE:
                out.append(f"{where} {key} = {values if len(values) > 1 else values[0]!r}")
    for key in ("mass", "com", "tcp", "inertia"):
        values = getattr(tool, key)
        values = values if isinstance(values, tuple) else (values,)
        if max(abs(v) for v in values) > _LARGE:
            out.append(f"tool {key} = {values if len(values) > 1 else values[0]!r}")
    return out


#: Beyond this a field's square, or its product with another such field, overflows.
_LARGE = 1e150


def _require_finite_chain(chain, links: Sequence[DHLink | FrameLink], tool: Tool) -> None:
    """ValueError naming the fields whose constants (frame, mass moment ``m r``, inertia
    about the joint ``I + m |r|^2``) overflow the float range: data too large for floats."""
    for i, c in enumerate(chain.links):
        values = [*(x for row in c.R for x in row), *c.p, c.m, *c.h, *c.inertia]
        if not _finite(values):
            label = f" ({links[i].name!r})" if links[i].name else ""
            large = _large_fields(links, tool)
            cause = f": too large: {'; '.join(large)}" if large else ""
            raise ValueError(
                f"link {i + 1}{label}: its constants (frame, mass moment m r, inertia about "
                f"the joint I + m |r|^2) exceed the float range{cause}; use SI units"
            )
    for name, (R, p) in (("flange", chain.flange), ("tool", chain.tcp)):
        if not _finite([*(x for row in R for x in row), *p]):
            large = _large_fields(links, tool)
            cause = f": too large: {'; '.join(large)}" if large else ""
            raise ValueError(f"the {name} frame exceeds the float range{cause}")


def _frozen(values: ArrayLike) -> np.ndarray:
    arr = np.array(values, dtype=float)
    arr.flags.writeable = False
    return arr


def _as_link(i: int, link: object) -> DHLink | FrameLink:
    """A link of the arm, or a TypeError naming its index."""
    if isinstance(link, DHLink | FrameLink):
        return link
    raise TypeError(f"links[{i}] must be a DHLink or a FrameLink, got {link!r}")


def _rigid(name: str, value: ArrayLike) -> np.ndarray:
    T = as_finite(name, value)
    if T.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 homogeneous transform, got shape {T.shape}")
    R = T[:3, :3]
    if (
        not np.allclose(R @ R.T, np.eye(3), atol=1e-9)
        or np.linalg.det(R) < 0
        or not np.array_equal(T[3], [0.0, 0.0, 0.0, 1.0])
    ):
        raise ValueError(f"{name} must be a rigid transform (rotation, translation), got {T!r}")
    return T


class SerialArm:
    """A serial arm of ``n >= 1`` revolute joints with a tool, friction and gravity.

    Parameters
    ----------
    links : sequence of DHLink or FrameLink
        The links from the base out (DH links of either convention and general
        frame links may be mixed).  A prismatic joint is refused.
    tool : Tool, optional
        The tool on the flange (mass, centre of mass, TCP); default none: the TCP is
        the origin of the flange frame.
    friction : sequence of JointFriction, optional
        One per joint; default no friction.
    armature : array_like, shape (n,), optional
        Motor inertia reflected to the joints, added to the diagonal of D (kg m^2);
        default ``G**2 Jm`` of each link.
    gravity : array_like, shape (3,), optional
        Gravitational acceleration in the base (world) frame, default ``(0, 0, -9.81)``.
    base : array_like, shape (4, 4), optional
        Pose of the robot's base in the world frame; default identity.
    name : str, optional
        A label.
    backend : {"codegen", "pinocchio"}, optional
        Who evaluates the kernels: ``"codegen"`` (default), straight-line Python
        generated for this arm (no dependency), or ``"pinocchio"``, a pinocchio model built
        from the same constants (the ``urdf`` extra; faster from about six joints on,
        see ``benchmarks/results/bench_robot.txt``).  Both have the same contracts.

    Attributes
    ----------
    n : int
        Number of joints.
    links : tuple of DHLink or FrameLink
    tool : Tool
    joint_friction : tuple of JointFriction
    armature, gravity_vector, qlim : numpy.ndarray
        Read-only; ``qlim`` has shape (n, 2), rad (infinite where unlimited).
    backend : str
        As given.
    has_dynamics : bool
        False when some link has no inertial data (a URDF without ``<inertial>``):
        the kinematics work, the dynamics raise ValueError naming those links.

    Notes
    -----
    The Jacobian rows are ``[v; omega]`` in the base frame at the TCP (the toolbox's
    ``jacob0``, pinocchio's ``LOCAL_WORLD_ALIGNED``); ``g(q)`` is the torque that holds
    the arm (the toolbox's ``gravload``).  Joint-space arguments are n-vectors; wrong
    shapes, NaN or infinity raise ValueError naming the argument.

    Examples
    --------
    >>> from fti_analysis.robot import DHLink, SerialArm, Tool
    >>> arm = SerialArm(
    ...     [DHLink(a=0.4, m=2.0, r=(-0.2, 0.0, 0.0)), DHLink(a=0.3, m=1.0, r=(-0.15, 0.0, 0.0))],
    ...     tool=Tool(tcp=(0.05, 0.0, 0.0)),
    ...     gravity=(0.0, -9.81, 0.0),
    ... )
    >>> arm.fkine([0.0, 0.0])[:3, 3].round(3)
    array([0.75, 0.  , 0.  ])
    >>> arm.gravity([0.0, 0.0]).round(4)   # holding both links out horizontally
    array([9.3195, 1.4715])
    """

    def __init__(
        self,
        links: Sequence[DHLink | FrameLink],
        *,
        tool: Tool | None = None,
        friction: Sequence[JointFriction] | None = None,
        armature: ArrayLike | None = None,
        gravity: ArrayLike = GRAVITY,
        base: ArrayLike | None = None,
        name: str = "",
        backend: str = "codegen",
    ) -> None:
        if isinstance(links, DHLink | FrameLink) or not isinstance(links, Sequence):
            raise TypeError(f"links must be a sequence of DHLink or FrameLink, got {links!r}")
        links = tuple(_as_link(i, link) for i, link in enumerate(links))
        if not links:
            raise ValueError("links must hold at least one link, got an empty sequence")
        for i, link in enumerate(links):
            if link.joint != "revolute":
                label = f" ({link.name!r})" if link.name else ""
                raise ValueError(
                    f"joint {i + 1}{label} is {link.joint}: SerialArm models revolute joints only"
                )
        n = len(links)
        self.links = links
        self.n = n
        if tool is None:
            tool = Tool()
        if not isinstance(tool, Tool):
            raise TypeError(f"tool must be a Tool, got {tool!r}")
        self.tool = tool
        if friction is None:
            friction = (JointFriction(),) * n
        if isinstance(friction, JointFriction) or not isinstance(friction, Sequence):
            raise TypeError(f"friction must be a sequence of {n} JointFriction, got {friction!r}")
        friction = tuple(friction)
        if len(friction) != n or not all(isinstance(f, JointFriction) for f in friction):
            raise ValueError(
                f"friction must be {n} JointFriction (one per joint), got {friction!r}"
            )
        self.joint_friction = friction
        self._viscous = np.array([f.viscous for f in friction])
        self._coulomb = np.array([f.coulomb for f in friction])
        self._coulomb_neg = np.array([f.coulomb_neg for f in friction])
        self._has_friction = bool(
            np.any(self._viscous) or np.any(self._coulomb) or np.any(self._coulomb_neg)
        )
        if armature is None:
            arm_in = [_reflected(i, link) for i, link in enumerate(links)]
        else:
            arm_in = as_nonnegative("armature", armature)
        self.armature = _frozen(_vec("armature", arm_in, n))
        self.gravity_vector = _frozen(_vec("gravity", gravity, 3))
        self.base = None if base is None else _frozen(_rigid("base", base))
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, got {type(name).__name__}: {name!r}")
        self.name = str(name)
        self.qlim = _frozen([link.qlim for link in links])
        self._no_inertia = tuple(
            link.name or f"link {i + 1}"
            for i, link in enumerate(links)
            if isinstance(link, FrameLink) and not link.inertial
        )
        self.has_dynamics = not self._no_inertia
        with np.errstate(over="ignore", invalid="ignore"):  # checked next
            self._chain = build_chain(links, tool, self.armature, self.gravity_vector, self.base)
        _require_finite_chain(self._chain, links, tool)
        if backend == "codegen":
            self._f = compile_chain(self._chain)
        elif backend == "pinocchio":
            from ._pinocchio import pinocchio_functions

            self._f = pinocchio_functions(self._chain)
        else:
            raise ValueError(f"backend must be 'codegen' or 'pinocchio', got {backend!r}")
        self.backend = backend

    def replace(self, **changes) -> SerialArm:
        """A copy with some constructor arguments changed (the links, tool, friction,
        armature, gravity, base, name or backend), e.g. the plant with a tool that the
        controller's model lacks.

        Parameters
        ----------
        **changes
            Constructor argument name -> new value.

        Returns
        -------
        SerialArm

        Examples
        --------
        >>> from fti_analysis.paper.puma560 import LINKS6
        >>> arm = SerialArm(LINKS6, name="PUMA 560")
        >>> arm.replace(tool=Tool(mass=1.0, tcp=(0.0, 0.0, 0.2))).tool.mass
        1.0
        """
        known = ("links", "tool", "friction", "armature", "gravity", "base", "name", "backend")
        unknown = sorted(set(changes) - set(known))
        if unknown:
            raise TypeError(f"replace() got unknown arguments {unknown}; known: {', '.join(known)}")
        args = {
            "links": self.links,
            "tool": self.tool,
            "friction": self.joint_friction,
            "armature": self.armature,
            "gravity": self.gravity_vector,
            "base": self.base,
            "name": self.name,
            "backend": self.backend,
        } | changes
        links = args.pop("links")
        return SerialArm(links, **args)

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"SerialArm({label}n={self.n}, tool_mass={self.tool.mass:g}, "
            f"tcp={list(self.tool.tcp)}, gravity={self.gravity_vector.tolist()})"
        )

    @property
    def source(self) -> str:
        """The generated Python source of the kernels (for inspection; codegen backend)."""
        return self._f["source"]  # type: ignore[return-value]

    def _require_dynamics(self) -> None:
        if self._no_inertia:
            names = ", ".join(repr(s) for s in self._no_inertia)
            raise ValueError(
                f"arm {self.name or '(unnamed)'} has no inertial data for links {names}: "
                "it has kinematics only (fkine, jacobian, jdot_qdot, ikine); dynamics refused"
            )

    def _q(self, name: str, value: ArrayLike) -> tuple[float, ...]:
        return _vec(name, value, self.n)

    def _overflow(
        self, method: str, q: Sequence[float], qd: Sequence[float] | None = None, **others
    ) -> ValueError:
        """The ValueError of finite input whose result overflows, naming what is at fault.

        Called once a checked method's result is not finite (never on the way of a
        finite result): the arm's own data at ``q`` (the terms at rest), else the
        velocity terms of ``qd`` (they grow as qd**2), else the ``others`` arguments
        (``tau``, ``wrench``, ``qdd``) given by name.
        """
        zero = (0.0,) * self.n
        _, _, J, _ = self._f["kin"](q, zero)
        rest = J if self._no_inertia else J + tuple(self._f["terms"](q, zero)[0])
        if not self._no_inertia:
            rest += tuple(self._f["rne"](q, zero, zero, 1.0))
        if not _finite(rest):
            culprit = (
                f"the arm's data (base, link lengths, masses, inertias, tool, gravity) exceed the "
                f"float range at q = {list(q)!r}"
            )
        elif qd is not None and not (
            _finite(self._f["kin"](q, qd)[3])
            and (self._no_inertia or _finite(self._f["terms"](q, qd)[1]))
            and _finite(self._friction_unchecked(qd).tolist())
        ):
            culprit = (
                f"qd = {list(qd)!r} rad/s: the velocity terms, which grow as qd**2, exceed "
                "the float range"
            )
        elif others:
            culprit = ", ".join(f"{k} = {list(v)!r}" for k, v in others.items())
            culprit += ": the result exceeds the float range"
        else:
            culprit = f"at q = {list(q)!r} the result exceeds the float range"
        return ValueError(
            f"SerialArm.{method} overflows: the result is not finite for finite input ({culprit})"
        )

    # --- fast path ------------------------------------------------------------------
    def unchecked_functions(self) -> tuple[Callable[..., tuple], Callable[..., tuple]]:
        """``(terms, kin)`` on sequences of n floats, without input checks, for hot loops.

        The contract the controller and the simulator rely on.

        Returns
        -------
        terms : callable
            ``terms(q, qd) -> (D, h)``: ``D`` the inertia matrix as a flat row-major
            tuple of ``n * n`` floats, ``h = C(q, q') q' + g(q)`` a tuple of n floats
            (no friction).  For an arm without inertial data it raises ValueError.
        kin : callable
            ``kin(q, qd) -> (p, R, J, jdqd)``: the TCP position (3 floats), its
            rotation matrix row-major (9), the geometric Jacobian ``[v; omega]``
            row-major (``6 * n``) and ``J'(q, q') q'`` (6), all in the base frame.

        Notes
        -----
        Pass tuples or lists of Python floats: numpy scalars work but are several
        times slower in the generated scalar code.

        Examples
        --------
        >>> from fti_analysis.robot import DHLink, SerialArm
        >>> terms, kin = SerialArm([DHLink(a=0.5, m=1.0)] * 3).unchecked_functions()
        >>> D, h = terms((0.0,) * 3, (0.0,) * 3)
        >>> len(D), len(h), [len(x) for x in kin((0.0,) * 3, (0.0,) * 3)]
        (9, 3, [3, 9, 18, 6])
        """
        if self._no_inertia:
            message = self._require_dynamics

            def terms(q: Sequence[float], qd: Sequence[float]) -> tuple:
                message()
                return ()  # pragma: no cover

            return terms, self._f["kin"]
        return self._f["terms"], self._f["kin"]

    # --- kinematics -----------------------------------------------------------------
    def fkine(self, q: ArrayLike) -> np.ndarray:
        """Pose of the TCP frame in the base (world) frame.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (4, 4), a homogeneous transform.

        Raises
        ------
        ValueError
            Wrong shape or non-finite input.
        """
        qv = self._q("q", q)
        p, rot, _, _ = self._f["kin"](qv, (0.0,) * self.n)
        if not (_finite(p) and _finite(rot)):
            raise self._overflow("fkine", qv)
        out = np.eye(4)
        out[:3, :3] = np.reshape(rot, (3, 3))
        out[:3, 3] = p
        return out

    def frames(self, q: ArrayLike) -> np.ndarray:
        """Origins of joint 1's frame, of the n link frames and of the TCP (for drawing).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (n + 2, 3), metres, base frame.
        """
        qv = self._q("q", q)
        out = self._f["origins"](qv)
        if not _finite(out):
            raise self._overflow("frames", qv)
        return np.reshape(out, (self.n + 2, 3))

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian of the TCP in the base frame, rows ``[v; omega]``.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (6, n).
        """
        qv = self._q("q", q)
        J = self._f["kin"](qv, (0.0,) * self.n)[2]
        if not _finite(J):
            raise self._overflow("jacobian", qv)
        return np.reshape(J, (6, self.n))

    def jdot_qdot(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """``J'(q, q') q'``, so that the TCP acceleration is ``[a; alpha] = J q'' + J' q'``.

        Parameters
        ----------
        q, qd : array_like, shape (n,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (6,): m/s^2 and rad/s^2 (the classical acceleration of the TCP).
        """
        qv, qdv = self._q("q", q), self._q("qd", qd)
        out = self._f["kin"](qv, qdv)[3]
        if not _finite(out):
            raise self._overflow("jdot_qdot", qv, qdv)
        return np.array(out)

    # --- dynamics -------------------------------------------------------------------
    def inertia(self, q: ArrayLike) -> np.ndarray:
        """Joint-space inertia D(q), with the armature inertia and the tool.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (n, n), symmetric positive definite, kg m^2.
        """
        self._require_dynamics()
        qv = self._q("q", q)
        D = self._f["terms"](qv, (0.0,) * self.n)[0]
        if not _finite(D):
            raise self._overflow("inertia", qv)
        return np.reshape(D, (self.n, self.n))

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Coriolis and centrifugal torques ``C(q, q') q'`` (N m), shape (n,).

        Parameters
        ----------
        q, qd : array_like, shape (n,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (n,).
        """
        self._require_dynamics()
        zero = (0.0,) * self.n
        qv, qdv = self._q("q", q), self._q("qd", qd)
        out = self._f["rne"](qv, qdv, zero, 0.0)
        if not _finite(out):
            raise self._overflow("coriolis", qv, qdv)
        return np.array(out)

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Gravity torques g(q), the torques that hold the arm still (toolbox ``gravload``).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray
            Shape (n,), N m.
        """
        self._require_dynamics()
        zero = (0.0,) * self.n
        qv = self._q("q", q)
        out = self._f["rne"](qv, zero, zero, 1.0)
        if not _finite(out):
            raise self._overflow("gravity", qv)
        return np.array(out)

    def h(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """``h(q, q') = C(q, q') q' + g(q)`` (N m), without friction.

        Parameters
        ----------
        q, qd : array_like, shape (n,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (n,).
        """
        self._require_dynamics()
        qv, qdv = self._q("q", q), self._q("qd", qd)
        out = self._f["terms"](qv, qdv)[1]
        if not _finite(out):
            raise self._overflow("h", qv, qdv)
        return np.array(out)

    def friction(self, qd: ArrayLike) -> np.ndarray:
        """Joint friction ``tau_f(q')`` (N m): viscous plus Coulomb, zero Coulomb at rest.

        Parameters
        ----------
        qd : array_like, shape (n,)
            Joint velocities (rad/s).

        Returns
        -------
        numpy.ndarray
            Shape (n,); zeros for an arm without friction.

        Examples
        --------
        >>> from fti_analysis.robot import DHLink, JointFriction, SerialArm
        >>> arm = SerialArm([DHLink(a=0.5, m=1.0)], friction=[JointFriction(2.0, 0.5, 3.0)])
        >>> arm.friction([1.0]), arm.friction([-1.0]), arm.friction([0.0])
        (array([2.5]), array([-3.5]), array([0.]))
        """
        v = self._q("qd", qd)
        out = self._friction_unchecked(v)
        if not np.all(np.isfinite(out)):
            raise ValueError(
                f"SerialArm.friction overflows: the result is not finite for finite input "
                f"(qd = {list(v)!r} rad/s: viscous q' exceeds the float range)"
            )
        return out

    def _friction_unchecked(self, qd: Sequence[float]) -> np.ndarray:
        """:meth:`friction` of finite velocities, not checked for overflow."""
        v = np.array(qd)
        coulomb = np.where(v > 0.0, self._coulomb, np.where(v < 0.0, -self._coulomb_neg, 0.0))
        with np.errstate(over="ignore"):
            return coulomb + self._viscous * v

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        """Joint torques ``D q'' + C q' + g`` (armature included, no friction), by Newton-Euler.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (n,)
            Joint angles (rad), velocities (rad/s) and accelerations (rad/s^2).

        Returns
        -------
        numpy.ndarray
            Shape (n,), N m.  Add :meth:`friction` for the torque a real drive supplies.
        """
        self._require_dynamics()
        qv, qdv, qddv = self._q("q", q), self._q("qd", qd), self._q("qdd", qdd)
        out = self._f["rne"](qv, qdv, qddv, 1.0)
        if not _finite(out):
            raise self._overflow("inverse_dynamics", qv, qdv, qdd=qddv)
        return np.array(out)

    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, wrench: ArrayLike | None = None
    ) -> np.ndarray:
        """Joint accelerations from ``D q'' + h + tau_f = tau - J^T w`` (Eq. (1)).

        Parameters
        ----------
        q, qd : array_like, shape (n,)
            Joint angles (rad) and velocities (rad/s).
        tau : array_like, shape (n,)
            Actuator torques (N m).
        wrench : array_like, shape (6,), optional
            Force (N) and moment (N m) that the robot exerts on the environment at the
            TCP, in the base frame; the environment pushes back with ``-wrench``.

        Returns
        -------
        numpy.ndarray
            q'', shape (n,), rad/s^2.

        Raises
        ------
        ValueError
            D(q) is singular (e.g. point-mass links and no motor inertia, as in
            roboticstoolbox's UR5); the message gives typical ``armature=`` values and
            their sources.

        Examples
        --------
        >>> from fti_analysis.robot import DHLink, SerialArm
        >>> arm = SerialArm([DHLink(a=0.5, m=1.0, r=(-0.25, 0.0, 0.0))] * 2,
        ...                 gravity=(0.0, -9.81, 0.0))
        >>> q = [0.3, -0.2]
        >>> qdd = arm.forward_dynamics(q, [0.0, 0.0], arm.gravity(q))
        >>> bool(np.allclose(qdd, 0.0, atol=1e-12))
        True
        """
        self._require_dynamics()
        qv, qdv = self._q("q", q), self._q("qd", qd)
        tv = self._q("tau", tau)
        rhs = np.array(tv)
        D, h = self._f["terms"](qv, qdv)
        given = {"tau": tv}
        with np.errstate(over="ignore", invalid="ignore"):  # checked below, with the cause
            rhs -= h
            if wrench is not None:
                w = np.array(_vec("wrench", wrench, 6))
                given["wrench"] = w.tolist()
                rhs -= np.reshape(self._f["kin"](qv, qdv)[2], (6, self.n)).T @ w
            if self._has_friction:
                rhs -= self._friction_unchecked(qdv)
        if not (_finite(D) and _finite(rhs.tolist())):
            raise self._overflow("forward_dynamics", qv, qdv, **given)
        Dm = np.reshape(D, (self.n, self.n))
        try:
            require_nonsingular(Dm, self.name, qv)  # else a ValueError with typical armatures
        except ValueError as exc:
            large = _large_fields(self.links, self.tool)
            if not large:
                raise
            raise ValueError(
                f"SerialArm.forward_dynamics: D(q) at q = {list(qv)!r} is singular to float "
                f"precision, its entries too different in size: too large: {'; '.join(large)}"
            ) from exc
        out = np.linalg.solve(Dm, rhs)
        if not np.all(np.isfinite(out)):
            raise self._overflow("forward_dynamics", qv, qdv, **given)
        return out

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravitational potential energy ``-gravity . sum m_i c_i`` (J), zero at the origin.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Returns
        -------
        float
        """
        self._require_dynamics()
        qv = self._q("q", q)
        out = float(self._f["potential"](qv)[0])
        if not math.isfinite(out):
            raise self._overflow("potential_energy", qv)
        return out

    def energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """Kinetic plus potential energy (J), ``q'^T D q' / 2 + V(q)``.

        The kinetic energy includes the armature; ``d/dt energy = q' . (tau - tau_f -
        J^T w)`` along any motion of Eq. (1).

        Parameters
        ----------
        q, qd : array_like, shape (n,)
            Joint angles (rad) and velocities (rad/s).

        Returns
        -------
        float
        """
        v = np.array(self._q("qd", qd))
        with np.errstate(over="ignore", invalid="ignore"):  # checked below, with the cause
            out = 0.5 * float(v @ self.inertia(q) @ v) + self.potential_energy(q)
        if not math.isfinite(out):
            raise self._overflow("energy", self._q("q", q), tuple(v.tolist()))
        return out

    # --- limits and inverse kinematics ----------------------------------------------
    def check_limits(self, q: ArrayLike) -> None:
        """Raise ValueError naming the first joint whose angle is outside :attr:`qlim`.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint angles (rad).

        Raises
        ------
        ValueError
            A joint is out of its limits (or bad input).

        Examples
        --------
        >>> from fti_analysis.robot import DHLink, SerialArm
        >>> arm = SerialArm([DHLink(a=0.5, qlim=(-1.0, 1.0), name="elbow")])
        >>> arm.check_limits([1.5])  # doctest: +ELLIPSIS
        Traceback (most recent call last):
            ...
        ValueError: joint 1 (elbow) angle 1.5000 rad (85.9 deg) is outside its limits ...
        """
        names = [link.name or "unnamed" for link in self.links]
        check_joint_limits(self._q("q", q), self.qlim, names)

    def reach(self) -> float:
        """An upper bound on the distance from joint 1's origin to the TCP (m).

        Returns
        -------
        float
            The sum of the lengths of the constant translations along the chain.
        """
        c = self._chain
        lengths = [math.hypot(*link.p) for link in c.links[1:]]
        return float(sum(lengths) + math.hypot(*c.flange[1]) + math.hypot(*c.tcp[1]))

    def ikine(
        self, T: ArrayLike, q0: ArrayLike, *, tol: float = 1e-10, check_limits: bool = True
    ) -> np.ndarray:
        """Joint angles that put the TCP frame at pose ``T``, iterating from the seed ``q0``.

        Levenberg-Marquardt (``scipy.optimize.least_squares``, analytic Jacobian) on
        the position error and the rotation error ``R(q) - R_T`` (9 entries, weighted
        by 1 m); the seed picks the branch.  Angles out of the limits are wrapped by
        2 pi when that brings them in.

        Parameters
        ----------
        T : array_like, shape (4, 4)
            Target pose of the TCP frame (homogeneous transform, base frame).
        q0 : array_like, shape (n,)
            Seed joint angles (rad).
        tol : float, optional
            Largest accepted residual (position in m, rotation entries), default 1e-10.
        check_limits : bool, optional
            Raise when the solution is outside the joint limits (default True).

        Returns
        -------
        numpy.ndarray
            Joint angles, shape (n,).

        Raises
        ------
        ValueError
            ``T`` is not a rigid transform; the target is out of reach; the iteration
            stalls at a singular configuration or does not converge; the solution
            leaves the joint limits.

        Examples
        --------
        >>> from fti_analysis.robot import DHLink, SerialArm
        >>> import math
        >>> arm = SerialArm([DHLink(a=0.5), DHLink(a=0.4), DHLink(a=0.1)])
        >>> T = arm.fkine([0.3, 0.6, -0.2])
        >>> arm.ikine(T, [0.0, 0.4, 0.0]).round(6)
        array([ 0.3,  0.6, -0.2])
        >>> T[0, 3] = 2.0
        >>> arm.ikine(T, [0.0, 0.4, 0.0])  # doctest: +ELLIPSIS
        Traceback (most recent call last):
            ...
        ValueError: the TCP target is out of reach: ...
        """
        target = _rigid("T", T)
        rot_t = target[:3, :3]
        seed = np.array(self._q("q0", q0))
        tol = nonnegative_float("tol", tol)
        if not isinstance(check_limits, bool | np.bool_):
            raise TypeError(f"check_limits must be True or False, got {check_limits!r}")
        n = self.n
        kin = self._f["kin"]
        zero = (0.0,) * n
        origin = np.array(self._f["origins"](tuple(seed.tolist()))[:3])  # joint 1 (fixed)
        distance = float(np.linalg.norm(target[:3, 3] - origin))
        reach = self.reach()
        if distance > reach * (1 + 1e-12) + tol:
            raise ValueError(
                f"the TCP target is out of reach: {distance:.4g} m from joint 1, "
                f"the arm reaches at most {reach:.4g} m"
            )
        from scipy.optimize import least_squares

        def residual(qv: np.ndarray) -> np.ndarray:
            p, rot, _, _ = kin(tuple(qv.tolist()), zero)
            return np.concatenate([np.array(p) - target[:3, 3], np.array(rot) - rot_t.ravel()])

        def jac(qv: np.ndarray) -> np.ndarray:
            _, rot, j, _ = kin(tuple(qv.tolist()), zero)
            j = np.reshape(j, (6, n))
            rot = np.reshape(rot, (3, 3))
            out = np.empty((12, n))
            out[:3] = j[:3]
            for k in range(n):  # dR/dq_k = [omega_k]x R
                out[3:, k] = np.cross(j[3:, k][:, None], rot, axis=0).ravel()
            return out

        method = "lm" if n <= 12 else "trf"
        sol = least_squares(residual, seed, jac=jac, method=method, xtol=1e-15, ftol=1e-15)
        q = sol.x
        err = float(np.max(np.abs(residual(q))))
        if not err <= tol:
            sv = np.linalg.svd(jac(q), compute_uv=False)
            where = f"from q0 = {seed.round(4).tolist()}: residual {err:.3g} > tol = {tol:g}"
            if sv[-1] <= 1e-6 * sv[0]:
                raise ValueError(
                    f"inverse kinematics stalled at a singular configuration "
                    f"q = {q.round(4).tolist()} {where}"
                )
            raise ValueError(
                f"inverse kinematics did not reach the pose {where} (a pose this arm cannot "
                "take, or a seed too far away)"
            )
        for i in range(n):
            lo, hi = self.qlim[i]
            for shift in (0.0, -2 * math.pi, 2 * math.pi):
                if lo <= q[i] + shift <= hi:
                    q[i] += shift
                    break
        if check_limits:
            self.check_limits(q)
        return q
