"""Errata records: which printed equations are wrong, and that each mismatch is real."""

import cmath
import dataclasses

import pytest
import sympy as sp

from fti_analysis import derivation as d
from fti_analysis.errata import Erratum, check_printed, errata, h, printed_equations

S = d.SYMBOLS
t, s, m, b, ke, lam, eta, k, i = (S[n] for n in ("t", "s", "m", "b", "ke", "lam", "eta", "k", "i"))
Omega, eps, dxe, fd, fe, e = (S[n] for n in ("Omega", "eps", "dxe", "fd", "fe", "e"))


def _by(num, kind=None):
    recs = [r for r in errata() if r.equation == num and (kind is None or r.kind == kind)]
    assert len(recs) == 1, recs
    return recs[0]


def test_errata_equation_numbers_and_kinds():
    got = [(r.equation, r.kind, r.typo_only) for r in errata()]
    assert got == [
        ("(17)", "wrong symbol", True),
        ("(19)", "wrong reference", True),
        ("(19)", "unstated condition", False),
        ("(20)", "missing factor", False),
        ("(22)", "index off by one", False),
        ("(23)", "missing factor", False),
        ("(24)", "notation", True),
        ("(27)", "wrong condition", False),
        ("(29)", "unstated condition", False),
        ("(33)", "notation", True),
        ("(33)", "unstated condition", False),
    ]


def test_non_typo_records_printed_differs_from_derived():
    for rec in errata():
        assert isinstance(rec, Erratum) and rec.explanation and "\n" not in rec.explanation
        assert rec.printed != rec.derived
        both_eqs = isinstance(rec.printed, sp.Equality) and isinstance(rec.derived, sp.Equality)
        if not rec.typo_only and both_eqs:
            assert not d.equivalent(rec.printed, rec.derived)


def test_records_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        errata()[0].equation = "(1)"


def test_eq17_divisor_h_must_be_b_to_give_printed_18():
    p = printed_equations()
    combined = d.residual(d.eq16().equation).subs(Omega(t), p["(17)"].rhs)
    combined = combined.replace(fe, lambda arg: -ke * e(arg))
    assert sp.solve(sp.expand(combined - d.residual(p["(18)"])), h) == [b]


def test_eq20_printed_misses_exactly_ke_minus_one_times_b_omega():
    rec = _by("(20)")
    diff = sp.expand(d.residual(rec.derived) - d.residual(rec.printed))
    assert sp.expand(diff - (ke - 1) * b * Omega(t - lam)) == 0
    # the printed (21) is consistent with the derived (20), not with the printed one
    p21 = printed_equations()["(21)"]
    assert d.equivalent(p21.subs(fe(t), fd(t) - eps(t)), d.eq21().equation)


def test_eq22_printed_drops_last_term():
    rec = _by("(22)")
    for kk in (3, 4, 6):
        printed = rec.printed.rhs.subs(k, kk).doit()
        derived = d.eq22(kk).equation.rhs
        assert sp.expand(derived - printed - eta * eps(t - (kk - 1) * lam)) == 0


def test_eq23_printed_misses_ke_on_dxe_terms():
    rec = _by("(23)")
    diff = sp.expand(d.residual(rec.derived) - d.residual(rec.printed))
    diff = diff.subs(k, 4).doit()
    dxe_terms = m * dxe(t).diff(t, 2) + b * dxe(t).diff(t)
    assert sp.expand(diff - (ke - 1) * dxe_terms) == 0


def test_eq27_printed_condition_admits_a_divergent_case():
    rec = _by("(27)")
    lam_, s_ = 0.5, -1.0 + 0.3j
    printed_holds = rec.printed.subs({lam: lam_, s: s_})
    derived_holds = rec.derived.subs({lam: lam_, s: s_})
    assert printed_holds == sp.S.true and derived_holds == sp.S.false
    ratio = abs(cmath.exp(-lam_ * s_))
    assert ratio > 1  # |terms| = ratio**n grows: the series diverges


def test_eq29_taylor_step_is_not_small_at_the_bound_for_fig3():
    # at eta = bound the cubic has roots +-j*omega with omega^2 = a1/a3 = ke(1-eta)/m
    bound = 0.75
    omega = (40000.0 * (1 - bound) / 1.0) ** 0.5
    lam_omega = 0.005 * omega
    cubic = sp.Poly(d.taylor_polynomial(), s)
    vals = {m: 1.0, b: 600.0, lam: 0.005, ke: 40000.0, eta: bound}
    assert abs(complex(cubic.as_expr().subs(vals).subs(s, 1j * omega))) < 1e-6
    assert 0.45 < lam_omega < 0.55  # "about 0.5": not << 1
    # the library's crossing frequency agrees, and over Fig. 3's k_e range lam*omega is 0.47-0.53
    wc = d.taylor_crossing_frequency()
    assert abs(float(wc.subs({ke: 40000.0, b: 600.0, lam: 0.005, m: 1.0})) - omega) < 1e-9
    lo, hi = (0.005 * float(wc.subs({ke: kv, b: 600.0, lam: 0.005, m: 1.0})) for kv in (35e3, 45e3))
    assert round(lo, 2) == 0.47 and round(hi, 2) == 0.53


def test_eq33_records_value_minus_one_and_missing_stability_condition():
    note = _by("(33)", "notation")
    assert note.printed.rhs == -1 and note.derived.rhs == 0
    cond = _by("(33)", "unstated condition")
    assert set(d.eq32().equation.args) <= set(cond.derived.args)


def test_check_printed_covers_17_to_33():
    checks = check_printed()
    assert [c.equation for c in checks] == [f"({j})" for j in range(17, 34)]
    status = {c.equation: c.status for c in checks}
    assert status["(30)"] == "not in text"
    wrong = {r.equation for r in errata()}
    assert {q for q, st in status.items() if st == "erratum"} == wrong
    assert {"(18)", "(21)", "(25)", "(26)", "(28)", "(31)", "(32)"} == {
        q for q, st in status.items() if st == "matches"
    }


def test_package_level_errata_is_callable_module_and_function():
    import fti_analysis

    assert fti_analysis.errata() == errata()
    assert fti_analysis.errata.errata() == errata()
    assert fti_analysis.errata.Erratum is Erratum


def test_printed_22_fails_the_induction_step_that_the_derived_form_passes():
    from sympy.series.limitseq import difference_delta

    rec = d._recursion()
    tau = sp.expand(t - (k - 1) * lam)
    for form, ok in ((_by("(22)").printed.rhs, False), (d.eq22().equation.rhs, True)):
        step = sp.expand(difference_delta(form, k))
        step = sp.expand(step.subs(Omega(tau), rec(tau) / b))
        assert (step == 0) is ok
