"""The compiled simulator's controller and linear algebra (sim._cctrl, sim._clinalg) against
the Python, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fti_analysis import _smalllinalg as sl
from fti_analysis.sim._cbuild import build_library
from fti_analysis.sim._clinalg import LINALG_C

# ---------------------------------------------------------------- the linear algebra

_LA_WRAP = """
int la_t_cholesky(const double *D, int n, double *L) { return la_cholesky(D, n, L); }
int la_t_cho_solve(const double *L, const double *b, int n, double *x)
{ return la_cho_solve(L, b, n, x); }
int la_t_cho_inverse(const double *L, int n, double *A) { return la_cho_inverse(L, n, A); }
int la_t_solve(const double *M, const double *b, int n, double *x)
{ return la_solve(M, b, n, x); }
int la_t_matvec(const double *A, const double *x, int n, int m, double *out)
{ return la_matvec(A, x, n, m, out); }
int la_t_matmul(const double *A, const double *B, int n, int k, int m, double *out)
{ return la_matmul(A, B, n, k, m, out); }
int la_t_dot(const double *x, const double *y, int n, double *out)
{ return la_dot(x, y, n, out); }
int la_t_inv3(const double *A, double *out) { return la_inv3(A, out); }
int la_t_solve3(const double *A, const double *v, double *x) { return la_solve3(A, v, x); }
int la_t_solve_closed(const double *M, const double *b, int n, double *x)
{ return la_solve_closed(M, b, n, x); }
"""


@pytest.fixture(scope="module")
def la():
    cdef = " ".join(_LA_WRAP.split())
    cdef = ";\n".join(d.split("{")[0].strip() for d in cdef.split("}") if d.strip()) + ";"
    ffi, lib, _ = build_library(LINALG_C + _LA_WRAP, cdef, "test-cctrl-la")
    return ffi, lib


def _bits(x) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(-1).view(np.uint64)


def _same(a, b) -> bool:
    return np.array_equal(_bits(a), _bits(b))


class _C:
    """Call one la_t_ function on numpy copies; (status, outputs)."""

    def __init__(self, la):
        self.ffi, self.lib = la

    def buf(self, a):
        return self.ffi.from_buffer("double[]", a)

    def __call__(self, name, ins, ints, outs):
        arrs = [np.array(v, dtype=float).reshape(-1) for v in ins]
        res = [np.full(m, np.nan) for m in outs]
        args = [self.buf(a) for a in arrs] + list(ints) + [self.buf(r) for r in res]
        st = getattr(self.lib, "la_t_" + name)(*args)
        return st, res


def _spd(rng, n):
    B = rng.standard_normal((n, n))
    return (B @ B.T + 0.1 * np.eye(n)).reshape(-1).tolist()


def _general(rng, n, kind):
    if kind == "normal":
        return rng.standard_normal(n * n).tolist()
    if kind == "ints":  # ties of |pivot|, exact zeros (the f != 0 skip), -0.0
        A = rng.integers(-2, 3, n * n).astype(float)
        A[rng.random(n * n) < 0.2] = -0.0
        return A.tolist()
    raise AssertionError(kind)


def test_cholesky_family(la):
    c = _C(la)
    rng = np.random.default_rng(32)
    checked = raised = 0
    cases = [_spd(rng, n) for n in range(1, 8) for _ in range(40)]
    cases += [rng.standard_normal(n * n).tolist() for n in range(1, 8) for _ in range(20)]
    cases += [[0.0] * 9, [-0.0] * 4, [math.nan] * 4, [4.0, 2.0, 2.0, 1.0], [1.0, 0.0, 0.0, -0.0]]
    for D in cases:
        n = math.isqrt(len(D))
        st, (L,) = c("cholesky", [D], [n], [n * n])
        try:
            ref = sl.cholesky(D, n)
        except ValueError:
            assert st != 0
            raised += 1
            continue
        assert st == 0 and _same(L, ref)
        b = rng.standard_normal(n).tolist()
        st, (x,) = c("cho_solve", [ref, b], [n], [n])
        assert st == 0 and _same(x, sl.cho_solve(ref, b, n))
        st, (A,) = c("cho_inverse", [ref], [n], [n * n])
        assert st == 0 and _same(A, sl.cho_inverse(ref, n))
        checked += 1
    assert checked > 280 and raised > 50
    # a zero diagonal entry of L: ZeroDivisionError in Python, nonzero in C
    Lz = [1.0, 0.0, 0.5, 0.0]
    with pytest.raises(ZeroDivisionError):
        sl.cho_solve(Lz, [1.0, 1.0], 2)
    assert c("cho_solve", [Lz, [1.0, 1.0]], [2], [2])[0] != 0
    assert c("cho_inverse", [Lz], [2], [4])[0] != 0


def test_solve(la):
    c = _C(la)
    rng = np.random.default_rng(7)
    checked = raised = 0
    for n in range(1, 8):
        for kind in ("normal", "ints"):
            for _ in range(60):
                M = _general(rng, n, kind)
                b = _general(rng, 1, kind) * n if n == 1 else rng.standard_normal(n).tolist()
                st, (x,) = c("solve", [M, b], [n], [n])
                try:
                    ref = sl.solve(M, b, n)
                except ZeroDivisionError:
                    assert st != 0
                    raised += 1
                    continue
                assert st == 0 and _same(x, ref), (M, b)
                checked += 1
    # singular; a NaN pivot; the f == 0.0 skip (-0.0 - (0.0 * -1.0) would be 0.0; 0.0 * inf NaN)
    for M, b in (
        ([0.0, 1.0, 0.0, 1.0], [1.0, 1.0]),
        ([1.0, 2.0, 2.0, 4.0], [1.0, 1.0]),
        ([-0.0], [1.0]),
        ([math.nan, 1.0, 0.0, 0.0], [1.0, 1.0]),
        ([2.0, 1.0, 0.0, 1.0], [-1.0, -0.0]),
        ([1.0, math.inf, 0.0, 1.0], [1.0, 1.0]),
    ):
        n = len(b)
        st, (x,) = c("solve", [M, b], [n], [n])
        try:
            ref = sl.solve(M, b, n)
        except ZeroDivisionError:
            assert st != 0
        else:
            assert st == 0 and _same(x, ref)
    assert checked > 600 and raised > 30


def test_products(la):
    c = _C(la)
    rng = np.random.default_rng(3)
    for _ in range(100):
        n, k, m = (int(v) for v in rng.integers(1, 8, 3))
        A = rng.standard_normal(n * k).tolist()
        B = rng.standard_normal(k * m).tolist()
        x = rng.standard_normal(k).tolist()
        st, (o,) = c("matvec", [A, x], [n, k], [n])
        assert st == 0 and _same(o, sl.matvec(A, x, n))
        st, (o,) = c("matmul", [A, B], [n, k, m], [n * m])
        assert st == 0 and _same(o, sl.matmul(A, B, n, k, m))
        st, (o,) = c("dot", [x, x[::-1]], [k], [1])
        assert st == 0 and _same(o, [sl.dot(x, x[::-1])])


def test_closed_forms(la):
    c = _C(la)
    rng = np.random.default_rng(11)
    raised = 0
    for i in range(600):
        n = 1 + i % 3
        M = _general(rng, n, "ints" if i % 2 else "normal")
        b = rng.standard_normal(n).tolist()
        if n == 3:
            st, (o,) = c("inv3", [M], [], [9])
            try:
                ref = sl.inv3(M)
            except ZeroDivisionError:
                assert st != 0
            else:
                assert st == 0 and _same(o, ref)
            st, (o,) = c("solve3", [M, b], [], [3])
            try:
                ref = sl.solve3(M, b)
            except ZeroDivisionError:
                assert st != 0
            else:
                assert st == 0 and _same(o, ref)
        st, (o,) = c("solve_closed", [M, b], [n], [n])
        try:
            ref = sl.solve_closed(M, b, n)
        except ZeroDivisionError:
            assert st != 0
            raised += 1
        else:
            assert st == 0 and _same(o, ref)
    assert raised > 20
    with pytest.raises(ValueError):
        sl.solve_closed([1.0] * 16, [1.0] * 4, 4)
    assert c("solve_closed", [[1.0] * 16, [1.0] * 4], [4], [4])[0] != 0
