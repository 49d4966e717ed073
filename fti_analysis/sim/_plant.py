"""The true plant of the general simulator: n joints, Coulomb stick/slip, RK4 periods.

``D q'' + h + tau_f = tau - J_v^T F`` with the environment's force ``F`` at the TCP,
integrated over one control period (torque held) by classical Runge-Kutta with
``n_sub`` substeps, with Coulomb friction (:class:`fti_analysis.robot.JointFriction`) and a
time argument for the environment.

The linear algebra is plain floats in a fixed order (:mod:`fti_analysis._smalllinalg`):
Cholesky for ``n != 3``; for the three-joint arm of Sec. VII the closed forms (the
adjugate inverse and Cramer's rule), which its runs have always used, so that they
reproduce bit for bit.
"""

from __future__ import annotations

import numpy as np

from .._smalllinalg import solve
from ._period import period_function

__all__ = ["plant_friction", "coulomb_torque", "Plant"]


def plant_friction(plant: object, n: int) -> tuple[tuple, tuple, tuple]:
    """``(coulomb_pos, coulomb_neg, viscous)`` of a plant, n floats each.

    Read from ``plant.joint_friction`` (a :class:`~fti_analysis.robot.SerialArm`), else
    from ``plant.coulomb`` and ``plant.viscous`` (symmetric; a scalar applies to every
    joint), else zero.

    Parameters
    ----------
    plant
        The true arm.
    n : int
        Number of joints.

    Returns
    -------
    tuple of three n-tuples

    Examples
    --------
    >>> from fti_analysis.robot import DHLink, JointFriction, SerialArm
    >>> arm = SerialArm([DHLink(a=0.5, m=1.0)], friction=[JointFriction(2.0, 0.5, 3.0)])
    >>> plant_friction(arm, 1)
    ((2.0,), (3.0,), (0.5,))
    """
    jf = getattr(plant, "joint_friction", None)
    if jf is not None:
        cp = tuple(float(f.coulomb) for f in jf)
        cn = tuple(float(f.coulomb_neg) for f in jf)
        v = tuple(float(f.viscous) for f in jf)
    elif hasattr(plant, "coulomb") and hasattr(plant, "viscous"):
        # one value per joint, or one for all (the Sec. VII arm's tau_f = 5 sgn(q') + 8 q')
        cp = cn = tuple(float(c) for c in np.broadcast_to(np.ravel(plant.coulomb), (n,)))
        v = tuple(float(c) for c in np.broadcast_to(np.ravel(plant.viscous), (n,)))
    else:
        cp = cn = v = (0.0,) * n
    if not len(cp) == len(cn) == len(v) == n:
        raise ValueError(f"plant friction must have {n} entries per joint, got {len(cp)}")
    return cp, cn, v


def coulomb_torque(
    A: list, r: list, qd: list, cp: tuple, cn: tuple, hs: float, solver=solve
) -> list:
    """Coulomb torque for one substep: slip where moving, stick where a joint stops.

    ``A`` is D^{-1} (row-major), ``r`` the torque balance without Coulomb friction, so
    that ``q'' = A (r - f)``.  A moving joint slips with ``+cp`` (``q' > 0``) or ``-cn``
    (``q' < 0``); a joint at rest or reversing within the substep is in the sticking set
    ``S``, whose torques are chosen so that those joints stop at the substep end, and
    clipped to ``[-cn, cp]`` (those that need more slip).  Asymmetric friction is
    allowed; with ``cp == cn`` the operations are those of the symmetric solvers the
    Sec. VII and Sec. VIII simulators had before they became this one.

    Parameters
    ----------
    A : list of n * n float
        Inverse inertia, row-major.
    r : list of n float
        ``tau - h - viscous q' - J^T F``.
    qd : list of n float
        Joint velocities.
    cp, cn : tuple of n float
        Coulomb levels for positive and negative motion (>= 0).
    hs : float
        Substep (s).
    solver : callable
        ``solver(M, b, k)`` for the sticking subsystem (row-major k x k):
        :func:`~fti_analysis._smalllinalg.solve` (default) or, for n <= 3,
        :func:`~fti_analysis._smalllinalg.solve_closed`.

    Returns
    -------
    list of n float

    Examples
    --------
    >>> coulomb_torque([1.0], [0.5], [0.0], (2.0,), (2.0,), 1e-3)  # too weak to break away
    [0.5]
    """
    # the operations of A (r - f) and A r row by row, summed left to right from 0.0
    # (not sum(): Python 3.12 compensates float sums, and the result must not depend
    # on the Python version); a row only where it is needed (one call per RK4 substep
    # that has a joint at rest or reversing: plain loops, no comprehensions)
    n = len(qd)
    f = []
    x = []
    for i in range(n):
        v = qd[i]
        c = cp[i] if v > 0.0 else (-cn[i] if v < 0.0 else 0.0)
        f.append(c)
        x.append(r[i] - c)
    S = []
    for i in range(n):
        if cp[i] != 0.0 or cn[i] != 0.0:
            v = qd[i]
            if v != 0.0:
                row = i * n
                a = 0.0
                for k in range(n):
                    a += A[row + k] * x[k]
                if not (v + hs * a) * v <= 0.0:
                    continue
            S.append(i)
    if not S:
        return f
    Ar: dict = {}
    while S:
        # choose f_S so that q''_S = -q'_S / hs: the joints in S stop at the substep end
        rhs = []
        M = []
        for i in S:
            row = i * n
            ar = Ar.get(i)
            if ar is None:
                ar = 0.0
                for k in range(n):
                    ar += A[row + k] * r[k]
                Ar[i] = ar
            acc = 0.0
            for j in range(n):
                if j not in S:
                    acc += A[row + j] * f[j]
            rhs.append(ar + qd[i] / hs - acc)
            for j in S:
                M.append(A[row + j])
        ns = len(S)
        fS = solver(M, rhs, ns)
        # those that need more than the Coulomb level slip with it, the rest again
        keep = []
        for k in range(ns):
            i, fk = S[k], fS[k]
            if fk > cp[i] or fk < -cn[i]:
                f[i] = cp[i] if fk > 0.0 else -cn[i]
            else:
                keep.append(i)
        if len(keep) == ns:
            for k in range(ns):
                f[S[k]] = fS[k]
            break
        S = keep
    return f


