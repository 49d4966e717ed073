"""The true plant of the general simulator: n joints, Coulomb stick/slip, RK4 periods.

``D q'' + h + tau_f = tau - J_v^T F`` with the environment's force ``F`` at the TCP,
integrated over one control period (torque held) by classical Runge-Kutta with
``n_sub`` substeps, with Coulomb friction (:class:`fti_analysis.robot.JointFriction`) and a
time argument for the environment.
"""

from __future__ import annotations

import numpy as np

from .._smalllinalg import cho_inverse, cho_solve, cholesky, matvec, solve

__all__ = ["plant_friction", "coulomb_torque", "Plant"]


def plant_friction(plant: object, n: int) -> tuple[tuple, tuple, tuple]:
    """``(coulomb_pos, coulomb_neg, viscous)`` of a plant, n floats each.

    Read from ``plant.joint_friction`` (a :class:`~fti_analysis.robot.SerialArm`), else
    from ``plant.coulomb`` and ``plant.viscous`` (
    symmetric), else zero.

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
        cp = cn = tuple(float(c) for c in np.ravel(plant.coulomb))
        v = tuple(float(c) for c in np.ravel(plant.viscous))
    else:
        cp = cn = v = (0.0,) * n
    if not len(cp) == len(cn) == len(v) == n:
        raise ValueError(f"plant friction must have {n} entries per joint, got {len(cp)}")
    return cp, cn, v


def coulomb_torque(A: list, r: list, qd: list, cp: tuple, cn: tuple, hs: float) -> list:
    """Coulomb torque for one substep: slip where moving, stick where a joint stops.

    ``A`` is D^{-1} (row-major), ``r`` the torque balance without Coulomb friction, so
    that ``q'' = A (r - f)``.  A moving joint slips with ``+cp`` (``q' > 0``) or ``-cn``
    (``q' < 0``); a joint at rest or reversing within the substep is in the sticking set
    ``S``, whose torques are chosen so that those joints stop at the substep end, and
    clipped to ``[-cn, cp]`` (those that need more slip).  The generalisation of
    ``fti_analysis.simulate6._coulomb`` to asymmetric friction (equal operations when
    ``cp == cn``).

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

    Returns
    -------
    list of n float

    Examples
    --------
    >>> coulomb_torque([1.0], [0.5], [0.0], (2.0,), (2.0,), 1e-3)  # too weak to break away
    [0.5]
    """
    n = len(qd)
    f = [cp[i] if qd[i] > 0.0 else (-cn[i] if qd[i] < 0.0 else 0.0) for i in range(n)]
    a = matvec(A, [r[i] - f[i] for i in range(n)], n)
    S = [
        i
        for i in range(n)
        if (cp[i] != 0.0 or cn[i] != 0.0) and (qd[i] == 0.0 or (qd[i] + hs * a[i]) * qd[i] <= 0.0)
    ]
    if not S:
        return f
    Ar = matvec(A, r, n)
    while S:
        # choose f_S so that q''_S = -q'_S / hs: the joints in S stop at the substep end
        N = [j for j in range(n) if j not in S]
        rhs = [Ar[i] + qd[i] / hs - sum(A[i * n + j] * f[j] for j in N) for i in S]
        ns = len(S)
        fS = solve([A[i * n + j] for i in S for j in S], rhs, ns)
        over = [k for k in range(ns) if fS[k] > cp[S[k]] or fS[k] < -cn[S[k]]]
        if not over:
            for k, i in enumerate(S):
                f[i] = fS[k]
            break
        for k in over:
            f[S[k]] = cp[S[k]] if fS[k] > 0.0 else -cn[S[k]]
        S = [S[k] for k in range(ns) if k not in over]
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
    """

    def __init__(self, plant: object, force, n: int) -> None:
        self.terms, self.kin = plant.unchecked_functions()
        self.contact = force
        self.n = n
        self.cp, self.cn, self.v = plant_friction(plant, n)
        self.has_coulomb = any(c != 0.0 for c in self.cp + self.cn)

    def _tip(self, q, qd):
        """TCP position, velocity and the Jacobian (floats)."""
        p, _, J, _ = self.kin(q, qd)
        n = self.n
        v = tuple(sum(J[n * i + j] * qd[j] for j in range(n)) for i in range(3))
        return p, v, J

    def force(self, t: float, q, qd) -> tuple[np.ndarray, np.ndarray]:
        """(F, p): the force the TCP exerts on the environment, and the TCP position."""
        p, v, _ = self._tip(list(q), list(qd))
        return np.array(self.contact(t, p, v)), np.array(p)

    def balance(self, t: float, q: list, qd: list, tau: list):
        """(D, r, F): D q'' = r - f_coulomb, r = tau - h - v q' - J_v^T F (floats)."""
        D, h = self.terms(q, qd)
        p, v, J = self._tip(q, qd)
        F = self.contact(t, p, v)
        vv, n = self.v, self.n
        r = [tau[j] - h[j] - vv[j] * qd[j] for j in range(n)]
        if F[0] != 0.0 or F[1] != 0.0 or F[2] != 0.0:
            r = [r[j] - (J[j] * F[0] + J[n + j] * F[1] + J[2 * n + j] * F[2]) for j in range(n)]
        return D, r, F

    def period(self, t, q, qd, tau, T, n_sub, sensor):
        """One control period from ``t`` with the torque held: RK4, ``n_sub`` substeps."""
        n = self.n
        hs = T / n_sub
        h2, h6 = 0.5 * hs, hs / 6.0
        q, qd, tau = [float(v) for v in q], [float(v) for v in qd], [float(v) for v in tau]
        R = range(n)
        for s in range(n_sub):
            ts = t + s * hs
            D, r, F1 = self.balance(ts, q, qd, tau)
            L = cholesky(D, n)
            if self.has_coulomb:
                f = coulomb_torque(cho_inverse(L, n), r, qd, self.cp, self.cn, hs)
            else:
                f = [0.0] * n
            a1 = cho_solve(L, [r[j] - f[j] for j in R], n)
            v1 = qd
            q2 = [q[j] + h2 * v1[j] for j in R]
            v2 = [qd[j] + h2 * a1[j] for j in R]
            D, r, F2 = self.balance(ts + h2, q2, v2, tau)
            a2 = cho_solve(cholesky(D, n), [r[j] - f[j] for j in R], n)
            q3 = [q[j] + h2 * v2[j] for j in R]
            v3 = [qd[j] + h2 * a2[j] for j in R]
            D, r, F3 = self.balance(ts + h2, q3, v3, tau)
            a3 = cho_solve(cholesky(D, n), [r[j] - f[j] for j in R], n)
            q4 = [q[j] + hs * v3[j] for j in R]
            v4 = [qd[j] + hs * a3[j] for j in R]
            D, r, F4 = self.balance(ts + hs, q4, v4, tau)
            a4 = cho_solve(cholesky(D, n), [r[j] - f[j] for j in R], n)
            q = [q[j] + h6 * (v1[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]) for j in R]
            qd = [qd[j] + h6 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]) for j in R]
            Fm = tuple((F1[i] + 2.0 * F2[i] + 2.0 * F3[i] + F4[i]) / 6.0 for i in range(3))
            if sensor is not None:
                sensor.advance(Fm, hs)
        return np.array(q), np.array(qd)
