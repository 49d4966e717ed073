"""Benchmark of the six-axis PUMA 560 model (``puma560.true_arm6()``): hot-loop call times.

Targets (2-core machine): the unchecked ``terms(q, qd)`` (D and h) <= 100 us a call,
``kin(q, qd)`` (TCP pose, J, J'q') <= 60 us a call; the simulator calls both about
8 times per 5 ms control period.  Beside them: the checked numpy methods, the
generation + compilation of a new arm, and roboticstoolbox-python's
``inertia`` + ``rne`` + ``jacob0`` (+ ``jacob0_dot``) for the same state, the reference
implementation (its ``rne`` runs in C).

Run: ``python benchmarks/bench_puma6.py`` (best of several repeats, ``time.perf_counter``).
"""

from __future__ import annotations

import numpy as np
from _timing import best


def main() -> None:
    from fti_analysis.paper.puma560 import Q_NOMINAL6, true_arm6
    from fti_analysis.robot._codegen import compile_chain

    q = np.array(Q_NOMINAL6) + np.array([0.1, -0.2, 0.3, 0.2, -0.1, 0.4])
    qd = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.2])
    tau = np.zeros(6)
    wrench = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])
    arm = true_arm6()
    terms, kin = arm.unchecked_functions()
    qt, vt = tuple(q.tolist()), tuple(qd.tolist())
    print(f"state q = {q.round(3).tolist()} rad, qd = {qd.tolist()} rad/s (true plant)")
    rows = [
        ("unchecked terms (D, h)", lambda: terms(qt, vt), 20000),
        ("unchecked kin (p, R, J, J'q')", lambda: kin(qt, vt), 20000),
        ("unchecked terms + kin", lambda: (terms(qt, vt), kin(qt, vt)), 10000),
        ("inertia", lambda: arm.inertia(q), 5000),
        ("h", lambda: arm.h(q, qd), 5000),
        ("jacobian", lambda: arm.jacobian(q), 5000),
        ("fkine", lambda: arm.fkine(q), 5000),
        ("forward_dynamics (with wrench)", lambda: arm.forward_dynamics(q, qd, tau, wrench), 5000),
    ]
    results = {}
    for name, fn, number in rows:
        results[name] = best(fn, number, 7)
        print(f"  {name:32s} {results[name] * 1e6:8.2f} us per call")
    t_terms = results["unchecked terms (D, h)"]
    t_kin = results["unchecked kin (p, R, J, J'q')"]
    print(f"terms target <= 100 us: {'met' if t_terms <= 100e-6 else 'MISSED'}")
    print(f"kin target   <=  60 us: {'met' if t_kin <= 60e-6 else 'MISSED'}")
    per_run = 8 * 4000 * results["unchecked terms + kin"]
    print(f"8 x (terms + kin) x 4000 periods: {per_run:.2f} s of model evaluation per run")

    def cold() -> None:
        compile_chain.cache_clear()
        true_arm6()

    print(f"generation + compilation of a new arm {best(cold, 5, 3) * 1e3:8.1f} ms")

    import roboticstoolbox as rtb
    from spatialmath import SE3

    ref = rtb.models.DH.Puma560()
    ref.payload(1.0, [0.0, 0.0, 0.1])
    ref = ref.nofriction(coulomb=True, viscous=True)
    ref.tool = SE3.Tz(0.2)
    zero = np.zeros(6)
    t_rtb = best(
        lambda: (ref.inertia(q), ref.rne(q, qd, zero), ref.jacob0(q)), number=300, repeat=5
    )
    t_rtb_jd = best(
        lambda: (ref.inertia(q), ref.rne(q, qd, zero), ref.jacob0(q), ref.jacob0_dot(q, qd)),
        number=50,
        repeat=5,
    )
    ours = results["unchecked terms + kin"]
    print(f"roboticstoolbox inertia + rne + jacob0              {t_rtb * 1e6:8.1f} us per call")
    print(f"  ratio toolbox / our terms + kin                    {t_rtb / ours:8.1f}")
    print(f"roboticstoolbox inertia + rne + jacob0 + jacob0_dot {t_rtb_jd * 1e6:8.1f} us per call")
    print(f"  ratio toolbox / our terms + kin                    {t_rtb_jd / ours:8.1f}")


if __name__ == "__main__":
    main()
