"""The robot kernels of the compiled simulator: ``terms`` and ``kin`` in C (private).

:func:`c_kernel` turns an arm's fast functions (``unchecked_functions()``: ``terms(q,
qd) -> (D, h)`` and ``kin(q, qd) -> (p, R, J, jdqd)``) into C that gives the same
floats bit for bit, under the compile flags of :mod:`fti_analysis.sim._cbuild`:

* :class:`fti_analysis.robot.SerialArm` built with the code-generating backend: its
  kernels are straight-line Python (:mod:`fti_analysis.robot._codegen`, the text in
  ``arm._f["source"]``), read here with :mod:`ast` and written out as C expression by
  expression, fully parenthesised, so that every operation and its order are Python's;
* an arm that describes its kernel itself through a duck-typed ``_c_kernel_spec(functions)``
  method (the catalogue's Sec. VII three-link arm, :class:`fti_analysis.paper.arm.Arm`: one
  fused kernel giving D, h, J, J' q' and the wrist centre, a runtime tuple ``p``, and a
  memo that returns the last evaluation when ``(q, qd)`` equal the last call's by
  value), reproduced here with the memo kept in the caller's array ``M``.

Every float literal of the Python becomes ``K[i]`` (one entry per occurrence, in the
order of the text, not merged by value): the C text holds no parameter value, only the
structure of the code (which terms the generator folded away), so arms that differ only
in their numbers (a Monte Carlo over tool masses) share one compiled library.  The C
returns nonzero where an output, or a value no output uses, is not finite: Python's
``math.sin(inf)`` raises ValueError, C's gives NaN, which reaches the outputs through
``+``, ``-``, ``*``; a ``/`` has its divisor tested for 0 (ZeroDivisionError).

Written by hand (about 300 lines): the generated code is a small subset of Python
(assignments, ``+ - * /``, unary minus, float literals, ``sin``, ``cos``, ``sqrt``, tuple
unpacking and tuple returns), and no library translates Python to C with CPython's
floats bit for bit (numba rewrites ``x ** 2.0`` and int powers; see the plan of the
compiled simulator).
"""

from __future__ import annotations

import ast
import math
import re
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

from ._cbuild import CompiledUnavailable

__all__ = ["CKernel", "c_kernel"]

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_CALLS = {"sin": "sin", "cos": "cos", "sqrt": "sqrt"}
_OPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/"}


@dataclass(frozen=True)
class CKernel:
    """The C of one arm's ``terms`` and ``kin``, its constants and its memo.

    Attributes
    ----------
    prefix : str
        The start of the C names: the text defines ``{prefix}_terms`` and
        ``{prefix}_kin`` (static), and static helpers named ``{prefix}_...``.
    n : int
        Joints.
    rows : int
        6 when ``kin`` gives an orientation ``R`` (a SerialArm: pose task), 3 when ``R``
        is None (the Sec. VII arm: position task); the rows of ``J`` and ``jdqd``.
    source : str
        The C text (``#include <math.h>`` at its top).
    K : tuple of float
        The constants the text reads, ``K[i]``: for a SerialArm the float literals of
        the generated ``terms`` then ``kin`` in the order of the text; for the Sec. VII
        arm the runtime tuple ``p`` (8 floats) then the kernel's literals.
    memo_size : int
        Doubles of the memo state ``M`` (0: no memo, ``M`` is not read and may be NULL;
        33 for the Sec. VII arm: the last ``q`` (3), ``qd`` (3) and evaluation (27)).

    Notes
    -----
    The C functions (``P`` the prefix)::

        static int P_terms(const double *K, double *M, const double *q, const double *qd,
                           double *D /* n*n row major */, double *h /* n */);
        static int P_kin(const double *K, double *M, const double *q, const double *qd,
                         double *p /* 3 */, double *R /* 9; untouched when rows == 3 */,
                         double *J /* rows*n row major */, double *jdqd /* rows */);

    each returning 0, or nonzero where Python would raise or a result is not finite
    (then the outputs are unspecified and the memo is unchanged).
    """

    prefix: str
    n: int
    rows: int
    source: str
    K: tuple
    memo_size: int
    _get_memo: Callable[[], tuple] | None = field(default=None, repr=False, compare=False)
    _set_memo: Callable[..., None] | None = field(default=None, repr=False, compare=False)

    def memo_initial(self) -> list[float]:
        """The Python kernel's memo now, as the ``memo_size`` doubles of ``M``.

        ``[q (3), qd (3), r (27)]``; NaN where the memo is empty (NaN never equals,
        so the C evaluates on its first call, as the Python does).  ``[]`` without a memo.
        """
        if self._get_memo is None:
            return []
        q, qd, r = self._get_memo()
        rest = self.memo_size - 6
        r = list(r) if len(r) == rest else [math.nan] * rest
        return [float(x) for x in (*q, *qd, *r)]

    def memo_write_back(self, M: Sequence[float]) -> None:
        """Leave on the Python kernel the memo ``M`` holds (the C run's final state).

        Nothing changes when ``M`` equals :meth:`memo_initial` bit for bit (the C
        stored nothing: the Python memo, an empty one included, stays as it is).
        """
        if self._get_memo is None:
            return
        m = [float(M[i]) for i in range(self.memo_size)]
        if _bits(m) == _bits(self.memo_initial()):
            return
        self._set_memo(tuple(m[0:3]), tuple(m[3:6]), tuple(m[6:]))


