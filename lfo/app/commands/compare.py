"""``lfo compare [SCENE | --run RUN.h5] [--duration S] [--out DIR] [CONTINUUM MODEL OPTIONS] [--plate-frame] [--json] [--plot OUT.png]``.

Particles against continuum on one scene (lfo.app.compare): z_CM, the height and
value of the density maximum, the plate's energy flux, the side walls' share of the
dissipation, f_LFO, tau, I_LFO and V_T^2 side by side, with the relative difference and
the agreement targets (z_CM 10 %, f_LFO 10 %, tau 30 %).

The particle side comes from ``--run RUN.h5`` (a particle run file with snapshots), or from
the main job's cached run of SCENE in ``--out`` (simulated for ``--duration`` s, default the
scene's run.duration, if it is not there yet; resumed if interrupted). The continuum side is the
scene's [continuum] model (default: the moving plate with the full closures and mu_w = 0.0487:
periodic state and Floquet LFO, about 20 s); the model options override it, e.g. ``--plate fixed``
for the steady state and its linear modes. ``--wall-friction measured`` calibrates mu_w on the
compared run's side walls (particles.force_response). ``--plate-frame`` (with a fixed plate) adds
the moving plate's rows to the fixed plate's. ``--plot`` draws phi(z), T(z) of both and the
particles' PSD against the predicted spectrum.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfo.app.commands.common import (add_model_arguments, add_scene_argument, load_scene, print_json,
                                 scene_with_model_arguments, wall_friction_choice)
from lfo.core.errors import SceneError


def register(subparsers) -> None:
    parser = subparsers.add_parser("compare", help="particles against continuum on one scene",
                                   description=__doc__.split("\n\n", 1)[1],
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_argument(parser)
    parser.add_argument("--run", metavar="RUN.h5", help="an existing particle run file with snapshots")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="simulated seconds of the particle run if one is made (default: the scene's run.duration)")
    parser.add_argument("--out", default="out", metavar="DIR", help="folder of the main job's run files")
    add_model_arguments(parser)
    parser.add_argument("--plate-frame", action="store_true",
                        help="with --plate fixed: add the moving plate's rows to the fixed plate's")
    parser.add_argument("--json", action="store_true", help="print the comparison as JSON")
    parser.add_argument("--plot", metavar="OUT.png", help="draw the profiles and the spectra")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.app.compare import format_comparison, run_scene, scene_comparison

    wall_friction_choice(args)                     # a bad value stops before any particle run
    if args.cells is not None and args.cells < 20:
        raise SceneError(f"--cells = {args.cells} is too few; allowed: at least 20")
    if args.run is not None:
        if args.scene is not None or args.set:
            raise SceneError("give either SCENE (and --set) or --run RUN.h5 (the run file holds its own scene), not both")
        path = Path(args.run)
        base = run_scene(path)
    else:
        base = load_scene(args.scene, args.set)
        duration = base.run.duration if args.duration is None else args.duration
        path = _main_job_run(base, Path(args.out), duration, not args.quiet)
    scene, model, cells = scene_with_model_arguments(base, args, calibration_run=str(path))
    result = scene_comparison(path, scene, model, cells, plate_frame=args.plate_frame)
    if args.plot:
        from lfo.app.compare_plot import plot_comparison  # matplotlib only when asked for

        plot_comparison(result, args.plot)
    if args.json:
        print_json(result.to_dict())
    else:
        print(format_comparison(result))
    return 0


def _main_job_run(scene, workdir: Path, duration: float, progress: bool) -> Path:
    """The main job's particle run of ``scene`` (made, resumed or reused), as ``lfo run`` keeps it."""
    from lfo.app.routes import particle_run

    return particle_run(scene, workdir, duration, progress=progress)[0]
