"""The compiled simulator's small dense linear algebra: C twins of :mod:`fti_analysis._smalllinalg`.

:data:`LINALG_C` is C99 text (to be concatenated once into the compiled simulator's
translation unit and built by :func:`fti_analysis.sim._cbuild.build_library`) with one
``static`` function per routine of :mod:`fti_analysis._smalllinalg`, the same operations
in the same order, so that under :data:`~fti_analysis.sim._cbuild.SIM_CFLAGS` each gives
the Python's floats bit for bit.  Written by hand: no library translates this Python to C
bit for bit (an operation reordered, fused or simplified changes the last bits).

Conventions (every function): matrices are row-major flat arrays; the result goes to
the last pointer argument(s); the return value is 0 on success and nonzero exactly where
the Python raises:

* ``la_cholesky``: 1 at a pivot that is not ``> 0.0`` (the Python's ValueError, NaN
  included);
* ``la_cho_solve`` / ``la_cho_inverse``: 1 at a zero diagonal entry of ``L`` (the
  Python's ZeroDivisionError; a factor from ``la_cholesky`` has none);
* ``la_solve``: 1 at a zero pivot (the Python's ZeroDivisionError "singular matrix");
* ``la_inv3`` / ``la_solve3``: 1 at a zero determinant;
* ``la_solve_closed``: 1 at a zero ``M[0]`` (n = 1) or determinant (n = 2, 3), 2 for
  ``n`` not in 1..3 (the Python's ValueError);
* ``la_matvec``, ``la_matmul``, ``la_dot``: always 0.

A nonzero status leaves the output partly written.  Inputs and outputs may be the same
array only where a function says so.  No function keeps state (no static data).

The functions (C)::

    static int la_cholesky(const double *D, int n, double *L);          /* L: n*n */
    static int la_cho_solve(const double *L, const double *b, int n, double *x);
    static int la_cho_inverse(const double *L, int n, double *A);       /* A: n*n */
    static int la_solve(const double *M, const double *b, int n, double *x);
    static int la_matvec(const double *A, const double *x, int n, int m, double *out);
    static int la_matmul(const double *A, const double *B, int n, int k, int m,
                         double *out);                                  /* out: n*m */
    static int la_dot(const double *x, const double *y, int n, double *out);
    static int la_inv3(const double *A, double *out);                   /* out: 9 */
    static int la_solve3(const double *A, const double *v, double *x);  /* x: 3 */
    static int la_solve_closed(const double *M, const double *b, int n, double *x);

``la_matvec(A, x, n, m, out)`` is ``matvec(A, x, n)`` with ``m = len(x)``;
``la_dot(x, y, n, out)`` is ``dot`` of two n-vectors.
"""

from __future__ import annotations

__all__ = ["LINALG_C"]

