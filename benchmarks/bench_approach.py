"""Benchmark of the contact transition against a fine-step brute force, in one run.

The exact hybrid loop (:meth:`ForceLoop.approach_response`: per-tick matrix
exponentials, switches located in closed form) against the brute-force reference of
``tests/test_approach_brute.py`` (written from the semantics alone: DOP853 at rtol
1e-12, steps of at most T/16, an event on p = 0 that switches the mode), on the
KR210-like loop of the contact-transition notebook (m = 200, b = 6000, 500 Hz, the
JR3-like sensor, one tick late, f_d = 20 N):

* a 2-s approach response at 40 mm/s onto 2e5 N/m (the impact loses contact once);
* ``approach_speed_limit`` over 2e4 .. 2e5 N/m, against a brute-force limit at the
  worst stiffness: the reference bisected on the loss/no-loss boundary (1-s runs)
  to the limit's 1e-4;
* ``design(2e4, 2e5, approach_speed=0.04, b_range=(2000, 30000))``, against one
  brute-force run that checks its answer (no loss at the chosen b and η, at the
  worst stiffness).

Each row gives the time of both (best of ``REPEATS`` for the exact ones, one run for
the brute force; the caches of per-stiffness limits and certificates are cleared
before every exact call), their ratio and the agreement.  Run:
``python benchmarks/bench_approach.py``; the output is committed in
``benchmarks/results/bench_approach.txt``.
"""

from __future__ import annotations

import importlib.util
import math
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _timing import best  # noqa: E402

from fti_analysis.design import (  # noqa: E402
    ForceLoop,
    Sensor,
    _approach,  # noqa: E402
)

REPEATS = 3
ETA = 0.00337


def _reference_module():
    path = ROOT / "tests" / "test_approach_brute.py"
    spec = importlib.util.spec_from_file_location("approach_brute", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["approach_brute"] = mod
    spec.loader.exec_module(mod)
    return mod


def _clear() -> None:
    _approach._LIMITS.clear()
    _approach._CERTS.clear()


def main() -> None:
    ref = _reference_module()
    loop = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))
    rows = []

    # 1. a 2-s response
    exact = loop.approach_response(ETA, 2e5, speed=0.04, duration=2.0)
    t_exact = best(lambda: loop.approach_response(ETA, 2e5, speed=0.04, duration=2.0),
                   repeat=REPEATS)  # fmt: skip
    t0 = time.perf_counter()
    brute = ref.reference(loop, ETA, 2e5, speed=0.04, duration=2.0)
    t_brute = time.perf_counter() - t0
    agree = (
        f"losses {exact.contact_losses}/{brute.contact_losses}, peak "
        f"{abs(exact.peak_force / brute.peak_force - 1):.1e} rel"
    )
    rows.append(("approach_response, 2 s", t_exact, t_brute, agree))

    # 2. the speed limit over the range
    def limit():
        _clear()
        return loop.approach_speed_limit(ETA, 2e4, 2e5, full_output=True)

    lim = limit()
    t_lim = best(limit, repeat=REPEATS)
    t0 = time.perf_counter()
    lo, hi = 0.5 * lim.speed, 2.0 * lim.speed
    runs = 0
    while hi - lo > 1e-4 * hi:
        mid = math.sqrt(lo * hi)
        runs += 1
        if ref.reference(loop, ETA, lim.ke, speed=mid, duration=1.0).contact_losses:
            hi = mid
        else:
            lo = mid
    t_blim = time.perf_counter() - t0
    agree = (
        f"limit {1e3 * lim.speed:.4f} mm/s, brute {1e3 * lo:.4f}..{1e3 * hi:.4f} mm/s "
        f"({runs} runs at ke = {lim.ke:g})"
    )
    rows.append(("approach_speed_limit 2e4..2e5", t_lim, t_blim, agree))

    # 3. the design with a b search
    def design():
        _clear()
        return loop.design(2e4, 2e5, approach_speed=0.04, b_range=(2000.0, 30000.0))

    d = design()
    t_des = best(design, repeat=REPEATS)
    t0 = time.perf_counter()
    check = ref.reference(d.loop, d.eta, d.approach_ke, speed=0.04, duration=2.0)
    t_bdes = time.perf_counter() - t0
    agree = (
        f"b = {d.loop.b:.5g}, eta = {d.eta:.4g}, limit {1e3 * d.approach_speed_limit:.4g} mm/s;"
        f" brute at 40 mm/s: {check.contact_losses} losses"
    )
    rows.append(("design, b search, 40 mm/s", t_des, t_bdes, agree))

    print(f"# bench_approach: exact hybrid loop vs fine-step brute force ({platform.machine()},"
          f" Python {platform.python_version()})")  # fmt: skip
    print(f"# {'operation':<32}{'exact':>10}{'brute':>11}{'ratio':>9}  agreement")
    for name, te, tb, ag in rows:
        print(f"{name:<34}{1e3 * te:>8.1f}ms{tb:>10.2f}s{tb / te:>8.0f}x  {ag}")


if __name__ == "__main__":
    main()