def _bits(xs: Sequence[float]) -> bytes:
    return struct.pack(f"<{len(xs)}d", *xs)


# --- the translator ------------------------------------------------------------------
class _Translator:
    """Straight-line Python functions to C statements, literals collected into ``K``."""

    def __init__(self, K: list[float]) -> None:
        self.K = K

    def expr(self, e: ast.expr, names: dict[str, str], divisors: list[str]) -> str:
        if isinstance(e, ast.BinOp) and type(e.op) in _OPS:
            a = self.expr(e.left, names, divisors)
            b = self.expr(e.right, names, divisors)
            if isinstance(e.op, ast.Div):
                divisors.append(b)
            return f"({a} {_OPS[type(e.op)]} {b})"
        if isinstance(e, ast.UnaryOp) and isinstance(e.op, ast.USub):
            return f"(-{self.expr(e.operand, names, divisors)})"
        if isinstance(e, ast.UnaryOp) and isinstance(e.op, ast.UAdd):
            return self.expr(e.operand, names, divisors)
        if isinstance(e, ast.Name):
            if e.id not in names:
                raise _Unsupported(f"the name {e.id!r} is read before it is assigned")
            return names[e.id]
        if isinstance(e, ast.Constant) and type(e.value) is float:
            if not math.isfinite(e.value):  # not printable by repr() as Python source
                raise _Unsupported(f"the literal {e.value!r}")
            self.K.append(e.value)
            return f"K[{len(self.K) - 1}]"
        if (
            isinstance(e, ast.Call)
            and isinstance(e.func, ast.Name)
            and e.func.id in _CALLS
            and len(e.args) == 1
            and not e.keywords
        ):
            return f"{_CALLS[e.func.id]}({self.expr(e.args[0], names, divisors)})"
        raise _Unsupported(f"the expression {ast.unparse(e)!r}")

    def function(
        self,
        fn: ast.FunctionDef,
        inputs: dict[str, Callable[[int], str]],
    ) -> tuple[list[str], list[str]]:
        """C statements of one function's body and the C expressions of its results.

        ``inputs`` maps an argument name to the C text of its element ``i``.  Returns
        the statements (assignments and the checks of the divisors) and the flat list of
        the returned values, each a C expression.
        """
        names: dict[str, str] = {}
        body: list[str] = []
        assigned: list[tuple[str, str]] = []  # (python name, C name) of computed values
        used: set[str] = set()
        ret = None
        stmts = list(fn.body)
        if stmts and isinstance(stmts[0], ast.Expr) and isinstance(stmts[0].value, ast.Constant):
            stmts = stmts[1:]  # the docstring
        for st in stmts:
            if ret is not None:
                raise _Unsupported("a statement after the return")
            if isinstance(st, ast.Assign) and len(st.targets) == 1:
                tgt, val = st.targets[0], st.value
                if isinstance(tgt, ast.Tuple):  # q1, q2, q3 = q
                    if not (isinstance(val, ast.Name) and val.id in inputs):
                        raise _Unsupported(f"the unpacking {ast.unparse(st)!r}")
                    for i, el in enumerate(tgt.elts):
                        if not isinstance(el, ast.Name):
                            raise _Unsupported(f"the unpacking {ast.unparse(st)!r}")
                        names[el.id] = inputs[val.id](i)
                    continue
                if not isinstance(tgt, ast.Name):
                    raise _Unsupported(f"the assignment {ast.unparse(st)!r}")
                used |= {n.id for n in ast.walk(val) if isinstance(n, ast.Name)}
                divisors: list[str] = []
                text = self.expr(val, names, divisors)
                for d in divisors:  # Python: ZeroDivisionError
                    body.append(f"if ({d} == 0.0) return 2;")
                k = sum(py == tgt.id for py, _ in assigned)
                cname = f"v_{tgt.id}" + (f"__{k + 1}" if k else "")  # SSA: one per value
                body.append(f"const double {cname} = {text};")
                names[tgt.id] = cname
                assigned.append((tgt.id, cname))
            elif isinstance(st, ast.Return) and st.value is not None:
                ret = st.value
            else:
                raise _Unsupported(f"the statement {ast.unparse(st)!r}")
        if ret is None:
            raise _Unsupported(f"{fn.name} returns nothing")
        used |= {n.id for n in ast.walk(ret) if isinstance(n, ast.Name)}
        parts = ret.elts if isinstance(ret, ast.Tuple) else [ret]
        flat: list[ast.expr] = []
        for part in parts:
            flat.extend(part.elts if isinstance(part, ast.Tuple) else [part])
        results = []
        for v in flat:
            divisors = []
            results.append(self.expr(v, names, divisors))
            body.extend(f"if ({d} == 0.0) return 2;" for d in divisors)
        # a value no result reads: Python raised if it came from sin(inf) (checked here;
        # a value that a result reads carries its NaN or inf to the result, checked there)
        last = {py: c for py, c in assigned}
        for py, c in assigned:
            if py not in used or last[py] != c:
                body.append(f"if (!isfinite({c})) return 1;")
        return body, results


