"""Benchmark of the C export: the generated step timed in C, against the Python law.

Target (the export's work item), on Sec. VIII's force axis at 200 Hz with the
JR3-like sensor (31.25 Hz low-pass, one tick of delay), certified on 1e4..1e5 N/m:

| operation | target |
|---|---|
| ``fti_jung_step`` per tick, in C | <= 100 ns |

Two laws: the paper's (``JungLaw(50, 1571, 0.02, 0.005)``, (17) literal, λ = T) and
the "immediate" update with λ = 5 T.  For each, in the same run:

* **C in C**: a small harness (written to a temporary folder) includes the
  generated header, calls ``fti_jung_init`` and loops ``fti_jung_step`` 10^7 times
  over 4096 seeded pseudo-random inputs (f_meas around f_d = 20 N, a quarter of
  them below the 1 N contact threshold; x, ẋ small), summing the accelerations
  into a volatile sink; timed with ``clock_gettime(CLOCK_MONOTONIC)``, best of 7.
  Harness and generated source are compiled as two translation units (no
  inlining of the step) by the system gcc with
  :data:`~fti_analysis.export.CFLAGS` plus ``-O2``;
* **Python**: :meth:`JungLaw.step <fti_analysis.controller.laws.JungLaw.step>` per
  call on the same inputs (a Python ``for`` loop over them, its overhead included);
* **cffi**: the compiled law (:class:`~fti_analysis.export.CompiledJungLaw`,
  :func:`~fti_analysis.export.load_c`) per call from Python, the same loop.

The ratios Python / C and cffi / C are printed, and whether the harness's
accelerations on one pass over the inputs (printed with ``%.17g``) and its final Ω,
and the cffi law's, are the Python law's doubles exactly ("same doubles").

Run: ``python benchmarks/bench_export.py`` (on quiet cores; best of several repeats,
``clock_gettime`` in C, ``time.perf_counter`` in Python).
"""

from __future__ import annotations

import os
import platform
import struct
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from _timing import best

from fti_analysis.controller.laws import JungLaw
from fti_analysis.design import LawLoop, Sensor
from fti_analysis.export import CFLAGS, c_controller, find_compiler, load_c

T = 0.005
JR3 = Sensor(31.25, 1)
M, B, ETA = 50.0, 1571.0, 0.02
KE = (1e4, 1e5)
FD = 20.0
N_IN = 4096  # inputs, a power of two (the harness indexes them with a mask)
TICKS = 10_000_000
REPEATS = 7
TARGET_NS = 100.0
LAWS = {
    "Jung literal, lam = T": lambda: JungLaw(M, B, ETA, T),
    "Jung immediate, lam = 5T": lambda: JungLaw(M, B, ETA, T, 5 * T, "immediate"),
}

HARNESS = r"""
#include <stdio.h>
#include <time.h>

#include "fti_jung.h"

#define N_IN {n_in}
#define TICKS {ticks}L
#define REPEATS {repeats}

static double fm[N_IN], xs[N_IN], xds[N_IN];
static volatile double sink;

static int read_all(const char *path)
{{
    FILE *f = fopen(path, "rb");
    size_t got;
    if (f == 0) {{
        return 0;
    }}
    got = fread(fm, sizeof(double), N_IN, f);
    got += fread(xs, sizeof(double), N_IN, f);
    got += fread(xds, sizeof(double), N_IN, f);
    fclose(f);
    return got == 3 * N_IN;
}}

int main(int argc, char **argv)
{{
    fti_jung_params p;
    fti_jung_state s;
    fti_jung_command out;
    struct timespec t0, t1;
    const double fd = {fd};
    long i, k;
    int r, bad;
    double sum, ns;
    if (argc != 2 || !read_all(argv[1])) {{
        fprintf(stderr, "usage: bench INPUTS (3 x %d doubles)\n", N_IN);
        return 1;
    }}
    fti_jung_default_params(&p);
    if (fti_jung_init(&s, &p) != FTI_JUNG_OK) {{
        return 2;
    }}
    /* the check: one pass, every acceleration and the final omega */
    for (i = 0; i < N_IN; i++) {{
        if (fti_jung_step(&s, fm[i], fd, xs[i], xds[i], &out) != FTI_JUNG_OK) {{
            return 3;
        }}
        printf("acc %.17g\n", out.acc);
    }}
    printf("omega %.17g\n", out.omega);
    /* the timing: TICKS steps over the inputs, best of REPEATS */
    for (r = 0; r < REPEATS; r++) {{
        if (fti_jung_init(&s, &p) != FTI_JUNG_OK) {{
            return 2;
        }}
        sum = 0.0;
        bad = 0;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < TICKS; k++) {{
            i = k & (N_IN - 1);
            bad |= fti_jung_step(&s, fm[i], fd, xs[i], xds[i], &out);
            sum += out.acc;
        }}
        clock_gettime(CLOCK_MONOTONIC, &t1);
        sink = sum;
        if (bad) {{
            return 4;
        }}
        ns = (double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec);
        printf("ns %.4f\n", ns / (double)TICKS);
    }}
    return 0;
}}
"""


def inputs(seed: int = 20040501) -> list[tuple[float, float, float, bool]]:
    """N_IN ticks' (f_meas, x, xd, contact): 3/4 in contact around f_d, 1/4 below 1 N."""
    rng = np.random.default_rng(seed)
    fm = np.where(rng.random(N_IN) < 0.75, FD + rng.uniform(-5.0, 5.0, N_IN),
                  rng.uniform(0.0, 1.0, N_IN))  # fmt: skip
    x = rng.uniform(-1e-3, 1e-3, N_IN)
    xd = rng.uniform(-1e-2, 1e-2, N_IN)
    return [
        (float(f), float(a), float(v), float(f) > 1.0) for f, a, v in zip(fm, x, xd, strict=True)
    ]


