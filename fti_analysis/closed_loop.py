"""Exact discrete-time stability of the whole PUMA-model force loop (Secs. VI-VII).

The loop analysed here is the one the simulator runs (Fig. 1): the true plant (PUMA
560 links 1-3 with the 10 kg tool, viscous friction), the flat wall of stiffness
k_e, and the sampled controller -- the impedance law (41) with K = 0 in the force
direction, the adaptive law (17) every λ, and the time-delay inner loop (42) every
controller period T (λ = n T).  Its state at a controller sample is

    x = (q, q', τ_prev, q'_prev, Ω, e_prev)        (14 states)

where τ_prev and q'_prev are the torque and the velocity the time-delay controller
remembers from the previous sample (its acceleration estimate q''(t - T) is the
backward difference (q' - q'_prev)/T), Ω is the adaptive term of (16)/(17) and
e_prev = (f_d - f_e)(t - λ) the force error that (17) will use next.

**Operating point.**  The wrist centre presses the flat wall at rest with f_e = f_d
(Sec. IV: exact force tracking on a flat wall), y and z at their references; then
Ω = 0 and τ_prev is the torque that holds the arm, g(q) + J^T F_e.  The torque
memory of (42) is an integrator, so this is the only rest point.

**Coulomb friction.**  At rest c·sgn(q') is not differentiable.  The linearization
keeps the viscous friction (8 q', Sec. VII-A) and leaves the Coulomb term out: while
a joint slips, c·sgn(q') is a constant torque that the time-delay estimate absorbs
one sample later and that does not enter the Jacobian; while it sticks, it is a
bounded torque (|τ_c| <= 5 N m) that can only hold the joint.  The validation
therefore measures rates on the plant without the Coulomb term and checks verdicts
with it as well (see :func:`validate`).

**Linearization.**  One controller period is a smooth map x_{k+1} = Φ_j(x_k), j the
phase k mod n (the adaptive update happens at phase 0 only); between samples the
plant is integrated by classical Runge-Kutta with ``n_sub`` substeps.  The map is the
general one of :mod:`fti_analysis.analysis` (:class:`~fti_analysis.analysis.LoopMap`:
the controller object and the simulator's plant), on the catalogue's operating
points; :func:`fti_analysis.analysis.robot_loop` is the same analysis for any arm.  The Jacobians
of Φ_0 and Φ_j (j > 0) are computed by central differences with a step of 1e-2
of each state's scale (1e-6 rad for q); their truncation and rounding error, measured
as the spread of the monodromy over steps from 1e-3 to 3e-2, is 5e-7 of its norm,
and the one-λ response of the linear model matches the nonlinear map to second order
in the perturbation (``tests/test_closed_loop.py``).  The monodromy matrix
over one λ, A = A_1^{n-1} A_0, is the discrete-time model with ``dt = λ`` -- the
same time base as the one-dimensional models of :mod:`fti_analysis.stability`.  It
is affine in η (Eq. (17) enters through one row), so η sweeps cost one eigenvalue
problem each.

Public API: :func:`operating_point`, :func:`linearize`, :func:`closed_loop_eta_bound`,
:func:`tdc_eigenvalues`, :func:`closed_loop_sweep`, :func:`validate`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from .paper.arm import Arm

from ._validation import (
    as_count,
    as_finite,
    as_nonnegative,
    as_positive,
    finite_float,
    nonnegative_float,
    positive_float,
    samples_per_period,
)
from .analysis import (
    LoopMap,
    TdcEigenvalues,
    eta_bound_scan,
    loop_jacobian,
    loop_state_names,
    loop_state_scales,
)
from .analysis._loop import FD_STEP

__all__ = [
    "STATE_NAMES",
    "ClosedLoopPoint",
    "operating_point",
    "replace_point",
    "LoopLinearization",
    "linearize",
    "loop_step",
    "loop_map",
    "closed_loop_eta_bound",
    "loop_verdict",
    "worst_verdict",
    "tdc_eigenvalues",
    "TdcEigenvalues",
    "closed_loop_sweep",
    "LoopSweep",
    "validate",
    "LoopValidation",
    "ScaledInertiaModel",
]

#: Names of the 14 states of the sampled loop, in order (the general loop's for n = 3).
STATE_NAMES: tuple[str, ...] = loop_state_names(3)

#: Scale of each state for finite differences and perturbations: rad, rad/s, N m,
#: rad/s, m/s, N (:data:`fti_analysis.analysis._loop.STATE_SCALES`).  The joint scale
#: 1e-4 rad moves the wrist centre by ~60 µm, well inside the 0.25-0.6 mm penetration
#: of the operating points (contact is kept).
_SCALE = loop_state_scales(3)
#: Relative step of the central differences (times ``_SCALE``).
_FD_STEP = FD_STEP

_PARAMETERS = ("eta", "b", "ke", "T", "dhat_scale", "fd")
#: Longest Runge-Kutta substep of the default ``n_sub`` (s).
_SUBSTEP = 2.5e-4


def _default_n_sub(T: float) -> int:
    """Substeps per controller period T so that a substep is <= 0.25 ms (at least 2)."""
    return max(2, math.ceil(T / _SUBSTEP - 1e-9))


def _check_point(op: object) -> None:
    """A TypeError naming ``op`` unless it is a :class:`ClosedLoopPoint`."""
    if not isinstance(op, ClosedLoopPoint):
        raise TypeError(f"op must be a ClosedLoopPoint (from operating_point), got {op!r}")


def _check_lin(
    lin: object, name: str = "lin", needs: tuple[str, ...] = ("point", "poles", "force_poles")
) -> None:
    """A TypeError naming ``name`` unless ``lin`` has the methods ``needs`` of a
    :class:`LoopLinearization` (a stand-in with them, e.g. a counting wrapper, is used)."""
    if not all(hasattr(lin, attr) for attr in needs):
        raise TypeError(
            f"{name} must be a LoopLinearization (from linearize), got "
            f"{type(lin).__name__}: {lin!r}"
        )


def _check_state(x: ArrayLike) -> np.ndarray:
    """``x`` as the 14 finite states of the loop, or an error naming ``x`` and its shape."""
    x_ = as_finite("x", x)
    if x_.shape != (14,):
        raise ValueError(f"x must hold the 14 loop states (STATE_NAMES), got shape {x_.shape}")
    return x_


def _check_bool(name: str, value: object) -> bool:
    """``value`` as a bool, or a TypeError naming ``name`` (a string or a number is not)."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__}: {value!r}")
    return bool(value)


