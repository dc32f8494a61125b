"""The two-temperature gas against the particles: the fixed plate's comparison per run, T_z/T_xy next to the plate,
and the moving plate's attempt.

For each particle run (``--runs``, with snapshots; one per F, the scene's cited contact law) the page lists the
fixed plate's comparison (``lfo compare --run RUN --plate fixed --wall-friction measured [--gas two-temperature]``:
full closures on the plug grid, μ_w calibrated on the run's γ_walls for each gas) for the one- and the
two-temperature gas: z_CM, f_LFO, τ, the gas spring k_plate/M, the plate's energy flux and the plate-and-gas
damping term 2/τ − γ_walls; then the particles' measured T_z/T_xy(z) beside the two-temperature steady state's.
With ``--moving-plate`` it also iterates the two-temperature moving plate (full closures, μ_w = ``--mu-w``)
from the one-temperature periodic state of the first run's scene and records how far it gets, and then takes
the Navier–Stokes kinetic viscosity away gradually (``ContinuumModel.kinetic_viscosity_blend`` from 1 to 0):
the periodic state, Floquet LFO and band forces at each share reached.

No constant of the new model is calibrated. Writes studies/results/two_temperature_gas.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from lfo.app.compare import run_scene, scene_comparison
from lfo.core import provenance
from lfo.core.errors import SolverError

HEIGHTS_MM = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)
GASES = ("one-temperature", "two-temperature")


def fixed_plate_scene(run_path: str, gas: str):
    """The run's scene with the fixed plate, μ_w calibrated on the run, and ``gas`` (as ``lfo compare`` builds it)."""
    scene = run_scene(run_path)
    raw = scene.to_dict()
    raw.setdefault("continuum", {}).update(plate="fixed", wall_friction="measured", calibration_run=run_path, gas=gas)
    return type(scene).from_dict(raw)


def ratio_at(z, T_z, T_xy):
    """T_z/T_xy interpolated at HEIGHTS_MM."""
    return [float(np.interp(1e-3 * h, z, T_z / T_xy)) for h in HEIGHTS_MM]


def _value(result, key, side):
    v = getattr(result.row(key), side)
    return float("nan") if v is None else float(v)


def comparison_rows(run_path: str):
    """Table rows and the T_z/T_xy rows of one run, for both gases."""
    rows, ratios, particles_done = [], [], False
    for gas in GASES:
        began = time.perf_counter()
        scene = fixed_plate_scene(run_path, gas)
        try:
            res = scene_comparison(run_path, scene)
        except SolverError as exc:
            rows.append(f"| F = {scene.layers:g} | {gas} | **fails**: {exc} | | | | | | |")
            print(rows[-1], flush=True)
            continue
        walls = _value(res, "wall_friction_rate", "particles")
        if not particles_done:
            particles_done = True
            tau_p = _value(res, "tau", "particles")
            rows.insert(0, f"| F = {scene.layers:g} | particles | {_value(res, 'z_cm', 'particles'):.2f} | "
                        f"{_value(res, 'f_lfo', 'particles'):.2f} | {tau_p:.3f} | "
                        f"{_value(res, 'plate_stiffness', 'particles'):.0f} | {_value(res, 'plate_flux', 'particles'):.0f} | "
                        f"{2.0 / tau_p - walls:+.1f} | |")
            pr = res.particle_profiles
            ratios.insert(0, f"| F = {scene.layers:g} | particles ({pr.snapshots} snapshots) | "
                          + " | ".join(f"{r:.2f}" for r in ratio_at(pr.z, pr.temperature_z, pr.temperature_xy)) + " |")
        tau_c = _value(res, "tau", "continuum")
        rel = {k: res.row(k).relative_difference for k in ("z_cm", "f_lfo", "tau")}
        rows.append(f"| | {gas} | {_value(res, 'z_cm', 'continuum'):.2f} ({100 * rel['z_cm']:+.0f} %) | "
                    f"{_value(res, 'f_lfo', 'continuum'):.2f} ({100 * rel['f_lfo']:+.0f} %) | "
                    f"{tau_c:.3f} ({100 * rel['tau']:+.0f} %) | {_value(res, 'plate_stiffness', 'continuum'):.0f} | "
                    f"{_value(res, 'plate_flux', 'continuum'):.0f} | "
                    f"{2.0 / tau_c - _value(res, 'wall_friction_rate', 'continuum'):+.1f} | {time.perf_counter() - began:.0f} |")
        if gas == GASES[1]:
            st = res.continuum_state
            T_z = st.operator.vertical_temperature(st.state)
            ratios.append("| | two-temperature steady state | "
                          + " | ".join(f"{r:.2f}" for r in ratio_at(st.z, T_z, 0.5 * (3.0 * st.T - T_z))) + " |")
        print(rows[-1], flush=True)
    return rows, ratios


