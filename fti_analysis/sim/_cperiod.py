"""The plant's RK4 control period in C, translated from the generated Python (private).

:mod:`fti_analysis.sim._period` writes one control period of the plant as straight-line
Python for each variant (joint count, closed-form 3 x 3 algebra or Cholesky, Coulomb
friction, the TCP velocity).  :func:`c_period_source` translates that very text, with
:mod:`ast`, statement by statement into one C function, so that the compiled simulator
runs the operations the Python runs, in the same order:

* every binary operation is written fully parenthesised, as Python's tree nests it;
* a division goes through ``pp_div``, which marks a zero divisor (where Python raises
  ZeroDivisionError) and the period then returns nonzero;
* the calls the Python makes (the arm's ``terms`` and ``kin``, the environment's force,
  the sensor's ``advance``, the general Coulomb solve ``coulomb_torque`` with
  ``cho_inverse`` and ``solve``) become calls of the C parts with the same contract
  (:mod:`fti_analysis.sim._ckernels`, :mod:`fti_analysis.sim._cenv`,
  :mod:`fti_analysis.sim._clinalg`, and :data:`COULOMB_C` here, a line-by-line port of
  :func:`fti_analysis.sim._plant.coulomb_torque`);
* ``raise`` (the Cholesky pivot test) returns nonzero.

Written by hand: no library translates Python to C with the same floating-point
operations; the translator covers exactly the statements the period generator writes
and refuses anything else.
"""

from __future__ import annotations

import ast
from functools import lru_cache

from ._period import _source

__all__ = ["c_period_source", "COULOMB_C", "PERIOD_SIGNATURE"]

#: The C function of one period (returns 0, or nonzero where Python would raise).
PERIOD_SIGNATURE = (
    "static int pp_period(const double *KP, double *MP, const double *PE, const double *PF, "
    "const double *PS, double *S, double t, double *q, double *qd, const double *tau, "
    "double T, int n_sub, const double *startF, const double *startJ)"
)

#: :func:`fti_analysis.sim._plant.coulomb_torque` with ``solver=solve``, line by line: ``f``
#: (n) gets the torques; nonzero where ``solve`` meets a zero pivot (ZeroDivisionError).
COULOMB_C = r"""
static int pp_coulomb(const double *A, const double *r, const double *qd, const double *cp,
                      const double *cn, double hs, int n, double *f) {
    double x[PP_NMAX];
    int S[PP_NMAX], keep[PP_NMAX], inS[PP_NMAX];
    double rhs[PP_NMAX], M[PP_NMAX * PP_NMAX], fS[PP_NMAX];
    int ns = 0;
    for (int i = 0; i < n; i++) {
        double v = qd[i];
        double c = v > 0.0 ? cp[i] : (v < 0.0 ? -cn[i] : 0.0);
        f[i] = c;
        x[i] = r[i] - c;
    }
    for (int i = 0; i < n; i++) {
        if (cp[i] != 0.0 || cn[i] != 0.0) {
            double v = qd[i];
            if (v != 0.0) {
                int row = i * n;
                double a = 0.0;
                for (int k = 0; k < n; k++) a += A[row + k] * x[k];
                if (!((v + hs * a) * v <= 0.0)) continue;
            }
            S[ns++] = i;
        }
    }
    if (ns == 0) return 0;
    while (ns > 0) {
        for (int j = 0; j < n; j++) inS[j] = 0;
        for (int k = 0; k < ns; k++) inS[S[k]] = 1;
        int m = 0;
        for (int k = 0; k < ns; k++) {
            int i = S[k], row = i * n;
            double ar = 0.0;
            for (int kk = 0; kk < n; kk++) ar += A[row + kk] * r[kk];
            double acc = 0.0;
            for (int j = 0; j < n; j++) if (!inS[j]) acc += A[row + j] * f[j];
            if (hs == 0.0) return 1;
            rhs[k] = ar + qd[i] / hs - acc;
            for (int kk = 0; kk < ns; kk++) M[m++] = A[row + S[kk]];
        }
        if (la_solve(M, rhs, ns, fS)) return 1;
        int nk = 0;
        for (int k = 0; k < ns; k++) {
            int i = S[k];
            double fk = fS[k];
            if (fk > cp[i] || fk < -cn[i]) f[i] = fk > 0.0 ? cp[i] : -cn[i];
            else keep[nk++] = i;
        }
        if (nk == ns) {
            for (int k = 0; k < ns; k++) f[S[k]] = fS[k];
            break;
        }
        ns = nk;
        for (int k = 0; k < nk; k++) S[k] = keep[k];
    }
    return 0;
}
"""

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.BitOr: "|"}
_CMPOPS = {ast.Gt: ">", ast.Lt: "<", ast.GtE: ">=", ast.LtE: "<=", ast.Eq: "==", ast.NotEq: "!="}
_INTS = {"S_", "keep_", "s_"}
_ARRAYS = {"D", "h", "p", "_R", "J", "_jd", "v", "F1", "F2", "F3", "F4", "_q", "_qd"}


