"""Where the time of the scene's default continuum goes: cProfile of one lfo.app.continuum.scene_continuum call.

    OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/profile_scene_continuum.py

One warm-up call (numba compilation, tables), then one profiled call on the default scene (moving plate,
full closures, μ_w = the scene's default): wall time, the period map's cost (steps, Jacobians) and the
functions by cumulative and by own time. The timed medians are benchmarks/bench_scene_continuum.py's.
"""
import cProfile, pstats, time
from lfo.app.continuum import scene_continuum
from lfo.core.scene import Scene
scene = Scene.default()
t=time.perf_counter(); sol = scene_continuum(scene); print("first (with compile)", time.perf_counter()-t)
pr = cProfile.Profile(); t=time.perf_counter(); pr.enable(); sol = scene_continuum(scene); pr.disable(); print("second", time.perf_counter()-t)
print(sol.notes, sol.lfo.f_lfo_hz, sol.lfo.tau_s, sol.z_cm_mean_m, sol.plate_frame.period_map.cost())
pstats.Stats(pr).sort_stats("cumulative").print_stats(40)
pstats.Stats(pr).sort_stats("tottime").print_stats(25)
