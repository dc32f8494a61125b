"""``lfo hydro run``: the time-dependent continuum, written to a run file.

    lfo hydro run [SCENE] --duration T --out RUN.h5 [--noise] [--cells N] [--method BDF]
                  [--theta 0.6] [--dt 2e-3] [--refresh 8] [--column-height 0.03] [--stretch 1]
                  [--noise-amplitude 0.005] [--no-heat-noise]
    lfo hydro run --resume RUN.h5 [--duration T]
    lfo hydro run [SCENE] --plate-frame --method theta --dt 2.8e-4 --column-height 0.04 --stretch 3 ...

``--plate-frame`` integrates the main job's closures with the time-resolved plate
(hydro.plate_frame.plate_frame_model(lfo.routes.main_job_model()): plate frame, oscillating
gravity, inelastic plate, upwind advection), from the fixed-wall steady state with the plate's
acceleration ramped up over ``--ramp-periods`` (default 10) drive periods; with the θ scheme
at ≈ 64 steps per drive period on a column cut at 40 mm it runs the default scene
(benchmarks/results/plate_frame_lfo.md); the full 150 mm column loses positivity in the first
strokes (the gas thrown against the lid) and stops with a SolverError.

The main job's noise-driven run (lfo.routes.NOISE_RUN) on the default scene is
``--noise --cells 100 --column-height 0.0299 --stretch 1 --dt 2e-3 --theta 0.6 --refresh 8
--noise-amplitude 0.005 --no-heat-noise`` (it starts from the steady state on its grid).

The subcommand is added to the ``lfo hydro`` parser by :func:`register_run`, which
``lfo/commands/hydro.py`` calls. The work is done by :func:`hydro.simulate.simulate`.
"""

from __future__ import annotations

import argparse
import sys

from lfo.commands.common import add_scene_argument, load_scene
from lfo.errors import UserError


def register_run(hydro_subparsers) -> argparse.ArgumentParser:
    """Add ``run`` to the ``lfo hydro`` sub-parsers and return its parser."""
    parser = hydro_subparsers.add_parser(
        "run", help="time-dependent continuum simulation (z_CM(t), fields) to a run file",
        description="Integrate the 1-D continuum model of SCENE in time and write z_CM(t), the "
                    "plate position and field snapshots to an HDF5 run file.")
    add_scene_argument(parser)
    parser.add_argument("--out", help="run file to write (RUN.h5; RUN.h5.part while running)")
    parser.add_argument("--resume", metavar="RUN.h5",
                        help="continue the interrupted run RUN.h5(.part) from its last checkpoint")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time in s (default: the scene's run.duration)")
    parser.add_argument("--noise", action="store_true",
                        help="fluctuating hydrodynamics (Landau-Lifshitz noise, fixed-step scheme)")
    parser.add_argument("--cells", type=int, default=None, help="number of grid cells")
    parser.add_argument("--method", default="BDF",
                        help="deterministic integrator: BDF, Radau (solve_ivp) or theta "
                             "(fixed-step linearly implicit; always used with --noise)")
    parser.add_argument("--dt", type=float, default=None,
                        help="fixed step in s of the theta scheme (default: from the sample rate)")
    parser.add_argument("--theta", type=float, default=1.0,
                        help="implicitness of the theta scheme, 0.5 ... 1 (default 1)")
    parser.add_argument("--refresh", type=int, default=1,
                        help="theta scheme: re-evaluate the Jacobian every N steps (default 1)")
    parser.add_argument("--column-height", type=float, default=0.0, metavar="M",
                        help="cut the continuum's column at this height in m (default: the container's)")
    parser.add_argument("--stretch", type=float, default=20.0,
                        help="top/bottom cell-size ratio of the grid (default 20; 1 = uniform)")
    parser.add_argument("--noise-amplitude", type=float, default=1.0,
                        help="factor on the fluctuating-hydrodynamics noise (default 1)")
    parser.add_argument("--no-heat-noise", action="store_true", help="no stochastic heat flux")
    parser.add_argument("--plate-frame", action="store_true",
                        help="the main job's closures with the time-resolved plate (plate frame, inelastic "
                             "plate); use with --method theta, --dt of ~1/64 drive period and --column-height 0.04")
    parser.add_argument("--ramp-periods", type=float, default=None, metavar="K",
                        help="time-resolved plate: ramp the plate's acceleration up over K drive periods "
                             "(default 10 with --plate-frame, else 0)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing run file")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=_run)
    return parser


def _run(args: argparse.Namespace) -> int:
    try:
        path = _simulate(args)
    except KeyboardInterrupt:
        print(f"interrupted; continue with: lfo hydro run --resume {args.resume or args.out}", file=sys.stderr)
        raise
    print(f"wrote {path}")
    return 0


def _simulate(args: argparse.Namespace):
    from hydro.simulate import simulate

    if args.resume:
        if args.scene is not None or args.out is not None:
            raise UserError("--resume RUN.h5 continues a run with its own scene and file; "
                            "do not give SCENE or --out with it")
        path = simulate(None, out=args.resume, duration=args.duration, resume=True,
                        progress=not args.quiet)
    else:
        if args.out is None:
            raise UserError("--out RUN.h5 is required (or --resume RUN.h5)")
        scene = load_scene(args.scene)
        from hydro.plate_frame import DEFAULT_RAMP_PERIODS, plate_frame_model

        model = None
        ramp = (args.ramp_periods if args.ramp_periods is not None
                else DEFAULT_RAMP_PERIODS if args.plate_frame else 0.0)
        if args.plate_frame:
            from lfo.routes import main_job_model

            model = plate_frame_model(main_job_model())
        path = simulate(scene, out=args.out, duration=args.duration, noise=args.noise, model=model,
                        cells=args.cells, method=args.method, dt=args.dt, theta=args.theta,
                        refresh=args.refresh, column_height=args.column_height, stretch=args.stretch,
                        ramp_periods=ramp,
                        noise_amplitude=args.noise_amplitude, heat_noise=not args.no_heat_noise,
                        overwrite=args.force, progress=not args.quiet)
    return path
