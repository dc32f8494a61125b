"""Paper Fig. 3 from a rendered default-scene run read back through the camera route.

    python -m paper_figures.fig3_camera [--run RUN.h5] [--out-dir out/paper_figures]

A particle run with camera frames (``--run``; default: 8 s of the default scene, frames at
500 Hz after its 5 s transient, simulated into the output folder, reused when there) is
rendered as H.264 at 10 px/mm (lfo.camera.render) and read back (lfo.camera.profile):
(a) frames over one drive period, (b) the kymograph of the density profile with z_CM and the
fitted plate, (c) the time-averaged density profile. Writes fig3_camera.png, .pdf,
fig3_camera_profile.csv (z, time-averaged density) and fig3_camera_kymograph.csv (t, z_CM,
plate, then the density of each row).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

PX_PER_MM = 10.0
FRAME_RATE = 500.0


def particle_run_with_frames(path: Path, duration: float, start: float | None = None) -> Path:
    """The particle run at ``path``, simulated (default scene, frames at FRAME_RATE from ``start``,
    default the scene's transient) unless it exists."""
    from lfo.core.scene import Scene
    from particles.simulate import simulate

    if path.exists():
        return path
    scene = Scene.default()
    start = scene.run.transient if start is None else start
    return simulate(scene, out=path, duration=duration, frames=(FRAME_RATE, start, None))


def camera_round_trip(run: Path, folder: Path, defects: dict | None = None):
    """Render ``run``'s frames to ``folder``/movie.mp4 and read them back into ``folder``/camera.h5."""
    from lfo.camera.profile import measure
    from lfo.camera.render import render_run
    from lfo.core.runfile import RunFile

    movie = folder / f"{run.stem}_movie.mp4"
    info = render_run(run, movie, dict(px_per_mm=PX_PER_MM, **(defects or {})))
    with RunFile(run) as rf:
        scene = rf.scene
    result = measure(movie, folder / f"{run.stem}_camera.h5", fps=info["frame_rate"], mm_per_px=1.0 / PX_PER_MM,
                     scene=scene, overwrite=True)
    return info, result


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--run", type=Path, default=None, help="particle run with frames (lfo particles --frames)")
    parser.add_argument("--out-dir", type=Path, default=Path("out/paper_figures"))
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    run = args.run or particle_run_with_frames(args.out_dir / "fig3_run.h5", 8.0)
    from lfo.camera.figure import draw_fig3
    from lfo.analysis.plotting import save_figure

    info, result = camera_round_trip(run, args.out_dir)
    fig, d = draw_fig3(result.path, result.stills, result.stills_t)
    fig.savefig(args.out_dir / "fig3_camera.pdf")
    save_figure(fig, args.out_dir / "fig3_camera.png")
    np.savetxt(args.out_dir / "fig3_camera_profile.csv", np.column_stack([d["z"], d["density"]]), delimiter=",",
               header="z_m,grain_fraction_of_row_time_averaged_above_plate", comments="")
    header = "t_s,z_cm_m,plate_z_m," + ",".join(f"{z:.6g}" for z in d["z"][d["rows"]])
    np.savetxt(args.out_dir / "fig3_camera_kymograph.csv",
               np.column_stack([d["t"], d["z_cm"], d["plate_z"], d["kymograph"][d["rows"]].T]),
               delimiter=",", header=header, comments="", fmt="%.6g")
    print(f"rendered {info['frames']} frames at {info['fps_render']:.0f} frames/s; read back at "
          f"{result.fps:.0f} frames/s; wrote fig3_camera.png/.pdf/.csv in {args.out_dir}")


if __name__ == "__main__":
    main()
