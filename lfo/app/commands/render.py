"""``lfo render RUN.h5 --out movie.mp4|movie.avi|stack.tif|frames/ [--px-per-mm S] [--fps F]``.

Draws the camera frames that ``lfo particles --frames RATE`` stored as a front-view camera
sees the column (lfo.camera.render): an orthographic projection along y, shaded discs, the
plate, a dark background; ``--blur``, ``--noise``, ``--lighting`` and ``--jitter`` add
camera defects (seeded by ``--seed``). Prints the frames, the image size and the rendering
rate.
"""

from __future__ import annotations


def register(subparsers) -> None:
    parser = subparsers.add_parser("render", help="render a particle run's frames as a front-view camera video",
                                   description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("run", metavar="RUN.h5", help="particle run file with frames (lfo particles --frames)")
    parser.add_argument("--out", required=True, metavar="OUT",
                        help="movie.mp4 (H.264), movie.avi (FFV1), stack.tif (multi-page TIFF) or a folder for PNGs")
    parser.add_argument("--px-per-mm", type=float, default=10.0, metavar="S", help="image scale (default 10 px/mm)")
    parser.add_argument("--fps", type=float, default=None, metavar="F",
                        help="playback rate written into the video (default: the frames' own rate)")
    parser.add_argument("--blur", type=float, default=0.0, metavar="SIGMA", help="Gaussian blur, sigma in px")
    parser.add_argument("--noise", type=float, default=0.0, metavar="SIGMA",
                        help="additive Gaussian noise, sigma as a fraction of full scale")
    parser.add_argument("--lighting", type=float, default=0.0, metavar="A",
                        help="uneven lighting: brightness falls linearly by A (0..1) across the frame")
    parser.add_argument("--jitter", action="store_true", help="shift each frame by -1, 0 or +1 px in x and z")
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise and the jitter")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.camera.render import render_run

    options = dict(px_per_mm=args.px_per_mm, blur_px=args.blur, noise=args.noise, lighting=args.lighting,
                   jitter=args.jitter, seed=args.seed)
    info = render_run(args.run, args.out, options, fps=args.fps, progress=not args.quiet)
    rows, cols = info["shape"]
    print(f"wrote {info['out']}: {info['frames']} frames of {cols} x {rows} px at {1e3 / args.px_per_mm:.4g} um/px "
          f"(--mm-per-px {1 / args.px_per_mm:.6g} for lfo camera); rendered at {info['fps_render']:.0f} frames/s")
    return 0
