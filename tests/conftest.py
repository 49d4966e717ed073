"""Shared test set-up: the Agg backend, a deterministic hypothesis profile, shared runs.

Every hypothesis test draws the same examples on every run (``derandomize=True``), so
CI is repeatable; there is no per-example deadline because a 2-core CI machine shared
with other work makes timings meaningless (performance is measured by benchmarks).
"""

import matplotlib
import pytest
from hypothesis import settings

matplotlib.use("Agg")

settings.register_profile("fti", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("fti")


@pytest.fixture(scope="session")
def experiment_runs():
    """The two simulated experiments of Sec. VIII and their runs with the other
    sensor-noise seeds the tests re-run, run once per session and shared by the tests of
    experiments, claims and figures.

    Through the compiled loop (``backend="auto"``: 0.2 s a run against 7 s in Python),
    whose floats are the Python loop's bit for bit: ``tests/test_sim_compiled.py``
    compares both experiments with Python runs of their own."""
    from fti_analysis.paper.claims import EXPERIMENT_SEEDS, seed_key
    from fti_analysis.paper.experiments import EXPERIMENTS, run_experiment, variant

    out = {name: run_experiment(name, backend="auto") for name in EXPERIMENTS}
    for name in EXPERIMENTS:
        for seed in EXPERIMENT_SEEDS:
            out[seed_key(name, seed)] = run_experiment(variant(name, "seed", seed), backend="auto")
    return out


@pytest.fixture(scope="session")
def section7_runs():
    """Every Sec. VII scenario the claims and the figures need, run once per session, through
    the compiled loop (``backend="auto"``; ``tests/test_sim_compiled.py`` compares each
    with a Python run of its own)."""
    from fti_analysis.paper.claims import CLAIM_RUNS
    from fti_analysis.paper.runs import results_for

    return results_for(CLAIM_RUNS, backend="auto")