class _Unsupported(Exception):
    pass


def _parse(source: str) -> dict[str, ast.FunctionDef]:
    return {f.name: f for f in ast.parse(source).body if isinstance(f, ast.FunctionDef)}


def _check_prefix(prefix: str) -> None:
    if not isinstance(prefix, str) or not _IDENT.fullmatch(prefix):
        raise ValueError(f"prefix must be a C identifier, got {prefix!r}")


def _signature(prefix: str, which: str) -> str:
    if which == "terms":
        out = "double *D, double *h"
    else:
        out = "double *p, double *R, double *J, double *jdqd"
    return (
        f"static int {prefix}_{which}(const double *K, double *M, const double *q, "
        f"const double *qd, {out})"
    )


def _finite_loops(arrays: Sequence[tuple[str, int]]) -> list[str]:
    return [
        f"for (int i = 0; i < {size}; i++) if (!isfinite({a}[i])) return 1;" for a, size in arrays
    ]


def _inputs(nq: int) -> dict[str, Callable[[int], str]]:
    def q(i: int) -> str:
        if i >= nq:
            raise _Unsupported(f"more than {nq} joint values unpacked")
        return f"q[{i}]"

    def qd(i: int) -> str:
        if i >= nq:
            raise _Unsupported(f"more than {nq} joint values unpacked")
        return f"qd[{i}]"

    return {"q": q, "qd": qd}


# --- SerialArm (the code-generating backend) -----------------------------------------
@lru_cache(maxsize=32)
def _serial_c(source: str, prefix: str, n: int) -> tuple[str, tuple]:
    """C text and K of a generated ``terms`` and ``kin`` (cached by the source text)."""
    fns = _parse(source)
    K: list[float] = []
    tr = _Translator(K)
    out = ["#include <math.h>", ""]
    # terms(q, qd) -> (D flat, h)
    body, res = tr.function(fns["terms"], _inputs(n))
    if len(res) != n * n + n:
        raise _Unsupported(f"terms returns {len(res)} values, not {n * n + n}")
    lines = [*body]
    lines += [f"D[{i}] = {v};" for i, v in enumerate(res[: n * n])]
    lines += [f"h[{i}] = {v};" for i, v in enumerate(res[n * n :])]
    lines += _finite_loops([("D", n * n), ("h", n)])
    out += [_signature(prefix, "terms"), "{", "    (void)K; (void)M; (void)qd;"]
    out += [f"    {line}" for line in lines] + ["    return 0;", "}", ""]
    # kin(q, qd) -> (p, R, J, jdqd)
    body, res = tr.function(fns["kin"], _inputs(n))
    sizes = (("p", 3), ("R", 9), ("J", 6 * n), ("jdqd", 6))
    if len(res) != sum(s for _, s in sizes):
        raise _Unsupported(f"kin returns {len(res)} values, not {sum(s for _, s in sizes)}")
    lines = [*body]
    k = 0
    for name, size in sizes:
        lines += [f"{name}[{i}] = {res[k + i]};" for i in range(size)]
        k += size
    lines += _finite_loops(sizes)
    out += [_signature(prefix, "kin"), "{", "    (void)K; (void)M; (void)qd;"]
    out += [f"    {line}" for line in lines] + ["    return 0;", "}", ""]
    return "\n".join(out), tuple(K)


