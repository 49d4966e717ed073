"""The derivation of (16)-(33): each step checked against an independent computation."""

import cmath
import math

import numpy as np
import pytest
import sympy as sp

from fti_analysis import derivation as d
from fti_analysis.paper.parameters import DESIGN_POINTS
from fti_analysis.stability import taylor_eta_bound

S = d.SYMBOLS
t, s, m, b, ke, lam, eta, k, i = (S[n] for n in ("t", "s", "m", "b", "ke", "lam", "eta", "k", "i"))
x, xe, dxe, fd, fe, Omega, e, ep, eps, E, fbar = (
    S[n] for n in ("x", "xe", "dxe", "fd", "fe", "Omega", "e", "ep", "eps", "E", "fbar")
)
D1 = lambda f: f(t).diff(t)  # noqa: E731
D2 = lambda f: f(t).diff(t, 2)  # noqa: E731


def _zero(expr):
    return sp.expand(expr) == 0


def test_eq18_is_16_plus_17_with_contact_force():
    expected = (
        m * D2(ep)
        + b * D1(ep)
        + ke * e(t)
        + b * Omega(t - lam)
        + eta * ke * e(t - lam)
        + fd(t)
        + eta * fd(t - lam)
    )
    assert _zero(d.residual(d.eq18().equation) - expected)


def test_eq19_time_varying_stiffness_adds_kdot_term():
    kt = sp.Function("k_e")(t)
    xdot = d.eq19(True).equation[1].rhs
    assert _zero(xdot - (D1(xe) + D1(fe) / kt - fe(t) * kt.diff(t) / kt**2))
    # constant stiffness: the paper's (19)
    assert _zero(d.eq19().equation[2].rhs - (D2(xe) + D2(fe) / ke))


def test_eq20_has_ke_on_b_omega_and_eq21_is_its_epsilon_form():
    res20 = d.residual(d.eq20().equation)
    assert res20.coeff(Omega(t - lam)) == b * ke
    expected21 = (
        m * D2(eps)
        + b * D1(eps)
        + ke * eps(t)
        + ke * b * Omega(t - lam)
        + eta * ke * eps(t - lam)
        - (m * D2(fd) + b * D1(fd) - m * ke * D2(dxe) - b * ke * D1(dxe))
    )
    assert _zero(d.residual(d.eq21().equation) - expected21)


def test_eq22_closed_form_equals_numeric_recursion():
    # run (17) as a sampled recursion with random errors and compare with (22)
    rng = np.random.default_rng(1)
    b_, eta_ = 600.0, 0.2
    errs = rng.normal(size=40)  # errs[j] = eps(j*lam)
    omega = np.zeros(40)  # Omega(j*lam), zero at j = 0
    for j in range(1, 40):
        omega[j] = omega[j - 1] + eta_ * errs[j - 1] / b_
    now = 30  # t = 30*lam
    for kk in range(2, 12):
        rhs = d.eq22(kk).equation.rhs
        vals = {Omega(t - (kk - 1) * lam): omega[now - (kk - 1)]}
        vals.update({eps(t - j * lam): errs[now - j] for j in range(2, kk)})
        value = float(rhs.subs(vals).subs({b: b_, eta: eta_}))
        assert math.isclose(value, b_ * omega[now - 1], rel_tol=1e-12, abs_tol=1e-12)


def test_eq22_symbolic_k_agrees_with_explicit_unrolling():
    sym = d.eq22().equation.rhs
    for kk in range(2, 8):
        assert _zero(sym.subs(k, kk).doit() - d.eq22(kk).equation.rhs)
    with pytest.raises(ValueError, match="k_samples"):
        d.eq22(1)


def test_eq23_sum_runs_from_one_to_k_minus_one_with_ke_on_dxe():
    res = d.residual(d.eq23().equation)
    (total,) = res.atoms(sp.Sum)
    assert total.limits[0][1:] == (1, k - 1)
    assert res.coeff(D2(dxe)) == m * ke and res.coeff(D1(dxe)) == b * ke
    for kk in (3, 5):
        explicit = d.residual(d.eq23(kk).equation)
        assert _zero(res.subs(k, kk).doit() - explicit)


