"""Shared timing helper of the benchmark scripts: best of ``repeat`` wall-clock runs, printed."""

import time


def timed(label, fn, repeat=1):
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    print(f"{label:62s} {best:8.3f} s")
    return result
