"""The sympy Lagrangian of a three-link revolute DH arm, and its numeric code generated.

The model (Eq. (1) of the paper, ``D(q) q'' + C(q, q') q' + g(q) + tau_f = tau - tau_e``)
is derived by Lagrange's method on the standard DH chain:

* link ``i``'s centre of mass ``p_ci = T_0i r_i`` and its translational Jacobian
  ``Jv_i = dp_ci/dq``; its body angular-velocity Jacobian ``Jw_i = R_0i^T [z_0 .. z_(i-1), 0]``;
* ``D = sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i Jw_i + diag(G^2 Jm) + m_t J_t^T J_t`` with a
  point-mass tool ``m_t`` at ``r_t`` in frame 3 (``J_t`` its Jacobian);
* ``V = g0 (sum_i m_i z_ci + m_t z_t)``, ``g = dV/dq``;
* ``C`` from the Christoffel symbols ``c_ijk = (dD_ij/dq_k + dD_ik/dq_j - dD_jk/dq_i)/2``,
  ``C_ij = sum_k c_ijk q'_k``, so that ``D' - 2C`` is skew-symmetric;
* the end point (wrist centre) ``X = T_03 (0, 0, d4)``, ``J = dX/dq``,
  ``J' q' = sum_k (dJ/dq_k q'_k) q'``.

Expressions are kept as polynomials in ``s_i = sin q_i`` and ``c_i = cos q_i`` (exact
rational link parameters, so that exact zeros and cancellations happen), and emitted
as plain Python with common-subexpression elimination (``sympy.cse``), then with the
work CSE leaves twice removed at the text level (a repeated right-hand side, a copy of a
name, an identically zero entry multiplied out, a repeated output such as D's lower
triangle), which keeps every remaining operation as printed.  The tool mass
and location, the armature inertias and ``g0`` stay symbolic, so one generated module
serves the nominal and the true plant; they are passed at call time as the tuple
``p = (m_t, tx, ty, tz, im1, im2, im3, g0)``.

The links are any three revolute :class:`~fti_analysis.robot.DHLink` in standard form
without joint offset or flip (``theta_i = q_i``), given by the caller: this module holds
the method, not a robot.  It imports sympy, so nothing imports it at run time but to
derive code: the paper's three-link arm regenerates its committed kernels with it
(:func:`fti_analysis.paper.arm.write_module`) and derives code for other link parameters
on first use (:func:`compile_functions`); the tests use it as the symbolic reference.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from .dh import DHLink

__all__ = [
    "derive",
    "display_equations",
    "generate_source",
    "compile_functions",
]

N = 3  # number of joints


def _exact(x: float) -> sp.Expr:
    """A float parameter as an exact rational (its shortest decimal representation)."""
    return sp.Rational(repr(float(x)))


def _exact_angle(alpha: float) -> tuple[sp.Expr, sp.Expr]:
    """(cos, sin) of a DH twist, exact when it is a multiple of pi/2."""
    k = alpha / (math.pi / 2)
    if abs(k - round(k)) < 1e-12:
        ang = sp.Rational(round(k), 2) * sp.pi
        return sp.cos(ang), sp.sin(ang)
    return _exact(math.cos(alpha)), _exact(math.sin(alpha))


class _Symbols:
    def __init__(self) -> None:
        self.q = sp.symbols("q1:4", real=True)
        self.qd = sp.symbols("qd1:4", real=True)
        self.s = sp.symbols("s1:4", real=True)
        self.c = sp.symbols("c1:4", real=True)
        self.mt, self.tx, self.ty, self.tz = sp.symbols("mt tx ty tz", real=True)
        self.im = sp.symbols("im1:4", real=True)
        self.g0 = sp.Symbol("g0", real=True)


def _reduce(expr: sp.Expr, sym: _Symbols) -> sp.Expr:
    """Canonical form modulo s_i^2 + c_i^2 = 1: every c_i appears at most to the first power.

    The functions s^k and c s^k are linearly independent, so this form is unique; for
    example D(q) comes out free of q1, as it must.
    """
    expr = sp.expand(expr)
    rules = {}
    for s, c in zip(sym.s, sym.c, strict=True):
        rules[c] = s

    def is_cpow(e: sp.Expr) -> bool:
        return e.is_Pow and e.base in rules and e.exp.is_Integer and e.exp >= 2

    def repl(e: sp.Expr) -> sp.Expr:
        k = int(e.exp)
        return e.base ** (k % 2) * (1 - rules[e.base] ** 2) ** (k // 2)

    return sp.expand(expr.replace(is_cpow, repl))


def _dq(expr: sp.Expr, sym: _Symbols, i: int) -> sp.Expr:
    """d expr / d q_i for a polynomial in s_i = sin q_i, c_i = cos q_i."""
    return _reduce(sp.diff(expr, sym.s[i]) * sym.c[i] - sp.diff(expr, sym.c[i]) * sym.s[i], sym)


def _dh(s: sp.Expr, c: sp.Expr, link: DHLink) -> sp.Matrix:
    ca, sa = _exact_angle(link.alpha)
    a, d = _exact(link.a), _exact(link.d)
    return sp.Matrix(
        [
            [c, -s * ca, s * sa, a * c],
            [s, c * ca, -c * sa, a * s],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def _point_jacobian(p: sp.Matrix, sym: _Symbols) -> sp.Matrix:
    return sp.Matrix(3, N, lambda r, k: _dq(p[r], sym, k))


def _check_links(links: Sequence[DHLink]) -> None:
    """ValueError/TypeError unless ``links`` are N revolute standard-DH links without
    joint offset or flip: the form that :func:`derive` models (``theta_i = q_i``)."""
    if len(links) != N:
        raise ValueError(f"links must hold {N} links, got {len(links)}")
    for i, link in enumerate(links):
        if not isinstance(link, DHLink):
            raise TypeError(f"links[{i}] must be a DHLink, got {link!r}")
        label = f"link {i + 1}" + (f" ({link.name!r})" if link.name else "")
        for field, value, wanted in (
            ("convention", link.convention, "standard"),
            ("joint", link.joint, "revolute"),
            ("offset", link.offset, 0.0),
            ("flip", link.flip, False),
        ):
            if value != wanted:
                raise ValueError(
                    f"{label}: field {field} must be {wanted!r} for the Lagrangian "
                    f"derivation (standard DH, theta = q), got {value!r}"
                )


def derive(links: Sequence[DHLink], d4: float) -> dict[str, Any]:
    """Derive the kinematics and dynamics symbolically.

    Parameters
    ----------
    links : sequence of DHLink
        The three links: revolute, standard DH, no joint offset or flip.
    d4 : float
        Offset of the end point (e.g. a wrist centre) along z3 (m).

    Returns
    -------
    dict
        ``symbols`` (a namespace) and the sympy matrices ``X``, ``J``, ``Jdqd``, ``D``,
        ``Cqd``, ``C``, ``g``, ``T`` (kinetic energy), ``V`` (potential energy),
        ``Xt`` (tool point), ``Jt`` (tool Jacobian), ``frames`` (origins of frames 0-3
        and the end point, 5 x 3).

    Raises
    ------
    ValueError
        Not three links, or a link that is not revolute standard DH with
        ``theta = q`` (a joint offset, a flip, modified DH, a prismatic joint).
    TypeError
        A link that is not a :class:`~fti_analysis.robot.DHLink`.
    """
    _check_links(links)
    sym = _Symbols()
    qd = sp.Matrix(sym.qd)
    T = sp.eye(4)
    D = sp.zeros(N, N)
    V = sp.Integer(0)
    z_axes = [sp.Matrix([0, 0, 1])]
    origins = [sp.Matrix([0, 0, 0])]
    for i, link in enumerate(links):
        T = (T * _dh(sym.s[i], sym.c[i], link)).applyfunc(lambda e: _reduce(e, sym))
        R, o = T[:3, :3], T[:3, 3]
        origins.append(o)
        r = sp.Matrix([_exact(v) for v in link.r])
        m = _exact(link.m)
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = (_exact(v) for v in link.I)
        inertia = sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
        pc = (o + R * r).applyfunc(lambda e: _reduce(e, sym))
        Jw = sp.zeros(3, N)
        for j in range(i + 1):
            Jw[:, j] = (R.T * z_axes[j]).applyfunc(lambda e: _reduce(e, sym))
        z_axes.append(R[:, 2])
        if m != 0:
            Jv = _point_jacobian(pc, sym)
            D += m * Jv.T * Jv
            V += m * sym.g0 * pc[2]
        D += Jw.T * inertia * Jw
    R3, o3 = T[:3, :3], T[:3, 3]
    D += sp.diag(*sym.im)
    D = D.applyfunc(lambda e: _reduce(e, sym))
    V = _reduce(V, sym)
    g = sp.Matrix([_dq(V, sym, i) for i in range(N)])
    dD = [D.applyfunc(lambda e, k=k: _dq(e, sym, k)) for k in range(N)]
    C = sp.zeros(N, N)
    for i in range(N):
        for j in range(N):
            C[i, j] = _reduce(
                sum(
                    sp.Rational(1, 2) * (dD[k][i, j] + dD[j][i, k] - dD[i][j, k]) * sym.qd[k]
                    for k in range(N)
                ),
                sym,
            )
    Cqd = (C * qd).applyfunc(lambda e: _reduce(e, sym))

    def point(offset: sp.Matrix) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix, sp.Matrix]:
        x = (o3 + R3 * offset).applyfunc(lambda e: _reduce(e, sym))
        jac = _point_jacobian(x, sym)
        jdot = sp.zeros(3, N)
        for k in range(N):
            jdot += jac.applyfunc(lambda e, k=k: _dq(e, sym, k)) * sym.qd[k]
        jdot = jdot.applyfunc(lambda e: _reduce(e, sym))
        return x, jac, jdot, (jdot * qd).applyfunc(lambda e: _reduce(e, sym))

    X, J, _, Jdqd = point(sp.Matrix([0, 0, _exact(d4)]))
    Xt, Jt, Jtdot, Jtdqd = point(sp.Matrix([sym.tx, sym.ty, sym.tz]))
    frames = sp.Matrix([[o[r] for r in range(3)] for o in origins] + [[X[r] for r in range(3)]])
    return {
        "symbols": sym,
        "X": X,
        "J": J,
        "Jdqd": Jdqd,
        "D": D,
        "Cqd": Cqd,
        "C": C,
        "g": g,
        "V": V,
        "Xt": Xt,
        "Jt": Jt,
        "Jtdot": Jtdot,
        "Jtdqd": Jtdqd,
        "frames": frames,
    }


class _Printer(PythonCodePrinter):
    """Plain-float Python: rationals as float literals, integer powers as products."""

    def _print_Rational(self, expr: sp.Rational) -> str:
        return repr(float(expr))

    def _print_Integer(self, expr: sp.Integer) -> str:
        return repr(float(expr))

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, e = expr.as_base_exp()
        if e.is_Integer and 1 < int(e) <= 4:
            b = self.parenthesize(base, 100)
            return "*".join([b] * int(e))
        return super()._print_Pow(expr, rational=rational)


_PRINTER = _Printer({"standard": "python3", "fully_qualified_modules": False})

#: The generated module's docstring unless the caller gives one.
DOCSTRING = """Generated by fti_analysis.robot._lagrange.generate_source(); DO NOT EDIT.

