"""Typed metrics: the flags are bools, a run that did not settle has no settling time
(None) but a reason, and a settling run's time is the one read off its force trace.

The force traces are walked here sample by sample, backwards from the traverse start,
independently of the vectorised code of the metrics."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from fti_analysis.paper import experiments as ex
from fti_analysis.paper.experiments import (
    EXPERIMENTS,
    SETTLING_REASONS,
    read_sensitivity,
    seed_statistics,
    sensitivity_markdown,
    write_sensitivity,
)
from fti_analysis.sim import SimulationResult, force_metrics, window_metrics
from fti_analysis.sweep import SweepStore

ROOT = Path(__file__).resolve().parents[1]
BAND = 0.05  # the Sec. VIII settling band, a fraction of f_d
HOLD = 0.5  # s inside the band before the traverse for a run to count as settled


@pytest.fixture(scope="module")
def nominal(experiment_runs):
    return {name: experiment_runs[name] for name in EXPERIMENTS}


def _walk_back(t, f, fd, tc, t_end_of_hold, band):
    """First sample time (s after tc) from which |f - fd| <= band * fd(tc) up to
    ``t_end_of_hold`` (exclusive), found by walking back from the last sample; also
    whether the last sample before ``t_end_of_hold`` is outside the band."""
    ts = [i for i in range(len(t)) if tc <= t[i] < t_end_of_hold]
    fd0 = fd[ts[0]]
    k = len(ts)
    while k > 0 and abs(f[ts[k - 1]] - fd[ts[k - 1]]) <= band * fd0:
        k -= 1
    last_outside = k == len(ts)
    first_back = t[ts[k]] if k < len(ts) else t[ts[-1] + 1]
    return first_back - tc, last_outside


def test_sheet_that_never_settles_has_no_settling_time_but_a_reason(nominal):
    res, exp = nominal["exp_curved"], EXPERIMENTS["exp_curved"]
    m = res.metrics
    assert type(m["settled"]) is bool and m["settled"] is False
    assert m["settling_time"] is None  # it read 3.19 s (t_move - t_contact) before
    assert m["settling_reason"] == SETTLING_REASONS["outside"]
    # the trace agrees: the measured force is off the band at the traverse start
    tc = m["t_contact"]
    _, last_outside = _walk_back(res.t, res.f_press_meas, res.fd, tc, exp.t_move, BAND)
    assert last_outside


def test_flat_run_settles_at_the_time_read_off_its_force_trace(nominal):
    res, exp = nominal["exp_flat"], EXPERIMENTS["exp_flat"]
    m = res.metrics
    assert type(m["settled"]) is bool and m["settled"] is True
    assert type(m["settling_time"]) is float and m["settling_reason"] is None
    tc = float(res.t[np.argmax(res.contact)])
    ts, last_outside = _walk_back(res.t, res.f_press_meas, res.fd, tc, exp.t_move, BAND)
    assert not last_outside and tc + ts <= exp.t_move - HOLD
    assert m["settling_time"] == pytest.approx(ts, abs=1e-12)
    assert 0.5 < m["settling_time"] < 2.5  # the 20 committed seeds: 0.80-2.35 s


def _sim(t, f_press, contact):
    n = len(t)
    z = np.zeros((n, 3))
    F = np.zeros((n, 3))
    F[:, 2] = -np.asarray(f_press)  # direction (0, 0, -1): f_press = -F_z
    return SimulationResult(
        t=t, q=z, qd=z, tau=z, x=z, f=F, f_meas=F, fd=np.full(n, 20.0), omega=np.zeros(n),
        contact=contact,
    )  # fmt: skip


def test_force_metrics_types_a_run_that_settles_and_one_that_ends_outside():
    t = np.round(np.arange(0, 3.0001, 0.005), 10)
    f = np.where(t >= 1.0, 20.0, 0.0)
    f[(t >= 1.0) & (t < 1.6)] = 25.0  # 25 % over until 1.6 s, then on f_d
    m = force_metrics(_sim(t, f, f > 1.0))
    assert m["settled"] is True and m["settling_reason"] is None
    assert type(m["settling_time"]) is float and m["settling_time"] == pytest.approx(0.6)
    g = f.copy()
    g[t >= 2.9] = 23.0  # leaves the +-5 % band before the end
    m = force_metrics(_sim(t, g, g > 1.0))
    assert m["settled"] is False and m["settling_time"] is None
    assert m["settling_reason"] == "outside the band at the end of the run"
    m = force_metrics(_sim(t, np.zeros_like(t), np.zeros(t.size, bool)))
    assert m["settled"] is False and m["settling_time"] is None
    assert m["settling_reason"] == "no contact" and math.isnan(m["t_contact"])


def test_window_metrics_types_a_run_that_settles_and_one_that_ends_outside():
    t = np.round(np.arange(0, 3.0001, 0.005), 10)
    fe = np.where(t >= 1.0, 20.0, 0.0)
    fe[(t >= 1.0) & (t < 1.4)] = 26.0  # 6 N off (the band is 2 N) until 1.4 s
    run = SimpleNamespace(t=t, fd=np.full(t.size, 20.0), f_press=fe, contact=fe > 1.0,
                          diverged=False)  # fmt: skip
    m = window_metrics(run)
    # the last sample outside is at 1.395 s: 0.395 s after contact
    assert m["settled"] is True and m["settling_reason"] is None
    assert type(m["settling_time"]) is float and m["settling_time"] == pytest.approx(0.395)
    run.f_press = np.where(t >= 2.5, 17.0, fe)
    m = window_metrics(run)
    assert m["settled"] is False and m["settling_time"] is None
    assert m["settling_reason"] == "outside the band at the end of the run"


ROWS = [
    {"experiment": "exp_flat", "field": "seed", "value": 0.0, "overshoot_pct": 82.5,
     "settling_time": 1.25, "settled": True, "settling_reason": None,
     "band_motion_pct": 7.0, "rms_motion": 0.3, "diverged": False},
    {"experiment": "exp_flat", "field": "seed", "value": 1.0, "overshoot_pct": 80.0,
     "settling_time": None, "settled": False,
     "settling_reason": SETTLING_REASONS["outside"], "band_motion_pct": 9.0,
     "rms_motion": 0.4, "diverged": False},
]  # fmt: skip


def test_flags_none_and_reason_round_trip_through_the_csv_and_the_store(tmp_path):
    write_sensitivity(ROWS, tmp_path / "s.csv")
    back = read_sensitivity(tmp_path / "s.csv")
    assert back == ROWS
    assert all(type(r["settled"]) is bool and type(r["diverged"]) is bool for r in back)
    store = SweepStore(tmp_path / "store.csv")
    store.append([{"key": str(i), "status": "ok", "error": None, "elapsed_s": 1.0, **r}
                  for i, r in enumerate(ROWS)])  # fmt: skip
    got = [{k: r[k] for k in ROWS[0]} for r in store.rows()]
    assert got == ROWS
    assert [type(r["settled"]) for r in got] == [bool, bool]


def test_a_csv_of_flags_written_as_numbers_reads_back_bools(tmp_path):
    path = tmp_path / "old.csv"
    path.write_text(
        "experiment,field,value,overshoot_pct,settling_time,settled,band_motion_pct,"
        "rms_motion,diverged\nexp_flat,nominal,,80,1.3,1,2,0.1,False\n"
        "exp_curved,nominal,,25,,0,14,0.7,False\n",
        encoding="utf-8",
    )
    a, b = read_sensitivity(path)
    assert a["settled"] is True and b["settled"] is False and b["settling_time"] is None
    path.write_text(path.read_text(encoding="utf-8").replace(",0,14", ",maybe,14"), "utf-8")
    with pytest.raises(ValueError, match="settled must be True or False, got 'maybe'"):
        read_sensitivity(path)


def test_unsettled_rows_count_as_never_and_the_table_says_why():
    st = seed_statistics(ROWS, "settling_time")
    assert st["median"] == math.inf and st["min"] == 1.25 and st["n"] == 2
    lines = sensitivity_markdown([{**r, "field": "nominal"} for r in ROWS]).splitlines()
    assert "| 1.25 |" in lines[2]
    assert "| not settled (outside the band when the traverse starts) |" in lines[3]


@pytest.mark.parametrize("path", ["figures/seeds.csv", "figures/sensitivity.csv"])
def test_committed_rows_carry_bools_and_no_settling_time_without_settling(path):
    rows = read_sensitivity(ROOT / path)
    assert rows and all(type(r["settled"]) is bool for r in rows)
    for r in rows:
        if r["settled"]:
            assert type(r["settling_time"]) is float and r["settling_reason"] is None, r
        else:
            assert r["settling_time"] is None and r["settling_reason"] in {
                v.format(hold=HOLD) for v in SETTLING_REASONS.values()
            }, r


def test_committed_montecarlo_store_carries_bools_and_reasons():
    rows = SweepStore(ROOT / "figures" / "montecarlo" / "exp_flat_seed1.store.csv").rows()
    assert rows and all(type(r["settled"]) is bool for r in rows)
    for r in rows:
        assert (r["settling_time"] is None) == (not r["settled"]) == (r["settling_reason"]
                                                                   is not None), r  # fmt: skip


def test_montecarlo_row_passes_the_typed_metrics_on_unchanged(monkeypatch):
    from fti_analysis.paper import montecarlo

    metrics = {"overshoot_pct": 30.0, "settling_time": None, "settled": False,
               "settling_reason": SETTLING_REASONS["outside"], "band_motion_pct": 14.0,
               "rms_motion": 0.7}  # fmt: skip
    fake = SimpleNamespace(metrics=metrics, diverged=False)
    monkeypatch.setattr(ex, "run_experiment", lambda exp, **kw: fake)
    row = montecarlo.experiment_row("exp_curved", seed=3)
    assert {k: row[k] for k in metrics} == metrics
    assert type(row["unstable"]) is bool and type(row["diverged"]) is bool
