"""Tutorial: one scene through every route of granular-lfo, from Python.

    python docs/tutorial.py --out tutorial/            # about a minute of CPU
    python docs/tutorial.py --out tutorial/ --duration 60   # closer to the published values

Runs as a script, or cell by cell (the ``# %%`` marks open as notebook cells in Jupyter with
jupytext, VS Code or Spyder). Each step uses one call of the Python API (``import lfo``,
docs/interfaces.md): a scene, the event-driven particles, the LFO analysis, the scene's continuum
(its periodic state and Floquet LFO; the plate at rest with its linear modes), and the particles
beside the continuum. The figures and a
``summary.json`` of the numbers go to the ``--out`` folder. The test suite runs this script
on a 20 s run (tests/test_tutorial.py).
"""

# %% Setup: where the figures go, how long the particles run
import argparse
import json
from pathlib import Path

import lfo

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--out", default="tutorial", help="folder for the run file and the figures")
parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds of the particle run")
args, _ = parser.parse_known_args()     # parse_known_args: also runs inside Jupyter
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# %% 1. A scene: the paper's Fig. 8 column with F = 8 layers of grains instead of 12
# Every key has a unit and an allowed range (lfo/core/scene.py); a bad value raises SceneError.
scene = lfo.Scene.default().with_values({"grains.layers": 8})
groups = scene.derived()
print(f"N = {groups['N']} grains, Gamma = {groups['Gamma']:.2f}, S_d = {groups['S_d']:.0f}, "
      f"tau_d = {groups['tau_d']:.4g} s")

# %% 2. The event-driven particles: z_CM(t) at 500 Hz, snapshots every 25 samples (20 per s)
# Beside the run file lies its log (f8.log: command, versions, scene, one line per simulated s).
run = lfo.simulate(scene, out=out / "f8.h5", duration=args.duration, snapshots_every=25, overwrite=True)
print(f"wrote {run.path} and its log {run.log}")

# %% 3. The LFO of the particles: PSD, Langevin fit, decorrelation time (paper section III)
# The scene's 5 s transient is cut; every value has a jackknife standard error.
measured = lfo.analyze(out / "f8.h5")      # a run file path (or the Run itself, or a text file with fs=)
print(measured)
measured.plot(out / "analysis.png")

# %% 4. The continuum of the scene's [continuum] table: by default the moving plate with the full closures
# Its state is periodic (z_CM the period mean, the profiles at drive phase 0) and its LFO is the Floquet mode
# of that state, solved together (about 20 s); the same numbers as `lfo hydro steady` and `lfo eigen`.
continuum = lfo.steady(scene)
print(f"continuum z_CM = {1e3 * continuum.z_cm:.2f} mm above the plate (period mean)")
continuum.plot(out / "steady.png")
floquet = lfo.eigen(scene, steady=continuum)      # reuses the state: its Floquet LFO
print(floquet)

# %% 4b. A plate at rest: a steady state, and linear modes whose shapes can be drawn. Its closures are the
# main job's (the contact laws averaged over impact speeds, no contact friction or TC model): with the
# full ones the fixed plate of an F = 8 column has no LFO mode that ARPACK finds (docs/continuum_vs_particles.md).
fixed = lfo.eigen(scene.with_values({"continuum.plate": "fixed", "continuum.contact_friction": False,
                                     "continuum.tc_model": False}))
print(f"plate at rest: {fixed}")
fixed.plot(out / "modes.png")

# %% 5. Particles beside the continuum: profiles, fluxes, the LFO, and the targets
both = lfo.comparison(run)
for key in ("z_cm", "f_lfo", "tau"):
    row = both.rows[key]
    mark = {True: "ok", False: "MISSED", None: ""}[row["within_target"]]
    print(f"{row['label']:>24}: particles {row['particles']:.4g}, continuum {row['continuum']:.4g} {row['unit']}, "
          f"difference {100 * row['relative_difference']:+.1f} % {mark}")
both.plot(out / "compare.png")

# %% The numbers, for a script that reads them
summary = {"particles": measured.lfo.to_dict(), "continuum": floquet.lfo.to_dict(), "fixed_plate": fixed.lfo.to_dict(),
           "continuum_z_cm_m": continuum.z_cm, "rows": both.rows}
(out / "summary.json").write_text(json.dumps(summary, indent=1))
print(f"figures and summary.json in {out}/")