class _Unsupported(NotImplementedError):
    pass


def _expr(e: ast.expr) -> str:
    if isinstance(e, ast.BinOp):
        if isinstance(e.op, ast.Div):
            return f"pp_div({_expr(e.left)}, {_expr(e.right)}, &err_)"
        op = _BINOPS.get(type(e.op))
        if op is None:
            raise _Unsupported(ast.dump(e))
        return f"({_expr(e.left)} {op} {_expr(e.right)})"
    if isinstance(e, ast.UnaryOp):
        if isinstance(e.op, ast.USub):
            return f"(-{_expr(e.operand)})"
        if isinstance(e.op, ast.Not):
            return f"(!{_expr(e.operand)})"
        raise _Unsupported(ast.dump(e))
    if isinstance(e, ast.BoolOp):
        op = " || " if isinstance(e.op, ast.Or) else " && "
        return "(" + op.join(_expr(v) for v in e.values) + ")"
    if isinstance(e, ast.Compare):
        if len(e.ops) != 1:
            raise _Unsupported(ast.dump(e))
        return f"({_expr(e.left)} {_CMPOPS[type(e.ops[0])]} {_expr(e.comparators[0])})"
    if isinstance(e, ast.IfExp):
        return f"({_expr(e.test)} ? {_expr(e.body)} : {_expr(e.orelse)})"
    if isinstance(e, ast.Name):
        return e.id
    if isinstance(e, ast.Constant) and type(e.value) in (int, float):
        r = repr(float(e.value)) if isinstance(e.value, float) else repr(e.value)
        if r in ("inf", "-inf", "nan"):
            raise _Unsupported(r)
        return r
    if isinstance(e, ast.Subscript) and isinstance(e.value, ast.Name):
        return f"{e.value.id}[{_expr(e.slice)}]"
    if isinstance(e, ast.Call) and isinstance(e.func, ast.Name) and e.func.id == "sqrt":
        return f"sqrt({_expr(e.args[0])})"
    raise _Unsupported(ast.dump(e))


def _names(t: ast.expr) -> list[str]:
    return [el.id for el in t.elts] if isinstance(t, ast.Tuple) else [t.id]


