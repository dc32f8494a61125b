"""Where the time of the scene's default continuum goes: cProfile of one lfo.app.continuum.scene_continuum call.

    OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/profile_scene_continuum.py

One warm-up call (numba compilation, tables), then one profiled call on the default scene (moving plate,
full closures, μ_w = the scene's default): wall time, the period map's cost (steps, Jacobians) and the
functions by cumulative and by own time. The timed medians are benchmarks/bench_scene_continuum.py's.
"""
import argparse
import cProfile
import os
import platform
import pstats
import sys
import time

from lfo.app.continuum import scene_continuum
from lfo.core.scene import Scene


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=30, help="functions listed per ordering")
    args = parser.parse_args()
    scene = Scene.default()
    start = time.perf_counter()
    scene_continuum(scene)                               # warm-up: numba compilation, tables
    warm = time.perf_counter() - start
    profile = cProfile.Profile()
    start = time.perf_counter()
    profile.enable()
    sol = scene_continuum(scene)
    profile.disable()
    wall = time.perf_counter() - start
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}; command: {' '.join(sys.argv)}")
    print(f"warm-up call {warm:.2f} s wall; profiled call {wall:.2f} s wall; z_CM {1e3 * sol.z_cm_mean_m:.3f} mm, "
          f"f_LFO {sol.lfo.f_lfo_hz:.4f} Hz, tau {sol.lfo.tau_s:.4f} s; {'; '.join(sol.notes)}")
    print(f"period map: {sol.plate_frame.period_map.cost()}")
    pstats.Stats(profile).sort_stats("cumulative").print_stats(args.lines)
    pstats.Stats(profile).sort_stats("tottime").print_stats(args.lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
