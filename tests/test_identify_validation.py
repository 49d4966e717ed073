"""The identification's full-robot validation: the committed 100-seed runs and a live spot check.

figures/identify/validation.jsonl holds one row per seed per configuration of
:data:`fti_analysis.paper.identification.CONFIGS` (the Sec. VIII PUMA 560 touching a
known wall through a known sensor, the log through a ROS 2 bag, identified, designed on
and run again), written by ``python -m fti_analysis.paper.identification --seeds 100
--jobs 2``; validation.md is its table.  The truth is the simulation's wall and sensor,
independent of the identification.  Held to :data:`TARGETS` (at 0.1 N of noise and
below k_e within 3 % and the cut-off within 10 % on every seed; Hunt-Crossley's n within
0.05; the delay exact; the 95 % intervals covering the truth on at least 90 of 100; every
round trip settled with no contact loss), on every configuration but those recorded in
:data:`SHORT_OF_TARGETS` with the targets they miss and why.

The live check re-runs one seed (57) of every configuration and compares them with their
committed rows, to tolerances above the spread over the BLAS kernels this CPU can run
(measured: see the comments at ``TOL``).
"""

import json
from pathlib import Path

import pytest

from fti_analysis.paper.identification import (
    CONFIGS,
    SHORT_OF_TARGETS,
    summary,
    summary_markdown,
    validation_row,
    with_table,
)

HERE = Path(__file__).resolve().parents[1] / "figures" / "identify"
SEEDS = 100


@pytest.fixture(scope="module")
def rows():
    lines = (HERE / "validation.jsonl").read_text().splitlines()
    return sorted((json.loads(s) for s in lines if s), key=lambda r: (r["config"], r["seed"]))


def test_every_seed_of_every_config_is_there_once(rows):
    keys = [(r["config"], r["seed"]) for r in rows]
    assert len(keys) == len(set(keys))
    assert sorted(keys) == sorted((c, s) for c in CONFIGS for s in range(SEEDS))


def test_the_targets_are_met_but_where_recorded_short(rows):
    """Every configuration meets :data:`TARGETS` but those of :data:`SHORT_OF_TARGETS`,
    and those miss exactly the targets recorded there: a change that meets one of them,
    or misses another, fails here (and the record is to be updated with its reason)."""
    s = summary(rows)
    misses = {name: v["misses"] for name, v in s.items() if v["misses"]}
    recorded = {name: v["misses"] for name, v in SHORT_OF_TARGETS.items() if v["misses"]}
    assert misses == recorded
    assert set(SHORT_OF_TARGETS) <= set(CONFIGS)


def test_the_targets_by_hand(rows):
    """The same targets recomputed from the rows, not from ``summary``: k_e within 3 % and
    the cut-off within 10 % at 0.1 N of noise and below, the delay exact, the intervals
    covering on 90 of 100, every round trip settled with no contact loss."""
    for name, c in CONFIGS.items():
        if name in SHORT_OF_TARGETS:
            continue
        rs = [r for r in rows if r["config"] == name]
        assert len(rs) == SEEDS
        if c["noise"] <= 0.1:
            assert all(abs(r["ke"] / r["ke_true"] - 1) <= 0.03 for r in rs), name
            assert all(abs(r["cutoff"] / r["cutoff_true"] - 1) <= 0.10 for r in rs), name
        assert all(r["delay"] == r["delay_true"] for r in rs), name
        assert sum(r["ke_lo"] <= r["ke_true"] <= r["ke_hi"] for r in rs) >= 90, name
        assert sum(r["cutoff_lo"] <= r["cutoff_true"] <= r["cutoff_hi"] for r in rs) >= 90, name
        if c["wall"][0] == "hc":
            assert all(abs(r["n"] - r["n_true"]) <= 0.05 for r in rs), name
            assert sum(r["n_lo"] <= r["n_true"] <= r["n_hi"] for r in rs) >= 90, name
        assert all(r["settled"] and r["lost"] == 0 for r in rs), name


def _covered(r, key):
    return r[key + "_lo"] <= r[key + "_true"] <= r[key + "_hi"]


def test_the_reasons_recorded_short_are_the_rows(rows):
    """The numbers in SHORT_OF_TARGETS' reasons (and the guide's), recomputed from the rows."""
    hard = [r for r in rows if r["config"] == "kv-hard"]
    slow = [r for r in hard if r["impact_speed"] < 0.08]
    fast = [r for r in hard if r["impact_speed"] >= 0.08]
    assert (len(slow), len(fast)) == (26, 74)
    assert all(_covered(r, "ke") and _covered(r, "cutoff") for r in slow)
    assert sum(_covered(r, "ke") for r in fast) == 63
    assert sum(_covered(r, "cutoff") for r in fast) == 60
    kv = [r for r in hard if r["model"] == "kelvin-voigt"]
    assert len(kv) == 98 and max(abs(r["ke"] / r["ke_true"] - 1) for r in kv) < 0.0018
    hc = [r for r in hard if r["model"] == "hunt-crossley"]
    assert all(round(r["n"], 2) == 1.02 for r in hc)
    assert all(0.0215 <= 1 - r["ke"] / r["ke_true"] < 0.0235 for r in hc)  # 2.2-2.3 %
    soft = [r for r in rows if r["config"] == "hc-200hz"]
    assert round(max(abs(r["n"] - r["n_true"]) for r in soft), 2) == 0.64
    assert round(100 * max(abs(r["cutoff"] / r["cutoff_true"] - 1) for r in soft)) == 54
    cover = {k: sum(_covered(r, k) for r in soft) for k in ("ke", "n", "cutoff")}
    assert min(cover.values()) == 66 and max(cover.values()) == 67


def test_the_table_is_the_rows(rows):
    table = summary_markdown(rows)
    assert (HERE / "validation.md").read_text() == table
    guide = (HERE.parents[1] / "docs" / "guide" / "identify.md").read_text()
    assert with_table(guide, table) == guide


# Tolerances of the live re-run against the committed rows, above the spread measured
# over the kernels Haswell, Sandybridge, Nehalem and Prescott on an AMD EPYC (AVX2),
# benchmarks/results/identify_kernels.txt: k_e 3.6e-9, the cut-off 2.8e-8 and η 7.2e-9
# relative, the surface 6.4e-12 m, Hunt-Crossley's n where it is the model 7.0e-9.
TOL = {"ke": 1e-6, "cutoff": 1e-5, "eta": 1e-6, "n": 1e-6, "surface_err": 1e-9}


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_a_seed_reruns_as_committed(rows, config):
    committed = {r["seed"]: r for r in rows if r["config"] == config}
    for seed in (57,):
        live, old = validation_row(config, seed), committed[seed]
        assert live["model"] == old["model"]
        assert live["delay"] == old["delay_true"] == old["delay"]
        assert live["settled"] == old["settled"] and live["lost"] == old["lost"]
        keys = ("ke", "cutoff", "eta") + (("n",) if old["model"] == "hunt-crossley" else ())
        for key in keys:  # n beside a Kelvin-Voigt wall: an ill-conditioned side fit
            if old[key] is None:
                assert live[key] is None
            else:
                assert live[key] == pytest.approx(old[key], rel=TOL[key]), key
        assert live["surface_err"] == pytest.approx(old["surface_err"], abs=TOL["surface_err"])
