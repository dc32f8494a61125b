"""``lfo compare [SCENE | --run RUN.h5] [--duration S] [--out DIR] [--cells N] [INGREDIENTS] [--plate-frame] [--json] [--plot OUT.png]``.

Particles against continuum on one scene (issue 9, lfo.compare): z_CM, the height and
value of the density maximum, the plate's energy flux, the side walls' share of the
dissipation, f_LFO, tau, I_LFO and V_T^2 side by side, with the relative difference and
the agreement targets (z_CM 10 %, f_LFO 15 %, tau 30 %).

The particle side comes from ``--run RUN.h5`` (a particle run file with snapshots), or from
the main job's cached run of SCENE in ``--out`` (simulated for ``--duration`` s if it is not
there yet, resumed if interrupted). The continuum side is the main job's model (the scene's
own contact laws as eps_eff(T), the finite-speed plate input) on ``--cells`` cells;
``--contact-friction``, ``--tc-model``, ``--wall-friction MU`` add issue 9's further ingredients
(the frictional ones need ``--plug-grid 3000``); ``--wall-friction measured`` takes the μ_w whose
friction rate on the column's momentum is the one the run's side walls show (particles.force_response).
``--plate-frame`` adds the same closures with the time-resolved plate (plate frame, Floquet LFO, about a
minute): its z_CM, f_LFO, tau, gas spring and the damping split, with ``--wall-friction measured`` its
own μ_w calibrated on the run's γ_walls (the plate's motion changes the walls' slip).
``--plot`` draws phi(z), T(z) of both and the particles' PSD against the predicted spectrum.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfo.commands.common import (add_ingredient_arguments, add_scene_argument, grid_from_arguments, load_scene,
                                 print_json, wall_friction_choice, with_ingredients)
from lfo.errors import SceneError


def register(subparsers) -> None:
    from lfo.commands.run import DEFAULT_PARTICLE_DURATION

    parser = subparsers.add_parser("compare", help="particles against continuum on one scene",
                                   description=__doc__.split("\n\n", 1)[1],
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_argument(parser)
    parser.add_argument("--run", metavar="RUN.h5", help="an existing particle run file with snapshots")
    parser.add_argument("--duration", type=float, default=DEFAULT_PARTICLE_DURATION, metavar="S",
                        help=f"simulated seconds of the particle run if one is made "
                             f"(default {DEFAULT_PARTICLE_DURATION:g})")
    parser.add_argument("--out", default="out", metavar="DIR", help="folder of the main job's run files")
    parser.add_argument("--cells", type=int, metavar="N", help="continuum cells (default: hydro.steady's)")
    add_ingredient_arguments(parser)
    parser.add_argument("--plate-frame", action="store_true",
                        help="also the time-resolved plate's continuum (linear_stability.plate_frame_lfo)")
    parser.add_argument("--json", action="store_true", help="print the comparison as JSON")
    parser.add_argument("--plot", metavar="OUT.png", help="draw the profiles and the spectra")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.compare import compare, format_comparison, run_scene
    from lfo.routes import main_job_model

    if args.cells is not None and args.cells < 20:
        raise SceneError(f"--cells = {args.cells} is too few; allowed: at least 20 (default 800)")
    wall_friction_choice(args)                     # a bad value stops before any particle run
    if args.run is not None:
        if args.scene is not None or args.set:
            raise SceneError("give either SCENE (and --set) or --run RUN.h5 (the run file holds its own scene), not both")
        path = Path(args.run)
    else:
        path = _main_job_run(load_scene(args.scene, args.set), Path(args.out), args.duration, not args.quiet)
    grid = grid_from_arguments(run_scene(path), args)
    measured = args.wall_friction == "measured"          # calibrated inside compare, on its own steady state
    model = with_ingredients(main_job_model(), args, calibrates_walls=True)
    plate_frame = None if not args.plate_frame else "measured" if measured else "model"
    result = compare(path, model=model, cells=args.cells, grid=grid, plate_frame=plate_frame, measured_walls=measured)
    if args.plot:
        from lfo.compare_plot import plot_comparison  # matplotlib only when asked for

        plot_comparison(result, args.plot)
    if args.json:
        print_json(result.to_dict())
    else:
        print(format_comparison(result))
    return 0


def _main_job_run(scene, workdir: Path, duration: float, progress: bool) -> Path:
    """The main job's particle run of ``scene`` (made, resumed or reused), as ``lfo run`` keeps it."""
    from lfo.routes import particle_run

    return particle_run(scene, workdir, duration, progress=progress)[0]
