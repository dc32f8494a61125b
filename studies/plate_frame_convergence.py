"""The moving-plate base state converged in steps per period and in cells: is the finer map's growing mode real?

``studies/plate_frame_lfo.py --refine`` measured the Floquet multipliers of the map with twice the steps
per period *at the 64-step map's periodic state* and found, at F = 12 and 16, a multiplier above 1 at the
plug's upper edge. That state is not a fixed point of the finer map, so the measurement mixes two
things: the finer map's own periodic state, and its stability. Here every map (cells × steps per period,
θ = 1, the scene's default closures: moving plate, ε_eff(T), contact friction, TC, side walls at rest in
the lab with the μ_w calibrated on the particles' γ_walls under each contact law, ``--laws``) is iterated to
*its own* periodic state (:func:`hydro.plate_frame.periodic_state`, started from the nearest coarser
state, :func:`hydro.plate_frame.transfer_state` between grids), and its Floquet multipliers are measured
there (:func:`linear_stability.floquet.floquet_modes`, 40 Arnoldi steps). Per map the page gives:

- whether a period-1 state was reached (the change per period < ``--tolerance``), after how many periods;
- (no period-1 state) the peak-to-peak and the frequency of the oscillation of the stroboscopic z_CM
  that the map settles into instead, over its last 100 periods;
- the leading multiplier of any mode but the neutral one (μ = 1, the conserved mass), its frequency,
  where its density perturbation peaks (z of max |δn| Δz) against the plug's upper edge (the height
  above the density maximum where n falls to half of it), and its Ritz residual;
- the LFO: f_LFO = Ω/2π, τ = 1/σ, |μ_LFO|, and the period-mean z_CM (above the plate's mean position);
- the positivity control's work (bisected steps, vacuum repairs) over the whole run.

Plus, for comparison with the earlier measurement, the multipliers of the twice-finer map at the
64-step state (the ``--refine`` column of ``plate_frame_lfo_full.md``).

    OMP_NUM_THREADS=1 python studies/plate_frame_convergence.py [--layers 12 16] [--cells 50 100 200]
        [--steps 64 128 256] [--cache DIR] [--out studies/results/plate_frame_convergence.md]

States are cached per map in ``--cache`` (npz; default ``out/plate_frame_cache/convergence``): a rerun
resumes from them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from hydro.model import ContinuumModel
from hydro.plate_frame import DEFAULT_RAMP_PERIODS, PeriodMap, periodic_state, plate_frame_operator, transfer_state
from lfo.core import provenance
from lfo.core.errors import SolverError
from lfo.core.scene import Scene
from linear_stability.floquet import floquet_modes

RESULTS = Path(__file__).resolve().parent / "results"
CACHE = provenance.REPOSITORY / "out" / "plate_frame_cache" / "convergence"
WALL_FRICTION = {"cited": {8: 0.04537, 12: 0.04866, 16: 0.05474},
                 "power-floor-0.5": {8: 0.0500, 12: 0.0528, 16: 0.0593}}
"""μ_w of the moving plate calibrated on the particles' γ_walls (a0 = 4 mm, f0 = 55.7 Hz) under the scene's
cited contact law (``studies/results/compare_reference.md``) and the earlier ``power-floor-0.5``
(``plate_frame_lfo_full.md``, where the finer map's growing mode was seen)."""
COLUMN, STRETCH, KRYLOV = 0.04, 3.0, 40
LAST = 100
"""Periods of the stroboscopic z_CM kept to describe a map that reaches no period-1 state."""
NEUTRAL = 1e-6


def scene_for(layers: int, law: str) -> Scene:
    values = {"grains.layers": layers}
    if law != "cited":
        values.update({"contacts.particle.restitution": law, "contacts.wall.restitution": law})
    return Scene.default().with_values(values)


def map_for(layers: int, law: str, cells: int, steps: int) -> PeriodMap:
    """The θ = 1 period map of the scene's default closures with the calibrated μ_w (kinetic form)."""
    scene = scene_for(layers, law)
    model = dataclasses.replace(ContinuumModel.from_scene(scene), wall_friction=WALL_FRICTION[law][layers],
                                friction_form="kinetic")
    return PeriodMap(plate_frame_operator(scene, model, cells, COLUMN, STRETCH), steps, theta=1.0)


def reach(period_map, start, start_op, path: Path, tolerance: float, max_periods: int, progress: bool):
    """(state, converged, periods, last change, cost, strobe z_CM of the last periods in m) of ``period_map``'s
    periodic state, cached in ``path``."""
    if path.exists():
        c = np.load(path)
        return c["y"], bool(c["converged"]), int(c["periods"]), float(c["change"]), {
            "rejected_steps": int(c["rejected"]), "vacuum_repairs": int(c["repairs"])}, c["strobe"]
    op = period_map.op
    if start is None:
        y0, ramp = None, DEFAULT_RAMP_PERIODS
    else:
        y0, ramp = (start if start_op.n_cells == op.n_cells else transfer_state(start, start_op, op)), 0
    st = periodic_state(period_map, y0=y0, tolerance=tolerance, max_periods=max_periods, ramp_periods=ramp,
                        progress=progress)
    cost = period_map.cost()
    strobe = st.strobe_z_cm[-LAST:]
    np.savez(path, y=st.state, converged=st.converged, periods=st.periods, change=st.change[-1],
             rejected=cost["rejected_steps"], repairs=cost["vacuum_repairs"], strobe=strobe)
    return st.state, st.converged, st.periods, float(st.change[-1]), cost, strobe


def limit_cycle(strobe: np.ndarray, f0: float) -> tuple[float, float]:
    """(peak-to-peak of the stroboscopic z_CM in m, its dominant frequency in Hz, aliased into [0, f0/2])."""
    x = strobe - strobe.mean()
    power = np.abs(np.fft.rfft(x * np.hanning(x.size))) ** 2
    return float(np.ptp(strobe)), float(np.fft.rfftfreq(x.size, 1.0 / f0)[1 + int(np.argmax(power[1:]))])


def plug_edge(op, y) -> float:
    """Height (m) above the density maximum where n falls to half of it."""
    n = y[op.n_slice]
    i = int(np.argmax(n))
    above = np.nonzero(n[i:] < 0.5 * n[i])[0]
    return float(op.grid.centres[i + above[0]]) if above.size else float("nan")


def leading(floquet, op):
    """(μ, f in Hz, z of max |δn| Δz in m, residual, z_CM weight rel. to the LFO's) of the largest non-neutral
    multiplier."""
    f0 = floquet.frequency
    keep = [j for j, mu in enumerate(floquet.multipliers) if abs(mu - 1.0) > NEUTRAL]
    j = max(keep, key=lambda k: abs(floquet.multipliers[k]))
    mu = complex(floquet.multipliers[j])
    lam = f0 * np.log(mu if mu.imag >= 0 else np.conj(mu))
    mode = min(floquet.modes, key=lambda m: abs(m.eigenvalue - lam))
    dn = np.abs(mode.vector[op.n_slice]) * op.grid.widths
    return (mu, abs(lam.imag) / (2 * np.pi), float(op.grid.centres[int(np.argmax(dn))]),
            float(floquet.residuals[j]), mode.zcm_weight / floquet.lfo.zcm_weight)


def measure(period_map, y, converged, periods, change, cost, strobe) -> dict:
    """The row of one map: its Floquet modes at its periodic state, or (no period-1 state) the oscillation
    that it settles into instead."""
    op = period_map.op
    out = {"cells": op.n_cells, "steps": period_map.steps_per_period, "converged": converged, "periods": periods,
           "change": change, "edge": plug_edge(op, y), "rejected_steps": cost["rejected_steps"],
           "vacuum_repairs": cost["vacuum_repairs"]}
    if not converged:
        ptp, f = limit_cycle(strobe, op.scene.driving.frequency)
        return {**out, "ptp": ptp, "f_cycle": f, "z_cm": float(np.mean(period_map.cycle(y)[1]))}
    z_cycle = period_map.cycle(y)[1]
    floquet = floquet_modes(period_map, y, krylov=KRYLOV)
    mu, f, z, res, weight = leading(floquet, op)
    lfo = floquet.lfo
    return {**out, "mu_top": abs(mu), "f_top": f, "z_top": z, "res_top": res, "w_top": weight,
            "f_lfo": lfo.frequency, "tau": lfo.decay_time, "mu_lfo": abs(floquet.lfo_multiplier),
            "z_cm": float(np.mean(z_cycle))}


def measured(period_map, got, path: Path) -> dict:
    """:func:`measure` of a reached state, cached in ``path`` (JSON)."""
    if path.exists():
        return json.loads(path.read_text())
    r = measure(period_map, *got)
    path.write_text(json.dumps(r))
    return r


def finer_at_coarse(coarse_map, y, path: Path) -> str:
    """The cells of the twice-finer map's row at the coarse map's periodic state y (cached as text in ``path``)."""
    if path.exists():
        return path.read_text()
    fl = floquet_modes(PeriodMap(coarse_map.op, 2 * coarse_map.steps_per_period), y, krylov=KRYLOV)
    mu, f, z, res, _ = leading(fl, coarse_map.op)
    text = (f"{abs(mu):.4f} at {f:.2f} Hz (res. {res:.0e}) | {1e3 * z:.1f} | "
            f"{fl.lfo.frequency:.3f} / {fl.lfo.decay_time:.4f}")
    path.write_text(text)
    return text


def row(law, layers, r) -> str:
    if not r["converged"]:
        return (f"| {law} | {layers} | {r['cells']} | {r['steps']} | none in {r['periods']} periods (change "
                f"{r['change']:.0e} per period): z_CM at phase 0 oscillates by {1e3 * r['ptp']:.3f} mm peak to peak "
                f"at {r['f_cycle']:.2f} Hz (last {LAST} periods) | — / {1e3 * r['edge']:.1f} | — | — | — | "
                f"{1e3 * r['z_cm']:.3f} (last period) | {r['rejected_steps']} / {r['vacuum_repairs']} |")
    state = f"{r['periods']}"
    return (f"| {law} | {layers} | {r['cells']} | {r['steps']} | {state} | {r['mu_top']:.4f} at {r['f_top']:.2f} Hz "
            f"(res. {r['res_top']:.0e}, weight {r['w_top']:.2f}) | {1e3 * r['z_top']:.1f} / {1e3 * r['edge']:.1f} | "
            f"{r['f_lfo']:.3f} | {r['tau']:.4f} | {r['mu_lfo']:.4f} | {1e3 * r['z_cm']:.3f} | "
            f"{r['rejected_steps']} / {r['vacuum_repairs']} |")


HEADER = ("| contact law | F | cells | steps/period | periods to the periodic state | leading non-neutral abs(μ) at f "
          "(Ritz residual, z_CM weight rel. to the LFO's) | its max abs(δn)Δz at z (mm) / plug's upper edge (mm) | "
          "f_LFO = Ω/2π (Hz) | τ (s) | abs(μ_LFO) | z_CM mean (mm) | bisections / vacuum repairs |\n"
          "|" + " --- |" * 12)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layers", type=int, nargs="+", default=[12, 16], choices=(8, 12, 16))
    parser.add_argument("--laws", nargs="+", default=["cited", "power-floor-0.5"], choices=sorted(WALL_FRICTION),
                        help="contact laws: the scene's cited one, or the earlier power-floor-0.5")
    parser.add_argument("--cells", type=int, nargs="+", default=[100, 200, 50])
    parser.add_argument("--steps", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--tolerance", type=float, default=1e-7)
    parser.add_argument("--max-periods", type=int, default=250)
    parser.add_argument("--cache", default=str(CACHE))
    parser.add_argument("--out", default=str(RESULTS / "plate_frame_convergence.md"))
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--cached-only", action="store_true",
                        help="write the page from the cached states only (a map not yet reached: 'not run')")
    args = parser.parse_args(argv)
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    record = provenance.stamp()
    lines, refine = [HEADER], []
    for law, layers in ((law, layers) for law in args.laws for layers in args.layers):
        mu_w = WALL_FRICTION[law][layers]
        name = lambda c, s: cache / f"{law}_F{layers}_mu{mu_w}_cells{c}_steps{s}.npz"  # noqa: E731
        base_map = map_for(layers, law, 100, 64)
        if args.cached_only and not name(100, 64).exists():
            continue
        base = reach(base_map, None, None, name(100, 64), args.tolerance, args.max_periods, not args.quiet)
        refine.append(f"| {law} | {layers} | " + finer_at_coarse(base_map, base[0], name(100, 128).with_suffix(".refine"))
                      + " |")
        print(refine[-1], flush=True)
        for cells in args.cells:
            prev, prev_op = base[0], base_map.op
            for steps in sorted(args.steps):
                pm = map_for(layers, law, cells, steps)
                if args.cached_only and not name(cells, steps).exists():
                    lines.append(f"| {law} | {layers} | {cells} | {steps} | not run |" + " |" * 7)
                    continue
                try:
                    got = reach(pm, prev, prev_op, name(cells, steps), args.tolerance, args.max_periods,
                                not args.quiet)
                except SolverError as exc:
                    lines.append(f"| {law} | {layers} | {cells} | {steps} | lost positivity: {exc} |" + " |" * 7)
                else:
                    lines.append(row(law, layers, measured(pm, got, name(cells, steps).with_suffix(".json"))))
                    prev, prev_op = got[0], pm.op
                print(lines[-1], flush=True)
    text = "\n".join(lines + [
        "", "The twice-finer map (128 steps) at the 64-step, 100-cell periodic state (the earlier `--refine` "
        "measurement; not a fixed point of that map):", "",
        "| contact law | F | leading non-neutral abs(μ) at f | its max abs(δn)Δz at z (mm) | f_LFO (Hz) / τ (s) |",
        "| --- | --- | --- | --- | --- |", *refine])
    provenance.write_markdown(args.out, "The moving-plate base state converged in steps per period and cells", text,
                              record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
