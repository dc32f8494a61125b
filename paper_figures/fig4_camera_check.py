"""Paper Fig. 4: z_CM(t) of the grains against z_CM(t) of their rendered images.

    python -m paper_figures.fig4_camera_check [--run RUN.h5] [--out-dir out/paper_figures]

The particle run (``--run`` with frames; default: 45 s of the default scene, frames at 500 Hz
after its 5 s transient) is rendered and read back as for Fig. 3, once by the paper's method and
once with the line-of-sight correction for grains stacked in depth (``--unstack`` with κ of the
rendered grains at the read's threshold, lfo.camera.render.grain_fill). Drawn: the z_CM(t)
over WINDOW_S seconds, with an inset of three drive periods. Printed and written to
fig4_camera_check_summary.csv: for each reading, the mean over-prediction of the image z_CM,
the correlation of the raw signals and of the signals low-passed at the analysis's f_c, and
f_LFO of each (lfo analysis). fig4_camera_check.csv holds t and the z_CM (m).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from paper_figures.fig3_camera import camera_round_trip, particle_run_with_frames

WINDOW_S = 3.0


def compare(run: Path, camera: Path, unstacked: Path | None = None) -> dict:
    """The z_CM(t) on the frames' times and the numbers of the check (``_unstacked``: of the second
    reading, if given)."""
    from lfo.analysis.pipeline import analyze
    from lfo.analysis.decorrelation import lowpass
    from lfo.core.runfile import RunFile

    with RunFile(run) as rf:
        t = rf.frame_times
        index = np.rint(t * rf.fs).astype(int)
        z_grains = rf.timeseries("z_cm")[index]
        scene = rf.scene
    with RunFile(camera) as cam:
        z_image = cam.timeseries("z_cm")
    fs = 1.0 / np.median(np.diff(t))
    grains, image = analyze(z_grains, fs, scene=scene), analyze(z_image, fs, scene=scene)
    f_c = grains.f_c_hz or scene.f_c(0.0)
    low = [lowpass(z - z.mean(), fs, f_c) for z in (z_grains, z_image)]
    return {"t": t, "z_grains": z_grains, "z_image": z_image,
            "mean_overprediction_m": float(z_image.mean() - z_grains.mean()),
            "correlation_raw": float(np.corrcoef(z_grains, z_image)[0, 1]),
            "correlation_lowpassed": float(np.corrcoef(*low)[0, 1]), "f_c_hz": f_c,
            "f_lfo_grains_hz": grains.f_lfo_hz, "f_lfo_grains_err_hz": grains.f_lfo_err_hz,
            "f_lfo_image_hz": image.f_lfo_hz, "f_lfo_image_err_hz": image.f_lfo_err_hz,
            "f0_hz": scene.driving.frequency, **(_unstacked(unstacked, z_grains, fs, scene) if unstacked else {})}


def _unstacked(camera: Path, z_grains, fs: float, scene) -> dict:
    from lfo.analysis.pipeline import analyze
    from lfo.core.runfile import RunFile

    with RunFile(camera) as cam:
        z = cam.timeseries("z_cm")
        kappa = float(cam.stats["unstack_fill"])
    result = analyze(z, fs, scene=scene)
    return {"z_image_unstacked": z, "unstack_kappa": kappa,
            "mean_overprediction_unstacked_m": float(z.mean() - z_grains.mean()),
            "correlation_raw_unstacked": float(np.corrcoef(z_grains, z)[0, 1]),
            "f_lfo_image_unstacked_hz": result.f_lfo_hz}


def draw(c: dict):
    from lfo.analysis.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    keep = c["t"] < c["t"][0] + WINDOW_S
    t = c["t"][keep] - c["t"][0]
    ax.plot(t, c["z_grains"][keep] * 1e3, color="C0", lw=0.8, label="from the particle positions")
    ax.plot(t, c["z_image"][keep] * 1e3, color="C3", lw=0.8, label="from the density profile (images)")
    if "z_image_unstacked" in c:
        ax.plot(t, c["z_image_unstacked"][keep] * 1e3, color="C2", lw=0.6, alpha=0.8,
                label=f"images, line-of-sight corrected (kappa = {c['unstack_kappa']:.3f})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("z_CM above the plate's mean position (mm)")
    ax.legend(loc="upper left", fontsize=8)
    inset = ax.inset_axes([0.62, 0.62, 0.36, 0.34])
    zoom = t < 3.0 / c["f0_hz"]
    inset.plot(t[zoom] * 1e3, c["z_grains"][keep][zoom] * 1e3, color="C0", marker=".", lw=0.8)
    inset.plot(t[zoom] * 1e3, c["z_image"][keep][zoom] * 1e3, color="C3", marker=".", lw=0.8)
    if "z_image_unstacked" in c:
        inset.plot(t[zoom] * 1e3, c["z_image_unstacked"][keep][zoom] * 1e3, color="C2", marker=".", lw=0.6)
    inset.set_xlabel("t (ms): three drive periods", fontsize=7)
    inset.tick_params(labelsize=7)
    ax.set_title(f"mean over-prediction {c['mean_overprediction_m'] * 1e3:+.3f} mm; correlation "
                 f"{c['correlation_raw']:.3f} (raw), {c['correlation_lowpassed']:.3f} (below {c['f_c_hz']:.1f} Hz)"
                 + (f"; line-of-sight corrected: {c['mean_overprediction_unstacked_m'] * 1e3:+.3f} mm, "
                    f"{c['correlation_raw_unstacked']:.3f} (raw)" if "z_image_unstacked" in c else ""),
                 fontsize=9)
    fig.tight_layout()
    return fig


def _read_unstacked(run: Path, info: dict, result, folder: Path) -> Path:
    """The same movie read again with --unstack κ, κ of the rendered grains at the first reading's threshold."""
    from lfo.camera.profile import measure
    from lfo.camera.render import grain_fill
    from lfo.core.runfile import RunFile

    with RunFile(run) as rf:
        scene = rf.scene
    kappa = grain_fill(info["camera"], scene.radius, result.threshold)
    return measure(info["out"], folder / f"{run.stem}_camera_unstacked.h5", fps=info["frame_rate"],
                   mm_per_px=result.plate.m_per_px * 1e3, scene=scene, overwrite=True, unstack=kappa).path


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--run", type=Path, default=None, help="particle run with frames (lfo particles --frames)")
    parser.add_argument("--camera", type=Path, default=None, help="its camera run file, if already read back")
    parser.add_argument("--unstacked", type=Path, default=None,
                        help="with --camera: its reading with --unstack, if already made")
    parser.add_argument("--out-dir", type=Path, default=Path("out/paper_figures"))
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    run = args.run or particle_run_with_frames(args.out_dir / "fig4_run.h5", 45.0)
    unstacked = args.unstacked
    if args.camera:
        camera = args.camera
    else:
        info, result = camera_round_trip(run, args.out_dir)
        camera = result.path
        unstacked = _read_unstacked(run, info, result, args.out_dir)
    from lfo.analysis.plotting import save_figure

    c = compare(run, camera, unstacked)
    fig = draw(c)
    fig.savefig(args.out_dir / "fig4_camera_check.pdf")
    save_figure(fig, args.out_dir / "fig4_camera_check.png")
    columns = [c["t"], c["z_grains"], c["z_image"]] + ([c["z_image_unstacked"]] if unstacked else [])
    np.savetxt(args.out_dir / "fig4_camera_check.csv", np.column_stack(columns), delimiter=",", comments="",
               header="t_s,z_cm_grains_m,z_cm_image_m" + (",z_cm_image_unstacked_m" if unstacked else ""))
    summary = {k: v for k, v in c.items() if not isinstance(v, np.ndarray)}
    with open(args.out_dir / "fig4_camera_check_summary.csv", "w") as fh:
        fh.write(",".join(summary) + "\n" + ",".join(f"{v}" for v in summary.values()) + "\n")
    for key, value in summary.items():
        print(f"{key:28s} {value}")


if __name__ == "__main__":
    main()
