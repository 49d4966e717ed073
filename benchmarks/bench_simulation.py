"""Benchmark of the simulation engine: one scenario, all figures, and a toolbox anchor.

Prints (best of N, ``time.perf_counter``; the machine's run-to-run spread is some 20 %):

* one 6-s scenario with friction and contact (``fig8``: crack, adaptation) -- target <= 1 s;
* every figure, Figs. 1-13 (18 scenario runs and the plots) -- target <= 60 s;
* the anchor: roboticstoolbox-python ``fdyn`` on the same three PUMA 560 links
  (Coulomb and viscous friction on, a simple PD hold about the start pose), timed on
  a short span and given per simulated second, and the ratio to this engine;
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

from fti_analysis.paper.figures import save_figures  # noqa: E402
from fti_analysis.paper.puma560 import Q_READY  # noqa: E402
from fti_analysis.paper.scenarios import run  # noqa: E402


def toolbox_seconds_per_simulated_second(span: float = 0.02) -> float:
    """rtb ``fdyn`` (RK45) on links 1-3 with friction and a PD hold, wall s per sim s."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    puma = rtb.models.DH.Puma560()
    arm = rtb.DHRobot(puma.links[:3], tool=SE3.Tz(puma.links[3].d))
    for link in arm.links:  # the paper's friction: 5 sgn(q') + 8 q' at every joint
        link.B = 8.0 / link.G**2 if link.G else 8.0
        link.Tc = np.array([5.0, -5.0]) / abs(link.G) if link.G else np.array([5.0, -5.0])
    q0 = np.array(Q_READY, dtype=float)
    kp, kd = 200.0, 20.0

    def pd(robot, t, q, qd):
        return robot.gravload(q) + kp * (q0 - q) - kd * qd

    t0 = time.perf_counter()
    arm.fdyn(span, q0 + 0.01, pd, dt=0.001)
    return (time.perf_counter() - t0) / span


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
    with tempfile.TemporaryDirectory() as tmp:
        every = best(lambda: save_figures(out=tmp), 1, 1)
    print(f"all figures, Figs. 1-13 (18 runs + plots): {every:.1f} s (target <= 60 s)")
    rtb_rate = toolbox_seconds_per_simulated_second()
    ours = one / 6.0
    print(f"roboticstoolbox fdyn, links 1-3, friction, PD hold: {rtb_rate:.1f} s per simulated s")
    print(f"this engine: {ours:.3f} s per simulated s -> {rtb_rate / ours:.0f} x faster")


if __name__ == "__main__":
    main()
