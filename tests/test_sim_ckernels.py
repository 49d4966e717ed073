"""The compiled simulator's robot kernels (sim._ckernels) against the Python, bit for bit.

The arms: the six-axis PUMA 560 of Sec. VIII (``SerialArm(LINKS6, tool=Tool(...))`` and
``true_arm6``), a seven-joint Panda (modified DH, and the same arm through a URDF with the
code-generating backend: frame links), and the Sec. VII three-link arms (``nominal_arm``,
``true_arm`` and one whose tool is off the wrist: both generated kernels) with their memo.
Floats are compared as ``view(np.uint64)`` (-0.0 against 0.0, NaN).  Needs cffi and a C
compiler (the dev extra) and fails without them.
"""

from __future__ import annotations

import math
import random
import re
import warnings

import numpy as np
import pytest

from fti_analysis.paper.arm import nominal_arm, true_arm
from fti_analysis.paper.puma560 import LINKS6, true_arm6
from fti_analysis.robot import DHLink, SerialArm, Tool
from fti_analysis.sim._cbuild import CompiledUnavailable, build_library
from fti_analysis.sim._ckernels import _serial_c, _Unsupported, c_kernel, standalone

INF, NAN = math.inf, math.nan

# Franka Panda, modified DH with its inertial data (roboticstoolbox's models.DH.Panda)
_PANDA = [
    (0.333, 0.0, 0.0, 4.970684, (0.003875, 0.002081, 0.0),
     (0.70337, 0.70661, 0.009117, -0.000139, 0.019169, 0.006772)),
    (0.0, 0.0, -math.pi / 2, 0.646926, (-0.003141, -0.02872, 0.003495),
     (0.007962, 0.02811, 0.025995, -0.003925, 0.000704, 0.010254)),
    (0.316, 0.0, math.pi / 2, 3.228604, (0.027518, 0.039252, -0.066502),
     (0.037242, 0.036155, 0.01083, -0.004761, -0.012805, -0.011396)),
    (0.0, 0.0825, math.pi / 2, 3.587895, (-0.05317, 0.104419, 0.027454),
     (0.025853, 0.019552, 0.028323, 0.007796, 0.008641, -0.001332)),
    (0.384, -0.0825, -math.pi / 2, 1.225946, (-0.011953, 0.041065, -0.038437),
     (0.035549, 0.029474, 0.008627, -0.002117, 0.000229, -0.004037)),
    (0.0, 0.0, math.pi / 2, 1.666555, (0.060149, -0.014117, -0.010517),
     (0.001964, 0.004354, 0.005433, 0.000109, 0.000341, -0.001158)),
    (0.107, 0.088, math.pi / 2, 0.735522, (0.010517, -0.004252, -0.045403),
     (0.012516, 0.010027, 0.004815, -0.000428, -0.000741, -0.001196)),
]  # fmt: skip


def _panda() -> SerialArm:
    links = [
        DHLink(d=d, a=a, alpha=alpha, convention="modified", m=m, r=r, I=inertia)
        for d, a, alpha, m, r, inertia in _PANDA
    ]
    tool = Tool(mass=0.7, com=(0.0, 0.0, 0.05), tcp=(0.0, 0.0, 0.103))
    return SerialArm(links, tool=tool, name="Panda")


def _bits(x) -> np.ndarray:
    return np.asarray(x, dtype=float).view(np.uint64)


def _same(a, b) -> bool:
    return np.array_equal(_bits(a), _bits(b))


class _C:
    """One kernel's library with its buffers: ``terms``/``kin`` as the Python's, plus
    the status."""

    def __init__(self, kernel, functions=None) -> None:
        source, cdef = standalone(kernel)
        self.ffi, self.lib, _ = build_library(source, cdef, "test-ckernels")
        self.k = kernel
        n, rows, new = kernel.n, kernel.rows, self.ffi.new
        self.K = new("double[]", list(kernel.K) or [0.0])
        self.M = new("double[]", kernel.memo_initial() or [0.0])
        self.q, self.qd = new("double[]", n), new("double[]", n)
        self.D, self.h = new("double[]", n * n), new("double[]", n)
        self.p, self.R = new("double[3]"), new("double[9]")
        self.J, self.jd = new("double[]", rows * n), new("double[]", rows)
        self._terms = getattr(self.lib, kernel.prefix + "_terms_x")
        self._kin = getattr(self.lib, kernel.prefix + "_kin_x")

    def memo(self) -> list[float]:
        return list(self.M[0 : self.k.memo_size])

    def terms(self, q, qd):
        n = self.k.n
        self.q[0:n], self.qd[0:n] = list(q), list(qd)
        s = self._terms(self.K, self.M, self.q, self.qd, self.D, self.h)
        return s, (tuple(self.D[0 : n * n]), tuple(self.h[0:n]))

    def kin(self, q, qd):
        n, rows = self.k.n, self.k.rows
        self.q[0:n], self.qd[0:n] = list(q), list(qd)
        s = self._kin(self.K, self.M, self.q, self.qd, self.p, self.R, self.J, self.jd)
        R = tuple(self.R[0:9]) if rows == 6 else None
        return s, (tuple(self.p[0:3]), R, tuple(self.J[0 : rows * n]), tuple(self.jd[0:rows]))


