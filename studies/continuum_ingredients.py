"""How the continuum's steady z_CM and its LFO eigenmode (f_LFO, τ) move as
each ingredient is switched on in turn, beside the particles' values.

Ingredients (cumulative, :class:`hydro.model.ContinuumModel` options):
  baseline        constant e = e_w = 0.93 (the law's nominal value), small-amplitude flux wall J,
                  side-wall losses on, no wall friction  (= ContinuumModel(), the project default)
  +eps_eff        inelasticity = "effective": ε_eff(T) of the scene's laws (pairs, walls, plate)
  +kinetic plate  bottom = "kinetic": the plate's phase-averaged first-impact flux at any
                  a0 ω0 / √(T_w/m) (hydro.physics.plate_input) instead of its small-speed limit J
  +contact friction  contact_friction = True: the tangential (Coulomb μ, β0) loss of the Walton rule
                  at the rotational temperature of its own balance (hydro.physics.frictional_inelasticity)
  +TC             tc_model = True: sinks × the TC model's Poisson inelastic share (hydro.physics.tc_model)
  +wall friction  wall_friction = μ of contacts.wall (0.08), friction_form = "kinetic" (momentum)

and, from "+TC", a plate calibrated on the particles' measured plate energy flux (steady data,
particles_reference.md, particles.fluxes): ``plate_contact_factor`` c found by a secant
iteration in ln c until the steady plate flux equals the particles' (within 0.2 %), c named in
the row; and one check of the plate law: a thermal plate held at the "+TC" row's own plate
temperature (a constant calibrated on that steady state, not on the LFO) — a plate whose input
answers infinitely stiffly to T_w — to see whether the plate law's sensitivity sets f_LFO.

With contact friction the plug's upper edge gets a barometric length T/(m g) of a few µm, which
800 stretched cells do not resolve (Newton fails at s ≈ 0.6 of the inelasticities, at s ≈ 0.76 on
1600 stretched cells, s ≈ 0.83 on 33 µm cells): those rows use the plug grid (``--fine-cells`` cells
of equal width below ``--fine-top``, then ``hydro.grid.PLUG_TOP_CELLS`` geometrically growing ones); on it the
"+kinetic plate" row is recomputed as a check that the grid does not move the others.

Then, to see which remaining ingredient could limit f_LFO, one option at a time changed from
"+kinetic plate" (not cumulative): no μ term (−μ ∂_z n), MFIX's μ* variant, Carnahan–Starling χ
everywhere (no divergence at φ_c = 0.64), no side-wall losses.

For the default scene (F = 12) and F = 8, F = 16 at the same a0, f0. Steady state on
``--cells`` stretched cells (hydro.steady.steady), modes by linear_stability.modes.continuum_modes.
τ = 1/σ (σ the decay rate of the LFO eigenvalue), f_LFO = Im λ / 2π.

``--particle-runs F8.h5 F12.h5 ...`` (particle run files with snapshots) adds a second table: where
the energy goes — the continuum's sinks (bulk + side walls, "+ TC model" options) integrated over
0–4 mm, 4–8 mm and above 8 mm, on the continuum's own steady state and on the particles'
measured φ(z), T(z) (particles.profiles; bins of the plate's mean frame, z ≥ 0), with the share
of the grains in each band. No fitted constant: the same closures judged on the particles' state.

Each finished row is stored, with the commit that computed it, in
studies/results/continuum_ingredients.json, so an interrupted run resumes where it stopped
(``--fresh`` starts over; the page names the commits its rows come from). Output: stdout and
studies/results/continuum_ingredients.md.

    OMP_NUM_THREADS=1 python studies/continuum_ingredients.py [--cells 800 --fine-cells 3000 --fine-top 0.035]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from hydro.physics import closures as cl
from hydro.grid import PLUG_TOP_CELLS, Grid
from hydro.model import ContinuumModel
from hydro.steady import steady
from lfo.core import provenance
from lfo.core.errors import SolverError
from lfo.core.scene import Scene
from linear_stability.modes import continuum_modes

RESULTS = Path(__file__).resolve().parent / "results"
PARTICLES = {8: {"z_cm_mm": 10.82, "f_lfo_hz": 9.450, "tau_s": 0.123, "tc_elastic": 0.038},
             12: {"z_cm_mm": 11.84, "f_lfo_hz": 11.774, "tau_s": 0.258, "tc_elastic": 0.055},
             16: {"z_cm_mm": 12.66, "f_lfo_hz": 13.244, "tau_s": 0.232, "tc_elastic": 0.118}}
"""Particle values (studies/results/particles_reference.md, 60 s runs; τ from the ξ envelope, for
F = 16 — envelope fit failed — 2/η)."""
PARTICLE_PLATE_FLUX = {8: 337.0, 12: 505.0, 16: 688.0}
"""The particles' plate energy input per plate area, W/m² (particles_reference.md, 20 s runs)."""
CALIBRATED = "+ TC model, plate flux calibrated on the particles'"
LAYERS = (12, 8, 16)
def ingredients(scene) -> list[tuple[str, ContinuumModel, bool]]:
    """(label, model, needs the plug grid) with the ingredients switched on cumulatively."""
    base = ContinuumModel()
    eff = dataclasses.replace(base, inelasticity="effective")
    plate = dataclasses.replace(eff, bottom="kinetic")
    rough = dataclasses.replace(plate, contact_friction=True)
    tc = dataclasses.replace(rough, tc_model=True)
    fric = dataclasses.replace(tc, wall_friction=scene.contacts.wall.friction, friction_form="kinetic")
    return [("baseline (const e, J)", base, False), ("+ eps_eff(T)", eff, False), ("+ kinetic plate", plate, False),
            ("+ kinetic plate (plug grid)", plate, True), ("+ contact friction (mu, beta0)", rough, True),
            ("+ TC model", tc, True),
            (f"+ wall friction (mu_w = {scene.contacts.wall.friction:g}, kinetic)", fric, True)]


