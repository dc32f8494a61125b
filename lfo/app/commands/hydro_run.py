"""``lfo hydro run``: the time-dependent continuum of the scene's [continuum] model, written to a run file.

    lfo hydro run [SCENE] --out RUN.h5 [--duration T] [--noise] [CONTINUUM MODEL OPTIONS]
                  [--method theta|BDF|Radau] [--dt S] [--theta 1] [--refresh N] [--column-height M]
                  [--stretch R] [--noise-amplitude A] [--heat-noise/--no-heat-noise] [--noise-min-grains G]
                  [--plot KYMO.png]
    lfo hydro run --resume RUN.h5 [--duration T]

The default model (lfo.core.scene.Continuum) is the moving plate: the plate frame with the full closures,
integrated by the θ = 1 scheme at ``continuum.steps_per_period`` steps per drive period on
``continuum.cells`` cells stretched 3x on the column cut at ``continuum.column_height``, from the
fixed-wall steady state with the plate's acceleration ramped up over ``--ramp-periods`` (default 10)
drive periods — the discretisation of its Floquet LFO (lfo eigen). A fixed plate (``--plate fixed``)
runs the main job's noise-route discretisation (lfo.app.routes.NOISE_RUN: θ = 0.6, dt = 2 ms, uniform
cells of 0.3 d on the column cut at 2.7 z_CM), from its steady state. ``--noise`` adds fluctuating
hydrodynamics at ``continuum.noise_amplitude`` (default 0.005) of the fluctuation-dissipation amplitude:
at the physical amplitude the dilute gas at the plate loses positivity in the first step.

The run file records its start-up transient (ramp plus 20 drive periods, "transient_s"), which
``lfo analyze`` cuts instead of the particles' run.transient. A solve that cannot go on stops with one
message naming the settings to change; a fresh run's unfinished ``.part`` is then removed.
The work is done by :func:`hydro.simulate.simulate`.
"""

from __future__ import annotations

import argparse
import sys

from pathlib import Path

from lfo.app.commands.common import add_model_arguments, add_scene_argument, load_scene, scene_with_model_arguments
from lfo.core.errors import SolverError, UserError
from lfo.core.runfile import part_path


def register_run(hydro_subparsers) -> argparse.ArgumentParser:
    """Add ``run`` to the ``lfo hydro`` sub-parsers and return its parser."""
    parser = hydro_subparsers.add_parser(
        "run", help="time-dependent continuum simulation (z_CM(t), fields) to a run file",
        description="Integrate the scene's continuum model (default: the moving plate) in time and write "
                    "z_CM(t), the plate position and field snapshots to an HDF5 run file.")
    add_scene_argument(parser)
    parser.add_argument("--out", help="run file to write (RUN.h5; RUN.h5.part while running)")
    parser.add_argument("--resume", metavar="RUN.h5",
                        help="continue the interrupted run RUN.h5(.part) from its last checkpoint")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time in s (default: the scene's run.duration)")
    parser.add_argument("--noise", action="store_true",
                        help="fluctuating hydrodynamics (Landau-Lifshitz noise, fixed-step scheme)")
    add_model_arguments(parser)
    num = parser.add_argument_group("integration (default: from the scene's [continuum] table and the plate)")
    num.add_argument("--method", default=None,
                     help="theta (fixed-step linearly implicit, default; always with --noise), BDF or Radau (solve_ivp)")
    num.add_argument("--dt", type=float, default=None, help="fixed step in s (moving plate: one drive period / "
                     "continuum.steps_per_period; fixed: 2e-3)")
    num.add_argument("--theta", type=float, default=None, help="implicitness 0.5 ... 1 (moving 1, fixed 0.6)")
    num.add_argument("--refresh", type=int, default=None, help="Jacobian every N steps (moving 1, fixed 8)")
    num.add_argument("--column-height", type=float, default=None, metavar="M",
                     help="cut the column here, m (moving: continuum.column_height; fixed: 2.7 z_CM)")
    num.add_argument("--stretch", type=float, default=None, help="top/bottom cell-size ratio (moving 3, fixed 1)")
    num.add_argument("--noise-amplitude", type=float, default=None,
                     help="factor on the noise (default continuum.noise_amplitude; 1 = fluctuation-dissipation)")
    num.add_argument("--heat-noise", action=argparse.BooleanOptionalAction, default=None,
                     help="the stochastic heat flux (default continuum.heat_noise)")
    num.add_argument("--noise-min-grains", type=float, default=None, metavar="G",
                     help="cells holding fewer grains get no noise (default continuum.noise_min_grains)")
    num.add_argument("--ramp-periods", type=float, default=None, metavar="K",
                     help="moving plate: ramp the plate's acceleration up over K drive periods (default 10)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing run file")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--plot", metavar="KYMO.png",
                        help="draw kymographs of n, u and T of the finished run (lfo.analysis.kymograph, py-pde)")
    parser.set_defaults(func=_run)
    return parser


