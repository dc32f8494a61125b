"""Estimated CPU time of a sweep task, from the measured rates of the routes (for ``--dry-run``).

- particles: 3 simulated s per CPU-s on the default column (N = 300; 0.46 M events per CPU-s,
  benchmarks/particles_engine_log.md), scaled ∝ N (the collision rate per grain taken as
  that of the default column);
- timescales: the particles' rate on the simulated time of the protocol's two runs (drive steps and
  drive stops, :class:`lfo.app.timescales.Protocol`); measured on the default scene: 13 CPU-s for 30.6 s;
- mode-timescales: 47 CPU-s per point (default scene: the Floquet modes and their classification, the
  fixed plate's steady state, modes and two stepped states, the fits; benchmarks/bench_modes_route.py,
  median of 3 calls in process, load average about 4);
- eigen: 0.33 CPU-s per point (default scene, 400 cells, with the noise spectrum), scaled ∝ cells;
- floquet: 11 CPU-s per point (default scene: 77 periods to the periodic state, then the Floquet
  modes, 100 cells);
- continuum-noise: 0.31 CPU-s per simulated s (default scene, steady state and modes included).

The last three were measured on this 2-core VM under a load average of about 18 (one run each of
``lfo.app.sweep.tasks.run_task``); they are indications, not predictions for other scenes.
"""

from __future__ import annotations

PARTICLES_SIM_S_PER_CPU_S = 3.0
PARTICLES_REFERENCE_N = 300
EIGEN_CPU_S = 0.33
EIGEN_REFERENCE_CELLS = 400
FLOQUET_CPU_S = 11.0
NOISE_CPU_S_PER_SIM_S = 0.31
MODE_TIMESCALES_CPU_S = 47.0
BASIS = ("estimates: particles (and timescales) 3 simulated s per CPU-s at N = 300, scaled with N "
         "(benchmarks/particles_engine_log.md); eigen 0.33 s per point on 400 cells; floquet 11 s; "
         "mode-timescales 47 s; "
         "continuum-noise 0.31 s per simulated s (default scene; lfo/app/sweep/estimate.py)")


def cpu_seconds(task, scene) -> float:
    """Estimated CPU seconds of ``task`` on ``scene``."""
    if task.route == "particles":
        return task.duration / PARTICLES_SIM_S_PER_CPU_S * scene.n_particles / PARTICLES_REFERENCE_N
    if task.route == "timescales":
        from lfo.app.sweep.tasks import protocol_of

        protocol = protocol_of(task.options)
        simulated = sum(protocol.scene(scene, kind).run.duration for kind in ("step", "off"))
        return simulated / PARTICLES_SIM_S_PER_CPU_S * scene.n_particles / PARTICLES_REFERENCE_N
    if task.route == "mode-timescales":
        return MODE_TIMESCALES_CPU_S
    if task.route == "eigen":
        return EIGEN_CPU_S * task.options["cells"] / EIGEN_REFERENCE_CELLS
    if task.route == "floquet":
        return FLOQUET_CPU_S
    return NOISE_CPU_S_PER_SIM_S * task.duration