#: The C text (see the module's notes).
LINALG_C = r"""
#include <math.h>

/* ---- fti_analysis._smalllinalg in C (fti_analysis/sim/_clinalg.py) ---- */

/* cholesky(D, n): the lower factor, row major; 1 where Python raises ValueError */
static int la_cholesky(const double *D, int n, double *L)
{
    int i, j, k;
    for (i = 0; i < n * n; i++) L[i] = 0.0;
    for (j = 0; j < n; j++) {
        int rj = j * n;
        double s = D[rj + j];
        double d;
        for (k = 0; k < j; k++) s -= L[rj + k] * L[rj + k];
        if (!(s > 0.0)) return 1;
        d = sqrt(s);
        L[rj + j] = d;
        for (i = j + 1; i < n; i++) {
            int ri = i * n;
            s = D[ri + j];
            for (k = 0; k < j; k++) s -= L[ri + k] * L[rj + k];
            L[ri + j] = s / d;
        }
    }
    return 0;
}

/* cho_solve(L, b, n); x may be b (y is kept in x: x[i] is read before it is written) */
static int la_cho_solve(const double *L, const double *b, int n, double *x)
{
    int i, k;
    for (i = 0; i < n; i++) {
        int ri = i * n;
        double s = b[i];
        double d = L[ri + i];
        for (k = 0; k < i; k++) s -= L[ri + k] * x[k];
        if (d == 0.0) return 1;
        x[i] = s / d;
    }
    for (i = n - 1; i >= 0; i--) {
        double s = x[i];
        double d = L[i * n + i];
        for (k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
        if (d == 0.0) return 1;
        x[i] = s / d;
    }
    return 0;
}

/* cho_inverse(L, n): A[i][j] = (column j of the inverse)[i] */
static int la_cho_inverse(const double *L, int n, double *A)
{
    int i, j;
    double e[n > 0 ? n : 1];
    for (j = 0; j < n; j++) {
        for (i = 0; i < n; i++) e[i] = (i == j) ? 1.0 : 0.0;
        if (la_cho_solve(L, e, n, e)) return 1;
        for (i = 0; i < n; i++) A[i * n + j] = e[i];
    }
    return 0;
}

/* solve(M, b, n): Gaussian elimination, the first largest |pivot|, rows swapped */
static int la_solve(const double *M, const double *b, int n, double *x)
{
    int i, j, k;
    int w = n + 1;
    double A[n > 0 ? n * (n + 1) : 1];
    double *row[n > 0 ? n : 1];
    for (i = 0; i < n; i++) {
        for (k = 0; k < n; k++) A[i * w + k] = M[i * n + k];
        A[i * w + n] = b[i];
        row[i] = A + i * w;
    }
    for (j = 0; j < n; j++) {
        int p = j;
        double best = fabs(row[j][j]);
        double *rj;
        double piv;
        for (i = j + 1; i < n; i++) {
            double v = fabs(row[i][j]);
            if (v > best) {  /* max(): a later key replaces only when strictly greater */
                best = v;
                p = i;
            }
        }
        if (row[p][j] == 0.0) return 1;
        if (p != j) {
            double *tmp = row[j];
            row[j] = row[p];
            row[p] = tmp;
        }
        rj = row[j];
        piv = rj[j];
        for (i = j + 1; i < n; i++) {
            double *ri = row[i];
            double f = ri[j] / piv;
            if (f != 0.0) {
                for (k = j + 1; k < n + 1; k++) ri[k] -= f * rj[k];
            }
        }
    }
    for (i = n - 1; i >= 0; i--) {
        double *ri = row[i];
        double s = ri[n];
        for (k = i + 1; k < n; k++) s -= ri[k] * x[k];
        x[i] = s / ri[i];  /* ri[i] is a pivot, checked nonzero */
    }
    return 0;
}

/* matvec(A, x, n) with m = len(x): out (n) = A x, each entry summed from 0.0 */
static int la_matvec(const double *A, const double *x, int n, int m, double *out)
{
    int i, k;
    for (i = 0; i < n; i++) {
        int r = i * m;
        double s = 0.0;
        for (k = 0; k < m; k++) s += A[r + k] * x[k];
        out[i] = s;
    }
    return 0;
}

/* matmul(A, B, n, k, m): out (n x m) = A (n x k) B (k x m) */
static int la_matmul(const double *A, const double *B, int n, int k, int m, double *out)
{
    int i, j, p;
    for (i = 0; i < n; i++) {
        int r = i * k;
        for (j = 0; j < m; j++) {
            double s = 0.0;
            for (p = 0; p < k; p++) s += A[r + p] * B[p * m + j];
            out[i * m + j] = s;
        }
    }
    return 0;
}

/* dot(x, y) of two n-vectors, summed from 0.0 */
static int la_dot(const double *x, const double *y, int n, double *out)
{
    int i;
    double s = 0.0;
    for (i = 0; i < n; i++) s += x[i] * y[i];
    *out = s;
    return 0;
}

/* inv3(A): the adjugate over the determinant; 1 where Python divides by zero */
static int la_inv3(const double *A, double *out)
{
    double a = A[0], b = A[1], c = A[2], d = A[3], e = A[4], f = A[5];
    double g = A[6], h = A[7], i = A[8];
    double c1 = e * i - f * h;
    double c2 = f * g - d * i;
    double c3 = d * h - e * g;
    double det = a * c1 + b * c2 + c * c3;
    double s;
    if (det == 0.0) return 1;
    s = 1.0 / det;
    out[0] = c1 * s;
    out[1] = (c * h - b * i) * s;
    out[2] = (b * f - c * e) * s;
    out[3] = c2 * s;
    out[4] = (a * i - c * g) * s;
    out[5] = (c * d - a * f) * s;
    out[6] = c3 * s;
    out[7] = (b * g - a * h) * s;
    out[8] = (a * e - b * d) * s;
    return 0;
}

/* solve3(A, v); x may be v */
static int la_solve3(const double *A, const double *v, double *x)
{
    double m[9];
    double v1 = v[0], v2 = v[1], v3 = v[2];
    if (la_inv3(A, m)) return 1;
    x[0] = m[0] * v1 + m[1] * v2 + m[2] * v3;
    x[1] = m[3] * v1 + m[4] * v2 + m[5] * v3;
    x[2] = m[6] * v1 + m[7] * v2 + m[8] * v3;
    return 0;
}

/* solve_closed(M, b, n) for n <= 3; x may be b */
static int la_solve_closed(const double *M, const double *b, int n, double *x)
{
    if (n == 1) {
        if (M[0] == 0.0) return 1;
        x[0] = b[0] / M[0];
        return 0;
    }
    if (n == 2) {
        double a = M[0], c = M[1], d = M[2], e = M[3];
        double det = a * e - c * d;
        double b0 = b[0], b1 = b[1];
        if (det == 0.0) return 1;
        x[0] = (e * b0 - c * b1) / det;
        x[1] = (a * b1 - d * b0) / det;
        return 0;
    }
    if (n == 3) return la_solve3(M, b, x);
    return 2;
}
"""