class Plant:
    """The true plant's right-hand side with the environment force at the TCP.

    Parameters
    ----------
    plant
        Any arm with ``unchecked_functions()`` (n joints).
    force : callable
        ``(t, p, v) -> (Fx, Fy, Fz)`` (:func:`fti_analysis.env.fast_force`).
    n : int
        Number of joints.
    coulomb : bool
        Keep the plant's Coulomb friction (default); False leaves it out (the
        linearization of :func:`fti_analysis.analysis.robot_loop`), the viscous part
        stays.
    """

    def __init__(self, plant: object, force, n: int, coulomb: bool = True) -> None:
        self.terms, self.kin = plant.unchecked_functions()
        self.contact = force
        self.n = n
        self.cp, self.cn, self.v = plant_friction(plant, n)
        self.has_coulomb = bool(coulomb) and any(c != 0.0 for c in self.cp + self.cn)
        # an environment whose force ignores the TCP velocity says so (``velocity =
        # False`` on its fast closure): the velocity is then not computed
        self.needs_velocity = bool(getattr(force, "velocity", True))
        # one period as generated straight-line code (closed-form 3 x 3 algebra for
        # three joints, see the module's notes)
        self._period = period_function(
            self.terms,
            self.kin,
            force,
            n,
            self.v,
            self.cp,
            self.cn,
            closed=n == 3,
            coulomb=self.has_coulomb,
            needs_velocity=self.needs_velocity,
        )

    def _tip(self, q, qd):
        """TCP position, velocity (None if the environment ignores it), the Jacobian."""
        p, _, J, _ = self.kin(q, qd)
        if not self.needs_velocity:
            return p, None, J
        n = self.n
        v = []
        for i in range(3):
            r = n * i
            s = 0.0
            for j in range(n):
                s += J[r + j] * qd[j]
            v.append(s)
        return p, v, J

    def force(self, t: float, q, qd) -> tuple[tuple, tuple]:
        """(F, p): the force the TCP exerts on the environment, and the TCP position.

        Parameters
        ----------
        t : float
            Time (s).
        q, qd : sequence of float
            Joint angles (rad) and rates (rad/s), n each.
        """
        F, p, _ = self.sample(t, q, qd)
        return F, p

    def sample(self, t: float, q, qd) -> tuple[tuple, tuple, tuple]:
        """(F, p, start): :meth:`force`, and what :meth:`period` from the same state reuses.

        ``start`` is ``(F, J)``, the force and the Jacobian at ``(t, q, q')``: the
        first RK4 stage of the period from this sample needs the same values (the
        environment's force is a function of ``(t, p, v)``), and takes them instead of
        evaluating the kinematics and the environment once more.

        Parameters
        ----------
        t : float
            Time (s).
        q, qd : sequence of float
            Joint angles (rad) and rates (rad/s), n each.
        """
        p, v, J = self._tip(q, qd)
        F = self.contact(t, p, v)
        F = (float(F[0]), float(F[1]), float(F[2]))
        return F, tuple(p), (F, J)

    def period(self, t, q, qd, tau, T, n_sub, sensor, start=None):
        """One control period from ``t`` with the torque held: RK4, ``n_sub`` substeps.

        ``q``, ``qd``, ``tau``: sequences of n floats; returns ``(q, qd)`` as lists.
        The code is generated for the plant's joint count
        (:mod:`fti_analysis.sim._period`): per substep, the stick/slip friction from
        the state at its start, then the four stages, each with the environment's
        force; a sensor is advanced with the stage-weighted mean force.

        Parameters
        ----------
        t : float
            Start of the period (s).
        q, qd : sequence of float
            Joint angles (rad) and rates (rad/s) at ``t``, n each.
        tau : sequence of float
            The joint torque held over the period (N m), n floats.
        T : float
            The control period (s).
        n_sub : int
            Runge-Kutta substeps per period.
        sensor : fti_analysis.sensor.SensorState or None
            The running sensor, advanced at every substep; None for an ideal one.
        start : tuple, optional
            The ``start`` of :meth:`sample` at ``(t, q, qd)`` (the same values), for the
            first stage; default None: evaluated afresh.
        """
        return self._period(t, q, qd, tau, T, n_sub, sensor, start)
