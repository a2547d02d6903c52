"""Cost of a limits-of-stability map with an active tank (docs/theory.md section 15) against the same map with
the passive tank, on one thread. Prints its figures; run as

    python benchmarks/bench_active.py            # the model file's map grid (31 x 20 cells), every law
    python benchmarks/bench_active.py --quick    # a 12 x 8 grid

The model: the default ship with its U-tank (heave, roll, pitch, tank), exact restoring, Fn 0.3, head seas,
every cell run its whole 200 encounter periods (no early termination: the same work for every variant, so the
ratio is that of the kernels; with early termination the ratio also holds what each law changes in which
cells die out). Issue 19's aim: a map with a controller at no more than 1.5x the passive map.

Where the extra cost goes: the controller's 21 state rows ride through every RK4 stage (their rates are a few
numbers per point), the pump's force is one more term of the tank's generalised force, and the discrete update
after every step (the samples, the delay queue, the monitors) is a loop of numbers per point.
"""

import argparse
import math
import time
from dataclasses import replace

import numba
import numpy as np

from shiproll.descriptions.controller import Controller
from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.studies.coupled import resolve_model, stability_map


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 12 x 8 grid")
    parser.add_argument("--repeat", type=int, default=2, help="best of this many runs")
    args = parser.parse_args()
    model_file = load_model_file(preset_path("trawler", COUPLED))
    model = resolve_model(model_file)
    ratios = np.linspace(1.5, 3.0, 12 if args.quick else 31)
    amplitudes = np.linspace(0.05, 1.0, 8 if args.quick else 20)
    fn, heading = model_file.encounter.froude_number, model_file.encounter.heading
    variants = {"passive": model}
    for law in ("roll-rate", "lyapunov", "tuning"):
        variants[law] = replace(model, tank=replace(model.tank, controller=Controller(law)))
    print(f"default ship with its tank, Fn {fn:g}, head seas, {ratios.size} x {amplitudes.size} cells, 200 periods "
          "each, no early termination, one thread; best of", args.repeat)
    seconds = {}
    numba.set_num_threads(1)  # the maps' chunks on one thread: the kernels' cost alone
    for name, m in variants.items():
        stability_map(m, ratios[:2], amplitudes[:1], fn, heading)  # compile outside the timing
        best, ds = math.inf, None
        for _ in range(args.repeat):
            start = time.perf_counter()
            ds = stability_map(m, ratios, amplitudes, fn, heading, early_termination=False)
            best = min(best, time.perf_counter() - start)
        seconds[name] = best
        unstable = int(np.isin(ds["state"].values, (1, 2)).sum())
        print(f"map, {name:12s} {best:8.3f} s   {unstable} unstable or capsized cells")
    print()
    for name in variants:
        if name != "passive":
            print(f"{name:12s} {seconds[name] / seconds['passive']:.2f} x the passive map")


if __name__ == "__main__":
    main()
