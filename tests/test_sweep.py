"""fti_analysis.sweep: the store, the rows, Dask (a LocalCluster and a real scheduler with
two workers, one killed mid-sweep), interrupt and resume, Monte Carlo draws and summaries.

The runs swept are real: three-link scenario runs (``paper.runs.run``, about 0.7 s
each), whose metrics are checked against the same runs made directly.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from fti_analysis.paper.runs import run
from fti_analysis.stability import taylor_eta_bound
from fti_analysis.sweep import (
    Distribution,
    SchedulerUnreachable,
    SweepStore,
    evaluate,
    parse_vary,
    row_key,
    run_sweep,
    sample_params,
    summarize,
)

ROOT = Path(__file__).resolve().parents[1]

#: Eight short real runs: the crack scenario of Fig. 8 at eight update rates.
ETAS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
FIG8 = [{"name": "fig8", "eta": e} for e in ETAS]


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "elapsed_s"} for r in rows]


@pytest.fixture(scope="module")
def serial_fig8():
    """The eight runs in this process, without Dask."""
    return run_sweep(run, FIG8, client="serial", progress=False)


# -- rows -----------------------------------------------------------------------------
def test_a_row_holds_the_runs_own_metrics_exactly(serial_fig8):
    for p, row in zip(FIG8[:2], serial_fig8.rows[:2], strict=True):
        direct = run(**p).metrics
        assert row["status"] == "ok" and row["error"] is None
        assert row["name"] == "fig8" and row["eta"] == p["eta"]
        for k, v in direct.items():
            assert row[k] == v or (math.isnan(v) and math.isnan(row[k])), k
    # the crack scenario settles more slowly at a low update rate (Fig. 8 against Fig. 7)
    assert serial_fig8.rows[0]["overshoot"] != serial_fig8.rows[3]["overshoot"]


def test_a_run_that_raises_is_a_failed_row_and_the_sweep_goes_on():
    ps = [{"m": 1.0, "b": 600.0, "lam": 0.005}, {"m": -1.0, "b": 600.0, "lam": 0.005}]
    res = run_sweep(taylor_eta_bound, ps, client="serial", progress=False)
    ok, bad = res.rows
    assert ok["status"] == "ok" and ok["result"] == 0.75
    assert bad["status"] == "failed" and bad["error"] == "ValueError: m must be positive, got -1.0"
    assert bad["result"] is None and res.count("failed") == 1


def test_a_diverging_run_is_a_diverged_row_with_when_and_why():
    row = evaluate(run, {"name": "fig3_eta0.2", "T": 0.005, "model": "exact"})
    assert row["status"] == "diverged" and row["diverged"] is True
    assert 0.0 < row["t_diverged"] < 1.0 and "exceeds" in row["reason"]
    direct = run("fig3_eta0.2", T=0.005, model="exact")
    assert row["t_diverged"] == direct.t_diverged and row["reason"] == direct.reason


def test_results_that_are_not_scalars_or_repeat_a_parameter_fail_with_a_named_error():
    row = evaluate(lambda x: {"y": [1, 2]}, {"x": 1.0})
    assert row["status"] == "failed" and "result 'y' must be a number" in row["error"]
    row = evaluate(lambda x: {"x": 2.0}, {"x": 1.0})
    assert row["status"] == "failed" and "repeat a parameter" in row["error"]


@pytest.mark.parametrize(
    "params, kw, exc, message",
    [
        ({"m": 1.0}, {}, TypeError, "params must be a sequence of mappings"),
        ([1.0], {}, TypeError, "params[0] must be a mapping"),
        ([{"m": float("nan")}], {}, ValueError, "params[0]['m'] is NaN"),
        ([{"m": [1.0]}], {}, TypeError, "params[0]['m'] must be a number"),
        ([{"status": 1.0}], {}, ValueError, "'status' is a column of every row"),
        ([{"m": 1.0}], {"batch_size": 0}, ValueError, "batch_size must be >= 1, got 0"),
        ([{"m": 1.0}], {"workers": 0}, ValueError, "workers must be >= 1, got 0"),
        ([{"m": 1.0}], {"client": 3}, TypeError, "client must be None, 'serial'"),
        ([{"m": 1.0}], {"store": "/proc/x/s.csv"}, ValueError, "the folder of '/proc/x/s.csv'"),
        ([{"m": 1.0}], {"progress": "yes"}, TypeError, "progress must be a bool"),
    ],
)
def test_bad_sweep_input_is_a_clear_error_before_any_run(params, kw, exc, message):
    with pytest.raises(exc, match=None) as info:
        run_sweep(taylor_eta_bound, params, **{"client": "serial", **kw})
    assert message in str(info.value)


def test_an_unreachable_scheduler_is_a_clear_error_within_the_timeout():
    t0 = time.monotonic()
    with pytest.raises(SchedulerUnreachable, match="no Dask scheduler answered at"):
        run_sweep(taylor_eta_bound, [{"m": 1.0, "b": 1.0, "lam": 1.0}],
                  client="tcp://127.0.0.1:9", timeout=1.0, progress=False)  # fmt: skip
    assert time.monotonic() - t0 < 30.0  # a hang guard, not a timing


# -- the store ------------------------------------------------------------------------
def test_the_store_reads_back_every_value_exactly_and_keys_are_stable(tmp_path):
    s = SweepStore(tmp_path / "s.csv")
    row = {"key": "k1", "status": "ok", "error": None, "elapsed_s": 0.1,
           "x": 0.1 + 0.2, "n": 3, "flag": False, "name": "exp_flat", "big": 1e300,
           "cut": math.inf, "none": None}  # fmt: skip
    s.append([row])
    back = s.rows()[0]
    assert back == {**row, "error": None}
    assert back["x"] == 0.30000000000000004 and isinstance(back["n"], int)
    assert row_key(run, {"name": "fig8", "eta": 0.3}) == row_key(run, {"eta": 0.3, "name": "fig8"})
    assert row_key(run, {"eta": 0.3}) != row_key(run, {"eta": 0.30000000000000004})


def test_a_write_cut_short_by_a_kill_is_dropped_and_the_store_stays_readable(tmp_path):
    path = tmp_path / "s.csv"
    s = SweepStore(path)
    s.append([{"key": "a", "status": "ok", "error": None, "elapsed_s": 1.0, "y": 1.0}])
    with open(path, "a", encoding="utf-8") as fh:
        fh.write("b,ok,,1.0,2.")  # a process killed in the middle of a row
    assert len(s) == 1 and [r["key"] for r in s.rows()] == ["a"]
    s.append([{"key": "c", "status": "ok", "error": None, "elapsed_s": 1.0, "y": 3.0}])
    assert [(r["key"], r["y"]) for r in SweepStore(path).rows()] == [("a", 1.0), ("c", 3.0)]
    assert path.read_text().count("\n") == 3  # header and two whole rows


def test_appends_after_another_writer_or_a_new_column_read_the_file_again(tmp_path):
    path = tmp_path / "s.csv"
    a, b = SweepStore(path), SweepStore(path)
    row = {"status": "ok", "error": None, "elapsed_s": 0.0}
    a.append([{"key": "1", **row, "y": 1.0}])
    a.append([{"key": "2", **row, "y": 2.0}])  # the fast path: no read
    b.append([{"key": "3", **row, "z": 3.0}])  # another writer, a new column
    a.append([{"key": "4", **row, "y": 4.0}])  # a sees the size change and reads again
    rows = SweepStore(path).rows()
    assert [(r["key"], r["y"], r["z"]) for r in rows] == [
        ("1", 1.0, None), ("2", 2.0, None), ("3", None, 3.0), ("4", 4.0, None)]  # fmt: skip


def test_a_new_column_rewrites_the_header_atomically(tmp_path):
    path = tmp_path / "s.csv"
    s = SweepStore(path)
    s.append([{"key": "a", "status": "failed", "error": "ValueError: x\nmore", "elapsed_s": 0.0}])
    s.append([{"key": "b", "status": "ok", "error": None, "elapsed_s": 0.0, "y": 2.0}])
    rows = s.rows()
    assert s.columns() == ["key", "status", "error", "elapsed_s", "y"]
    assert rows[0]["error"] == "ValueError: x | more" and rows[0]["y"] is None
    assert rows[1]["y"] == 2.0 and not (tmp_path / "s.csv.tmp").exists()


def test_a_file_that_is_not_a_store_or_is_corrupt_is_refused(tmp_path):
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="is not a sweep store"):
        SweepStore(other)
    bad = tmp_path / "bad.csv"
    bad.write_text("key,status,error,elapsed_s,y\na,ok,,0.0\nb,ok,,0.0,1.0\n")
    with pytest.raises(ValueError, match="line 2 of .* has 4 fields, the header 5"):
        SweepStore(bad)
    with pytest.raises(ValueError, match="is a folder, not a file"):
        SweepStore(tmp_path)


def test_a_sweep_resumes_computing_only_the_missing_rows(tmp_path, serial_fig8):
    store = tmp_path / "s.csv"
    first = run_sweep(run, FIG8[:3], client="serial", store=store, progress=False)
    assert (first.computed, first.reused) == (3, 0)
    again = run_sweep(run, FIG8, client="serial", store=store, progress=False)
    assert (again.computed, again.reused) == (5, 3)
    assert _strip(again.rows) == _strip(serial_fig8.rows)
    assert len(SweepStore(store)) == 8
    # another version of the code does not reuse the rows
    other = run_sweep(run, FIG8[:1], client="serial", store=store, version="v2", progress=False)
    assert other.computed == 1


def test_failed_rows_are_kept_and_retried_only_when_asked(tmp_path):
    store = tmp_path / "s.csv"
    ps = [{"m": -1.0, "b": 600.0, "lam": 0.005}]
    run_sweep(taylor_eta_bound, ps, client="serial", store=store, progress=False)
    assert run_sweep(taylor_eta_bound, ps, client="serial", store=store,
                     progress=False).computed == 0  # fmt: skip
    res = run_sweep(taylor_eta_bound, ps, client="serial", store=store, progress=False,
                    retry_failed=True)  # fmt: skip
    assert res.computed == 1 and len(SweepStore(store)) == 2 and res.count("failed") == 1


_CHILD = """
import signal
import sys
# Ctrl-C as in a terminal, even when this test runs in a background job (which starts
# its children with SIGINT ignored, and Python then keeps it ignored)
signal.signal(signal.SIGINT, signal.default_int_handler)
from fti_analysis.paper.runs import run
from fti_analysis.sweep import run_sweep
ps = [{{"name": "fig8", "eta": e}} for e in {etas!r}]
run_sweep(run, ps, client="serial", store=sys.argv[1], progress=False)
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill"])
def test_an_interrupted_sweep_loses_no_finished_row_and_resumes(tmp_path, serial_fig8, sig):
    store = tmp_path / "s.csv"
    child = subprocess.Popen([sys.executable, "-c", _CHILD.format(etas=ETAS), str(store)],
                             cwd=ROOT, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 120.0
        while not (store.exists() and len(SweepStore(store)) >= 2):
            assert child.poll() is None, "the sweep ended before it was interrupted"
            assert time.monotonic() < deadline, "the sweep wrote no rows"
            time.sleep(0.05)
        child.send_signal(sig)
        child.wait(timeout=60)
    finally:
        child.kill()
    k = len(SweepStore(store))
    assert 2 <= k < len(ETAS), "interrupted after k rows, before the end"
    res = run_sweep(run, FIG8, client="serial", store=store, progress=False)
    assert (res.computed, res.reused) == (len(ETAS) - k, k)
    assert _strip(res.rows) == _strip(serial_fig8.rows)
    keys = [r["key"] for r in SweepStore(store).rows()]
    assert sorted(keys) == sorted({r["key"] for r in res.rows})  # each row exactly once


# -- Dask -----------------------------------------------------------------------------
def test_a_local_cluster_gives_the_same_rows_as_serial(serial_fig8):
    res = run_sweep(run, FIG8, workers=2, progress=False)
    assert res.computed == 8
    assert _strip(res.rows) == _strip(serial_fig8.rows)
    # batched: tiny tasks, many a task
    ps = [{"m": 1.0, "b": float(b), "lam": 0.005} for b in range(100, 700, 10)]
    ser = run_sweep(taylor_eta_bound, ps, client="serial", progress=False)
    for batch in (None, 7):
        dist = run_sweep(taylor_eta_bound, ps, workers=2, batch_size=batch, progress=False)
        assert _strip(dist.rows) == _strip(ser.rows)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_worker_killed_mid_sweep_has_its_task_rerun_and_every_row_is_there_once(
    tmp_path, serial_fig8
):
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bindir = Path(sys.executable).parent
    dask = str(bindir / "dask") if (bindir / "dask").exists() else "dask"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stderr=subprocess.DEVNULL)]  # fmt: skip
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(
                [dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                stderr=subprocess.DEVNULL))  # fmt: skip
        client = Client(address, timeout=60)
        client.wait_for_workers(2, timeout=60)
        pids = client.run(os.getpid)
        assert sorted(pids.values()) == sorted(p.pid for p in procs[1:])
        store = tmp_path / "s.csv"
        out: dict = {}
        sweep = threading.Thread(target=lambda: out.update(res=run_sweep(
            run, FIG8, client=client, store=store, batch_size=1, progress=False)))  # fmt: skip
        sweep.start()
        killed = None
        deadline = time.monotonic() + 120.0
        while killed is None:
            assert time.monotonic() < deadline, "no worker was busy"
            busy = [a for a, tasks in client.processing().items() if tasks]
            if store.exists() and len(SweepStore(store)) >= 1 and busy:
                killed = pids[busy[0]]
                os.kill(killed, signal.SIGKILL)  # a worker lost in the middle of a run
            time.sleep(0.02)
        sweep.join(timeout=300)
        assert not sweep.is_alive()
        res = out["res"]
        assert len(client.scheduler_info()["workers"]) == 1
        assert res.computed == 8 and res.count("ok") == 8
        assert _strip(res.rows) == _strip(serial_fig8.rows)
        keys = [r["key"] for r in SweepStore(store).rows()]
        assert len(keys) == 8 and len(set(keys)) == 8  # every row, exactly once
        client.close()
    finally:
        for p in procs:
            p.kill()
            p.wait(timeout=30)


