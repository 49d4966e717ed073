"""Benchmark of the exact stability bound: one η*, a 256 × 256 chart, the naive reference.

Targets: one ``exact_eta_bound`` <= 5 ms; a 256 × 256 ``stability_chart`` <= 2 s.
Beside them, the naive reference (``control.c2d`` once per point, then a scan of η
with a general eigenvalue call per step and bisection to 1e-12) on a small random
sample of chart points, the time it would need for the whole chart, the ratio, and
the largest difference between the two η* on the sample.  Also one certified
``quasipolynomial_roots`` call (Fig. 3, ten chains each side).

Run: ``python benchmarks/bench_stability.py`` (best of several repeats,
``time.perf_counter``).
"""

from __future__ import annotations

import time

import numpy as np
from _timing import best

from fti_analysis import _sampled
from fti_analysis.stability import exact_eta_bound, quasipolynomial_roots, stability_chart

N_GRID = 256
N_NAIVE = 40  # chart points timed with the naive reference
BETA = np.geomspace(0.01, 10.0, N_GRID)
KAPPA = np.geomspace(0.001, 10.0, N_GRID)


def main() -> None:
    """Print the measured figures."""
    _sampled.naive_eta_bound(1.0, 600.0, 40_000.0, 0.005, "sampled")  # import control once
    print(f"exact stability benchmark ({N_GRID} x {N_GRID} chart, beta 0.01-10, kappa 0.001-10)")
    for model in _sampled.MODELS:
        t_one = best(lambda m=model: exact_eta_bound(1.0, 600.0, 40_000.0, 0.005, m), 200, 5)
        t_chart = best(lambda m=model: stability_chart(BETA, KAPPA, m), 1, 3)
        rng = np.random.default_rng(0)
        idx_b = rng.integers(0, N_GRID, N_NAIVE)
        idx_k = rng.integers(0, N_GRID, N_NAIVE)
        chart = stability_chart(BETA, KAPPA, model).eta_star
        lam, mass = 0.005, 1.0
        t0 = time.perf_counter()
        diffs = []
        for i, j in zip(idx_k, idx_b, strict=True):
            b = BETA[j] * mass / lam
            ke = KAPPA[i] * mass / lam**2
            naive = _sampled.naive_eta_bound(mass, b, ke, lam, model)
            diffs.append(abs(naive - chart[i, j]))
        t_naive = (time.perf_counter() - t0) / N_NAIVE
        t_naive_chart = t_naive * N_GRID * N_GRID
        print(f"model {model!r}:")
        print(f"  exact_eta_bound, one point        {t_one * 1e3:8.3f} ms   (target <= 5 ms)")
        print(f"  stability_chart {N_GRID}x{N_GRID}          {t_chart:8.3f} s    (target <= 2 s)")
        print(f"  naive reference, one point        {t_naive * 1e3:8.3f} ms   ({N_NAIVE} points)")
        print(f"  naive reference, whole chart     ~{t_naive_chart:8.0f} s    (extrapolated)")
        print(f"  ratio naive/fast, one point       {t_naive / t_one:8.0f} x")
        print(f"  ratio naive/fast, whole chart     {t_naive_chart / t_chart:8.0f} x")
        print(f"  max |eta*_naive - eta*_fast|      {max(diffs):8.1e}")
    t_qp = best(lambda: quasipolynomial_roots(0.2, 1.0, 600.0, 40_000.0, 0.005), 5, 3)
    qp = quasipolynomial_roots(0.2, 1.0, 600.0, 40_000.0, 0.005)
    print(
        f"quasipolynomial_roots (Fig. 3, eta = 0.2, 10 chains): {t_qp * 1e3:.1f} ms, "
        f"{qp.count} roots, {qp.contour_points} contour points"
    )


if __name__ == "__main__":
    main()
