"""Benchmark of the simulation engine: one scenario, all figures, and a toolbox anchor.

Prints (best of N, ``time.perf_counter``; the machine's run-to-run spread is some 20 %):

* one 6-s scenario with friction and contact (``fig8``: crack, adaptation) -- target <= 1 s;
* every figure, Figs. 1-13 (18 scenario runs and the plots) -- target <= 60 s;
* the anchor: roboticstoolbox-python ``fdyn`` on the same three PUMA 560 links (the
  tool at the wrist centre, the motor inertias G^2 Jm that this engine's arm has too;
  Coulomb and viscous friction on, 5 sgn(q') + 8 q' at every joint as in Sec. VII; a
  simple PD hold about the start pose), given per simulated second, and the ratio to
  this engine (goal: >= 3000x).  Its integrator (RK45) shrinks its steps at every
  Coulomb sign change, so its cost is its count of right-hand-side evaluations: over
  the first 0.01 s (the start) about 10 % more per simulated second than later on, so
  the rate is that of the steady state, the evaluations counted between 0.01 s and
  0.1 s (a count that does not depend on the machine's load), times the best
  per-evaluation time of the runs; extrapolating one run of the first 0.02 s, as this
  script once did, overstated it by about 4 % (1.69e6 evaluations per simulated
  second against 1.62e6 from 0.01 s to 0.1 s, rtb 1.5.0).  The short toolbox runs
  and fig8 are timed in turn, round after round, and each side is its best, so that
  a load drifting over the minutes does not fall on one side only (timed one after
  the other, the same code gave 2583x in one run and 3335x in the next).  The PD
  hold never breaks the
  5 N m of static friction (the arm sticks): an anchor for the cost of the dynamics
  with friction, not the same task as fig8;
* the previous design side by side: the same scenario with the package of ``OLD`` (a
  git worktree, in a subprocess; default ``OLD``), best of 5 each.

Run: ``python benchmarks/bench_simulation.py [OLD_COMMIT]``; the output is committed in
``benchmarks/results/bench_simulation.txt``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from _timing import best  # noqa: E402

from fti_analysis.paper.figures import runs_needed, save_figures  # noqa: E402
from fti_analysis.paper.puma560 import Q_READY  # noqa: E402
from fti_analysis.paper.runs import results_for  # noqa: E402
from fti_analysis.paper.scenarios import run  # noqa: E402


def toolbox_fdyn(span: float) -> tuple[float, int]:
    """One rtb ``fdyn`` (RK45) run on links 1-3 with friction and a PD hold: wall time
    (s) and right-hand-side evaluations."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    puma = rtb.models.DH.Puma560()
    arm = rtb.DHRobot(puma.links[:3], tool=SE3.Tz(puma.links[3].d))
    for link in arm.links:  # the paper's friction: 5 sgn(q') + 8 q' at every joint
        link.B = 8.0 / link.G**2 if link.G else 8.0
        link.Tc = np.array([5.0, -5.0]) / abs(link.G) if link.G else np.array([5.0, -5.0])
    q0 = np.array(Q_READY, dtype=float)
    kp, kd = 200.0, 20.0
    evaluations = 0

    def pd(robot, t, q, qd):
        nonlocal evaluations
        evaluations += 1
        return robot.gravload(q) + kp * (q0 - q) - kd * qd

    t0 = time.perf_counter()
    arm.fdyn(span, q0 + 0.01, pd, dt=0.001)
    return time.perf_counter() - t0, evaluations