def _flat(out) -> list[float]:
    return [x for part in out if part is not None for x in part]


def _states(n: int, count: int, seed: int):
    """Random states, then edge cases: zeros of both signs, large and tiny angles."""
    rng = random.Random(seed)
    for _ in range(count):
        yield [rng.uniform(-3.5, 3.5) for _ in range(n)], [rng.uniform(-6, 6) for _ in range(n)]
    yield [0.0] * n, [0.0] * n
    yield [-0.0] * n, [-0.0] * n
    yield [(-0.0, 0.0)[i % 2] for i in range(n)], [(0.0, -0.0)[i % 2] for i in range(n)]
    yield [1e3 * (i + 1) for i in range(n)], [-1e2 * (i + 1) for i in range(n)]
    yield [1e-300 * (i + 1) for i in range(n)], [5e-324] * n
    yield [math.pi / 2] * n, [1e6] * n


def _compare(arm, prefix: str, count: int, seed: int) -> int:
    """Compare ``count`` + 6 states; the number of values compared."""
    functions = arm.unchecked_functions()
    kernel = c_kernel(arm, prefix, functions)
    c = _C(kernel)
    terms, kin = functions
    compared = 0
    for q, qd in _states(arm.n if hasattr(arm, "n") else 3, count, seed):
        for py, (s, out) in ((terms(q, qd), c.terms(q, qd)), (kin(q, qd), c.kin(q, qd))):
            assert s == 0, (q, qd)
            assert _same(_flat(py), _flat(out)), (prefix, q, qd)
            compared += len(_flat(py))
        if kernel.memo_size:
            q0, qd0, r0 = terms.get_memo()
            assert _same([*q0, *qd0, *r0], c.memo())
    return compared


@pytest.mark.parametrize(
    "make",
    [
        lambda: SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2))),  # sim/_simulate.py's example
        lambda: true_arm6(),  # Sec. VIII's plant: tool mass on link 6
    ],
    ids=["puma6", "puma6-tool"],
)
def test_six_axis_puma_kernels_are_pythons_bit_for_bit(make):
    arm = make()
    kernel = c_kernel(arm, "plant")
    assert (kernel.n, kernel.rows, kernel.memo_size, kernel.memo_initial()) == (6, 6, 0, [])
    assert _compare(arm, "plant", 300, 1) == 306 * (42 + 54)


def test_seven_joint_panda_dh_and_urdf_kernels_are_pythons_bit_for_bit(tmp_path):
    from fti_analysis.robot.interop import from_urdf, to_urdf

    arm = _panda()
    assert _compare(arm, "p7", 250, 2) == 256 * (56 + 3 + 9 + 42 + 6)
    path = to_urdf(arm, tmp_path / "panda.urdf")
    urdf = from_urdf(path, "tcp", backend="codegen", armature=arm.armature)
    assert urdf.n == 7 and urdf.links[0].__class__.__name__ == "FrameLink"
    assert _compare(urdf, "u7", 250, 3) == 256 * 116


@pytest.mark.parametrize(
    ("make", "kernel_name"),
    [
        (nominal_arm, "terms_fkine_at_wrist"),
        (true_arm, "terms_fkine_at_wrist"),
        (lambda: true_arm(tool_offset=(0.01, -0.02, 0.5)), "terms_fkine"),
    ],
    ids=["nominal", "true", "tool-off-wrist"],
)
def test_sec7_arm_kernel_and_memo_are_pythons_bit_for_bit(make, kernel_name):
    arm = make()
    assert arm._f["terms_fkine"].__name__ == kernel_name
    kernel = c_kernel(arm, "model")
    assert (kernel.n, kernel.rows, kernel.memo_size) == (3, 3, 33)
    assert kernel.K[:8] == arm._p  # the runtime tuple first, then the literals
    assert _compare(arm, "model", 300, 4) == 306 * 27


