"""Errata of Eqs. (17)-(33): the printed equations in sympy, checked against the derivation.

:func:`printed_equations` holds each equation as the paper prints it (as far as
the text shows it; the Routh array (30) is not in the text).  :func:`errata`
compares them with :mod:`fti_analysis.derivation` and returns a record for every
mismatch, each one found by a sympy comparison that is recomputed on every call
(a record whose mismatch disappeared would raise).  :func:`check_printed` lists
every printed equation with its verdict, for the notebook.

The module itself is callable: ``fti_analysis.errata()`` is ``errata.errata()``,
so the package-level name works whether it resolves to the module or the function.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any

import sympy as sp

from . import derivation as d
from .derivation import require

__all__ = [
    "Erratum",
    "Check",
    "printed_equations",
    "errata",
    "check_printed",
    "errata_markdown",
]


_S = d.SYMBOLS
t, s, m, b, ke, lam, eta, k, i, n = (
    _S[name] for name in ("t", "s", "m", "b", "ke", "lam", "eta", "k", "i", "n")
)
eta_real = _S["eta_real"]
x, xe, dxe, fd, fe, Omega, e, ep, eps, E = (
    _S[name] for name in ("x", "xe", "dxe", "fd", "fe", "Omega", "e", "ep", "eps", "E")
)
#: the symbol printed in (17) where b is meant
h = sp.Symbol("h")


@dataclass(frozen=True)
class Erratum:
    """One mismatch between a printed equation and its derivation.

    Attributes
    ----------
    equation : str
        The equation number, e.g. ``"(20)"``.
    kind : str
        "wrong symbol", "wrong reference", "missing factor", "index off by one",
        "wrong condition", "unstated condition" or "notation".
    printed : sympy object or str
        What the paper prints (a reference as text).
    derived : sympy object or str
        What the derivation gives.
    explanation : str
        One line: what is wrong.
    typo_only : bool
        True for a misprint that changes nothing mathematically (the intended
        reading is unambiguous and the paper's later equations use it).
    """

    equation: str
    kind: str
    printed: Any
    derived: Any
    explanation: str
    typo_only: bool

    def _repr_latex_(self) -> str:
        def tex(obj: Any) -> str:
            return rf"\text{{{obj}}}" if isinstance(obj, str) else sp.latex(obj)

        return (
            rf"$\displaystyle \text{{{self.equation} printed: }} {tex(self.printed)}"
            rf"\\ \text{{derived: }} {tex(self.derived)}$"
        )


@dataclass(frozen=True)
class Check:
    """Verdict on one printed equation.

    Attributes
    ----------
    equation : str
        Equation number.
    status : str
        "matches", "erratum" or "not in text".
    detail : str
        How it was compared.
    """

    equation: str
    status: str
    detail: str


def _sum(expr: sp.Expr, lo: Any, hi: Any) -> sp.Sum:
    return sp.Sum(expr, (i, lo, hi))


@cache
def printed_equations() -> dict[str, Any]:
    """The paper's equations (17)-(33) transcribed as printed.

    Ellipses "a_p + ... + a_q" are written as sums over the printed index range.
    Conditions printed in the text are included under keys such as
    ``"(27) condition"``.

    Returns
    -------
    dict
        Equation label -> sympy object (``Eq``, tuple of ``Eq``, relational).

    Examples
    --------
    >>> printed_equations()["(17)"].rhs.has(h)
    True
    """
    dd = {
        "(17)": sp.Eq(Omega(t), Omega(t - lam) + eta * (fd(t - lam) - fe(t - lam)) / h),
        "(18)": sp.Eq(
            m * ep(t).diff(t, 2)
            + b * ep(t).diff(t)
            + ke * e(t)
            + b * Omega(t - lam)
            + eta * ke * e(t - lam),
            -(fd(t) + eta * fd(t - lam)),
        ),
        "(19)": (
            sp.Eq(x(t), xe(t) + fe(t) / ke),
            sp.Eq(x(t).diff(t), xe(t).diff(t) + fe(t).diff(t) / ke),
            sp.Eq(x(t).diff(t, 2), xe(t).diff(t, 2) + fe(t).diff(t, 2) / ke),
        ),
        "(20)": sp.Eq(
            m * (fd(t).diff(t, 2) - fe(t).diff(t, 2))
            + b * (fd(t).diff(t) - fe(t).diff(t))
            + b * Omega(t - lam)
            + ke * (fd(t) - fe(t)),
            m * fd(t).diff(t, 2)
            + b * fd(t).diff(t)
            - m * ke * dxe(t).diff(t, 2)
            - b * ke * dxe(t).diff(t)
            - eta * ke * (fd(t - lam) - fe(t - lam)),
        ),
        "(21)": sp.Eq(
            m * eps(t).diff(t, 2)
            + b * eps(t).diff(t)
            + ke * (eps(t) + b * Omega(t - lam) + eta * eps(t - lam)),
            m * fd(t).diff(t, 2)
            + b * fd(t).diff(t)
            - m * ke * dxe(t).diff(t, 2)
            - b * ke * dxe(t).diff(t),
        ),
        # "bΩ(t-(k-1)λ) + ηε(t-(k-2)λ) + ... + ηε(t-2λ)"
        "(22)": sp.Eq(
            b * Omega(t - lam),
            b * Omega(t - (k - 1) * lam) + eta * _sum(eps(t - i * lam), 2, k - 2),
        ),
        "(23)": sp.Eq(
            m * eps(t).diff(t, 2)
            + b * eps(t).diff(t)
            + ke * eps(t)
            + eta * ke * _sum(eps(t - i * lam), 1, k - 1),
            m * fd(t).diff(t, 2) + b * fd(t).diff(t) - m * dxe(t).diff(t, 2) - b * dxe(t).diff(t),
        ),
        # the right side is printed with the output's symbol ϵ
        "(24)": sp.Eq(
            m * eps(t).diff(t, 2)
            + b * eps(t).diff(t)
            + ke * eps(t)
            + eta * ke * _sum(eps(t - i * lam), 1, k - 1),
            m * eps(t).diff(t, 2) + b * eps(t).diff(t),
        ),
        "(25)": sp.Eq(
            eps(s) / E(s),
            (m * s**2 + b * s)
            / (m * s**2 + b * s + ke + ke * eta * _sum(sp.exp(-i * lam * s), 1, k - 1)),
        ),
        "(26)": sp.Eq(m * s**2 + b * s + ke + ke * eta * _sum(sp.exp(-i * lam * s), 1, k - 1), 0),
        "(27)": sp.Eq(sp.Sum(sp.exp(-lam * s * n), (n, 1, sp.oo)), 1 / (1 - sp.exp(-lam * s)) - 1),
        # "If |e^{-λs}| ≠ 1 where 0 < λ < 1"
        "(27) condition": sp.And(sp.Ne(sp.Abs(sp.exp(-lam * s)), 1), lam < 1),
        "(28)": sp.Eq(
            (m * s**2 + b * s + ke + ke * eta * (sp.exp(-lam * s) / (1 - sp.exp(-lam * s))))
            * eps(s),
            0,
        ),
        # "When the sampling is fast where λ << 1"
        "(29) condition": lam < 1,
        "(29)": sp.Eq(lam * m * s**3 + b * lam * s**2 + ke * lam * (1 - eta) * s + ke * eta, 0),
        "(31)": (
            (b * ke * lam**2 * (1 - eta_real) - lam * eta_real * m * ke) / (b * lam) > 0,
            eta_real * ke > 0,
        ),
        "(32)": sp.And(0 < eta_real, eta_real < b * lam / (b * lam + m)),
        # "E_ss(s) = lim_{s→0} s(ϵ(s) - 𝓔(s)) = -1 when ... 𝓔(s) = 1/s"
        "(33)": sp.Eq(sp.Limit(s * (eps(s) - E(s)), s, 0, dir="+-"), -1),
        "(33) condition": sp.Eq(E(s), 1 / s),
    }
    return dd


# --- comparisons ----------------------------------------------------------------------------
def _same_for_k(printed: sp.Eq, derived_at: Callable[[int], sp.Eq], ks=range(3, 8)) -> bool:
    """Printed equation with symbolic k against the explicit derivation for each k in ks."""
    for kk in ks:
        p = printed.subs(k, kk).doit()
        if not d.equivalent(p, derived_at(kk)):
            return False
    return True


def _rhs_equal(a: sp.Expr, c: sp.Expr) -> bool:
    return sp.cancel(sp.together(a - c)) == 0


def _bound(rel: sp.Basic) -> sp.Expr:
    return next(a.rhs for a in rel.args if isinstance(a, sp.StrictLessThan) and a.rhs != 0)


@cache
def _comparisons() -> dict[str, bool]:
    """Label -> whether the printed equation agrees with the derivation."""
    p = printed_equations()
    out: dict[str, bool] = {}
    out["(17)"] = d.equivalent(p["(17)"], d.eq17().equation)
    out["(18)"] = d.equivalent(p["(18)"], d.eq18().equation)
    out["(19)"] = all(d.equivalent(a, c) for a, c in zip(p["(19)"], d.eq19().equation, strict=True))
    out["(19) time-varying k_e"] = all(
        d.equivalent(a, c) for a, c in zip(p["(19)"], d.eq19(True).equation, strict=True)
    )
    out["(20)"] = d.equivalent(p["(20)"], d.eq20().equation)
    out["(21)"] = d.equivalent(p["(21)"], d.eq21().equation)
    out["(22)"] = _same_for_k(p["(22)"], lambda kk: d.eq22(kk).equation)
    out["(23)"] = _same_for_k(p["(23)"], lambda kk: d.eq23(kk).equation)
    out["(24)"] = _same_for_k(p["(24)"], lambda kk: d.eq24(kk).equation)
    out["(25)"] = _rhs_equal(p["(25)"].rhs, d.eq25().equation.rhs)
    out["(26)"] = d.equivalent(p["(26)"], d.eq26().equation)
    out["(27)"] = _rhs_equal(p["(27)"].rhs, d.eq27().equation.rhs)
    out["(27) condition"] = p["(27) condition"] == d.eq27().conditions[0]
    out["(28)"] = _rhs_equal(p["(28)"].lhs, d.eq28().equation.lhs)
    out["(29)"] = d.equivalent(p["(29)"], d.eq29().equation)
    out["(29) condition"] = p["(29) condition"] == d.eq29().conditions[0]
    c1, c0 = (rel.lhs for rel in p["(31)"])
    dc1, dc0 = (rel.lhs for rel in d.eq31().equation)
    out["(31)"] = _rhs_equal(c1, dc1) and _rhs_equal(c0, dc0)
    out["(32)"] = _rhs_equal(_bound(p["(32)"]), _bound(d.eq32().equation)) and (
        (eta_real > 0) in d.eq32().equation.args
    )
    out["(33)"] = p["(33)"].rhs == d.eq33().equation[1].rhs
    out["(33) steady-state error"] = p["(33)"].rhs == d.eq33().equation[0].rhs
    out["(33) condition"] = p["(33) condition"] == sp.And(*d.eq33().conditions)
    return out


def _require_mismatch(key: str) -> None:
    if _comparisons()[key]:  # pragma: no cover - would mean the erratum is gone
        raise AssertionError(f"printed {key} now agrees with the derivation")


@cache
def errata() -> tuple[Erratum, ...]:
    """Every mismatch between the printed equations (17)-(33) and the derivation.

    Returns
    -------
    tuple of Erratum
        In equation order; see the module docstring for how each is checked.

    Examples
    --------
    >>> [r.equation for r in errata() if not r.typo_only]
    ['(19)', '(20)', '(22)', '(23)', '(27)', '(29)', '(33)']
    """
    p = printed_equations()
    recs: list[Erratum] = []

    # (17): divisor h.  Only h = b turns (16)+(17) into the printed (18).
    _require_mismatch("(17)")
    combined = d.residual(d.eq16().equation).subs(Omega(t), p["(17)"].rhs)
    combined = combined.replace(fe, lambda arg: -ke * e(arg))
    sol_h = sp.solve(sp.expand(combined - d.residual(p["(18)"])), h)
    require(sol_h == [b], "sol_h == [b]", sol_h)
    recs.append(
        Erratum(
            "(17)",
            "wrong symbol",
            p["(17)"],
            d.eq17().equation,
            "the update is divided by h, which is undefined there (h is the Coriolis/gravity "
            "vector of (2)); only h = b gives the paper's (18)",
            True,
        )
    )
    # (19): reference in the text, and the constant-stiffness assumption
    require(_comparisons()["(19)"], '_comparisons()["(19)"]')
    recs.append(
        Erratum(
            "(19)",
            "wrong reference",
            "Substituting x, x', x'' into (19)",
            "Substituting x, x', x'' into (18)",
            "(20) follows by substituting (19) into (18) (with e = x_e - x, e' = e + dx_e); "
            "(19) is the substitution itself",
            True,
        )
    )
    _require_mismatch("(19) time-varying k_e")
    recs.append(
        Erratum(
            "(19)",
            "unstated condition",
            p["(19)"][1],
            d.eq19(True).equation[1],
            "the derivatives of x = x_e + f_e/k_e hold only for constant k_e; the paper's own "
            "stiffness profiles (49)-(52) vary in time, adding -f_e k_e'/k_e^2 etc.",
            False,
        )
    )
    # (20): missing k_e on bΩ(t-λ)
    _require_mismatch("(20)")
    require(_comparisons()["(21)"], '_comparisons()["(21)"]')
    recs.append(
        Erratum(
            "(20)",
            "missing factor",
            p["(20)"],
            d.eq20().equation,
            "b*Omega(t - lam) lacks the factor k_e that every other term got when (18) was "
            "multiplied by k_e; (21) has it",
            False,
        )
    )
    # (22): off by one
    _require_mismatch("(22)")
    recs.append(
        Erratum(
            "(22)",
            "index off by one",
            p["(22)"],
            d.eq22().equation,
            "unrolling (17) down to Omega(t - (k-1)lam) adds eta*eps(t - (k-1)lam), not "
            "eps(t - (k-2)lam), as the last term (e.g. k = 3 drops eta*eps(t - 2lam)); (23) "
            "uses the right range",
            False,
        )
    )
    # (23): missing k_e on δx_e terms
    _require_mismatch("(23)")
    recs.append(
        Erratum(
            "(23)",
            "missing factor",
            p["(23)"],
            d.eq23().equation,
            "the dx_e terms lose the factor k_e they carry in (21); (24)'s fbar_e = k_e dx_e "
            "needs it",
            False,
        )
    )
    # (24): output symbol on the right
    _require_mismatch("(24)")
    recs.append(
        Erratum(
            "(24)",
            "notation",
            p["(24)"],
            d.eq24().equation,
            "the right side must be the input E = f_d - fbar_e (named varepsilon in the text, "
            "script E in (25)), not the output eps = f_d - f_e, which would cancel",
            True,
        )
    )
    # (27): convergence condition
    for key in ("(25)", "(26)", "(27)", "(28)"):
        require(_comparisons()[key], "_comparisons()[key]", key)
    _require_mismatch("(27) condition")
    recs.append(
        Erratum(
            "(27)",
            "wrong condition",
            p["(27) condition"],
            sp.And(*d.eq27().conditions),
            "the geometric series converges iff |exp(-lam s)| < 1, i.e. Re s > 0 for any lam > 0; "
            "'!= 1' admits Re s < 0 where it diverges, and 0 < lam < 1 is irrelevant (lam is in "
            "seconds)",
            False,
        )
    )
    # (29): validity of the Taylor step
    require(_comparisons()["(29)"], '_comparisons()["(29)"]')
    _require_mismatch("(29) condition")
    recs.append(
        Erratum(
            "(29)",
            "unstated condition",
            p["(29) condition"],
            d.eq29().conditions[0],
            "exp(-lam s) ~ 1 - lam s needs |lam s| << 1 at the roots that decide stability, not "
            "lam << 1 (a time); at the bound (32) the cubic's imaginary roots have "
            "lam*omega = lam*sqrt(k_e/(b lam + m)), 0.47-0.53 for Fig. 3",
            False,
        )
    )
    # (33): what the -1 is, and when the final-value theorem applies
    require(
        _comparisons()["(31)"] and _comparisons()["(32)"] and _comparisons()["(33)"],
        '_comparisons()["(31)"] and _comparisons()["(32)"] and _comparisons()["(33)"]',
    )
    _require_mismatch("(33) steady-state error")
    recs.append(
        Erratum(
            "(33)",
            "notation",
            sp.Eq(sp.Symbol("E_ss"), p["(33)"].rhs),
            d.eq33().equation[0],
            "the -1 is right but is the final value of eps - E (output minus input), written "
            "E_ss(s) though it does not depend on s; the force error itself, lim s eps(s), is 0",
            True,
        )
    )
    _require_mismatch("(33) condition")
    recs.append(
        Erratum(
            "(33)",
            "unstated condition",
            p["(33) condition"],
            sp.And(*d.eq33().conditions),
            "the final-value theorem needs s*eps(s) analytic in Re s >= 0, i.e. all zeros of the "
            "quasi-polynomial in Re s < 0 (for the Taylor cubic: (32)); the paper states only the "
            "step input",
            False,
        )
    )
    return tuple(recs)


def check_printed() -> list[Check]:
    """Verdict on every printed equation (17)-(33): matches, erratum, or not in the text.

    Returns
    -------
    list of Check
        One entry per equation number, in order.

    Examples
    --------
    >>> [c.equation for c in check_printed() if c.status == "matches"]
    ['(18)', '(21)', '(25)', '(26)', '(28)', '(31)', '(32)']
    """
    wrong = {r.equation for r in errata()}
    comp = _comparisons()
    how = {
        "(17)": "residuals of printed and derived law",
        "(18)": "residual of (16)+(17) with f_e = -k_e e",
        "(19)": "x solved from f_e = k_e(x - x_e) and differentiated",
        "(20)": "(19) into (18), times k_e",
        "(21)": "(20) in eps = f_d - f_e",
        "(22)": "printed sum vs explicit unrolling, k = 3..7",
        "(23)": "printed vs derived, k = 3..7",
        "(24)": "printed vs derived, k = 3..7",
        "(25)": "Laplace transform of (24)",
        "(26)": "denominator of (25)",
        "(27)": "geometric series and its convergence region",
        "(28)": "(27) into (26)",
        "(29)": "Taylor step exp(-lam s) ~ 1 - lam s in (28)",
        "(30)": "the array is not reproduced in the text; derived with routh_array",
        "(31)": "first column of the derived Routh array",
        "(32)": "reduce_inequalities on (31)",
        "(33)": "limits s -> 0 of the derived ratio with a step input",
    }
    out = []
    for num in range(17, 34):
        label = f"({num})"
        if label == "(30)":
            out.append(Check(label, "not in text", how[label]))
            continue
        require(label in comp, "label in comp")
        status = "erratum" if label in wrong else "matches"
        out.append(Check(label, status, how[label]))
    return out


def errata_markdown() -> str:
    """The errata as a Markdown table: equation, kind, typo only, explanation.

    Returns
    -------
    str
        A Markdown table, one row per record of :func:`errata`.

    Examples
    --------
    >>> errata_markdown().splitlines()[0]
    '| Eq. | kind | typo only | what is wrong |'
    """
    rows = ["| Eq. | kind | typo only | what is wrong |", "|---|---|---|---|"]
    for rec in errata():
        text = rec.explanation.replace("|", "\\|")
        rows.append(
            f"| {rec.equation} | {rec.kind} | {'yes' if rec.typo_only else 'no'} | {text} |"
        )
    return "\n".join(rows)


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`errata`."""

    def __call__(self) -> tuple[Erratum, ...]:
        return errata()


sys.modules[__name__].__class__ = _CallableModule