# -- Monte Carlo ----------------------------------------------------------------------
def test_the_draws_are_reproducible_and_a_larger_n_extends_them():
    vary = {"ke": Distribution("lognormal", 1e5, 0.5), "friction": Distribution("uniform", 0.5, 2)}
    a = sample_params(vary, 5, seed=3, seed_field="seed")
    b = sample_params(vary, 8, seed=3, seed_field="seed")
    assert a == b[:5] and a != sample_params(vary, 5, seed=4, seed_field="seed")
    assert all(isinstance(p["seed"], int) and 0.5 <= p["friction"] <= 2.0 for p in b)
    # numpy's PCG64 and its lognormal: the same numbers on every machine
    assert a[0]["ke"] == pytest.approx(np.random.default_rng(3).lognormal(math.log(1e5), 0.5))


@pytest.mark.parametrize(
    "dist, median, p5, p95",
    [
        (Distribution("uniform", 0.5, 2.0), 1.25, 0.575, 1.925),
        (Distribution("loguniform", 1e4, 1e6), 1e5, 1e4 * 100**0.05, 1e4 * 100**0.95),
        (Distribution("normal", 3.0, 2.0), 3.0, 3.0 - 1.6449 * 2, 3.0 + 1.6449 * 2),
        (Distribution("lognormal", 1e5, 0.5), 1e5, 1e5 * math.exp(-0.8224), 1e5 * math.exp(0.8224)),
    ],
)
def test_each_distribution_has_its_stated_median_and_5_95_range(dist, median, p5, p95):
    x = dist.sample(np.random.default_rng(11), 40000)
    rows = [{"status": "ok", "x": float(v)} for v in x]
    s = summarize(rows, ["x"])["x"]
    scale = p95 - p5
    assert abs(s["median"] - median) < 0.02 * scale
    assert abs(s["p5"] - p5) < 0.02 * scale and abs(s["p95"] - p95) < 0.02 * scale


