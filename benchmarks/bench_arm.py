"""Benchmark of the PUMA 560 arm model: hot-loop call times, codegen and import.

Targets: ``Arm.terms`` (D, h, J, J'q' together) <= 30 us a call; cold derivation plus
code generation <= 20 s; warm import of the package <= 1 s.  Beside them, the time of
roboticstoolbox-python's ``inertia`` + ``rne`` for the same state (the reference
implementation, links 1-3 of its ``Puma560``) and the ratio.

Run: ``python benchmarks/bench_arm.py`` (figures are best of several repeats,
``time.perf_counter``).
"""

from __future__ import annotations

import subprocess
import sys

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
    t_rtb = best(lambda: (ref.inertia(q), ref.rne(q, qd, zero)), number=500, repeat=5)
    t_rtb_j = best(
        lambda: (ref.inertia(q), ref.rne(q, qd, zero), ref.jacob0(q), ref.jacob0_dot(q, qd)),
        number=200,
        repeat=5,
    )
    t_nom = best(lambda: nominal.terms(q, qd), 5000, 7)
    print(f"roboticstoolbox inertia + rne          {t_rtb * 1e6:8.1f} us per call")
    print(f"  ratio toolbox / our terms             {t_rtb / t_nom:8.1f}")
    print(f"roboticstoolbox inertia+rne+jacob0+jacob0_dot {t_rtb_j * 1e6:8.1f} us per call")
    print(f"  ratio toolbox / our terms             {t_rtb_j / t_nom:8.1f}")

    cold = subprocess_seconds(
        "import time; t = time.perf_counter(); "
        "from fti_analysis import _arm_codegen; _arm_codegen.generate_source(); "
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
