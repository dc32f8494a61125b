"""``lfo particles``: the event-driven hard-sphere simulation of a scene, to a run file.

    lfo particles [SCENE] --duration T --out RUN.h5 [--snapshots K] [--force] [--quiet]
                  [--frames RATE [--frames-from T0] [--frames-to T1]]
    lfo particles --resume RUN.h5 [--duration T]

Shows a progress bar (simulated time, events per CPU-second, ETA). Ctrl-C, SIGTERM or a kill
leaves RUN.h5.part with every block up to the last checkpoint; ``--resume`` continues it and
gives the same trajectory as an uninterrupted run. ``--resume RUN.h5 --duration LONGER`` extends
a finished run (bitwise the run of the longer duration); a shorter duration is refused. The work is done by
:func:`particles.simulate.simulate`.
"""

from __future__ import annotations

import sys

from lfo.app.commands.common import add_scene_argument, load_scene
from lfo.core.errors import UserError


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "particles", help="event-driven particle simulation (z_CM(t), snapshots) to a run file",
        description="Simulate SCENE with the event-driven hard-sphere engine and write z_CM(t), "
                    "the plate position, the kinetic energy, event counts and optional "
                    "snapshots to an HDF5 run file.")
    add_scene_argument(parser)
    parser.add_argument("--out", metavar="RUN.h5", help="run file to write (RUN.h5.part while running)")
    parser.add_argument("--resume", metavar="RUN.h5",
                        help="continue the interrupted run RUN.h5(.part) from its last checkpoint, "
                             "or extend the finished RUN.h5 to a longer --duration")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time in s (default: the scene's run.duration)")
    parser.add_argument("--snapshots", type=int, default=None, metavar="K",
                        help="write positions and velocities every K samples")
    parser.add_argument("--frames", type=float, default=None, metavar="RATE",
                        help="store all positions at the camera rate RATE (Hz, dividing run.sample_rate) "
                             "for `lfo render`")
    parser.add_argument("--frames-from", type=float, default=None, metavar="T0",
                        help="first frame time (s; default 0)")
    parser.add_argument("--frames-to", type=float, default=None, metavar="T1",
                        help="frames before this time (s; default the end of the run)")
    parser.add_argument("--checkpoint", type=float, default=1.0, metavar="SECONDS",
                        help="simulated seconds between checkpoints (default 1)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing run file")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    from particles.simulate import simulate

    if args.resume is not None:
        if args.scene is not None or args.out is not None or args.set:
            raise UserError("--resume RUN.h5 takes its scene and output from RUN.h5; "
                            "give neither SCENE, --set nor --out")
        if args.frames is not None:
            raise UserError("--frames is fixed when a run starts; --resume continues the frames it began with")
        target = args.resume
        call = dict(resume=args.resume, duration=args.duration)
    else:
        if args.out is None:
            raise UserError("--out RUN.h5 is required (or --resume RUN.h5)")
        target = args.out
        if args.frames is None and (args.frames_from is not None or args.frames_to is not None):
            raise UserError("--frames-from / --frames-to need --frames RATE")
        call = dict(scene=load_scene(args.scene, args.set), out=args.out, duration=args.duration,
                    snapshots_every=args.snapshots, checkpoint_interval=args.checkpoint,
                    overwrite=args.force,
                    frames=None if args.frames is None else (args.frames, args.frames_from, args.frames_to))
    try:
        path = simulate(progress=not args.quiet, **call)
    except KeyboardInterrupt:
        print(f"interrupted; continue with: lfo particles --resume {target}", file=sys.stderr)
        raise
    from lfo.core.runlog import log_path

    print(f"wrote {path} (log {log_path(path)})")
    return 0