def _check_n_sub(n_sub: object) -> int:
    """``n_sub`` as an int in [1, MAX_N_SUB], or ValueError/TypeError naming it."""
    from .analysis._loop import MAX_N_SUB

    n = as_count("n_sub", n_sub, 1)
    if n > MAX_N_SUB:
        raise ValueError(f"n_sub must be at most {MAX_N_SUB} substeps per period, got {n_sub!r}")
    return n


class ScaledInertiaModel:
    """A controller model whose inertia is ``scale`` times another arm's: D^ = s D(q).

    Everything else (h, J, J' q', forward kinematics) is the wrapped arm's.  It has
    ``unchecked_functions()`` (the contract of
    :meth:`fti_analysis.robot.SerialArm.unchecked_functions`), so it can be handed to
    :class:`fti_analysis.controller.ForceTrackingController` as its model, and the
    public ``terms``/``fkine`` of the three-link arm.

    Parameters
    ----------
    arm : fti_analysis.paper.arm.Arm
        The model to scale (normally ``nominal_arm()``).
    scale : float
        The factor s > 0.

    Examples
    --------
    >>> from fti_analysis.paper.arm import nominal_arm
    >>> import numpy as np
    >>> arm = nominal_arm()
    >>> m2 = ScaledInertiaModel(arm, 2.0)
    >>> q = [0.0, 0.7, -3.0]
    >>> bool(np.allclose(m2.terms(q, [0, 0, 0])[0], 2 * arm.inertia(q)))
    True
    """

    def __init__(self, arm, scale: float) -> None:
        self.arm = arm
        self.scale = positive_float("scale", scale)

    def terms(self, q: ArrayLike, qd: ArrayLike):
        """``(s D, h, J, J' q')`` of the wrapped arm.

        Parameters
        ----------
        q, qd : array_like, shape (3,)
            Joint angles (rad) and rates (rad/s).
        """
        D, h, J, jdq = self.arm.terms(q, qd)
        return self.scale * D, h, J, jdq

    def fkine(self, q: ArrayLike) -> np.ndarray:
        """Wrist-centre position of the wrapped arm.

        Parameters
        ----------
        q : array_like, shape (3,)
            Joint angles (rad).
        """
        return self.arm.fkine(q)

    @property
    def qlim(self) -> np.ndarray:
        """The wrapped arm's joint limits."""
        return self.arm.qlim

    def unchecked_functions(self):
        """``(terms, kin)`` of the wrapped arm with D scaled (plain floats)."""
        terms_arm, kin = self.arm.unchecked_functions()
        s = self.scale

        def terms(q, qd):
            D, h = terms_arm(q, qd)
            return tuple(s * v for v in D), h

        return terms, kin


@dataclass(frozen=True)
class ClosedLoopPoint:
    """A contact operating point of the sampled loop, with everything that defines it.

    Attributes
    ----------
    name : str
        Label (the scenario it comes from).
    q : numpy.ndarray, shape (3,)
        Joint angles at equilibrium: the wrist centre at ``(x_wall + fd/ke, y, z)``.
    tau : numpy.ndarray, shape (3,)
        Holding torque g(q) + J^T (fd, 0, 0) of the true plant (N m).
    x_wall, y, z : float
        Wall position along x and the y/z references (m).
    fd, ke : float
        Desired force (N) and wall stiffness (N/m).
    m, b, k : tuple of 3 floats
        Diagonals of M, B and of K at contact (K[0] = 0, Eq. (41)).
    eta : float
        Update rate of (17).
    T, lam : float
        Controller period and adaptation period λ = n T (s).
    dhat_scale : float
        D^ = dhat_scale · D_model(q) in (42) (1: the paper's nominal D^).
    plant, model
        The true arm (its Coulomb term is ignored by the linearization) and the
        controller's model.
    n_sub : int
        Runge-Kutta substeps per controller period in the linearization.
    """

    name: str
    q: np.ndarray
    tau: np.ndarray
    x_wall: float
    y: float
    z: float
    fd: float
    ke: float
    m: tuple[float, float, float]
    b: tuple[float, float, float]
    k: tuple[float, float, float]
    eta: float
    T: float
    lam: float
    dhat_scale: float
    plant: object = field(repr=False)
    model: object = field(repr=False)
    n_sub: int = 4

    @property
    def n_lam(self) -> int:
        """Controller samples per adaptation period, λ / T."""
        return int(round(self.lam / self.T))

    @property
    def x0(self) -> np.ndarray:
        """The fixed point of the sampled loop (14 states, :data:`STATE_NAMES`)."""
        return np.concatenate([self.q, np.zeros(3), self.tau, np.zeros(3), [0.0, 0.0]])

    def controller_model(self):
        """The model the controller uses, with D^ scaled by ``dhat_scale``."""
        if self.dhat_scale == 1.0:
            return self.model
        return ScaledInertiaModel(self.model, self.dhat_scale)


