"""The Taylor bound (32): the paper's printed numbers, broadcasting, and bad input."""

import math

import numpy as np
import pytest

from fti_analysis.stability import taylor_eta_bound


@pytest.mark.parametrize(
    ("b", "expected", "places"),
    [(600.0, 0.75, 1e-12), (440.0, 0.6875, 1e-12), (400.0, 0.667, 5e-4)],
)
def test_taylor_bound_reproduces_paper_values(b, expected, places):
    # Sec. VII: 0.75 = (600*0.005)/(600*0.005+1), 0.6875 (b=440), 0.67 (b=400)
    assert abs(taylor_eta_bound(1.0, b, 0.005) - expected) < places


def test_taylor_bound_broadcasts_and_stays_below_one():
    b = np.array([[100.0], [1000.0]])
    lam = np.array([0.001, 0.01, 0.1])
    eta = taylor_eta_bound(1.0, b, lam)
    assert eta.shape == (2, 3)
    assert np.all((eta > 0) & (eta < 1))
    assert math.isclose(eta[1, 2], 100.0 / 101.0)


@pytest.mark.parametrize("param", ["m", "b", "lam"])
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_taylor_bound_rejects_bad_input_naming_parameter(param, bad):
    kwargs = {"m": 1.0, "b": 600.0, "lam": 0.005, param: bad}
    with pytest.raises(ValueError, match=param):
        taylor_eta_bound(**kwargs)