def c_in_c(code, ins, cc: str) -> tuple[list[float], float, list[float]]:
    """Build and run the harness: its accelerations, final Ω and ns per tick (each repeat)."""
    with tempfile.TemporaryDirectory(prefix="bench-export-") as tmp:
        d = Path(tmp)
        code.write(d)
        (d / "harness.c").write_text(
            HARNESS.format(n_in=N_IN, ticks=TICKS, repeats=REPEATS, fd=repr(FD)), encoding="utf-8"
        )
        cols = [[t[j] for t in ins] for j in range(3)]
        (d / "inputs.bin").write_bytes(b"".join(struct.pack(f"<{N_IN}d", *c) for c in cols))
        cmd = [cc, *CFLAGS, "-O2", "-D_POSIX_C_SOURCE=199309L", "-o", str(d / "bench"),
               str(d / "harness.c"), str(d / f"{code.prefix}.c"), "-lm"]  # fmt: skip
        subprocess.run(cmd, check=True, capture_output=True, text=True)
        run = subprocess.run([str(d / "bench"), str(d / "inputs.bin")], check=True,
                             capture_output=True, text=True)  # fmt: skip
    acc, omega, ns = [], None, []
    for line in run.stdout.split("\n"):
        if line.startswith("acc "):
            acc.append(float(line[4:]))
        elif line.startswith("omega "):
            omega = float(line[6:])
        elif line.startswith("ns "):
            ns.append(float(line[3:]))
    return acc, omega, ns


def one_pass(law, ins) -> tuple[list[float], float]:
    """The law's accelerations on one pass over the inputs, and Ω after it."""
    law.reset()
    acc = [law.step(f, FD, x, xd, c) for f, x, xd, c in ins]
    return acc, float(law.omega)


def per_call(law, ins) -> float:
    """Best seconds per ``law.step`` over loops through the inputs."""
    step = law.step

    def loop() -> None:
        for f, x, xd, c in ins:
            step(f, FD, x, xd, c)

    loop()
    return best(loop, 10, 7) / len(ins)


def empty_loop(ins) -> float:
    """The Python loop's own cost per input (no call), included in the per-call figures."""

    def loop() -> None:
        for _f, _x, _xd, _c in ins:
            pass

    return best(loop, 10, 7) / len(ins)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    """Print the measured figures."""
    cc = find_compiler()
    gcc = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    print("C export benchmark: 200 Hz, Sensor(cutoff_hz=31.25, delay_samples=1), "
          "certified on ke 1e4..1e5 N/m")  # fmt: skip
    print(
        f"cpu: {cpu_model()} ({os.cpu_count()} cores); compiler: {gcc.splitlines()[0]}; "
        f"python {platform.python_version()}"
    )
    print(
        f"C flags: {' '.join(CFLAGS)} -O2 -D_POSIX_C_SOURCE=199309L (harness and "
        "fti_jung.c as two translation units)"
    )
    print(
        f"inputs: {N_IN} seeded ticks, f_d = {FD:g} N, 3/4 in contact (f_meas in f_d +- 5 N), "
        f"1/4 out (f_meas < 1 N); C: {TICKS:.0e} ticks, best of {REPEATS}"
    )
    ins = inputs()
    print(
        f"{'law':<26} {'C in C':>9} {'target':>7} {'':>4} {'Python':>9} {'cffi':>9} "
        f"{'Py/C':>6} {'cffi/C':>6}  same doubles"
    )
    for name, make in LAWS.items():
        py = make()
        code = c_controller(LawLoop(py, JR3), *KE)
        compiled = load_c(code).law()
        acc_c, omega_c, ns = c_in_c(code, ins, cc)
        acc_py, omega_py = one_pass(py, ins)
        acc_ffi, omega_ffi = one_pass(compiled, ins)
        same_c = len(acc_c) == N_IN and acc_c == acc_py and omega_c == omega_py
        same_ffi = acc_ffi == acc_py and omega_ffi == omega_py and not compiled.contact_mismatches
        t_c = min(ns)
        t_py = per_call(py, ins) * 1e9
        t_ffi = per_call(compiled, ins) * 1e9
        flag = "PASS" if t_c <= TARGET_NS else "FAIL"
        print(
            f"{name:<26} {t_c:7.2f}ns {TARGET_NS:5.0f}ns {flag:>4} {t_py:7.1f}ns "
            f"{t_ffi:7.1f}ns {t_py / t_c:5.0f}x {t_ffi / t_c:5.0f}x  "
            f"C: {'yes' if same_c else 'no'}, cffi: {'yes' if same_ffi else 'no'}"
        )
        print(f"{'':<26} C repeats (ns/tick): {' '.join(f'{v:.2f}' for v in ns)}")
    print(
        f"Python loop overhead (the same for loop, no call): {empty_loop(ins) * 1e9:.1f} ns "
        "per input, included in the Python and cffi figures"
    )
    print(
        "same doubles: the harness's (C:) and the cffi law's (cffi:) accelerations on one "
        f"pass over the {N_IN} inputs and final Omega equal the Python law's exactly"
    )


if __name__ == "__main__":
    main()