def operating_point(
    scenario: str = "fig8",
    *,
    ke: float | None = None,
    eta: float | None = None,
    b: float | None = None,
    fd: float | None = None,
    T: float | None = None,
    lam: float | None = None,
    dhat_scale: float = 1.0,
    plant: Arm | None = None,
    model: Arm | None = None,
    n_sub: int | None = None,
) -> ClosedLoopPoint:
    """The contact rest point of a scenario of Sec. VII on its flat wall.

    Pose and wall come from :mod:`fti_analysis.paper.scenarios`: the arm starts at
    ``puma560.Q_READY`` and the flat wall is ``scenarios.GAP`` beyond it along x; the
    equilibrium puts the wrist centre ``fd/ke`` into the wall at the start's y and z
    (no travel), found by inverse kinematics of the plant.

    Parameters
    ----------
    scenario : str
        A key of :data:`fti_analysis.paper.scenarios.SCENARIOS` (gains, η, T, λ, f_d).
    ke : float, optional
        Wall stiffness (N/m); default the first value of the scenario's schedule
        ((49)/(51): 40 000; (50)/(52): k0 = 40 000).
    eta, b, fd, T, lam : float, optional
        Override the scenario's η, force-axis damping b, f_d, controller period T
        and adaptation period λ (λ must be an integer multiple of T).
    dhat_scale : float
        D^ = dhat_scale · D_model(q) in (42).
    plant, model : Arm, optional
        True plant (default ``true_arm()``) and controller model (``nominal_arm()``).
    n_sub : int, optional
        Runge-Kutta substeps per period; default such that a substep is <= 0.25 ms
        (at least 2).

    Returns
    -------
    ClosedLoopPoint

    Raises
    ------
    ValueError
        Unknown scenario, bad parameter, λ not a multiple of T, or a pose out of reach.

    Examples
    --------
    >>> op = operating_point("fig8")
    >>> op.b[0], op.ke, op.eta, op.T, op.lam, op.n_lam
    (440.0, 40000.0, 0.3, 0.001, 0.005, 5)
    """
    from .paper import scenarios as scn
    from .paper.arm import nominal_arm, true_arm
    from .paper.environment import KE_BURR, KE_CRACK, KE_FIG2, KE_FIG3
    from .paper.puma560 import Q_READY

    sc = scn.scenario(scenario)
    schedule = {"49": KE_FIG2, "50": KE_FIG3, "51": KE_CRACK, "52": KE_BURR}[sc.stiffness]
    plant = true_arm() if plant is None else plant
    model = nominal_arm() if model is None else model
    ke_ = positive_float("ke", schedule(0.0) if ke is None else ke)
    eta_ = nonnegative_float("eta", sc.eta if eta is None else eta)
    fd_ = positive_float("fd", sc.fd if fd is None else fd)
    T_ = positive_float("T", sc.T if T is None else T)
    lam_ = positive_float("lam", sc.lam if lam is None else lam)
    samples_per_period(T_, lam_)
    gb = [float(v) for v in sc.gains.b]
    if b is not None:
        gb[0] = positive_float("b", b)
    m_ = tuple(float(v) for v in sc.gains.m)
    kc = tuple(float(v) for v in sc.gains.k_contact)
    if kc[0] != 0.0:
        raise ValueError(f"the scenario's contact K must be 0 along x (Eq. (41)), got {kc!r}")
    s = positive_float("dhat_scale", dhat_scale)
    n_sub = _default_n_sub(T_) if n_sub is None else _check_n_sub(n_sub)
    X0 = np.asarray(plant.fkine(np.asarray(Q_READY, float)), float)
    x_wall = float(X0[0]) + scn.GAP
    target = np.array([x_wall + fd_ / ke_, X0[1], X0[2]])
    q = np.asarray(plant.ikine(target, Q_READY), float)
    J = np.asarray(plant.jacobian(q), float)
    tau = np.asarray(plant.gravity(q), float) + J.T @ np.array([fd_, 0.0, 0.0])
    return ClosedLoopPoint(
        name=scenario,
        q=q,
        tau=tau,
        x_wall=x_wall,
        y=float(X0[1]),
        z=float(X0[2]),
        fd=fd_,
        ke=ke_,
        m=m_,
        b=tuple(gb),
        k=kc,
        eta=eta_,
        T=T_,
        lam=lam_,
        dhat_scale=s,
        plant=plant,
        model=model,
        n_sub=n_sub,
    )


def replace_point(op: ClosedLoopPoint, **changes) -> ClosedLoopPoint:
    """``op`` with some parameters changed; the equilibrium is recomputed where it moves.

    Parameters
    ----------
    op : ClosedLoopPoint
        The base operating point.
    **changes
        ``eta``, ``b`` (force-axis damping), ``ke``, ``fd``, ``T`` and ``lam`` (λ must
        stay an integer multiple of T; a new T also resets ``n_sub`` to the default of
        :func:`operating_point` unless ``n_sub`` is given), ``n_sub``, ``dhat_scale``,
        ``x_wall``, ``y``, ``z`` (the pose follows ke, fd, x_wall, y and z) or any
        other field of :class:`ClosedLoopPoint`.

    Returns
    -------
    ClosedLoopPoint

    Raises
    ------
    ValueError
        For a bad value (the message names it): ke, fd, dhat_scale, T or lam not
        positive, eta negative, λ not an integer multiple of T, n_sub not an integer
        >= 1, x_wall, y or z not finite.
    TypeError
        For a value that is not a single number (a string, a bool, an array), an op
        that is not a ClosedLoopPoint, or an unknown field.

    Examples
    --------
    >>> op = replace_point(operating_point("fig8"), ke=80_000.0, T=0.005)
    >>> op.ke, op.n_lam, op.n_sub
    (80000.0, 1, 20)
    """
    _check_point(op)
    if "b" in changes:
        b = positive_float("b", changes.pop("b"))
        changes["b"] = (b, *op.b[1:])
    if "T" in changes or "lam" in changes:
        T = positive_float("T", changes.get("T", op.T))
        lam = positive_float("lam", changes.get("lam", op.lam))
        samples_per_period(T, lam)
        changes["T"], changes["lam"] = T, lam
    if "n_sub" in changes:
        changes["n_sub"] = _check_n_sub(changes["n_sub"])
    elif "T" in changes:
        changes["n_sub"] = _default_n_sub(changes["T"])
    for name, check in (
        ("ke", positive_float),
        ("fd", positive_float),
        ("dhat_scale", positive_float),
        ("eta", nonnegative_float),
        ("x_wall", finite_float),
        ("y", finite_float),
        ("z", finite_float),
    ):
        if name in changes:
            changes[name] = check(name, changes[name])
    out = replace(op, **changes)
    if changes.keys() & {"ke", "fd", "x_wall", "y", "z"}:
        target = np.array([out.x_wall + out.fd / out.ke, out.y, out.z])
        q = np.asarray(op.plant.ikine(target, op.q), float)
        J = np.asarray(op.plant.jacobian(q), float)
        tau = np.asarray(op.plant.gravity(q), float) + J.T @ np.array([out.fd, 0.0, 0.0])
        out = replace(out, q=q, tau=tau)
    return out


