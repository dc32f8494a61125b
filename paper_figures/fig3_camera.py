"""Paper Fig. 3 from a rendered default-scene run read back through the camera route.

The camera figures (3 and 4) share one particle run of the default scene with frames at
FRAME_RATE over RECORD_S seconds after its transient (the paper's acquisition, 2 min at
500 fps; the quick grid: QUICK_RECORD_S at QUICK_FRAME_RATE after a 2 s transient: the
shortest record whose f_LFO the analysis finds in every 16 s piece of studies/camera_round_trip.py's
runs), rendered at PX_PER_MM
(lfo.camera.render; H.264, the quick grid a TIFF stack) and read back (lfo.camera.profile) by
the paper's row average and with the line-of-sight correction. Run, movie and camera files
are kept in the sweep store's ``camera/`` folder and reused by the next ``lfo figures``.

Fig. 3 (lfo.camera.figure): (a) frames over one drive period from the plate's upward zero
crossing, (b) the kymograph of the density profile with z_CM and the fitted plate, (c) the
time-averaged density profile. Writes fig3_camera.png, .pdf, .csv (z, time-averaged density)
and fig3_camera_kymograph.csv (t, z_CM, plate, then the density of each row).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from paper_figures.common import FigureInput, save

NUMBER = 3
USES_GRID = False       # the camera figures make their own run (camera_files)
PX_PER_MM = 10.0
FRAME_RATE = 500.0
RECORD_S = 120.0
QUICK_RECORD_S, QUICK_FRAME_RATE, QUICK_TRANSIENT_S = 16.0, 250.0, 2.0


@dataclass(frozen=True)
class CameraFiles:
    """The particle run with frames, its movie and the camera run files of both readings."""

    run: Path
    movie: Path
    camera: Path
    unstacked: Path


def camera_files(data: FigureInput) -> CameraFiles:
    """The camera figures' run, rendered and read back both ways, in ``data.store``/camera (module
    docstring); what is there already is reused."""
    from lfo.core.scene import Scene
    from particles.simulate import simulate

    folder = Path(data.store) / "camera"
    folder.mkdir(parents=True, exist_ok=True)
    scene = Scene.default()
    record, rate, suffix = (QUICK_RECORD_S, QUICK_FRAME_RATE, ".tif") if data.quick else (RECORD_S, FRAME_RATE, ".mp4")
    if data.quick:
        scene = scene.with_values({"run.transient": QUICK_TRANSIENT_S})
    run = folder / f"default_{record:g}s_{rate:g}fps.h5"
    if not run.exists():
        simulate(scene, out=run, duration=scene.run.transient + record, progress=False,
                 frames=(rate, scene.run.transient, None))
    movie = folder / f"{run.stem}_movie{suffix}"
    camera, unstacked = folder / f"{run.stem}_camera.h5", folder / f"{run.stem}_camera_unstacked.h5"
    read_back(run, movie, camera, unstacked)
    return CameraFiles(run, movie, camera, unstacked)


def read_back(run: Path, movie: Path, camera: Path, unstacked: Path | None, defects: dict | None = None) -> None:
    """Render ``run`` to ``movie`` at PX_PER_MM (with camera ``defects``) and read it into ``camera`` by
    the paper's method and into ``unstacked`` (unless None) with --unstack κ, κ of the rendered grains at
    the first reading's threshold (lfo.camera.render.grain_fill), re-weighed from the first reading's stored
    grain pixels (lfo.camera.profile.reweigh: the movie is decoded once); each step skipped when its file is
    there."""
    from lfo.camera.profile import measure, reweigh
    from lfo.camera.render import Camera, grain_fill, render_run
    from lfo.core.runfile import RunFile

    with RunFile(run) as rf:
        scene = rf.scene
        fps = round(1.0 / float(np.median(np.diff(rf.frame_times))), 6)
    if not movie.exists():
        part = movie.with_name("part_" + movie.name)           # a movie is complete once it has its name
        render_run(run, part, dict(px_per_mm=PX_PER_MM, **(defects or {})), progress=False)
        part.replace(movie)
    read = dict(fps=fps, mm_per_px=1.0 / PX_PER_MM, scene=scene, progress=False, overwrite=True)
    if not camera.exists():
        measure(movie, camera, **read)
    if unstacked is not None and not unstacked.exists():
        with RunFile(camera) as cam:
            level = float(cam.stats["threshold"])
        reweigh(camera, unstacked, grain_fill(Camera.for_scene(scene, PX_PER_MM), scene.radius, level), overwrite=True)


def record_label(data: FigureInput) -> str:
    """The camera figures' record, for their titles."""
    return (f"(QUICK: {QUICK_RECORD_S:g} s at {QUICK_FRAME_RATE:g} fps, TIFF)" if data.quick
            else f"({RECORD_S:g} s at {FRAME_RATE:g} fps, H.264)")


def draw(data: FigureInput) -> list:
    from lfo.camera.figure import draw_fig3

    files = camera_files(data)
    fig, d = draw_fig3(files.camera)
    fig.suptitle(f"Fig. 3: the default scene rendered at {PX_PER_MM:g} px/mm and read back {record_label(data)}",
                 fontsize=10)
    paths = save(fig, data.out, "fig3_camera", tight=False)          # its own layout
    paths.append(data.out / "fig3_camera.csv")
    np.savetxt(paths[-1], np.column_stack([d["z"], d["density"]]), delimiter=",",
               header="z_m,grain_fraction_of_row_time_averaged_above_plate", comments="")
    paths.append(data.out / "fig3_camera_kymograph.csv")
    header = "t_s,z_cm_m,plate_z_m," + ",".join(f"{z:.6g}" for z in d["z"][d["rows"]])
    np.savetxt(paths[-1], np.column_stack([d["t"], d["z_cm"], d["plate_z"], d["kymograph"][d["rows"]].T]),
               delimiter=",", header=header, comments="", fmt="%.6g")
    return paths