def _serial_kernel(arm, prefix: str, functions) -> CKernel:
    f = arm._f
    if getattr(arm, "backend", None) != "codegen" or "source" not in f:
        raise CompiledUnavailable(
            "the compiled simulator covers SerialArm(backend='codegen') and paper.arm.Arm "
            f"arms; got a {getattr(arm, 'backend', '?')}-backed SerialArm (from_urdf(..., "
            "backend='codegen') builds one it covers)"
        )
    if getattr(arm, "_no_inertia", ()):
        raise CompiledUnavailable(
            "the compiled simulator needs an arm's dynamics; this SerialArm has no "
            f"inertial data for {', '.join(map(repr, arm._no_inertia))}"
        )
    if functions is None:
        functions = arm.unchecked_functions()
    terms, kin = functions
    if terms is not f["terms"] or kin is not f["kin"]:
        raise CompiledUnavailable(
            "the compiled simulator runs a SerialArm's own generated terms and kin; the "
            "functions given are not this arm's unchecked_functions()"
        )
    try:
        source, K = _serial_c(f["source"], prefix, arm.n)
    except (_Unsupported, KeyError) as exc:
        raise CompiledUnavailable(
            f"the compiled simulator cannot translate this SerialArm's generated code: {exc}"
        ) from None
    return CKernel(prefix=prefix, n=arm.n, rows=6, source=source, K=K, memo_size=0)


# --- an arm describing its kernel (the Sec. VII arm) ---------------------------------
@lru_cache(maxsize=16)
def _fused_c(
    source: str, name: str, prefix: str, n: int, n_p: int, slices: tuple, rows: int
) -> tuple[str, tuple, int]:
    """C of one fused kernel ``name(q, qd, p)`` with a by-value memo; (text, K literals,
    outputs)."""
    fns = _parse(source)
    if name not in fns:
        raise _Unsupported(f"no function {name!r} in the kernel's source")
    fn = fns[name]
    args = [a.arg for a in fn.args.args]
    if len(args) != 3:
        raise _Unsupported(f"{name} takes {len(args)} arguments, not (q, qd, p)")
    K: list[float] = [math.nan] * n_p  # the runtime tuple p, filled by the caller

    def pk(i: int) -> str:
        if i >= n_p:
            raise _Unsupported(f"more than {n_p} parameters unpacked")
        return f"K[{i}]"

    inputs = _inputs(n)
    inputs = {args[0]: inputs["q"], args[1]: inputs["qd"], args[2]: pk}
    body, res = _Translator(K).function(fn, inputs)
    m = len(res)
    cond = " && ".join(
        [f"q[{i}] == M[{i}]" for i in range(n)] + [f"qd[{i}] == M[{n + i}]" for i in range(n)]
    )
    out = ["#include <math.h>", ""]
    out += [
        f"static int {prefix}_eval(const double *K, double *M, const double *q, const double *qd)",
        "{",
        f"    if ({cond}) return 0;  /* the memo: the last evaluation, compared by value */",
        f"    double r[{m}];",
    ]
    out += [f"    {line}" for line in body]
    out += [f"    r[{i}] = {v};" for i, v in enumerate(res)]
    out += [f"    for (int i = 0; i < {m}; i++) if (!isfinite(r[i])) return 1;"]
    out += [f"    for (int i = 0; i < {n}; i++) {{ M[i] = q[i]; M[{n} + i] = qd[i]; }}"]
    out += [f"    for (int i = 0; i < {m}; i++) M[{2 * n} + i] = r[i];", "    return 0;", "}", ""]
    sl = dict(slices)

    def copy(dest: str, key: str) -> str:
        a, b = sl[key]
        return f"for (int i = 0; i < {b - a}; i++) {dest}[i] = M[{2 * n + a} + i];"

    for which, parts in (("terms", ("D", "h")), ("kin", ("p", "J", "jdqd"))):
        out += [_signature(prefix, which), "{"]
        if which == "kin":
            out += ["    (void)R;"]
        out += [f"    int s = {prefix}_eval(K, M, q, qd);", "    if (s) return s;"]
        out += [f"    {copy(d, d)}" for d in parts]
        out += ["    return 0;", "}", ""]
    return "\n".join(out), tuple(K[n_p:]), m