def loop_step(
    op: ClosedLoopPoint, x: ArrayLike, adapt: bool, eta: float | None = None, dfd: float = 0.0
) -> np.ndarray:
    """One controller period of the sampled loop: the state after T from ``x``.

    At the sample the controller measures q, q' and f_e = k_e (x - x_wall); at phase 0
    (``adapt=True``) it updates Ω by (17) from e_prev and stores f_d - f_e; it
    computes V by (41) (K = 0 along x) and the torque by (42), with q''(t - T) the
    backward difference (q' - q'_prev)/T; the plant, Eq. (1) with viscous friction
    only and the contact force, is integrated over T with that torque held (RK4,
    ``op.n_sub`` substeps).  It is the general loop map of
    :class:`fti_analysis.analysis.LoopMap`: the controller object
    (:class:`fti_analysis.controller.ForceTrackingController`, position task) and the
    simulator's :class:`fti_analysis.sim.Plant` on the point's spring wall.

    Parameters
    ----------
    op : ClosedLoopPoint
        Operating point (parameters, plant, model).
    x : array_like, shape (14,)
        State at the sample, ordered as :data:`STATE_NAMES`.
    adapt : bool
        Whether this sample is an adaptation instant (phase 0 of λ).
    eta : float, optional
        Update rate; default ``op.eta``.
    dfd : float
        Perturbation of the desired force f_d over this period (N).

    Returns
    -------
    numpy.ndarray, shape (14,)
        The state at the next sample.

    Raises
    ------
    ValueError
        If x is not 14 finite numbers (the message gives its shape), eta is negative
        or dfd is not finite.
    TypeError
        If op is not a ClosedLoopPoint, adapt not a bool, or eta or dfd not a single
        real number.

    Examples
    --------
    >>> op = operating_point("fig8")
    >>> x1 = loop_step(op, op.x0, adapt=True)
    >>> bool(np.allclose(x1, op.x0, atol=1e-9))   # the operating point is a fixed point
    True
    """
    _check_point(op)
    x_ = _check_state(x)
    adapt = _check_bool("adapt", adapt)
    eta = None if eta is None else nonnegative_float("eta", eta)
    return _loop_map_of(op)(x_, adapt, eta, finite_float("dfd", dfd))


class _SpringWall:
    """The wall of an operating point as a linear spring: it is never left (nor pulls)."""

    def __init__(self, ke: float, x_wall: float) -> None:
        self.ke, self.x_wall = float(ke), float(x_wall)

    def fast(self):
        ke, x_wall = self.ke, self.x_wall

        def force(t, p, v):
            return (ke * (p[0] - x_wall), 0.0, 0.0)

        force.velocity = False
        return force


#: The general loop map of each operating point (keyed by id, the point kept with it).
_MAPS: dict[int, tuple] = {}


def _controller_of(op: ClosedLoopPoint, eta: float):
    """The point's controller: the general one on the position task, force along x, the
    contact K of the point, x_e' at the wall, an ideal sensor (threshold 0)."""
    from .controller import ForceTrackingController, ImpedanceGains, TravelReference

    return ForceTrackingController(
        op.controller_model(),
        ImpedanceGains(b=op.b, k=(0.0, *op.k[1:]), k_contact=op.k, m=op.m),
        TravelReference(xe_est=op.x_wall, y=op.y, z0=op.z),
        direction=(1.0, 0.0, 0.0),
        fd=op.fd,
        T=op.T,
        lam=op.lam,
        eta=eta,
        contact_threshold=0.0,
    )


def _loop_map_of(op: ClosedLoopPoint) -> LoopMap:
    """:class:`fti_analysis.analysis.LoopMap` of the point: the general controller
    (position task, force along x) on the point's plant and spring wall."""
    entry = _MAPS.get(id(op))
    if entry is not None and entry[0] is op:
        return entry[1]
    ctrl = _controller_of(op, op.eta)
    lmap = LoopMap(op.plant, ctrl, _SpringWall(op.ke, op.x_wall), t_ref=0.0, n_sub=op.n_sub)
    if len(_MAPS) >= 64:
        _MAPS.clear()
    _MAPS[id(op)] = (op, lmap)
    return lmap