def sensitivities(scene) -> list[tuple[str, ContinuumModel]]:
    """(label, model): one option changed from eps_eff + kinetic plate."""
    plate = ContinuumModel.main_job()
    return [(f"eps_eff + kinetic plate, {what}", dataclasses.replace(plate, **change)) for what, change in (
        ("mu_term off", {"mu_term": False}), ("mu_form mfix", {"mu_form": "mfix"}),
        ("chi Carnahan-Starling", {"chi_form": "carnahan-starling"}), ("no side-wall loss", {"side_walls": False}))]


def tc_elastic_share(st) -> float:
    """Share of all grain collisions (pairs + side-wall impacts) the TC model makes elastic, predicted
    from the steady state (hydro.physics.tc_model): pair collisions n ω/2 per volume, elastic with probability
    1 − exp(−2 ν t_c); side-wall impacts n ν_side, elastic with 1 − exp(−ν t_c); ν = ω + ν_side."""
    op = st.operator
    sc, d = op.scene, op.diagnostics(0.0, st.state)
    t_c = sc.contacts.particle.tc
    if t_c == 0.0 or not op.model.tc_model:
        return 0.0
    n, T, m, dia = st.n, st.T, sc.mass, sc.grains.diameter
    chi = cl.chi(st.phi, op.model.phi_freeze, op.model.phi_close)
    omega = 4.0 * np.sqrt(np.pi) * n * dia ** 2 * chi * np.sqrt(T / m)
    nu = -np.log(np.maximum(d["tc_inelastic_share"], 1e-300)) / (2.0 * t_c)   # ω + ν_side, as the operator has it
    pairs, walls = 0.5 * n * omega, n * (nu - omega)
    inelastic_wall = np.exp(-nu * sc.contacts.wall.tc)
    dz = op.grid.widths
    elastic = np.dot(pairs * (1.0 - d["tc_inelastic_share"]) + walls * (1.0 - inelastic_wall), dz)
    return float(elastic / np.dot(pairs + walls, dz))


