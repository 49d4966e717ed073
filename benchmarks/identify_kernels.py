"""The identification validation's spread over the BLAS kernels this CPU runs.

Reruns :func:`fti_analysis.paper.identification.validation_row` for seed 57 (the test's) of
every configuration in separate processes, one per OpenBLAS kernel the CPU runs
(:func:`fti_analysis.spread.blas_kernels`: SkylakeX only with AVX-512), and prints the
largest relative spread of each number over the kernels (the delay, the model and the
round trip's outcome must agree exactly; Hunt-Crossley's n where it is the model: beside a
Kelvin-Voigt wall it is an ill-conditioned side fit, 0.13 relative apart between
kernels).  tests/test_identify_validation.py compares
its live re-run with the committed rows within tolerances above these.

Run: ``python benchmarks/identify_kernels.py [--jobs 2]`` (about 5 minutes on two
cores); the output is committed as ``benchmarks/results/identify_kernels.txt``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEEDS = (57,)
FLOATS = ("ke", "ke_lo", "ke_hi", "cutoff", "eta", "n", "surface_err", "bias")
EXACT = ("model", "delay", "settled", "lost")


def _rows(kernel: str) -> list[dict]:
    code = (
        "import json; from fti_analysis.paper.identification import CONFIGS, validation_row;"
        f"print(json.dumps([validation_row(c, s) for c in sorted(CONFIGS) for s in {SEEDS!r}]))"
    )
    env = dict(os.environ, OPENBLAS_CORETYPE=kernel, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    from fti_analysis.spread import blas_kernels

    p = argparse.ArgumentParser()
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args(argv)
    kernels = blas_kernels()
    with ThreadPoolExecutor(a.jobs) as pool:
        runs = dict(zip(kernels, pool.map(_rows, kernels), strict=True))
    cpu = platform.processor() or platform.machine()
    print(f"# identification spread over the BLAS kernels ({cpu})")
    print(f"# kernels: {', '.join(kernels)}; seeds {SEEDS}")
    worst = dict.fromkeys(FLOATS, 0.0)
    mismatches = 0
    first = runs[kernels[0]]
    for i, row in enumerate(first):
        for k in kernels[1:]:
            other = runs[k][i]
            for key in EXACT:
                if other[key] != row[key]:
                    mismatches += 1
                    print(f"MISMATCH {row['config']} seed {row['seed']} {key}: "
                          f"{row[key]!r} ({kernels[0]}) vs {other[key]!r} ({k})")  # fmt: skip
            for key in FLOATS:
                a_, b_ = row[key], other[key]
                if a_ is None or b_ is None:
                    continue
                if key == "n" and row["model"] != "hunt-crossley":
                    continue  # Hunt-Crossley's n beside a Kelvin-Voigt wall: not reported
                rel = abs(a_ - b_) / max(abs(a_), 1e-300) if key != "surface_err" else abs(a_ - b_)
                worst[key] = max(worst[key], rel)
    print("| number | largest spread over kernels |")
    print("|---|---|")
    for key, v in worst.items():
        unit = " m (absolute)" if key == "surface_err" else " (relative)"
        print(f"| {key} | {v:.3g}{unit} |")
    print(f"exact numbers that differ between kernels: {mismatches}")
    return 0 if mismatches == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