def moving_plate_attempt(run_path: str, mu_w: float) -> list[str]:
    """The two-temperature moving plate iterated from the one-temperature periodic state (full closures, fixed μ_w)."""
    from hydro.model import ContinuumModel
    from hydro.plate_frame import PeriodMap, periodic_state, plate_frame_operator, transfer_state

    scene = run_scene(run_path)
    base = dataclasses.replace(ContinuumModel.full(), wall_friction=mu_w, friction_form="kinetic")
    op1 = plate_frame_operator(scene, base, 100, 0.04, 3.0)
    one = periodic_state(PeriodMap(op1, 64), progress=False)
    out = [f"- one temperature: periodic state after {one.periods} periods (converged {one.converged}), "
           f"z_CM {1e3 * one.z_cm_mean:.2f} mm"]
    variants = (("two temperatures", {}), ("two temperatures + free-streaming bound", {"heat_flux_limit": True}),
                ("two temperatures + bound, no μ term", {"heat_flux_limit": True, "mu_term": False}))
    for label, options in variants:
        op2 = plate_frame_operator(scene, dataclasses.replace(base, two_temperature=True, **options), 100, 0.04, 3.0)
        period_map = PeriodMap(op2, 64)
        try:
            two = periodic_state(period_map, y0=transfer_state(one.state, op1, op2), ramp_periods=0, progress=False)
            out.append(f"- {label}: periodic state after {two.periods} periods (converged {two.converged}), "
                       f"z_CM {1e3 * two.z_cm_mean:.2f} mm")
        except SolverError as exc:
            out.append(f"- {label}: **fails** after {period_map.periods} periods: {exc}")
        print(out[-1], flush=True)
    return out


BLENDS = (0.5, 0.25, 0.1, 0.0)
"""Shares of the Navier-Stokes kinetic viscosity kept on top of the anisotropy, lowered in this order."""
BLEND_RAMP_PERIODS = 10
"""Periods over which the share is lowered linearly from one value to the next (a start-up homotopy)."""


