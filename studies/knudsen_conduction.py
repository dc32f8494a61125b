"""The moving-plate continuum with transition-regime conduction in its gas layer, against the particles.

    OMP_NUM_THREADS=1 python studies/knudsen_conduction.py [--layers 8 12 16] [--out FILE] [--fresh]

The scene's default continuum (moving plate, full closures, side walls at rest in the lab with the μ_w of
docs/continuum_vs_particles.md's table, calibrated on each F's particle γ_walls with the Navier–Stokes gas and
held fixed here) is iterated to its periodic state; then, from that state, each variant of the gas layer's
transport, and for each its Floquet LFO and the band forces of the LFO
(:func:`linear_stability.plate_frame_lfo.plate_frame_lfo`). The variants:

- "NS": the Navier–Stokes gas (GD99 κ, μ);
- "Sherman L": Sherman's transition-regime conduction κ, μ × 1/(1 + (75π/64) ℓ/L), ℓ Enskog's local mean free
  path (``ContinuumModel.knudsen_length``, docs/physics.md §4.15). L = a0 is the thickness of the hot gas layer
  the plate sweeps (the base state's temperature halves 3.7 mm above the plate at F = 12); at F = 12 also 1, 2
  and 8 mm;
- "Sherman κ, μ and η": the same for the viscous stress as well (``knudsen_viscosity``, a_η = 5π/8);
- "κ, μ × s" (F = 12): the whole gas's conduction scaled — what any reduction of the conduction can do at most;
- "bound" (F = 12): the free-streaming bound of §4.14 (``heat_flux_limit``).

The particles' columns are the 60 s runs of ``studies/compare_reference.py`` (``compare_reference.md``, the cited
contact law): z_CM, f_LFO (PSD peak), τ and the plate-and-gas term 2/τ − γ_walls. The continuum's
plate-and-gas term is the same 2/τ − γ_walls of its mode (γ_walls the band force of its side walls), and
γ_plate + γ_lid of its split. Rows are cached in ``--out`` + ".json" as they finish, so an interrupted run resumes
(``--fresh`` discards the cache). No constant is calibrated.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from hydro.model import ContinuumModel
from lfo.core import provenance
from lfo.core.errors import SolverError
from lfo.core.scene import Scene
from linear_stability.plate_frame_lfo import DEFAULTS, plate_frame_lfo

PARTICLES = {8: (12.95, 6.92, 0.103, 6.3), 12: (13.11, 8.98, 0.115, 1.9), 16: (14.10, 10.61, 0.133, -4.0)}
"""F: particles' (z_CM mm, f_LFO Hz, τ s, 2/τ − γ_walls 1/s), compare_reference.md (cited law, 60 s runs)."""
MU_W = {8: 0.0454, 12: 0.0487, 16: 0.0547}
"""F: kinetic-form μ_w calibrated on the particles' γ_walls (13.0, 15.5, 19.1 1/s), docs/continuum_vs_particles.md."""


def variants(layers: int, a0: float):
    """(label, ContinuumModel changes) of one F."""
    rows = [("NS", {}), (f"Sherman L = a0 = {1e3 * a0:g} mm", {"knudsen_length": a0}),
            ("Sherman κ, μ and η, L = a0", {"knudsen_length": a0, "knudsen_viscosity": True})]
    if layers == 12:
        rows += [(f"Sherman L = {L:g} mm", {"knudsen_length": 1e-3 * L}) for L in (1, 2, 8)]
        rows += [(f"κ, μ × {s:g}", {"conduction_scale": s}) for s in (0.75, 0.5, 0.25, 0.1)]
        rows += [("bound (§4.14)", {"heat_flux_limit": True})]
    return rows


def measure(scene, model, start):
    """One variant: its row values, or the failure."""
    began = time.perf_counter()
    try:
        pf = plate_frame_lfo(scene, model, start=start)
    except SolverError as error:
        return {"failed": str(error).split(" even with")[0], "wall_s": time.perf_counter() - began}, None
    lfo, f = pf.lfo, pf.forces
    return {"z_cm_mm": 1e3 * pf.state.z_cm_mean, "f_peak": lfo.psd_peak_frequency, "f_floquet": lfo.frequency,
            "tau": lfo.decay_time, "k_plate": f.plate[0], "gamma_plate": f.plate[1], "gamma_lid": f.lid[1],
            "gamma_walls": f.walls[1], "periods": pf.state.periods, "converged": pf.state.converged,
            "wall_s": time.perf_counter() - began}, pf.state.state


def _pct(value, ref):
    return f"{value:.3g} ({100 * (value / ref - 1):+.0f} %)"


def row_line(layers, label, r):
    z, f, tau, term = PARTICLES[layers]
    if "failed" in r:
        return f"| {layers} | {label} | no periodic state: {r['failed']} | | | | | | |"
    gas = 2.0 / r["tau"] - r["gamma_walls"]
    return (f"| {layers} | {label} | {_pct(r['z_cm_mm'], z)} | {_pct(r['f_peak'], f)} ({r['f_floquet']:.2f}) | "
            f"{_pct(r['tau'], tau)} | {r['k_plate']:.0f} | {gas:+.1f} (particles {term:+.1f}) | "
            f"{r['gamma_plate']:+.1f} / {r['gamma_lid']:+.1f} | {r['gamma_walls']:.1f} | "
            f"{r['periods']}{'' if r['converged'] else ' (not conv.)'} |")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layers", type=int, nargs="+", default=[8, 12, 16], choices=sorted(PARTICLES))
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "knudsen_conduction.md"))
    parser.add_argument("--fresh", action="store_true", help="discard the cached rows")
    args = parser.parse_args(argv)
    cache_path = Path(args.out + ".json")
    cache = {} if args.fresh or not cache_path.exists() else json.loads(cache_path.read_text())
    record = provenance.stamp()
    lines = [f"Moving plate, full closures, {DEFAULTS}; particles: compare_reference.md (cited law, 60 s runs).\n",
             "| F | gas layer | z_CM (mm) | f_LFO PSD peak (Floquet Ω/2π) (Hz) | τ (s) | k_plate/M (1/s²) | "
             "plate + gas 2/τ − γ_walls (1/s) | γ_plate / γ_lid (1/s) | γ_walls (1/s) | periods |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for layers in args.layers:
        scene = Scene.default().with_values({"grains.layers": layers})
        base = dataclasses.replace(ContinuumModel.from_scene(scene), wall_friction=MU_W[layers])
        start = None
        for label, changes in variants(layers, scene.driving.amplitude):
            key = f"{layers}|{label}"
            if key not in cache or (start is None and changes == {}):
                result, state = measure(scene, dataclasses.replace(base, **changes), start)
                if changes == {}:
                    start = state
                cache[key] = result
                cache_path.write_text(json.dumps(cache, indent=1))
            lines.append(row_line(layers, label, cache[key]))
            print(lines[-1], flush=True)
    provenance.write_markdown(args.out, "Transition-regime conduction in the moving plate's gas layer",
                              "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
