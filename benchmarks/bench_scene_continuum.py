"""Time of the scene's continuum (lfo.app.continuum.scene_continuum) on the default scene, median of several runs.

    OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/bench_scene_continuum.py [--repeats R] [--plate fixed]

Times the default [continuum] model (moving plate, full closures, mu_w = 0.0487): the periodic state of
the plate frame from the fixed-wall steady state with the plate ramped up, and its Floquet LFO
(linear_stability.plate_frame_lfo); with ``--plate fixed`` the fixed plate's steady state on the plug
grid and its linear modes with the noise spectrum. Wall and CPU seconds of this process (after one
warm-up call that compiles), the machine's load average, and the LFO found.
"""

import argparse
import os
import platform
import statistics
import sys
import time

from lfo.app.continuum import scene_continuum
from lfo.core.scene import Scene


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--plate", choices=("moving", "fixed"), default="moving")
    args = parser.parse_args()
    scene = Scene.default().with_values({"continuum.plate": args.plate})
    scene_continuum(scene)                       # warm-up: numba compilation, tables
    wall, cpu = [], []
    for _ in range(args.repeats):
        t, c = time.perf_counter(), time.process_time()
        sol = scene_continuum(scene)
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}; command: {' '.join(sys.argv)}")
    print(f"scene_continuum(default scene, plate {args.plate}): wall median {statistics.median(wall):.2f} s "
          f"(min {min(wall):.2f}, max {max(wall):.2f}), CPU median {statistics.median(cpu):.2f} s over {args.repeats} runs")
    print(f"  z_CM {1e3 * sol.z_cm_mean_m:.3f} mm, f_LFO {sol.lfo.f_lfo_hz:.4f} Hz, tau {sol.lfo.tau_s:.4f} s; "
          + "; ".join(sol.notes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