def test_sec7_memo_compares_by_value_and_round_trips():
    arm = true_arm()
    terms, kin = functions = arm.unchecked_functions()
    kernel = c_kernel(arm, "model", functions)
    # a fresh pair: an empty memo, NaN in C (never equal); writing it back changes nothing
    assert all(math.isnan(x) for x in kernel.memo_initial()) and len(kernel.memo_initial()) == 33
    kernel.memo_write_back(kernel.memo_initial())
    assert terms.get_memo()[2] == ()
    # a memo that holds a marker for (q, qd): both return it for the same values,
    # -0.0 == 0.0 included, and compute afresh for others
    q, qd = (0.0, 0.3, -0.0), (-0.0, 1.5, 0.0)
    marker = tuple(float(i) + 0.25 for i in range(27))
    terms.set_memo(q, qd, marker)
    c = _C(kernel)  # starts from memo_initial(): the marker
    assert _same(c.memo(), [*q, *qd, *marker])
    same = (-0.0, 0.3, 0.0), (0.0, 1.5, -0.0)
    s, out = c.terms(*same)
    assert s == 0 and _same(_flat(out), marker[:12]) and _same(_flat(terms(*same)), marker[:12])
    s, out = c.kin(*same)
    want = [*marker[24:27], *marker[12:24]]
    assert s == 0 and _same(_flat(out), want) and _same(_flat(kin(*same)), want)
    assert _same(c.memo(), [*q, *qd, *marker])  # the stored (q, qd) stay the first ones
    assert list(c.R[0:9]) == [0.0] * 9  # rows == 3: R untouched
    # a new state: evaluated, stored; written back, the Python memo is the C's
    other = (0.1, 0.2, 0.3), (0.0, 0.0, 0.0)
    s, out = c.kin(*other)
    assert s == 0 and not _same(_flat(out), want)
    kernel.memo_write_back(c.M)
    q1, qd1, r1 = terms.get_memo()
    assert _same([*q1, *qd1, *r1], c.memo()) and (q1, qd1) == other
    assert _same(_flat(kin(*other)), _flat(out))  # from the memo
    assert _same(r1, arm._f["terms_fkine"](*other, arm._p))  # = a fresh evaluation
    # the C run carried on from a written-back memo: the next pair's C starts there
    assert _same(c_kernel(arm, "model", functions).memo_initial(), c.memo())


def test_sec7_memo_sequence_with_repeats_matches_python():
    """A sequence as an RK4 run makes it: states repeated, some with zeros' signs flipped."""
    arm = true_arm()
    terms, kin = functions = arm.unchecked_functions()
    c = _C(c_kernel(arm, "model", functions))
    rng = random.Random(5)
    state = ([0.0, 0.5, -0.0], [0.0, -0.0, 0.0])
    for _ in range(300):
        r = rng.random()
        if r < 0.3:
            state = ([rng.uniform(-3, 3) for _ in range(3)], [rng.uniform(-5, 5) for _ in range(3)])
        elif r < 0.5:
            state = ([-x if x == 0.0 else x for x in state[0]], [-x for x in state[1]])
            state[1][rng.randrange(3)] = 0.0 * rng.choice((1.0, -1.0))
        fn = rng.choice(("terms", "kin"))
        s, out = getattr(c, fn)(*state)
        py = (terms if fn == "terms" else kin)(*state)
        assert s == 0 and _same(_flat(py), _flat(out))
        q0, qd0, r0 = terms.get_memo()
        assert _same([*q0, *qd0, *r0], c.memo())


def test_nonzero_status_where_python_raises_or_gives_non_finite():
    arm = true_arm6()
    terms, kin = functions = arm.unchecked_functions()
    c = _C(c_kernel(arm, "plant", functions))
    q, qd = [0.1, -0.4, 0.3, 0.2, 0.5, -0.6], [0.0] * 6
    # cos(q1) is computed and unused by terms (D and h do not depend on q1): Python raises
    for which, fn in (("terms", terms), ("kin", kin)):
        for i in range(6):
            bad = q.copy()
            bad[i] = INF
            with pytest.raises(ValueError):
                fn(bad, qd)
            assert getattr(c, which)(bad, qd)[0] != 0, (which, i)
    # Python returns NaN or inf (no exception): C says so too
    for bad_q, bad_qd in (([NAN, *q[1:]], qd), (q, [INF, *qd[1:]]), (q, [1e200] * 6)):
        py = _flat(terms(bad_q, bad_qd)) + _flat(kin(bad_q, bad_qd))
        assert not all(map(math.isfinite, py))
        assert c.terms(bad_q, bad_qd)[0] != 0 or c.kin(bad_q, bad_qd)[0] != 0
    # the Sec. VII arm: nonzero, and the memo keeps its state (Python's raised too)
    arm3 = true_arm()
    t3, k3 = functions3 = arm3.unchecked_functions()
    c3 = _C(c_kernel(arm3, "m3", functions3))
    assert c3.terms((0.1, 0.2, 0.3), (0.0, 0.0, 0.0))[0] == 0
    before = c3.memo()
    for bad in ((INF, 0.2, 0.3), (0.1, -INF, 0.3), (0.1, 0.2, NAN)):
        assert c3.terms(bad, (0.0, 0.0, 0.0))[0] != 0 and c3.kin(bad, (0.0,) * 3)[0] != 0
        assert _same(c3.memo(), before)
    with pytest.raises(ValueError):
        t3((INF, 0.2, 0.3), (0.0, 0.0, 0.0))