THERMAL_CHECK = "+ TC model, thermal plate at its T_plate"


def thermal_check(scene, tc_row: dict) -> ContinuumModel | None:
    """The "+ TC model" options with a thermal plate at that row's T_plate (None if the row failed)."""
    if "T_plate_J" not in tc_row:
        return None
    prefactor = tc_row["T_plate_J"] / (scene.mass * (scene.driving.amplitude * scene.omega0) ** 2)
    return dataclasses.replace(ContinuumModel.full(), bottom="thermal", thermal_prefactor=prefactor)


def calibrated_plate_row(scene, tc_row: dict, target: float, grid, tolerance: float = 2e-3) -> dict | None:
    """The "+ TC model" options with the plate_contact_factor c that makes the steady plate flux
    ``target`` (W/m²): secant in ln c from c = 1 (``tc_row``); None if that row failed."""
    if "plate_flux_W_m2" not in tc_row:
        return None

    def model(c):
        return dataclasses.replace(ContinuumModel.full(), plate_contact_factor=c)

    points = [(0.0, math.log(tc_row["plate_flux_W_m2"] / target))]
    log_c = math.log(target / tc_row["plate_flux_W_m2"])          # the flux is nearly ∝ c
    for _ in range(6):
        row = one_row(scene, model(math.exp(log_c)), 0, grid)
        if "error" in row:
            return row
        miss = math.log(row["plate_flux_W_m2"] / target)
        if abs(miss) < tolerance:
            row["plate_contact_factor"] = math.exp(log_c)
            return row
        points.append((log_c, miss))
        (x0, f0), (x1, f1) = points[-2], points[-1]
        log_c = x1 - f1 * (x1 - x0) / (f1 - f0)
    return {"error": f"plate calibration did not converge (c = {math.exp(log_c):.4g})"}


def one_row(scene, model, cells, grid=None) -> dict:
    start = time.perf_counter()
    try:
        st = steady(scene, model, cells=cells, grid=grid)
        cm = continuum_modes(scene, model, steady=st)
    except SolverError as err:
        return {"error": str(err), "seconds": time.perf_counter() - start}
    except RuntimeError as err:              # linear_stability's SuperLU on a singular fast block
        return {"error": f"modes failed: {type(err).__name__}: {err}", "seconds": time.perf_counter() - start}
    return {"z_cm_mm": 1e3 * st.z_cm, "z_max_mm": 1e3 * st.z_density_max, "phi_max": float(st.phi.max()),
            "T_plate_mgd": st.T_plate / (scene.mass * scene.driving.gravity * scene.grains.diameter),
            "T_plate_J": st.T_plate, "plate_flux_W_m2": st.heat_flux_plate, "f_lfo_hz": cm.lfo.frequency,
            "tau_s": 1.0 / cm.lfo.decay_rate, "tc_elastic": tc_elastic_share(st), "cells": st.z.size,
            "seconds": time.perf_counter() - start}


BANDS = ((0.0, 4e-3), (4e-3, 8e-3), (8e-3, math.inf))
"""Height bands (m) of the sink table."""


def sink_bands(op, n, T) -> dict:
    """Sinks (bulk + side walls, W/m²) and grain shares in BANDS, and their total, for cell n, T on op's grid."""
    d = op.diagnostics(0.0, op.state(n, T))
    dz, z = op.grid.widths, op.grid.centres
    sink = d["dissipation"] + d["side_loss"]
    out = {"total_W_m2": float(np.dot(sink, dz))}
    for lo, hi in BANDS:
        sel = (z >= lo) & (z < hi)
        out[f"{1e3 * lo:g}-{1e3 * hi:g} mm"] = (float(np.dot(sink[sel], dz[sel])),
                                                 float(np.dot(n[sel], dz[sel]) / np.dot(n, dz)))
    return out


