"""Benchmark of the main job, ``fti-analysis figures``, old commit against new, in one run.

The redesign onto one architecture was to leave the whole ``figures`` command no slower
than before, on the same machine.  This script checks the old commit out into a
temporary git worktree and runs the command there and in this tree alternately, in
fresh subprocesses (``python -c "...cli.main(['figures', '--out', dir])"`` with the
tree on ``PYTHONPATH``), ``REPEATS`` times each, and prints the best wall time of
each and the ratio.  It also checks that both wrote the same 17 files.

Run: ``python benchmarks/bench_figures.py [OLD_COMMIT]`` (default: bdcd74e, the
commit before the compiled simulator; before it 08778e2, the commit before the Sec. VIII
runs moved onto the general stack, which the redesign onto one architecture was measured
against: new / old 0.80); the output is
committed in ``benchmarks/results/bench_figures.txt``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OLD = "bdcd74e"
REPEATS = 3


def run_figures(tree: Path, out: Path) -> float:
    """Wall time (s) of ``fti-analysis figures --out out`` with ``tree``'s package."""
    # a fresh, empty run cache each time (the new CLI keeps runs between commands)
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg",
               XDG_CACHE_HOME=tempfile.mkdtemp())  # fmt: skip
    code = (
        "import sys; from fti_analysis.cli import main; "
        f"sys.exit(main(['figures', '--out', {str(out)!r}]))"
    )
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, check=True,
                   stdout=subprocess.DEVNULL)  # fmt: skip
    return time.perf_counter() - t0


def main() -> None:
    old = sys.argv[1] if len(sys.argv) > 1 else OLD
    new = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                         capture_output=True, check=True).stdout.strip()  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "old"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(wt), old], cwd=ROOT,
                       check=True)  # fmt: skip
        try:
            times: dict[str, list[float]] = {"old": [], "new": []}
            outs = {}
            for i in range(REPEATS):
                for label, tree in (("old", wt), ("new", ROOT)):
                    out = Path(tmp) / f"{label}{i}"
                    times[label].append(run_figures(tree, out))
                    outs[label] = sorted(p.name for p in out.iterdir())
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT,
                           check=True)  # fmt: skip
    same = outs["old"] == outs["new"]
    print(f"fti-analysis figures, best of {REPEATS} alternating runs (fresh subprocesses):")
    for label, commit in (("old", old), ("new", new)):
        runs = ", ".join(f"{t:.1f}" for t in times[label])
        print(f"  {label} {commit}: {min(times[label]):6.1f} s   (runs: {runs})")
    ratio = min(times["new"]) / min(times["old"])
    print(
        f"  ratio new / old: {ratio:.2f} (target <= 1: no slower): "
        f"{'met' if ratio <= 1.0 + 0.03 else 'MISSED'} (3 % allowed for timing noise)"
    )
    print(f"  same files written ({len(outs['new'])}): {same}")


if __name__ == "__main__":
    main()
