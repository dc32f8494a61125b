"""The LFO of the time-resolved plate's periodic state (issues 7 and 9), beside the particles and the fixed wall.

For each case (a0, f0 at the same a0 f0 = 0.2228 m/s) the plate-frame continuum with the main job's
closures (``plate_frame_model(main_job_model())``: ε_eff(T), an inelastic plate, oscillating
gravity) is iterated to its periodic state (hydro.plate_frame.periodic_state), and its LFO is
measured twice (linear_stability.floquet): Arnoldi on the one-period map (Floquet multipliers)
and a ring-down (velocity kick, stroboscopic z_CM, matrix pencil). Printed and written to
``results/plate_frame_lfo.md``: z_CM (period mean, above the plate's mean position), z_CM at
drive phase 0, f_LFO = Ω/2π, τ = 1/σ of the LFO multiplier μ = exp((−σ + iΩ)/f0), |μ|, the wall
time per simulated second of the period map (median of 3 × 5 periods), and the fixed-wall continuum's LFO
(linear_stability.modes.continuum_modes, main-job model) and the particles' values beside them.
Each configuration (cells, steps per period, θ) is reached by the L-stable θ = 1 map at 64 steps:
on 100 cells from the fixed-wall steady state with the plate ramped up over 10 periods, then (for
other cells) from that state transferred to its grid (hydro.plate_frame.transfer_state), then
its own map from there. ``--study`` adds the default scene at other θ, steps
per period, cells and column heights.

    OMP_NUM_THREADS=1 python benchmarks/plate_frame_lfo.py [--study] [--cache DIR] [--out results/plate_frame_lfo.md]

Periodic states are cached in ``--cache`` (npz per configuration): a rerun resumes from them.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from hydro.grid import PLUG_FINE_CELLS, plug_grid
from hydro.plate_frame import PeriodMap, periodic_state, plate_frame_operator, transfer_state
from hydro.steady import steady
from lfo.errors import SolverError
from lfo.routes import full_model, main_job_model
from lfo.scene import Scene
from linear_stability.floquet import CONVERGED_RESIDUAL, floquet_modes, ring_down
from linear_stability.modes import continuum_modes

PARTICLES = {0.004: (11.77, 0.258, 11.84), 0.002: (11.14, 0.094, 10.34), 0.001: (10.66, 0.053, 9.25)}
"""a0 (m) -> particles' f_LFO (Hz), τ (s), z_CM (mm) at a0 f0 = 0.2228 m/s (60 s runs, results/stroke_dependence.md)."""
CASES = ((0.004, 55.7), (0.001, 222.8))
BASE_CONFIG = {"cells": 100, "steps": 64, "theta": 0.5, "column_height": 0.04, "stretch": 3.0}
REACH = {"cells": 100, "steps": 64, "theta": 1.0}
"""The L-stable map that takes the fixed-wall start (ramped plate) to the periodic state; the
configuration measured starts from its periodic state (transferred to its grid)."""
STUDY = ({"theta": 1.0}, {"theta": 1.0, "steps": 128}, {"theta": 1.0, "steps": 256}, {"steps": 32}, {"steps": 128},
         {"cells": 60}, {"cells": 150}, {"cells": 200}, {"column_height": 0.05}, {"column_height": 0.06},
         {"theta": 1.0, "column_height": 0.05}, {"theta": 1.0, "column_height": 0.06})
COST_REPEATS, COST_PERIODS = 3, 5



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


def closures(label: str):
    """The continuum closures of ``--model``: "main" (the main job's) or "full" (+ contact friction, TC)."""
    return main_job_model() if label == "main" else full_model()


