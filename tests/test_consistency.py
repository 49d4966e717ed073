"""The symbolic layer and the numeric layer describe the same loop.

`fti_analysis.derivation` derives the quasi-polynomial (28) with sympy; `fti_analysis.stability`
finds its roots numerically from its own closed form.  These tests tie the two together so that
neither can drift without the other noticing.
"""

import numpy as np
import pytest
import sympy as sp

from fti_analysis import derivation
from fti_analysis.paper.parameters import DESIGN_POINTS
from fti_analysis.stability import quasipolynomial_roots, taylor_eta_bound


def _derived_quasi_polynomial():
    expr = derivation.quasi_polynomial()
    names = {str(sym): sym for sym in expr.free_symbols}
    args = [names[n] for n in ("s", "eta", "m", "b", "k_e", "lambda")]
    return sp.lambdify(args, expr, modules="numpy")


@pytest.mark.parametrize("name", ["fig3", "fig8", "fig11_12"])
@pytest.mark.parametrize("eta", [0.05, 0.3])
def test_numeric_roots_of_28_are_zeros_of_the_derived_quasi_polynomial(name, eta):
    point = DESIGN_POINTS[name]
    ke = point.ke[0]
    f = _derived_quasi_polynomial()
    res = quasipolynomial_roots(eta, point.m, point.b, ke, point.lam)
    assert res.count == res.roots.size > 0
    s = res.roots
    # relative residual against the size of the terms: (ms^2+bs+ke)(1+|e^{-lam s}|) + ke*eta
    scale = np.abs(point.m * s**2 + point.b * s + ke) * (1 + np.abs(np.exp(-point.lam * s)))
    scale += ke * eta
    residual = np.abs(f(s, eta, point.m, point.b, ke, point.lam)) / scale
    assert residual.max() < 1e-9


def test_derived_bound_expression_equals_numeric_taylor_bound():
    expr = derivation.eta_bound_expr()
    names = {str(sym): sym for sym in expr.free_symbols}
    f = sp.lambdify([names["m"], names["b"], names["lambda"]], expr)
    for point in DESIGN_POINTS.values():
        assert (
            abs(f(point.m, point.b, point.lam) - taylor_eta_bound(point.m, point.b, point.lam))
            < 1e-14
        )
