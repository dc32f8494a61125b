"""The paper grid's Floquet rows that lost positivity at start-up, rerun with the fallback start-up.

Nine continuum (route floquet) rows of ``paper_figures/paper_grid.toml`` failed in the full-grid run
(paper_figures/RESULTS.md): F = 8 with d = 1 mm at S_d = 100, 150, 200 and with d = 0.5 mm at every S_d,
a0 = 4 mm — in the first strokes of the ramped start, at the front of the gas thrown up into the 40 mm
column. :func:`linear_stability.plate_frame_lfo.plate_frame_lfo` now falls back to a start-up homotopy
(the periodic state with the conduction × START_CONDUCTION first, then the model's own map from there;
its module docstring). For each row: the ramped start's failure, and the LFO with the fallback (the
grid's model, ``ContinuumModel.main_job()``, the route's defaults), beside the particles' row.

    OMP_NUM_THREADS=1 python studies/floquet_start_up.py [--out studies/results/floquet_start_up.md]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hydro.dynamics_initial import initial_state
from hydro.model import ContinuumModel
from hydro.plate_frame import DEFAULT_RAMP_PERIODS, PeriodMap, periodic_state, plate_frame_operator
from lfo.core import provenance
from lfo.core.errors import SolverError
from lfo.core.scene import Scene
from linear_stability.plate_frame_lfo import DEFAULTS, plate_frame_lfo

RESULTS = Path(__file__).resolve().parent / "results"
A0, LAYERS = 0.004, 8
ROWS = [(0.001, s) for s in (100.0, 150.0, 200.0)] + [(0.0005, s) for s in (100.0, 150.0, 200.0, 300.0, 400.0, 500.0)]
PARTICLES = {(0.001, 100.0): (8.71, 0.126), (0.001, 150.0): (8.02, 0.136), (0.001, 200.0): (6.90, 0.118),
             (0.0005, 150.0): (10.60, 0.237), (0.0005, 200.0): (9.64, 0.286), (0.0005, 300.0): (8.08, 0.153),
             (0.0005, 400.0): (7.09, 0.122), (0.0005, 500.0): (6.52, 0.145)}
"""(d, S_d) -> the particles' f_LFO (Hz), τ (s) (paper_figures/RESULTS.md; d = 0.5 mm, S_d = 100: no LFO)."""


def scene_at(d: float, S_d: float) -> Scene:
    f0 = np.sqrt(S_d * 9.81 * d) / (2 * np.pi * A0)
    return Scene.default().with_values({"grains.layers": LAYERS, "grains.diameter": d, "driving.amplitude": A0,
                                        "driving.frequency": f0})


def ramped_failure(scene) -> str:
    """The ramped fixed-wall start's error over its ramp, or "none"."""
    op = plate_frame_operator(scene, ContinuumModel.main_job(), DEFAULTS["cells"], DEFAULTS["column_height"],
                              DEFAULTS["stretch"])
    try:
        periodic_state(PeriodMap(op, DEFAULTS["steps"]), y0=initial_state(op)[0], max_periods=DEFAULT_RAMP_PERIODS,
                       ramp_periods=DEFAULT_RAMP_PERIODS, progress=False)
    except SolverError as exc:
        return str(exc).replace("the continuum lost positivity ", "")
    return "none"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(RESULTS / "floquet_start_up.md"))
    args = parser.parse_args(argv)
    record = provenance.stamp()
    lines = ["| d (mm) | S_d | f0 (Hz) | ramped start | periods of the model's own map (after the fallback start-up) | f_LFO (Hz) particles / continuum | "
             "τ (s) particles / continuum | z_CM (mm) | bisections / repairs of the model's map |",
             "|" + " --- |" * 9]
    for d, S_d in ROWS:
        scene = scene_at(d, S_d)
        failure = ramped_failure(scene)
        try:
            pf = plate_frame_lfo(scene, ContinuumModel.main_job())
        except SolverError as exc:
            lines.append(f"| {1e3 * d:g} | {S_d:g} | {scene.driving.frequency:.1f} | {failure} | still fails: {exc} | | | | |")
        else:
            fp, tp = PARTICLES.get((d, S_d), (float("nan"), float("nan")))
            cost = pf.period_map.cost()
            lines.append(f"| {1e3 * d:g} | {S_d:g} | {scene.driving.frequency:.1f} | {failure} | {pf.state.periods}"
                         f"{'' if pf.state.converged else ' (NOT converged)'} | {fp:.2f} / {pf.lfo.psd_peak_frequency:.2f} | "
                         f"{tp:.3f} / {pf.lfo.decay_time:.3f} | {1e3 * pf.state.z_cm_mean:.2f} | "
                         f"{cost['rejected_steps']} / {cost['vacuum_repairs']} |")
        print(lines[-1], flush=True)
    provenance.write_markdown(args.out, "The paper grid's failed Floquet rows with the fallback start-up", "\n".join(lines),
                              record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
