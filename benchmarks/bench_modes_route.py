"""Time the modes route of ``lfo timescales`` (lfo.app.timescales.mode_times) on the default scene, in process.

The route solves the scene's continuum once (the moving plate's periodic state and Floquet modes: the named
modes), the fixed plate's steady state and its modes once, and the two stepped steady states; it then fits
the predicted responses. Prints the machine, the command, the median CPU time (process_time, s) over
repeated calls after one warm-up call (imports, numba cache), and how often hydro.steady.steady and the
fixed plate's linearisation were called per call.

    OMP_NUM_THREADS=1 python benchmarks/bench_modes_route.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import time

from lfo.core import provenance
from lfo.core.scene import Scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    from lfo.app.timescales import Protocol, mode_times

    record = provenance.stamp()                          # the load before the runs
    steady_module = importlib.import_module("hydro.steady")
    modes_module = importlib.import_module("linear_stability.modes")
    counts = {"steady": 0, "linearisation": 0}
    steady, linear = steady_module.steady, modes_module.fv_linear_system

    def counted_steady(*a, **kw):
        counts["steady"] += 1
        return steady(*a, **kw)

    def counted_linear(*a, **kw):
        counts["linearisation"] += 1
        return linear(*a, **kw)

    steady_module.steady, modes_module.fv_linear_system = counted_steady, counted_linear
    scene, protocol = Scene.default(), Protocol()
    mode_times(scene, protocol)                          # warm: imports, numba cache
    per_call = dict(counts)
    times = []
    for _ in range(args.repeats):
        t = time.process_time()
        mode_times(scene, protocol)
        times.append(time.process_time() - t)
    print(provenance.markdown_stamp(record), end="")
    print(f"mode_times(Scene.default(), Protocol()): median {statistics.median(times):.2f} CPU-s over {len(times)} "
          f"calls (min {min(times):.2f}, max {max(times):.2f}); per call: {per_call['steady']} hydro.steady.steady "
          f"calls, {per_call['linearisation']} fixed-plate linearisation; load average after: "
          f"{provenance.load_text()}")


if __name__ == "__main__":
    main()
