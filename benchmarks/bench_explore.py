"""Benchmark of the explorer: one slider move, all 1-D views recomputed and redrawn.

Target: <= 150 ms per move (the median over a sweep of moves of each control), on
both presets.  A move is timed from setting ``controls[name].value`` to the return
of the observers, i.e. :func:`fti_analysis.explore.evaluate` (ForceLoop's numbers)
plus the redraw and the PNG encoding.  Side by side, in the same run, two earlier
designs of the redraw:

* "full": the same persistent figure drawn whole on every move (no blitting);
* "fresh": a new matplotlib figure per move (``pyplot``-style create, plot, save).

Then the robot run of Sec. VIII's experiment (20 s of the six-axis arm): its wall
time and the largest gap between two progress-bar updates (target: <= 1 s).

Run: ``python benchmarks/bench_explore.py``; the output is committed in
``benchmarks/results/bench_explore.txt``.  ``--robot`` runs the robot run alone, its output
committed in ``benchmarks/results/bench_explore_robot.txt``: the explorer's robot runs became
compiled (``simulate(..., backend="auto")``) after the slider moves were measured, and the
slider part does not depend on them.
"""

from __future__ import annotations

import io
import time

import numpy as np
from matplotlib.figure import Figure

from fti_analysis.explore import Explorer, evaluate
from fti_analysis.explore._views import LoopViews

MOVES = {
    "b": lambda v0, i: v0 * (1.0 + 0.03 * (i % 6 + 1)),
    "eta": lambda v0, i: v0 * (0.7 + 0.05 * (i % 6)),
    "ke": lambda v0, i: v0 * (0.8 + 0.06 * (i % 6)),
    "rate_hz": lambda v0, i: v0 * (0.8 + 0.08 * (i % 6)),
    "delay": lambda v0, i: i % 3,
}
REPEATS = 12


def fresh_figure(st: dict) -> bytes:
    """The naive redraw: a new figure with the same four panels, per move."""
    fig = Figure(figsize=(9.6, 6.2), dpi=80, layout="constrained")
    ax = fig.subplots(2, 2).ravel()
    z = st["poles"]
    th = np.linspace(0, 2 * np.pi, 361)
    ax[0].plot(np.cos(th), np.sin(th))
    ax[0].plot(z.real, z.imag, "x")
    ax[1].semilogx(st["ke_grid"], st["eta_curve"])
    ax[1].axhline(st["taylor_bound"], ls="--")
    ax[1].axhline(st["settings"].eta)
    ax[2].plot(st["step"].t, st["step"].force)
    ax[3].plot(st["crack"].t, st["crack"].force_error)
    for a, title in zip(ax, ("poles", "eta*", "step", "crack"), strict=True):
        a.set_title(title)
        a.set_xlabel("x")
        a.set_ylabel("y")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def sweep(ex: Explorer, name: str) -> list[float]:
    c = ex.controls[name]
    v0 = c.value
    out = []
    for i in range(REPEATS):
        t0 = time.perf_counter()
        c.value = MOVES[name](v0, i)
        out.append(time.perf_counter() - t0)
    c.value = v0
    return out


def main() -> None:
    print("explorer benchmark: one slider move = evaluate + redraw + PNG (ms)")
    print(
        f"{'preset':9s} {'control':8s} {'median':>7s} {'p90':>7s} {'max':>7s} {'blits':>6s}"
        f" {'compute':>8s} {'full':>7s} {'fresh':>7s} {'full/new':>8s} {'fresh/new':>9s}"
    )
    worst_median = 0.0
    for preset in ("fig8", "exp_flat"):
        ex = Explorer.preset(preset)
        full = Explorer.preset(preset)
        full._views = LoopViews(blit=False)
        full.update()
        for name in MOVES:
            new = sweep(ex, name)
            blits = 0  # how many moves of a second sweep kept every range (blitted)
            c = ex.controls[name]
            v0 = c.value
            for i in range(REPEATS):
                c.value = MOVES[name](v0, i)
                blits += ex._views.last_render == "blit"
            c.value = v0
            old = sweep(full, name)
            comp, fresh = [], []
            for i in range(REPEATS):
                s = ex.settings().replace(**{name: MOVES[name](v0, i)})
                t0 = time.perf_counter()
                st = evaluate(s, **ex._opts)
                t1 = time.perf_counter()
                fresh_figure(st)
                t2 = time.perf_counter()
                comp.append(t1 - t0)
                fresh.append(t2 - t0)
            med = float(np.median(new))
            worst_median = max(worst_median, med)
            print(
                f"{preset:9s} {name:8s} {1e3 * med:7.1f} {1e3 * np.percentile(new, 90):7.1f} "
                f"{1e3 * max(new):7.1f} {blits:3d}/{REPEATS:<2d} {1e3 * np.median(comp):8.1f} "
                f"{1e3 * np.median(old):7.1f} {1e3 * np.median(fresh):7.1f} "
                f"{np.median(old) / med:7.1f}x {np.median(fresh) / med:8.1f}x"
            )
    print(
        f"largest median per move: {1e3 * worst_median:.1f} ms (target <= 150 ms): "
        f"{'met' if worst_median <= 0.150 else 'MISSED'}"
    )
    robot()


def robot() -> None:
    """The robot run of the ``exp_flat`` preset: its wall time and progress gaps."""
    ex = Explorer.preset("exp_flat")
    t0 = time.perf_counter()
    run = ex.run_robot(wait=True)
    wall = time.perf_counter() - t0
    gaps = np.diff([0.0] + [t for t, _ in ex.progress_log])
    print(
        f"robot run exp_flat ({run.t[-1]:.0f} s simulated): {wall:.1f} s wall, "
        f"{len(ex.progress_log)} progress updates, largest gap {gaps.max():.2f} s "
        f"(target <= 1 s): {'met' if gaps.max() <= 1.0 else 'MISSED'}"
    )


if __name__ == "__main__":
    import sys

    robot() if "--robot" in sys.argv[1:] else main()