def kinetic_viscosity_blend(run_path: str, mu_w: float) -> list[str]:
    """The two-temperature moving plate as the NS kinetic viscosity it no longer needs is taken away: from the
    one-temperature periodic state, ``kinetic_viscosity_blend`` lowered through BLENDS (each reached over
    BLEND_RAMP_PERIODS periods), the periodic state, Floquet LFO and band forces at each, or the failure."""
    from hydro.fv_operator import P_KINETIC_VISC
    from hydro.model import ContinuumModel
    from hydro.plate_frame import PeriodMap, periodic_state, plate_frame_operator, transfer_state
    from linear_stability.floquet import floquet_modes
    from linear_stability.mode_forces import floquet_response

    scene = run_scene(run_path)
    base = dataclasses.replace(ContinuumModel.full(), wall_friction=mu_w, friction_form="kinetic")

    def lfo_row(label, period_map, state, began):
        fm = floquet_modes(period_map, state.state)
        forces = floquet_response(period_map, state.state, fm.lfo)
        lfo = fm.lfo
        return (f"| {label} | {1e3 * state.z_cm_mean:.2f} | {lfo.frequency:.3f} | {lfo.decay_time:.4f} | "
                f"{forces.plate[0]:.0f} | {forces.plate[1] + forces.lid[1]:+.1f} | {forces.walls[1]:.1f} | "
                f"{state.periods}{'' if state.converged else ' (not conv.)'} | {time.perf_counter() - began:.0f} |")

    out = ["| gas | z_CM (mm) | f_LFO ring-down Ω/2π (Hz) | τ (s) | k_plate/M (1/s²) | γ_plate + γ_lid (1/s) | "
           "γ_walls (1/s) | periods | wall s |", "|---|---|---|---|---|---|---|---|---|"]
    began = time.perf_counter()
    op1 = plate_frame_operator(scene, base, 100, 0.04, 3.0)
    map1 = PeriodMap(op1, 64)
    one = periodic_state(map1, progress=False)
    out.append(lfo_row("one temperature", map1, one, began))
    print(out[-1], flush=True)
    op2 = plate_frame_operator(scene, dataclasses.replace(base, two_temperature=True, kinetic_viscosity_blend=1.0),
                               100, 0.04, 3.0)
    period_map = PeriodMap(op2, 64)
    y, blend = transfer_state(one.state, op1, op2), 1.0
    for target in BLENDS:
        began = time.perf_counter()
        try:
            for k in range(BLEND_RAMP_PERIODS):
                op2.params[P_KINETIC_VISC] = blend + (target - blend) * (k + 1) / BLEND_RAMP_PERIODS
                y = period_map(y)
            blend = target
            state = periodic_state(period_map, y0=y, ramp_periods=0, progress=False)
            y = state.state
            out.append(lfo_row(f"two temperatures + {target:g} × NS kinetic viscosity", period_map, state, began))
        except SolverError as exc:
            out.append(f"| two temperatures + {target:g} × NS kinetic viscosity | **fails** "
                       f"(share {op2.params[P_KINETIC_VISC]:.3g}): {exc} | | | | | | | |")
            print(out[-1], flush=True)
            break
        print(out[-1], flush=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", nargs="+", required=True, help="particle run files (with snapshots), one per F")
    parser.add_argument("--moving-plate", action="store_true", help="also try the two-temperature moving plate")
    parser.add_argument("--only-moving-plate", action="store_true", help="skip the fixed plate's comparisons")
    parser.add_argument("--mu-w", type=float, default=0.0487, help="moving plate: kinetic-form μ_w, held fixed")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "two_temperature_gas.md"))
    args = parser.parse_args(argv)
    record = provenance.stamp()
    table = ["## Fixed plate (full closures, plug grid, μ_w calibrated on each run's γ_walls)\n",
             "| scene | gas | z_CM (mm) | f_LFO (Hz) | τ (s) | k_plate/M (1/s²) | plate flux (W/m²) | "
             "plate + gas 2/τ − γ_walls (1/s) | wall s |", "|---|---|---|---|---|---|---|---|---|"]
    ratios = ["\n## T_z/T_xy above the plate (particles: the plate's mean frame, time average; continuum: steady state)\n",
              "| scene | | " + " | ".join(f"{h:g} mm" for h in HEIGHTS_MM) + " |", "|---|---|" + "---|" * len(HEIGHTS_MM)]
    for run_path in ([] if args.only_moving_plate else args.runs):
        rows, rat = comparison_rows(run_path)
        table += rows
        ratios += rat
    lines = [f"Runs: {', '.join(args.runs)}.\n"] + ([] if args.only_moving_plate else table + ratios)
    if args.moving_plate:
        lines += [f"\n## Moving plate ({args.runs[0]}'s scene; full closures, μ_w = {args.mu_w:g}; 100 cells, 40 mm, "
                  "θ = 1, 64 steps per period)\n"] + moving_plate_attempt(args.runs[0], args.mu_w)
        lines += ["\n### Taking the Navier-Stokes kinetic viscosity away (``kinetic_viscosity_blend``)\n"]
        lines += kinetic_viscosity_blend(args.runs[0], args.mu_w)
    provenance.write_markdown(args.out, "The two-temperature gas against the particles", "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
