"""How the LFO depends on the plate's stroke at a fixed plate speed a0 ω0.

Every fixed-wall continuum (the plate as a wall at z = 0 feeding an energy flux) sees the
drive only through a0 ω0: at fixed a0 f0 it predicts the same z_CM, f_LFO and τ for any a0.
The particles need not: at a0 = 4 mm the plate's stroke (8 d peak to peak) is as deep as the
gas layer under the plug. This script runs the default scene at a0 = 4, 2, 1, 0.5 mm with
f0 = (4 mm / a0) × 55.7 Hz (Γ grows as 1/a0), sampled fast enough for the drive line, and
sets the particles (``lfo compare``'s rows) beside two continua on the same scene:

- "main": the main job's model (ε_eff(T) of the scene's restitution laws, kinetic plate);
- "full": main + contact friction + the TC model (``continuum_ingredients.md``), on the plug
  grid (``hydro.grid.plug_grid``: 3000 equal cells up to 3 packed heights) that its sharp plug
  edge needs;
- "full + walls": full + side-wall friction in the kinetic form with the μ_w that gives the run's
  own measured wall friction rate (``lfo.app.compare.compare(..., measured_walls=True)``: calibrated on the
  walls' momentum flux against the column's momentum, not on f_LFO or τ).

Command (the particle runs are cached and resumed in ``--out``, default ``out/stroke`` of the repository;
the table goes to ``--report``, default ``studies/results/stroke_dependence.md``)::

    OMP_NUM_THREADS=1 python studies/stroke_dependence.py --duration 60
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from hydro.grid import PLUG_FINE_CELLS, plug_grid
from lfo.core import provenance
from lfo.app.compare import compare
from lfo.core.errors import UserError
from lfo.app.routes import particle_run
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from particles.force_response import run_force_response

REFERENCE_AMPLITUDE = 4e-3
"""m; the default scene's a0, whose f0 (55.7 Hz) fixes a0 f0."""
ROWS = ("z_cm", "phi_max", "T_at_max", "plate_flux", "plate_stiffness", "wall_stiffness", "wall_friction_rate",
        "f_lfo", "tau", "tau_spectral")


def stroke_scene(base: Scene, amplitude: float) -> Scene:
    """``base`` with a0 = ``amplitude`` (m) at the same a0 f0, sampled at a multiple of 500 Hz above 2.2 f0."""
    frequency = base.driving.frequency * REFERENCE_AMPLITUDE / amplitude
    rate = 500.0 * math.ceil(2.2 * frequency / 500.0)
    return base.with_values({"driving.amplitude": amplitude, "driving.frequency": frequency,
                             "run.sample_rate": max(rate, base.run.sample_rate)})


ROUTES = ("particles", "main", "full", "full + walls")


def measure(scene: Scene, workdir: Path, duration: float) -> dict:
    """Particle and continuum values of ``scene`` (lfo.app.compare rows), keyed by route and row."""
    run, _ = particle_run(scene, workdir, duration)
    main = ContinuumModel.main_job()
    full = ContinuumModel.full()
    plug = plug_grid(scene, PLUG_FINE_CELLS)
    forces = run_force_response(run)
    out = {"particle_errors": {"wall_friction_rate": forces.walls.rate_err,
                               "plate_stiffness": forces.plate.stiffness_err / forces.mass,
                               "wall_stiffness": forces.walls.stiffness_err / forces.mass}}
    for label, model, grid, walls in (("main", main, None, False), ("full", full, plug, False),
                                      ("full + walls", full, plug, True)):
        try:
            c = compare(run, model=model, grid=grid, measured_walls=walls)
        except UserError as exc:
            out[label] = {"error": str(exc)}
            continue
        out.setdefault("particles", {k: c.row(k).particles for k in ROWS})
        lfo = c.particle_lfo
        if lfo is not None:
            out["particle_errors"].update(f_lfo=lfo.f_lfo_err_hz, tau=lfo.tau_err_s, tau_spectral=lfo.tau_spectral_err_s)
        out[label] = ({k: c.row(k).continuum for k in ROWS}
                      | {"mu_w": c.continuum_state.operator.model.wall_friction})
    return out


def _cell(value, scale=1.0, fmt="{:.3g}", error=None) -> str:
    if value is None:
        return "—"
    text = fmt.format(scale * value)
    return text if error is None else f"{text} ± {fmt.format(scale * error)}"


def table(results: list[tuple[Scene, dict]]) -> str:
    head = ("| a0 (mm) | f0 (Hz) | Γ | route | z_CM (mm) | φ_max | T_max (m g d) | plate flux (W/m²) "
            "| k_plate/M (1/s²) | k_walls/M (1/s²) | μ_w | γ_walls (1/s) | f_LFO (Hz) | τ (s) | 2/η (s) |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for scene, r in results:
        lead = f"| {1e3 * scene.driving.amplitude:g} | {scene.driving.frequency:.4g} | {scene.Gamma:.3g} "
        for route in ROUTES:
            v = r.get(route, {})
            if "error" in v:
                lines.append(lead + f"| {route} | {v['error']} |" + " |" * 10)
                continue
            err = r.get("particle_errors", {}) if route == "particles" else {}
            lines.append(lead + f"| {route} | {_cell(v.get('z_cm'), fmt='{:.2f}')} | {_cell(v.get('phi_max'))} "
                         f"| {_cell(v.get('T_at_max'))} | {_cell(v.get('plate_flux'), fmt='{:.0f}')} "
                         f"| {_cell(v.get('plate_stiffness'), fmt='{:.0f}', error=err.get('plate_stiffness'))} "
                         f"| {_cell(v.get('wall_stiffness'), fmt='{:.0f}', error=err.get('wall_stiffness'))} "
                         f"| {_cell(v.get('mu_w'), fmt='{:.3f}')} "
                         f"| {_cell(v.get('wall_friction_rate'), error=err.get('wall_friction_rate'))} "
                         f"| {_cell(v.get('f_lfo'), fmt='{:.2f}', error=err.get('f_lfo'))} "
                         f"| {_cell(v.get('tau'), error=err.get('tau'))} "
                         f"| {_cell(v.get('tau_spectral'), error=err.get('tau_spectral'))} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--amplitudes", type=float, nargs="+", default=[4.0, 2.0, 1.0, 0.5], metavar="MM",
                    help="plate amplitudes a0 in mm (f0 follows at fixed a0 f0)")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated s per particle run")
    ap.add_argument("--out", default=str(provenance.REPOSITORY / "out" / "stroke"),
                    help="folder of the (cached, resumable) particle runs (default: %(default)s)")
    ap.add_argument("--report", default=str(Path(__file__).resolve().parent / "results" / "stroke_dependence.md"),
                    help="the table (markdown) to write (default: %(default)s)")
    args = ap.parse_args(argv)
    record = provenance.stamp()
    base = Scene.default()
    started = time.time()
    results = [(s, measure(s, Path(args.out), args.duration))
               for s in (stroke_scene(base, 1e-3 * a) for a in args.amplitudes)]
    text = (f"{args.duration:g} s particle runs (the scene's {base.run.transient:g} s "
            f"transient cut), a0 f0 = {REFERENCE_AMPLITUDE * base.driving.frequency:.4g} m/s fixed; "
            f"{time.time() - started:.0f} s wall\n\n" + table(results) + "\n")
    print(text)
    provenance.write_markdown(args.report, "The LFO against the plate's stroke at fixed a0 f0", text, record)
    print(f"wrote {args.report}")

if __name__ == "__main__":
    main()
