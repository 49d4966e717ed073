"""Small dense linear algebra in plain Python floats, the same on every machine.

The six-axis hot loop solves 6 x 6 systems a hundred thousand times per run.  Done
with ``numpy.linalg`` (LAPACK) and ``@`` (BLAS), the last bits of each result depend
on the OpenBLAS kernel the CPU selects (``OPENBLAS_CORETYPE``), and the joints'
stick/slip friction amplifies those bits into percent-level differences of the
reported metrics.  These routines fix the order of every operation, so that a run
gives the same floats whatever BLAS kernel is loaded (written by hand: numpy and
scipy offer no BLAS-free small solver; measured in ``benchmarks/bench_spread.py``).

Matrices are row-major flat sequences of ``n * n`` floats.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["cholesky", "cho_solve", "cho_inverse", "solve", "matvec"]


def cholesky(D: Sequence[float], n: int) -> list[float]:
    """Lower Cholesky factor ``L`` (row major) of a symmetric positive definite matrix.

    Raises
    ------
    ValueError
        If ``D`` is not positive definite (a non-positive pivot).
    """
    L = [0.0] * (n * n)
    for j in range(n):
        rj = j * n
        s = D[rj + j]
        for k in range(j):
            s -= L[rj + k] * L[rj + k]
        if not s > 0.0:
            raise ValueError(f"matrix is not positive definite (pivot {j}: {s!r})")
        d = math.sqrt(s)  # correctly rounded everywhere (pow is not)
        L[rj + j] = d
        for i in range(j + 1, n):
            ri = i * n
            s = D[ri + j]
            for k in range(j):
                s -= L[ri + k] * L[rj + k]
            L[ri + j] = s / d
    return L


def cho_solve(L: Sequence[float], b: Sequence[float], n: int) -> list[float]:
    """Solve ``L L^T x = b`` with the factor of :func:`cholesky`."""
    y = [0.0] * n
    for i in range(n):
        ri = i * n
        s = b[i]
        for k in range(i):
            s -= L[ri + k] * y[k]
        y[i] = s / L[ri + i]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k * n + i] * x[k]
        x[i] = s / L[i * n + i]
    return x


def cho_inverse(L: Sequence[float], n: int) -> list[float]:
    """The inverse (row major) of ``L L^T`` from the factor of :func:`cholesky`."""
    cols = [cho_solve(L, [1.0 if i == j else 0.0 for i in range(n)], n) for j in range(n)]
    return [cols[j][i] for i in range(n) for j in range(n)]


def solve(M: Sequence[float], b: Sequence[float], n: int) -> list[float]:
    """Solve ``M x = b`` by Gaussian elimination with partial pivoting.

    Raises
    ------
    ZeroDivisionError
        If ``M`` is singular (a zero pivot), as the caller's "singular" signal.
    """
    A = [list(M[i * n : (i + 1) * n]) + [b[i]] for i in range(n)]
    for j in range(n):
        p = max(range(j, n), key=lambda i: abs(A[i][j]))
        if A[p][j] == 0.0:
            raise ZeroDivisionError(f"singular matrix (column {j})")
        if p != j:
            A[j], A[p] = A[p], A[j]
        rj = A[j]
        piv = rj[j]
        for i in range(j + 1, n):
            ri = A[i]
            f = ri[j] / piv
            if f != 0.0:
                for k in range(j + 1, n + 1):
                    ri[k] -= f * rj[k]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        ri = A[i]
        s = ri[n]
        for k in range(i + 1, n):
            s -= ri[k] * x[k]
        x[i] = s / ri[i]
    return x


def matvec(A: Sequence[float], x: Sequence[float], n: int) -> list[float]:
    """``A x`` for a row-major ``n x len(x)`` matrix, summed left to right."""
    m = len(x)
    out = []
    for i in range(n):
        r = i * m
        s = 0.0
        for k in range(m):
            s += A[r + k] * x[k]
        out.append(s)
    return out
