"""Paper Fig. 4: z_CM(t) of the grains against z_CM(t) of their rendered images.

The camera figures' run (paper_figures.fig3_camera.camera_files: the default scene, frames at
500 Hz over 2 min after its transient, rendered and read back once by the paper's method and
once with the line-of-sight correction for grains stacked in depth). Drawn: the z_CM(t) over
WINDOW_S seconds, with an inset of three drive periods. Written to fig4_camera_check_summary.csv:
for each reading, the mean over-prediction of the image z_CM, the correlation of the raw signals
and of the signals low-passed at the analysis's f_c, and f_LFO of each (lfo.analysis.pipeline;
studies/camera_round_trip.py gives their scatter over seeds). fig4_camera_check.csv holds t and
the z_CM (m).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paper_figures.common import FigureInput, save
from paper_figures.fig3_camera import camera_files, record_label

NUMBER = 4
USES_GRID = False
WINDOW_S = 3.0


def compare(run: Path, camera: Path, unstacked: Path) -> dict:
    """The z_CM(t) on the frames' times and the numbers of the check (``_unstacked``: of the reading
    with the line-of-sight correction)."""
    from lfo.analysis.pipeline import analyze
    from lfo.core.runfile import RunFile
    from paper_figures.camera_round_trip import correlations

    with RunFile(run) as rf:
        t = rf.frame_times
        index = np.rint(t * rf.fs).astype(int)
        z_grains = rf.timeseries("z_cm")[index]
        scene = rf.scene
    with RunFile(camera) as cam:
        z_image = cam.timeseries("z_cm")
    with RunFile(unstacked) as cam:
        z_unstacked = cam.timeseries("z_cm")
        kappa = float(cam.stats["unstack_fill"])
    fs = 1.0 / np.median(np.diff(t))
    grains, image, corrected = (analyze(z, fs, scene=scene) for z in (z_grains, z_image, z_unstacked))
    f_c = grains.f_c_hz or scene.f_c(0.0)
    raw, lowpassed = correlations(z_grains, z_image, fs, f_c)
    return {"t": t, "z_grains": z_grains, "z_image": z_image, "z_image_unstacked": z_unstacked,
            "mean_overprediction_m": float(z_image.mean() - z_grains.mean()),
            "correlation_raw": raw, "correlation_lowpassed": lowpassed, "f_c_hz": f_c,
            "f_lfo_grains_hz": grains.f_lfo_hz, "f_lfo_grains_err_hz": grains.f_lfo_err_hz,
            "f_lfo_image_hz": image.f_lfo_hz, "f_lfo_image_err_hz": image.f_lfo_err_hz,
            "f0_hz": scene.driving.frequency, "unstack_kappa": kappa,
            "mean_overprediction_unstacked_m": float(z_unstacked.mean() - z_grains.mean()),
            "correlation_raw_unstacked": float(np.corrcoef(z_grains, z_unstacked)[0, 1]),
            "f_lfo_image_unstacked_hz": corrected.f_lfo_hz}


def draw_check(c: dict):
    """The figure: the three z_CM(t) over WINDOW_S, the curves in the lower half of the axes and the
    inset of three drive periods (with its labels) above them."""
    from lfo.analysis.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 5))
    keep = c["t"] < c["t"][0] + WINDOW_S
    t = c["t"][keep] - c["t"][0]
    curves = (("z_grains", "C0", 0.8, "from the particle positions"),
              ("z_image", "C3", 0.8, "from the density profile (images)"),
              ("z_image_unstacked", "C2", 0.6, f"images, line-of-sight corrected (κ = {c['unstack_kappa']:.3f})"))
    for key, color, lw, label in curves:
        ax.plot(t, c[key][keep] * 1e3, color=color, lw=lw, label=label)
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + 1.1 * (high - low))             # the upper half is the legend's and the inset's
    ax.set_xlabel("t (s)")
    ax.set_ylabel("z_CM above the plate's mean position (mm)")
    ax.legend(loc="upper left", fontsize=8)
    inset = ax.inset_axes([0.6, 0.63, 0.38, 0.34])
    zoom = t < 3.0 / c["f0_hz"]
    for key, color, lw, _ in curves:
        inset.plot(t[zoom] * 1e3, c[key][keep][zoom] * 1e3, color=color, marker=".", lw=lw)
    inset.set_xlabel("t (ms): three drive periods", fontsize=7, labelpad=1)
    inset.tick_params(labelsize=7)
    ax.set_title(f"mean over-prediction {c['mean_overprediction_m'] * 1e3:+.3f} mm; correlation "
                 f"{c['correlation_raw']:.3f} (raw), {c['correlation_lowpassed']:.3f} (below {c['f_c_hz']:.1f} Hz); "
                 f"line-of-sight corrected: {c['mean_overprediction_unstacked_m'] * 1e3:+.3f} mm, "
                 f"{c['correlation_raw_unstacked']:.3f} (raw)", fontsize=8)
    return fig


def draw(data: FigureInput) -> list:
    files = camera_files(data)
    c = compare(files.run, files.camera, files.unstacked)
    fig = draw_check(c)
    d, d_corrected = (c[key] / c["f_lfo_grains_hz"] - 1 for key in ("f_lfo_image_hz", "f_lfo_image_unstacked_hz"))
    fig.suptitle(f"Fig. 4: z_CM of the grains and of their images {record_label(data)}\nf_LFO "
                 f"{c['f_lfo_grains_hz']:.2f} Hz (grains), {c['f_lfo_image_hz']:.2f} Hz ({100 * d:+.1f} %, images), "
                 f"{c['f_lfo_image_unstacked_hz']:.2f} Hz ({100 * d_corrected:+.1f} %, line-of-sight corrected)", fontsize=9)
    paths = save(fig, data.out, "fig4_camera_check")
    paths.append(data.out / "fig4_camera_check.csv")
    np.savetxt(paths[-1], np.column_stack([c["t"], c["z_grains"], c["z_image"], c["z_image_unstacked"]]),
               delimiter=",", comments="", header="t_s,z_cm_grains_m,z_cm_image_m,z_cm_image_unstacked_m")
    summary = {k: v for k, v in c.items() if not isinstance(v, np.ndarray)}
    paths.append(data.out / "fig4_camera_check_summary.csv")
    with open(paths[-1], "w") as fh:
        fh.write(",".join(summary) + "\n" + ",".join(f"{v}" for v in summary.values()) + "\n")
    return paths