def toolbox_against_fig8(start: float = 0.01, span: float = 0.1, rounds: int = 4) -> dict:
    """rtb ``fdyn``'s wall s per simulated s in steady state, and fig8's best time.

    One ``fdyn`` run of ``span`` s counts the evaluations per simulated second between
    ``start`` and ``span``; then ``rounds`` rounds, each two ``run("fig8")`` and one
    ``fdyn`` run of ``start`` s, side by side, give the best wall time per evaluation
    and the best fig8 (a load that drifts over the minutes falls on both sides).
    """
    wall, n_span = toolbox_fdyn(span)
    per_eval, fig8, n_start = [], [], 0
    for _ in range(rounds):
        fig8.append(best(lambda: run("fig8"), 1, 2))
        t, n_start = toolbox_fdyn(start)
        per_eval.append(t / n_start)
    steady = (n_span - n_start) / (span - start)
    return {
        "rate": steady * min(per_eval),
        "per_eval": min(per_eval),
        "evals_start": n_start / start,
        "evals_steady": steady,
        "first_span": wall / span,
        "fig8": min(fig8),
    }


#: The commit before the Sec. VII scenarios moved onto the general controller and simulator.
OLD = "ccd3638"

_ONE = (
    "import time\n"
    "try:\n"
    "    from fti_analysis.paper.scenarios import run\n"
    "except ImportError:  # a commit before the paper/ package\n"
    "    from fti_analysis.scenarios import run\n"
    "run('fig8'); ts = []\n"
    "for _ in range(5):\n"
    "    t = time.perf_counter(); run('fig8'); ts.append(time.perf_counter() - t)\n"
    "print(min(ts))"
)


def scenario_seconds(tree: Path) -> float:
    """Best of 5 of ``run("fig8")`` with ``tree``'s package, in a fresh subprocess."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run([sys.executable, "-c", _ONE], cwd=tree, env=env, check=True,
                         capture_output=True, text=True)  # fmt: skip
    return float(out.stdout.split()[-1])


def old_against_new(old: str) -> None:
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "old"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(wt), old], cwd=root,
                       check=True)  # fmt: skip
        try:
            t_old, t_new = scenario_seconds(wt), scenario_seconds(root)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=root,
                           check=True)  # fmt: skip
    print(
        f"fig8, old {old} (own three-link controller and simulator) {t_old:.3f} s, "
        f"new (general controller + sim) {t_new:.3f} s: ratio new/old {t_new / t_old:.2f}"
    )


def main() -> None:
    old_against_new(sys.argv[1] if len(sys.argv) > 1 else OLD)
    one = best(lambda: run("fig8"), 1, 5)
    print(
        f"one 6-s scenario (fig8, friction + contact + adaptation): {one:.2f} s "
        f"(target <= 1 s); {6.0 / one:.1f} simulated s per wall s"
    )
    figs = [f"fig{i}" for i in range(1, 14)]  # the simulation figures of Sec. VII
    with tempfile.TemporaryDirectory() as tmp:
        names = runs_needed(figs)  # their runs, computed afresh, then the plots
        every = best(lambda: save_figures(figs, tmp, results=results_for(names)), 1, 1)
    print(f"all figures, Figs. 1-13 ({len(names)} runs + plots): {every:.1f} s (target <= 60 s)")
    rtb = toolbox_against_fig8()
    ours = rtb["fig8"] / 6.0
    print(
        f"roboticstoolbox fdyn: {rtb['evals_start']:.3g} right-hand sides per simulated s "
        f"over the first 0.01 s, {rtb['evals_steady']:.3g} from 0.01 s to 0.1 s; "
        f"{rtb['per_eval'] * 1e6:.0f} us each (best of 4 runs of 0.01 s); "
        f"the 0.1-s run alone {rtb['first_span']:.1f} s per simulated s"
    )
    print(
        f"roboticstoolbox fdyn, links 1-3, friction, PD hold: {rtb['rate']:.1f} s per simulated s"
        " (steady state)"
    )
    ratio = rtb["rate"] / ours
    print(
        f"this engine: {ours:.4f} s per simulated s (fig8 {6 * ours:.3f} s, best of 8 runs "
        f"side by side with those of fdyn) -> {ratio:.0f} x faster"
    )
    print(f"goal >= 3000 x faster than fdyn: {'met' if ratio >= 3000 else 'MISSED'}")


if __name__ == "__main__":
    main()