def _spec_kernel(arm, prefix: str, functions) -> CKernel:
    if functions is None:
        functions = arm.unchecked_functions()
    spec = arm._c_kernel_spec(tuple(functions))
    n, rows = int(spec["n"]), int(spec["rows"])
    params = tuple(float(x) for x in spec["p"])
    slices = tuple(sorted((k, tuple(v)) for k, v in spec["slices"].items()))
    need = {"D": n * n, "h": n, "p": 3, "J": rows * n, "jdqd": rows}
    if rows != 3 or {k: b - a for k, (a, b) in slices} != need:
        raise CompiledUnavailable(f"the kernel's outputs {dict(slices)} are not D, h, p, J, jdqd")
    try:
        source, lits, m = _fused_c(
            spec["source"], spec["name"], prefix, n, len(params), slices, rows
        )
    except _Unsupported as exc:
        raise CompiledUnavailable(
            f"the compiled simulator cannot translate {type(arm).__name__}'s kernel: {exc}"
        ) from None
    if max(b for _, (_, b) in slices) > m:
        raise CompiledUnavailable(f"the kernel gives {m} values, fewer than its slices read")
    return CKernel(
        prefix=prefix,
        n=n,
        rows=rows,
        source=source,
        K=params + lits,
        memo_size=2 * n + m,
        _get_memo=spec["get_memo"],
        _set_memo=spec["set_memo"],
    )


def c_kernel(arm, prefix: str, functions=None) -> CKernel:
    """The C of an arm's ``terms`` and ``kin`` (see :class:`CKernel`).

    Parameters
    ----------
    arm : SerialArm or an arm with ``_c_kernel_spec``
        A :class:`fti_analysis.robot.SerialArm` with the code-generating backend, or an
        arm whose ``_c_kernel_spec(functions)`` describes its kernel (the catalogue's
        Sec. VII arm): a dict with ``source`` (Python text holding the function),
        ``name``, ``n``, ``rows`` (3), ``p`` (the runtime tuple), ``slices`` (output
        name -> (start, stop) in the kernel's flat result, for ``D``, ``h``, ``p``,
        ``J``, ``jdqd``), ``get_memo()`` -> ``(q, qd, r)`` and ``set_memo(q, qd, r)``.
    prefix : str
        The start of the C names (``"plant"``, ``"model"``).
    functions : (terms, kin), optional
        The pair the run uses (``arm.unchecked_functions()`` called once by the caller:
        an arm's memo belongs to that pair); default: call it.

    Returns
    -------
    CKernel

    Raises
    ------
    CompiledUnavailable
        For an arm this does not cover (a pinocchio-backed SerialArm, one without
        inertial data, another class), or functions that are not the arm's own.
    """
    _check_prefix(prefix)
    from ..robot.serial import SerialArm

    if isinstance(arm, SerialArm):
        return _serial_kernel(arm, prefix, functions)
    if callable(getattr(arm, "_c_kernel_spec", None)):
        return _spec_kernel(arm, prefix, functions)
    raise CompiledUnavailable(
        "the compiled simulator covers SerialArm(backend='codegen') and paper.arm.Arm "
        f"arms; got a {type(arm).__name__}"
    )


def standalone(kernel: CKernel) -> tuple[str, str]:
    """A library of one kernel for tests and benchmarks: ``(source, cdef)`` exporting
    ``{prefix}_terms_x`` and ``{prefix}_kin_x``, the static functions' twins."""
    P = kernel.prefix
    args = "const double *K, double *M, const double *q, const double *qd"
    wrap = f"""
int {P}_terms_x({args}, double *D, double *h)
{{ return {P}_terms(K, M, q, qd, D, h); }}
int {P}_kin_x({args}, double *p, double *R, double *J, double *jdqd)
{{ return {P}_kin(K, M, q, qd, p, R, J, jdqd); }}
"""
    cdef = (
        f"int {P}_terms_x({args}, double *D, double *h);\n"
        f"int {P}_kin_x({args}, double *p, double *R, double *J, double *jdqd);\n"
    )
    return kernel.source + wrap, cdef
