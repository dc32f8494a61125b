"""``lfo camera INPUT --fps 500 --mm-per-px S [--roi x0:x1,z0:z1] [--threshold auto|VALUE] [--invert]
[--plate auto|ROW] [--f0 HZ] [--scene SCENE] --out cam.h5 [--plot fig3.png]``;
``lfo camera --resume cam.h5 [--plot fig3.png]``.

z_CM(t) from a camera's front-view frames as the experiment measures it (paper §II, Fig. 3;
lfo.camera.profile): INPUT is a video (mp4, avi, ...), a multi-page TIFF or a folder of
PNG/JPG/BMP frames, read in chunks. Each frame's horizontal average of the black-and-white
image is its density profile and z_CM that profile's centre of mass above the plate's mean
position; ``--plate auto`` finds the plate's edge in every frame and fits the drive's
amplitude and phase at f0. The output is a run file that ``lfo analyze`` and ``lfo profile``
read like any other route's. ``--scene`` gives the experiment's grains, column and drive
(a scene TOML or a run file; default: the built-in scene); ``--f0`` overrides its drive.
A long acquisition shows its progress; Ctrl-C leaves cam.h5.part with every finished block of
frames, and ``--resume cam.h5`` reads on from there with the input and options it began with
(the same run file as an uninterrupted read).
"""

from __future__ import annotations


def register(subparsers) -> None:
    parser = subparsers.add_parser("camera", help="z_CM(t) from front-view video or images (the experiment's route)",
                                   description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("input", metavar="INPUT", nargs="?", default=None,
                        help="video, multi-page TIFF or folder of PNG/JPG/BMP frames")
    parser.add_argument("--fps", type=float, default=None, help="the camera's frame rate (Hz); required")
    parser.add_argument("--mm-per-px", type=float, default=None, metavar="S", help="image scale (mm per pixel); required")
    parser.add_argument("--roi", default=None, metavar="x0:x1,z0:z1",
                        help="columns and rows (from the top) of the column; default the whole frame")
    parser.add_argument("--threshold", default="auto", metavar="auto|VALUE",
                        help="grey level above which a pixel is grain (default auto: Otsu)")
    parser.add_argument("--invert", action="store_true", help="grains are darker than the background")
    parser.add_argument("--plate", default="auto", metavar="auto|ROW",
                        help="find and fit the plate edge (default), or the frame row of its top surface")
    parser.add_argument("--unstack", type=float, default=None, metavar="K",
                        help="correct z_CM for grains stacked along the line of sight; K = the fraction of a "
                             "lone grain's disc that reads as grain (lfo.camera.profile.row_weights)")
    parser.add_argument("--f0", type=float, default=None, metavar="HZ", help="drive frequency (default: the scene's)")
    parser.add_argument("--scene", default=None, metavar="SCENE",
                        help="the experiment's scene (TOML, or a run file whose scene it takes)")
    parser.add_argument("--out", default=None, metavar="cam.h5", help="run file to write (required)")
    parser.add_argument("--resume", default=None, metavar="cam.h5",
                        help="continue an interrupted read (its input and options come from cam.h5.part)")
    parser.add_argument("--plot", default=None, metavar="fig3.png", help="draw the paper's Fig. 3")
    parser.add_argument("--force", action="store_true", help="overwrite an existing run file")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def scene_from(path):
    """A scene from a TOML file or from a run file's stored scene (None: the default)."""
    if path is None:
        return None
    from pathlib import Path

    from lfo.core.scene import Scene
    from lfo.analysis.signal_io import RUN_SUFFIXES

    if Path(path).suffix.lower() in RUN_SUFFIXES:
        from lfo.core.runfile import RunFile

        with RunFile(path) as rf:
            return rf.scene
    return Scene.from_toml(Path(path))


#: Options that fix a read when it starts (``--resume`` takes them from the interrupted run file).
FIXED_OPTIONS = ("input", "fps", "mm_per_px", "roi", "f0", "scene", "out", "unstack")


def run(args) -> int:
    import sys

    from lfo.camera.profile import measure, resume
    from lfo.core.errors import UserError

    if args.resume is not None:
        given = [name for name in FIXED_OPTIONS if getattr(args, name) is not None]
        given += [name for name in ("invert", "force") if getattr(args, name)]
        given += [name for name in ("threshold", "plate") if getattr(args, name) != "auto"]
        if given:
            names = ", ".join("INPUT" if n == "input" else "--" + n.replace("_", "-") for n in given)
            raise UserError(f"--resume cam.h5 takes the input and options from the interrupted read; "
                            f"give none of {names}")
    elif args.input is None or args.out is None:
        raise UserError("lfo camera needs INPUT and --out cam.h5 (or --resume cam.h5)")
    try:
        if args.resume is not None:
            result = resume(args.resume, progress=not args.quiet)
        else:
            result = measure(args.input, args.out, fps=args.fps, mm_per_px=args.mm_per_px, roi=args.roi,
                             threshold=args.threshold, invert=args.invert, plate=args.plate, f0=args.f0,
                             scene=scene_from(args.scene), overwrite=args.force, progress=not args.quiet,
                             unstack=args.unstack)
    except KeyboardInterrupt:
        print(f"interrupted; continue with: lfo camera --resume {args.resume or args.out}", file=sys.stderr)
        raise
    p = result.plate
    plate = (f"plate fitted on {p.frames_used} frames: amplitude {p.amplitude * 1e3:.4g} mm, phase "
             f"{p.phase:.4g} rad, mean row {p.mean_row:.2f}, rms {p.rms_px:.2f} px" if p.fitted
             else f"plate fixed at row {p.mean_row:g}")
    print(f"wrote {result.path}: {result.frames} frames, threshold {result.threshold:g}; {plate}; "
          f"read and profiled {result.frames_read} frames at {result.fps:.0f} frames/s")
    if args.plot:
        from lfo.camera.figure import plot_fig3

        plot_fig3(result.path, args.plot)
    return 0
