"""Benchmark of the compiled simulator against the pure-Python loop, side by side.

``simulate(..., backend="compiled")`` gives the Python loop's floats bit for bit
(``tests/test_sim_compiled.py``); this measures what it saves.  Each pair is timed in
turn, round after round, and each side is its best (median in brackets), so that a load
drifting over the minutes falls on both:

* a 20-s Sec. VIII run of the six-axis PUMA 560 (``exp_flat``: JR3-like sensor with
  noise, Coulomb friction, 8 RK4 substeps a period) -- target >= 20x;
* a 6-s Sec. VII run (``fig8``: the three-link arm at 1 kHz, crack) -- target >= 20x,
  at ``simulate``'s level and at ``scenarios.run``'s (which adds the metrics);
* a 40-run Monte Carlo of ``exp_flat`` on 2 Dask workers, end to end (the cluster's
  start, the workers' imports and every run) -- target >= 15x; the Python side is the
  same Monte Carlo with ``FTI_ANALYSIS_SIM_BACKEND=python`` (its rows' ``"auto"`` is then
  the Python loop);
* the compile time, apart: a cold build (an empty cache folder) and a warm open (the
  library on disk, a new process), for each of the two configurations.

Run: ``python benchmarks/bench_compiled.py [ROUNDS]``; the output is committed in
``benchmarks/results/bench_compiled.txt``.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

from fti_analysis.paper import experiments as ex
from fti_analysis.paper.scenarios import run


def _sim8(backend: str):
    return ex.simulate_experiment(ex.experiment("exp_flat"), backend=backend)


def _sim7(backend: str):
    return run("fig8", backend=backend)


def _sim7_only(backend: str):
    """fig8's simulate() alone (the scenario's set-up and metrics left out)."""
    from fti_analysis.paper import scenarios
    from fti_analysis.sim import simulate

    captured = {}
    real = scenarios.simulate

    def spy(*args, **kwargs):
        captured["args"], captured["kwargs"] = args, kwargs
        return real(*args, **kwargs)

    scenarios.simulate = spy
    try:
        run("fig8", backend=backend)
    finally:
        scenarios.simulate = real
    args, kwargs = captured["args"], captured["kwargs"]
    t0 = time.perf_counter()
    simulate(*args, **kwargs)
    return time.perf_counter() - t0


def _pair(fn, rounds: int, what: str) -> tuple[float, float]:
    fn("compiled")  # build (or open) the library once, outside the timing
    times = {"python": [], "compiled": []}
    for _ in range(rounds):
        for backend in ("python", "compiled"):
            t0 = time.perf_counter()
            out = fn(backend)
            dt = time.perf_counter() - t0 if not isinstance(out, float) else out
            times[backend].append(dt)
    py, cc = min(times["python"]), min(times["compiled"])
    print(
        f"{what}: python {py:.3f} s (median {statistics.median(times['python']):.3f}), "
        f"compiled {cc * 1e3:.1f} ms (median {statistics.median(times['compiled']) * 1e3:.1f}); "
        f"{py / cc:.1f}x"
    )
    return py, cc


_MC = """
import time, sys
t0 = time.perf_counter()
from fti_analysis.paper import montecarlo as mc
from fti_analysis.sweep import Distribution
res = mc.montecarlo("exp_flat", {"friction": Distribution("uniform", 0.5, 2.0)}, 40, 7,
                    workers=2)
rows = res.rows if hasattr(res, "rows") else list(res)
print(time.perf_counter() - t0, len(rows))
"""


def _montecarlo(backend: str) -> tuple[float, int]:
    # the rows simulate with backend="auto"; FTI_ANALYSIS_SIM_BACKEND=python makes it the
    # Python loop (the workers inherit the variable)
    env = dict(os.environ, FTI_ANALYSIS_SIM_BACKEND="python" if backend == "python" else "")
    out = subprocess.run(
        [sys.executable, "-c", _MC, backend], capture_output=True, text=True, check=False, env=env
    )
    if out.returncode != 0:
        raise RuntimeError(f"the {backend} Monte Carlo failed:\n{out.stderr[-3000:]}")
    wall, n = out.stdout.split()[-2:]
    return float(wall), int(n)


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at the start")
    py8, cc8 = _pair(_sim8, max(2, rounds // 2), "exp_flat, 20 s, six-axis (simulate_experiment)")
    _pair(_sim7_only, rounds, "fig8, 6 s, three-link (simulate)")
    _pair(_sim7, rounds, "fig8, 6 s, three-link (scenarios.run, with its metrics)")
    steps8 = 4001
    print(f"exp_flat per control period: python {py8 / steps8 * 1e6:.0f} us, "
          f"compiled {cc8 / steps8 * 1e6:.1f} us")  # fmt: skip
    mc = {}
    for backend in ("python", "compiled"):
        mc[backend] = _montecarlo(backend)
    print(
        f"Monte Carlo, 40 runs of exp_flat on 2 workers, end to end: python "
        f"{mc['python'][0]:.1f} s, compiled {mc['compiled'][0]:.1f} s; "
        f"{mc['python'][0] / mc['compiled'][0]:.1f}x ({mc['compiled'][1]} rows each)"
    )
    # compile time, apart: cold (an empty cache folder) and warm (on disk, a new process)
    cold = tempfile.mkdtemp(prefix="fti-c-cold-")
    for label in ("cold", "warm"):
        env = dict(os.environ, FTI_ANALYSIS_C_CACHE=cold)
        out = subprocess.run([sys.executable, "-c", _PROBE], env=env, check=True,
                             capture_output=True, text=True)  # fmt: skip
        for line in out.stdout.splitlines():
            print(f"{label}: {line}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


_PROBE = """
from fti_analysis.paper import experiments as ex
from fti_analysis.paper import scenarios
from fti_analysis.sim import _cbuild
scenarios.run("fig8", duration=0.05, backend="compiled")
ex.simulate_experiment(ex.experiment("exp_flat"), 0.05, backend="compiled")
for (_, _, info), what in zip(_cbuild._OPEN.values(), ("fig8 (3 joints)", "exp_flat (6 joints)")):
    print(f"{what}: {info.cache}, compile {info.compile_s:.2f} s, open {info.load_s * 1e3:.1f} ms")
"""


if __name__ == "__main__":
    main()
