"""The paper's claims (Figs. 2-13, and Figs. 15/17 on the simulated experiments), checked
on the simulated numbers.

The thresholds live in :mod:`fti_analysis.paper.claims` (each states its own); this file
asserts which claims reproduce and re-derives the key numbers independently.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from fti_analysis.paper.claims import (
    EXPERIMENT_SEEDS,
    claims_markdown,
    evaluate_claims,
    read_claims,
    seed_key,
    write_claims,
    write_readme_table,
)
from fti_analysis.paper.experiments import read_sensitivity
from fti_analysis.spread import flatten, read_spread, within

ROOT = Path(__file__).resolve().parents[1]
SEEDS = read_sensitivity(ROOT / "figures" / "seeds.csv")
SPREAD = read_spread(ROOT / "figures" / "spread.json")
COMMITTED = read_claims(ROOT / "figures" / "claims.json")


@pytest.fixture(scope="module")
def shared(section7_runs, experiment_runs):
    results: dict = {**section7_runs, **experiment_runs}
    claims = evaluate_claims(results, seeds=SEEDS)
    return claims, results


def _claim(claims, figure, words):
    hits = [c for c in claims if c.figure == figure and words in c.claim]
    assert len(hits) == 1, (figure, words)
    return hits[0]


REPRODUCED = [
    ("Fig. 2", "excellent compared"),
    ("Fig. 2", "sudden changes"),
    ("Fig. 3", "quite oscillatory"),
    ("Fig. 3", "gives the best"),
    ("Fig. 3", "initial impact overshoot"),
    ("Fig. 4", "no force overshoots"),
    ("Fig. 4", "sinusoidal wall"),
    ("Fig. 5", "triangular crack"),
    ("Fig. 6", "shorter contact time"),
    ("Fig. 7", "8.8 N"),
    ("Fig. 8", "adaptive law"),
    ("Fig. 9", "rides over the burr"),
    ("Fig. 10", "chatters"),
    ("Fig. 10", "large force error"),
    ("Fig. 11", "both oscillate"),
    ("Fig. 12", "faster convergence"),
    ("Fig. 12", "is best"),
    ("Fig. 13", "40 N"),
    ("Fig. 15 (sim.)", "settles"),
    ("Fig. 15 (sim.)", "within +-20%"),
    ("Fig. 17 (sim.)", "within +-20%"),
]
NOT_REPRODUCED = [
    ("Fig. 6", "larger force overshoot"),
    ("Fig. 15 (sim.)", "overshoot"),
    ("Fig. 17 (sim.)", "overshoot"),
    ("Fig. 17 (sim.)", "settles"),
]


def test_every_claim_is_listed_once_as_reproduced_or_not(shared):
    listed = REPRODUCED + NOT_REPRODUCED
    assert len(shared[0]) == len(listed)
    for figure, words in listed:
        _claim(shared[0], figure, words)


@pytest.mark.parametrize("figure,words", NOT_REPRODUCED)
def test_claim_does_not_reproduce(shared, figure, words):
    c = _claim(shared[0], figure, words)
    assert not c.passed and c.verdict.startswith("not reproduced: ")


@pytest.mark.parametrize("figure,words", REPRODUCED)
def test_claim_reproduces(shared, figure, words):
    c = _claim(shared[0], figure, words)
    assert c.passed, c.measured
    assert c.verdict == "reproduced"


def test_fig6_overshoot_claim_does_not_reproduce_and_the_reason_holds(shared):
    claims, results = shared
    c = _claim(claims, "Fig. 6", "larger force overshoot")
    assert not c.passed and c.verdict.startswith("not reproduced")
    # the reason: the ideal impact speed is below the over-damped contact's threshold,
    # recomputed here from the gains m = 1, b = 440, k = 300 and ke = 40 000 N/m
    assert c.values["zeta"] == pytest.approx(440.0 / (2.0 * math.sqrt(40_000.0)))
    s_slow = (-440.0 + math.sqrt(440.0**2 - 4 * 300.0)) / 2
    s_fast = (-440.0 - math.sqrt(440.0**2 - 4 * 40_000.0)) / 2
    v_c = [(d + 20.0 / 300.0) * abs(s_slow) for d in (0.03, 0.06, 0.1)]
    assert c.values["v_c"] == pytest.approx(v_c)
    assert c.values["v_threshold"] == pytest.approx(20.0 / 40_000.0 * abs(s_fast))
    assert max(c.values["v_c"]) < c.values["v_threshold"]
    assert max(c.values["overshoot"]) < 0.5


def test_fig7_deviation_matches_b_times_wall_speed_independently(shared):
    res = shared[1]["fig7"]
    w = (res.t >= 3.6) & (res.t < 4.4)  # inside the descending flank
    err = (res.fd - res.f_press)[w]
    assert err.mean() == pytest.approx(440 * 0.02, rel=0.05)


def test_fig11_oscillation_agrees_with_the_exact_sampled_bound(shared):
    c = _claim(shared[0], "Fig. 11", "both oscillate")
    bound = c.values["exact_bound"]
    assert 0.67 < bound < 0.8  # 0.67 stable but lightly damped, 0.8 unstable
    assert shared[1]["fig11_eta0.8"].metrics["contact_losses"] > 10
    assert shared[1]["fig11_eta0.67"].metrics["contact_losses"] == 0


def test_committed_claims_agree_with_fresh_ones_within_the_measured_spread(shared):
    fresh = shared[0]
    assert [(c.figure, c.claim) for c in fresh] == [(c.figure, c.claim) for c in COMMITTED]
    checked = 0
    for new, old in zip(fresh, COMMITTED, strict=True):
        assert new.passed == old.passed and new.metric == old.metric, new.claim
        a, b = flatten(new.values), flatten(old.values)
        assert a.keys() == b.keys(), new.claim
        for path, value in a.items():
            key = f"claim/{new.figure}: {new.claim}/{path}"
            assert within(SPREAD, key, value, b[path]), (key, value, b[path])
            checked += 1
    assert checked > 80


def test_committed_claims_files_agree(tmp_path):
    # claims.md and the README section are generated from the committed claims.json
    table = claims_markdown(COMMITTED)
    assert (ROOT / "figures" / "claims.md").read_text(encoding="utf-8") == table + "\n"
    write_claims(COMMITTED, tmp_path / "c.json")
    assert read_claims(tmp_path / "c.json") == COMMITTED


def test_readme_table_is_written_between_the_markers(shared, tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("intro\n<!-- claims:start -->\nold\n<!-- claims:end -->\nend\n")
    write_readme_table(readme, "| a |")
    assert readme.read_text() == "intro\n<!-- claims:start -->\n| a |\n<!-- claims:end -->\nend\n"
    bad = tmp_path / "BAD.md"
    bad.write_text("no markers")
    with pytest.raises(ValueError, match="markers"):
        write_readme_table(bad, "| a |")


def test_guide_claims_section_is_the_generated_table():
    text = (ROOT / "docs" / "guide" / "claims.md").read_text(encoding="utf-8")
    start, end = "<!-- claims:start -->\n", "\n<!-- claims:end -->"
    section = text[text.index(start) + len(start) : text.index(end)]
    assert section == claims_markdown(COMMITTED)


def test_position_tracking_gap_is_the_penetration_fd_over_ke_independently(shared):
    # On the flat part before the crack the tool presses fd = 20 N into ke = 40 000 N/m:
    # x - xe = fd/ke = 0.5 mm (Eq. (15) at steady state), well inside the 1 mm threshold.
    res = shared[1]["fig8"]
    w = (res.t >= 2.0) & (res.t < 2.9)
    assert (res.x[w, 0] - res.xe[w]).mean() == pytest.approx(20.0 / 40_000.0, rel=0.02)


def test_fig4_constant_stiffness_twin_really_differs_but_by_less_than_1n(shared):
    # The twin run is not the same run: the varying stiffness (50) does move the force,
    # by ke-driven changes only, and they stay small because K = 0 in contact.
    c = _claim(shared[0], "Fig. 4", "no force overshoots")
    assert 0.0 < c.values["max_dfe"] < 1.0


@pytest.mark.parametrize(
    "figure,words", [("Fig. 15 (sim.)", "overshoot"), ("Fig. 17 (sim.)", "overshoot")]
)
def test_experiment_overshoot_does_not_reproduce_with_the_assumed_approach(shared, figure, words):
    c = _claim(shared[0], figure, words)
    name = "exp_flat" if "15" in figure else "exp_curved"
    # the reason's damping ratio of the contact mode, from the gains of Sec. VIII
    ke = {"exp_flat": 1e5, "exp_curved": 1e4}[name]
    zeta = 1571.0 / (2.0 * math.sqrt(ke * 50.0))
    assert c.values["zeta"] == pytest.approx(zeta, rel=1e-3) and f"zeta = {zeta:.2f}" in c.verdict
    assert (zeta < 1.0) == (name == "exp_flat")
    ov = [r["overshoot_pct"] for r in SEEDS if r["experiment"] == name]
    assert len(ov) >= 20
    assert c.values["overshoot_pct"]["median"] == pytest.approx(float(np.median(ov)))
    assert not 40.0 <= np.median(ov) <= 80.0


def test_flat_settles_on_the_median_seed_where_the_force_line_puts_it(shared):
    # quasi-static force line (41): f = fd + b (Omega - u'), so at rest the force error
    # fd - f seen by the sensor is -b*Omega of the controller
    c = _claim(shared[0], "Fig. 15 (sim.)", "settles")
    ts = [r["settling_time"] if r["settled"] else math.inf for r in SEEDS
          if r["experiment"] == "exp_flat"]  # fmt: skip
    assert c.passed and 1.0 <= np.median(ts) <= 3.0
    assert c.values["settling_time"]["median"] == float(np.median(ts))
    # the distribution is bimodal: some seeds are back in band already at 0.8 s
    assert c.values["n_fast"] == sum(t < 1.0 for t in ts) > 0
    assert abs(c.values["residual"]) < 0.3


def test_sheet_does_not_settle_because_friction_holds_the_arm(shared):
    c = _claim(shared[0], "Fig. 17 (sim.)", "settles")
    assert not c.passed and "friction" in c.verdict
    assert c.values["n_settled"] == sum(
        bool(r["settled"]) for r in SEEDS if r["experiment"] == "exp_curved"
    )
    assert c.values["n_settled"] < 10
    # the force is short of fd although b*Omega > 0 would push it above: not the force line
    assert c.values["hold_error"] > 0.5 and c.values["b_omega"] > 0.5


def test_flat_band_is_decided_on_the_90th_percentile_over_the_seeds(shared):
    c = _claim(shared[0], "Fig. 15 (sim.)", "within +-20%")
    bands = [r["band_motion_pct"] for r in SEEDS if r["experiment"] == "exp_flat"]
    p90 = float(np.percentile(bands, 90))
    assert c.values["band_motion_pct"]["p90"] == pytest.approx(p90)
    assert c.passed == (p90 <= 20.0)
    assert c.values["n_out"] == sum(b > 20.0 for b in bands) <= 2
    # a stick-slip break-away at the traverse start takes single seeds several times
    # beyond the median (whether one crosses 20 % is chaotic: a last-bit change moves it)
    dist = c.values["band_motion_pct"]
    assert dist["max"] > max(10.0, 2.5 * dist["median"])


@pytest.mark.parametrize("name", ["exp_flat", "exp_curved"])
def test_committed_seed_rows_agree_with_fresh_runs(shared, name):
    # CI re-runs seeds 0, 1, 2 and checks the committed distribution within the spread
    results = shared[1]
    for seed in (0, *EXPERIMENT_SEEDS):
        key = name if seed == 0 else seed_key(name, seed)
        (row,) = [r for r in SEEDS if r["experiment"] == name and r["value"] == seed]
        for metric in ("overshoot_pct", "settling_time", "band_motion_pct", "rms_motion"):
            fresh = results[key].metrics[metric]
            assert within(SPREAD, f"run/{key}/{metric}", fresh, row[metric]), (key, metric)
        assert bool(row["settled"]) == bool(results[key].metrics["settled"])