class _Translator:
    def __init__(self, n: int, needs_v: bool) -> None:
        self.n = n
        self.needs_v = needs_v
        self.doubles: set[str] = set()
        self.out: list[str] = []

    def emit(self, ind: int, text: str) -> None:
        self.out.append("    " * ind + text)

    def block(self, body: list[ast.stmt], ind: int) -> None:
        for st in body:
            self.stmt(st, ind)

    def assign_name(self, name: str, value: str, ind: int) -> None:
        if name not in _INTS and name not in _ARRAYS:
            self.doubles.add(name)
        self.emit(ind, f"{name} = {value};")

    def stmt(self, st: ast.stmt, ind: int) -> None:  # noqa: C901 - one case per shape
        n = self.n
        if isinstance(st, ast.Assign):
            tgt, val = st.targets[0], st.value
            names = _names(tgt)
            if (
                isinstance(val, ast.Call)
                and isinstance(val.func, ast.Name)
                and val.func.id != "sqrt"
            ):
                fn = val.func.id
                args = [] if fn == "coulomb_torque" else [_expr(a) for a in val.args]
                if fn == "terms":
                    call = f"plant_terms(KP, MP, {args[0]}, {args[1]}, D, h)"
                    self.emit(ind, f"if ({call}) return 1;")
                    return
                if fn == "kin":
                    self.emit(ind, f"if (plant_kin(KP, MP, {args[0]}, {args[1]}, p, _R, J, _jd)) "
                                   "return 1;")  # fmt: skip
                    return
                if fn == "contact":
                    v = "v" if self.needs_v else "pp_zero3"
                    self.emit(ind, f"if (env_force(PE, {args[0]}, p, {v}, {names[0]})) return 1;")
                    return
                if fn == "coulomb_torque":
                    inv = val.args[0]
                    Lvals = [_expr(e) for e in inv.args[0].elts]
                    self.emit(ind, "{")
                    self.emit(ind + 1, f"double Lf_[{n * n}] = {{{', '.join(Lvals)}}};")
                    self.emit(ind + 1, f"double A_[{n * n}], r_[{n}], qv_[{n}], c_[{n}];")
                    self.emit(ind + 1, f"if (la_cho_inverse(Lf_, {n}, A_)) return 1;")
                    for j, e in enumerate(val.args[1].elts):
                        self.emit(ind + 1, f"r_[{j}] = {_expr(e)};")
                    for j, e in enumerate(val.args[2].elts):
                        self.emit(ind + 1, f"qv_[{j}] = {_expr(e)};")
                    self.emit(ind + 1, f"if (pp_coulomb(A_, r_, qv_, PF + {n}, PF + {2 * n}, "
                                       f"hs, {n}, c_)) return 1;")  # fmt: skip
                    for j, name in enumerate(names):
                        self.doubles.add(name)
                        self.emit(ind + 1, f"{name} = c_[{j}];")
                    self.emit(ind, "}")
                    return
                raise _Unsupported(ast.dump(st))
            if isinstance(val, ast.ListComp):  # q0, q1, ... = [float(v) for v in q]
                src = val.generators[0].iter.id
                for i, name in enumerate(names):
                    self.assign_name(name, f"{src}[{i}]", ind)
                return
            if isinstance(val, ast.Name):  # f0, f1, f2 = F1 / F1, J = start / unpack
                if val.id == "start":
                    self.emit(ind, f"for (int i_ = 0; i_ < 3; i_++) {names[0]}[i_] = startF[i_];")
                    self.emit(ind, f"for (int i_ = 0; i_ < {3 * n}; i_++) J[i_] = startJ[i_];")
                    return
                if val.id in _ARRAYS:
                    for i, name in enumerate(names):
                        self.assign_name(name, f"{val.id}[{i}]", ind)
                    return
                for name in names:
                    self.assign_name(name, val.id, ind)
                return
            if isinstance(val, ast.Constant) and val.value is None:
                if names == ["start"]:
                    self.emit(ind, "startF = NULL;")
                return  # v = None: the environment ignores the velocity
            if isinstance(val, ast.Tuple) and isinstance(tgt, ast.Tuple):
                elts = val.elts
                if all(isinstance(e, ast.List) for e in elts):  # _q, _qd = [..], [..]
                    for name, lst in zip(names, elts, strict=True):
                        for i, e in enumerate(lst.elts):
                            self.emit(ind, f"{name}[{i}] = {_expr(e)};")
                    return
                # a, b = x, y: the right side reads none of the left (checked)
                reads = {x.id for e in elts for x in ast.walk(e) if isinstance(x, ast.Name)}
                if reads & set(names):
                    raise _Unsupported(ast.unparse(st))
                for name, e in zip(names, elts, strict=True):
                    self.assign_name(name, _expr(e), ind)
                return
            if isinstance(val, ast.Tuple) and len(names) == 1 and names[0] == "v":
                for i, e in enumerate(val.elts):
                    self.emit(ind, f"v[{i}] = {_expr(e)};")
                return
            self.assign_name(names[0], _expr(val), ind)
            return
        if isinstance(st, ast.AugAssign) and isinstance(st.op, ast.BitOr):
            self.emit(ind, f"{st.target.id} |= {_expr(st.value)};")
            return
        if isinstance(st, ast.If):
            test = st.test
            if (
                isinstance(test, ast.Compare)
                and isinstance(test.left, ast.Name)
                and isinstance(test.ops[0], ast.IsNot)
            ):
                cond = {"start": "startF != NULL", "sensor": "S != NULL"}[test.left.id]
            else:
                cond = _expr(test)
            self.emit(ind, f"if ({cond}) {{")
            self.block(st.body, ind + 1)
            orelse = st.orelse
            while len(orelse) == 1 and isinstance(orelse[0], ast.If):
                self.emit(ind, f"}} else if ({_expr(orelse[0].test)}) {{")
                self.block(orelse[0].body, ind + 1)
                orelse = orelse[0].orelse
            if orelse:
                self.emit(ind, "} else {")
                self.block(orelse, ind + 1)
            self.emit(ind, "}")
            return
        if isinstance(st, ast.While):
            self.emit(ind, f"while ({_expr(st.test)}) {{")
            self.block(st.body, ind + 1)
            self.emit(ind, "}")
            return
        if isinstance(st, ast.Break):
            self.emit(ind, "break;")
            return
        if isinstance(st, ast.Raise):
            self.emit(ind, "return 2;")
            return
        if isinstance(st, ast.For):  # for s_ in range(n_sub)
            self.emit(ind, f"for (int {st.target.id} = 0; {st.target.id} < n_sub; "
                           f"{st.target.id}++) {{")  # fmt: skip
            self.block(st.body, ind + 1)
            self.emit(ind + 1, "if (err_) return 3;")
            self.emit(ind, "}")
            return
        if isinstance(st, ast.Expr) and isinstance(st.value, ast.Call):  # sensor.advance(...)
            call = st.value
            if isinstance(call.func, ast.Attribute) and call.func.attr == "advance":
                fm = ", ".join(_expr(e) for e in call.args[0].elts)
                self.emit(ind, f"{{ double fm_[3] = {{{fm}}};")
                self.emit(ind, "  if (sensor_advance(PS, S, fm_)) return 1; }")
                return
        if isinstance(st, ast.Return):
            for j in range(n):
                self.emit(ind, f"q[{j}] = q{j}; qd[{j}] = qd{j};")
            self.emit(ind, "return err_ ? 3 : 0;")
            return
        raise _Unsupported(ast.unparse(st))