def test_eq24_right_side_is_impedance_of_input():
    eq = d.eq24().equation
    assert _zero(eq.rhs - (m * D2(E) + b * D1(E)))


def test_laplace_rule_agrees_with_sympy_laplace_transform():
    # causal g(t) = t^2 e^{-t} with g(0) = g'(0) = 0, delayed by c
    tt = sp.Symbol("tt", positive=True)
    c = sp.Rational(3, 10)
    g = tt**2 * sp.exp(-tt)
    big_g = sp.laplace_transform(g, tt, s, noconds=True)
    delayed = sp.laplace_transform(
        (tt - c) ** 2 * sp.exp(-(tt - c)) * sp.Heaviside(tt - c), tt, s, noconds=True
    )
    second = sp.laplace_transform(g.diff(tt, 2), tt, s, noconds=True)
    gf = sp.Function("g")
    rule_delay = d.laplace_zero_ic(gf(t - c)).subs(gf(s), big_g)
    rule_second = d.laplace_zero_ic(gf(t).diff(t, 2)).subs(gf(s), big_g)
    assert sp.simplify(rule_delay - delayed) == 0
    assert sp.simplify(rule_second - second) == 0
    with pytest.raises(ValueError, match="linear"):
        d.laplace_zero_ic(eps(t) ** 2)


def test_eq25_ratio_and_eq26_characteristic_equation():
    delays = sp.Sum(sp.exp(-i * lam * s), (i, 1, k - 1))
    den = m * s**2 + b * s + ke + ke * eta * delays
    assert sp.cancel(d.eq25().equation.rhs - (m * s**2 + b * s) / den) == 0
    assert _zero(d.eq26().equation.lhs - den)


def test_eq27_sum_and_convergence_condition_numerically():
    eq = d.eq27()
    q = sp.exp(-lam * s)
    assert sp.cancel(eq.equation.rhs - (1 / (1 - q) - 1)) == 0
    assert eq.conditions[1] == (sp.re(s) > 0)
    lam_ = 0.1
    for s_ in (2 + 3j, 0.05 - 40j):
        partial = sum(cmath.exp(-lam_ * s_ * j) for j in range(1, 20000))
        closed = complex(eq.equation.rhs.subs({lam: lam_, s: s_}))
        assert abs(partial - closed) < 1e-6 * abs(closed)
    # Re s < 0: |e^{-lam s}| > 1 and the terms grow without bound
    assert abs(cmath.exp(-lam_ * (-1 + 2j))) > 1


def test_quasi_polynomial_form_and_zeros_are_poles_of_28():
    z = sp.exp(-lam * s)
    expected = (m * s**2 + b * s + ke) * (1 - z) + ke * eta * z
    qp = d.quasi_polynomial()
    assert _zero(qp - expected)
    char28 = d.eq28().equation.lhs / eps(s)
    vals = {m: 1.0, b: 600.0, ke: 40000.0, lam: 0.005, eta: 0.2}
    for s_ in (1 + 2j, -3 + 50j, 7.0):
        lhs = complex(qp.subs(vals).subs(s, s_))
        rhs = complex((char28 * (1 - z)).subs(vals).subs(s, s_))
        assert abs(lhs - rhs) < 1e-9 * abs(lhs)


def test_eq29_equals_independent_taylor_expansion_and_textbook_cubic():
    cubic = d.taylor_polynomial()
    # independent: multiply (28) by lam*s and substitute exp(-lam s) by its first-order series
    first_order = sp.series(sp.exp(-lam * s), s, 0, 2).removeO()
    z = sp.Symbol("z")
    char_z = (m * s**2 + b * s + ke) * lam * s + ke * eta * lam * s * z / (1 - z)
    indep = sp.cancel(char_z.subs(z, first_order))
    assert _zero(cubic - indep)
    assert _zero(cubic - (lam * m * s**3 + b * lam * s**2 + ke * lam * (1 - eta) * s + ke * eta))


