"""`lfo compare` for F = 8, 12, 16: the particles against the main job's and the full continuum, as one page.

For each F the default scene with ``grains.layers`` = F is run once by the particles
(:func:`lfo.app.routes.particle_run`: ``--duration`` s, snapshots at 20 Hz, cached and resumed in
``--runs``, the same runs as ``studies/particles_reference.py``), then compared, by the ``lfo``
command itself, with two continua on it:

- the main job's model (``lfo.app.routes.main_job_model()``, 800 cells):
  ``lfo compare --run RUN.h5``;
- the full one (+ contact friction + TC model + side-wall friction with μ_w calibrated on the run's
  measured wall friction rate, on the plug grid): ``lfo compare --run RUN.h5 --contact-friction
  --tc-model --plug-grid 3000 --wall-friction measured``.

The page holds each command's output as it printed it (or its one-line error); ``--plot F`` also draws
``lfo compare --plot`` of the main job's model at that F next to the page (``compare_F<F>.png``).

    OMP_NUM_THREADS=1 python studies/compare_reference.py [--layers 8 12 16] [--duration 60] [--plot 12]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from lfo.core import provenance
from lfo.app.routes import particle_run
from lfo.core.scene import Scene

RESULTS = Path(__file__).resolve().parent / "results"
RUNS = provenance.REPOSITORY / "out" / "reference_runs"
"""Default folder of the particle runs (git-ignored ``out/`` of the repository), shared with particles_reference.py."""
CONTINUA = (("main job's model", ()),
            ("full model with measured wall friction",
             ("--contact-friction", "--tc-model", "--plug-grid", "3000", "--wall-friction", "measured")))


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
    parser.add_argument("--out", default=str(RESULTS / "compare_reference.md"), help="page to write (default: %(default)s)")
    args = parser.parse_args(argv)
    record = provenance.stamp()
    base = Scene.default()
    lines = [f"Particle runs: {args.duration:g} s each (the scene's {base.run.transient:g} s transient cut), snapshots "
             "at 20 Hz, the default scene with `grains.layers` = F, made by `lfo.app.routes.particle_run` as `lfo compare "
             "SCENE --duration` makes them. Commands per run (`RUN.h5` named in each section):", "", "```sh"]
    lines += [f"lfo compare --run RUN.h5 {' '.join(options)}".rstrip() for _, options in CONTINUA]
    lines += ["```"]
    for F in args.layers:
        scene = base if F == base.layers else base.with_values({"grains.layers": F})
        path, _ = particle_run(scene, Path(args.runs), args.duration)
        lines += ["", f"## F = {F}", "", f"Run file: `{path.name}`."]
        png = Path(args.out).with_name(f"compare_F{F}.png") if args.plot == F else None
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
