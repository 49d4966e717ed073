"""The controllers of Sections III-VI: impedance law (41), adaptive law (17), inner loops (42)/(4).

The laws are written as functions of task-space quantities so they can be checked
on their own; :class:`ForceTrackingController` strings them together into the
sampled-data controller of Fig. 1 that the simulator calls once per control period.

Axis convention (Sec. VII): x (index 0) is the force-controlled direction, y and z
are position controlled, the tool travels along z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ._fastarm import raw_functions, solve3
from ._validation import as_finite, as_nonnegative, as_positive, samples_per_period

__all__ = [
    "impedance_acceleration",
    "adaptive_update",
    "tdc_torque",
    "computed_torque",
    "TravelReference",
    "ConstantForce",
    "BurrForceStep",
    "ImpedanceGains",
    "ForceTrackingController",
]


def impedance_acceleration(
    X: ArrayLike,
    Xd: ArrayLike,
    Xr: ArrayLike,
    Xrd: ArrayLike,
    Xrdd: ArrayLike,
    fd: float,
    fe: float,
    omega: float,
    m: ArrayLike,
    b: ArrayLike,
    k: ArrayLike,
    contact: bool,
) -> np.ndarray:
    """Task-space acceleration command V of Eq. (41).

    Position-controlled axes (y, z) and the force axis x in free space follow
    ``V = Xr'' + M^{-1}(F_d + B(Xr' - X') + K(Xr - X))`` (Eqs. (13)/(41), first line);
    the force axis in contact follows
    ``V_x = d^2 x_e'/dt^2 + (fd - fe + b (d e'/dt + Omega))/m`` (Eqs. (16)/(41), second
    line) with ``e' = x_e' - x`` the error to the estimated wall (the paper's prime
    marks the estimate, not a derivative).  In the force axis ``Xr[0]`` is that
    estimated environment position ``x_e' = x_e + dxe``.

    Parameters
    ----------
    X, Xd : array_like, shape (3,)
        Measured tool position (m) and velocity (m/s).
    Xr, Xrd, Xrdd : array_like, shape (3,)
        Reference position, velocity, acceleration; ``Xr[0] = x_e'``.
    fd, fe : float
        Desired and measured contact force along x (N).
    omega : float
        Adaptive term Omega of Eq. (16) (m/s); used in contact only.
    m, b, k : array_like, shape (3,)
        Diagonals of M (positive), B and K (non-negative); the caller passes K with
        k[0] = 0 in contact.
    contact : bool
        Contact-space law for the x axis when True.

    Returns
    -------
    numpy.ndarray, shape (3,)
        V, the commanded task-space acceleration (m/s^2).

    Raises
    ------
    ValueError
        If a vector does not have 3 entries or holds NaN/infinity, ``fd``, ``fe`` or
        ``omega`` is not finite, an entry of ``m`` is not positive, or one of ``b``,
        ``k`` is negative (the message names the parameter).
    TypeError
        If an argument is not real.

    Examples
    --------
    >>> v = impedance_acceleration([0.5, 0, 0], [0, 0, 0], [0.53, 0, 0], [0, 0, 0],
    ...                            [0, 0, 0], 20.0, 20.0, 0.0, [1, 1, 1], [440, 40, 440],
    ...                            [0, 100, 100], True)
    >>> v.tolist()   # contact equilibrium fe = fd at rest: no acceleration
    [0.0, 0.0, 0.0]
    """
    X = _vec3("X", X, as_finite)
    Xd = _vec3("Xd", Xd, as_finite)
    Xr = _vec3("Xr", Xr, as_finite)
    Xrd = _vec3("Xrd", Xrd, as_finite)
    Xrdd = _vec3("Xrdd", Xrdd, as_finite)
    m = _vec3("m", m, as_positive)
    b = _vec3("b", b, as_nonnegative)
    k = _vec3("k", k, as_nonnegative)
    fd = float(as_finite("fd", fd))
    fe = float(as_finite("fe", fe))
    omega = float(as_finite("omega", omega))
    edot = Xrd - Xd
    v = Xrdd + (b * edot + k * (Xr - X)) / m
    if contact:
        v[0] = Xrdd[0] + (fd - fe + b[0] * (edot[0] + omega)) / m[0]
    else:
        v[0] += fd / m[0]
    return v


def _vec3(name: str, value: ArrayLike, check) -> np.ndarray:
    """``check(name, value)`` (an ``as_*`` helper of ``_validation``) and a shape (3,) test."""
    arr = check(name, value)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have 3 entries (x, y, z), got {value!r}")
    return arr


def adaptive_update(omega: float, fd_prev: float, fe_prev: float, eta: float, b: float) -> float:
    """One step of the adaptive law (17): ``Omega += eta (fd - fe)(t - lam) / b``.

    ``Omega(t) = Omega(t - lam) + eta (fd(t - lam) - fe(t - lam)) / b``: the error is
    the sample taken one adaptation period earlier, as Eq. (17) is written.  In
    :class:`ForceTrackingController` (Omega updated in contact only) this means that
    the first update after a (re)contact uses the error sampled before contact, when
    ``fe = 0``, so Omega grows by ``eta fd / b`` at that instant (see its Notes).

    Parameters
    ----------
    omega : float
        Omega(t - lam) (m/s).
    fd_prev, fe_prev : float
        Desired and measured contact force one adaptation period earlier (N).
    eta : float
        Update rate, non-negative.
    b : float
        Damping of the force axis, positive.

    Returns
    -------
    float
        Omega(t) (m/s).

    Raises
    ------
    ValueError
        For a non-finite ``omega``, ``fd_prev`` or ``fe_prev``, a negative ``eta`` or
        a ``b`` that is not positive (the message names the parameter).

    Examples
    --------
    >>> adaptive_update(0.0, 20.0, 11.2, 0.3, 440.0)
    0.006
    """
    omega = float(as_finite("omega", omega))
    fd_prev = float(as_finite("fd_prev", fd_prev))
    fe_prev = float(as_finite("fe_prev", fe_prev))
    eta = float(as_nonnegative("eta", eta))
    b = float(as_positive("b", b))
    return omega + eta * (fd_prev - fe_prev) / b


def tdc_torque(
    Dhat: np.ndarray,
    J: np.ndarray,
    jdqd: np.ndarray,
    V: np.ndarray,
    tau_prev: np.ndarray,
    qdd_prev: np.ndarray,
) -> np.ndarray:
    """Time-delay control, Eq. (42): ``D^ J^{-1}(V - J' q') + tau(t-lam) - D^ q''(t-lam)``.

    Parameters
    ----------
    Dhat : numpy.ndarray, shape (3, 3)
        Nominal inertia matrix D^(q) (Sec. VII-A).
    J, jdqd : numpy.ndarray
        Jacobian (3, 3) and J' q' (3,).
    V : numpy.ndarray, shape (3,)
        Task-space acceleration command of Eq. (41).
    tau_prev, qdd_prev : numpy.ndarray, shape (3,)
        Torque applied over the previous period and the joint acceleration estimated
        for it (the simulator's controller uses a backward difference of velocities).

    Returns
    -------
    numpy.ndarray, shape (3,)
        Joint torque (N m).

    Examples
    --------
    >>> I = np.eye(3)
    >>> tdc_torque(I, I, np.zeros(3), np.ones(3), np.full(3, 2.0), np.ones(3)).tolist()
    [2.0, 2.0, 2.0]
    """
    u = np.linalg.solve(J, V - jdqd)
    return Dhat @ (u - qdd_prev) + tau_prev


def computed_torque(
    Dhat: np.ndarray,
    hhat: np.ndarray,
    J: np.ndarray,
    jdqd: np.ndarray,
    V: np.ndarray,
    Fe: np.ndarray,
) -> np.ndarray:
    """Computed torque on the nominal model, Eq. (4): ``D^ J^{-1}(V - J' q') + h^ + J^T F_e``.

    This is Fig. 2's "uncompensated" inner loop: model errors (tool, friction) are not
    rejected.

    Parameters
    ----------
    Dhat, hhat : numpy.ndarray
        Nominal inertia matrix D^(q), shape (3, 3), and Coriolis/centrifugal/gravity
        vector h^(q, q'), shape (3,) (Sec. VII-A).
    J, jdqd : numpy.ndarray
        Jacobian (3, 3) and J' q' (3,).
    V : numpy.ndarray, shape (3,)
        Task-space acceleration command of Eq. (41).
    Fe : numpy.ndarray, shape (3,)
        Measured contact force (N) in the base frame.

    Returns
    -------
    numpy.ndarray, shape (3,)
        Joint torque (N m).

    Examples
    --------
    >>> I = np.eye(3)
    >>> computed_torque(I, np.ones(3), I, np.zeros(3), np.zeros(3), np.array([20.0, 0, 0]))
    array([21.,  1.,  1.])
    """
    u = np.linalg.solve(J, V - jdqd)
    return Dhat @ u + hhat + J.T @ Fe


@dataclass(frozen=True)
class TravelReference:
    """Reference trajectory: x_e' along x, fixed y, travel along z after ``t_start``.

    z ramps at constant speed ``v`` after a parabolic blend of ``t_blend`` seconds
    (so that the reference acceleration stays bounded).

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
            object.__setattr__(self, name, float(as_finite(name, getattr(self, name))))
        object.__setattr__(self, "t_blend", float(as_positive("t_blend", self.t_blend)))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        Xr, Xrd, Xrdd = self.floats(t)
        return np.array(Xr), np.array(Xrd), np.array(Xrdd)

    def floats(self, t: float) -> tuple[tuple, tuple, tuple]:
        """Like calling the reference, as tuples of floats (for the controller's hot loop)."""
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
        """Reference travel coordinate z(t) (m)."""
        return float(self(t)[0][2])


@dataclass
class ConstantForce:
    """Constant desired force f_d (N) (Sec. VII-D: 20 N)."""

    fd: float = 20.0

    def __post_init__(self) -> None:
        as_nonnegative("fd", self.fd)

    def reset(self) -> None:
        """Nothing to reset (kept for the common interface)."""

    def __call__(self, t: float, x: float, contact: bool) -> float:
        return self.fd


@dataclass
class BurrForceStep:
    """Desired force that steps from ``f0`` to ``f1`` when a burr is detected (Fig. 13).

    Detection: while in contact after ``t_arm``, the controller records the largest
    measured tool position x (the flat surface pushed to f0); a burr pushes the tool
    back, and once x has retreated by more than ``drop`` from that record the burr is
    declared detected and f_d becomes ``f1`` for the rest of the run.

    Examples
    --------
    >>> fd = BurrForceStep(f0=20.0, f1=40.0, drop=0.002, t_arm=1.0)
    >>> fd(1.5, 0.5005, True), fd(2.0, 0.4990, True), fd(2.1, 0.4980, True)
    (20.0, 20.0, 40.0)
    """

    f0: float = 20.0
    f1: float = 40.0
    drop: float = 0.002
    t_arm: float = 1.0
    _xmax: float = field(default=-math.inf, repr=False)
    t_detected: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        as_nonnegative("f0", self.f0)
        as_nonnegative("f1", self.f1)
        as_positive("drop", self.drop)
        as_nonnegative("t_arm", self.t_arm)

    def reset(self) -> None:
        """Forget the recorded contact position and the detection."""
        self._xmax = -math.inf
        self.t_detected = None

    def __call__(self, t: float, x: float, contact: bool) -> float:
        if self.t_detected is not None:
            return self.f1
        if contact and t >= self.t_arm:
            if x > self._xmax:
                self._xmax = x
            elif x < self._xmax - self.drop:
                self.t_detected = t
                return self.f1
        return self.f0


@dataclass(frozen=True)
class ImpedanceGains:
    """Diagonals of M, B and K (free space) and K at contact, Sec. VII.

    Examples
    --------
    >>> g = ImpedanceGains(b=(440, 40, 440), k=(300, 100, 300), k_contact=(0, 100, 100))
    >>> g.m
    (1.0, 1.0, 1.0)
    """

    b: tuple[float, float, float]
    k: tuple[float, float, float]
    k_contact: tuple[float, float, float]
    m: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        for name in ("b", "k", "k_contact", "m"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (3,):
                raise ValueError(
                    f"{name} must have 3 entries (x, y, z), got {getattr(self, name)!r}"
                )
            if name == "m":
                as_positive("m", arr)
            else:
                as_nonnegative(name, arr)
        if self.b[0] <= 0:
            raise ValueError(f"b[0] (force-axis damping) must be positive, got {self.b[0]!r}")


class ForceTrackingController:
    """The sampled-data controller of Fig. 1: impedance law (41), adaptation (17), inner loop.

    Parameters
    ----------
    model
        The controller's robot model (an :class:`fti_analysis.arm.Arm`, normally
        ``nominal_arm()``): provides ``terms`` and ``fkine``.
    gains : ImpedanceGains
        M, B, K and the K used at contact.
    reference : TravelReference
        x_e' (estimated environment position) and the y/z reference.
    fd : ConstantForce or BurrForceStep
        Desired force profile.
    T : float
        Controller period (s): the impedance law and the inner loop run every T.
    lam : float
        Adaptation period lambda of Eq. (17) (s), an integer multiple of T.
    eta : float
        Update rate of Eq. (17); 0 disables adaptation.
    inner : {"tdc", "ct"}
        Inner loop: time-delay control (42) or computed torque on the model (4).
    adapt_in_free_space : bool
        If True, Omega is updated (with fe = 0) and applied in free space as well;
        if False (default) Omega is updated and used only in contact (Eq. (16) is a
        contact-space law).

    Notes
    -----
    Adaptation instants are every ``n = lam / T`` samples (k = 0, n, 2n, ...).  At each
    one, Omega is updated with the error stored at the previous instant,
    ``(fd - fe)(t - lam)`` (the literal Eq. (17)), and the error of the current sample
    is stored.  The error is stored in free space too, so the first update after a
    (re)contact uses the sample taken before contact, when ``fe = 0``: Omega then
    grows by ``eta fd / b`` (0.3 x 20 / 440 = 0.0136 m/s for Fig. 8).  This is kept as
    the paper writes it, not replaced by the first error measured in contact.
    """

    def __init__(
        self,
        model,
        gains: ImpedanceGains,
        reference: TravelReference,
        fd: ConstantForce | BurrForceStep,
        T: float,
        lam: float,
        eta: float = 0.0,
        inner: str = "tdc",
        adapt_in_free_space: bool = False,
    ) -> None:
        self.n_lam = samples_per_period(T, lam)
        self.T = float(T)
        self.lam = float(lam)
        self.eta = float(as_nonnegative("eta", eta))
        if inner not in ("tdc", "ct"):
            raise ValueError(f"inner must be 'tdc' or 'ct', got {inner!r}")
        self.inner = inner
        self.model = model
        self.gains = gains
        self.reference = reference
        self.fd_profile = fd
        self.adapt_in_free_space = bool(adapt_in_free_space)
        self._m = tuple(float(v) for v in gains.m)
        self._b = tuple(float(v) for v in gains.b)
        self._k = tuple(float(v) for v in gains.k)
        self._kc = tuple(float(v) for v in gains.k_contact)
        self._terms, self._fkine = raw_functions(model)
        self.reset((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def reset(self, tau0, qd0) -> None:
        """Start from rest: previous torque ``tau0`` (the torque that held the arm) and
        previous velocity ``qd0``."""
        self.k = 0
        self.omega = 0.0
        self._err_prev = 0.0
        self._tau_prev = tuple(float(v) for v in tau0)
        self._qd_prev = tuple(float(v) for v in qd0)
        self.fd_profile.reset()
        self.fd = 0.0
        self.contact = False
        self.X = self.Xd = (0.0, 0.0, 0.0)

    def step(self, t: float, q, qd, fe: float) -> tuple[float, float, float]:
        """Controller output for the sample at time ``t`` (held for one period T).

        Parameters
        ----------
        t : float
            Sample time (s).
        q, qd : sequence of 3 floats
            Measured joint angles and velocities.
        fe : float
            Measured contact force along x (N).

        Returns
        -------
        tuple of 3 floats
            Joint torque (N m) for the coming period.
        """
        r = self._terms(q, qd)
        X = self._fkine(q)
        q1, q2, q3 = qd
        Xd = (
            r[12] * q1 + r[13] * q2 + r[14] * q3,
            r[15] * q1 + r[16] * q2 + r[17] * q3,
            r[18] * q1 + r[19] * q2 + r[20] * q3,
        )
        contact = fe > 0.0
        fd = self.fd_profile(t, X[0], contact)
        if self.k % self.n_lam == 0:
            # Eq. (17): Omega(t) = Omega(t - lam) + eta (fd - fe)(t - lam) / b
            if self.eta > 0.0 and (contact or self.adapt_in_free_space):
                self.omega = self.omega + self.eta * self._err_prev / self._b[0]
            self._err_prev = fd - fe
        Xr, Xrd, Xrdd = self.reference.floats(t)
        m, b = self._m, self._b
        k = self._kc if contact else self._k
        V = [Xrdd[i] + (b[i] * (Xrd[i] - Xd[i]) + k[i] * (Xr[i] - X[i])) / m[i] for i in range(3)]
        if contact:  # Eq. (41), force line
            V[0] = Xrdd[0] + (fd - fe + b[0] * (Xrd[0] - Xd[0] + self.omega)) / m[0]
        else:  # Eq. (41), position line with F_d driving the approach (Eq. (13))
            V[0] += fd / m[0]
            if self.adapt_in_free_space:
                V[0] += b[0] * self.omega / m[0]
        u = solve3(r[12:21], (V[0] - r[21], V[1] - r[22], V[2] - r[23]))
        if self.inner == "tdc":
            # Eq. (42) with q''(t - T) from the backward difference of velocities
            T, (p1, p2, p3), tp = self.T, self._qd_prev, self._tau_prev
            w = (u[0] - (q1 - p1) / T, u[1] - (q2 - p2) / T, u[2] - (q3 - p3) / T)
            tau = (
                r[0] * w[0] + r[1] * w[1] + r[2] * w[2] + tp[0],
                r[3] * w[0] + r[4] * w[1] + r[5] * w[2] + tp[1],
                r[6] * w[0] + r[7] * w[1] + r[8] * w[2] + tp[2],
            )
        else:  # Eq. (4): computed torque on the nominal model, with J^T F_e
            tau = (
                r[0] * u[0] + r[1] * u[1] + r[2] * u[2] + r[9] + r[12] * fe,
                r[3] * u[0] + r[4] * u[1] + r[5] * u[2] + r[10] + r[13] * fe,
                r[6] * u[0] + r[7] * u[1] + r[8] * u[2] + r[11] + r[14] * fe,
            )
        self._tau_prev = tau
        self._qd_prev = (q1, q2, q3)
        self.k += 1
        self.fd = fd
        self.contact = contact
        self.X, self.Xd = X, Xd
        return tau