Kinematics and dynamics of a three-link revolute arm (standard DH).  Arguments:
q = (q1, q2, q3), qd = (qd1, qd2, qd3) as floats, and
p = (mt, tx, ty, tz, im1, im2, im3, g0): tool mass and its location in frame 3,
armature inertias G^2 Jm, gravitational acceleration.  Matrices are returned
row-major as flat tuples.
"""


def _header(docstring: str, constants: Mapping[str, str]) -> str:
    """The module's docstring, its import, the caller's string constants, SYMPY_VERSION."""
    if '"""' in docstring or "\\" in docstring:
        raise ValueError(f'docstring must hold no backslash and no \'"""\', got {docstring!r}')
    lines = [f'"""{docstring}"""', "", "from math import cos, sin", ""]
    for name, value in constants.items():
        if not (isinstance(name, str) and name.isidentifier() and name.isupper()):
            raise ValueError(f"constants: names must be upper-case identifiers, got {name!r}")
        if not isinstance(value, str):
            raise TypeError(f"constants: {name} must be a str, got {value!r}")
        lines.append(f"{name} = {json.dumps(value)}")
    lines.append(f"SYMPY_VERSION = {json.dumps(sp.__version__)}")
    return "\n".join(lines) + "\n"


@lru_cache(maxsize=4096)
def _structure(expr: sp.Expr, sym: _Symbols) -> sp.Expr:
    """Factor an expanded polynomial as sum_(q'q' monomials) sum_(s1, c1) (collected in s2, c2).

    Exposes the structure (quadratic in q', rotation about the waist) so that CSE
    shares the coefficient functions; halves the operation count of the code.
    """
    qd = sym.qd
    monomials = [a * b for i, a in enumerate(qd) for b in qd[i:]] + list(qd)
    out = sp.Integer(0)
    for mono, coeff in sp.collect(sp.expand(expr), monomials, evaluate=False).items():
        inner = sp.collect(coeff, [sym.s[0], sym.c[0]], evaluate=False)
        out += mono * sum(
            (k * sp.collect(v, [sym.s[1], sym.c[1]]) for k, v in inner.items()), sp.Integer(0)
        )
    return out


