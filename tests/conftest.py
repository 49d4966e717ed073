"""Shared test set-up: the Agg backend and a deterministic hypothesis profile.

Every hypothesis test draws the same examples on every run (``derandomize=True``), so
CI is repeatable; there is no per-example deadline because a 2-core CI machine shared
with other work makes timings meaningless (performance is measured by benchmarks).
"""

import matplotlib
from hypothesis import settings

matplotlib.use("Agg")

settings.register_profile("fti", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("fti")
