"""Benchmark of the plain-float 6 x 6 algebra of the six-axis loop against numpy.

The six-axis hot loop (``sim.simulate``, ``controller.ForceTrackingController``) solves
its 6 x 6 systems with ``fti_analysis._smalllinalg`` instead of ``numpy.linalg``/``@``
so that no BLAS kernel decides its last bits.  This prints, side by side on the PUMA
560's inertia and Jacobian at the experiments' start pose, the time per call of each
and the ratio, and checks that both give the same numbers to rounding.

Run: ``python benchmarks/bench_smalllinalg.py``.
"""

from __future__ import annotations

import numpy as np
from _timing import best

from fti_analysis._smalllinalg import cho_inverse, cho_solve, cholesky, matvec, solve
from fti_analysis.paper.experiments import EXPERIMENTS, start_pose
from fti_analysis.paper.puma560 import true_arm6


def main() -> None:
    arm = true_arm6()
    terms, kin = arm.unchecked_functions()
    q = start_pose(EXPERIMENTS["exp_flat"], arm).tolist()
    qd = [0.01, -0.02, 0.03, 0.0, 0.01, -0.01]
    D, _ = terms(q, qd)
    _, _, J, _ = kin(q, qd)
    b = [1.0, -2.0, 0.5, 0.1, -0.3, 0.2]
    Dn, Jn, bn = np.reshape(D, (6, 6)), np.reshape(J, (6, 6)), np.array(b)
    assert np.allclose(cho_solve(cholesky(D, 6), b, 6), np.linalg.solve(Dn, bn), rtol=1e-12)
    assert np.allclose(solve(J, b, 6), np.linalg.solve(Jn, bn), rtol=1e-10)
    cases = [
        ("D x = b (Cholesky)", lambda: cho_solve(cholesky(D, 6), b, 6),
         lambda: np.linalg.solve(np.reshape(D, (6, 6)), np.array(b))),
        ("D^-1", lambda: cho_inverse(cholesky(D, 6), 6),
         lambda: np.linalg.inv(np.reshape(D, (6, 6)))),
        ("J x = b (pivoted Gauss)", lambda: solve(J, b, 6),
         lambda: np.linalg.solve(np.reshape(J, (6, 6)), np.array(b))),
        ("D v", lambda: matvec(D, b, 6), lambda: np.reshape(D, (6, 6)) @ np.array(b)),
    ]  # fmt: skip
    print(f"{'operation (6 x 6, from tuples)':<30} {'plain floats':>13} {'numpy':>9} {'ratio':>6}")
    for label, ours, ref in cases:
        t_ours, t_ref = best(ours, 20_000), best(ref, 20_000)
        print(f"{label:<30} {t_ours * 1e6:10.2f} us {t_ref * 1e6:6.2f} us {t_ours / t_ref:6.2f}")


if __name__ == "__main__":
    main()