@lru_cache(maxsize=4096)
def _trig_form(expr: sp.Expr, sym: _Symbols) -> sp.Expr:
    """Sum over q' monomials (and g0) of trigsimp'ed coefficients in sin/cos of joint angles.

    For the link dynamics this is more compact than the polynomial in s_i, c_i (angle
    sums such as sin(2 q2 + q3) appear), about a third fewer operations for h.
    """
    trig = {sym.s[i]: sp.sin(sym.q[i]) for i in range(N)}
    trig |= {sym.c[i]: sp.cos(sym.q[i]) for i in range(N)}
    qd = sym.qd
    keys = [a * b for i, a in enumerate(qd) for b in qd[i:]] + list(qd) + [sym.g0]
    parts = sp.collect(sp.expand(expr), keys, evaluate=False)
    return sp.Add(*(k * sp.trigsimp(v.xreplace(trig)) for k, v in parts.items()))


def _emit(
    name: str,
    uses_qd: bool,
    stage1: list[tuple[str, sp.Expr]],
    outputs: list[sp.Expr],
    sym: _Symbols,
    doc: str,
) -> str:
    """One generated function: CSE'd intermediates ``stage1``, then ``outputs`` of them."""
    args = "q, qd, p" if uses_qd else "q, p"
    exprs = [_structure(e, sym) for _, e in stage1]
    reps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
    body = [f"def {name}({args}):", f'    """{doc}"""', "    q1, q2, q3 = q"]
    used = set().union(*(e.free_symbols for _, e in reps), *(e.free_symbols for e in reduced))
    if uses_qd:
        body.append("    qd1, qd2, qd3 = qd")
    body.append("    mt, tx, ty, tz, im1, im2, im3, g0 = p")
    for i in range(N):
        if sym.s[i] in used:
            body.append(f"    s{i + 1} = sin(q{i + 1})")
        if sym.c[i] in used:
            body.append(f"    c{i + 1} = cos(q{i + 1})")
    assignments = [(str(lhs), _PRINTER.doprint(rhs)) for lhs, rhs in reps]
    assignments += [
        (var, _PRINTER.doprint(rhs)) for (var, _), rhs in zip(stage1, reduced, strict=True)
    ]
    trig = {f"{f}(q{i + 1})": f"{f[0]}{i + 1}" for i in range(N) for f in ("sin", "cos")}
    defined = {rhs: name for rhs, name in trig.items() if f"    {name} = {rhs}" in body}
    lines, outs = _without_aliases(assignments, [_PRINTER.doprint(e) for e in outputs], defined)
    body += [f"    {lhs} = {rhs}" for lhs, rhs in lines]
    body.append(f"    return ({', '.join(outs)},)")
    return "\n".join(body) + "\n"


