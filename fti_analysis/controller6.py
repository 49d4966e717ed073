"""The six-axis controller of the experiments (Sec. VIII): 6 x 6 impedance, (17) along z, TDC.

Section VIII runs the paper's scheme on a six-axis PUMA 560: the task-space impedance
``M = diag{50 50 50 1 1 1}``, ``B = diag{3142 3142 1571 31.4 31.4 31.4}``,
``K = diag{31583 31583 11844 237 237 237}`` (:data:`~fti_analysis.parameters.IMPEDANCE_EXPERIMENT`),
the desired force ``f_d = [0 0 -20 N ...]`` and the adaptive law (17) in the force
direction, at 200 Hz.  This module writes that controller for six axes:

* **Translation x, y** and, in free space, **z**: the position impedance of Eq. (13)
  ``V = Xr'' + M^{-1}(F_d + B(Xr' - X') + K(Xr - X))``.  In free space the z reference
  moves from the start height down to the estimated surface height ``z_e'``, put
  below the true surface ("the end effector is commanded to move to a point beyond
  the surface").
* **Force axis z in contact**: the force line of Eq. (41) with K -> 0, written in the
  approach coordinate ``u = -z`` (into the surface), where it is literally the
  one-dimensional law of the simulations:
  ``V_u = u_e'' + (f_d - f_e + b(u_e' - u' + Omega)) / m`` (dots written as primes)
  with ``f = -F_z`` the pressing force and Omega from Eq. (17),
  ``Omega += eta (f_d - f_e)(t - lam) / b``.  ``x_e'`` of (41) is the controller's
  estimate of where the environment is, a fixed point ``z_e'`` here (as in the
  simulations of Sec. VII), so its derivatives are 0 in contact even when contact
  comes while the free-space approach reference is still moving: the approach
  trajectory is a motion command, not a moving surface.
* **Rotation**: ``alpha = M_o^{-1}(B_o(0 - w) + K_o e_o)`` about the base axes, with the
  orientation error ``e_o = (n x n_d + s x s_d + a x a_d) / 2`` between the held
  initial orientation ``R_d`` and the measured ``R`` (Luh, Walker and Paul's
  resolved-acceleration error; the paper does not say which it used).
* **Inner loop**: time-delay control (42) on the six joints,
  ``tau = D^ J^{-1}(V - J' q') + tau(t - T) - D^ q''(t - T)``, with the nominal model's
  D^(q) and the backward difference of measured velocities for q''(t - T).

Contact is declared when the measured pressing force exceeds ``contact_threshold``
(the sensor is noisy, so the simulations' ``f_e > 0`` test would chatter in free
space); the threshold is a choice of this toolkit, stated in :class:`SixAxisController`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._smalllinalg import matvec, solve
from ._validation import as_finite, as_nonnegative, as_positive, samples_per_period
from .controller._laws import orientation_error as _orientation_error
from .controller._reference import minimum_jerk
from .parameters import Impedance6

__all__ = ["orientation_error", "TraverseReference", "SixAxisController"]


def orientation_error(R_d: ArrayLike, R: ArrayLike) -> np.ndarray:
    """Orientation error ``e_o = (n x n_d + s x s_d + a x a_d) / 2`` in the base frame.

    ``n, s, a`` are the columns of ``R`` (measured) and ``n_d, s_d, a_d`` those of
    ``R_d`` (desired).  For a rotation by a small angle ``phi`` about a unit axis ``k``
    taking ``R`` to ``R_d``, ``e_o = sin(phi) k``.

    Parameters
    ----------
    R_d, R : array_like, shape (3, 3)
        Desired and measured rotation matrices.

    Returns
    -------
    numpy.ndarray, shape (3,)

    Raises
    ------
    ValueError
        If a matrix is not 3 x 3 or not finite.

    Examples
    --------
    >>> c, s = math.cos(0.1), math.sin(0.1)
    >>> Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    >>> orientation_error(Rz, np.eye(3)).round(6).tolist()   # sin(0.1) about +z
    [0.0, 0.0, 0.099833]
    """
    R_d = as_finite("R_d", R_d)
    R = as_finite("R", R)
    for name, M in (("R_d", R_d), ("R", R)):
        if M.shape != (3, 3):
            raise ValueError(f"{name} must be a 3 x 3 matrix, got shape {M.shape}")
    return np.array(_orientation_error(R_d.ravel().tolist(), R.ravel().tolist()))


@dataclass(frozen=True)
class TraverseReference:
    """The task of Sec. VIII: down onto the surface, then 25 cm along x in 15 s.

    The z reference moves from ``z_start`` to ``z_est`` in ``t_approach`` seconds, and
    the x reference from ``x0`` to ``x0 + distance`` between ``t_move`` and
    ``t_move + duration``, both by a minimum-jerk blend (zero speed and acceleration at
    the ends; the paper gives only the distance and the time of the traverse, and
    nothing of the approach); y and the orientation ``R0`` are held.  ``z_est`` is the
    controller's estimate of the surface height, put below the true surface ("the
    end effector is commanded to move to a point beyond the surface"); in contact the
    force line of (41) uses its derivatives as those of x_e'.

    Attributes
    ----------
    x0, y0 : float
        Start of the traverse (m).
    z_start, z_est : float
        Start height of the tip and estimated surface height z_e' (m).
    R0 : tuple of 9 float
        Reference orientation, row-major.
    t_approach : float
        Duration of the approach (s), > 0.
    distance, duration, t_move : float
        Length (m), duration (s) and start time (s) of the traverse.

    Examples
    --------
    >>> ref = TraverseReference(0.5, -0.15, 0.42, 0.40, tuple(np.eye(3).ravel()), t_move=3.0)
    >>> [round(v, 4) for v in ref.floats(10.5)[0]]
    [0.625, -0.15, 0.4]
    """

    x0: float
    y0: float
    z_start: float
    z_est: float
    R0: tuple
    t_approach: float = 1.5
    distance: float = 0.25
    duration: float = 15.0
    t_move: float = 3.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "t_approach", float(as_positive("t_approach", self.t_approach)))
        for name in ("x0", "y0", "z_start", "z_est", "distance"):
            object.__setattr__(self, name, float(as_finite(name, getattr(self, name))))
        object.__setattr__(self, "duration", float(as_positive("duration", self.duration)))
        object.__setattr__(self, "t_move", float(as_nonnegative("t_move", self.t_move)))
        R0 = as_finite("R0", self.R0).reshape(-1)
        if (
            R0.shape != (9,)
            or not np.allclose(R0.reshape(3, 3) @ R0.reshape(3, 3).T, np.eye(3))
            or np.linalg.det(R0.reshape(3, 3)) <= 0.0
        ):
            raise ValueError(
                f"R0 must be a rotation matrix (9 entries, row-major), got {self.R0!r}"
            )
        object.__setattr__(self, "R0", tuple(float(v) for v in R0))

    def floats(self, t: float) -> tuple[tuple, tuple, tuple]:
        """Reference position, velocity and acceleration at ``t`` as float tuples.

        Parameters
        ----------
        t : float
            Time (s), finite.

        Returns
        -------
        tuple
            ``((x, y, z), (x', y', z'), (x'', y'', z''))`` (m, m/s, m/s^2).

        Raises
        ------
        ValueError
            For a time that is not finite.
        """
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t!r}")
        s, sd, sdd = minimum_jerk((t - self.t_move) / self.duration)
        L, D = self.distance, self.duration
        w, wd, wdd = minimum_jerk(t / self.t_approach)
        H, Ta = self.z_est - self.z_start, self.t_approach
        return (
            (self.x0 + L * s, self.y0, self.z_start + H * w),
            (L * sd / D, 0.0, H * wd / Ta),
            (L * sdd / (D * D), 0.0, H * wdd / (Ta * Ta)),
        )

    @property
    def t_end(self) -> float:
        """End of the traverse (s)."""
        return self.t_move + self.duration


class SixAxisController:
    """Sec. VIII's controller: 6 x 6 impedance, adaptive law (17) along z, TDC (42).

    Parameters
    ----------
    model
        The controller's arm model, normally ``fti_analysis.arm6.nominal_arm6()``:
        its ``unchecked_functions()`` give D^(q) and the TCP kinematics.
    impedance : fti_analysis.parameters.Impedance6
        M, B and K (free space); in contact K_z is replaced by 0 (K -> 0, Eq. (41)).
    reference : TraverseReference
        Position/orientation reference with the estimated surface height.
    fd : float
        Desired pressing force (N), >= 0, along -z (the paper's f_d,z = -20 N is fd = 20).
    T : float
        Control period (s).
    lam : float
        Adaptation period of (17), an integer multiple of T.
    eta : float
        Update rate of (17), >= 0.
    contact_threshold : float
        Pressing force (N), > 0, above which the measured force means contact: this
        toolkit's choice, 1 N (ten times the default sensor noise), since a noisy
        reading crosses 0 N in free space.

    Notes
    -----
    Omega is updated every ``lam / T`` samples while in contact, with the error
    stored one adaptation period earlier (the literal (17), as in
    :class:`fti_analysis.controllers.ForceTrackingController`).
    """

    def __init__(
        self,
        model,
        impedance: Impedance6,
        reference: TraverseReference,
        fd: float = 20.0,
        T: float = 0.005,
        lam: float = 0.005,
        eta: float = 0.0,
        contact_threshold: float = 1.0,
    ) -> None:
        if not isinstance(impedance, Impedance6):
            raise TypeError(f"impedance must be an Impedance6, got {impedance!r}")
        if not isinstance(reference, TraverseReference):
            raise TypeError(f"reference must be a TraverseReference, got {reference!r}")
        self.n_lam = samples_per_period(T, lam)
        self.T, self.lam = float(T), float(lam)
        self.eta = float(as_nonnegative("eta", eta))
        self.fd_value = float(as_nonnegative("fd", fd))
        self.contact_threshold = float(as_positive("contact_threshold", contact_threshold))
        self.impedance = impedance
        self.reference = reference
        self.model = model
        self._terms, self._kin = model.unchecked_functions()
        self._Rd = tuple(float(v) for v in np.ravel(reference.R0))
        self._m = tuple(float(v) for v in impedance.m)
        self._b = tuple(float(v) for v in impedance.b)
        self._k = tuple(float(v) for v in impedance.k)
        self.reset(np.zeros(6), np.zeros(6))

    def reset(self, tau0: ArrayLike, qd0: ArrayLike) -> None:
        """Start from rest: Omega = 0, no contact, the time-delay memory set.

        Parameters
        ----------
        tau0 : array_like, shape (6,)
            Torque applied before the first sample (N m).
        qd0 : array_like, shape (6,)
            Joint velocity before the first sample (rad/s).
        """
        self.k = 0
        self.omega = 0.0
        self._err_prev = 0.0
        self._tau_prev = [float(v) for v in np.ravel(tau0)]
        self._qd_prev = [float(v) for v in np.ravel(qd0)]
        self.fd = 0.0
        self.f = 0.0
        self.contact = False
        self.X = (0.0, 0.0, 0.0)
        self.eo = (0.0, 0.0, 0.0)

    def step(self, t: float, q: Sequence[float], qd: Sequence[float], F: Sequence[float]) -> tuple:
        """Joint torques (N m) for the period starting at ``t``.

        Parameters
        ----------
        t : float
            Sample time (s).
        q, qd : sequence of 6 float
            Measured joint angles (rad) and velocities (rad/s).
        F : sequence of 3 float
            Measured force the tool exerts on the environment (N), base frame.

        Returns
        -------
        tuple of 6 float
        """
        # plain-float arithmetic in a fixed order (no BLAS/LAPACK): the same torque on
        # every machine whatever OpenBLAS kernel is loaded (fti_analysis._smalllinalg)
        D, _ = self._terms(q, qd)
        p, R, J, jdqd = self._kin(q, qd)
        qd_a = [float(v) for v in qd]
        vel = matvec(J, qd_a, 6)
        f = -float(F[2])  # pressing force along u = -z
        contact = f > self.contact_threshold
        fd = self.fd_value
        if self.k % self.n_lam == 0:
            # Eq. (17): Omega(t) = Omega(t - lam) + eta (fd - fe)(t - lam) / b
            if self.eta > 0.0 and contact:
                self.omega += self.eta * self._err_prev / self._b[2]
            self._err_prev = fd - f
        Xr, Xrd, Xrdd = self.reference.floats(t)
        m, b, k = self._m, self._b, self._k
        V = [0.0] * 6
        for i in range(3):
            V[i] = Xrdd[i] + (b[i] * (Xrd[i] - vel[i]) + k[i] * (Xr[i] - p[i])) / m[i]
        if contact:  # Eq. (41), force line in u = -z with x_e' fixed, mapped back: V_z = -V_u
            V[2] = -(fd - f + b[2] * (vel[2] + self.omega)) / m[2]
        else:  # Eq. (13): F_d drives the approach (fd along -z)
            V[2] -= fd / m[2]
        eo = _orientation_error(self._Rd, R)
        for i in range(3):
            V[3 + i] = (k[3 + i] * eo[i] - b[3 + i] * vel[3 + i]) / m[3 + i]
        try:
            u = solve(J, [V[i] - jdqd[i] for i in range(6)], 6)
        except ZeroDivisionError as exc:
            raise np.linalg.LinAlgError(f"singular Jacobian at t = {t:.4f} s") from exc
        T = self.T
        w = [u[i] - (qd_a[i] - self._qd_prev[i]) / T for i in range(6)]
        tau = matvec(D, w, 6)
        tau = [tau[i] + self._tau_prev[i] for i in range(6)]
        self._tau_prev = tau
        self._qd_prev = qd_a
        self.k += 1
        self.fd, self.f, self.contact = fd, f, contact
        self.X = tuple(p)
        self.eo = tuple(eo)
        if not math.isfinite(math.fsum(tau)):
            raise FloatingPointError(f"controller torque is not finite at t = {t:.4f} s")
        return tuple(tau)
