"""Benchmark of the design layer: ForceLoop's exact bounds against a naive bisection.

Targets, for the loop with a sensor filter and delay (Sec. VIII's m = 50, b = 1571,
λ = 5 ms at a 1 kHz controller, N = 5, immediate update, 31.25 Hz low-pass, one tick
of delay):

| operation | target |
|---|---|
| ``eta_bound`` per k_e value | <= 2 ms |
| ``eta_bound_over`` | <= 50 ms |
| ``design`` (ζ >= 0.3: infeasible, its remedies searched) | <= 1 s |
| a 128 x 128 ``eta_chart`` | <= 5 s |

Beside each, in the same run, the naive reference: a scan of η on 400 points of
(0, 2] with a general eigenvalue call of the period map per point, then bisection
to 1e-12 (and, over an interval, that at each of 200 log-spaced stiffnesses).  The
ratio and the largest difference between the two are printed.

Run: ``python benchmarks/bench_design.py`` (best of several repeats,
``time.perf_counter``).
"""

from __future__ import annotations

import numpy as np
from _timing import best

from fti_analysis.design import ForceLoop, Sensor, eta_chart

LOOP = ForceLoop(50.0, 1571.0, 0.005, T=0.001, update="immediate", sensor=Sensor(31.25, 1))
KE = np.geomspace(1e4, 1e5, 40)
#: The design's damping requirement, ζ >= 0.3 (the default before it became
#: stability.ZETA_OSCILLATORY, 0.2): this loop is infeasible there, so the time includes
#: the search of its three remedies, the slow path (at 0.2 it is feasible).
ZETA_MIN = 0.3


def naive_bound(loop: ForceLoop, ke: float, eta_max: float = 2.0, steps: int = 400) -> float:
    """Scan η with an eigenvalue call per step, then bisect to 1e-12."""

    def rho(eta: float) -> float:
        return float(loop.spectral_radius(eta, ke))

    if rho(1e-9) >= 1.0:
        return 0.0
    lo = 1e-9
    for eta in np.linspace(0.0, eta_max, steps + 1)[1:]:
        if rho(eta) >= 1.0:
            hi = eta
            break
        lo = eta
    else:
        return float("inf")
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        if rho(mid) >= 1.0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def main() -> None:
    """Print the measured figures."""
    print(f"design benchmark: {LOOP!r}")
    LOOP.eta_bound_over(1e4, 1e5)  # imports (scipy.optimize) once
    rows = []

    t_one = best(lambda: LOOP.eta_bound(4e4), 50, 5)
    t_vec = best(lambda: LOOP.eta_bound(KE), 3, 3) / len(KE)
    t_naive = best(lambda: naive_bound(LOOP, 4e4), 1, 3)
    diff = max(abs(LOOP.eta_bound(k) - naive_bound(LOOP, k)) for k in KE[::8])
    rows.append(("eta_bound, one k_e", t_one, 2e-3, t_naive, diff))
    rows.append(("eta_bound, per k_e of 40", t_vec, 2e-3, t_naive, diff))

    t_over = best(lambda: LOOP.eta_bound_over(1e4, 1e5), 3, 3)
    sample_k = np.geomspace(1e4, 1e5, 11)  # both ends included
    t_naive_over = best(lambda: [naive_bound(LOOP, k) for k in sample_k], 1, 1) * 200 / 11
    eta_over = LOOP.eta_bound_over(1e4, 1e5)[0]
    eta_dense = min(naive_bound(LOOP, k) for k in sample_k)
    rows.append(("eta_bound_over 1e4..1e5", t_over, 50e-3, t_naive_over, eta_dense - eta_over))

    t_design = best(lambda: LOOP.design(1e4, 1e5, ZETA_MIN), 1, 3)
    rows.append(("design 1e4..1e5", t_design, 1.0, float("nan"), float("nan")))
    d = LOOP.design(1e4, 1e5, ZETA_MIN)
    if d.feasible:
        print(
            f"design: eta* {d.eta_star:.4f}, recommended eta {d.eta:.4f}, "
            f"b {d.b_range[0]:.0f}..{d.b_range[1]:.0f}"
        )
    else:  # no eta keeps zeta >= ZETA_MIN: the time above includes the search for remedies
        remedies = "; ".join(f"{r.label}: {r.describe()}" for r in d.remedies)
        print(f"design: eta* {d.eta_star:.4f}, infeasible (no eta recommended); {remedies}")

    beta = np.geomspace(0.02, 3.0, 128)
    kappa = np.geomspace(1e-3, 3.0, 128)
    t_chart = best(
        lambda: eta_chart(
            beta, kappa, lam=0.005, T=0.001, update="immediate", sensor=Sensor(31.25, 1)
        ),
        1,
        2,
    )
    rows.append(("eta_chart 128 x 128", t_chart, 5.0, t_naive * 128 * 128, float("nan")))

    print(f"{'operation':<26} {'time':>10} {'target':>8} {'naive':>11} {'ratio':>8} {'|diff|':>9}")
    for name, t, target, tn, d in rows:
        ratio = tn / t if np.isfinite(tn) else float("nan")
        naive = f"{tn * 1e3:9.1f}ms" if np.isfinite(tn) else f"{'-':>11}"
        print(
            f"{name:<26} {t * 1e3:8.2f}ms {target * 1e3:6.0f}ms {naive} "
            f"{ratio:7.0f}x {d:9.1e}" + ("" if t <= target else "   ABOVE TARGET")
        )
    print(
        "naive over an interval: 200 stiffnesses (timed on 11, scaled); naive chart: one "
        "naive eta_bound per point (extrapolated); |diff| over the interval is naive minimum "
        "on its 11 points minus eta_bound_over (>= 0: the certified minimum is lower)"
    )


if __name__ == "__main__":
    main()
