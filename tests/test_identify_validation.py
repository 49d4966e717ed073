"""The identification's full-robot validation: the committed 100-seed runs and a live spot check.

figures/identify/validation.jsonl holds one row per seed per configuration of
:data:`fti_analysis.paper.identification.CONFIGS` (the Sec. VIII PUMA 560 touching a
known wall through a known sensor, the log through a ROS 2 bag, identified, designed on
and run again), written by ``python -m fti_analysis.paper.identification --seeds 100
--jobs 2``; validation.md is its table.  The truth is the simulation's wall and sensor,
independent of the identification.  Held to :data:`TARGETS`, on every configuration
but those marked ``targets: False`` (Hunt-Crossley at 200 Hz, reported):

* k_e within 3 % on every seed at 0.1 N of noise and below (the design range's centre
  for Kelvin-Voigt, the tangent stiffness at the median press for Hunt-Crossley);
* Hunt-Crossley's n within 0.05 on every seed;
* the cut-off within 10 % and the delay exact, on every seed;
* the 95 % intervals (k_e, n, the cut-off) covering the truth on at least 90 of 100;
* every round trip settled (the last 0.5 s within 2 % of f_d) with no contact loss.

The live check re-runs two seeds of every configuration and compares them with their
committed rows, to tolerances above the spread over the BLAS kernels this CPU can run
(measured: see the comments at ``TOL``).
"""

import json
import math
from pathlib import Path

import pytest

from fti_analysis.paper.identification import (
    CONFIGS,
    TARGETS,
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


def test_the_targets(rows):
    s = summary(rows)
    for name, v in s.items():
        if not v["targets"]:
            continue
        c = CONFIGS[name]
        n = v["seeds"]
        need = math.ceil(TARGETS["coverage"] * n)
        if c["noise"] <= 0.1:
            assert v["ke_rel_worst"] <= TARGETS["ke_rel"], (name, v)
        assert v["cutoff_rel_worst"] <= TARGETS["cutoff_rel"], (name, v)
        assert v["delay_exact"] == n, (name, v)
        assert v["ke_covered"] >= need, (name, v)
        assert v["cutoff_covered"] >= need, (name, v)
        if c["wall"][0] == "hc":
            assert v["n_abs_worst"] <= TARGETS["n_abs"], (name, v)
            assert v["n_covered"] >= need, (name, v)
        assert v["round_trips_ok"] == n, (name, v)


def test_the_table_is_the_rows(rows):
    table = summary_markdown(rows)
    assert (HERE / "validation.md").read_text() == table
    guide = (HERE.parents[1] / "docs" / "guide" / "identify.md").read_text()
    assert with_table(guide, table) == guide


# Tolerances of the live re-run against the committed rows, above the spread measured
# over the kernels Haswell, Sandybridge, Nehalem and Prescott on an AMD EPYC (AVX2):
# see benchmarks/results/identify_kernels.txt.
TOL = {"ke": 1e-6, "cutoff": 1e-5, "eta": 1e-6, "n": 1e-6, "surface_err": 1e-9}


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_two_seeds_rerun_as_committed(rows, config):
    committed = {r["seed"]: r for r in rows if r["config"] == config}
    for seed in (0, 57):
        live, old = validation_row(config, seed), committed[seed]
        assert live["model"] == old["model"]
        assert live["delay"] == old["delay_true"] == old["delay"]
        assert live["settled"] == old["settled"] and live["lost"] == old["lost"]
        for key in ("ke", "cutoff", "eta", "n"):
            if old[key] is None:
                assert live[key] is None
            else:
                assert live[key] == pytest.approx(old[key], rel=TOL[key]), key
        assert live["surface_err"] == pytest.approx(old["surface_err"], abs=TOL["surface_err"])
