"""Speed of the Mathieu/Floquet studies (issue targets: 400x400 damped chart < 20 s on 2 cores,
threshold and intervals < 1 s each after start-up). Prints its figures; run as

    python benchmarks/bench_mathieu.py
"""

import os
import time

import numba

from shiproll.studies.mathieu import ChartAxes, critical_gm_ratio, stability_chart, unstable_intervals



from _timing import timed  # noqa: E402  (scripts run from benchmarks/ or the root)


def main():
    print(f"cores: {os.cpu_count()}, numba threads: {numba.get_num_threads()}")
    start = time.perf_counter()
    critical_gm_ratio(2.0, 0.05)  # compiles (or loads from the on-disk cache) the kernel
    print(f"{'first call (kernel compile or cache load)':58s} {time.perf_counter() - start:8.3f} s")
    for axes in ("canonical", "ship"):
        grid = ChartAxes.default(axes, 400)
        ds = timed(f"400 x 400 chart, {axes} axes, damping 0.05 (+ undamped)",
                   lambda: stability_chart(grid, 0.05, dlmf_orders=0), repeat=2)
    print(f"{'   unstable fraction of the last chart':58s} {float(ds['unstable'].mean()):8.3f}")
    timed("threshold, R = 2.0, zeta = 0.05", lambda: critical_gm_ratio(2.0, 0.05))
    timed("threshold, R = 0.5, zeta = 0.02 (4th tongue)", lambda: critical_gm_ratio(0.5, 0.02))
    timed("intervals, h = 0.3, zeta = 0.0, R in [0.3, 3]", lambda: unstable_intervals(0.3, 0.0))
    timed("intervals, h = 1.0, zeta = 0.05, R in [0.3, 3]", lambda: unstable_intervals(1.0, 0.05))


if __name__ == "__main__":
    main()
