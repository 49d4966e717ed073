"""Benchmark of ``fti_analysis.sweep.run_sweep`` on Dask, in one run.

1. **Overhead per task** for a tiny task, ``ForceLoop.eta_bound`` at one stiffness
   (a fraction of a millisecond): serially in this process, then on a 2-worker
   ``LocalCluster`` with 1, 10 and 100 parameter sets per Dask task, and the
   automatic batch size.  The overhead per parameter set, in worker-seconds, is
   wall x workers / sets minus the task's own time measured on the workers in the
   same run (``elapsed_s`` of each row), so that the machine's timing noise between
   runs does not enter it; its share of the task's time says which batch keeps it
   under 10 %.  Then the overhead against the same sweep run serially, best of three
   alternating runs, on 1 worker (a core left to the client and the scheduler) and on
   2 workers (all of this 2-core machine).
2. **Scaling**: 16 three-link scenario runs (``paper.runs.run("fig8", eta=...)``,
   about 0.7 s each) serially, on 1 worker and on 2 workers (cluster start-up timed
   apart), the throughput per worker and the parallel efficiency; beside them the
   previous design, a 2-process ``ProcessPoolExecutor``.
3. **The 46-run sensitivity sweep** of the Sec. VIII experiments (about 18 s a run):
   serially against a 2-worker ``LocalCluster`` started by ``run_sweep`` itself
   (start-up included) and the previous design's process pool, whether they give the
   same rows, and a projection to 64
   workers from the measured time a run and this sweep's parallel efficiency.

The machine's speed drifts by up to 2x over tens of seconds (the same 0.4-s run took
0.41-0.82 s within a minute), so single timings here carry that noise; part 1 takes the
best of three alternating runs.

Run: ``python benchmarks/bench_sweep.py [--parts 1,2,3]`` (about 25 minutes with
part 3 on two cores); the output is committed in ``benchmarks/results/bench_sweep.txt``.
"""

from __future__ import annotations

import argparse
import functools
import os
import time

import numpy as np


def _strip(rows):
    """Rows without their wall times (the only column that may differ)."""
    return [{k: v for k, v in r.items() if k != "elapsed_s"} for r in rows]


def _kw_call(job):
    """``fn(**params)`` (top level, for the process pool of the previous design)."""
    fn, params = job
    return fn(**params)


def _process_pool(fn, params, n: int) -> tuple[float, list]:
    """The previous design: ``concurrent.futures.ProcessPoolExecutor.map``, start-up included."""
    from concurrent.futures import ProcessPoolExecutor

    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=n) as pool:
        out = list(pool.map(_kw_call, [(fn, p) for p in params]))
    return time.perf_counter() - t0, out


def _cluster(n: int):
    import logging

    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    client = Client(cluster)
    client.run(lambda: __import__("fti_analysis.paper.runs"))  # warm the imports
    return client, cluster, time.perf_counter() - t0


def tiny_tasks() -> None:
    from fti_analysis.design import ForceLoop
    from fti_analysis.sweep import run_sweep

    loop = ForceLoop(50.0, 1571.0, 0.001, inner="ideal")
    fn = functools.partial(ForceLoop.eta_bound, loop)
    n = 20000
    params = [{"ke": 1e4 * (1.0 + i / n)} for i in range(n)]
    run_sweep(fn, params[:200], client="serial", progress=False)  # warm
    t0 = time.perf_counter()
    serial = run_sweep(fn, params, client="serial", progress=False)
    t_serial = time.perf_counter() - t0
    per_task = t_serial / n
    print(f"1. tiny tasks: ForceLoop.eta_bound, {n} stiffnesses")
    print(f"   serial: {t_serial:.2f} s, {1e3 * per_task:.2f} ms a set")
    client, cluster, t_start = _cluster(2)
    try:
        print(f"   2-worker LocalCluster start-up: {t_start:.1f} s (timed apart)")
        for batch, m in ((1, 400), (10, 2000), (100, n), (None, n)):
            run_sweep(fn, params[:40], client=client, batch_size=batch, progress=False)
            t0 = time.perf_counter()
            res = run_sweep(fn, params[:m], client=client, batch_size=batch, progress=False)
            wall = time.perf_counter() - t0
            work = float(np.mean(res.column("elapsed_s")))  # the task's own time, this run
            over = wall * 2 / m - work
            share = over / work
            same = _strip(res.rows) == _strip(serial.rows[:m])
            label = "auto" if batch is None else f"{batch:>4}"
            print(
                f"   batch {label} ({m:>5} sets): {wall:6.2f} s wall, overhead "
                f"{1e3 * over:6.3f} ms a set = {100 * share:5.0f} % of the task "
                f"({'under' if share < 0.1 else 'over'} 10 %); rows as serial: {same}"
            )
    finally:
        client.close()
        cluster.close()
    # Dask's overhead against the same sweep run serially: best of three, alternating
    print("   against the serial sweep (best of 3 alternating runs each, batch auto):")
    for w in (1, 2):
        client, cluster, _ = _cluster(w)
        try:
            run_sweep(fn, params[:40], client=client, progress=False)
            ser, dist = [], []
            for _ in range(3):
                t0 = time.perf_counter()
                run_sweep(fn, params, client="serial", progress=False)
                ser.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                run_sweep(fn, params, client=client, progress=False)
                dist.append(time.perf_counter() - t0)
        finally:
            client.close()
            cluster.close()
        share = (min(dist) * w - min(ser)) / min(ser)
        print(
            f"   {w} worker(s): serial {min(ser):.2f} s, Dask {min(dist):.2f} s wall; overhead "
            f"(wall x workers - serial) / serial = {100 * share:.0f} % "
            f"({'under' if share < 0.1 else 'over'} 10 %)"
        )


