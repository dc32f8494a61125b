"""`lfo compare` for F = 8, 12, 16: the particles against the main job's and the full continuum, as one page.

For each F the default scene with ``grains.layers`` = F is run once by the particles
(:func:`lfo.app.routes.particle_run`: ``--duration`` s, snapshots at 20 Hz, cached and resumed in
``--runs``, the same runs as ``studies/particles_reference.py``), then compared, by the ``lfo``
command itself, with two continua on it:

- the main job's model (``ContinuumModel.main_job()``, fixed plate, 800 cells):
  ``lfo compare --run RUN.h5 --main-model``;
- the full one with a fixed plate (+ contact friction + TC model + side-wall friction with μ_w calibrated
  on the run's measured wall friction rate, on the plug grid): ``lfo compare --run RUN.h5 --plate fixed
  --contact-friction --tc-model --plug-grid 3000 --wall-friction measured``;
- the scene's default model (the moving plate with the full closures: periodic state, Floquet LFO) with
  μ_w calibrated on the run's measured wall friction rate against the period mean of the plate frame's
  (the calibration of the scene's default ``continuum.wall_friction``, at F = 12):
  ``lfo compare --run RUN.h5 --wall-friction measured``.

The page holds each command's output as it printed it (or its one-line error); ``--plot F`` also draws
``lfo compare --plot`` of the main job's model at that F next to the page (``compare_F<F>.png``).
``--restitution NAME`` puts a named restitution law (:data:`lfo.core.contact_law.NAMED_RESTITUTION`) on the
particle and wall contacts of every scene (default: the scene's, the paper's cited law); the page is then
``compare_reference_NAME.md`` unless ``--out`` says otherwise.

    OMP_NUM_THREADS=1 python studies/compare_reference.py [--layers 8 12 16] [--duration 60] [--plot 12] [--restitution NAME]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from particles_reference import RESULTS, RUNS, layer_scene

from lfo.core import provenance
from lfo.core.contact_law import NAMED_RESTITUTION
from lfo.app.routes import particle_run
from lfo.core.scene import Scene

CONTINUA = (("main job's model", ("--main-model",)),
            ("full model with measured wall friction",
             ("--plate", "fixed", "--contact-friction", "--tc-model", "--plug-grid", "3000", "--wall-friction", "measured")),
            ("the scene's default model (moving plate) with measured wall friction", ("--wall-friction", "measured")))


def lfo_compare(args: list[str]) -> str:
    """The output of ``lfo compare ARGS`` (run as a user runs it), or its error line."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(provenance.REPOSITORY),
                                                                     os.environ.get("PYTHONPATH")])))
    done = subprocess.run([sys.executable, "-m", "lfo.app.cli", "compare", "--quiet", *args],
                          capture_output=True, text=True, env=env)
    if done.returncode not in (0, 2):
        raise RuntimeError(f"lfo compare {' '.join(args)} failed ({done.returncode}): {done.stderr.strip()}")
    return (done.stdout if done.returncode == 0 else done.stderr).rstrip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--layers", type=int, nargs="+", default=[8, 12, 16], help="F values")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated s per particle run, transient included")
    parser.add_argument("--runs", default=str(RUNS), help="folder of the cached, resumable runs (default: %(default)s)")
    parser.add_argument("--plot", type=int, metavar="F", help="also draw the main job's comparison at this F")
    parser.add_argument("--restitution", choices=sorted(NAMED_RESTITUTION), metavar="NAME",
                        help="a named restitution law on the particle and wall contacts (default: the scene's)")
    parser.add_argument("--out", help="page to write (default: results/compare_reference.md, or "
                        "compare_reference_NAME.md with --restitution NAME)")
    args = parser.parse_args(argv)
    if args.out is None:
        args.out = str(RESULTS / (f"compare_reference_{args.restitution}.md" if args.restitution else "compare_reference.md"))
    record = provenance.stamp()
    base = Scene.default()
    lines = [f"Particle runs: {args.duration:g} s each (the scene's {base.run.transient:g} s transient cut), snapshots "
             "at 20 Hz, the default scene with `grains.layers` = F"
             + (f" and the restitution law `{args.restitution}` ({NAMED_RESTITUTION[args.restitution]}) on the particle "
                "and wall contacts" if args.restitution else "") + ", made by `lfo.app.routes.particle_run` as `lfo compare "
             "SCENE --duration` makes them. Commands per run (`RUN.h5` named in each section):", "", "```sh"]
    lines += [f"lfo compare --run RUN.h5 {' '.join(options)}".rstrip() for _, options in CONTINUA]
    lines += ["```"]
    for F in args.layers:
        path, _ = particle_run(layer_scene(F, args.restitution), Path(args.runs), args.duration)
        lines += ["", f"## F = {F}", "", f"Run file: `{path.name}`."]
        png = Path(args.out).with_name(f"compare_F{F}{'_' + args.restitution if args.restitution else ''}.png") if args.plot == F else None
        for k, (label, options) in enumerate(CONTINUA):
            plot = ["--plot", str(png)] if png and k == 0 else []
            output = lfo_compare(["--run", str(path), *options, *plot])
            lines += ["", f"{label}:", "", "```", output, "```"]
            print(f"F = {F}, {label}:\n{output}", flush=True)
        if png:
            provenance.stamp_png(png, record)
            lines += ["", f"Plot (main job's model, `lfo compare --run RUN.h5 --plot`): `{png.name}`."]
    provenance.write_markdown(args.out, f"`lfo compare`: particles against the continuum, F = "
                              f"{', '.join(map(str, args.layers))}", "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