def particle_sinks(path, model) -> tuple[int, dict]:
    """(F, sink_bands) of the continuum's closures on a particle run's time-averaged profiles."""
    from particles.profiles import run_profiles
    from lfo.core.runfile import RunFile
    with RunFile(path) as rf:
        scene = rf.scene
    pr = run_profiles(path)
    h = pr.z[1] - pr.z[0]
    usable = (pr.z - h / 2 >= -1e-12) & np.isfinite(pr.temperature) & (pr.temperature > 0) & (pr.phi > 0)
    idx = np.flatnonzero(usable)
    gaps = np.flatnonzero(np.diff(idx) > 1)
    idx = idx[: gaps[0] + 1] if gaps.size else idx          # the connected column from the plate up
    z, phi, T = pr.z[idx], pr.phi[idx], pr.temperature[idx]
    faces = np.concatenate([[0.0], 0.5 * (z[1:] + z[:-1]), [z[-1] + h / 2, scene.container.height]])
    n = phi / (math.pi * scene.grains.diameter ** 3 / 6.0)
    n = np.append(n, n[-1] * 1e-12)                        # an empty cell up to the lid
    T = np.append(T, T[-1])
    from hydro.fv_operator import FVOperator
    return round(scene.layers), sink_bands(FVOperator(scene, model, Grid(faces)), n, T)


def sink_table(entries: list[tuple[str, int, dict]]) -> str:
    head = ("| F | state | sinks total (W/m²) | " + " | ".join(f"{1e3 * lo:g}–{1e3 * hi:g} mm: W/m² (grains)"
                                                     for lo, hi in BANDS) + " |\n|---|---|---|---|---|---|\n")
    lines = []
    for label, F, b in entries:
        cells = " | ".join(f"{b[f'{1e3 * lo:g}-{1e3 * hi:g} mm'][0]:.0f} ({100 * b[f'{1e3 * lo:g}-{1e3 * hi:g} mm'][1]:.1f} %)"
                           for lo, hi in BANDS)
        lines.append(f"| {F} | {label} | {b['total_W_m2']:.0f} | {cells} |")
    return head + "\n".join(lines) + "\n"


