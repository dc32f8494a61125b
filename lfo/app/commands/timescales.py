"""``lfo timescales``: τ_osc, τ_heat, τ_diss from drive steps and drive stops, in every route.

    lfo timescales [SCENE] [--routes particles,continuum,modes] [--json] [--plot OUT.png]
                   [--duration S] [--hold S] [--off-hold S] [--off-recover S] [--repeats N] [--step X] [--start S] [--seeds N]
                   [--workdir DIR]

Runs the protocol of :mod:`lfo.app.timescales` — a0 stepped by ±``--step`` at zero crossings of the
plate, and the plate stopped — in each route asked for, fits the averaged responses and prints a
table of the three times with their standard errors, the paper's scalings beside them. ``--duration``
sets how long each run lasts (as many cycles of 2 × hold as fit after the start), instead of
``--repeats``. The modes route's predicted responses are fitted as the measured ones; its named modes' times
(as ``lfo eigen`` gives them) follow the table as a separate line. ``--json`` prints the same as JSON with
the fits (the named modes under ``routes.modes.named_modes``); ``--plot`` draws the step and cooling
responses of each route with their fits (:mod:`lfo.app.timescales_plot`). The particle runs show a
progress bar; run files are kept in ``--workdir`` (default ``out/``) and reused or resumed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfo.app.commands.common import add_scene_argument, load_scene, print_json
from lfo.core.errors import UserError

LABELS = {"tau_osc": ("tau_osc", "a0 f0/g"), "tau_heat": ("tau_heat", "F a0 f0/g"),
          "tau_diss": ("tau_diss", "a0 f0/(g eps F)"), "tau_lfo": ("tau_lfo", None)}


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "timescales", help="tau_osc, tau_heat, tau_diss from drive steps and drive stops (particles, continuum, modes)",
        description="Step the plate amplitude by +-step at zero crossings and stop the plate; fit the averaged "
                    "responses of kinetic energy and z_CM in each route; print the three time scales beside the "
                    "paper's scalings.")
    add_scene_argument(parser)
    parser.add_argument("--routes", default="particles,continuum,modes", metavar="LIST",
                        help="comma-separated subset of particles,continuum,modes (default: all)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--plot", metavar="OUT.png", help="plot the responses with their fits")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="length of each run in s (sets the number of cycles; default: --repeats)")
    parser.add_argument("--hold", type=float, default=1.0, metavar="S", help="time each level is held (default 1 s)")
    parser.add_argument("--off-hold", type=float, default=0.15, metavar="S",
                        help="time the plate stays stopped (default 0.15 s)")
    parser.add_argument("--off-recover", type=float, default=3.0, metavar="S",
                        help="time driven again before the next stop (default 3 s)")
    parser.add_argument("--repeats", type=int, default=4, metavar="N", help="cycles per run (default 4)")
    parser.add_argument("--step", type=float, default=0.1, metavar="X", help="relative amplitude step (default 0.1)")
    parser.add_argument("--start", type=float, default=None, metavar="S",
                        help="first switch in s (default: the scene's run.transient)")
    parser.add_argument("--seeds", type=int, default=1, metavar="N", help="particle runs per protocol (default 1)")
    parser.add_argument("--workdir", default="out", metavar="DIR", help="folder of the run files (default out/)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.set_defaults(func=_run)
    return parser


def _protocol(args, scene):
    from lfo.app.timescales import Protocol

    if args.seeds < 1:
        raise UserError(f"--seeds {args.seeds} is not allowed; allowed: an integer >= 1")
    if args.repeats < 1:
        raise UserError(f"--repeats {args.repeats} is not allowed; allowed: an integer >= 1")
    if args.duration is not None:
        start = scene.run.transient if args.start is None else args.start
        return Protocol.for_duration(args.duration, start, args.hold, step=args.step, seeds=args.seeds,
                                     off_hold=args.off_hold, off_recover=args.off_recover)
    return Protocol(step=args.step, hold=args.hold, repeats=args.repeats, start=args.start, seeds=args.seeds,
                    off_hold=args.off_hold, off_recover=args.off_recover)


def _run(args: argparse.Namespace) -> int:
    from lfo.app.timescales import timescales

    scene = load_scene(args.scene, args.set)
    routes = [r.strip() for r in args.routes.split(",") if r.strip()]
    protocol = _protocol(args, scene)
    for kind in ("step", "off"):           # validates step, holds and start on this scene before anything runs
        protocol.scene(scene, kind)
    result = timescales(scene, routes, protocol, Path(args.workdir), progress=not args.quiet)
    if args.plot:
        from lfo.app.timescales_plot import plot_responses

        plot_responses(result, args.plot)
    if args.json:
        print_json(to_json(result, protocol))
    else:
        _print_table(result)
        if args.plot:
            print(f"wrote {args.plot}")
    return 0


def _first_bin_cell(first) -> str:
    """'< X ms' (a bound) or '= X ms' (deterministic) of a FastRelaxation, '-' without one."""
    if first is None or first.tau_max is None:
        return "-"
    return f"{'=' if first.dof == 0 else '<'} {first.tau_max * 1e3:.3g} ms"


def to_json(result: dict, protocol) -> dict:
    import dataclasses

    return {"protocol": dataclasses.asdict(protocol), "paper_s": result["paper"],
            "routes": {name: r.to_dict() for name, r in result.items() if name != "paper"}}


def _print_table(result: dict) -> None:
    from lfo.app.timescales import FIRST_BIN

    routes = [name for name in result if name != "paper"]
    paper = result["paper"]
    header = f"{'scale':<10}" + "".join(f"{name:>24}" for name in routes) + f"{'paper scaling':>28}"
    print(header)
    for scale, (label, formula) in LABELS.items():
        cells = []
        for name in routes:
            value, err = result[name].times.get(scale), result[name].errors.get(scale)
            mark = "" if result[name].resolved.get(scale, True) else "?"
            if value is None:
                cells.append(f"{'-':>24}")
            elif err is None:
                cells.append(f"{value * 1e3:>20.4g} ms{mark:1}")
            else:
                cells.append(f"{value * 1e3:>11.4g} ± {err * 1e3:<6.2g}ms{mark:1}")
        scaling = f"{paper[scale] * 1e3:>11.4g} ms ({formula})" if formula else f"{'-':>12}"
        print(f"{label:<10}" + "".join(cells) + scaling)
        if scale in FIRST_BIN:
            print(f"{'  1st bin':<10}" + "".join(f"{_first_bin_cell(result[name].first_bin.get(scale)):>24}"
                                                 for name in routes))
    print(f"(tau_heat: the exp fit's tau of the kinetic energy after a step; tau_osc = 1/omega and tau_lfo = the "
          f"decay time of z_CM's damped cosine after a step; tau_diss = E(0)/|dE/dt(0)|, the initial cooling time of "
          f"the fluctuation energy after the plate stops: tau (c + a)/a of its exp fit, for the modes K0/|dK/dt(0)|. "
          f"modes: the sums of the fixed plate's modes fitted alike, no error (deterministic). eps = 1 - e^2 = "
          f"{paper['epsilon']:.4g}; errors: one standard error, jackknife over the windows where there are >= 3; ?: "
          "unresolved, the 95 % interval includes 0; 1st bin: tau_heat from the first drive period, where the "
          "remaining fraction of the step is (tau/w)(1 - exp(-w/tau)): '< X' its one-sided 95 % upper bound over the "
          "windows, '= X' a deterministic route's time with the same fraction; lfo.analysis.fast_relaxation)")
    named = result["modes"].named if "modes" in result else None
    if named is not None:
        cells = ", ".join(f"{scale} {'-' if named.get(scale + '_s') is None else format(1e3 * named[scale + '_s'], '.4g') + ' ms'}"
                          for scale in LABELS)
        print(f"named modes ({named['source']}; not the protocol's responses: tau_osc = 1/|Im lambda_LFO|, tau_lfo = "
              f"-1/Re lambda_LFO, tau_heat and tau_diss = -1/Re lambda of the slowest thermal and dissipative mode, as "
              f"lfo eigen and lfo run report them): {cells}")
    for name in routes:
        for note in result[name].notes:
            print(f"{name}: {note}")
