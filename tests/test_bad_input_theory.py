"""Bad input to the theory modules (issue 17): a correct number or an error naming the parameter.

Each case was a reproducer: a hang, a wrong number, NaN, a generic crash or a complex
value silently cut to its real part.  Numbers are checked against an independent
computation (exact rationals, python-control's c2d, the robot loop's own eigenvalues).
"""

import math
import time

import numpy as np
import pytest

from fti_analysis import closed_loop as cl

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