_NAME = re.compile(r"\b[A-Za-z_][A-Za-z0-9_]*\b")


def _atom(text: str) -> bool:
    """A bare name or a float literal: nothing to compute."""
    try:
        float(text)
    except ValueError:
        return bool(_NAME.fullmatch(text))
    return True


def _without_aliases(
    assignments: list[tuple[str, str]], outputs: list[str], defined: dict[str, str]
) -> tuple[list[tuple[str, str]], list[str]]:
    """The assignments and outputs with no work done twice, evaluating the same numbers.

    Text-level, so that every remaining expression is evaluated exactly as printed
    (the same operations in the same order, hence the same bits):

    - an assignment of a bare name (``dl12 = x11``) or of a right-hand side computed
      before (``x0 = sin(q3)`` after ``s3 = sin(q3)``) is dropped and its name replaced
      by the earlier one in what follows;
    - an output printed the same as another (``D[1, 0]`` and ``D[0, 1]`` once the
      aliases of the symmetric link terms are gone) is computed once, as ``r<k>``.
    """
    rename: dict[str, str] = {}

    def sub(text: str) -> str:
        return _NAME.sub(lambda m: rename.get(m.group(0), m.group(0)), text)

    lines: list[tuple[str, str]] = []
    for lhs, rhs in assignments:
        rhs = sub(rhs)
        if _NAME.fullmatch(rhs):
            rename[lhs] = rhs
        elif rhs in defined:
            rename[lhs] = defined[rhs]
        else:
            defined[rhs] = lhs
            lines.append((lhs, rhs))
    outs = [sub(o) for o in outputs]
    repeated = [o for i, o in enumerate(outs) if o in outs[:i] and not _atom(o)]
    shared: dict[str, str] = {}
    for o in dict.fromkeys(repeated):
        shared[o] = f"r{len(shared) + 1}"
        lines.append((shared[o], o))
    return lines, [shared.get(o, o) for o in outs]