def test_summarize_counts_shares_and_skips_failed_and_missing_values():
    rows = [{"status": "ok", "x": 1.0, "u": True}, {"status": "ok", "x": None, "u": False},
            {"status": "diverged", "x": 3.0, "u": True},
            {"status": "failed", "x": 100.0}]  # fmt: skip
    s = summarize(rows, ["x"], flags=("u",))
    assert s["x"] == {"median": 2.0, "p5": 1.1, "p95": 2.9, "n": 2}
    assert s["runs"] == {"n": 4, "diverged": 0.25, "failed": 0.25, "u": 0.5}
    with pytest.raises(ValueError, match="at least one run"):
        summarize([], ["x"])


@pytest.mark.parametrize(
    "text, message",
    [
        ("ke", "--vary must read FIELD=KIND:A:B, got 'ke'"),
        ("colour=uniform:0:1", "--vary: unknown field 'colour'"),
        ("ke=uniform:1", "--vary ke: the distribution must read KIND:A:B"),
        ("ke=cauchy:1:2", "--vary ke: unknown distribution 'cauchy'"),
        ("ke=uniform:a:2", "--vary ke: uniform:LO:HI, uniform on [LO, HI] needs two numbers"),
        ("ke=loguniform:0:2", "--vary ke: loguniform: LO must be positive, got 0.0"),
        ("ke=lognormal:1e5:-1", "--vary ke: lognormal: the spread must be >= 0, got -1.0"),
        ("ke=uniform:inf:2", "--vary ke: uniform first number must be finite"),
    ],
)
def test_a_bad_vary_string_names_what_is_wrong(text, message):
    with pytest.raises(ValueError) as info:
        parse_vary(text, ("ke", "friction"))
    assert message in str(info.value)


def test_a_failed_sensitivity_row_is_written_and_tabled_as_failed(tmp_path):
    from fti_analysis.paper.experiments import (
        read_sensitivity,
        sensitivity_markdown,
        sensitivity_row,
        write_sensitivity,
    )

    row = evaluate(sensitivity_row, {"experiment": "exp_flat", "field": "ke", "value": -1.0})
    assert row["status"] == "failed" and "ke" in row["error"]
    cols = ("experiment", "field", "value", "overshoot_pct", "settling_time", "settled",
            "band_motion_pct", "rms_motion", "diverged")  # fmt: skip
    write_sensitivity([{c: row.get(c) for c in cols}], tmp_path / "s.csv")
    back = read_sensitivity(tmp_path / "s.csv")
    assert back[0]["overshoot_pct"] is None
    assert sensitivity_markdown(back).splitlines()[-1].endswith("| -1 | failed | | |")