#: A continuum run's start-up transient beyond its ramp: this many drive periods (the Floquet LFO decays
#: by e in about 4 periods on the default scene, tau = 0.068 s; the fixed plate's mode in 14).
SETTLE_PERIODS = 20


def _run(args: argparse.Namespace) -> int:
    try:
        path = _simulate(args)
    except KeyboardInterrupt:
        print(f"interrupted; continue with: lfo hydro run --resume {args.resume or args.out}", file=sys.stderr)
        raise
    print(f"wrote {path}")
    if args.plot:
        from lfo.analysis.kymograph import plot_kymographs

        plot_kymographs(path, args.plot)
        print(f"wrote {args.plot}")
    return 0


def _simulate(args: argparse.Namespace):
    """The run file of the run ``args`` describe (a new run, or ``--resume``)."""
    from hydro.simulate import simulate

    if args.resume:
        if args.scene is not None or args.out is not None or args.set:
            raise UserError("--resume RUN.h5 continues a run with its own scene and file; "
                            "do not give SCENE, --set or --out with it")
        return simulate(None, out=args.resume, duration=args.duration, resume=True, progress=not args.quiet)
    if args.out is None:
        raise UserError("--out RUN.h5 is required (or --resume RUN.h5)")
    scene, model, _ = scene_with_model_arguments(load_scene(args.scene, args.set), args)
    settings, model = run_settings(scene, model, {k: getattr(args, k) for k in RUN_OPTIONS})
    out = Path(args.out)
    try:
        return simulate(scene, out=out, duration=args.duration, noise=args.noise, model=model,
                        overwrite=args.force, progress=not args.quiet, **settings)
    except SolverError as exc:
        part_path(out).unlink(missing_ok=True)
        raise SolverError(f"{exc}; settings to change: {_hints(scene, args)}") from None


#: The integration options of a continuum run (hydro.simulate.simulate keywords; None or absent: the default).
RUN_OPTIONS = ("method", "dt", "theta", "refresh", "column_height", "stretch", "cells", "ramp_periods",
               "noise_amplitude", "heat_noise", "noise_min_grains")


def run_settings(scene, model, options: dict) -> tuple[dict, object]:
    """(hydro.simulate keyword settings, model) of a run of the scene's continuum (``model``: None for the
    table's) with the RUN_OPTIONS in ``options`` overriding the defaults of the module docstring."""
    from hydro.model import ContinuumModel
    from lfo.app.continuum import plate_frame_config, scene_continuum
    from lfo.app.routes import NOISE_RUN, noise_run_grid

    c = scene.continuum
    opt = {k: options.get(k) for k in RUN_OPTIONS}
    if model is None:
        model = ContinuumModel.from_scene(scene) if c.wall_friction != "measured" else scene_continuum(scene).model
    if model.plate_motion:
        pf = plate_frame_config(scene)
        ramp = 10.0 if opt["ramp_periods"] is None else opt["ramp_periods"]
        base = {"method": "theta", "dt": 1.0 / (scene.driving.frequency * pf["steps"]), "theta": pf["theta"],
                "refresh": 1, "column_height": pf["column_height"], "stretch": pf["stretch"], "cells": pf["cells"],
                "ramp_periods": ramp}
        transient = (ramp + SETTLE_PERIODS) / scene.driving.frequency
    else:
        if opt["ramp_periods"]:
            raise UserError(f"ramp_periods (--ramp-periods) {opt['ramp_periods']} is not allowed with a fixed plate")
        height, cells = noise_run_grid(scene, scene_continuum(scene, model, lfo=False).z_cm_mean_m)
        base = {"method": "theta", "dt": NOISE_RUN["dt"], "theta": NOISE_RUN["theta"], "refresh": NOISE_RUN["refresh"],
                "column_height": height, "stretch": NOISE_RUN["stretch"], "cells": cells,
                "vacuum_grains": NOISE_RUN["vacuum_grains"]}
        transient = SETTLE_PERIODS / scene.driving.frequency
    base.update(noise_amplitude=c.noise_amplitude, heat_noise=c.heat_noise, noise_min_grains=c.noise_min_grains)
    settings = {**base, **{k: v for k, v in opt.items() if v is not None and k != "ramp_periods"}}
    settings["transient"] = transient
    return settings, model


def _hints(scene, args) -> str:
    """The settings a user can change when a run loses positivity."""
    hints = ["a smaller --dt (continuum.steps_per_period)", "more --cells (continuum.cells)"]
    if args.noise:
        hints = ["a smaller --noise-amplitude (continuum.noise_amplitude)",
                 "--no-heat-noise (continuum.heat_noise = false)",
                 "a larger --noise-min-grains (continuum.noise_min_grains)"] + hints
    if scene.continuum.plate == "fixed":
        if scene.continuum.advection == "central":
            hints.append("continuum.advection = \"upwind\"")
        if scene.continuum.contact_friction or scene.continuum.tc_model:
            hints.append("--main-model (the fixed plate's frictional closures need the plug grid's fine cells)")
    return ", ".join(hints)