def _named(prefix: str, mat: sp.Matrix) -> tuple[list[tuple[str, sp.Expr]], sp.Matrix]:
    """Intermediate variables ``prefix<i><j>`` for the entries of ``mat`` and their matrix."""
    pairs = []
    syms = sp.zeros(*mat.shape)
    for i in range(mat.shape[0]):
        for j in range(mat.shape[1]):
            if mat[i, j] == 0:  # an identically zero entry stays 0: no products of it
                continue
            v = f"{prefix}{i + 1}{j + 1}" if mat.shape[1] > 1 else f"{prefix}{i + 1}"
            pairs.append((v, mat[i, j]))
            syms[i, j] = sp.Symbol(v, real=True)
    return pairs, syms


def generate_source(
    links: Sequence[DHLink],
    d4: float,
    *,
    docstring: str = DOCSTRING,
    constants: Mapping[str, str] | None = None,
) -> str:
    """Python source of the compiled model for the given parameters.

    The point-mass tool enters as ``D = D_l + m_t J_t^T J_t``,
    ``C = C_l + m_t J_t^T J_t'``, ``g = g_l + m_t g0 (row z of J_t)^T``, which is what
    Lagrange's equations give for a point mass; ``J_t`` and ``J_t'`` are derived with
    the tool location symbolic.

    Parameters
    ----------
    links : sequence of DHLink
        The three links: revolute, standard DH, no joint offset or flip.
    d4 : float
        Offset of the end point along z3 (m).
    docstring : str, optional
        The generated module's docstring (default :data:`DOCSTRING`); a caller that
        commits the module names itself and the robot here.
    constants : mapping of str to str, optional
        String constants written after the import, in order (e.g. a digest of the
        parameters, ``{"PARAMETER_DIGEST": ...}``); ``SYMPY_VERSION`` follows them.

    Returns
    -------
    str
        A module defining ``fkine``, ``jacobian``, ``jdot_qdot``, ``inertia``,
        ``coriolis``, ``coriolis_matrix``, ``gravity``, ``h``, ``energy``, ``tool_position``,
        ``tool_jacobian``, ``frames``, ``terms`` (D, h, J, J'q' together), ``h_at_wrist``
        and ``terms_at_wrist`` (the tool at the wrist centre), ``terms_fkine`` and
        ``terms_fkine_at_wrist`` (the terms and the wrist centre X together).
    """
    m = derive(links, d4)
    sym = m["symbols"]
    qd = sp.Matrix(sym.qd)
    mt, g0 = sym.mt, sym.g0
    for key in ("D", "C", "Cqd", "g"):  # link dynamics in compact trigonometric form
        m[key] = m[key].applyfunc(lambda e: _trig_form(e, sym))
    dl, Dl = _named("dl", m["D"])
    jt, Jt = _named("jt", m["Jt"])
    jtd, Jtdqd = _named("jtd", m["Jtdqd"])
    cl, Cl = _named("cl", m["C"])
    jtdot, Jtdot = _named("jtm", m["Jtdot"])
    hl, Hl = _named("hl", m["Cqd"] + m["g"])
    cql, Cql = _named("cq", m["Cqd"])
    gl, Gl = _named("gl", m["g"])
    j, Jm = _named("j", m["J"])
    jd, Jd = _named("jd", m["Jdqd"])
    xw, Xw = _named("xw", m["X"])
    ztool = sp.Matrix(Jt[2, :]).T
    D = Dl + mt * Jt.T * Jt
    H = Hl + mt * Jt.T * (Jtdqd + sp.Matrix([0, 0, g0]))
    G = Gl + mt * g0 * ztool
    Cqd = Cql + mt * Jt.T * Jtdqd
    C = Cl + mt * Jt.T * Jtdot
    D_w = Dl + mt * Jm.T * Jm
    H_w = Hl + mt * Jm.T * (Jd + sp.Matrix([0, 0, g0]))
    vl, Vl = _named("vl", sp.Matrix([m["V"]]))
    xt, Xt = _named("xt", m["Xt"])
    energy_out = [(qd.T * D * qd)[0, 0] / 2, Vl[0] + mt * g0 * Xt[2]]

    def direct(exprs: sp.Matrix) -> tuple[list[tuple[str, sp.Expr]], list[sp.Expr]]:
        pairs, syms = _named("o", sp.Matrix(list(exprs)))
        return pairs, list(syms)

    funcs = [
        ("fkine", False, *direct(m["X"]), "Wrist-centre position (3)."),
        ("jacobian", False, *direct(m["J"]), "Jacobian dX/dq, row-major (9)."),
        ("jdot_qdot", True, *direct(m["Jdqd"]), "J'(q, q') q' (3)."),
        ("inertia", False, dl + jt, list(D), "Joint-space inertia D(q), row-major (9)."),
        ("coriolis", True, cql + jt + jtd, list(Cqd), "C(q, q') q' (3)."),
        ("coriolis_matrix", True, cl + jt + jtdot, list(C), "C(q, q'), row-major (9)."),
        ("gravity", False, gl + jt, list(G), "Gravity torques g(q) = dV/dq (3)."),
        ("h", True, hl + jt + jtd, list(H), "h = C(q, q') q' + g(q) (3)."),
        ("energy", True, dl + jt + vl + xt, energy_out, "Kinetic, potential energy (2)."),
        ("tool_position", False, *direct(m["Xt"]), "Tool point position (3)."),
        ("tool_jacobian", False, *direct(m["Jt"]), "Tool point Jacobian, row-major (9)."),
        ("frames", False, *direct(m["frames"]), "Origins of frames 0-3, wrist centre (15)."),
        (
            "terms",
            True,
            dl + hl + j + jd + jt + jtd,
            list(D) + list(H) + list(Jm) + list(Jd),
            "D (9), h = C q' + g (3), J (9), J' q' (3) in one call (24).",
        ),
        # the same with the tool at the wrist centre (J_t = J), ignoring tx, ty, tz
        ("h_at_wrist", True, hl + j + jd, list(H_w), "h for a tool at the wrist centre (3)."),
        (
            "terms_at_wrist",
            True,
            dl + hl + j + jd,
            list(D_w) + list(H_w) + list(Jm) + list(Jd),
            "terms for a tool at the wrist centre (24).",
        ),
        # terms and the wrist centre together: a simulator's RK4 stage in one call
        (
            "terms_fkine",
            True,
            dl + hl + j + jd + jt + jtd + xw,
            list(D) + list(H) + list(Jm) + list(Jd) + list(Xw),
            "terms (24) and the wrist-centre position X (3) in one call (27).",
        ),
        (
            "terms_fkine_at_wrist",
            True,
            dl + hl + j + jd + xw,
            list(D_w) + list(H_w) + list(Jm) + list(Jd) + list(Xw),
            "terms_at_wrist (24) and the wrist-centre position X (3) in one call (27).",
        ),
    ]
    parts = [_header(docstring, {} if constants is None else constants)]
    for name, uses_qd, stage1, outputs, doc in funcs:
        parts.append("\n\n" + _emit(name, uses_qd, stage1, outputs, sym, doc))
    return "".join(parts)


