"""The baselines on the robots: the paper's row is the paper's run, the table reproduces."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from fti_analysis.controller.laws import JungLaw
from fti_analysis.paper import baselines
from fti_analysis.paper import baselines_robot as br
from fti_analysis.paper.claims import rms_window
from fti_analysis.paper.experiments import experiment, simulate_experiment
from fti_analysis.paper.parameters import DESIGN_POINTS
from fti_analysis.paper.scenarios import run
from fti_analysis.sim import SimulationDiverged

TABLE = Path(__file__).resolve().parents[1] / "figures" / "baselines_robot.csv"

#: The re-run law of the spot check: a Sec. VII run (0.5 s, the cheapest) whose row
#: moved by 0.0 across the OpenBLAS kernels Haswell, Sandybridge, Nehalem and Prescott
#: (the gain's design included), and under a relative 1e-14 change of the gain or
#: 1e-12 rad of the start pose by < 3e-7 N (RMS) and < 6e-9 N (peak), 0 s (times).
SPOT = "Lasky-Hsia 1991"
#: The burr run of Sec. VII (Figs. 9-13's stiffness change (52)), re-run for the same law:
#: its row there (0.6 s) moved by 0.0 across the same kernels, and under a relative 1e-14
#: change of the gain or 1e-12 rad of the start pose by < 5e-10 N (RMS) and < 5e-9 N
#: (peak), 0 s (times).
BURR = "fig12_eta0.2"
#: The committed numbers' tolerance (relative), above those spreads.
RTOL = 1e-6
NUMBERS = ("gain", "ke_limit", "ke_run", "xe_est", "t_contact", "impact_peak", "contact_losses",
           "rms_error", "rms_t0", "rms_t1", "settling_time", "t_diverged")  # fmt: skip


@pytest.fixture(scope="module")
def table():
    return {(r["case"], r["run"], r["label"]): r for r in br.read_robot_table(TABLE)}


@pytest.fixture(scope="module")
def sec7():
    return br.robot_runs("sec7", labels=[br.PAPER_LABEL, SPOT])


@pytest.fixture(scope="module")
def burr():
    return br.robot_runs("sec7", labels=[br.PAPER_LABEL, SPOT], run=BURR)


def _same(a, b) -> bool:
    """Equal, NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _close(row: dict, ref: dict) -> None:
    for c in br.COLUMNS:
        a, b = row[c], ref[c]
        if c in NUMBERS and not (math.isnan(a) and math.isnan(b)):
            assert a == pytest.approx(b, rel=RTOL, abs=1e-12), (row["label"], c)
        else:
            assert _same(a, b), (row["label"], c)


def test_the_sec7_paper_row_is_the_fig8_run_bit_for_bit(sec7):
    """The paper's law through the law= hook gives the catalogue's Fig. 8 run exactly."""
    got, ref = sec7.results[br.PAPER_LABEL], run("fig8")
    assert np.array_equal(got.f_press, ref.f_press) and np.array_equal(got.tau, ref.tau)
    assert got.metrics.keys() == ref.metrics.keys()
    assert all(_same(got.metrics[k], ref.metrics[k]) for k in ref.metrics)
    row, m = sec7.row(br.PAPER_LABEL), ref.metrics
    assert (row["t_contact"], row["contact_losses"]) == (m["t_contact"], m["contact_losses"])
    assert row["impact_peak"] == pytest.approx(m["overshoot"] + ref.fd[0], rel=1e-14)
    t = ref.t
    n1 = np.count_nonzero((t >= 3.5) & (t < 4.5))
    n2 = np.count_nonzero((t >= 4.5) & (t < 5.5))
    flanks = math.sqrt((n1 * m["rms_flank1"] ** 2 + n2 * m["rms_flank2"] ** 2) / (n1 + n2))
    assert row["rms_error"] == pytest.approx(flanks, rel=1e-12)
    assert (row["gain"], row["status"]) == (0.3, "ran")