def scaling() -> float:
    from fti_analysis.paper.runs import run
    from fti_analysis.sweep import run_sweep

    params = [{"name": "fig8", "eta": 0.05 + 0.04 * i} for i in range(16)]
    run("fig8")  # warm the kernels in this process
    t0 = time.perf_counter()
    serial = run_sweep(run, params, client="serial", progress=False)
    t_serial = time.perf_counter() - t0
    print(f"2. scaling: {len(params)} fig8 runs (eta 0.05 .. 0.65)")
    print(f"   serial: {t_serial:.1f} s, {t_serial / len(params):.2f} s a run")
    walls = {}
    for n in (1, 2):
        client, cluster, t_start = _cluster(n)
        try:
            run_sweep(run, params[:n], client=client, progress=False)  # warm each worker
            t0 = time.perf_counter()
            res = run_sweep(run, params, client=client, progress=False)
            walls[n] = time.perf_counter() - t0
        finally:
            client.close()
            cluster.close()
        rate = len(params) / walls[n]
        print(
            f"   {n} worker(s): {walls[n]:5.1f} s (start-up {t_start:.1f} s apart), "
            f"{rate:.2f} runs/s, {rate / n:.2f} runs/s a worker, speed-up over serial "
            f"{t_serial / walls[n]:.2f}, rows as serial: {_strip(res.rows) == _strip(serial.rows)}"
        )
    t_pool, out = _process_pool(run, params, 2)
    same = [r.metrics for r in out] == [
        {k: v for k, v in r.items() if k in out[0].metrics} for r in serial.rows
    ]
    print(
        f"   previous design, a 2-process ProcessPoolExecutor (start-up included): "
        f"{t_pool:.1f} s; Dask 2 workers / pool: {walls[2] / t_pool:.2f}; metrics as serial: {same}"
    )
    eff = walls[1] / (2 * walls[2])
    print(f"   parallel efficiency at 2 workers (1-worker time / (2 x 2-worker time)): {eff:.2f}")
    return eff


def sensitivity_sweep() -> None:
    from fti_analysis.paper.experiments import sensitivity

    print("3. the 46-run sensitivity sweep of the Sec. VIII experiments")
    t0 = time.perf_counter()
    serial = sensitivity(client="serial")
    t_serial = time.perf_counter() - t0
    print(f"   serial: {t_serial:.0f} s ({len(serial)} runs)")
    t0 = time.perf_counter()
    dist = sensitivity(workers=2)
    t_dist = time.perf_counter() - t0
    ratio = t_serial / t_dist
    print(f"   2-worker LocalCluster (start-up included): {t_dist:.0f} s")
    from fti_analysis.paper.experiments import sensitivity_row

    params = [{k: r[k] for k in ("experiment", "field", "value")} for r in serial]
    t_pool, out = _process_pool(sensitivity_row, params, 2)
    same_pool = [{k: o[k] for k in ("overshoot_pct", "band_motion_pct")} for o in out] == [
        {k: r[k] for k in ("overshoot_pct", "band_motion_pct")} for r in serial
    ]
    print(
        f"   previous design, a 2-process ProcessPoolExecutor: {t_pool:.0f} s; Dask / pool "
        f"{t_dist / t_pool:.2f}; metrics as serial: {same_pool}"
    )
    print(
        f"   speed-up {ratio:.2f} (target >= 1.7: {'met' if ratio >= 1.7 else 'MISSED'}); "
        f"same rows: {serial == dist}"
    )
    per_run = t_serial / len(serial)
    eff = t_serial / (2 * t_dist)  # this sweep's own parallel efficiency on 2 workers
    print(
        f"   projection to 64 workers (one core each): {per_run:.1f} s a six-axis run here; the "
        "scheduler hands out a task in\n   milliseconds (part 1), so such runs scale with the "
        f"workers at this sweep's efficiency ({eff:.2f}):\n   1000 Monte Carlo runs take about "
        f"1000 x {per_run:.1f} s / 64 / {eff:.2f} = {1000 * per_run / 64 / eff / 60:.1f} min, "
        f"against {1000 * per_run / 3600:.1f} h on one core"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--parts", default="1,2,3", help="which parts to run (default: all)")
    args = ap.parse_args()
    parts = {int(p) for p in args.parts.split(",")}
    print(f"bench_sweep on {os.cpu_count()} CPU(s)")
    if 1 in parts:
        tiny_tasks()
    if 2 in parts:
        scaling()
    if 3 in parts:
        sensitivity_sweep()


if __name__ == "__main__":
    main()
