"""The sign of the continuum's α (f_LFO ∝ S_d^−α): a Floquet sweep over S_d with ingredients switched off one at a time.

The paper grid's continuum rows (route floquet, ``ContinuumModel.main_job()`` with the moving plate) give α
between −0.26 and −0.50 (f_LFO *rises* with S_d) where the particles give +0.16 … +0.41
(paper_figures/RESULTS.md). Here, on the particles' series F = 12, d = 1 mm, L = 5d, a0 = 4 mm at
S_d = ``--sd`` (f0 from S_d at a0), the moving-plate Floquet LFO (linear_stability.plate_frame_lfo, its
defaults: 100 cells, 40 mm cut, θ = 1, 64 steps per period) of:

- main: the grid's model (ε_eff(T), no contact friction, no TC, no side-wall friction);
- default: the scene's default model (+ contact friction, TC, side-wall friction μ_w = 0.0487 kinetic);
- from default, one change at a time: no side-wall friction (μ_w = 0), no contact friction, no TC, constant
  e (the laws' nominal 0.93 instead of ε_eff(T)), the gas's conduction × 0.5 (a diagnostic scale, not a
  closure), no side-wall energy loss;
- and the fixed plate (the main job's model at rest, steady state and eigenmode, linear_stability.modes):
  whether the sign comes with the moving plate.

α is the slope of a least-squares line through ln f_LFO against ln S_d (f_LFO the PSD peak
√(Ω² − σ²)/2π, as the grid's rows); τ/τ_d beside it (τ_d = a0 f0 / (g F)). Each point is cached in
``--cache`` (JSON): a rerun resumes.

    OMP_NUM_THREADS=1 python studies/floquet_alpha.py [--sd 100 200 400] [--models main default ...]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from hydro.model import ContinuumModel
from lfo.core import provenance
from lfo.core.errors import SolverError
from lfo.core.scene import Scene
from linear_stability.plate_frame_lfo import plate_frame_lfo

RESULTS = Path(__file__).resolve().parent / "results"
CACHE = provenance.REPOSITORY / "out" / "floquet_alpha"
A0, LAYERS, DIAMETER = 0.004, 12, 0.001
PARTICLES = {100: 10.63, 150: 9.87, 200: 8.91, 300: 7.56, 400: 6.90, 500: 6.84}
"""S_d -> the particles' f_LFO (Hz) on this series at a0 = 4 mm (paper_figures/RESULTS.md; α = 0.28 on all a0)."""


def default_model(scene):
    return dataclasses.replace(ContinuumModel.from_scene(scene), wall_friction=0.0487, friction_form="kinetic")


MODELS = {
    "main": lambda s: ContinuumModel.main_job(),
    "default": default_model,
    "no wall friction": lambda s: dataclasses.replace(default_model(s), wall_friction=0.0),
    "no contact friction": lambda s: dataclasses.replace(default_model(s), contact_friction=False),
    "no TC": lambda s: dataclasses.replace(default_model(s), tc_model=False),
    "constant e": lambda s: dataclasses.replace(default_model(s), inelasticity="constant"),
    "conduction x 0.5": lambda s: dataclasses.replace(default_model(s), conduction_scale=0.5),
    "no side-wall loss": lambda s: dataclasses.replace(default_model(s), side_walls=False),
    "fixed plate (main)": None,
}


def scene_at(S_d: float) -> Scene:
    f0 = np.sqrt(S_d * 9.81 * DIAMETER) / (2 * np.pi * A0)
    return Scene.default().with_values({"grains.layers": LAYERS, "grains.diameter": DIAMETER,
                                        "driving.amplitude": A0, "driving.frequency": f0})


def point(name: str, S_d: float) -> dict:
    scene = scene_at(S_d)
    tau_d = A0 * scene.driving.frequency / (scene.driving.gravity * LAYERS)
    if MODELS[name] is None:
        from linear_stability.modes import continuum_modes

        mode = continuum_modes(scene, ContinuumModel.main_job()).lfo
        z = float("nan")
    else:
        pf = plate_frame_lfo(scene, MODELS[name](scene))
        mode, z = pf.lfo, pf.state.z_cm_mean
    return {"f_lfo": mode.psd_peak_frequency, "tau": mode.decay_time, "tau_over_tau_d": mode.decay_time / tau_d,
            "z_cm": z}


def alpha(sd, f) -> float:
    return float(-np.polyfit(np.log(sd), np.log(f), 1)[0])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sd", type=float, nargs="+", default=[100.0, 200.0, 400.0])
    parser.add_argument("--models", nargs="+", default=list(MODELS), choices=list(MODELS))
    parser.add_argument("--cache", default=str(CACHE))
    parser.add_argument("--out", default=str(RESULTS / "floquet_alpha.md"))
    args = parser.parse_args(argv)
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    record = provenance.stamp()
    sds = sorted(args.sd)
    lines = ["| model | " + " | ".join(f"S_d = {s:g}: f_LFO (Hz) / τ (s) / τ/τ_d / z_CM (mm)" for s in sds)
             + " | α |", "|" + " --- |" * (len(sds) + 2)]
    known = [s for s in sds if int(s) in PARTICLES]
    lines.append("| particles (a0 = 4 mm) | " + " | ".join(f"{PARTICLES[int(s)]:.2f}" if int(s) in PARTICLES else "—"
                                                         for s in sds)
                 + f" | {alpha(known, [PARTICLES[int(s)] for s in known]):.3f} |")
    for name in args.models:
        cells, ok = [], []
        for S_d in sds:
            path = cache / f"{name.replace(' ', '_')}_Sd{S_d:g}.json"
            if path.exists():
                r = json.loads(path.read_text())
            else:
                try:
                    r = point(name, S_d)
                except SolverError as exc:
                    r = {"error": str(exc)}
                path.write_text(json.dumps(r))
            if "error" in r:
                cells.append(f"failed: {r['error'][:90]}")
            else:
                cells.append(f"{r['f_lfo']:.2f} / {r['tau']:.3f} / {r['tau_over_tau_d']:.1f} / {1e3 * r['z_cm']:.2f}")
                ok.append((S_d, r["f_lfo"]))
            print(name, S_d, cells[-1], flush=True)
        a = f"{alpha(*zip(*ok)):.3f}" if len(ok) >= 2 else "—"
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {a} |")
        print(lines[-1], flush=True)
    provenance.write_markdown(args.out, "The sign of the continuum's α: Floquet sweeps over S_d by ingredient",
                              "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
