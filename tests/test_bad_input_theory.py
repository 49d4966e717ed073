"""Bad input to the theory modules (issue 17): a correct number or an error naming the parameter.

Each case was a reproducer: a hang, a wrong number, NaN, a generic crash or a complex
value silently cut to its real part.  Numbers are checked against an independent
computation (exact rationals, python-control's c2d, the robot loop's own eigenvalues).
"""

import math
import time
import warnings
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from fti_analysis import closed_loop as cl
from fti_analysis.routh import routh_array, routh_conditions, routh_count, routh_table
from fti_analysis.stability import (
    closed_loop_poles,
    exact_eta_bound,
    spectral_radius,
    stable_periods,
    taylor_eta_bound,
)

# --------------------------------------------------------------------------- closed loop


@pytest.fixture(scope="module")
def lin8():
    return cl.linearize(cl.operating_point("fig8"))


class _Counting:
    """``lin`` with a budget of spectral-radius calls: a stalled bisection fails, not hangs."""

    def __init__(self, lin, budget=2000):
        self.lin, self.calls, self.budget = lin, 0, budget

    def spectral_radius(self, eta=None):
        self.calls += 1
        if self.calls > self.budget:
            raise RuntimeError("closed_loop_eta_bound does not terminate")
        return self.lin.spectral_radius(eta)


def _rho(lin, eta):
    """Spectral radius of the one-λ map, built here from the Jacobians."""
    n = lin.point.n_lam
    M = np.linalg.matrix_power(lin.A1, n - 1) @ (lin.A0 + eta * lin.dA0)
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def _first_crossing(lin, lo, hi, rtol=1e-13):
    """Bisection on _rho between a stable lo and an unstable hi."""
    assert _rho(lin, lo) < 1.0 <= _rho(lin, hi)
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _rho(lin, mid) < 1.0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.fixture(scope="module")
def eta8(lin8):
    # stable on a fine grid below 0.78, unstable at 0.79: the first crossing is in between
    assert all(_rho(lin8, e) < 1.0 for e in np.linspace(1e-4, 0.78, 200))
    return _first_crossing(lin8, 0.78, 0.79)


@pytest.mark.parametrize("rtol", [1e-16, 1e-300])
def test_eta_bound_with_rtol_below_one_ulp_terminates(lin8, eta8, rtol):
    # was: the bisection stalled at one ulp (hi - lo > rtol * hi forever)
    counted = _Counting(lin8)
    t0 = time.perf_counter()
    got = cl.closed_loop_eta_bound(counted, rtol=rtol)
    assert time.perf_counter() - t0 < 1.0
    assert counted.calls < 600  # scan (13 + 400 at most) + ~55 bisection steps
    ref = cl.closed_loop_eta_bound(lin8, rtol=1e-12)
    assert got == pytest.approx(ref, rel=1e-12)
    assert got == pytest.approx(eta8, rel=1e-12)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1e-9, 1.0, 2.0])
def test_eta_bound_rejects_bad_rtol_naming_it(lin8, bad):
    with pytest.raises(ValueError, match="rtol"):
        cl.closed_loop_eta_bound(lin8, rtol=bad)


@pytest.mark.parametrize("eta_max", [1e6, 10.0, 2.0, 0.79])
def test_eta_bound_does_not_depend_on_eta_max(lin8, eta8, eta_max):
    # was: eta_max = 1e6 put the first probe (1e-6 eta_max = 1.0) beyond eta* = 0.782
    # and returned 0.0, "unstable for every eta"
    got = cl.closed_loop_eta_bound(lin8, eta_max=eta_max, rtol=1e-10)
    assert got == pytest.approx(eta8, rel=2e-10)
    assert round(got, 3) == 0.782


def test_eta_bound_below_eta_star_is_inf_and_default_unchanged(lin8, eta8):
    assert cl.closed_loop_eta_bound(lin8, eta_max=0.5) == math.inf
    assert cl.closed_loop_eta_bound(lin8) == pytest.approx(eta8, rel=1e-6)


# --------------------------------------------------------------------------- Taylor bound


def _taylor_exact(m, b, lam):
    """bλ/(bλ + m) in exact rationals, rounded once."""
    m, b, lam = Fraction(m), Fraction(b), Fraction(lam)
    return float(b * lam / (b * lam + m))


@pytest.mark.parametrize(
    ("m", "b", "lam"),
    [
        (1.0, 600.0, 0.005),  # Fig. 3: 0.75
        (1.0, 1e200, 1e200),  # b λ overflows: was inf/inf = NaN, is 1.0
        (1e300, 1e-300, 1e-300),  # true value 1e-900 is below the smallest float: 0.0
        (1e300, 1e300, 1e-300),  # 1e-300, a tiny positive number
        (1e300, 1e-300, 1e300),  # m/b overflows on the way: still 1e-300
        (1e-300, 1e300, 1e300),  # 1.0
        (1.0, 1e-200, 1e-200),  # b λ underflows: 1e-400 -> 0.0
        (1e-320, 1e-160, 1e-160),  # subnormal m
    ],
)
def test_taylor_bound_is_finite_and_correctly_rounded_at_extremes(m, b, lam):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = taylor_eta_bound(m, b, lam)
    assert isinstance(got, float) and 0.0 <= got <= 1.0
    assert got == pytest.approx(_taylor_exact(m, b, lam), rel=4e-16, abs=0.0)


