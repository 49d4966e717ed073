"""Benchmark of the PUMA 560 arm model: hot-loop call times, codegen and import.

Targets: ``Arm.terms`` (D, h, J, J'q' together) <= 30 us a call; cold derivation plus
code generation <= 20 s; warm import of the package <= 1 s; roboticstoolbox-python's
``inertia`` + ``rne`` for the same state (the reference implementation, links 1-3 of
its ``Puma560``) >= 8x the time of ``Arm.terms`` (the checked call, numpy in and out,
as the toolbox's).  Beside it the hot-loop pair of ``unchecked_functions`` (tuples of
floats, no input checks: what the controller and the simulator call) and its ratio.

Run: ``python benchmarks/bench_arm.py`` (figures are best of several repeats,
``time.perf_counter``; the toolbox and ``terms`` rows are timed interleaved, round
after round, in blocks of equal length, on a machine whose load drifts); the output
is committed in
``benchmarks/results/bench_arm.txt``.
"""

from __future__ import annotations

import itertools
import subprocess
import sys
import time

import numpy as np
from _timing import best


def subprocess_seconds(code: str, repeat: int) -> float:
    """Best wall time of a fresh interpreter running ``code`` and printing its own timing."""
    times = []
    for _ in range(repeat):
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        )
        times.append(float(out.stdout.strip()))
    return min(times)


def _block(fn, number: int) -> float:
    t0 = time.perf_counter()
    for _ in range(number):
        fn()
    return (time.perf_counter() - t0) / number


def interleaved(fns: dict, rounds: int = 100, block: float = 2e-3) -> dict:
    """Best time per call of each function, timed side by side in blocks of about
    ``block`` seconds each (of equal length, so that the scheduler of a loaded machine
    cuts the slow function's blocks no more often than the fast one's)."""
    number = {key: max(5, int(block / _block(fn, 20))) for key, fn in fns.items()}
    out = dict.fromkeys(fns, float("inf"))
    for _ in range(rounds):
        for key, fn in fns.items():
            out[key] = min(out[key], _block(fn, number[key]))
    return out


def main() -> None:
    from fti_analysis.paper.arm import nominal_arm, true_arm
    from fti_analysis.paper.puma560 import Q_READY

    q = np.array(Q_READY) + np.array([0.1, -0.2, 0.3])
    qd = np.array([0.3, -0.2, 0.5])
    tau = np.zeros(3)
    arm = true_arm()
    print(f"state q = {q.round(3).tolist()} rad, qd = {qd.tolist()} rad/s (true plant)")
    rows = [
        ("terms (D, h, J, J'q')", lambda: arm.terms(q, qd)),
        ("forward_dynamics", lambda: arm.forward_dynamics(q, qd, tau)),
        ("inertia", lambda: arm.inertia(q)),
        ("h", lambda: arm.h(q, qd)),
        ("jacobian", lambda: arm.jacobian(q)),
        ("fkine", lambda: arm.fkine(q)),
        ("coriolis_matrix", lambda: arm.coriolis_matrix(q, qd)),
    ]
    results = {}
    for name, fn in rows:
        results[name] = best(fn, 5000, 7)
        print(f"  {name:24s} {results[name] * 1e6:8.2f} us per call")
    t_terms = results["terms (D, h, J, J'q')"]
    print(f"terms target <= 30 us: {'met' if t_terms <= 30e-6 else 'MISSED'}")

    import roboticstoolbox as rtb
    from spatialmath import SE3

    puma = rtb.models.DH.Puma560()
    ref = rtb.DHRobot(puma.links[:3], tool=SE3.Tz(puma.links[3].d)).nofriction(True, True)
    nominal = nominal_arm()
    zero = np.zeros(3)
    terms_u, kin_u = nominal.unchecked_functions()
    # two states in turn: the pair reuses its last evaluation at an equal state, and
    # the kernel must run at every call here
    states = itertools.cycle(
        [(tuple(q.tolist()), tuple(qd.tolist())), (tuple((q + 0.01).tolist()), tuple(qd.tolist()))]
    )

    def unchecked():
        s = next(states)
        return terms_u(*s), kin_u(*s)

    def rtb_all():
        return ref.inertia(q), ref.rne(q, qd, zero), ref.jacob0(q), ref.jacob0_dot(q, qd)

    t = interleaved(
        {
            "rtb": lambda: (ref.inertia(q), ref.rne(q, qd, zero)),
            "rtb_j": rtb_all,
            "nom": lambda: nominal.terms(q, qd),
            "unchecked": unchecked,
        }
    )
    t_rtb, t_rtb_j, t_nom = t["rtb"], t["rtb_j"], t["nom"]
    print(f"our terms (checked, nominal arm)       {t_nom * 1e6:8.2f} us per call")
    print(f"our unchecked terms + kin (D, h, J, J'q') {t['unchecked'] * 1e6:5.2f} us per call")
    print(f"roboticstoolbox inertia + rne          {t_rtb * 1e6:8.1f} us per call")
    print(f"  ratio toolbox / our terms             {t_rtb / t_nom:8.1f}")
    print(f"  ratio toolbox / our unchecked pair    {t_rtb / t['unchecked']:8.1f}")
    goal = "met" if t_rtb / t_nom >= 8.0 else "MISSED"
    print(f"goal toolbox inertia + rne >= 8 x our terms: {goal}")
    print(f"roboticstoolbox inertia+rne+jacob0+jacob0_dot {t_rtb_j * 1e6:8.1f} us per call")
    print(f"  ratio toolbox / our terms             {t_rtb_j / t_nom:8.1f}")

    cold = subprocess_seconds(
        "import time; t = time.perf_counter(); "
        "from fti_analysis.paper import arm; arm.generate_source(); "
        "print(time.perf_counter() - t)",
        repeat=2,
    )
    print(f"cold derivation + code generation (incl. sympy import) {cold:6.2f} s (target <= 20 s)")
    imp = subprocess_seconds(
        "import time; t = time.perf_counter(); import fti_analysis; "
        "fti_analysis.paper.arm.nominal_arm(); print(time.perf_counter() - t)",
        repeat=5,
    )
    print(f"warm import of fti_analysis + nominal_arm()         {imp:6.3f} s (target <= 1 s)")


if __name__ == "__main__":
    main()