def test_division_square_root_and_unsupported_code():
    """The translator's other operations (not in today's kernels): ``/`` returns nonzero on a
    zero divisor (ZeroDivisionError), sqrt of a negative number on its NaN."""
    source = (
        "def terms(q, qd):\n    q1, = q\n    v1, = qd\n    t0 = q1 / v1\n    t1 = sqrt(t0)\n"
        "    return (t1,), ((-t0) - 0.5,)\n\n"
        "def kin(q, qd):\n    q1, = q\n    v1, = qd\n    t2 = 1.25 / (v1 * q1)\n"
        "    return (q1, t2, 0.0), (1.0,) * 9, (t2, 0.0, 0.0, 0.0, 0.0, 1.0), (0.0,) * 6\n"
    )
    with pytest.raises(_Unsupported, match=r"\(1.0,\)"):
        _serial_c(source, "d1", 1)
    source = source.replace("(1.0,) * 9", "(" + "1.0, " * 9 + ")")
    source = source.replace("(0.0,) * 6", "(" + "0.0, " * 6 + ")")
    text, K = _serial_c(source, "d1", 1)
    assert K[:1] == (0.5,) and re.search(r"\d\.\d", text.replace("== 0.0", "")) is None
    from fti_analysis.sim._ckernels import CKernel

    c = _C(CKernel(prefix="d1", n=1, rows=6, source=text, K=K, memo_size=0))
    ns: dict = {"sqrt": math.sqrt}
    exec(source, ns)  # noqa: S102
    for q, qd in (
        ([2.0], [0.5]),
        ([-0.0], [3.0]),
        ([1.0], [0.0]),
        ([1.0], [-0.0]),
        ([-1.0], [2.0]),
    ):
        for which in ("terms", "kin"):
            try:
                py = _flat(ns[which](q, qd))
            except (ZeroDivisionError, ValueError):
                py = None
            s, out = getattr(c, which)(q, qd)
            if py is None or not all(map(math.isfinite, py)):
                assert s != 0, (which, q, qd)
            else:
                assert s == 0 and _same(py, _flat(out)), (which, q, qd)
    with pytest.raises(_Unsupported, match=r"q1 \*\* 2"):
        _serial_c(source.replace("q1 / v1", "q1 ** 2"), "d2", 1)


def test_arms_differing_in_numbers_share_one_c_text():
    a, b = true_arm6(tool_mass=2.0), true_arm6(tool_mass=3.7)
    ka, kb = c_kernel(a, "plant"), c_kernel(b, "plant")
    assert ka.source == kb.source and len(ka.K) == len(kb.K) and ka.K != kb.K
    assert re.search(r"\d\.\d", ka.source) is None  # no number in the text: all in K
    k3a, k3b = c_kernel(nominal_arm(), "model"), c_kernel(true_arm(), "model")
    assert k3a.source == k3b.source and k3a.K[8:] == k3b.K[8:] and k3a.K[:8] != k3b.K[:8]
    assert re.search(r"\d\.\d", k3a.source) is None


def test_unsupported_arms_are_compiled_unavailable_naming_them(tmp_path):
    from fti_analysis.robot.interop import from_urdf, to_urdf

    path = to_urdf(_panda(), tmp_path / "panda.urdf")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pin = from_urdf(path, "tcp")  # the default backend: pinocchio
    with pytest.raises(CompiledUnavailable, match="pinocchio-backed SerialArm"):
        c_kernel(pin, "plant")
    with pytest.raises(CompiledUnavailable, match="got a str"):
        c_kernel("an arm", "plant")
    puma = true_arm6()
    with pytest.raises(CompiledUnavailable, match="not this arm's"):
        c_kernel(puma, "plant", true_arm6(tool_mass=2.5).unchecked_functions())
    arm = true_arm()
    (t1, _), (_, k2) = arm.unchecked_functions(), arm.unchecked_functions()
    with pytest.raises(CompiledUnavailable, match="not a pair"):
        c_kernel(arm, "model", (t1, k2))
    with pytest.raises(CompiledUnavailable, match="not a pair"):
        c_kernel(arm, "model", nominal_arm().unchecked_functions())
    with pytest.raises(ValueError, match="C identifier"):
        c_kernel(puma, "1plant")
