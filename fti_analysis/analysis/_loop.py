"""The whole sampled robot loop, linearized at a contact rest point: any arm, from objects.

The loop is the one the simulator runs (:func:`fti_analysis.sim.simulate`): the true
plant (viscous friction; Coulomb left out, see below), the environment, and the
controller object itself (:class:`fti_analysis.controller.ForceTrackingController`,
its impedance (41), adaptive law (17) with either update timing, and inner loop (42)
or (4)).  Its state at a controller sample is

    x = (q, q', tau_prev, q'_prev, Omega, e_prev)        (4 n + 2 states)

-- the joint state, the time-delay memory of (42), and the adaptive law's state.  One
controller period from an adaptation sample (phase 0) or another sample is the map
``x_{k+1} = Phi_j(x_k)``: the controller's own ``step`` (its memory set from x, the
measured force the environment's at the TCP, an ideal sensor) and one period of the
simulator's plant (:class:`fti_analysis.sim.Plant`, the package's one RK4).  The
Jacobians of ``Phi_0`` and ``Phi_j`` are central differences (steps of 1e-2 of each
state's scale); the monodromy over one adaptation period lambda = n_lam T is
``A = A_1^(n_lam - 1) A_0(eta)``, affine in eta.

**Rest point.**  In contact at rest the commanded acceleration is zero, u(q) = 0
(:meth:`~fti_analysis.controller.ForceTrackingController.acceleration` with
Omega = 0): the force along the force direction equals f_d and every other task axis
sits at its reference.  It is found by Newton's method from a guess; the torque memory
then holds the true plant's static torque g(q) + J_v^T F.

**Coulomb friction** is not differentiable at rest; the linearization keeps the
viscous part (as :mod:`fti_analysis.closed_loop` explains for the paper's arm).

**Redundant arms** (more joints than task rows) have a neutral self-motion at rest
(eigenvalue 1 of the monodromy whatever eta): refused, with
:func:`fti_analysis.analysis.pose_force_loop` named as the one-axis alternative.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_count,
    as_finite,
    finite_float,
    nonnegative_float,
    positive_float,
)

__all__ = [
    "RobotLoop",
    "robot_loop",
    "loop_state_names",
    "loop_state_scales",
    "loop_jacobian",
    "eta_bound_scan",
    "LoopMap",
]

#: Scale of each state block for finite differences: rad, rad/s, N m, rad/s, m/s, N.
#: 1e-4 rad moves a TCP 0.6 m out by ~60 um, inside a typical penetration f_d/k_e.
STATE_SCALES = (1e-4, 1e-3, 1e-1, 1e-3, 1e-5, 1.0)
#: Relative step of the central differences (times the state's scale).
FD_STEP = 1e-2
#: Longest Runge-Kutta substep of the default ``n_sub`` (s).
SUBSTEP = 2.5e-4
#: Most Runge-Kutta substeps per controller period (each Jacobian column runs 2 periods).
MAX_N_SUB = 1000


def loop_state_names(n: int) -> tuple[str, ...]:
    """Names of the ``4 n + 2`` loop states, in order.

    Parameters
    ----------
    n : int
        Number of joints.

    Returns
    -------
    tuple of str
        ``q``, ``qd``, ``tau_prev``, ``qd_prev`` per joint, then ``omega``, ``err_prev``.

    Examples
    --------
    >>> loop_state_names(1)
    ('q1', 'qd1', 'tau_prev1', 'qd_prev1', 'omega', 'err_prev')
    """
    blocks = ("q", "qd", "tau_prev", "qd_prev")
    return tuple(f"{b}{j + 1}" for b in blocks for j in range(n)) + ("omega", "err_prev")


def loop_state_scales(n: int) -> np.ndarray:
    """The finite-difference scale of each of the ``4 n + 2`` loop states, in order.

    :data:`STATE_SCALES` spread over the states of :func:`loop_state_names`: rad, rad/s,
    N m, rad/s per joint, then m/s (``omega``) and N (``err_prev``).

    Parameters
    ----------
    n : int
        Number of joints.

    Returns
    -------
    numpy.ndarray
        Shape ``(4 n + 2,)``.

    Examples
    --------
    >>> loop_state_scales(1).tolist()
    [0.0001, 0.001, 0.1, 0.001, 1e-05, 1.0]
    """
    s = STATE_SCALES
    return np.array([s[0]] * n + [s[1]] * n + [s[2]] * n + [s[3]] * n + [s[4], s[5]])


class LoopMap:
    """One controller period of the sampled loop as a function of the loop state.

    Parameters
    ----------
    plant
        The true arm (``unchecked_functions()``, friction, ``n`` or ``qlim``).
    controller : fti_analysis.controller.ForceTrackingController
        Used as it is: its ``step`` with the memory set from the state (it is left
        in the state of the last call).
    environment
        ``force(t, p, v)`` or ``fast()`` (:mod:`fti_analysis.env`).
    t_ref : float
        The time at which the reference is held (s).
    n_sub : int
        Runge-Kutta substeps per period.
    coulomb : bool
        Keep the plant's Coulomb friction (default False: the linearization's plant).
    """

    def __init__(self, plant, controller, environment, t_ref: float, n_sub: int,
                 coulomb: bool = False) -> None:  # fmt: skip
        from ..env import fast_force
        from ..sim import Plant

        self.n = int(controller.n)
        self.controller = controller
        self.force = fast_force(environment)
        self.plant = Plant(plant, self.force, self.n, coulomb=coulomb)
        self.t_ref = float(t_ref)
        self.n_sub = int(n_sub)

    def __call__(
        self, x: ArrayLike, adapt: bool, eta: float | None = None, dfd: float = 0.0
    ) -> np.ndarray:
        """The state one period after ``x`` (``adapt``: an adaptation sample)."""
        n, c = self.n, self.controller
        x = np.asarray(x, dtype=float)
        q, qd = x[:n].tolist(), x[n : 2 * n].tolist()
        c.set_state(x[2 * n : 3 * n], x[3 * n : 4 * n], x[4 * n], x[4 * n + 1], 0 if adapt else 1)
        eta0, fd0 = c.eta, c.fd_value
        try:
            if eta is not None:
                c.eta = float(eta)
            if dfd:
                c.fd_value = fd0 + dfd
            F, _ = self.plant.force(self.t_ref, q, qd)
            tau = c.step(self.t_ref, q, qd, F)
        finally:
            c.eta, c.fd_value = eta0, fd0
        qn, qdn = self.plant.period(self.t_ref, q, qd, tau, c.T, self.n_sub, None)
        _, qd_prev, omega, err_prev, _ = c.state()
        return np.concatenate([qn, qdn, tau, qd_prev, [omega, err_prev]])


def _rest_point(controller, plant_map: LoopMap, q_guess: np.ndarray, tol: float = 1e-10):
    """Newton on u(q) = 0 at rest with Omega = 0; returns q."""
    n, t = plant_map.n, plant_map.t_ref
    zero = [0.0] * n
    c = controller
    saved = c.state()
    c.set_state(saved[0], saved[1], 0.0, saved[3], saved[4])

    def u(q: np.ndarray) -> np.ndarray:
        F, _ = plant_map.plant.force(t, q.tolist(), zero)
        return np.array(c.acceleration(t, q.tolist(), zero, F))

    try:
        q = np.array(q_guess, dtype=float)
        r = u(q)
        for _ in range(60):
            if np.max(np.abs(r)) < tol:
                return q
            h = 1e-7
            Ju = np.empty((n, n))
            for j in range(n):
                e = np.zeros(n)
                e[j] = h
                Ju[:, j] = (u(q + e) - u(q - e)) / (2 * h)
            try:
                step = np.linalg.solve(Ju, -r)
            except np.linalg.LinAlgError:
                step = np.full(n, np.nan)
            if not (np.all(np.isfinite(step)) and np.all(np.isfinite(Ju))):
                raise ValueError(
                    f"no contact rest point found near q_guess={np.asarray(q_guess).tolist()!r}: "
                    "the commanded acceleration is singular or not finite there"
                )
            # damped: never more than 0.05 rad per joint and iteration
            scale = min(1.0, 0.05 / max(float(np.max(np.abs(step))), 1e-300))
            q = q + scale * step
            r = u(q)
        raise ValueError(
            f"no contact rest point found near q_guess={np.asarray(q_guess).tolist()!r}: "
            f"|u| = {np.max(np.abs(r)):.3g} rad/s^2 after 60 Newton steps"
        )
    finally:
        c.set_state(*saved)


@dataclass(frozen=True)
class RobotLoop:
    """The linearized robot loop at a contact rest point, from :func:`robot_loop`.

    Attributes
    ----------
    q, tau : numpy.ndarray, shape (n,)
        The rest pose (rad) and the torque that holds it, g(q) + J_v^T F (N m).
    force : float
        The pressing force at rest (N): f_d.
    x0 : numpy.ndarray, shape (4 n + 2,)
        The fixed point (:func:`loop_state_names`).
    A0, dA0, A1 : numpy.ndarray
        Jacobians of one period from an adaptation sample at eta = 0, its derivative
        in eta, and of one period from another sample.
    n_lam : int
        Controller periods per adaptation period.
    T, lam : float
        Controller and adaptation periods (s).
    eta : float
        The controller's update rate.
    """

    q: np.ndarray
    tau: np.ndarray
    force: float
    x0: np.ndarray
    A0: np.ndarray
    dA0: np.ndarray
    A1: np.ndarray
    n_lam: int
    T: float
    lam: float
    eta: float

    def monodromy(self, eta: float | None = None) -> np.ndarray:
        """The loop over one adaptation period, ``A_1^(n_lam - 1) (A_0 + eta dA_0)``.

        Parameters
        ----------
        eta : float, optional
            Update rate, >= 0; default the controller's (:attr:`eta`).
        """
        eta = self.eta if eta is None else nonnegative_float("eta", eta)
        P = np.linalg.matrix_power(self.A1, self.n_lam - 1)
        return P @ (self.A0 + eta * self.dA0)

    def poles(self, eta: float | None = None) -> np.ndarray:
        """Eigenvalues of the monodromy (per lambda), by decreasing modulus.

        Parameters
        ----------
        eta : float, optional
            Update rate, >= 0; default the controller's (:attr:`eta`).
        """
        z = np.linalg.eigvals(self.monodromy(eta))
        return z[np.argsort(-np.abs(z), kind="stable")]

    def spectral_radius(self, eta: float | None = None) -> float:
        """Largest pole modulus; < 1: the loop is stable at ``eta``.

        Parameters
        ----------
        eta : float, optional
            Update rate, >= 0; default the controller's (:attr:`eta`).
        """
        return float(np.max(np.abs(self.poles(eta))))

    def eta_bound(self, eta_max: float = 2.0, num: int = 400, rtol: float = 1e-6) -> float:
        """The robot loop's eta*: stable for all 0 < eta < eta* (:func:`eta_bound_scan`).

        Parameters
        ----------
        eta_max : float, optional
            Upper end of the scan, finite and > 0.
        num : int, optional
            Uniform scan points, >= 2.
        rtol : float, optional
            Relative resolution of eta*, in (0, 1).
        """
        return eta_bound_scan(self.spectral_radius, eta_max, num, rtol)


def robot_loop(
    plant,
    controller,
    environment,
    q_guess: ArrayLike,
    *,
    t_ref: float | None = None,
    n_sub: int | None = None,
) -> RobotLoop:
    """Linearize the robot's sampled force loop at its contact rest point near ``q_guess``.

    Parameters
    ----------
    plant
        The true arm, e.g. a :class:`~fti_analysis.robot.SerialArm` or
        :func:`fti_analysis.paper.arm.true_arm`.
    controller : fti_analysis.controller.ForceTrackingController
        With a constant f_d; as many joints as task rows (6 for the pose task, 3 for
        the position task).  Its state is restored afterwards.
    environment
        In contact at the rest point, e.g. :class:`fti_analysis.env.Wall`.
    q_guess : array_like, shape (n,)
        Start of the search for the rest point (rad), e.g. the pose pressing the
        environment by about f_d / k_e.
    t_ref : float, optional
        Time at which the reference is held (s); default 1e6 s (a finished approach).
    n_sub : int, optional
        Runge-Kutta substeps per controller period, at most :data:`MAX_N_SUB` (1000);
        default so that a substep is at most 0.25 ms (at least 2).

    Returns
    -------
    RobotLoop

    Raises
    ------
    ValueError
        For a redundant arm, a force profile instead of a constant f_d, no rest point
        in contact near ``q_guess``, a plant whose D(q) is singular there (point-mass
        links and no motor inertia; the message gives typical ``armature=`` values), or
        bad ``t_ref``/``n_sub``.
    TypeError
        For a controller without ``acceleration``/``state``.

    Examples
    --------
    >>> from fti_analysis.paper.arm import nominal_arm, true_arm
    >>> from fti_analysis.controller import ForceTrackingController, ImpedanceGains
    >>> from fti_analysis.controller import TravelReference
    >>> from fti_analysis.paper.environment import Environment, StepStiffness, Wall
    >>> from fti_analysis.paper.puma560 import Q_READY
    >>> x, y, z = true_arm().fkine(Q_READY)
    >>> gains = ImpedanceGains(b=(440, 40, 440), k=(300, 100, 300), k_contact=(0, 100, 100))
    >>> ref = TravelReference(xe_est=x + 0.05, y=y, z0=z)
    >>> ctrl = ForceTrackingController(nominal_arm(), gains, ref, (1, 0, 0), 20.0, 0.001,
    ...                                0.005, eta=0.3, contact_threshold=0.0)
    >>> wall = Environment(Wall(x0=x + 0.05), StepStiffness(values=(4e4,), switch_times=()))
    >>> q_guess = true_arm().ikine([x + 0.05, y, z], Q_READY)   # touching the wall
    >>> loop = robot_loop(true_arm(), ctrl, wall, q_guess)
    >>> loop.x0.shape, loop.spectral_radius() < 1.0, round(loop.force, 6)
    ((14,), True, 20.0)
    """
    for attr in ("acceleration", "state", "set_state", "step"):
        if not callable(getattr(controller, attr, None)):
            raise TypeError(f"controller must have {attr}() (a ForceTrackingController)")
    if getattr(controller, "fd_profile", None) is not None:
        raise ValueError("the linearization needs a constant fd, got a force profile")
    n, rows = int(controller.n), int(controller.rows)
    if n != rows:
        raise ValueError(
            f"a redundant arm ({n} joints, {rows} task rows) has a neutral self-motion at "
            "rest; use analysis.pose_force_loop for its force axis"
        )
    t_ref = 1e6 if t_ref is None else finite_float("t_ref", t_ref)
    T = float(controller.T)
    n_sub = max(2, math.ceil(T / SUBSTEP - 1e-9)) if n_sub is None else as_count("n_sub", n_sub, 1)
    if n_sub > MAX_N_SUB:
        raise ValueError(f"n_sub must be at most {MAX_N_SUB} substeps per period, got {n_sub!r}")
    q_guess = as_finite("q_guess", q_guess)
    if q_guess.shape != (n,):
        raise ValueError(f"q_guess must have {n} entries, got shape {q_guess.shape}")
    saved = controller.state()
    try:
        lmap = LoopMap(plant, controller, environment, t_ref, n_sub)
        q = _rest_point(controller, lmap, q_guess)
        zero = [0.0] * n
        F, _ = lmap.plant.force(t_ref, q.tolist(), zero)
        d = controller.direction
        f = d[0] * F[0] + d[1] * F[1] + d[2] * F[2]
        if not f > controller.contact_threshold:
            raise ValueError(f"the rest point near q_guess is not in contact (force {f:.4g} N)")
        D, h = lmap.plant.terms(q.tolist(), zero)
        # the plant's period solves with D(q): singular (point masses, no armature), the
        # same ValueError as forward_dynamics', with typical armature values
        from ..robot._inertial import require_nonsingular

        plant_name = str(getattr(plant, "name", "") or "plant")
        require_nonsingular(np.reshape(np.array(D, dtype=float), (n, n)), plant_name, q.tolist())
        _, _, J, _ = lmap.plant.kin(q.tolist(), zero)
        tau = np.array(h) + np.array(J[: 3 * n]).reshape(3, n).T @ np.array(F)
        x0 = np.concatenate([q, np.zeros(n), tau, np.zeros(n), [0.0, 0.0]])
        scale = loop_state_scales(n)
        for adapt in (True, False):
            r = (lmap(x0, adapt) - x0) / scale
            if np.max(np.abs(r)) > 1e-5:
                raise ValueError(f"the rest point is not a fixed point (residual {np.max(r):.3g})")
        A0 = loop_jacobian(lmap, x0, scale, True, 0.0)
        A0e = loop_jacobian(lmap, x0, scale, True, 1.0)
        A1 = loop_jacobian(lmap, x0, scale, False, None)
    finally:
        controller.set_state(*saved)
    return RobotLoop(
        q=q,
        tau=tau,
        force=float(f),
        x0=x0,
        A0=A0,
        dA0=A0e - A0,
        A1=A1,
        n_lam=int(controller.n_lam),
        T=T,
        lam=float(controller.lam),
        eta=float(controller.eta),
    )


def loop_jacobian(
    lmap: LoopMap, x0: np.ndarray, scale: np.ndarray, adapt: bool, eta: float | None
) -> np.ndarray:
    """Central-difference Jacobian of one period of the loop at the state ``x0``.

    Column i is ``(lmap(x0 + h e_i) - lmap(x0 - h e_i)) / (2 h)`` with
    ``h = FD_STEP * scale[i]``.

    Parameters
    ----------
    lmap : LoopMap
        One controller period, ``lmap(x, adapt, eta)``.
    x0 : numpy.ndarray
        The state to linearize at, shape ``(m,)``.
    scale : numpy.ndarray
        Scale of each state, shape ``(m,)`` (:func:`loop_state_scales`).
    adapt : bool
        Whether the period is an adaptation sample.
    eta : float or None
        The update rate of that period; None keeps the controller's.

    Returns
    -------
    numpy.ndarray
        Shape ``(m, m)``.
    """
    m = x0.size
    A = np.empty((m, m))
    for i in range(m):
        h = FD_STEP * scale[i]
        e = np.zeros(m)
        e[i] = h
        A[:, i] = (lmap(x0 + e, adapt, eta) - lmap(x0 - e, adapt, eta)) / (2 * h)
    return A


def eta_bound_scan(
    spectral_radius: Callable[[float], float],
    eta_max: float = 2.0,
    num: int = 400,
    rtol: float = 1e-6,
) -> float:
    """The first eta at which ``spectral_radius(eta) >= 1``: eta* of a loop affine in eta.

    A geometric ladder ``eta_0 2^k`` from ``eta_0 = 1e-6 min(1, eta_max)`` up to
    ``eta_max / num`` (a small eta* is found whatever eta_max is), then ``num`` uniform
    values over ``(0, eta_max]`` (no gap wider than ``eta_max / num``); bisection
    refines the first crossing to ``max(rtol eta*, 4 ulp(eta*))``.  0.0 when unstable
    at eta_0, ``inf`` without a crossing below eta_max.

    Parameters
    ----------
    spectral_radius : callable
        ``eta -> float``.
    eta_max : float
        Upper end of the scan, finite and > 0.
    num : int
        Uniform scan points, >= 2.
    rtol : float
        Relative resolution, in (0, 1).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For eta_max, num or rtol out of range.

    Examples
    --------
    >>> round(eta_bound_scan(lambda eta: abs(1.0 - eta), 3.0), 6)   # |1 - eta| < 1 on (0, 2)
    2.0
    """
    eta_max = positive_float("eta_max", eta_max)
    num = as_count("num", num, 2)
    rtol = positive_float("rtol", rtol)
    if rtol >= 1.0:
        raise ValueError(f"rtol must be below 1 (a relative resolution), got {rtol!r}")
    grid = np.linspace(0.0, eta_max, num + 1)[1:]
    eta0 = 1e-6 * min(1.0, eta_max)
    ladder = eta0 * 2.0 ** np.arange(max(1, math.ceil(math.log2(grid[0] / eta0))))
    grid = np.concatenate([ladder[ladder < grid[0]], grid])
    lo = 0.0
    for eta in grid:
        if spectral_radius(float(eta)) >= 1.0:
            hi = float(eta)
            break
        lo = float(eta)
    else:
        return math.inf
    if lo == 0.0:
        return 0.0
    while hi - lo > max(rtol * hi, 4.0 * float(np.spacing(hi))):
        mid = 0.5 * (lo + hi)
        if spectral_radius(mid) < 1.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
