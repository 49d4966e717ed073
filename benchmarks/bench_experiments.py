"""Benchmark of the simulated Sec. VIII experiments: run time and substep convergence.

Prints (``time.perf_counter``):

* the wall time of each 20-s experiment (six-axis loop at 200 Hz, RK4 with the
  default 8 substeps a period), and per simulated second;
* the substep study behind that default: for n_sub = 2, 4, 8, 16 on the flat
  surface (first 5.5 s: impact, hold and the joints' break-away at the traverse
  start), the impact overshoot, the force held while the joints stick, and the
  largest deviation once the traverse has started -- with Coulomb friction the last
  one needs 8 substeps.

Run: ``python benchmarks/bench_experiments.py``.
"""

from __future__ import annotations

import time

import numpy as np

from fti_analysis.paper.experiments import (
    EXPERIMENTS,
    experiment,
    experiment_metrics,
    run_experiment,
    simulate_experiment,
)


def main() -> None:
    print("simulated experiments (20 s each, default n_sub):")
    for name in EXPERIMENTS:
        t0 = time.perf_counter()
        res = run_experiment(name)
        wall = time.perf_counter() - t0
        print(
            f"  {name:<11} {wall:6.1f} s  ({wall / res.t[-1]:.2f} s per simulated s); "
            f"overshoot {res.metrics['overshoot_pct']:.0f} %, "
            f"band in motion {res.metrics['band_motion_pct']:.1f} %"
        )
    print("substep study, exp_flat, 0-5.5 s (traverse starts at 4 s):")
    head = ("n_sub", "wall s", "overshoot %", "hold f (N)", "dev > 4 s (N)")
    print("  " + " ".join(f"{h:>{w}}" for h, w in zip(head, (5, 7, 12, 11, 14), strict=True)))
    for n in (2, 4, 8, 16):
        exp = experiment("exp_flat", n_sub=n)
        t0 = time.perf_counter()
        res = simulate_experiment(exp, 5.5)
        wall = time.perf_counter() - t0
        m = experiment_metrics(res, exp.t_move, 5.5)
        hold = (res.t > 3.5) & (res.t < 4.0)
        late = res.t >= 4.0
        print(
            f"  {n:>5} {wall:7.1f} {m['overshoot_pct']:12.2f} "
            f"{np.mean(res.f_press[hold]):11.3f} "
            f"{np.max(np.abs(res.f_press[late] - res.fd[late])):14.2f}"
        )


if __name__ == "__main__":
    main()