@lru_cache(maxsize=32)
def c_period_source(n: int, closed: bool, coulomb: bool, needs_v: bool) -> str:
    """The C text of :data:`PERIOD_SIGNATURE` for one variant of the Python period.

    Parameters
    ----------
    n : int
        Joints.
    closed, coulomb, needs_v : bool
        As :func:`fti_analysis.sim._period.period_function`'s ``closed``, ``coulomb``,
        ``needs_velocity``.

    Returns
    -------
    str
        ``pp_div``, :data:`COULOMB_C` (with Coulomb friction, n != 3) and ``pp_period``;
        it calls ``plant_terms``, ``plant_kin``, ``env_force``, ``sensor_advance`` and
        ``la_cho_inverse``/``la_solve``, defined by the other parts.
    """
    tree = ast.parse(_source(n, closed, coulomb, needs_v))
    make = tree.body[0]
    period = next(s for s in make.body if isinstance(s, ast.FunctionDef))
    tr = _Translator(n, needs_v)
    head = []
    # vv0.., cp0.., cn0.. from the friction array PF = (viscous, cp, cn)
    for k, prefix in enumerate(("vv", "cp", "cn")):
        for j in range(n):
            head.append(f"    const double {prefix}{j} = PF[{k * n + j}]; (void){prefix}{j};")
    tr.block(period.body, 1)
    decl = sorted(tr.doubles - {f"{p}{j}" for p in ("vv", "cp", "cn") for j in range(n)})
    lines = [
        "#include <math.h>",
        "#include <stddef.h>",
        f"#define PP_NMAX {max(n, 1)}",
        "static const double pp_zero3[3] = {0.0, 0.0, 0.0};",
        "static double pp_div(double a, double b, int *err) {",
        "    if (b == 0.0) { *err = 1; return 0.0; }",
        "    return a / b;",
        "}",
    ]
    if coulomb and not closed:
        lines.append(COULOMB_C)
    lines.append(PERIOD_SIGNATURE + " {")
    lines.append("    int err_ = 0;")
    lines.append("    int S_ = 0, keep_ = 0;")
    lines.append(f"    double D[{n * n}], h[{n}], p[3], _R[9], J[{6 * n}], _jd[6], v[3];")
    lines.append(f"    double F1[3], F2[3], F3[3], F4[3], _q[{n}], _qd[{n}];")
    for i in range(0, len(decl), 8):
        lines.append("    double " + ", ".join(decl[i : i + 8]) + ";")
    lines.append("    (void)S_; (void)keep_; (void)_R; (void)_jd; (void)v; (void)p;")
    lines.extend(head)
    lines.extend(tr.out)
    lines.append("}")
    return "\n".join(lines) + "\n"