def _jacobian(op: ClosedLoopPoint, adapt: bool, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference Jacobians of one period w.r.t. the state and to f_d."""
    x0 = op.x0
    A = loop_jacobian(_loop_map_of(op), x0, _SCALE, adapt, eta)
    h = _FD_STEP
    Bfd = (loop_step(op, x0, adapt, eta, h) - loop_step(op, x0, adapt, eta, -h)) / (2 * h)
    return A, Bfd


@dataclass(frozen=True)
class LoopLinearization:
    """The linearized sampled loop at an operating point, from :func:`linearize`.

    Attributes
    ----------
    point : ClosedLoopPoint
        The operating point.
    sys : control.StateSpace
        Monodromy model over one adaptation period, ``dt = λ``: states
        :data:`STATE_NAMES` at the adaptation samples, input ``fd`` (a change of f_d
        held over the period, N), outputs ``force_error`` (f_d - f_e, N) and the tool
        position ``x``, ``y``, ``z`` (m) at the sample.
    A0, A1 : numpy.ndarray, shape (14, 14)
        Jacobians of one controller period at η = 0: A0 at the adaptation sample
        (phase 0), A1 at the others.
    dA0 : numpy.ndarray, shape (14, 14)
        dA0/dη (the Jacobian is affine in η: (17) enters through Ω only).
    """

    point: ClosedLoopPoint
    sys: object
    A0: np.ndarray
    A1: np.ndarray
    dA0: np.ndarray

    def monodromy(self, eta: float | None = None) -> np.ndarray:
        """The one-λ state matrix A1^(n-1) A0(η) for any η (default the point's).

        Parameters
        ----------
        eta : float, optional
            Update rate η of (17), >= 0; default the operating point's.
        """
        eta = self.point.eta if eta is None else nonnegative_float("eta", eta)
        P = np.linalg.matrix_power(self.A1, self.point.n_lam - 1)
        return P @ (self.A0 + eta * self.dA0)

    def poles(self, eta: float | None = None) -> np.ndarray:
        """Eigenvalues of :meth:`monodromy`, sorted by decreasing modulus.

        Parameters
        ----------
        eta : float, optional
            Update rate η of (17), >= 0; default the operating point's.
        """
        z = np.linalg.eigvals(self.monodromy(eta))
        return z[np.argsort(-np.abs(z), kind="stable")]

    def spectral_radius(self, eta: float | None = None) -> float:
        """Largest pole modulus per λ (< 1: the loop is asymptotically stable).

        Parameters
        ----------
        eta : float, optional
            Update rate η of (17), >= 0; default the operating point's.
        """
        return float(np.max(np.abs(self.poles(eta))))

    def default_perturbation(self) -> np.ndarray:
        """The state perturbation of :func:`validate` per metre: the wrist centre
        pushed along x into the wall, at rest, controller memory at equilibrium."""
        J = np.asarray(self.point.plant.jacobian(self.point.q), float)
        return np.concatenate([np.linalg.solve(J, np.array([1.0, 0.0, 0.0])), np.zeros(11)])

    def force_poles(
        self,
        eta: float | None = None,
        dx0: ArrayLike | None = None,
        after: int = 0,
        tol: float = 1e-2,
    ) -> np.ndarray:
        """The poles visible in the force-error response to a perturbation.

        The linear response is f_d - f_e = sum_i c v_i (w_i dx0) z_i^k (v, w the right
        and left eigenvectors, c the force-error output row).  A pole is visible when
        its term at sample ``after`` is at least ``tol`` times the largest; poles
        of the y/z position loops, for example, hardly show in the force error.

        Parameters
        ----------
        eta : float, optional
            Update rate (default the point's).
        dx0 : array_like, shape (14,), optional
            Initial perturbation, finite; default :meth:`default_perturbation`.
        after : int
            Adaptation samples after the start at which the terms are compared, >= 0.
        tol : float
            Visibility threshold relative to the largest term, in (0, 1].

        Returns
        -------
        numpy.ndarray
            Visible poles, sorted by decreasing modulus.

        Raises
        ------
        ValueError
            If dx0 is not 14 finite numbers (the message gives its shape), after is
            not an integer >= 0, tol is not in (0, 1] or eta is negative.
        TypeError
            If a parameter is not a real number.
        """
        M = self.monodromy(eta)
        if dx0 is None:
            dx0 = self.default_perturbation()
        else:
            dx0 = as_finite("dx0", dx0)
            if dx0.shape != (14,):
                raise ValueError(
                    f"dx0 must hold the 14 loop states (STATE_NAMES), got shape {dx0.shape}"
                )
        after = as_count("after", after, minimum=0)
        tol = positive_float("tol", tol)
        if tol > 1.0:
            raise ValueError(f"tol must be at most 1 (relative to the largest term), got {tol!r}")
        z, V = np.linalg.eig(M)
        W = np.linalg.inv(V)
        c = np.asarray(self.sys.C)[0]
        term = np.abs(c @ V) * np.abs(W @ dx0) * np.abs(z) ** after
        out = z[term >= tol * term.max()]
        return out[np.argsort(-np.abs(out), kind="stable")]


def linearize(op: ClosedLoopPoint) -> LoopLinearization:
    """Linearize the sampled loop at its operating point: a discrete ``StateSpace``.

    Parameters
    ----------
    op : ClosedLoopPoint
        From :func:`operating_point`.

    Returns
    -------
    LoopLinearization
        The monodromy model over λ (python-control ``StateSpace`` with ``dt = λ`` and
        named states) and the per-period Jacobians.

    Raises
    ------
    ValueError
        If the operating point is not a fixed point of the loop map (to 1e-9).

    Examples
    --------
    >>> lin = linearize(operating_point("fig8"))
    >>> lin.sys.dt, lin.sys.nstates, lin.sys.state_labels[12]
    (0.005, 14, 'omega')
    >>> lin.spectral_radius() < 1   # Fig. 8, eta = 0.3: stable
    True
    """
    import control

    _check_point(op)
    x0 = op.x0
    for adapt in (True, False):
        r = (loop_step(op, x0, adapt) - x0) / _SCALE
        if np.max(np.abs(r)) > 1e-5:
            raise ValueError(f"the operating point is not a fixed point (residual {r})")
    A0, b0 = _jacobian(op, True, 0.0)
    A0e, b0e = _jacobian(op, True, 1.0)
    A1, b1 = _jacobian(op, False, 0.0)
    dA0 = A0e - A0
    n = op.n_lam
    P = np.linalg.matrix_power(A1, n - 1)
    A = P @ (A0 + op.eta * dA0)
    # f_d held over the period: response = sum over the n steps
    B = np.zeros(14)
    for j in range(n):
        bj = (b0 + op.eta * (b0e - b0)) if j == 0 else b1
        B = A1 @ B + bj if j else bj
    Jx = np.asarray(op.plant.jacobian(op.q), float)
    C = np.zeros((4, 14))
    C[0, :3] = -op.ke * Jx[0]
    C[1:, :3] = Jx
    D = np.zeros((4, 1))
    D[0, 0] = 1.0
    sys = control.ss(
        A,
        B[:, None],
        C,
        D,
        op.lam,
        states=list(STATE_NAMES),
        inputs=["fd"],
        outputs=["force_error", "x", "y", "z"],
        name="closed_loop_" + op.name.replace(".", "_"),
    )
    return LoopLinearization(point=op, sys=sys, A0=A0, A1=A1, dA0=dA0)


def closed_loop_eta_bound(
    lin: LoopLinearization, eta_max: float = 2.0, num: int = 400, rtol: float = 1e-6
) -> float:
    """The exact η bound of the robot loop: spectral radius < 1 for all 0 < η < η*.

    The scan locates the first η with spectral radius >= 1: a geometric ladder
    η_0·2^k from η_0 = 1e-6·min(1, eta_max) up to eta_max/num (so that a small η*
    is found whatever eta_max is), then ``num`` uniform values over (0, eta_max]; no
    gap of the scan is wider than eta_max/num.  Bisection refines the first crossing
    to a relative ``rtol``.  0.0 when the loop is unstable already at η_0 (at η = 0
    the Ω integrator of (17) sits on z = 1); ``inf`` when no crossing occurs below
    ``eta_max``.

    Parameters
    ----------
    lin : LoopLinearization
        From :func:`linearize` (the monodromy is affine in η: no re-linearization).
    eta_max : float
        Upper end of the scan, finite and > 0.
    num : int
        Uniform scan points, >= 2 (a stable island narrower than eta_max/num may be
        missed).
    rtol : float
        Relative resolution of the bisection, finite, in (0, 1).  The bisection stops
        at ``max(rtol * η*, 4 ulp(η*))``: an rtol below about 1e-15 is accepted but
        gives a few ulps, the resolution of floating point.

    Returns
    -------
    float
        η*.

    Raises
    ------
    ValueError
        If eta_max is not finite and positive, rtol is not finite and in (0, 1), or
        num is not an integer >= 2.

    Examples
    --------
    >>> lin = linearize(operating_point("fig8"))
    >>> 0.7 < closed_loop_eta_bound(lin) < 0.8   # Fig. 8 used 0.3; Taylor (32): 0.6875
    True
    """
    _check_lin(lin, needs=("spectral_radius",))
    return eta_bound_scan(lin.spectral_radius, eta_max, num, rtol)


def loop_verdict(
    lin: LoopLinearization, eta: float | None = None, zeta_min: float | None = None
) -> str:
    """Classify the robot loop as "stable", "oscillatory" or "unstable".

    The rule of :func:`fti_analysis.stability.stability_verdict`, on the robot loop:
    "unstable" when the spectral radius is >= 1 (with η = 0 the frozen Ω's pole at
    z = 1 is left out); "oscillatory" when a pole visible in the force error
    (:meth:`LoopLinearization.force_poles`), mapped to s = ln(z)/λ, has damping ratio
    below ``zeta_min``; "stable" otherwise.

    Parameters
    ----------
    lin : LoopLinearization
    eta : float, optional
        Update rate (default the point's).
    zeta_min : float, optional
        Damping threshold in (0, 1), default
        :data:`fti_analysis.stability.ZETA_OSCILLATORY`.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If eta is negative or zeta_min is not in (0, 1).

    Examples
    --------
    >>> lin = linearize(operating_point("fig3_eta0.2"))
    >>> loop_verdict(lin, 0.2), loop_verdict(lin, 0.75)   # Fig. 3 at 1 kHz
    ('stable', 'oscillatory')
    """
    from .stability import ZETA_OSCILLATORY, min_damping_ratio

    _check_lin(lin)
    zmin = ZETA_OSCILLATORY if zeta_min is None else positive_float("zeta_min", zeta_min)
    if zmin >= 1.0:
        raise ValueError(f"zeta_min must be below 1, got {zeta_min!r}")
    eta = lin.point.eta if eta is None else nonnegative_float("eta", eta)
    z = lin.poles(eta)
    if eta == 0.0:
        z = np.delete(z, np.argmin(np.abs(z - 1.0)))
    if np.max(np.abs(z)) >= 1.0:
        return "unstable"
    return "oscillatory" if min_damping_ratio(lin.force_poles(eta)) < zmin else "stable"


def worst_verdict(lins: Sequence[LoopLinearization], eta: float | None = None) -> str:
    """The worst :func:`loop_verdict` over several linearizations of one design.

    A stiffness schedule, e.g. (51)'s 40 000 - 80 000 N/m, is judged by its worst
    stiffness: "unstable" before "oscillatory" before "stable".

    Parameters
    ----------
    lins : sequence of LoopLinearization
        The design at each stiffness (or any other parameter) of interest, >= 1.
    eta : float, optional
        Update rate (default each point's).

    Returns
    -------
    str

    Examples
    --------
    >>> lins = [linearize(operating_point("fig8", ke=k)) for k in (40_000.0, 80_000.0)]
    >>> worst_verdict(lins, 0.3)
    'stable'
    """
    lins = list(lins)
    if not lins:
        raise ValueError("lins must hold at least one linearization, got none")
    for i, lin in enumerate(lins):
        _check_lin(lin, f"lins[{i}]")
    order = ("stable", "oscillatory", "unstable")
    return max((loop_verdict(lin, eta) for lin in lins), key=order.index)


def tdc_eigenvalues(
    q: ArrayLike, scale: float = 1.0, plant: Arm | None = None, model: Arm | None = None
) -> TdcEigenvalues:
    """Eigenvalues of I - D^{-1}(q) D^ (Eq. (48)) for D^ = scale · D_model(q).

    Parameters
    ----------
    q : array_like, shape (3,)
        Joint angles (rad).
    scale : float
        s in D^ = s D_model(q) (1: the paper's nominal D^, Sec. VII-A).
    plant, model : Arm, optional
        True arm (D, default ``true_arm()``, 10 kg tool) and model (``nominal_arm()``).

    Returns
    -------
    TdcEigenvalues

    Examples
    --------
    >>> from fti_analysis.paper.puma560 import Q_READY
    >>> ev = tdc_eigenvalues(Q_READY)
    >>> ev.stable, bool(np.all((ev.eigenvalues > 0) & (ev.eigenvalues < 1)))
    (True, True)
    """
    from .analysis import tdc_eigenvalues as general
    from .paper.arm import nominal_arm, true_arm

    plant = true_arm() if plant is None else plant
    model = nominal_arm() if model is None else model
    return general(plant, model, q, scale)


@dataclass(frozen=True)
class LoopSweep:
    """Spectral radius of the robot loop along one parameter, from :func:`closed_loop_sweep`.

    Attributes
    ----------
    parameter : str
        ``"eta"``, ``"b"``, ``"ke"``, ``"T"``, ``"dhat_scale"`` or ``"fd"``.
    values : numpy.ndarray
        The parameter values.
    rho : numpy.ndarray
        Spectral radius per adaptation period λ.
    rho_per_sample : numpy.ndarray
        The same per controller period T, ``rho ** (T / λ)``.
    eta_star : numpy.ndarray or None
        η* at each value (not for ``parameter="eta"``), if requested.
    """

    parameter: str
    values: np.ndarray
    rho: np.ndarray
    rho_per_sample: np.ndarray
    eta_star: np.ndarray | None = None


def closed_loop_sweep(
    op: ClosedLoopPoint, parameter: str, values: ArrayLike, eta_bound: bool = False
) -> LoopSweep:
    """Spectral radius of the linearized robot loop as one parameter varies.

    Parameters
    ----------
    op : ClosedLoopPoint
        The base operating point.
    parameter : {"eta", "b", "ke", "T", "dhat_scale", "fd"}
        What to vary: update rate, force-axis damping, wall stiffness, controller
        period (λ fixed; each T must divide λ), scale of D^, desired force.
    values : array_like
        1-D values.
    eta_bound : bool
        Also compute η* at each value (not for ``"eta"``).

    Returns
    -------
    LoopSweep

    Raises
    ------
    ValueError
        Unknown parameter, bad values (the message names ``values``).
    TypeError
        If op is not a ClosedLoopPoint, values are not real numbers or eta_bound is
        not a bool.

    Examples
    --------
    >>> sw = closed_loop_sweep(operating_point("fig8"), "eta", [0.1, 0.3, 1.0])
    >>> (sw.rho < 1).tolist()
    [True, True, False]
    """
    _check_point(op)
    if not isinstance(parameter, str) or parameter not in _PARAMETERS:
        raise ValueError(f"parameter must be one of {_PARAMETERS}, got {parameter!r}")
    eta_bound = _check_bool("eta_bound", eta_bound)
    vals = np.atleast_1d(as_finite("values", values))
    if vals.ndim != 1 or vals.size == 0:
        raise ValueError(f"values must be a non-empty 1-D array, got shape {vals.shape}")
    rho = np.empty(vals.size)
    per = np.empty(vals.size)
    stars = None
    if parameter == "eta":
        as_nonnegative("values", vals)
        lin = linearize(op)
        for i, v in enumerate(vals):
            rho[i] = lin.spectral_radius(v)
        per[:] = rho ** (1.0 / op.n_lam)
    else:
        as_positive("values", vals)
        stars = np.empty(vals.size) if eta_bound else None
        for i, v in enumerate(vals):
            p = replace_point(op, **{parameter: float(v)})
            lin = linearize(p)
            rho[i] = lin.spectral_radius()
            per[i] = rho[i] ** (1.0 / p.n_lam)
            if eta_bound:
                stars[i] = closed_loop_eta_bound(lin)
    return LoopSweep(parameter=parameter, values=vals, rho=rho, rho_per_sample=per, eta_star=stars)


def loop_map(op: ClosedLoopPoint, x: ArrayLike, eta: float | None = None) -> np.ndarray:
    """The nonlinear sampled loop over one adaptation period λ (n = λ/T periods).

    Starts at an adaptation sample (phase 0): ``loop_step`` with ``adapt=True``,
    then n - 1 periods without adaptation.  Its Jacobian at ``op.x0`` is the state
    matrix of :func:`linearize`.

    Parameters
    ----------
    op : ClosedLoopPoint
    x : array_like, shape (14,)
        State at the adaptation sample.
    eta : float, optional
        Update rate; default ``op.eta``.

    Returns
    -------
    numpy.ndarray, shape (14,)

    Examples
    --------
    >>> op = operating_point("fig8")
    >>> bool(np.allclose(loop_map(op, op.x0), op.x0, atol=1e-9))
    True
    """
    _check_point(op)
    x = _check_state(x)
    eta = None if eta is None else nonnegative_float("eta", eta)
    for j in range(op.n_lam):
        x = loop_step(op, x, j == 0, eta)
    return x


@lru_cache(maxsize=8)
def _no_coulomb(plant):
    """The arm without its Coulomb term (cached: the linearization asks for it per step)."""
    from .paper.arm import Arm

    if plant.coulomb == 0.0:
        return plant
    return Arm(
        links=plant.links,
        d4=plant.d4,
        tool_mass=plant.tool_mass,
        tool_offset=plant.tool_offset,
        coulomb=0.0,
        viscous=plant.viscous,
        motor_inertia=plant.motor_inertia,
        g0=plant.g0,
        name=plant.name + " without Coulomb friction",
    )


@dataclass(frozen=True)
class LoopValidation:
    """The linear prediction against the nonlinear simulator, from :func:`validate`.

    Attributes
    ----------
    eta : float
        Update rate of the run.
    coulomb : bool
        Whether the simulated plant had its Coulomb friction.
    rho : float
        Predicted spectral radius per λ (the verdict: stable iff < 1).
    rho_force : float
        Predicted rate of the force error: the largest |z| among the poles visible
        in its linear response at the start of the fit window
        (:meth:`LoopLinearization.force_poles`); it equals ``rho`` unless a pole of
        the y/z position loops, which the force error hardly sees, is the largest.
    rho_measured : float
        Rate per λ fitted to the simulated force error (see :func:`validate`); NaN
        if the fit window is empty.
    rel_diff : float
        ``rho_measured / rho_force - 1``.
    predicted_stable, simulated_stable : bool
        The verdicts: spectral radius < 1; simulated: without Coulomb friction, the
        fitted rate < 1 with contact kept and the error below ``limit``; with it,
        contact kept over the whole run (stick-slip leaves a bounded residual, an
        unstable loop grows until the tool leaves the wall).
    t, force_error, force_error_linear : numpy.ndarray
        Adaptation-sample times (s), simulated f_d - f_e (N) and the linear model's
        prediction from the same initial state (N).
    window : (int, int)
        Adaptation samples used by the fit.
    final_amplitude : float
        Largest |f_d - f_e| over the last quarter of the run (N).
    contact_kept : bool
        The run neither diverged nor lost contact.
    n_lam : int
        Controller periods per λ (for the per-sample rates).
    """

    eta: float
    coulomb: bool
    rho: float
    rho_force: float
    rho_measured: float
    rel_diff: float
    predicted_stable: bool
    simulated_stable: bool
    t: np.ndarray
    force_error: np.ndarray
    force_error_linear: np.ndarray
    window: tuple[int, int]
    final_amplitude: float
    contact_kept: bool
    n_lam: int = 1

    @property
    def rho_per_sample(self) -> float:
        """Predicted force-error rate per controller period T, ``rho_force ** (T/λ)``."""
        return self.rho_force ** (1.0 / self.n_lam)

    @property
    def rho_measured_per_sample(self) -> float:
        """Measured rate per controller period T."""
        return self.rho_measured ** (1.0 / self.n_lam)


def _prony2(e: np.ndarray) -> float:
    """Largest root modulus of the order-2 linear predictor fitted to ``e``."""
    Y = e[2:]
    Phi = np.column_stack([e[1:-1], e[:-2]])
    a, *_ = np.linalg.lstsq(Phi, Y, rcond=None)
    return float(np.max(np.abs(np.roots([1.0, -a[0], -a[1]]))))


def validate(
    op: ClosedLoopPoint,
    eta: float,
    *,
    dx: float = 1e-6,
    duration: float = 1.0,
    skip: float = 0.2,
    limit: float = 1.0,
    coulomb: bool = False,
    n_sub: int = 1,
    lin: LoopLinearization | None = None,
) -> LoopValidation:
    """Run the nonlinear simulator from a small perturbation of the operating point.

    The general simulator :func:`fti_analysis.sim.simulate` (with
    :class:`fti_analysis.controller.ForceTrackingController`, the flat wall at
    constant k_e, no travel) starts at rest with the wrist centre ``dx`` deeper in
    the wall than the equilibrium and the time-delay controller's torque memory at
    the holding torque -- a perturbation of the fixed point in the q states only.
    (If an unstable run leaves the wall, the free-space law of (41) takes over with
    K = 0 along x; the fit stops at the first sample without contact.)
    The force error f_d - f_e at the adaptation samples (every λ, where the
    λ-periodic loop is time invariant) is fitted, after ``skip`` seconds and until
    it first exceeds ``limit`` N (beyond that contact nonlinearity sets in), by an
    order-2 linear predictor e_j = a1 e_{j-1} + a2 e_{j-2}; the measured rate is
    the largest modulus of its roots (the dominant mode, a complex pair or real).

    Parameters
    ----------
    op : ClosedLoopPoint
        Operating point (its η is replaced by ``eta``).
    eta : float
        Update rate of the run.
    dx : float
        Initial displacement of the wrist centre into the wall (m), > 0 and at most
        half the equilibrium penetration f_d/k_e (a small perturbation).
    duration : float
        Simulated time (s), > 0.
    skip : float
        Transient skipped before the fit (s), >= 0, leaving at least 8 adaptation
        periods before ``duration``.
    limit : float
        Largest |f_d - f_e| (N) inside the fit window, > 0.
    coulomb : bool
        Keep the plant's Coulomb friction (verdict only: the rate is not that of
        the linearization).
    n_sub : int
        Runge-Kutta substeps of the simulator.
    lin : LoopLinearization, optional
        The linearization at ``op`` (computed if not given).

    Returns
    -------
    LoopValidation

    Examples
    --------
    >>> op = operating_point("fig8")
    >>> v = validate(op, 0.3, duration=0.5, skip=0.1)
    >>> v.predicted_stable, v.simulated_stable, abs(v.rel_diff) < 0.05
    (True, True, True)
    """
    from .paper.environment import Environment, StepStiffness, Wall
    from .sim import simulate

    _check_point(op)
    eta = nonnegative_float("eta", eta)
    dx = positive_float("dx", dx)
    depth = op.fd / op.ke  # the equilibrium's penetration
    if dx > 0.5 * depth:
        raise ValueError(
            f"dx must be a small perturbation: at most half the equilibrium penetration "
            f"fd/ke = {depth:.3g} m, got {dx!r}"
        )
    duration = positive_float("duration", duration)
    skip = nonnegative_float("skip", skip)
    limit = positive_float("limit", limit)
    if skip + 8 * op.lam > duration:
        raise ValueError(
            f"skip must leave at least 8 adaptation periods ({8 * op.lam:g} s) to fit before "
            f"the end of the run: skip={skip!r} s, duration={duration!r} s"
        )
    if lin is not None:
        _check_lin(lin, needs=("monodromy", "spectral_radius", "force_poles", "sys"))
    lin = linearize(op) if lin is None else lin
    plant = op.plant if coulomb else _no_coulomb(op.plant)
    ctrl = _controller_of(op, eta)
    env = Environment(Wall(x0=op.x_wall), StepStiffness(values=(op.ke,), switch_times=()))
    J = np.asarray(op.plant.jacobian(op.q), float)
    dq = np.linalg.solve(J, np.array([dx, 0.0, 0.0]))
    res = simulate(plant, ctrl, env, op.q + dq, duration, n_sub=n_sub, tau0=op.tau)
    n = op.n_lam
    e = (res.fd - res.f[:, 0])[::n]
    t = res.t[::n]
    # linear prediction from the same initial state
    M = lin.monodromy(eta)
    C = np.asarray(lin.sys.C)[0]
    dx0 = np.concatenate([dq, np.zeros(11)])
    lin_e = np.empty(len(e))
    xk = dx0
    for j in range(len(e)):
        lin_e[j] = C @ xk
        xk = M @ xk
    j0 = int(round(skip / op.lam))
    big = np.nonzero(np.abs(e) > limit)[0]
    j1 = int(big[0]) if big.size else len(e)
    lost = np.nonzero(~res.contact)[0]
    if lost.size:
        j1 = min(j1, int(lost[0]) // n)
    contact_kept = not res.diverged and lost.size == 0
    rho = lin.spectral_radius(eta)
    rho_f = float(np.max(np.abs(lin.force_poles(eta, dx0, after=j0))))
    meas = _prony2(e[j0:j1]) if j1 - j0 >= 8 else math.nan
    if coulomb:
        # stick-slip leaves a bounded residual oscillation; instability shows as
        # growth until the tool bounces off the wall
        sim_stable = contact_kept
    else:
        sim_stable = contact_kept and bool(meas < 1.0) and j1 == len(e)
    q4 = max(len(e) // 4, 1)
    return LoopValidation(
        eta=eta,
        coulomb=bool(coulomb),
        rho=rho,
        rho_force=rho_f,
        rho_measured=meas,
        rel_diff=meas / rho_f - 1.0,
        predicted_stable=bool(rho < 1.0),
        simulated_stable=bool(sim_stable),
        t=t,
        force_error=e,
        force_error_linear=lin_e,
        window=(j0, j1),
        final_amplitude=float(np.max(np.abs(e[-q4:]))),
        contact_kept=bool(contact_kept),
        n_lam=n,
    )