def test_eq30_31_routh_array_of_the_cubic():
    arr = d.eq30().equation
    a3, a2, a1, a0 = lam * m, b * lam, ke * lam * (1 - eta), ke * eta
    assert arr.shape == (4, 2)
    assert sp.cancel(arr[2, 0] - (a2 * a1 - a3 * a0) / a2) == 0
    assert sp.cancel(arr[3, 0] - a0) == 0
    c1, c0 = (rel.lhs for rel in d.eq31().equation)
    eta_r = S["eta_real"]
    paper_c1 = (b * ke * lam**2 * (1 - eta_r) - lam * eta_r * m * ke) / (b * lam)
    assert sp.cancel(c1 - paper_c1) == 0 and sp.cancel(c0 - eta_r * ke) == 0


def test_eq32_bound_is_b_lam_over_b_lam_plus_m_and_matches_taylor_eta_bound():
    sol = d.eq32().equation
    eta_r = S["eta_real"]
    assert (eta_r > 0) in sol.args
    upper = d.eta_bound_expr()
    assert sp.cancel(upper - b * lam / (b * lam + m)) == 0
    f = sp.lambdify((m, b, lam), upper, "numpy")
    for point in DESIGN_POINTS.values():
        assert math.isclose(
            f(point.m, point.b, point.lam), taylor_eta_bound(point.m, point.b, point.lam)
        )
    assert math.isclose(f(1.0, 600.0, 0.005), 0.75)
    assert math.isclose(f(1.0, 440.0, 0.005), 0.6875)
    assert abs(f(1.0, 400.0, 0.005) - 0.667) < 5e-4


@pytest.mark.parametrize("name", sorted(DESIGN_POINTS))
def test_bound_separates_stable_and_unstable_cubic_numerically(name):
    point = DESIGN_POINTS[name]
    bound = taylor_eta_bound(point.m, point.b, point.lam)
    cubic = sp.Poly(d.taylor_polynomial(), s)
    for kval in point.ke:
        for factor, unstable in ((0.99, 0), (1.01, 2)):
            vals = {m: point.m, b: point.b, lam: point.lam, ke: kval, eta: factor * bound}
            roots = np.roots([float(c.subs(vals)) for c in cubic.all_coeffs()])
            assert int(np.sum(roots.real > 0)) == unstable


def test_eq33_final_values_and_conditions():
    eq = d.eq33()
    final_eps, final_diff = eq.equation
    assert final_eps.rhs == 0 and final_diff.rhs == -1
    assert eq.conditions[0] == sp.Eq(E(s), 1 / s)
    assert eq.conditions[1] == d.eq32().equation
    # numeric check of the step response's final value: s*eps(s) at small s
    ratio = (m * s**2 + b * s) * (1 - sp.exp(-lam * s)) / d.quasi_polynomial()
    vals = {m: 1.0, b: 600.0, ke: 40000.0, lam: 0.005, eta: 0.2}
    assert abs(complex(ratio.subs(vals).subs(s, 1e-6))) < 1e-6


def test_steps_render_deterministic_latex():
    steps = d.derivation_steps()
    assert [st.label for st in steps][-4:] == ["(30)", "(31)", "(32)", "(33)"]
    first = [st._repr_latex_() for st in steps]
    assert first == [st._repr_latex_() for st in d.derivation_steps()]
    assert all(st.label in text for st, text in zip(steps, first, strict=True))


def test_equivalent_up_to_constant_factor():
    assert d.equivalent(sp.Eq(ke * e(t), ke * fd(t)), sp.Eq(e(t), fd(t)))
    assert not d.equivalent(sp.Eq(e(t), fd(t)), sp.Eq(e(t), 2 * fd(t)))


def test_derivation_checks_raise_even_under_python_O():
    # The derivation's internal checks are explicit raises, not asserts stripped by -O.
    import subprocess
    import sys

    code = (
        "from fti_analysis.derivation import require\n"
        "try:\n    require(1 == 2, '1 == 2', 'detail')\n"
        "except RuntimeError as e:\n    print('raised:', e)\n"
    )
    out = subprocess.run([sys.executable, "-O", "-c", code], capture_output=True, text=True)
    assert "raised:" in out.stdout and "1 == 2" in out.stdout and "'detail'" in out.stdout