def test_the_burr_paper_row_is_the_fig12_run_bit_for_bit(burr, table):
    """The burr run's paper row is Fig. 12's eta = 0.2 run, its RMS the claims' rms_contact."""
    got, ref = burr.results[br.PAPER_LABEL], run(BURR)
    assert np.array_equal(got.f_press, ref.f_press) and np.array_equal(got.tau, ref.tau)
    assert all(_same(got.metrics[k], ref.metrics[k]) for k in ref.metrics)
    m = ref.metrics
    for row in (burr.row(br.PAPER_LABEL), table[("sec7", BURR, br.PAPER_LABEL)]):
        assert (row["t_contact"], row["contact_losses"]) == (m["t_contact"], m["contact_losses"])
        assert row["impact_peak"] == pytest.approx(m["overshoot"] + ref.fd[0], rel=1e-14)
        assert row["rms_error"] == pytest.approx(rms_window(ref, m["t_contact"]), rel=1e-14)
        assert (row["rms_t0"], row["rms_t1"]) == (m["t_contact"], 6.0)
        assert (row["gain"], row["status"], row["ke_run"]) == (0.2, "ran", 45000.0)


@pytest.mark.parametrize("name", ["exp_flat", "exp_curved"])
def test_the_sec8_paper_rows_are_the_experiments(table, name, experiment_runs):
    """The hook keeps the six-axis run bit for bit; the committed rows are the runs' metrics."""
    exp = experiment(name)
    if name == "exp_flat":
        law = JungLaw(50.0, 1571.0, exp.eta, 0.005, 0.005)
        a, b = simulate_experiment(exp, 1.5, law=law), simulate_experiment(exp, 1.5)
        assert np.array_equal(a.f_press, b.f_press) and np.array_equal(a.tau, b.tau)
        assert a.params["law"] == repr(law) and b.params["eta"] == exp.eta
    ref = experiment_runs[name]
    row, m = table[("sec8", name, br.PAPER_LABEL)], ref.metrics
    tc = m["t_contact"]
    peak = float(np.max(ref.f_press[(ref.t >= tc) & (ref.t < tc + 0.5)]))
    settle = math.nan if m["settling_time"] is None else m["settling_time"]
    for key, value in (("t_contact", tc), ("contact_losses", m["contact_losses"]),
                       ("rms_error", m["rms_motion"]), ("settling_time", settle),
                       ("impact_peak", peak), ("gain", exp.eta),
                       ("ke_run", exp.surface.ke)):  # fmt: skip
        assert _same(row[key], value) or row[key] == pytest.approx(value, rel=RTOL), key


def test_committed_rows_reproduce(sec7, burr, table):
    """The paper's row and the spot law's, re-run, give the committed numbers."""
    for runs in (sec7, burr):
        for label in (br.PAPER_LABEL, SPOT):
            _close(runs.row(label), table[("sec7", runs.run, label)])


def _gains_are(committed: dict, d) -> None:
    if d.gain is None:
        assert math.isnan(committed["gain"])
    else:
        assert committed["gain"] == pytest.approx(d.gain, rel=1e-12), committed["label"]
    assert committed["ke_limit"] == pytest.approx(d.ke_limit, rel=1e-9, abs=1e-9)


def test_the_laws_get_the_scenarios_estimate_period_and_designed_gain(sec7, burr, table):
    """x_e' is the controller's own estimate along n; T is the run's; the gains are compare's."""
    for runs in (sec7, burr):
        res, row = runs.results[SPOT], runs.row(SPOT)
        assert row["xe_est"] == res.xe_est[0] == br.robot_setup("sec7", runs.run)["xe_est"]
        assert "LaskyHsiaLaw" in res.params["law"] and res.params["eta"] is None
    p = br.robot_law("sec8", "Seraji-Colbaugh adaptive", 1e-3).params()
    assert (p["T"], p["delta1"], p["d0"]) == (0.005, 1e-3, -(0.4 - 0.005))
    for run_name in br.ROBOT_RUNS["sec8"]:
        assert br.robot_law("sec8", "Lasky-Hsia 1991", run=run_name).xe_est == -(0.4 - 0.005)
    # fig8 and both experiments: the case's own designs, compare's gains
    for case in ("sec7", "sec8"):
        for label, d in baselines.compare(case).designs.items():
            for run_name in br.ROBOT_RUNS[case]:
                if run_name != BURR:
                    _gains_are(table[(case, run_name, label)], d)
    # the burr: designed anew at its own design point, b = 400 over (52)'s range
    dc = br.design_case("sec7", BURR)
    point = DESIGN_POINTS["fig11_12"]
    assert (dc.m, dc.b, dc.ke) == (point.m, point.b, point.ke) == (1.0, 400.0, (3.5e4, 4.5e4))
    assert br.design_case("sec7", "fig8") is baselines.CASES["sec7"]
    assert br.robot_law("sec7", "Duan 2018", 0.1, BURR).params()["b"] == 400.0
    assert br.robot_law("sec7", br.PAPER_LABEL, run=BURR).params()["b"] == 400.0
    for label, lp in baselines.laws(dc).items():
        _gains_are(table[("sec7", BURR, label)], lp.design(*dc.ke, dc.zeta_min))