def periodic(scene, label, config, cache: Path, progress: bool):
    """(PeriodMap, PeriodicState, periods of its own map) of ``config``, reached through the REACH map (cached)."""
    def build(c):
        op = plate_frame_operator(scene, closures(label), c["cells"], c["column_height"], c["stretch"])
        return op, PeriodMap(op, c["steps"], theta=c["theta"])

    def solve(c, start, start_op, ramp):
        op, period_map = build(c)
        y0 = None if start is None else (transfer_state(start, start_op, op) if start_op.n_cells != op.n_cells
                                         else start)
        name = (f"{label}_a0{scene.driving.amplitude}_f{scene.driving.frequency}_"
                + "_".join(f"{k}{v}" for k, v in sorted(c.items())))
        state, periods = _cached(cache / f"{name}.npz", op, period_map, y0, ramp, progress)
        return op, period_map, state, periods

    base = {**config, **REACH}
    op, period_map, state, periods = solve(base, None, None, 10)      # from the fixed-wall start, ramped
    if config["cells"] != base["cells"]:                               # the θ = 1 map on the config's grid
        op, period_map, state, periods = solve({**base, "cells": config["cells"]}, state.state, op, 0)
    if config["steps"] != REACH["steps"] or config["theta"] != REACH["theta"]:
        op, period_map, state, periods = solve(config, state.state, op, 0)
    return period_map, state, periods


def cost_per_simulated_second(period_map, y) -> float:
    """Median wall time (s) per simulated second of the period map over COST_REPEATS runs of COST_PERIODS periods."""
    times = []
    for _ in range(COST_REPEATS):
        start = time.perf_counter()
        for _ in range(COST_PERIODS):
            y = period_map(y)
        times.append((time.perf_counter() - start) / (COST_PERIODS * period_map.period))
    return float(np.median(times))


def measure(label, a0, f0, config, cache, progress):
    scene = Scene.default().with_values({"driving.amplitude": a0, "driving.frequency": f0})
    period_map, state, periods = periodic(scene, label, config, cache, progress)
    per_second = cost_per_simulated_second(period_map, state.state)
    floquet = floquet_modes(period_map, state.state, krylov=30)
    ring = ring_down(period_map, state.state, periods=max(60, int(round(0.6 * f0))))
    lfo = floquet.lfo
    others = [m for m in floquet.modes if m.is_oscillatory and m.residual < CONVERGED_RESIDUAL and m is not lfo]
    second = max(others, key=lambda m: m.zcm_weight) if others else None
    return {"a0_mm": 1e3 * a0, "f0": f0, **config, "periods": periods, "converged": state.converged,
            "change": state.change[-1], "z_cm_mm": 1e3 * state.z_cm_mean, "z_strobe_mm": 1e3 * state.strobe_z_cm[-1],
            "f_lfo": lfo.frequency, "tau": lfo.decay_time, "mu_abs": abs(floquet.lfo_multiplier),
            "residual": lfo.residual, "ring_f": ring.lfo.frequency, "ring_tau": ring.lfo.decay_time,
            "second_f": second.frequency if second else np.nan, "second_tau": second.decay_time if second else np.nan,
            "second_weight": second.zcm_weight / lfo.zcm_weight if second else np.nan,
            "wall_per_s": per_second, "repairs": period_map.cost()["vacuum_repairs"],
            "rejected": period_map.cost()["rejected_steps"]}


def fixed_wall(label, a0, f0):
    scene = Scene.default().with_values({"driving.amplitude": a0, "driving.frequency": f0})
    model = closures(label)
    grid = None if label == "main" else plug_grid(scene, PLUG_FINE_CELLS)
    cm = continuum_modes(scene, model, cells=400, steady=steady(scene, model, cells=400, grid=grid))
    return cm.lfo.frequency, cm.lfo.decay_time, 1e3 * cm.steady.operator.z_cm(cm.steady.state)


def row(r) -> str:
    return (f"| {r['a0_mm']:g} mm, {r['f0']:g} Hz | {r['cells']} | {r['steps']} | {r['theta']:g} | "
            f"{1e3 * r['column_height']:g} | {r['z_cm_mm']:.2f} | {r['z_strobe_mm']:.2f} | {r['f_lfo']:.3f} | "
            f"{r['tau']:.4f} | {r['mu_abs']:.4f} | {r['ring_f']:.3f} / {r['ring_tau']:.4f} | "
            f"{r['second_f']:.2f} / {r['second_tau']:.3f} / {r['second_weight']:.2f} | {r['periods']}{'' if r['converged'] else ' (not conv.)'}, "
            f"{r['change']:.0e} | {r['wall_per_s']:.1f} | {r['repairs']} / {r['rejected']} |")


