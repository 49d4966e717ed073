"""The plant's RK4 control period as straight-line code for n joints (generated, private).

One control period of :class:`fti_analysis.sim.Plant` -- ``n_sub`` classical
Runge-Kutta substeps with the torque held, the environment's force at every stage, the
Coulomb stick/slip friction fixed per substep -- written out once per joint count (and
per variant: closed-form 3 x 3 algebra or Cholesky; with or without Coulomb friction,
the TCP velocity, a sensor) as plain Python on scalars, then compiled with
:func:`exec` and cached.  The operations are those of the loops they replace, in the
same order (Cholesky column by column, forward then backward substitution, sums from
the left), so that a run gives the same floats bit for bit; only Python's overhead of
lists, comprehensions and calls is gone (measured in ``benchmarks/bench_simulation.py``).

Written by hand because no library generates a hybrid sampled-data integrator with
stick/slip friction; the arm's own kernels are generated the same way
(:mod:`fti_analysis.robot._codegen`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache

from .._smalllinalg import cho_inverse, solve

__all__ = ["period_function"]


def _names(prefix: str, n: int) -> list[str]:
    return [f"{prefix}{j}" for j in range(n)]


def _balance(lines: list[str], ind: str, n: int, q: list[str], qd: list[str], t: str,
             needs_v: bool, stage: int) -> None:  # fmt: skip
    """Lines computing D (the tuple ``D``), r_0..r_{n-1} and the force ``F<stage>``."""
    ql, qdl = "[" + ", ".join(q) + "]", "[" + ", ".join(qd) + "]"
    lines.append(f"{ind}_q, _qd = {ql}, {qdl}")
    lines.append(f"{ind}D, h = terms(_q, _qd)")
    F = f"F{stage}"
    body = ind
    if stage == 1:
        # the first stage of the period: the force and J of the sample at (t, q, q'),
        # when the caller has them (Plant.sample), are those this stage would compute
        lines.append(f"{ind}if start is not None:")
        lines.append(f"{ind}    {F}, J = start")
        lines.append(f"{ind}    start = None")
        lines.append(f"{ind}else:")
        body = ind + "    "
    lines.append(f"{body}p, _R, J, _jd = kin(_q, _qd)")
    if needs_v:
        vs = []
        for i in range(3):
            terms_ = " + ".join(f"J[{n * i + j}] * {qd[j]}" for j in range(n))
            vs.append(f"0.0 + {terms_}")
        lines.append(f"{body}v = ({', '.join(vs)})")
    else:
        lines.append(f"{body}v = None")
    lines.append(f"{body}{F} = contact({t}, p, v)")
    lines.append(f"{ind}f0, f1, f2 = {F}")
    base = [f"tau{j} - h[{j}] - vv{j} * {qd[j]}" for j in range(n)]
    lines.append(f"{ind}if f0 != 0.0 or f1 != 0.0 or f2 != 0.0:")
    for j in range(n):
        lines.append(
            f"{ind}    r{j} = {base[j]} - (J[{j}] * f0 + J[{n + j}] * f1 + J[{2 * n + j}] * f2)"
        )
    lines.append(f"{ind}else:")
    for j in range(n):
        lines.append(f"{ind}    r{j} = {base[j]}")


def _factor(lines: list[str], ind: str, n: int, closed: bool) -> None:
    """Lines factorising D: the inverse A (closed) or the Cholesky factor L_i_j."""
    if closed:
        # inv3 (adjugate / determinant) written out: A0 .. A8, row-major
        lines.append(f"{ind}D0, D1, D2, D3, D4, D5, D6, D7, D8 = D")
        lines.extend(f"{ind}{x}" for x in _inv3_lines("D", "A"))
        return
    for j in range(n):
        s = f"D[{j * n + j}]" + "".join(f" - L{j}_{k} * L{j}_{k}" for k in range(j))
        lines.append(f"{ind}s = {s}")
        lines.append(f"{ind}if not s > 0.0:")
        lines.append(
            f"{ind}    raise ValueError(f'matrix is not positive definite (pivot {j}: {{s!r}})')"
        )
        lines.append(f"{ind}d = sqrt(s)")
        lines.append(f"{ind}L{j}_{j} = d")
        for i in range(j + 1, n):
            s = f"D[{i * n + j}]" + "".join(f" - L{i}_{k} * L{j}_{k}" for k in range(j))
            lines.append(f"{ind}L{i}_{j} = ({s}) / d")


def _inv3_lines(M: str, out: str) -> list[str]:
    """:func:`~fti_analysis._smalllinalg.inv3` of the scalars ``<M>0 .. <M>8`` into
    ``<out>0 .. <out>8``, the same operations in the same order."""
    a, b, c, d, e, f, g, h, i = (f"{M}{k}" for k in range(9))
    return [
        f"{out}c1_ = {e} * {i} - {f} * {h}",
        f"{out}c2_ = {f} * {g} - {d} * {i}",
        f"{out}c3_ = {d} * {h} - {e} * {g}",
        f"{out}s_ = 1.0 / ({a} * {out}c1_ + {b} * {out}c2_ + {c} * {out}c3_)",
        f"{out}0 = {out}c1_ * {out}s_",
        f"{out}1 = ({c} * {h} - {b} * {i}) * {out}s_",
        f"{out}2 = ({b} * {f} - {c} * {e}) * {out}s_",
        f"{out}3 = {out}c2_ * {out}s_",
        f"{out}4 = ({a} * {i} - {c} * {g}) * {out}s_",
        f"{out}5 = ({c} * {d} - {a} * {f}) * {out}s_",
        f"{out}6 = {out}c3_ * {out}s_",
        f"{out}7 = ({b} * {g} - {a} * {h}) * {out}s_",
        f"{out}8 = ({a} * {e} - {b} * {d}) * {out}s_",
    ]


def _stick3(lines: list[str], ind: str, qd: list[str]) -> None:
    """Lines of :func:`~fti_analysis.sim._plant.coulomb_torque` with
    :func:`~fti_analysis._smalllinalg.solve_closed` for n = 3 after its first step,
    written out: the sticking set is the bit mask ``S_`` (bit i: joint i), the torques
    ``c0 .. c2`` hold the slip values; one branch per set, the same operations in the
    same order (the row sums from 0.0, the closed-form solves), the loop that lets the
    joints needing more than the Coulomb level slip and solves again."""
    lines.append(f"{ind}while S_:")
    first = True
    for mask in range(1, 8):
        S = [i for i in range(3) if mask >> i & 1]
        ns = len(S)
        lines.append(f"{ind}    {'if' if first else 'elif'} S_ == {mask}:")
        first = False
        b = ind + "        "
        for k, i in enumerate(S):
            ar = " + ".join(f"A{3 * i + j} * r{j}" for j in range(3))
            acc = "".join(f" + A{3 * i + j} * c{j}" for j in range(3) if j not in S)
            lines.append(f"{b}ar_ = 0.0 + {ar}")
            lines.append(f"{b}acc_ = 0.0{acc}")
            lines.append(f"{b}b{k}_ = ar_ + {qd[i]} / hs - acc_")
        if ns == 1:
            lines.append(f"{b}g0_ = b0_ / A{4 * S[0]}")
        elif ns == 2:
            i, j = S
            lines.append(f"{b}M0_, M1_, M2_, M3_ = A{4 * i}, A{3 * i + j}, A{3 * j + i}, A{4 * j}")
            lines.append(f"{b}det_ = M0_ * M3_ - M1_ * M2_")
            lines.append(f"{b}g0_ = (M3_ * b0_ - M1_ * b1_) / det_")
            lines.append(f"{b}g1_ = (M0_ * b1_ - M2_ * b0_) / det_")
        else:
            lines.extend(f"{b}{x}" for x in _inv3_lines("A", "Q"))
            for k in range(3):
                lines.append(
                    f"{b}g{k}_ = Q{3 * k} * b0_ + Q{3 * k + 1} * b1_ + Q{3 * k + 2} * b2_"
                )
        lines.append(f"{b}keep_ = 0")
        for k, i in enumerate(S):
            lines.append(f"{b}if g{k}_ > cp{i} or g{k}_ < -cn{i}:")
            lines.append(f"{b}    c{i} = cp{i} if g{k}_ > 0.0 else -cn{i}")
            lines.append(f"{b}else:")
            lines.append(f"{b}    keep_ |= {1 << i}")
        lines.append(f"{b}if keep_ == {mask}:")
        for k, i in enumerate(S):
            lines.append(f"{b}    c{i} = g{k}_")
        lines.append(f"{b}    break")
        lines.append(f"{b}S_ = keep_")


def _solve(lines: list[str], ind: str, n: int, closed: bool, w: list[str], out: str) -> None:
    """Lines solving D a = w into ``<out>0 .. <out>{n-1}``."""
    if closed:
        for i in range(3):
            lines.append(
                f"{ind}{out}{i} = A{3 * i} * {w[0]} + A{3 * i + 1} * {w[1]} "
                f"+ A{3 * i + 2} * {w[2]}"
            )
        return
    for i in range(n):
        s = w[i] + "".join(f" - L{i}_{k} * y{k}" for k in range(i))
        lines.append(f"{ind}y{i} = ({s}) / L{i}_{i}")
    for i in range(n - 1, -1, -1):
        s = f"y{i}" + "".join(f" - L{k}_{i} * {out}{k}" for k in range(i + 1, n))
        lines.append(f"{ind}{out}{i} = ({s}) / L{i}_{i}")


@lru_cache(maxsize=32)
def _source(n: int, closed: bool, coulomb: bool, needs_v: bool) -> str:
    I1, I2 = "    ", "        "
    q, qd = _names("q", n), _names("qd", n)
    L: list[str] = []
    L.append("def make(terms, kin, contact, vv, cp, cn):")
    L.append(f"{I1}" + "".join(f"vv{j}, " for j in range(n)) + "= vv")
    L.append(f"{I1}" + "".join(f"cp{j}, " for j in range(n)) + "= cp")
    L.append(f"{I1}" + "".join(f"cn{j}, " for j in range(n)) + "= cn")
    L.append(f"{I1}def period(t, q, qd, tau, T, n_sub, sensor, start=None):")
    ind = I2
    L.append(f"{ind}hs = T / n_sub")
    L.append(f"{ind}h2, h6 = 0.5 * hs, hs / 6.0")
    L.append(f"{ind}" + ", ".join(q) + ", = [float(v) for v in q]")
    L.append(f"{ind}" + ", ".join(qd) + ", = [float(v) for v in qd]")
    L.append(f"{ind}" + ", ".join(_names("tau", n)) + ", = [float(v) for v in tau]")
    L.append(f"{ind}for s_ in range(n_sub):")
    ind = I2 + I1
    L.append(f"{ind}ts = t + s_ * hs")
    # stage 1
    _balance(L, ind, n, q, qd, "ts", needs_v, 1)
    _factor(L, ind, n, closed)
    if coulomb:
        inv = f"cho_inverse([{', '.join(f'L{i}_{k}' if k <= i else '0.0' for i in range(n) for k in range(n))}], {n})"  # noqa: E501
        call = (
            f"coulomb_torque({inv}, [{', '.join(f'r{j}' for j in range(n))}], "
            f"[{', '.join(qd)}], cp, cn, hs, solve)"
        )
        if closed:
            # coulomb_torque written out: the slip torques, the set of the joints at
            # rest or reversing within the substep, and the sticking solve
            for j in range(n):
                L.append(
                    f"{ind}c{j} = cp{j} if {qd[j]} > 0.0 else (-cn{j} if {qd[j]} < 0.0 else 0.0)"
                )
            for i in range(3):
                acc = " + ".join(f"A{3 * i + k} * (r{k} - c{k})" for k in range(3))
                L.append(f"{ind}e{i} = 0.0 + {acc}")
            L.append(f"{ind}S_ = 0")
            for j in range(n):
                L.append(
                    f"{ind}if (cp{j} != 0.0 or cn{j} != 0.0) and ({qd[j]} == 0.0 or "
                    f"({qd[j]} + hs * e{j}) * {qd[j]} <= 0.0):"
                )
                L.append(f"{ind}    S_ |= {1 << j}")
            _stick3(L, ind, qd)
        else:
            L.append(f"{ind}" + ", ".join(_names("c", n)) + f", = {call}")
        w = [f"(r{j} - c{j})" for j in range(n)]
    else:
        w = [f"r{j}" for j in range(n)]  # r - 0.0 is r, bit for bit
    _solve(L, ind, n, closed, w, "a1_")
    wc = (lambda j: f"(r{j} - c{j})") if coulomb else (lambda j: f"r{j}")
    # stages 2-4
    prev_v, prev_a = qd, _names("a1_", n)
    for stage, (tq, hq) in enumerate((("ts + h2", "h2"), ("ts + h2", "h2"), ("ts + hs", "hs")), 2):
        qs = [f"({q[j]} + {hq} * {prev_v[j]})" for j in range(n)]
        vs = [f"({qd[j]} + {hq} * {prev_a[j]})" for j in range(n)]
        for j in range(n):
            L.append(f"{ind}q{stage}_{j} = {qs[j]}")
            L.append(f"{ind}v{stage}_{j} = {vs[j]}")
        _balance(L, ind, n, _names(f"q{stage}_", n), _names(f"v{stage}_", n), tq, needs_v, stage)
        _factor(L, ind, n, closed)
        _solve(L, ind, n, closed, [wc(j) for j in range(n)], f"a{stage}_")
        prev_v, prev_a = _names(f"v{stage}_", n), _names(f"a{stage}_", n)
    for j in range(n):
        L.append(
            f"{ind}nq{j} = {q[j]} + h6 * ({qd[j]} + 2.0 * v2_{j} + 2.0 * v3_{j} + v4_{j})"
        )
        L.append(
            f"{ind}nv{j} = {qd[j]} + h6 * (a1_{j} + 2.0 * a2_{j} + 2.0 * a3_{j} + a4_{j})"
        )
    L.append(f"{ind}" + ", ".join(q) + " = " + ", ".join(f"nq{j}" for j in range(n)))
    L.append(f"{ind}" + ", ".join(qd) + " = " + ", ".join(f"nv{j}" for j in range(n)))
    L.append(f"{ind}if sensor is not None:")
    fm = ", ".join(f"(F1[{i}] + 2.0 * F2[{i}] + 2.0 * F3[{i}] + F4[{i}]) / 6.0" for i in range(3))
    L.append(f"{ind}    sensor.advance(({fm}), hs)")
    L.append(f"{I2}return [{', '.join(q)}], [{', '.join(qd)}]")
    L.append(f"{I1}return period")
    return "\n".join(L) + "\n"


@lru_cache(maxsize=32)
def _factory(n: int, closed: bool, coulomb: bool, needs_v: bool) -> Callable:
    from ._plant import coulomb_torque

    src = _source(n, closed, coulomb, needs_v)
    ns = {
        "sqrt": math.sqrt,
        "cho_inverse": cho_inverse,
        "solve": solve,
        "coulomb_torque": coulomb_torque,
    }
    exec(compile(src, f"<plant period n={n}>", "exec"), ns)  # noqa: S102
    return ns["make"]


def period_function(terms, kin, contact, n: int, viscous, cp, cn, *, closed: bool,
                    coulomb: bool, needs_velocity: bool) -> Callable:  # fmt: skip
    """The compiled ``period(t, q, qd, tau, T, n_sub, sensor) -> (q, qd)`` of one plant.

    Parameters
    ----------
    terms, kin
        The arm's unchecked functions (``(D, h)``; ``(p, R, J, jdqd)``).
    contact : callable
        The environment's ``(t, p, v) -> F``.
    n : int
        Number of joints.
    viscous, cp, cn : tuple of n float
        Viscous and Coulomb (positive, negative motion) friction.
    closed : bool
        Closed-form 3 x 3 algebra (n = 3) instead of Cholesky.
    coulomb : bool
        Resolve Coulomb stick/slip (else no Coulomb friction).
    needs_velocity : bool
        Whether the environment uses the TCP velocity.

    Returns
    -------
    callable
    """
    make = _factory(int(n), bool(closed), bool(coulomb), bool(needs_velocity))
    return make(terms, kin, contact, tuple(viscous), tuple(cp), tuple(cn))
