"""The one timing helper the benchmark scripts share (best of N, ``time.perf_counter``)."""

import time


def best(fn, number: int = 1, repeat: int = 3) -> float:
    """Best time per call over ``repeat`` loops of ``number`` calls (seconds)."""
    out = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        out = min(out, (time.perf_counter() - t0) / number)
    return out