HEADER = ("| case | cells | steps/period | θ | column (mm) | z_CM mean (mm) | z_CM phase 0 (mm) | f_LFO Floquet (Hz) | "
          "τ Floquet (s) | abs(μ) | ring-down f (Hz) / τ (s) | next oscillatory mode f (Hz) / τ (s) / z_CM weight rel. to the LFO's | "
          "periods, last change | wall s per sim. s | repairs / bisections |\n|" + " --- |" * 15)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", action="store_true", help="also the step, grid and column-height study")
    parser.add_argument("--cache", default="out/plate_frame_cache", help="directory of cached periodic states")
    parser.add_argument("--out", help="table file (default results/plate_frame_lfo.md, or plate_frame_lfo_full.md)")
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--model", choices=("main", "full"), default="main",
                        help="closures: the main job's, or full (+ contact friction, TC; measured with θ = 1, "
                             "since θ = 1/2 loses positivity at its plug's edge)")
    parser.add_argument("--steps", type=int, default=None, help="steps per drive period (default 64)")
    args = parser.parse_args(argv)
    base = {**BASE_CONFIG, **({"theta": 1.0} if args.model == "full" else {}),
            **({"steps": args.steps} if args.steps else {})}
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    command = "OMP_NUM_THREADS=1 python benchmarks/plate_frame_lfo.py " + " ".join(argv if argv is not None else sys.argv[1:])
    machine = f"{platform.node()}, {platform.processor() or platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}"
    lines = [f"# Plate-frame continuum ({args.model!r} closures): periodic state and Floquet LFO\n",
             f"Command: `{command}`  ", f"Machine: {machine}\n",
             HEADER]
    results = []
    for a0, f0 in CASES:
        r = measure(args.model, a0, f0, base, cache, not args.quiet)
        results.append(r)
        lines.append(row(r))
        print(lines[-1], flush=True)
    if args.study:
        for change in STUDY:
            config = {**base, **change}
            try:
                lines.append(row(measure(args.model, *CASES[0], config, cache, not args.quiet)))
            except SolverError as exc:
                lines.append(f"| 4 mm, 55.7 Hz | {config['cells']} | {config['steps']} | {config['theta']:g} | "
                             f"{1e3 * config['column_height']:g} | failed: {exc} |")
            print(lines[-1], flush=True)
    lines += ["", f"Beside the particles and the fixed-wall continuum (the same closures, model {args.model!r}, with the "
              "kinetic plate input: steady state and its eigenmode, full column; 400 cells, or the plug grid for 'full'):", "",
              "| case | z_CM (mm) particles / fixed wall / plate frame | f_LFO (Hz) particles / fixed wall / plate frame | "
              "τ (s) particles / fixed wall / plate frame |", "| --- | --- | --- | --- |"]
    for r in results:
        fp, tp, zp = PARTICLES[r["a0_mm"] / 1e3]
        ff, tf, zf = fixed_wall(args.model, r["a0_mm"] / 1e3, r["f0"])
        lines.append(f"| {r['a0_mm']:g} mm, {r['f0']:g} Hz | {zp:.2f} / {zf:.2f} / {r['z_cm_mm']:.2f} | "
                     f"{fp:.2f} / {ff:.2f} / {r['f_lfo']:.2f} | {tp:.3f} / {tf:.3f} / {r['tau']:.3f} |")
        print(lines[-1], flush=True)
    out = args.out or str(Path(__file__).parent / "results" /
                          ("plate_frame_lfo.md" if args.model == "main" else "plate_frame_lfo_full.md"))
    Path(out).write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
