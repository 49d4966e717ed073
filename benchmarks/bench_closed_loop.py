"""Benchmark of the robot-loop stability analysis.

Times, at the Fig. 8 operating point (1 kHz controller, λ = 5 ms): building the
operating point, one linearization (2 × 30 one-period maps by central differences),
one exact η bound from it (scan + bisection on the spectral radius), a 10-point k_e
sweep with η* at each point, and one validation run against the simulator (1 s of
simulated time).  No targets were set; the figures show what a notebook
or a design loop can afford.

Run: ``python benchmarks/bench_closed_loop.py`` (best of several repeats,
``time.perf_counter``).
"""

from __future__ import annotations

import numpy as np
from _timing import best

from fti_analysis import closed_loop as cl


def main() -> None:
    op = cl.operating_point("fig8")
    lin = cl.linearize(op)  # warm-up (code generation, imports)
    eta_star = cl.closed_loop_eta_bound(lin)
    cl.validate(op, 0.9 * eta_star, lin=lin)
    op5 = cl.operating_point("fig8", T=0.005)
    rows = [
        ("operating_point('fig8')", best(lambda: cl.operating_point("fig8"), 3, 3)),
        ("linearize, T = 1 ms (n = 5, 4 RK4 substeps)", best(lambda: cl.linearize(op), 3, 3)),
        ("linearize, T = 5 ms (n = 1, 20 RK4 substeps)", best(lambda: cl.linearize(op5), 3, 3)),
        (
            "closed_loop_eta_bound (from a linearization)",
            best(lambda: cl.closed_loop_eta_bound(lin), 3, 3),
        ),
        (
            "closed_loop_sweep, 10 ke values, with eta*",
            best(lambda: cl.closed_loop_sweep(op, "ke", np.geomspace(1e4, 3e5, 10), True), 1, 2),
        ),
        (
            "validate (1 s simulated, 1 kHz)",
            best(lambda: cl.validate(op, 0.9 * eta_star, lin=lin), 1, 3),
        ),
    ]
    for name, t in rows:
        print(f"{name:<48} {t * 1e3:9.1f} ms")


if __name__ == "__main__":
    main()