def compile_functions(links: Sequence[DHLink], d4: float) -> dict[str, Any]:
    """Derive, generate and execute the code for the given parameters (slow: sympy).

    Parameters
    ----------
    links : sequence of DHLink
        The three links: revolute, standard DH, no joint offset or flip.
    d4 : float
        Offset of the end point along z3 (m).

    Returns
    -------
    dict
        The namespace of the generated module.
    """
    namespace: dict[str, Any] = {}
    exec(compile(generate_source(links, d4), "<fti_analysis arm codegen>", "exec"), namespace)
    return namespace


def display_equations(links: Sequence[DHLink], d4: float, digits: int = 4) -> dict[str, sp.Expr]:
    """Compact trigonometric forms of a few derived terms of the arm, for display.

    The tool is removed (``m_t = 0``); the armature inertias stay as the symbols
    ``im1, im2, im3`` and gravity as ``g0``; the numbers are rounded to ``digits``
    significant digits.  Keys: ``"D11"``, ``"D12"``, ``"D22"``, ``"D23"``, ``"D33"``,
    ``"g2"``, ``"g3"``, ``"X"`` (the wrist centre, a 3 x 1 matrix).

    Parameters
    ----------
    links : sequence of DHLink
        The three links: revolute, standard DH, no joint offset or flip.
    d4 : float
        Offset of the end point along z3 (m).
    digits : int
        Significant digits of the printed coefficients.

    Returns
    -------
    dict of sympy expressions
    """
    m = derive(links, d4)
    sym = m["symbols"]
    q = sym.q
    trig = {sym.s[i]: sp.sin(q[i]) for i in range(N)} | {sym.c[i]: sp.cos(q[i]) for i in range(N)}
    no_tool = {sym.mt: 0, sym.tx: 0, sym.ty: 0, sym.tz: 0}

    def show(e: sp.Expr) -> sp.Expr:
        e = sp.expand(sp.trigsimp(sp.expand(e.xreplace(no_tool).xreplace(trig))))
        numbers = [n for n in e.atoms(sp.Rational) if not n.is_Integer]
        return e.xreplace({n: sp.Float(n, digits) for n in numbers})

    D, g = m["D"], m["g"]
    out = {
        "D11": show(D[0, 0]),
        "D12": show(D[0, 1]),
        "D22": show(D[1, 1]),
        "D23": show(D[1, 2]),
        "D33": show(D[2, 2]),
        "g2": show(g[1]),
        "g3": show(g[2]),
    }
    out["X"] = m["X"].applyfunc(show)
    return out