def test_taylor_bound_extreme_values_exactly():
    assert taylor_eta_bound(1.0, 1e200, 1e200) == 1.0
    assert taylor_eta_bound(1.0, 600.0, 0.005) == 0.75
    assert taylor_eta_bound(1e300, 1e-300, 1e-300) == 0.0  # 1e-900 rounds to 0
    assert 0.0 < taylor_eta_bound(1e300, 1e300, 1e-300) == pytest.approx(1e-300, rel=1e-15)
    arr = taylor_eta_bound(np.array([1.0, 1.0, 1e300]), np.array([600.0, 1e200, 1.0]), 0.005)
    assert not np.any(np.isnan(arr))
    assert arr.tolist() == [0.75, 1.0, pytest.approx(5e-303, rel=1e-15)]


# --------------------------------------------------------------------------- complex input


@pytest.mark.parametrize(
    "bad",
    [
        np.array([1 + 2j]),  # was [0.75] with a ComplexWarning
        np.array([1 + 0j]),  # a complex dtype, even with zero imaginary part
        1 + 2j,
        np.complex128(1.0),
        [1.0, 2j],
        np.array([None]),
        np.array([1.0, None], dtype=object),
        None,
        [None],
        np.array([True]),
        ["1.0"],
    ],
)
def test_non_real_input_is_a_type_error_naming_the_parameter(bad):
    with pytest.raises(TypeError, match="^m must be"):
        taylor_eta_bound(bad, 600.0, 0.005)
    with pytest.raises(TypeError, match="^ke must be"):
        exact_eta_bound(1.0, 600.0, bad, 0.005)
    with pytest.raises(TypeError, match="^eta must be"):
        closed_loop_poles(bad, 1.0, 600.0, 40_000.0, 0.005)
    with pytest.raises(TypeError, match="^lam must be"):
        spectral_radius(0.2, 1.0, 600.0, 40_000.0, bad)


def test_real_arrays_of_every_numeric_dtype_are_still_accepted():
    ref = taylor_eta_bound(1.0, 600.0, 0.005)
    for m in (1, np.int8(1), np.float32(1.0), np.array([1], dtype=np.uint16), [Fraction(1)]):
        assert np.all(taylor_eta_bound(m, 600.0, 0.005) == ref)
    assert taylor_eta_bound(np.array([1.0], dtype=object), 600, 0.005).tolist() == [0.75]


def test_python_int_beyond_float_range_is_a_value_error():
    with pytest.raises(ValueError, match="^b must be finite"):
        taylor_eta_bound(1.0, 10**400, 0.005)


# --------------------------------------------------------------------------- Routh


s = sp.Symbol("s")


@pytest.mark.parametrize(
    "poly",
    [
        [1, float("nan"), 2],  # was a NaN matrix
        [1, np.inf, 2],
        [1, 2, -np.inf],
        s**2 + sp.oo * s + 1,
        sp.Poly([1, sp.nan, 1], s),
    ],
)
def test_routh_rejects_nan_and_infinite_coefficients_naming_poly(poly):
    var = s if isinstance(poly, sp.Basic) else None
    for f in (routh_array, routh_table, routh_conditions, routh_count):
        with pytest.raises(ValueError, match="^poly must have finite coefficients"):
            f(poly, var)


@pytest.mark.parametrize(
    "poly", [[1, 1j, 1], [1, 1 + 0j, 1], [1, np.complex128(2.0), 1], s**2 + sp.I * s + 1]
)
def test_routh_rejects_complex_coefficients_naming_poly(poly):
    # was: routh_array([1, 1j, 1]) returned the array of s^2 + j s + 1
    var = s if isinstance(poly, sp.Basic) else None
    for f in (routh_array, routh_table, routh_conditions, routh_count):
        with pytest.raises(TypeError, match="^poly must have real"):
            f(poly, var)


@pytest.mark.parametrize(
    "poly", [[[1, 2], [3]], [[1, 2], [3, 4]], np.array([[1.0, 2.0], [3.0, 4.0]]), [1, [2], 3]]
)
def test_routh_rejects_nested_input_naming_poly(poly):
    # was: routh_count([[1, 2], [3]]) crashed with an AttributeError
    for f in (routh_array, routh_count):
        with pytest.raises(ValueError, match="^poly must be a flat"):
            f(poly)


def test_routh_still_accepts_numpy_and_symbolic_coefficients():
    a = sp.Symbol("a")
    assert routh_count(np.array([1.0, 3.0, 3.0, 1.0])).lhp == 3  # (s + 1)^3
    assert routh_count([1, np.float64(2.0), np.int64(1)]).lhp == 2  # (s + 1)^2
    assert routh_array([1, a, 1]).tolist() == [[1, 1], [a, 0], [1, 0]]


@pytest.mark.parametrize("poly", [[1, None, 1], [1, True, 1]])
def test_routh_rejects_non_numbers_naming_poly(poly):
    with pytest.raises(TypeError, match="^poly must have real"):
        routh_array(poly)


# --------------------------------------------------------------------------- stable_periods


@pytest.mark.parametrize(
    "bad",
    [(1e-3,), (1e-3, 1e-2, 1e-1), [[1e-4, 1e-2]], 1e-3, (0.0, 1e-2), (1e-4, np.inf)],
)
def test_stable_periods_rejects_a_lam_range_that_is_not_a_positive_pair(bad):
    # was: (1e-3,) crashed with "not enough values to unpack"
    with pytest.raises(ValueError, match="^lam_range must be"):
        stable_periods(0.2, 1.0, 600.0, 40_000.0, lam_range=bad)


def test_stable_periods_rejects_a_decreasing_lam_range():
    with pytest.raises(ValueError, match="^lam_range must be increasing"):
        stable_periods(0.2, 1.0, 600.0, 40_000.0, lam_range=(2e-3, 1e-4))
    sp_ = stable_periods(0.2, 1.0, 600.0, 40_000.0, lam_range=np.array([1e-4, 2e-3]))
    assert sp_.largest == pytest.approx(2e-3)
