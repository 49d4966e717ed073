"""The compiled simulator's controller: ForceTrackingController.step in C (private).

:func:`c_controller` turns a :class:`fti_analysis.controller.ForceTrackingController` into C
(:class:`CController`) whose ``ctrl_step`` gives the floats of the Python ``step`` bit for
bit, and the same state changes, under the compile flags of
:mod:`fti_analysis.sim._cbuild`: the same operations in the same order as
:meth:`~fti_analysis.controller.ForceTrackingController.step`, ``_desired``, ``_command``
and the laws of :mod:`fti_analysis.controller._laws` (``orientation_error``,
``impedance_command``, ``resolve_acceleration`` with its damped least squares and
null-space motion for more joints than task rows, ``tdc_torque``, ``computed_torque``),
the paper's :class:`~fti_analysis.controller.laws.JungLaw` (``adapt``, both updates, the
adaptation every ``N`` samples), the force profiles
(:class:`~fti_analysis.controller.ConstantForce`,
:class:`~fti_analysis.controller.BurrForceStep` and its detection) and the references
(:class:`~fti_analysis.controller.ApproachReference`,
:class:`~fti_analysis.controller.TraverseReference`,
:class:`~fti_analysis.controller.TravelReference`, ``minimum_jerk``'s powers as libm
``pow``, as CPython's ``**``).  Written by hand: no library translates this Python to C
with CPython's floats bit for bit.

The C (the lead's loop concatenates, once, :data:`fti_analysis.sim._clinalg.LINALG_C`, the
model kernels of :func:`fti_analysis.sim._ckernels.c_kernel` (prefix ``model``) and this
text)::

    static int ctrl_step(const double *P, double *X, const double *KM, double *MM,
                         double t, const double *q, const double *qd,
                         const double *F /* 3, measured */, double *tau /* n */);

returns 0 and writes ``tau`` and the new state into ``X``; or returns nonzero where the
Python would raise (a singular Jacobian or ``J J^T``: 2; a torque that is not finite, or
so large that ``math.fsum`` could overflow: 3; a model kernel's failure: 1; a zero
divisor or a non-finite time: 4) and then leaves ``X`` as it was (the step can be made
again in Python from the same state; ``tau`` is unspecified).

``P`` (the parameters, :attr:`CController.P`; offsets in :attr:`CController.p_offsets`),
with ``r`` the task rows (6 pose, 3 position)::

    T, n (3), contact_threshold, damping, null_damping,
    m (r), b (r), k (r), k_contact (r), R_d (9; zeros for the position task),
    eta, b_law, N                      the JungLaw's eta, b and samples per adaptation
    fd                                 a float fd, or ConstantForce.fd, or
    f0, f1, drop, t_arm                BurrForceStep's
    p0 (3), direction (3), distance, t_approach          ApproachReference, or
    x0, y0, z_start, z_est, t_approach, distance, duration, t_move   TraverseReference, or
    xe_est, y, z0, v, t_start, t_blend                   TravelReference

``X`` (the state, :attr:`CController.offsets`), n joints::

    tau_prev (n), qd_prev (n), omega, err_prev, law_k, k, fd, f_press_meas,
    contact (0.0 or 1.0), x (3), xd (3), eo (3), xr (3), xmax, detected (0.0/1.0),
    t_detected

``k`` and ``law_k`` are the controller's and the law's sample counts (floats holding
integers); ``xr`` is ``reference.floats(t)[0]`` of the last step (not a Python
attribute); ``xmax``, ``detected``, ``t_detected`` the BurrForceStep's ``_xmax`` and
``t_detected`` (unused for another profile).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._cbuild import CompiledUnavailable

__all__ = ["CController", "c_controller"]


def _layout(entries) -> tuple[dict, int]:
    """Offsets of named blocks ``(name, size)`` laid end to end, and the total size."""
    off: dict[str, int] = {}
    i = 0
    for name, size in entries:
        off[name] = i
        i += size
    return off, i


@dataclass(frozen=True)
class CController:
    """The C of one controller's step, its parameters and its state.

    Attributes
    ----------
    source : str
        The C text defining ``ctrl_step`` (static) and its static helpers ``ctrl_...``
        (and macros ``CTRL_...``); it calls ``model_terms``/``model_kin`` and ``la_*``.
    P : tuple of float
        The parameters (layout in the module's notes and :attr:`p_offsets`).
    X0 : tuple of float
        The state read from the Python objects when :func:`c_controller` was called.
    offsets : dict
        Where ``X`` holds each field (module's notes): ``"tau_prev"``, ``"qd_prev"``,
        ``"omega"``, ``"err_prev"``, ``"law_k"``, ``"k"``, ``"fd"``, ``"f_press_meas"``,
        ``"contact"``, ``"x"``, ``"xd"``, ``"eo"``, ``"xr"``, ``"xmax"``, ``"detected"``,
        ``"t_detected"``.
    n : int
        Joints.
    p_offsets : dict
        Where ``P`` holds each parameter (module's notes).
    profile : str
        ``"value"`` (a float fd), ``"constant"`` or ``"burr"``.
    """

    source: str
    P: tuple
    X0: tuple
    offsets: dict
    n: int = 0
    p_offsets: dict | None = None
    profile: str = "value"

    def write_back(self, controller, X) -> None:
        """Leave on ``controller``, its law and its fd profile the state ``X`` holds.

        What the Python steps would have left: ``_tau_prev``, ``_qd_prev`` (lists),
        ``k``, ``fd``, ``f_press_meas``, ``contact`` (bool), ``x``, ``xd``, ``eo``
        (tuples), the law's ``omega``, ``err_prev``, ``k``, and a BurrForceStep's
        ``_xmax`` and ``t_detected`` (None until the detection).

        Parameters
        ----------
        controller : ForceTrackingController
            The controller this was built from.
        X : sequence of float
            The state (``len(X0)`` floats), e.g. after a C run.
        """
        o, n = self.offsets, self.n
        x = [float(X[i]) for i in range(len(self.X0))]
        controller._tau_prev = x[o["tau_prev"] : o["tau_prev"] + n]
        controller._qd_prev = x[o["qd_prev"] : o["qd_prev"] + n]
        controller.k = int(x[o["k"]])
        controller.fd = x[o["fd"]]
        controller.f_press_meas = x[o["f_press_meas"]]
        controller.contact = x[o["contact"]] != 0.0
        controller.x = tuple(x[o["x"] : o["x"] + 3])
        controller.xd = tuple(x[o["xd"] : o["xd"] + 3])
        controller.eo = tuple(x[o["eo"] : o["eo"] + 3])
        law = controller.law
        law.omega = x[o["omega"]]
        law.err_prev = x[o["err_prev"]]
        law.k = int(x[o["law_k"]])
        if self.profile == "burr":
            prof = controller.fd_profile
            prof._xmax = x[o["xmax"]]
            prof.t_detected = x[o["t_detected"]] if x[o["detected"]] != 0.0 else None


def _float(what: str, v) -> float:
    """``float(v)``, refusing a number whose float is not itself (a huge int, say):
    Python compares and subtracts such numbers exactly, the C could not."""
    try:
        f = float(v)
    except (TypeError, ValueError, OverflowError) as exc:
        raise CompiledUnavailable(
            f"the compiled controller needs {what} as a float ({exc})"
        ) from None
    if isinstance(v, int | float) and not f == v:
        raise CompiledUnavailable(f"the compiled controller needs {what} as a float, got {v!r}")
    return f


def _count(what: str, v) -> float:
    if not isinstance(v, int) or abs(v) >= 2**52:
        raise CompiledUnavailable(f"the compiled controller needs {what} a count, got {v!r}")
    return float(v)


def _floats(what: str, v, size: int) -> list[float]:
    out = [_float(what, e) for e in v]
    if len(out) != size:
        raise CompiledUnavailable(f"the compiled controller needs {size} floats {what}, got {v!r}")
    return out


# --------------------------------------------------------------------------- C text
_MINJERK = r"""
/* minimum_jerk(s): the blend and its two derivatives (** as pow, as CPython) */
static void ctrl_minjerk(double s, double *w)
{
    if (s <= 0.0) {
        w[0] = 0.0; w[1] = 0.0; w[2] = 0.0;
        return;
    }
    if (s >= 1.0) {
        w[0] = 1.0; w[1] = 0.0; w[2] = 0.0;
        return;
    }
    w[0] = pow(s, 3.0) * (10.0 - 15.0 * s + 6.0 * s * s);
    w[1] = 30.0 * s * s * pow(1.0 - s, 2.0);
    w[2] = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
}
"""

_REF = {
    "approach": r"""
/* ApproachReference.floats(t) */
static int ctrl_reference(const double *P, double t, double *Xr, double *Xrd, double *Xrdd)
{
    double w[3];
    double Ta = P[CTRL_P_REF + 7], L = P[CTRL_P_REF + 6];
    const double *p = P + CTRL_P_REF, *n = P + CTRL_P_REF + 3;
    int i;
    if (!isfinite(t)) return 4;
    if (Ta == 0.0) return 4;
    ctrl_minjerk(t / Ta, w);
    for (i = 0; i < 3; i++) Xr[i] = p[i] + L * w[0] * n[i];
    for (i = 0; i < 3; i++) Xrd[i] = L * w[1] / Ta * n[i];
    for (i = 0; i < 3; i++) Xrdd[i] = L * w[2] / (Ta * Ta) * n[i];
    return 0;
}
""",
    "traverse": r"""
/* TraverseReference.floats(t) */
static int ctrl_reference(const double *P, double t, double *Xr, double *Xrd, double *Xrdd)
{
    double s[3], w[3];
    double x0 = P[CTRL_P_REF], y0 = P[CTRL_P_REF + 1], z_start = P[CTRL_P_REF + 2];
    double z_est = P[CTRL_P_REF + 3], Ta = P[CTRL_P_REF + 4], L = P[CTRL_P_REF + 5];
    double D = P[CTRL_P_REF + 6], t_move = P[CTRL_P_REF + 7];
    double H;
    if (!isfinite(t)) return 4;
    if (D == 0.0 || Ta == 0.0) return 4;
    ctrl_minjerk((t - t_move) / D, s);
    ctrl_minjerk(t / Ta, w);
    H = z_est - z_start;
    Xr[0] = x0 + L * s[0];
    Xr[1] = y0;
    Xr[2] = z_start + H * w[0];
    Xrd[0] = L * s[1] / D;
    Xrd[1] = 0.0;
    Xrd[2] = H * w[1] / Ta;
    Xrdd[0] = L * s[2] / (D * D);
    Xrdd[1] = 0.0;
    Xrdd[2] = H * w[2] / (Ta * Ta);
    return 0;
}
""",
    "travel": r"""
/* TravelReference.floats(t) */
static int ctrl_reference(const double *P, double t, double *Xr, double *Xrd, double *Xrdd)
{
    double xe = P[CTRL_P_REF], y = P[CTRL_P_REF + 1], z0 = P[CTRL_P_REF + 2];
    double v = P[CTRL_P_REF + 3], t_start = P[CTRL_P_REF + 4], tb = P[CTRL_P_REF + 5];
    double s = t - t_start;
    double z, zd, zdd;
    if (s <= 0.0) {
        z = z0; zd = 0.0; zdd = 0.0;
    } else if (s < tb) {
        if (tb == 0.0) return 4;
        z = z0 + 0.5 * v * s * s / tb;
        zd = v * s / tb;
        zdd = v / tb;
    } else {
        z = z0 + v * (s - 0.5 * tb);
        zd = v;
        zdd = 0.0;
    }
    Xr[0] = xe; Xr[1] = y; Xr[2] = z;
    Xrd[0] = 0.0; Xrd[1] = 0.0; Xrd[2] = zd;
    Xrdd[0] = 0.0; Xrdd[1] = 0.0; Xrdd[2] = zdd;
    return 0;
}
""",
}

_FD = {
    "value": r"""
/* fd: a float */
static double ctrl_fd(const double *P, double t, double x, int contact, double *S)
{
    (void)t; (void)x; (void)contact; (void)S;
    return P[CTRL_P_FD];
}
""",
    "constant": r"""
/* fd: ConstantForce */
static double ctrl_fd(const double *P, double t, double x, int contact, double *S)
{
    (void)t; (void)x; (void)contact; (void)S;
    return P[CTRL_P_FD];
}
""",
    "burr": r"""
/* fd: BurrForceStep(t, x, contact); S = (_xmax, detected, t_detected) */
static double ctrl_fd(const double *P, double t, double x, int contact, double *S)
{
    double f0 = P[CTRL_P_FD], f1 = P[CTRL_P_FD + 1];
    double drop = P[CTRL_P_FD + 2], t_arm = P[CTRL_P_FD + 3];
    if (S[1] != 0.0) return f1;
    if (contact && t >= t_arm) {
        if (x > S[0]) {
            S[0] = x;
        } else if (x < S[0] - drop) {
            S[1] = 1.0;
            S[2] = t;
            return f1;
        }
    }
    return f0;
}
""",
}

_RESOLVE_SQUARE6 = r"""
/* resolve_acceleration, n == r == 6: solve(J, a, 6) */
static int ctrl_resolve(const double *P, const double *J, const double *a, const double *qd,
                        double *u)
{
    (void)P; (void)qd;
    return la_solve(J, a, 6, u) ? 2 : 0;
}
"""

_RESOLVE_SQUARE3 = r"""
/* resolve_acceleration, n == r == 3: solve3(J[:9], a) */
static int ctrl_resolve(const double *P, const double *J, const double *a, const double *qd,
                        double *u)
{
    (void)P; (void)qd;
    return la_solve3(J, a, u) ? 2 : 0;
}
"""

_RESOLVE_REDUNDANT = r"""
/* resolve_acceleration, n > r: J^# (a - J z) + z, J^# = J^T (J J^T + damping^2 I)^-1,
   z = -null_damping q' */
static int ctrl_resolve(const double *P, const double *J, const double *a, const double *qd,
                        double *u)
{
    const int n = CTRL_N, r = CTRL_RW;
    double z[CTRL_N], Jz[CTRL_RW], res[CTRL_RW], A[CTRL_RW * CTRL_RW];
    double L[CTRL_RW * CTRL_RW], y[CTRL_RW];
    double null_damping = P[CTRL_P_NULL_DAMPING], damping = P[CTRL_P_DAMPING];
    double d2;
    int i, j, c;
    for (c = 0; c < n; c++) z[c] = -null_damping * qd[c];
    la_matvec(J, z, r, n, Jz);
    for (i = 0; i < r; i++) res[i] = a[i] - Jz[i];
    for (i = 0; i < r * r; i++) A[i] = 0.0;
    d2 = damping * damping;
    for (i = 0; i < r; i++) {
        int ri = i * n;
        for (j = i; j < r; j++) {
            int rj = j * n;
            double s = 0.0;
            for (c = 0; c < n; c++) s += J[ri + c] * J[rj + c];
            A[i * r + j] = s;
            A[j * r + i] = s;
        }
        A[i * r + i] += d2;
    }
    if (la_cholesky(A, r, L)) return 2;
    if (la_cho_solve(L, res, r, y)) return 2;
    for (c = 0; c < n; c++) u[c] = z[c];
    for (i = 0; i < r; i++) {
        int ri = i * n;
        double yi = y[i];
        for (c = 0; c < n; c++) u[c] += J[ri + c] * yi;
    }
    return 0;
}
"""

_STEP = r"""
/* ForceTrackingController.step(t, q, qd, F) */
static int ctrl_step(const double *P, double *X, const double *KM, double *MM,
                     double t, const double *q, const double *qd, const double *F,
                     double *tau)
{
    const int n = CTRL_N, rows = CTRL_RW;
    double D[CTRL_N * CTRL_N], h[CTRL_N], p[3], R[9], J[CTRL_KR * CTRL_N], jdqd[CTRL_KR];
    double vel[CTRL_RW], eo[3], V[CTRL_RW], a[CTRL_RW], u[CTRL_N], out[CTRL_N];
    double Xr[3], Xrd[3], Xrdd[3], S[3];
    const double *m = P + CTRL_P_M, *b = P + CTRL_P_B, *k;
    double n0 = P[CTRL_P_DIR], n1 = P[CTRL_P_DIR + 1], n2 = P[CTRL_P_DIR + 2];
    double f, fd, omega, err_prev, law_k, sabs;
    int contact, i, st;

    f = n0 * F[0] + n1 * F[1] + n2 * F[2];
    contact = f > P[CTRL_P_THRESHOLD];
    /* _desired */
    if (model_terms(KM, MM, q, qd, D, h)) return 1;
    if (model_kin(KM, MM, q, qd, p, R, J, jdqd)) return 1;
    la_matvec(J, qd, rows, n, vel);
    S[0] = X[CTRL_X_XMAX];
    S[1] = X[CTRL_X_DETECTED];
    S[2] = X[CTRL_X_T_DETECTED];
    fd = ctrl_fd(P, t, n0 * p[0] + n1 * p[1] + n2 * p[2], contact, S);
#if CTRL_RW == 6
    {
        /* orientation_error(R_d, R) */
        const double *Rd = P + CTRL_P_RD;
        double ex = 0.0, ey = 0.0, ez = 0.0;
        for (i = 0; i < 3; i++) {
            double a0 = R[i], a1 = R[3 + i], a2 = R[6 + i];
            double b0 = Rd[i], b1 = Rd[3 + i], b2 = Rd[6 + i];
            ex += a1 * b2 - a2 * b1;
            ey += a2 * b0 - a0 * b2;
            ez += a0 * b1 - a1 * b0;
        }
        eo[0] = 0.5 * ex; eo[1] = 0.5 * ey; eo[2] = 0.5 * ez;
    }
#else
    eo[0] = X[CTRL_X_EO]; eo[1] = X[CTRL_X_EO + 1]; eo[2] = X[CTRL_X_EO + 2];
#endif
    /* JungLaw.adapt(f, fd, contact) */
    omega = X[CTRL_X_OMEGA];
    err_prev = X[CTRL_X_ERR_PREV];
    law_k = X[CTRL_X_LAW_K];
    {
        double eta = P[CTRL_P_ETA], lb = P[CTRL_P_LAW_B];
        long long kk = (long long)law_k, N = (long long)P[CTRL_P_N];
        if (N == 0) return 4;
        if (kk % N == 0) {
#if CTRL_LITERAL
            if (eta > 0.0 && contact) {
                if (lb == 0.0) return 4;
                omega = omega + eta * err_prev / lb;
            }
            err_prev = fd - f;
#else
            if (eta > 0.0 && contact) {
                if (lb == 0.0) return 4;
                omega = omega + eta * (fd - f) / lb;
            }
#endif
        }
        law_k = law_k + 1.0;
    }
    /* _command: impedance_command, then J u = V - J' q' */
    st = ctrl_reference(P, t, Xr, Xrd, Xrdd);
    if (st) return st;
    k = contact ? P + CTRL_P_KC : P + CTRL_P_K;
    for (i = 0; i < 3; i++) {
        if (m[i] == 0.0) return 4;
        V[i] = Xrdd[i] + (b[i] * (Xrd[i] - vel[i]) + k[i] * (Xr[i] - p[i])) / m[i];
    }
    if (contact) {
        double mf = n0 * n0 * m[0] + n1 * n1 * m[1] + n2 * n2 * m[2];
        double bf = n0 * n0 * b[0] + n1 * n1 * b[1] + n2 * n2 * b[2];
        double ud = n0 * vel[0] + n1 * vel[1] + n2 * vel[2];
        double Vn, s;
        if (mf == 0.0) return 4;
        Vn = (fd - f + bf * (-ud + omega)) / mf;
        s = n0 * V[0] + n1 * V[1] + n2 * V[2];
        V[0] = V[0] - n0 * s + n0 * Vn;
        V[1] = V[1] - n1 * s + n1 * Vn;
        V[2] = V[2] - n2 * s + n2 * Vn;
    } else {
        V[0] += fd * n0 / m[0];
        V[1] += fd * n1 / m[1];
        V[2] += fd * n2 / m[2];
    }
#if CTRL_RW == 6
    for (i = 0; i < 3; i++) {
        if (m[3 + i] == 0.0) return 4;
        V[3 + i] = (k[3 + i] * eo[i] - b[3 + i] * vel[3 + i]) / m[3 + i];
    }
#endif
    for (i = 0; i < rows; i++) a[i] = V[i] - jdqd[i];
    st = ctrl_resolve(P, J, a, qd, u);
    if (st) return st;
#if CTRL_TDC
    {
        /* tdc_torque(D, u, qd, qd_prev, tau_prev, T) */
        double w[CTRL_N];
        double T = P[CTRL_P_T];
        const double *qd_prev = X + CTRL_X_QD_PREV, *tau_prev = X + CTRL_X_TAU_PREV;
        if (T == 0.0) return 4;
        for (i = 0; i < n; i++) w[i] = u[i] - (qd[i] - qd_prev[i]) / T;
        la_matvec(D, w, n, n, out);
        for (i = 0; i < n; i++) out[i] = out[i] + tau_prev[i];
    }
#else
    {
        /* computed_torque(D, h, u, J, F) */
        double F0 = F[0], F1 = F[1], F2 = F[2];
        la_matvec(D, u, n, n, out);
        for (i = 0; i < n; i++)
            out[i] = out[i] + h[i] + (J[i] * F0 + J[n + i] * F1 + J[2 * n + i] * F2);
    }
#endif
    /* math.fsum(tau) finite, without an intermediate overflow: sum |tau| < 1e308 */
    sabs = 0.0;
    for (i = 0; i < n; i++) sabs += fabs(out[i]);
    if (!(sabs < 1e308)) return 3;
    /* the state, as the Python leaves it */
    for (i = 0; i < n; i++) {
        tau[i] = out[i];
        X[CTRL_X_TAU_PREV + i] = out[i];
        X[CTRL_X_QD_PREV + i] = qd[i];
    }
    X[CTRL_X_OMEGA] = omega;
    X[CTRL_X_ERR_PREV] = err_prev;
    X[CTRL_X_LAW_K] = law_k;
    X[CTRL_X_K] = X[CTRL_X_K] + 1.0;
    X[CTRL_X_FD] = fd;
    X[CTRL_X_F_PRESS_MEAS] = f;
    X[CTRL_X_CONTACT] = contact ? 1.0 : 0.0;
    for (i = 0; i < 3; i++) {
        X[CTRL_X_X + i] = p[i];
        X[CTRL_X_XD + i] = vel[i];
        X[CTRL_X_EO + i] = eo[i];
        X[CTRL_X_XR + i] = Xr[i];
    }
    X[CTRL_X_XMAX] = S[0];
    X[CTRL_X_DETECTED] = S[1];
    X[CTRL_X_T_DETECTED] = S[2];
    return 0;
}
"""


def _reference(ref) -> tuple[str, list[float]]:
    from ..controller import ApproachReference, TravelReference, TraverseReference

    kind = type(ref)
    if kind is ApproachReference:
        vals = [*_floats("p0", ref.p0, 3), *_floats("direction", ref.direction, 3)]
        vals += [_float("distance", ref.distance), _float("t_approach", ref.t_approach)]
        return "approach", vals
    if kind is TraverseReference:
        names = ("x0", "y0", "z_start", "z_est", "t_approach", "distance", "duration", "t_move")
        return "traverse", [_float(name, getattr(ref, name)) for name in names]
    if kind is TravelReference:
        names = ("xe_est", "y", "z0", "v", "t_start", "t_blend")
        return "travel", [_float(name, getattr(ref, name)) for name in names]
    raise CompiledUnavailable(
        "the compiled controller covers the references ApproachReference, "
        f"TraverseReference and TravelReference; got {type(ref).__name__}"
    )


def _profile(controller) -> tuple[str, list[float], list[float]]:
    """The fd kind, its parameters and its state (xmax, detected, t_detected)."""
    from ..controller import BurrForceStep, ConstantForce

    prof = controller.fd_profile
    if prof is None:
        return "value", [_float("fd", controller.fd_value)], [-math.inf, 0.0, 0.0]
    if type(prof) is ConstantForce:
        return "constant", [_float("ConstantForce.fd", prof.fd)], [-math.inf, 0.0, 0.0]
    if type(prof) is BurrForceStep:
        vals = [_float(name, getattr(prof, name)) for name in ("f0", "f1", "drop", "t_arm")]
        td = prof.t_detected
        state = [_float("_xmax", prof._xmax), 0.0 if td is None else 1.0]
        state.append(0.0 if td is None else _float("t_detected", td))
        return "burr", vals, state
    raise CompiledUnavailable(
        "the compiled controller covers fd as a float, ConstantForce or BurrForceStep; "
        f"got {type(prof).__name__}"
    )


def c_controller(controller, model) -> CController:
    """The C of ``controller.step`` on the model kernels ``model``.

    Parameters
    ----------
    controller : ForceTrackingController
        After ``reset``: its state now becomes :attr:`CController.X0`.
    model : CKernel
        ``c_kernel(controller.model, "model", (controller._terms, controller._kin))``.

    Returns
    -------
    CController

    Raises
    ------
    CompiledUnavailable
        For a controller, law, fd profile or reference the C does not cover (another
        class, a subclass, another force-axis law), or a model kernel that does not fit.
    """
    from ..controller import ForceTrackingController
    from ..controller.laws import JungLaw

    if type(controller) is not ForceTrackingController:
        raise CompiledUnavailable(
            "the compiled simulator covers fti_analysis.controller.ForceTrackingController; "
            f"got {type(controller).__name__}"
        )
    law = controller.law
    if type(law) is not JungLaw:
        raise CompiledUnavailable(
            "the compiled controller covers the paper's force law (JungLaw, the default); "
            f"got the {getattr(law, 'name', '') or type(law).__name__} law "
            f"({type(law).__name__})"
        )
    n, rows = int(controller.n), int(controller.rows)
    if model.n != n:
        raise CompiledUnavailable(
            f"the controller's model kernel is for {model.n} joints, the controller has {n}"
        )
    if model.rows < rows:
        raise CompiledUnavailable(
            f"the {controller.task} task needs the model's orientation (rows 6); the model "
            f"kernel gives {model.rows} rows"
        )
    if getattr(model, "prefix", "model") != "model":
        raise CompiledUnavailable(f"the controller calls the kernel 'model', got {model.prefix!r}")
    if controller.inner not in ("tdc", "ct") or law.update not in ("literal", "immediate"):
        raise CompiledUnavailable(
            f"the compiled controller covers inner 'tdc'/'ct' and update 'literal'/'immediate'; "
            f"got {controller.inner!r}, {law.update!r}"
        )
    ref_kind, ref_vals = _reference(controller.reference)
    fd_kind, fd_vals, fd_state = _profile(controller)
    Rd = [0.0] * 9 if rows == 3 else _floats("R_d", controller._Rd, 9)
    pent = [
        ("T", 1), ("dir", 3), ("threshold", 1), ("damping", 1), ("null_damping", 1),
        ("m", rows), ("b", rows), ("k", rows), ("kc", rows), ("rd", 9),
        ("eta", 1), ("law_b", 1), ("N", 1), ("fd", len(fd_vals)), ("ref", len(ref_vals)),
    ]  # fmt: skip
    poff, _ = _layout(pent)
    P = [_float("T", controller.T), *_floats("direction", controller.direction, 3)]
    P += [_float("contact_threshold", controller.contact_threshold)]
    P += [_float("damping", controller.damping), _float("null_damping", controller.null_damping)]
    for name in ("_m", "_b", "_k", "_kc"):
        P += _floats(f"the impedance's {name[1:]}", getattr(controller, name), rows)
    P += Rd
    P += [_float("eta", law.eta), _float("the law's b", law.b), _count("the law's N", law.N)]
    P += fd_vals + ref_vals
    xent = [
        ("tau_prev", n), ("qd_prev", n), ("omega", 1), ("err_prev", 1), ("law_k", 1),
        ("k", 1), ("fd", 1), ("f_press_meas", 1), ("contact", 1), ("x", 3), ("xd", 3),
        ("eo", 3), ("xr", 3), ("xmax", 1), ("detected", 1), ("t_detected", 1),
    ]  # fmt: skip
    xoff, _ = _layout(xent)
    X0 = [
        *_floats("tau_prev", controller._tau_prev, n),
        *_floats("qd_prev", controller._qd_prev, n),
    ]
    X0 += [_float("omega", law.omega), _float("err_prev", law.err_prev), _count("law.k", law.k)]
    X0 += [_count("k", controller.k), _float("fd", controller.fd)]
    X0 += [_float("f_press_meas", controller.f_press_meas), 1.0 if controller.contact else 0.0]
    X0 += _floats("x", controller.x, 3) + _floats("xd", controller.xd, 3)
    X0 += _floats("eo", controller.eo, 3) + [0.0, 0.0, 0.0] + fd_state
    if n == rows:
        resolve = _RESOLVE_SQUARE6 if rows == 6 else _RESOLVE_SQUARE3
    else:
        resolve = _RESOLVE_REDUNDANT
    head = ["#include <math.h>", "", "/* ---- the controller (fti_analysis/sim/_cctrl.py) ---- */"]
    head += [
        f"#define CTRL_N {n}",
        f"#define CTRL_RW {rows}",
        f"#define CTRL_KR {model.rows}",
        f"#define CTRL_TDC {1 if controller.inner == 'tdc' else 0}",
        f"#define CTRL_LITERAL {1 if law.update == 'literal' else 0}",
    ]
    head += [f"#define CTRL_P_{name.upper()} {i}" for name, i in poff.items()]
    head += [f"#define CTRL_X_{name.upper()} {i}" for name, i in xoff.items()]
    source = "\n".join(head) + "\n" + _MINJERK + _REF[ref_kind] + _FD[fd_kind] + resolve + _STEP
    if ref_kind == "travel":
        source = source.replace(_MINJERK, "")
    return CController(
        source=source,
        P=tuple(P),
        X0=tuple(X0),
        offsets=xoff,
        n=n,
        p_offsets=poff,
        profile=fd_kind,
    )
