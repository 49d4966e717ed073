"""Routh-Hurwitz routine: textbook symbolic arrays, degenerate cases, and root counts vs numpy."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fti_analysis.routh import (
    EPSILON,
    routh_array,
    routh_conditions,
    routh_count,
    routh_rhp_count,
    routh_table,
)

s = sp.Symbol("s")


def _counts(poly, var=None):
    count = routh_count(poly, var)
    return (count.rhp, count.imaginary_axis, count.lhp)


def test_cubic_conditions_are_textbook_a2a1_gt_a3a0():
    a3, a2, a1, a0 = sp.symbols("a3 a2 a1 a0", positive=True)
    conds = routh_conditions(a3 * s**3 + a2 * s**2 + a1 * s + a0, s)
    # a3 > 0, a2 > 0, a0 > 0 are already true for positive symbols
    assert conds[0] == sp.S.true and conds[1] == sp.S.true and conds[3] == sp.S.true
    # the remaining one is (a2 a1 - a3 a0)/a2 > 0, i.e. a2 a1 > a3 a0
    assert sp.cancel(conds[2].lhs * a2 - (a2 * a1 - a3 * a0)) == 0
    assert conds[2].subs({a3: 1, a2: 2, a1: 3, a0: 5}) == sp.S.true  # 6 > 5
    assert conds[2].subs({a3: 1, a2: 2, a1: 3, a0: 7}) == sp.S.false  # 6 < 7


def test_quartic_array_matches_hand_formulas():
    a4, a3, a2, a1, a0 = sp.symbols("a4 a3 a2 a1 a0")
    arr = routh_array(a4 * s**4 + a3 * s**3 + a2 * s**2 + a1 * s + a0, s)
    b1 = (a3 * a2 - a4 * a1) / a3
    c1 = (b1 * a1 - a3 * a0) / b1
    expected = [[a4, a2, a0], [a3, a1, 0], [b1, a0, 0], [c1, 0, 0], [a0, 0, 0]]
    assert arr.shape == (5, 3)
    for row in range(5):
        for col in range(3):
            assert sp.cancel(arr[row, col] - expected[row][col]) == 0


def test_zero_in_first_column_uses_epsilon_and_counts_two_rhp_roots():
    # s^4 + s^3 + 2s^2 + 2s + 1: row s^2 starts with 0 -> epsilon
    table = routh_table([1, 1, 2, 2, 1])
    assert table.epsilon_rows == (2,)
    col = table.first_column
    assert col[2] == EPSILON
    assert sp.cancel(col[3] - (2 - 1 / EPSILON)) == 0  # -> -oo as eps -> 0+
    assert _counts([1, 1, 2, 2, 1]) == (2, 0, 2)
    assert routh_rhp_count([1, 1, 2, 2, 1]) == 2
    roots = np.roots([1, 1, 2, 2, 1])
    assert int(np.sum(roots.real > 0)) == 2
    # as conditions: the zero entry is not > 0, and 2 - 1/eps is negative
    assert routh_conditions([1, 1, 2, 2, 1], s) == [True, True, False, False, True]


def test_two_all_zero_rows_use_auxiliary_polynomials():
    # s^5 + 2s^4 + 2s^3 + 4s^2 + s + 2 = (s + 2)(s^2 + 1)^2
    table = routh_table([1, 2, 2, 4, 1, 2])
    assert [row for row, _ in table.auxiliary] == [2, 4]
    assert sp.expand(table.auxiliary[0][1] - 2 * (s**2 + 1) ** 2) == 0
    assert sp.expand(table.auxiliary[1][1] - 2 * (s**2 + 1)) == 0
    count = routh_count([1, 2, 2, 4, 1, 2])
    assert (count.rhp, count.imaginary_axis, count.lhp) == (0, 4, 1)


def test_pure_imaginary_roots_of_cubic():
    # s^3 + s^2 + s + 1 = (s + 1)(s^2 + 1)
    table = routh_table(s**3 + s**2 + s + 1, s)
    assert table.auxiliary == ((2, s**2 + 1),)
    assert list(table.array[2, :]) == [2, 0]  # derivative of s^2 + 1
    assert _counts(s**3 + s**2 + s + 1, s) == (0, 2, 1)
    assert sp.S.false in routh_conditions(s**3 + s**2 + s + 1, s)


@pytest.mark.parametrize(
    ("coeffs", "expected"),
    [
        ([1, 0, 4], (0, 2, 0)),  # +-2j
        ([1, 0, 0, 1], (2, 0, 1)),  # s^3 + 1: -1, 0.5 +- 0.87j
        ([1, 0, 0, 0, 1], (2, 0, 2)),  # s^4 + 1: all-zero row then epsilon
        ([1, 1, 0, 0], (0, 2, 1)),  # s^2 (s + 1): double root at 0
        ([1, 4, -7, -10], (1, 0, 2)),  # (s - 2)(s + 1)(s + 5)
        ([1, 0, -1], (1, 0, 1)),  # +-1: symmetric pair off the axis
        ([1, 0, 2, 0, 1], (0, 4, 0)),  # (s^2 + 1)^2
        ([1, -1, 2], (2, 0, 0)),
    ],
)
def test_degenerate_and_plain_counts(coeffs, expected):
    assert _counts(coeffs) == expected


def test_epsilon_method_miscount_is_corrected_by_symmetric_factor():
    # roots +-j hide behind a zero pivot: no all-zero row appears, and the plain
    # epsilon method counts 5 sign changes for a polynomial with 3 RHP roots
    coeffs = [3, -3, -1, -3, -3, -1, 1, -1]
    table = routh_table(coeffs)
    assert table.epsilon_rows and not table.auxiliary
    assert table.sign_changes() == 5
    roots = np.roots(coeffs)
    tol = 1e-6
    assert int(np.sum(roots.real > tol)) == 3 and int(np.sum(abs(roots.real) <= tol)) == 2
    assert _counts(coeffs) == (3, 2, 2)


def test_floats_are_converted_exactly():
    assert routh_rhp_count([1.0, 0.5, -0.25]) == 1
    assert _counts([2.0, 3.0, 1.0]) == (0, 0, 2)


def test_bad_input_raises_clear_errors():
    with pytest.raises(TypeError, match="poly"):
        routh_array(sp.exp(s) + 1, s)
    with pytest.raises(ValueError, match="degree"):
        routh_array([3])
    with pytest.raises(TypeError, match="s must be given"):
        routh_array(s**2 + 1)
    a = sp.Symbol("a")
    with pytest.raises(TypeError, match="numeric"):
        routh_count(s**2 + a * s + 1, s)


# --- property tests against numpy -----------------------------------------------------------
def _np_counts(coeffs):
    roots = np.roots(np.asarray(coeffs, dtype=float))
    scale = np.maximum(1.0, np.abs(roots))
    tol = 1e-4 * scale
    pos = int(np.sum(roots.real > tol))
    neg = int(np.sum(roots.real < -tol))
    return pos, len(roots) - pos - neg, neg


def _check_against_numpy(coeffs):
    count = routh_count(coeffs)
    pos, near, neg = _np_counts(coeffs)
    degree = len(coeffs) - 1
    assert count.rhp + count.imaginary_axis + count.lhp == degree
    if near == 0:
        # strict comparison: no root within the tolerance of the imaginary axis
        assert (count.rhp, count.imaginary_axis, count.lhp) == (pos, 0, neg)
    else:
        # near-axis roots counted separately: each must be on the axis or on the side found
        assert count.rhp >= pos and count.lhp >= neg and count.imaginary_axis <= near
    return count


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.integers(-4, 4), min_size=2, max_size=8).filter(lambda c: c[0] != 0),
)
def test_routh_count_matches_numpy_roots_for_random_integer_polynomials(coeffs):
    _check_against_numpy(coeffs)


# Factors with known root locations: (coefficients, rhp, imaginary axis, lhp)
_FACTORS = [
    ([1, 0], 0, 1, 0),  # s
    ([1, 1], 0, 0, 1),  # s + 1
    ([1, -1], 1, 0, 0),  # s - 1
    ([1, 2], 0, 0, 1),
    ([1, 0, 1], 0, 2, 0),  # s^2 + 1
    ([1, 0, 4], 0, 2, 0),  # s^2 + 4
    ([1, 0, -1], 1, 0, 1),  # s^2 - 1
    ([1, 1, 1], 0, 0, 2),
    ([1, -1, 1], 2, 0, 0),
    ([1, 0, 0, 0, 1], 2, 0, 2),  # s^4 + 1
]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(range(len(_FACTORS))), min_size=1, max_size=4))
def test_routh_count_exact_on_products_of_degenerate_factors(picks):
    poly = np.array([1.0])
    expected = np.zeros(3, dtype=int)
    for j in picks:
        coeffs, *counts = _FACTORS[j]
        poly = np.polymul(poly, coeffs)
        expected += counts
    coeffs = [int(c) for c in poly]
    count = _check_against_numpy(coeffs)
    assert (count.rhp, count.imaginary_axis, count.lhp) == tuple(int(c) for c in expected)


def test_conditions_normalise_negative_leading_coefficient():
    # -(s + 1)(s + 2) has the same roots as (s + 1)(s + 2): Hurwitz
    assert routh_conditions([-1, -3, -2], s) == [True, True, True]
    assert routh_conditions([-1, 3, -2], s) != [True, True, True]  # roots 1, 2


def test_decimal_floats_become_their_rationals():
    table = routh_table([1.0, 0.1, 0.3])
    assert table.first_column == [1, sp.Rational(1, 10), sp.Rational(3, 10)]
