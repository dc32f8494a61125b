"""The LFO of the time-resolved plate's periodic state, beside the particles and the fixed wall.

For each case (F layers; a0, f0) the plate-frame continuum (``plate_frame_model`` of the ``--model``
closures: "main" = the main job's, ε_eff(T), an inelastic plate, oscillating gravity; "full" = + contact
friction and the TC model) is iterated to its periodic state (hydro.plate_frame.periodic_state), and its
LFO is measured twice (linear_stability.floquet): Arnoldi on the one-period map (Floquet multipliers)
and a ring-down (velocity kick, stroboscopic z_CM, matrix pencil). The LFO's band forces are split as
the particles' are, F_b = −γ_b P − k_b δz_CM (linear_stability.mode_forces.floquet_response).

Cases (``--cases``): "stroke" = F = 12 at a0 = 4 and 1 mm (a0 f0 = 0.2228 m/s fixed); "layers" =
F = 8, 12, 16 at the paper's a0 = 4 mm, f0 = 55.7 Hz.

Side-wall friction (``--wall-friction``): a kinetic-form μ_w, or "measured": μ_w such that the
period mean of the continuum's LFO-band wall friction rate (hydro.wall_friction.period_friction_rate_per_mu,
the slip past the walls, at rest in the lab, includes the plate's velocity) equals the particles'
measured γ_walls — a fixed point found by re-solving the periodic state (2–3 solves).

``--refine``: the Floquet modes of the map with twice the steps per period at the same state —
the LFO there, and the largest multiplier of any mode (a multiplier above 1 means the finer map
has no stable period-1 state).

Printed and written to ``results/plate_frame_lfo.md`` (``--model main``) or ``plate_frame_lfo_full.md``:
z_CM (period mean, above the plate's mean position), z_CM at drive phase 0, f_LFO = Ω/2π, τ = 1/σ of
the LFO multiplier μ = exp((−σ + iΩ)/f0), |μ|, the wall time per simulated second of the period map
(median of 3 × 5 periods), and the fixed-wall continuum's LFO (linear_stability.modes.continuum_modes,
same closures) and the particles' values beside them.
Each configuration (cells, steps per period, θ) is reached by the L-stable θ = 1 map at 64 steps:
on 100 cells from the fixed-wall steady state with the plate ramped up over 10 periods, then (for
other cells) from that state transferred to its grid (hydro.plate_frame.transfer_state), then
its own map from there. ``--study`` adds the default scene at other θ, steps
per period, cells and column heights.

    OMP_NUM_THREADS=1 python studies/plate_frame_lfo.py [--model full] [--cases layers] [--wall-friction measured]
        [--refine] [--study] [--cache DIR] [--out studies/results/plate_frame_lfo.md]

Periodic states are cached in ``--cache`` (npz per configuration; default ``out/plate_frame_cache`` of the
repository): a rerun resumes from them.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from hydro.grid import PLUG_FINE_CELLS, plug_grid
from hydro.plate_frame import DEFAULT_RAMP_PERIODS, PeriodMap, periodic_state, plate_frame_operator, transfer_state
from hydro.steady import steady
from hydro.wall_friction import calibrated_wall_friction
from lfo.app.commands.common import wall_friction_choice
from lfo.core import provenance
from lfo.core.errors import SolverError
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from linear_stability.floquet import CONVERGED_RESIDUAL, floquet_modes, ring_down
from linear_stability.mode_forces import floquet_response
from linear_stability.modes import continuum_modes

RESULTS = Path(__file__).resolve().parent / "results"
CACHE = provenance.REPOSITORY / "out" / "plate_frame_cache"
"""Default cache of periodic states (git-ignored ``out/`` of the repository)."""
PARTICLES = {(12, 0.004): (11.77, 0.258, 11.84, 6164, 14.57), (12, 0.002): (11.14, 0.094, 10.34, 5302, 16.5),
             (12, 0.001): (10.66, 0.053, 9.25, 5085, 24.1), (8, 0.004): (9.45, 0.123, 10.82, 4155, 12.39),
             (16, 0.004): (13.24, 0.232, 12.67, 8040, 17.76)}
"""(F, a0 in m) -> the particles' f_LFO (Hz), τ (s), z_CM (mm), k_plate/M (1/s²), γ_walls (1/s): 60 s runs,
results/stroke_dependence.md (F = 12) and results/compare_reference.md (F = 8, 16; τ at F = 16 is the
spectrum fit's 2/η, the autocorrelation giving none)."""
CASES = {"stroke": ((12, 0.004, 55.7), (12, 0.001, 222.8)),
         "layers": ((8, 0.004, 55.7), (12, 0.004, 55.7), (16, 0.004, 55.7))}
BASE_CONFIG = {"cells": 100, "steps": 64, "theta": 0.5, "column_height": 0.04, "stretch": 3.0}
REACH = {"cells": 100, "steps": 64, "theta": 1.0}
"""The L-stable map that takes the fixed-wall start (ramped plate) to the periodic state; the
configuration measured starts from its periodic state (transferred to its grid)."""
STUDY = ({"theta": 1.0}, {"theta": 1.0, "steps": 128}, {"theta": 1.0, "steps": 256}, {"steps": 32}, {"steps": 128},
         {"cells": 60}, {"cells": 150}, {"cells": 200}, {"column_height": 0.05}, {"column_height": 0.06},
         {"theta": 1.0, "column_height": 0.05}, {"theta": 1.0, "column_height": 0.06})
COST_REPEATS, COST_PERIODS = 3, 5


def scene_for(layers: int, a0: float, f0: float) -> Scene:
    return Scene.default().with_values({"grains.layers": layers, "driving.amplitude": a0, "driving.frequency": f0})


def _cached(path: Path, op, period_map, y0, ramp, progress):
    """The periodic state from ``y0`` (None: the fixed-wall start), or from its cache file when there;
    ``periods`` of the result counts the periods of every run that led to it."""
    before = 0
    if path.exists():
        cached = np.load(path)
        y0, ramp, before = cached["y"], 0, int(cached["periods"]) if "periods" in cached else 0
    state = periodic_state(period_map, y0=y0, tolerance=1e-8, max_periods=800, ramp_periods=ramp, progress=progress)
    total = before + state.periods
    np.savez(path, y=state.state, periods=total)
    return state, total


def closures(label: str, wall_friction: float = 0.0):
    """The continuum closures of ``--model``: "main" (the main job's) or "full" (+ contact friction, TC),
    with kinetic-form side-wall friction μ_w = ``wall_friction``."""
    model = ContinuumModel.main_job() if label == "main" else ContinuumModel.full()
    return dataclasses.replace(model, wall_friction=wall_friction, friction_form="kinetic") if wall_friction else model


def periodic(scene, label, wall_friction, config, cache: Path, progress: bool):
    """(PeriodMap, PeriodicState, periods of its own map) of ``config``, reached through the REACH map (cached)."""
    def build(c):
        op = plate_frame_operator(scene, closures(label, wall_friction), c["cells"], c["column_height"], c["stretch"])
        return op, PeriodMap(op, c["steps"], theta=c["theta"])

    def solve(c, start, start_op, ramp):
        op, period_map = build(c)
        y0 = None if start is None else (transfer_state(start, start_op, op) if start_op.n_cells != op.n_cells
                                         else start)
        name = (f"{label}_F{scene.grains.layers}_mu{wall_friction:.5f}_a0{scene.driving.amplitude}_"
                f"f{scene.driving.frequency}_" + "_".join(f"{k}{v}" for k, v in sorted(c.items())))
        state, periods = _cached(cache / f"{name}.npz", op, period_map, y0, ramp, progress)
        return op, period_map, state, periods

    base = {**config, **REACH}
    op, period_map, state, periods = solve(base, None, None, DEFAULT_RAMP_PERIODS)   # the fixed-wall start, ramped
    if config["cells"] != base["cells"]:                               # the θ = 1 map on the config's grid
        op, period_map, state, periods = solve({**base, "cells": config["cells"]}, state.state, op, 0)
    if config["steps"] != REACH["steps"] or config["theta"] != REACH["theta"]:
        op, period_map, state, periods = solve(config, state.state, op, 0)
    return period_map, state, periods


def calibrated(scene, label, gamma_walls, config, cache, progress):
    """(μ_w, PeriodMap, PeriodicState, periods) with the period-mean wall friction rate at the particles'
    γ_walls (1/s): hydro.wall_friction.calibrated_wall_friction over the cached solves of :func:`periodic`."""
    solved = {}

    def solve(mu):
        solved[mu] = periodic(scene, label, mu, config, cache, progress)
        return solved[mu][0], solved[mu][1].state

    mu, _ = calibrated_wall_friction(solve, gamma_walls)
    return (mu, *solved[mu])


def cost_per_simulated_second(period_map, y) -> float:
    """Median wall time (s) per simulated second of the period map over COST_REPEATS runs of COST_PERIODS periods."""
    times = []
    for _ in range(COST_REPEATS):
        start = time.perf_counter()
        for _ in range(COST_PERIODS):
            y = period_map(y)
        times.append((time.perf_counter() - start) / (COST_PERIODS * period_map.period))
    return float(np.median(times))


def refined(period_map, y):
    """The LFO of the map with twice the steps at y, and the largest multiplier (modulus, f in Hz) of any
    mode but the neutral one (μ = 1, the conserved mass)."""
    finer = PeriodMap(period_map.op, 2 * period_map.steps_per_period, theta=period_map.theta)
    floquet = floquet_modes(finer, y, krylov=40)
    f0 = period_map.op.scene.driving.frequency
    others = [mu for mu in floquet.multipliers if abs(mu - 1.0) > 1e-6]
    top = max(others, key=abs)
    return floquet.lfo, abs(top), abs(np.log(top).imag) * f0 / (2 * np.pi)


def measure(label, case, config, cache, progress, wall_friction, refine):
    layers, a0, f0 = case
    scene = scene_for(layers, a0, f0)
    if wall_friction == "measured":
        mu, period_map, state, periods = calibrated(scene, label, PARTICLES[(layers, a0)][4], config, cache, progress)
    else:
        mu = float(wall_friction)
        period_map, state, periods = periodic(scene, label, mu, config, cache, progress)
    per_second = cost_per_simulated_second(period_map, state.state)
    floquet = floquet_modes(period_map, state.state)
    ring = ring_down(period_map, state.state, periods=max(60, int(round(0.6 * f0))))
    lfo = floquet.lfo
    forces = floquet_response(period_map, state.state, lfo)
    others = [m for m in floquet.modes if m.is_oscillatory and m.residual < CONVERGED_RESIDUAL and m is not lfo]
    second = max(others, key=lambda m: m.zcm_weight) if others else None
    result = {"layers": layers, "a0_mm": 1e3 * a0, "f0": f0, **config, "mu_w": mu, "periods": periods,
              "converged": state.converged, "change": state.change[-1], "z_cm_mm": 1e3 * state.z_cm_mean,
              "z_strobe_mm": 1e3 * state.strobe_z_cm[-1], "f_lfo": lfo.frequency, "tau": lfo.decay_time,
              "mu_abs": abs(floquet.lfo_multiplier), "residual": lfo.residual, "ring_f": ring.lfo.frequency,
              "ring_tau": ring.lfo.decay_time, "k_plate": forces.plate[0], "gamma_plate": forces.plate[1],
              "gamma_walls": forces.walls[1], "gamma_lid": forces.lid[1], "newton": forces.newton_residual,
              "second_f": second.frequency if second else np.nan, "second_tau": second.decay_time if second else np.nan,
              "second_weight": second.zcm_weight / lfo.zcm_weight if second else np.nan,
              "wall_per_s": per_second, "repairs": period_map.cost()["vacuum_repairs"],
              "rejected": period_map.cost()["rejected_steps"]}
    if refine:
        fine_lfo, top, top_f = refined(period_map, state.state)
        result.update(fine_f=fine_lfo.frequency, fine_tau=fine_lfo.decay_time, top_mu=top, top_f=top_f)
    return result


def fixed_wall(label, case):
    """(f_LFO, τ, z_CM in mm) of the fixed-wall continuum with the same closures (no side-wall friction), or
    None when it has no steady state."""
    scene = scene_for(*case)
    model = closures(label)
    grid = None if label == "main" else plug_grid(scene, PLUG_FINE_CELLS)
    try:
        cm = continuum_modes(scene, model, steady=steady(scene, model, cells=400, grid=grid))
    except SolverError:
        return None
    return cm.lfo.frequency, cm.lfo.decay_time, 1e3 * cm.steady.z_cm


def case_label(r) -> str:
    return f"F = {r['layers']}, {r['a0_mm']:g} mm, {r['f0']:g} Hz"


def row(r) -> str:
    return (f"| {case_label(r)} | {r['cells']} | {r['steps']} | {r['theta']:g} | "
            f"{1e3 * r['column_height']:g} | {r['mu_w']:.4f} | {r['z_cm_mm']:.2f} | {r['z_strobe_mm']:.2f} | "
            f"{r['f_lfo']:.3f} | {r['tau']:.4f} | {r['mu_abs']:.4f} | {r['ring_f']:.3f} / {r['ring_tau']:.4f} | "
            f"{r['k_plate']:.0f} / {r['gamma_plate']:.2f} / {r['gamma_walls']:.2f} / {r['gamma_lid']:.2f} ({r['newton']:.1%}) | "
            f"{r['second_f']:.2f} / {r['second_tau']:.3f} / {r['second_weight']:.2f} | "
            f"{r['periods']}{'' if r['converged'] else ' (not conv.)'}, {r['change']:.0e} | {r['wall_per_s']:.1f} | "
            f"{r['repairs']} / {r['rejected']} |"
            + (f" {r['fine_f']:.3f} / {r['fine_tau']:.4f} / {r['top_mu']:.3f} at {r['top_f']:.2f} Hz |" if "fine_f" in r else ""))


def header(refine: bool) -> str:
    names = ["case", "cells", "steps/period", "θ", "column (mm)", "μ_w", "z_CM mean (mm)", "z_CM phase 0 (mm)",
             "f_LFO Floquet (Hz)", "τ Floquet (s)", "abs(μ)", "ring-down f (Hz) / τ (s)",
             "LFO band forces: k_plate/M (1/s²) / γ_plate / γ_walls / γ_lid (1/s) (Newton residual)",
             "next oscillatory mode f (Hz) / τ (s) / z_CM weight rel. to the LFO's", "periods, last change",
             "wall s per sim. s", "repairs / bisections"]
    if refine:
        names.append("twice the steps, same state: f_LFO (Hz) / τ (s) / largest abs(μ) of any mode at its f")
    return "| " + " | ".join(names) + " |\n|" + " --- |" * len(names)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", action="store_true", help="also the step, grid and column-height study")
    parser.add_argument("--cache", default=str(CACHE), help="directory of cached periodic states (default: %(default)s)")
    parser.add_argument("--out", help="table file (default results/plate_frame_lfo.md, or plate_frame_lfo_full.md)")
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--model", choices=("main", "full"), default="main",
                        help="closures: the main job's, or full (+ contact friction, TC; measured with θ = 1, "
                             "since θ = 1/2 loses positivity at its plug's edge)")
    parser.add_argument("--cases", choices=tuple(CASES), default="stroke", help="which scenes (module docstring)")
    parser.add_argument("--wall-friction", default="0", help="kinetic-form μ_w >= 0, or 'measured' (module docstring)")
    parser.add_argument("--refine", action="store_true", help="also the Floquet modes at twice the steps per period")
    parser.add_argument("--steps", type=int, default=None, help="steps per drive period (default 64)")
    args = parser.parse_args(argv)
    wall_friction = wall_friction_choice(args)          # a number >= 0 or "measured" (UserError otherwise)
    base = {**BASE_CONFIG, **({"theta": 1.0} if args.model == "full" else {}),
            **({"steps": args.steps} if args.steps else {})}
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    record = provenance.stamp()                        # the machine's load before the run
    lines = [header(args.refine)]
    results = []
    for case in CASES[args.cases]:
        r = measure(args.model, case, base, cache, not args.quiet, wall_friction, args.refine)
        results.append(r)
        lines.append(row(r))
        print(lines[-1], flush=True)
    if args.study:
        case = CASES["stroke"][0]
        for change in STUDY:
            config = {**base, **change}
            try:
                lines.append(row(measure(args.model, case, config, cache, not args.quiet, wall_friction, False)))
            except SolverError as exc:
                lines.append(f"| F = {case[0]}, {1e3 * case[1]:g} mm, {case[2]:g} Hz | {config['cells']} | {config['steps']} | "
                             f"{config['theta']:g} | {1e3 * config['column_height']:g} | failed: {exc} |")
            print(lines[-1], flush=True)
    lines += ["", f"Beside the particles and the fixed-wall continuum (the same closures, model {args.model!r}, with the "
              "kinetic plate input and no wall friction: steady state and its eigenmode, full column; 400 cells, or the "
              "plug grid for 'full'). The particles' LFO decays at 2/τ while their walls alone remove γ_walls, so their "
              "plate with its gas removes 2/τ − γ_walls (< 0: it feeds the LFO); the continuum's is γ_plate (+ γ_lid):",
              "",
              "| case | z_CM (mm) particles / fixed wall / plate frame | f_LFO (Hz) particles / fixed wall / plate frame | "
              "τ (s) particles / fixed wall / plate frame | k_plate/M (1/s²) particles / plate frame | "
              "plate + gas (1/s) particles 2/τ − γ_walls / plate frame γ_plate + γ_lid |", "| --- | --- | --- | --- | --- | --- |"]
    for r in results:
        case = (r["layers"], r["a0_mm"] / 1e3, r["f0"])
        fp, tp, zp, kp, gp = PARTICLES[case[:2]]
        fixed = fixed_wall(args.model, case)
        ff, tf, zf = (f"{v:.{d}f}" for v, d in zip(fixed, (2, 3, 2))) if fixed else ("no steady state",) * 3
        lines.append(f"| {case_label(r)} | {zp:.2f} / {zf} / {r['z_cm_mm']:.2f} | {fp:.2f} / {ff} / {r['f_lfo']:.2f} | "
                     f"{tp:.3f} / {tf} / {r['tau']:.3f} | {kp:.0f} / {r['k_plate']:.0f} | "
                     f"{2 / tp - gp:+.1f} / {r['gamma_plate'] + r['gamma_lid']:+.1f} |")
        print(lines[-1], flush=True)
    out = args.out or str(RESULTS / ("plate_frame_lfo.md" if args.model == "main" else "plate_frame_lfo_full.md"))
    provenance.write_markdown(out, f"Plate-frame continuum ({args.model!r} closures): periodic state and Floquet LFO",
                              "\n".join(lines), record)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