def test_laws_without_a_robot_path_are_listed_with_the_reason(table):
    """Every law of every run is a row; the position and force laws are 'not run', saying why."""
    assert list(dict.fromkeys((c, rn) for (c, rn, _) in table)) == [
        (c, rn) for c in ("sec7", "sec8") for rn in br.ROBOT_RUNS[c]
    ]
    for case in ("sec7", "sec8"):
        labels = [br.PAPER_LABEL, *baselines.laws(baselines.CASES[case])]
        for run_name in br.ROBOT_RUNS[case]:
            rows = {lb: r for (c, rn, lb), r in table.items() if (c, rn) == (case, run_name)}
            assert list(rows) == labels
            not_run = {lb for lb, r in rows.items() if r["status"] == "not run"}
            assert not_run == {"ros2 admittance (stock)", "ros2 admittance + (17)",
                               "Franka force PI"}  # fmt: skip
            assert all(rows[lb]["status"] == "ran" for lb in labels if lb not in not_run)
            if case == "sec7":  # notebook 11: no contact loss on the Sec. VII robot
                assert all(rows[lb]["contact_losses"] == 0 for lb in labels if lb not in not_run)
    r = br.robot_runs("sec8", labels=sorted(not_run), run="exp_curved")
    assert r.results == {} and set(r.not_run) == not_run and r.run == "exp_curved"
    assert r.not_run["Franka force PI"].startswith("commands a joint force")
    assert r.not_run["ros2 admittance (stock)"].startswith("commands a position")


def test_a_diverged_run_is_recorded_not_raised(sec7, monkeypatch):
    """SimulationDiverged and a run that stopped early are rows with status 'diverged'."""

    def raising(case_name, run, law, q0_perturbation=None):
        raise SimulationDiverged(0.7, "joint speed too high")

    monkeypatch.setattr(br, "_simulate", raising)
    row = br.robot_runs("sec7", labels=[SPOT]).row(SPOT)
    assert (row["status"], row["t_diverged"]) == ("diverged", 0.7)
    assert "joint speed" in row["reason"] and math.isnan(row["rms_error"])
    full = sec7.results[SPOT]
    k = int(np.searchsorted(full.t, 4.0))
    cut = dataclasses.replace(full, t=full.t[:k], f_press=full.f_press[:k], fd=full.fd[:k],
                              contact=full.contact[:k], diverged=True, t_diverged=4.0,
                              reason="stopped")  # fmt: skip
    monkeypatch.setattr(br, "_simulate", lambda case_name, run, law, q0_perturbation=None: cut)
    row = br.robot_runs("sec7", labels=[SPOT]).row(SPOT)
    assert (row["status"], row["t_diverged"], row["reason"]) == ("diverged", 4.0, "stopped")
    assert row["impact_peak"] == sec7.row(SPOT)["impact_peak"] and row["rms_error"] > 0


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="case_name"):
        br.robot_runs("sec9")
    with pytest.raises(ValueError, match="labels"):
        br.robot_runs("sec7", labels=["nobody's law"])
    with pytest.raises(TypeError, match="labels"):
        br.robot_runs("sec7", labels="Duan 2018")
    with pytest.raises(ValueError, match="gain"):
        br.robot_law("sec7", "Seraji-Colbaugh direct", 0.1)
    for call in (lambda: br.robot_runs("sec7", run="exp_flat"),
                 lambda: br.robot_setup("sec8", "fig8"),
                 lambda: br.design_case("sec7", 8),
                 lambda: br.robot_law("sec8", "Duan 2018", run="exp_wavy")):  # fmt: skip
        with pytest.raises(ValueError, match="run must be one of"):
            call()
    rows = br.read_robot_table(TABLE)
    with pytest.raises(ValueError, match="case and run"):
        br.markdown_for(rows, "sec7", "exp_flat")


def test_markdown_for_is_the_runs_rows(table):
    """markdown_for shows the rows of one (case, run), in the table's order."""
    rows = br.read_robot_table(TABLE)
    text = br.markdown_for(rows, "sec8", "exp_curved")
    ours = [r for r in rows if (r["case"], r["run"]) == ("sec8", "exp_curved")]
    assert text == br._markdown(ours) and len(text.splitlines()) == 2 + len(ours)
