"""Machine-checked derivation of Eqs. (16)-(33): the adaptive loop, its delay series and stability.

Every function derives its equation from the previous ones with sympy operations
(substitution, differentiation, expansion, unrolling of a recursion, summation,
Laplace transformation, series, Routh array, inequality solving, limits); no
result is typed in.  The printed equations are transcribed separately in
:mod:`fti_analysis.errata`, which compares them with these.

Signals are undefined functions of time; a delayed signal is the same function
at a shifted argument, e.g. ``epsilon(t - lam)``.  The Laplace transform maps
``g^{(n)}(t - c)`` to ``s**n * exp(-c*s) * g(s)`` (zero initial conditions and
``g(t) = 0`` for ``t < 0``), the same function symbol evaluated at ``s``.

Each step returns a :class:`DerivedEquation` (label, sympy object, conditions,
note) that renders as LaTeX in a notebook.  :func:`derivation_steps` returns all
of them in order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from typing import Any

import sympy as sp
from sympy.series.limitseq import difference_delta

from .routh import routh_array, routh_conditions

__all__ = [
    "SYMBOLS",
    "DerivedEquation",
    "laplace_zero_ic",
    "residual",
    "equivalent",
    "eq14",
    "eq16",
    "eq17",
    "eq18",
    "eq19",
    "eq20",
    "eq21",
    "eq22",
    "eq23",
    "eq24",
    "eq25",
    "eq26",
    "eq27",
    "eq28",
    "eq29",
    "eq30",
    "eq31",
    "eq32",
    "eq33",
    "quasi_polynomial",
    "taylor_polynomial",
    "eta_bound_expr",
    "taylor_crossing_frequency",
    "derivation_steps",
    "require",
]


def require(condition: object, what: str, *detail: object) -> None:
    """Raise if a step of the derivation does not check out (never stripped by ``-O``).

    The checks of this module and of :mod:`fti_analysis.errata` are explicit raises,
    not ``assert`` statements, so that ``python -O`` runs them too.

    Parameters
    ----------
    condition : object
        Truthy when the step checks out.
    what : str
        The condition as written, for the message.
    *detail : object
        At most one object shown (``repr``) after ``what``.

    Raises
    ------
    RuntimeError
        If ``condition`` is falsy: ``"fti_analysis.derivation: derivation check failed:
        <what> (<detail>)"``.

    Examples
    --------
    >>> require(1 + 1 == 2, "1 + 1 == 2")
    >>> require(1 == 2, "1 == 2", "detail")
    Traceback (most recent call last):
    ...
    RuntimeError: fti_analysis.derivation: derivation check failed: 1 == 2 ('detail')
    """
    if not condition:
        extra = f" ({detail[0]!r})" if detail else ""
        raise RuntimeError(f"{__name__}: derivation check failed: {what}{extra}")


# --- Symbols, declared once ---------------------------------------------------------------
t = sp.Symbol("t", real=True)
s = sp.Symbol("s")
m, b, ke, lam, eta = sp.symbols("m b k_e lambda eta", positive=True)
#: η without a sign assumption, so that solving (31) yields both ends of (32)
eta_real = sp.Symbol("eta", real=True)
#: number of samples in the unrolled series (22)-(26); summation indices
k = sp.Symbol("k", integer=True, positive=True)
i = sp.Symbol("i", integer=True, positive=True)
n = sp.Symbol("n", integer=True, positive=True)
#: real and imaginary parts of s, for the convergence condition of (27)
sigma, omega_ = sp.symbols("sigma omega", real=True)

# Signals (undefined functions of t; the same symbol at s is the transform)
x = sp.Function("x")
xe = sp.Function("x_e")
dxe = sp.Function(r"\delta x_e")
fd = sp.Function("f_d")
fe = sp.Function("f_e")
Omega = sp.Function(r"\Omega")
e = sp.Function("e")
ep = sp.Function("e'")
eps = sp.Function(r"\epsilon")
fbar = sp.Function(r"\bar{f}_e")
E = sp.Function(r"\mathcal{E}")

#: The symbols and signal functions used throughout, by the paper's names.
SYMBOLS: dict[str, Any] = {
    "t": t,
    "s": s,
    "m": m,
    "b": b,
    "ke": ke,
    "lam": lam,
    "eta": eta,
    "eta_real": eta_real,
    "k": k,
    "i": i,
    "n": n,
    "sigma": sigma,
    "omega": omega_,
    "x": x,
    "xe": xe,
    "dxe": dxe,
    "fd": fd,
    "fe": fe,
    "Omega": Omega,
    "e": e,
    "ep": ep,
    "eps": eps,
    "fbar": fbar,
    "E": E,
}


@dataclass(frozen=True)
class DerivedEquation:
    """One derived step of Sections IV-V.

    Attributes
    ----------
    label : str
        The paper's equation number, e.g. ``"(18)"``.
    equation : sympy object or tuple of them
        The derived equation(s): ``Eq``, a relational, an ``ImmutableMatrix``.
    conditions : tuple
        Sympy relationals (or booleans) under which the step holds.
    note : str
        One line on how it was derived.
    """

    label: str
    equation: Any
    conditions: tuple = field(default=())
    note: str = ""

    def latex(self) -> str:
        """LaTeX of the equation(s), separated by ``\\quad``, without delimiters."""
        parts = self.equation if isinstance(self.equation, tuple) else (self.equation,)
        return r",\quad ".join(sp.latex(p) for p in parts)

    def _repr_latex_(self) -> str:
        return rf"$\displaystyle {self.latex()} \qquad \text{{{self.label}}}$"


# --- Helpers ---------------------------------------------------------------------------------
def residual(eq: sp.Basic) -> sp.Expr:
    """``lhs - rhs`` of an equation (an expression is returned as is).

    Parameters
    ----------
    eq : sympy.Eq or sympy.Expr
        An equation.

    Returns
    -------
    sympy.Expr
        Its residual, expanded.

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol("a")
    >>> residual(sp.Eq(2*a, 1))
    2*a - 1
    """
    if isinstance(eq, sp.Equality):
        return sp.expand(eq.lhs - eq.rhs)
    return sp.expand(eq)


def equivalent(eq1: sp.Basic, eq2: sp.Basic) -> bool:
    """Whether two equations are the same up to a non-zero constant factor.

    Parameters
    ----------
    eq1, eq2 : sympy.Eq or sympy.Expr
        Equations (or residual expressions).

    Returns
    -------
    bool
        True if the residuals differ by a non-zero monomial factor in the
        parameters (a product of powers of symbols and numbers).

    Examples
    --------
    >>> import sympy as sp
    >>> a, c = sp.symbols("a c", positive=True)
    >>> equivalent(sp.Eq(c*a, c), sp.Eq(a, 1)), equivalent(sp.Eq(a, 2), sp.Eq(a, 1))
    (True, False)
    """
    r1, r2 = residual(eq1), residual(eq2)
    if sp.expand(r1 - r2) == 0:
        return True
    if r2 == 0 or r1 == 0:
        return False
    q = sp.factor(sp.cancel(sp.together(r1 / r2)))
    if q == 0 or q.free_symbols & {t, s} or q.atoms(sp.Function, sp.Derivative, sp.Sum):
        return False
    bases = [f.as_base_exp()[0] for f in sp.Mul.make_args(q)]
    return all(base.is_Symbol or base.is_Number for base in bases)


def _arrange(res: sp.Expr, left: tuple) -> sp.Eq:
    """Write ``res = 0`` as ``Eq(L, R)``: terms holding a function of ``left`` stay left."""
    lhs, rhs = sp.S.Zero, sp.S.Zero
    for term in sp.Add.make_args(sp.expand(res)):
        if any(term.has(f) for f in left):
            lhs += term
        else:
            rhs -= term
    return sp.Eq(lhs, rhs)


def laplace_zero_ic(expr: sp.Expr) -> sp.Expr:
    """Laplace transform of a linear combination of (derivatives of) delayed signals.

    Uses L{g^(n)(t - c)} = s^n e^{-cs} G(s) for causal signals with zero initial
    conditions, written with the same function symbol at ``s``: ``g(s)``.  Sums
    over delays (``Sum(g(t - i*lam), ...)``) are transformed term by term.

    Parameters
    ----------
    expr : sympy.Expr
        Linear in undefined functions of t, their t-derivatives and finite Sums of them.

    Returns
    -------
    sympy.Expr
        The transform, in ``s``.

    Raises
    ------
    ValueError
        If a term is not of that form.

    Examples
    --------
    >>> laplace_zero_ic(m*eps(t).diff(t, 2) + eta*eps(t - lam))
    eta*\\epsilon(s)*exp(-lambda*s) + m*s**2*\\epsilon(s)
    """
    out = sp.S.Zero
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, rest = term.as_independent(t, sp.Function, sp.Derivative, sp.Sum, as_Add=False)
        if isinstance(rest, sp.Sum):
            (idx, lo, hi) = rest.limits[0]
            out += coeff * sp.Sum(laplace_zero_ic(rest.function), (idx, lo, hi))
            continue
        order = 0
        sig = rest
        if isinstance(rest, sp.Derivative):
            order = sum(cnt for var, cnt in rest.variable_count if var == t)
            sig = rest.expr
        if not (isinstance(sig, sp.core.function.AppliedUndef) and len(sig.args) == 1):
            raise ValueError(f"expr must be linear in signals of t, got term {term!r}")
        delay = sp.expand(t - sig.args[0])
        if delay.has(t) or (order and delay != 0):
            raise ValueError(f"expr must be linear in signals of t, got term {term!r}")
        out += coeff * s**order * sp.exp(-delay * s) * sig.func(s)
    return out


# --- Section IV: the adaptive impedance law ------------------------------------------------
@cache
def eq14() -> DerivedEquation:
    """Contact-space impedance (14), from (12) with e replaced by e' = e + δx_e.

    Returns
    -------
    DerivedEquation
        m ë' + b ė' = f_e - f_d.
    """
    lhs = m * ep(t).diff(t, 2) + b * ep(t).diff(t)
    return DerivedEquation(
        "(14)",
        sp.Eq(lhs, fe(t) - fd(t)),
        note="(11) with e -> e' (Sec. IV); f_e = -k_e e is not yet substituted",
    )


@cache
def eq16() -> DerivedEquation:
    """The adaptive impedance law (16): (14) with the adaptive term bΩ(t) added.

    Returns
    -------
    DerivedEquation
        m ë' + b(ė' + Ω(t)) = f_e - f_d.

    Examples
    --------
    >>> eq16().equation
    Eq(b*(\\Omega(t) + Derivative(e'(t), t)) + m*Derivative(e'(t), (t, 2)), -f_d(t) + f_e(t))
    """
    base = eq14().equation
    lhs = m * ep(t).diff(t, 2) + b * (ep(t).diff(t) + Omega(t))
    require(
        sp.expand(lhs - base.lhs - b * Omega(t)) == 0,
        "sp.expand(lhs - base.lhs - b * Omega(t)) == 0",
    )
    return DerivedEquation("(16)", sp.Eq(lhs, base.rhs), note="(14) plus b*Omega(t)")


@cache
def eq17() -> DerivedEquation:
    """The adaptive law (17), Ω(t) = Ω(t-λ) + η(f_d(t-λ) - f_e(t-λ))/b.

    The divisor is b: it is the only one for which (16) and (17) combine into
    the paper's (18) (see :func:`fti_analysis.errata.errata`, record for (17)).

    Returns
    -------
    DerivedEquation
        The law, with condition η > 0.
    """
    rhs = Omega(t - lam) + eta * (fd(t - lam) - fe(t - lam)) / b
    return DerivedEquation(
        "(17)",
        sp.Eq(Omega(t), rhs),
        conditions=(sp.Gt(eta, 0, evaluate=False),),
        note="definition; divisor b",
    )


def _omega_rule() -> sp.Lambda:
    """Ω as a function of its argument, from (17) solved for Ω(τ)."""
    tau = sp.Dummy("tau", real=True)
    law = eq17().equation.subs(t, tau)
    sol = sp.solve(law, Omega(tau), dict=True)[0][Omega(tau)]
    return sp.Lambda(tau, sol)


@cache
def eq18() -> DerivedEquation:
    """Combination (18) of (16) and (17), with f_e = -k_e e at t and t - λ.

    Returns
    -------
    DerivedEquation
        m ë' + b ė' + k_e e + bΩ(t-λ) + η k_e e(t-λ) = -f_d(t) - η f_d(t-λ).
    """
    res = residual(eq16().equation)
    rule = _omega_rule()
    res = res.subs(Omega(t), rule(t))
    res = res.replace(fe, lambda arg: -ke * e(arg))  # contact: f_e = k_e(x - x_e) = -k_e e
    return DerivedEquation(
        "(18)",
        _arrange(res, (e, ep, Omega)),
        note="(17) into (16); f_e(tau) = -k_e e(tau)",
    )


@cache
def eq19(time_varying_ke: bool = False) -> DerivedEquation:
    """Position and its derivatives from the contact force, (19), from f_e = k_e(x - x_e).

    Parameters
    ----------
    time_varying_ke : bool, optional
        Differentiate with k_e = k_e(t) instead of a constant; the extra terms
        show that (19) needs a constant stiffness.

    Returns
    -------
    DerivedEquation
        (x = ..., ẋ = ..., ẍ = ...), with condition dk_e/dt = 0 (printed as a
        relation for the time-varying case).
    """
    kk = sp.Function("k_e")(t) if time_varying_ke else ke
    contact = sp.Eq(fe(t), kk * (x(t) - xe(t)))
    x_sol = sp.solve(contact, x(t), dict=True)[0][x(t)]
    eqs = tuple(sp.Eq(x(t).diff(t, j), sp.expand(x_sol.diff(t, j))) for j in range(3))
    cond = (sp.Eq(sp.Function("k_e")(t).diff(t), 0),)
    return DerivedEquation(
        "(19)", eqs, conditions=cond, note="f_e = k_e(x - x_e) solved for x, differentiated"
    )


@cache
def eq20() -> DerivedEquation:
    """Second-order force error equation (20): (19) substituted into (18), times k_e.

    Returns
    -------
    DerivedEquation
        In the paper's layout: m(f̈_d - f̈_e) + b(ḟ_d - ḟ_e) + k_e bΩ(t-λ) + k_e(f_d - f_e)
        = m f̈_d + b ḟ_d - m k_e δẍ_e - b k_e δẋ_e - ηk_e(f_d(t-λ) - f_e(t-λ)).
    """
    res = residual(eq18().equation)
    # e = x_e - x (Sec. III) and e' = e + δx_e (Sec. IV), at any argument
    res = res.replace(ep, lambda arg: xe(arg) + dxe(arg) - x(arg))
    res = res.replace(e, lambda arg: xe(arg) - x(arg))
    x_of = sp.Lambda(t, eq19().equation[0].rhs)
    res = res.replace(x, lambda arg: x_of(arg)).doit()
    res = sp.expand(ke * res)
    # The paper adds m f̈_d + b ḟ_d to both sides to group f_d - f_e.
    add = m * fd(t).diff(t, 2) + b * fd(t).diff(t)
    eq = _arrange(res, (Omega,))
    now = [tm for tm in sp.Add.make_args(eq.rhs) if tm.has(fe(t)) or tm.has(fd(t))]
    lhs = eq.lhs - sum(now, sp.S.Zero) + add
    rhs = eq.rhs - sum(now, sp.S.Zero) + add
    return DerivedEquation(
        "(20)",
        sp.Eq(sp.expand(lhs), sp.expand(rhs)),
        conditions=eq19().conditions,
        note="e = x_e - x, e' = e + dx_e and (19) into (18); times k_e",
    )


@cache
def eq21() -> DerivedEquation:
    """Force error equation (21): (20) written in ε(t) = f_d(t) - f_e(t).

    Returns
    -------
    DerivedEquation
        m ε̈ + b ε̇ + k_e ε + k_e bΩ(t-λ) + η k_e ε(t-λ) = m f̈_d + b ḟ_d - m k_e δẍ_e - b k_e δẋ_e.
    """
    res = residual(eq20().equation)
    res = res.replace(fe, lambda arg: fd(arg) - eps(arg)).doit()
    return DerivedEquation(
        "(21)",
        _arrange(res, (eps, Omega)),
        conditions=eq19().conditions,
        note="f_e = f_d - epsilon in (20)",
    )


def _recursion() -> sp.Lambda:
    """bΩ(τ) in terms of bΩ(τ - λ) and ε(τ - λ), from (17) times b."""
    rule = _omega_rule()
    tau = sp.Dummy("tau", real=True)
    expr = sp.expand(b * rule(tau)).replace(fe, lambda arg: fd(arg) - eps(arg))
    return sp.Lambda(tau, sp.expand(expr))


def _unrolled(kk: int) -> sp.Expr:
    """bΩ(t - λ) after applying the recursion kk - 2 times (down to Ω(t - (kk-1)λ))."""
    rec = _recursion()
    expr = b * Omega(t - lam)
    for j in range(1, kk - 1):
        expr = sp.expand(expr.subs(Omega(t - j * lam), rec(t - j * lam) / b))
    return expr


def _series_symbolic() -> sp.Expr:
    """bΩ(t-(k-1)λ) + η Σ_{i=2}^{k-1} ε(t - iλ), proved by induction in :func:`eq22`."""
    return b * Omega(t - (k - 1) * lam) + eta * sp.Sum(eps(t - i * lam), (i, 2, k - 1))


@cache
def eq22(k_samples: int | None = None) -> DerivedEquation:
    """The unrolled Ω series (22): bΩ(t-λ) after k - 2 applications of (17).

    With ``k_samples`` given the recursion is applied that many times explicitly;
    without it the closed form with symbolic k is returned, proved by induction:
    it holds for k = 2 (empty sum) and its increase from k to k+1 is zero by (17).

    Parameters
    ----------
    k_samples : int, optional
        Number of samples k >= 2 (k - 1 delays).

    Returns
    -------
    DerivedEquation
        bΩ(t-λ) = bΩ(t-(k-1)λ) + η(ε(t-(k-1)λ) + ... + ε(t-2λ)).

    Raises
    ------
    ValueError
        If ``k_samples`` < 2.

    Examples
    --------
    >>> eq22(4).equation.rhs
    b*\\Omega(-3*lambda + t) + eta*\\epsilon(-3*lambda + t) + eta*\\epsilon(-2*lambda + t)
    """
    if k_samples is not None:
        if int(k_samples) != k_samples or k_samples < 2:
            raise ValueError(f"k_samples must be an integer >= 2, got {k_samples!r}")
        return DerivedEquation(
            "(22)",
            sp.Eq(b * Omega(t - lam), _unrolled(int(k_samples)), evaluate=False),
            note=f"(17) times b, applied {int(k_samples) - 2} times",
        )
    closed = _series_symbolic()
    # Induction.  Base: k = 2 gives the identity.
    require(
        sp.expand(closed.subs(k, 2).doit() - b * Omega(t - lam)) == 0,
        "sp.expand(closed.subs(k, 2).doit() - b * Omega(t - lam)) == 0",
    )
    # Step: closed(k+1) - closed(k) = b(Ω(t-kλ) - Ω(t-(k-1)λ)) + η ε(t-kλ), zero by (17)
    # applied at τ = t - (k-1)λ.
    step = sp.expand(difference_delta(closed, k))
    rec = _recursion()
    tau = sp.expand(t - (k - 1) * lam)
    step = sp.expand(step.subs(Omega(tau), rec(tau) / b))
    require(step == 0, "step == 0", step)
    return DerivedEquation(
        "(22)",
        sp.Eq(b * Omega(t - lam), closed),
        conditions=(k >= 2,),
        note="(17) times b unrolled; closed form proved by induction on k",
    )


@cache
def eq23(k_samples: int | None = None) -> DerivedEquation:
    """(21) with (22) substituted and the initial Ω(t-(k-1)λ) = 0, i.e. (23).

    Parameters
    ----------
    k_samples : int, optional
        Number of samples; symbolic k if omitted.

    Returns
    -------
    DerivedEquation
        m ε̈ + b ε̇ + k_e ε + η k_e Σ_{i=1}^{k-1} ε(t - iλ) = m f̈_d + b ḟ_d - m k_e δẍ_e - b k_e δẋ_e.
    """
    kk = k if k_samples is None else int(k_samples)
    series = eq22(k_samples).equation.rhs
    res = residual(eq21().equation)
    res = sp.expand(res.subs(Omega(t - lam), series / b))
    start = sp.expand(t - (kk - 1) * lam)
    res = sp.expand(
        res.replace(Omega, lambda arg: 0 if sp.expand(arg - start) == 0 else Omega(arg))
    )
    require(not res.has(Omega), "not res.has(Omega)")  # initial Ω(t - (k-1)λ) is zero
    if k_samples is None:
        # merge η k_e ε(t - λ) into the sum over i = 2..k-1
        from sympy.simplify.simplify import sum_combine

        first = sp.Sum(eps(t - i * lam), (i, 1, 1))
        rest = [tm for tm in sp.Add.make_args(res) if tm.has(sp.Sum)]
        require(len(rest) == 1, "len(rest) == 1")
        coeff, tail = rest[0].as_independent(sp.Sum)
        merged = sum_combine([first, tail])
        require(
            isinstance(merged, sp.Sum) and merged.limits[0][1:] == (1, k - 1),
            "isinstance(merged, sp.Sum) and merged.limits[0][1:] == (1, k - 1)",
        )
        res = sp.expand(res - rest[0] - coeff * eps(t - lam)) + coeff * merged
    return DerivedEquation(
        "(23)",
        _arrange(res, (eps,)),
        conditions=(sp.Eq(Omega(t - (kk - 1) * lam), 0),) + eq19().conditions,
        note="(22) into (21), initial Omega zero",
    )


@cache
def eq24(k_samples: int | None = None) -> DerivedEquation:
    """(23) in the input 𝓔 = f_d - f̄_e with f̄_e = k_e δx_e: (24).

    Parameters
    ----------
    k_samples : int, optional
        Number of samples; symbolic k if omitted.

    Returns
    -------
    DerivedEquation
        m ε̈ + b ε̇ + k_e ε + η k_e Σ ε(t - iλ) = m 𝓔̈ + b 𝓔̇.
    """
    res = residual(eq23(k_samples).equation)
    res = res.replace(dxe, lambda arg: fbar(arg) / ke)
    res = res.replace(fd, lambda arg: E(arg) + fbar(arg)).doit()
    return DerivedEquation(
        "(24)",
        _arrange(sp.expand(res), (eps,)),
        conditions=eq23(k_samples).conditions,
        note="dx_e = fbar_e/k_e, f_d = E + fbar_e",
    )


#: Zero initial conditions of (24) used by its transform (25); the signals vanish for t < 0.
_ZERO_IC = (
    sp.Eq(eps(0), 0),
    sp.Eq(sp.Subs(eps(t).diff(t), t, 0), 0),
    sp.Eq(E(0), 0),
    sp.Eq(sp.Subs(E(t).diff(t), t, 0), 0),
)


@cache
def eq25(k_samples: int | None = None) -> DerivedEquation:
    """Laplace-domain ratio (25) of (24), zero initial conditions.

    Parameters
    ----------
    k_samples : int, optional
        Number of samples; symbolic k if omitted.

    Returns
    -------
    DerivedEquation
        ε(s)/𝓔(s) = (m s² + b s)/(m s² + b s + k_e + k_e η Σ_{i=1}^{k-1} e^{-iλs}).
    """
    res = laplace_zero_ic(residual(eq24(k_samples).equation))
    # Σ c e^{-iλs} ε(s): ε(s) does not depend on i; pull it out of the sum.
    res = res.replace(
        lambda a: isinstance(a, sp.Sum),
        lambda a: sp.Sum(sp.expand(a.function / eps(s)), *a.limits) * eps(s),
    )
    res = sp.expand(res)
    a_coeff = res.coeff(eps(s))
    b_coeff = res.coeff(E(s))
    require(
        sp.expand(res - a_coeff * eps(s) - b_coeff * E(s)) == 0,
        "sp.expand(res - a_coeff * eps(s) - b_coeff * E(s)) == 0",
    )
    ratio = -b_coeff / a_coeff
    return DerivedEquation(
        "(25)",
        sp.Eq(eps(s) / E(s), ratio),
        conditions=_ZERO_IC,
        note="Laplace transform of (24), zero initial conditions, causal signals",
    )


@cache
def eq26(k_samples: int | None = None) -> DerivedEquation:
    """Characteristic quasi-polynomial (26): the denominator of (25) equated to zero.

    Parameters
    ----------
    k_samples : int, optional
        Number of samples; symbolic k if omitted.

    Returns
    -------
    DerivedEquation
        m s² + b s + k_e + k_e η Σ_{i=1}^{k-1} e^{-iλs} = 0.
    """
    ratio = eq25(k_samples).equation.rhs
    num, den = sp.fraction(ratio)
    if sp.expand(num + m * s**2 + b * s) == 0:  # normalise the sign
        num, den = -num, -den
    return DerivedEquation("(26)", sp.Eq(sp.expand(den), 0), note="denominator of (25)")


@cache
def eq27() -> DerivedEquation:
    """Infinite delay sum (27) and its convergence condition, derived.

    The terms e^{-iλs} of (26) form a geometric series with ratio q = e^{-λs}
    (found as the quotient of consecutive terms); sympy sums it as q/(1 - q) for
    |q| < 1.  With s = σ + jω, |q| = e^{-λσ}, and taking logarithms,
    |q| < 1 ⇔ -λσ < 0 ⇔ σ > 0.

    Returns
    -------
    DerivedEquation
        Σ_{n=1}^∞ e^{-λsn} = e^{-λs}/(1 - e^{-λs}); conditions (|e^{-λs}| < 1, Re s > 0).
    """
    term = sp.exp(-lam * s * n)
    ratio_q = sp.exp(sp.expand(sp.log(term.subs(n, n + 1) / term), force=True))
    first = term.subs(n, 1)
    require(sp.expand(first - ratio_q) == 0, "sp.expand(first - ratio_q) == 0")  # term = q**n
    q = sp.Dummy("q")
    summed = sp.Sum(q**n, (n, 1, sp.oo)).doit()
    require(isinstance(summed, sp.Piecewise), "isinstance(summed, sp.Piecewise)")
    value, cond = summed.args[0]
    value = value.subs(q, ratio_q)
    cond = cond.subs(q, ratio_q)  # |e^{-λs}| < 1
    modulus = sp.Abs(ratio_q.subs(s, sigma + sp.I * omega_))
    modulus = sp.simplify(modulus)  # e^{-λσ}
    log_form = sp.expand_log(sp.log(modulus), force=True)
    half_plane = sp.reduce_inequalities(log_form < 0, sigma)  # σ > 0
    re_cond = half_plane.subs(sigma, sp.re(s))
    return DerivedEquation(
        "(27)",
        sp.Eq(sp.Sum(term, (n, 1, sp.oo)), value),
        conditions=(cond, re_cond),
        note="geometric series, ratio exp(-lam s); converges iff Re s > 0",
    )


@cache
def eq28() -> DerivedEquation:
    """(26) with k → ∞ and the sum (27): the characteristic equation (28).

    Returns
    -------
    DerivedEquation
        (m s² + b s + k_e + k_e η e^{-λs}/(1 - e^{-λs})) ε(s) = 0, valid (as a
        sum) for Re s > 0 and continued analytically elsewhere.
    """
    char = eq26().equation.lhs
    total = eq27()
    sums = list(char.atoms(sp.Sum))
    require(len(sums) == 1, "len(sums) == 1")
    (idx, lo, hi) = sums[0].limits[0]
    infinite = sp.Sum(sums[0].function.subs(idx, n), (n, lo, sp.oo))
    require(
        infinite == total.equation.lhs and hi == k - 1,
        "infinite == total.equation.lhs and hi == k - 1",
    )
    char_inf = char.subs(sums[0], total.equation.rhs)
    return DerivedEquation(
        "(28)",
        sp.Eq(char_inf * eps(s), 0),
        conditions=total.conditions,
        note="k -> oo in (26), sum (27)",
    )


@cache
def quasi_polynomial() -> sp.Expr:
    """The characteristic quasi-polynomial of (28) cleared of its denominator.

    (28) times (1 - e^{-λs}) gives

        (m s² + b s + k_e)(1 - e^{-λs}) + k_e η e^{-λs},

    an entire function of s whose zeros are the closed-loop poles (the zeros of
    1 - e^{-λs} are not zeros of it: there it equals k_e η ≠ 0).

    Returns
    -------
    sympy.Expr
        The quasi-polynomial in s, m, b, k_e, λ, η (see :data:`SYMBOLS`).

    Examples
    --------
    >>> quasi_polynomial()
    eta*k_e*exp(-lambda*s) + (1 - exp(-lambda*s))*(b*s + k_e + m*s**2)
    """
    char = eq28().equation.lhs / eps(s)
    z = sp.Dummy("z")
    zs = sp.exp(-lam * s)
    char_z = char.subs(zs, z)
    num, den = sp.fraction(sp.together(char_z))
    scale = sp.Poly(den, z).LC() / -1  # den = scale*(z - 1)*(-1)  -> normalise to 1 - z
    require(sp.expand(den - scale * (1 - z)) == 0, "sp.expand(den - scale * (1 - z)) == 0")
    num = sp.Poly(sp.expand(num / scale), z)
    c0, c1 = num.coeff_monomial(1), num.coeff_monomial(z)
    require(num.degree() == 1, "num.degree() == 1")
    qp = c0 * (1 - zs) + sp.factor(c0 + c1) * zs
    require(
        sp.expand(qp - num.as_expr().subs(z, zs)) == 0,
        "sp.expand(qp - num.as_expr().subs(z, zs)) == 0",
    )
    return qp


@cache
def taylor_polynomial() -> sp.Expr:
    """The cubic (29): (28) with e^{-λs} ≈ 1 - λs, times its denominator λs.

    Returns
    -------
    sympy.Expr
        λ m s³ + b λ s² + k_e λ (1 - η) s + k_e η (coefficients factored).

    Examples
    --------
    >>> sp.Poly(taylor_polynomial(), s).all_coeffs()
    [lambda*m, b*lambda, -eta*k_e*lambda + k_e*lambda, eta*k_e]
    """
    char = eq28().equation.lhs / eps(s)
    zs = sp.exp(-lam * s)
    taylor = zs.series(s, 0, 2).removeO()  # 1 - λs
    approx = char.subs(zs, taylor)
    num, den = sp.fraction(sp.together(approx))
    require(sp.expand(den - lam * s) == 0, "sp.expand(den - lam * s) == 0")
    poly = sp.Poly(sp.expand(num), s)
    cubic = sum((sp.factor(c) * s**p for (p,), c in poly.terms()), sp.S.Zero)
    # the same cubic from the cleared quasi-polynomial
    require(
        sp.expand(quasi_polynomial().subs(zs, taylor) - cubic) == 0,
        "sp.expand(quasi_polynomial().subs(zs, taylor) - cubic) == 0",
    )
    return cubic


@cache
def eq29() -> DerivedEquation:
    """Taylor-approximated characteristic equation (29).

    Returns
    -------
    DerivedEquation
        λ m s³ + b λ s² + k_e λ(1 - η) s + k_e η = 0, under |λ s| ≪ 1.
    """
    return DerivedEquation(
        "(29)",
        sp.Eq(taylor_polynomial(), 0),
        conditions=(sp.Abs(lam * s) < 1,),
        note="exp(-lam s) ~ 1 - lam s in (28), times lam s; needs |lam s| << 1",
    )


@cache
def eq30() -> DerivedEquation:
    """Routh array (30) of the cubic (29), by :func:`fti_analysis.routh.routh_array`.

    Returns
    -------
    DerivedEquation
        A 4 x 2 ImmutableMatrix, rows s³, s², s¹, s⁰.
    """
    arr = routh_array(taylor_polynomial(), s)
    arr = arr.applyfunc(sp.factor)
    return DerivedEquation("(30)", sp.ImmutableMatrix(arr), note="Routh array of (29)")


@cache
def eq31() -> DerivedEquation:
    """First-column conditions (31): c_1 > 0 and c_0 > 0 (rows s³, s² hold since m, b, λ > 0).

    η is taken without a sign assumption here (``SYMBOLS["eta_real"]``), so that
    c_0 = η k_e > 0 is a condition and not already true.

    Returns
    -------
    DerivedEquation
        (c_1 > 0, c_0 > 0) with c_1, c_0 the s¹ and s⁰ entries of (30).
    """
    conds = routh_conditions(taylor_polynomial().subs(eta, eta_real), s)
    require(
        conds[0] == sp.S.true and conds[1] == sp.S.true,
        "conds[0] == sp.S.true and conds[1] == sp.S.true",
    )  # λm > 0, bλ > 0
    return DerivedEquation(
        "(31)",
        tuple(conds[2:]),
        conditions=tuple(sp.Gt(p, 0, evaluate=False) for p in (m, b, lam, ke)),
        note="routh_conditions of (29); the s^3, s^2 rows are positive by assumption",
    )


@cache
def eq32() -> DerivedEquation:
    """The bound (32), solved from (31) with sympy's reduce_inequalities.

    Returns
    -------
    DerivedEquation
        ``0 < eta < b*lam/(b*lam + m)`` (with η as a real symbol, so that both
        ends are derived), conditions m, b, λ, k_e > 0.

    Examples
    --------
    >>> eq32().equation
    (eta > 0) & (eta < b*lambda/(b*lambda + m))
    """
    sol = sp.reduce_inequalities(list(eq31().equation), [eta_real])
    return DerivedEquation(
        "(32)",
        sol,
        conditions=eq31().conditions,
        note="reduce_inequalities on (31) for eta",
    )


def eta_bound_expr() -> sp.Expr:
    """The upper end of the bound (32), read off the derived inequality.

    Returns
    -------
    sympy.Expr
        bλ/(bλ + m).

    Examples
    --------
    >>> eta_bound_expr()
    b*lambda/(b*lambda + m)
    """
    sol = eq32().equation
    uppers = [a.rhs for a in sol.args if isinstance(a, sp.StrictLessThan) and a.rhs != 0]
    require(len(uppers) == 1, "len(uppers) == 1")
    return uppers[0]


@cache
def taylor_crossing_frequency() -> sp.Expr:
    """Frequency ω at which the Taylor cubic (29) has roots ±jω when η is at the bound (32).

    At η = bλ/(bλ + m) the s¹ row of (30) vanishes; the auxiliary polynomial of
    the s² row, bλ s² + k_e η, then holds the imaginary roots.  The product λω
    says how good e^{-λs} ≈ 1 - λs is where the bound is decided.

    Returns
    -------
    sympy.Expr
        ω = sqrt(k_e/(bλ + m)).

    Examples
    --------
    >>> taylor_crossing_frequency()
    sqrt(k_e)/sqrt(b*lambda + m)
    """
    from .routh import routh_table

    at_bound = taylor_polynomial().subs(eta, eta_bound_expr())
    table = routh_table(at_bound, s)
    require(len(table.auxiliary) == 1, "len(table.auxiliary) == 1")
    aux = table.auxiliary[0][1]
    w = sp.Symbol("omega", positive=True)
    sols = sp.solve(sp.expand(aux.subs(s, sp.I * w)), w)
    require(len(sols) == 1, "len(sols) == 1")
    return sp.simplify(sols[0])


@cache
def eq33() -> DerivedEquation:
    """Steady state (33)-(34) for a step input 𝓔(s) = 1/s, by the final-value theorem.

    With the infinite sum, ε(s)/𝓔(s) = (m s² + b s)(1 - e^{-λs})/Q(s), Q the
    quasi-polynomial.  Then lim_{s→0} s ε(s) = 0 (the force error vanishes) and
    lim_{s→0} s(ε(s) - 𝓔(s)) = -1 (what (33) prints).  The theorem applies only
    if s ε(s) is analytic in Re s ≥ 0: all zeros of Q in Re s < 0, which under
    the Taylor approximation (29) is the bound (32).  The finite-k ratio (25)
    gives the same final value, its denominator tending to k_e(1 + (k-1)η).

    Returns
    -------
    DerivedEquation
        (Eq(lim s ε(s), 0), Eq(lim s(ε(s) - 𝓔(s)), -1)); conditions: the Taylor
        stability bound and Q(s) ≠ 0 for Re s ≥ 0 (stated in the note).
    """
    ratio_k = eq25().equation.rhs
    qp = quasi_polynomial()
    zs = sp.exp(-lam * s)
    ratio = (m * s**2 + b * s) * (1 - zs) / qp
    # same ratio as (25) with the sum (27)
    char_inf = eq28().equation.lhs / eps(s)
    require(
        sp.cancel(sp.together(ratio - (m * s**2 + b * s) / char_inf)) == 0,
        "sp.cancel(sp.together(ratio - (m * s**2 + b * s) / char_inf)) == 0",
    )
    step = 1 / s
    final_eps = sp.limit(s * ratio * step, s, 0, dir="+-")
    final_diff = sp.limit(s * (ratio * step - step), s, 0, dir="+-")
    # finite k: the delay sum at s = 0 is k - 1
    num_k, den_k = sp.fraction(ratio_k)
    den_k0 = den_k.subs(s, 0).doit()
    require(
        num_k.subs(s, 0) == 0 and sp.expand(den_k0 - ke * (1 + (k - 1) * eta)) == 0,
        "num_k.subs(s, 0) == 0 and sp.expand(den_k0 - ke * (1 + (k - 1) * eta)) == 0",
    )
    lhs1 = sp.Limit(s * eps(s), s, 0, dir="+-")
    lhs2 = sp.Limit(s * (eps(s) - E(s)), s, 0, dir="+-")
    stable = eq32().equation
    return DerivedEquation(
        "(33)",
        (sp.Eq(lhs1, final_eps), sp.Eq(lhs2, final_diff)),
        conditions=(sp.Eq(E(s), step), stable),
        note="final-value theorem, step input; needs all zeros of the quasi-polynomial "
        "in Re s < 0 (Taylor approximation: (32))",
    )


def derivation_steps() -> list[DerivedEquation]:
    """All derived steps (14)-(33) in order, symbolic k.

    Returns
    -------
    list of DerivedEquation
        (14), (16), (17), (18), (19), (20), (21), (22), (23), (24), (25), (26),
        (27), (28), (29), (30), (31), (32), (33).

    Examples
    --------
    >>> [st.label for st in derivation_steps()][:3]
    ['(14)', '(16)', '(17)']
    """
    return [
        eq14(),
        eq16(),
        eq17(),
        eq18(),
        eq19(),
        eq20(),
        eq21(),
        eq22(),
        eq23(),
        eq24(),
        eq25(),
        eq26(),
        eq27(),
        eq28(),
        eq29(),
        eq30(),
        eq31(),
        eq32(),
        eq33(),
    ]
