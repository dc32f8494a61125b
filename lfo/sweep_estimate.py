"""Estimated CPU time of a sweep task, from the measured rates of the routes (for ``--dry-run``).

- particles: 3 simulated s per CPU-s on the default column (N = 300; 0.46 M events per CPU-s,
  benchmarks/results/particles_reference.md), scaled ∝ N (the collision rate per grain is taken
  as that of the default column);
- eigen: 4.3 CPU-s per point on 400 cells (benchmarks/results/eigen_sweep.md: 60 points in 256 s),
  scaled ∝ cells, times 2 with the noise spectrum (not measured: a guess);
- floquet: 0.084 s per period map (4.7 wall-s per simulated s at 55.7 Hz on 100 cells,
  benchmarks/results/plate_frame_lfo.md) × about 400 maps (100 periods to the periodic state and
  the Floquet matrix's 3 × 100 columns);
- continuum-noise: no measured rate in the tree: shown as unknown.
"""

from __future__ import annotations

PARTICLES_SIM_S_PER_CPU_S = 3.0
PARTICLES_REFERENCE_N = 300
EIGEN_CPU_S_PER_POINT = 256.0 / 60.0
EIGEN_REFERENCE_CELLS = 400
FLOQUET_CPU_S = 0.084 * 400
BASIS = ("estimates: particles 3 simulated s per CPU-s at N = 300, scaled with N "
         "(benchmarks/results/particles_reference.md); eigen 4.3 s per point on 400 cells "
         "(benchmarks/results/eigen_sweep.md), x2 with the spectrum (a guess); floquet ~34 s "
         "(benchmarks/results/plate_frame_lfo.md); continuum-noise not measured")


def cpu_seconds(task, scene) -> float | None:
    """Estimated CPU seconds of ``task`` on ``scene``, or None where the route has no measured rate."""
    if task.route == "particles":
        return task.duration / PARTICLES_SIM_S_PER_CPU_S * scene.n_particles / PARTICLES_REFERENCE_N
    if task.route == "eigen":
        cost = EIGEN_CPU_S_PER_POINT * task.options["cells"] / EIGEN_REFERENCE_CELLS
        return cost * (2.0 if task.options["spectrum"] else 1.0)
    if task.route == "floquet":
        return FLOQUET_CPU_S
    return None
