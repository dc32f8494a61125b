"""Which transport in the continuum's gas damps the LFO: f_LFO, τ and the band forces of the
plate-frame Floquet LFO when the viscosity or the heat conduction is scaled.

    OMP_NUM_THREADS=1 python studies/gas_damping_sensitivity.py [--layers 12] [--mu-w 0.0528] [--out FILE]

The default scene (F layers, a0 = 4 mm) under the full closures (ε_eff(T), kinetic-plate laws in the
plate frame, contact friction, TC model) with the time-resolved plate and the side-wall friction μ_w
that ``plate_frame_lfo.py --wall-friction measured`` calibrated on the particles' γ_walls (0.0528 at
F = 12), held fixed here. ``viscosity_scale`` multiplies 4η/3 + γ_b and ``conduction_scale`` κ and μ
(:class:`hydro.model.ContinuumModel`; diagnostics, not closures). Each variant is iterated to its own
periodic state (from the unscaled one) by :func:`linear_stability.plate_frame_lfo.plate_frame_lfo`:
z_CM, the Floquet LFO and its split F_b = −γ_b P − k_b δz_CM (linear_stability.mode_forces).
The particles (60 s runs, results/stroke_dependence.md): f_LFO 11.77 Hz, τ 0.258 s, k_plate/M
6164 s⁻², and the plate with its gas removes 2/τ − γ_walls = −6.8 1/s (it feeds the LFO).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from lfo.core import provenance
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from linear_stability.plate_frame_lfo import DEFAULTS, plate_frame_lfo

VARIANTS = ((1.0, 1.0), (0.5, 1.0), (2.0, 1.0), (1.0, 0.5), (1.0, 2.0))
"""(viscosity_scale, conduction_scale)."""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layers", type=int, default=12)
    parser.add_argument("--mu-w", type=float, default=0.0528, help="kinetic-form side-wall friction, held fixed")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "gas_damping_sensitivity.md"),
                        help="table to write (default: %(default)s)")
    args = parser.parse_args(argv)
    scene = Scene.default().with_values({"grains.layers": args.layers})
    base = dataclasses.replace(ContinuumModel.full(), wall_friction=args.mu_w, friction_form="kinetic")
    record = provenance.stamp()
    lines = [f"F = {args.layers}, μ_w = {args.mu_w:g}, {DEFAULTS}\n",
             "| viscosity × | conduction × | z_CM (mm) | f_LFO (Hz) | τ (s) | k_plate/M (1/s²) | γ_plate + γ_lid (1/s) | "
             "γ_walls (1/s) | periods | wall s |", "|---|---|---|---|---|---|---|---|---|---|"]
    start = None
    for visc, cond in VARIANTS:
        began = time.perf_counter()
        model = dataclasses.replace(base, viscosity_scale=visc, conduction_scale=cond)
        pf = plate_frame_lfo(scene, model, start=start)
        state, lfo, forces = pf.state, pf.lfo, pf.forces
        if start is None:
            start = state.state
        lines.append(f"| {visc:g} | {cond:g} | {1e3 * state.z_cm_mean:.2f} | {lfo.frequency:.3f} | {lfo.decay_time:.4f} | "
                     f"{forces.plate[0]:.0f} | {forces.plate[1] + forces.lid[1]:+.1f} | {forces.walls[1]:.1f} | "
                     f"{state.periods}{'' if state.converged else ' (not conv.)'} | {time.perf_counter() - began:.0f} |")
        print(lines[-1], flush=True)
    provenance.write_markdown(args.out, "Which transport damps the continuum's LFO (plate frame, full closures, walls)",
                              "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