def table(rows: dict) -> str:
    head = ("| F | ingredients | cells | z_CM (mm) | density max at (mm) | φ_max | T_plate (m g d) | plate flux (W/m²) "
            "| f_LFO (Hz) | τ (s) | TC-elastic |\n|---|---|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for F in dict.fromkeys(key.split("|", 1)[0] for key in rows):
        for key, r in rows.items():
            if key.split("|", 1)[0] != F:
                continue
            label = key.split("|", 1)[1]
            if "error" in r:
                lines.append(f"| {F} | {label} | | no steady state / modes: {r['error']} | | | | | | | |")
                continue
            tc = f"{100 * r['tc_elastic']:.1f} %" if r.get("tc_elastic") else ""
            if "plate_contact_factor" in r:
                label += f" (c = {r['plate_contact_factor']:.3f})"
            lines.append(f"| {F} | {label} | {r.get('cells', 800)} | {r['z_cm_mm']:.2f} | {r['z_max_mm']:.2f} | "
                         f"{r['phi_max']:.3f} | {r['T_plate_mgd']:.1f} | {r['plate_flux_W_m2']:.4g} | {r['f_lfo_hz']:.2f} | "
                         f"{r['tau_s']:.3f} | {tc} |")
        p = PARTICLES.get(int(F))
        if p:
            lines.append(f"| {F} | **particles** | | **{p['z_cm_mm']}** | | | | | **{p['f_lfo_hz']}** | **{p['tau_s']}** | "
                         f"{100 * p['tc_elastic']:.1f} % |")
    return head + "\n".join(lines) + "\n"


def sink_section(args, grid) -> str:
    """The sink table: each particle run's profile and the continuum's own "+ TC model" state (same F)."""
    model = ContinuumModel.full()
    base = Scene.default()
    entries = []
    for path in args.particle_runs:
        F, bands = particle_sinks(path, model)
        scene = base if F == base.layers else base.with_values({"grains.layers": F})
        try:
            st = steady(scene, model, grid=grid)
            entries.append(("continuum, + TC model (steady)", F, sink_bands(st.operator, st.n, st.T)))
        except SolverError as err:
            print(f"F = {F}: no continuum state for the sink table: {err}", file=sys.stderr)
        entries.append((f"particles ({Path(path).name}), same closures", F, bands))
    return ("Where the energy goes: the sinks of the \"+ TC model\" continuum, on its own steady state and on "
            "the particles' measured profiles (command: as above with `--particle-runs "
            + " ".join(Path(p).name for p in args.particle_runs) + "`).\n\n" + sink_table(entries))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=800)
    ap.add_argument("--fine-cells", type=int, default=3000, help="plug grid: equal cells below --fine-top")
    ap.add_argument("--fine-top", type=float, default=0.035, help="plug grid: top of the fine part (m)")
    ap.add_argument("--layers", type=int, nargs="*", default=list(LAYERS))
    ap.add_argument("--fresh", action="store_true", help="ignore stored rows")
    ap.add_argument("--particle-runs", nargs="*", default=[], help="particle run files for the sink table")
    args = ap.parse_args(argv)
    record = provenance.stamp()
    RESULTS.mkdir(exist_ok=True)
    store = RESULTS / "continuum_ingredients.json"
    rows = {} if args.fresh or not store.exists() else json.loads(store.read_text())
    base = Scene.default()
    jobs = []
    fine = Grid.plug(base.container.height, args.fine_top, args.fine_cells)
    for F in args.layers:
        scene = base if F == base.layers else base.with_values({"grains.layers": F})
        jobs += [(F, label, scene, model, fine if plug else None)
                 for label, model, plug in ingredients(scene) + [(*x, False) for x in sensitivities(scene)]]
        jobs.append((F, CALIBRATED, scene, None, fine))
        jobs.append((F, THERMAL_CHECK, scene, None, fine))
    for F, label, scene, model, grid in tqdm(jobs, desc="ingredients", file=sys.stderr):
        key = f"{F}|{label}"
        if key in rows:
            continue
        if label == THERMAL_CHECK:
            model = thermal_check(scene, rows.get(f"{F}|+ TC model", {}))
            if model is None:
                continue
        if label == CALIBRATED:
            row = calibrated_plate_row(scene, rows.get(f"{F}|+ TC model", {}), PARTICLE_PLATE_FLUX[F], grid)
            if row is not None:
                rows[key] = {**row, "commit": record["commit"]}
                store.write_text(json.dumps(rows, indent=1))
            continue
        rows[key] = {**one_row(scene, model, args.cells, grid), "commit": record["commit"]}
        store.write_text(json.dumps(rows, indent=1))
    ordered = {f"{F}|{label}": rows[f"{F}|{label}"] for F, label, *_ in jobs if f"{F}|{label}" in rows}
    commits = sorted({r.get("commit") or "before stamping" for r in ordered.values()})
    header = (f"Steady on {args.cells} stretched cells, or (cells ≠ {args.cells}) on the plug grid: "
              f"{args.fine_cells} cells of {1e6 * args.fine_top / args.fine_cells:.1f} µm below {1e3 * args.fine_top:g} mm "
              f"and {PLUG_TOP_CELLS} growing ones above; "
              f"a0 = {base.driving.amplitude * 1e3:g} mm, f0 = {base.driving.frequency:g} Hz, d = "
              f"{base.grains.diameter * 1e3:g} mm. Rows from the resume store computed at: {', '.join(commits)}.\n\n")
    text = header + table(ordered)
    if args.particle_runs:
        text += "\n" + sink_section(args, fine) + "\n"
    print(text)
    provenance.write_markdown(RESULTS / "continuum_ingredients.md", "Continuum ingredients", text, record)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
