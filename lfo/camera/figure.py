"""The paper's Fig. 3 from a camera run file: (a) frames over one drive period, (b) the
kymograph of the density profile, (c) the time-averaged density profile.

(a) shows STILLS frames (the ROI) spread over the drive period that begins at the fitted plate's
first upward zero crossing, t_up = ((−φ) mod 2π) / ω0 for plate_z = a sin(ω0 t + φ), labelled
by t − t_up, the plate's phase in time (a plate fixed with ``--plate ROW`` has no phase: then
from the first frame). They are read again from the input the camera file names.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lfo.core.runfile import RunFile

KYMOGRAPH_S = 1.0      # seconds of the profile shown in (b)
STILLS = 6             # frames over one drive period in (a)


def drive_period_stills(run_path, count: int = STILLS) -> tuple[np.ndarray, np.ndarray]:
    """``count`` ROI frames (k, rows, cols) over the drive period from the plate's first upward zero
    crossing (each the first frame at or after t_up + j T / count), and their times after it (s),
    read from the camera file's input."""
    from lfo.camera.profile import OPTIONS_ATTR
    from lfo.camera.read import open_frames
    from lfo.core.errors import UserError

    with RunFile(run_path) as rf:
        options = json.loads(rf.provenance[OPTIONS_ATTR])
        stats = rf.stats
        total = rf.snapshot_times.size
    fps, f0 = options["fps"], options["f0"]
    omega = 2 * math.pi * f0
    t_up = ((-float(stats["plate_phase"])) % (2 * math.pi)) / omega if int(stats["plate_fitted"]) else 0.0
    index = np.unique(np.ceil((t_up + np.arange(count) / (count * f0)) * fps - 1e-9).astype(int))
    index = index[index < total]
    source = Path(options["source"])
    if not source.exists():
        raise UserError(f"the input {str(source)!r} of {str(run_path)!r} is gone: Fig. 3a shows its frames")
    x0, x1, z0, z1 = (int(v) for v in stats["roi"])
    frames = next(iter(open_frames(source, int(index[-1]) + 1)))
    return frames[index, z0:z1, x0:x1].copy(), index / fps - t_up


def fig3_data(run_path, kymograph_s: float = KYMOGRAPH_S) -> dict:
    """Arrays behind Fig. 3 (SI): t, z, kymograph density (rows, frames), the mean profile, the rows kept."""
    with RunFile(run_path) as rf:
        stats = rf.stats
        fs = rf.fs
        n = min(int(round(kymograph_s * fs)), rf.snapshot_times.size)
        t = rf.snapshot_times[:n]
        kymo = rf.snapshot("grain_pixels", 0, n) / float(stats["roi_width_px"])
        z_cm = rf.timeseries("z_cm")[:n]
        plate = rf.timeseries("plate_z")[:n]
    z = stats["profile_z"]
    density = stats["profile_density"]
    seen = np.flatnonzero(np.nan_to_num(density) > 0.02)
    margin = int(round(5e-3 / float(stats["m_per_px"])))          # 5 mm above the densest rows seen
    top = max(int(seen[0]) - margin, 0) if seen.size else 0
    return {"t": t, "z": z, "kymograph": kymo.T, "z_cm": z_cm, "plate_z": plate, "density": density,
            "rows": slice(top, len(z)), "m_per_px": float(stats["m_per_px"])}


def plot_fig3(run_path, out) -> dict:
    """Draw Fig. 3 to ``out``. Returns the arrays behind it (:func:`fig3_data`)."""
    from lfo.analysis.plotting import save_figure

    fig, d = draw_fig3(run_path)
    save_figure(fig, out)
    return d


def draw_fig3(run_path):
    """The Fig. 3 matplotlib figure and its data."""
    from lfo.analysis.plotting import pyplot

    d = fig3_data(run_path)
    stills, stills_t = drive_period_stills(run_path)
    rows = d["rows"]
    z_mm = d["z"][rows] * 1e3
    plt = pyplot()
    k = len(stills)
    strip = np.concatenate([np.pad(s[rows], ((0, 0), (0, 3))) for s in stills], axis=1)
    px_mm = d["m_per_px"] * 1e3
    width_a = strip.shape[1] * px_mm / (z_mm[0] - z_mm[-1])        # (a) drawn at equal scale in x and z
    fig = plt.figure(figsize=(5 * width_a + 9, 6))
    grid = fig.add_gridspec(1, 5, width_ratios=[5 * width_a, 5.5, 0.2, 0.7, 2], wspace=0.08)   # [3]: bar's label
    ax_a = fig.add_subplot(grid[0])
    ax_a.imshow(strip, cmap="gray", aspect="auto", interpolation="nearest",
                extent=(0, strip.shape[1] * px_mm, z_mm[-1], z_mm[0]))
    ax_a.set_xticks([(i + 0.5) * strip.shape[1] * px_mm / k for i in range(k)])
    ax_a.set_xticklabels([f"{1e3 * t:.1f}" for t in stills_t], fontsize=7)
    ax_a.set_xlabel("t after the plate's upward zero crossing (ms)")
    ax_a.set_ylabel("z above the plate's mean position (mm)")
    ax_a.set_title("(a) one drive period")
    ax_a.set_ylim(z_mm[-1], z_mm[0])
    ax_b = fig.add_subplot(grid[1], sharey=ax_a)
    image = ax_b.imshow(d["kymograph"][rows], aspect="auto", cmap="magma", origin="upper",
                        interpolation="nearest", extent=(d["t"][0], d["t"][-1], z_mm[-1], z_mm[0]), vmin=0, vmax=1)
    ax_b.plot(d["t"], d["z_cm"] * 1e3, color="c", lw=0.8, label="z_CM")
    ax_b.plot(d["t"], d["plate_z"] * 1e3, color="w", lw=0.6, label="plate (fit)")
    ax_b.set_ylim(z_mm[-1], z_mm[0])
    ax_b.set_xlabel("t (s)")
    ax_b.set_title("(b) density profile")
    ax_b.legend(fontsize=7, loc="upper right")
    ax_b.tick_params(labelleft=False)
    bar = fig.colorbar(image, cax=fig.add_subplot(grid[2]))
    bar.set_label("grain fraction of the row", fontsize=8)
    ax_c = fig.add_subplot(grid[4], sharey=ax_a)
    ax_c.plot(d["density"][rows], z_mm, color="k")
    ax_c.set_xlabel("grain fraction of the row")
    ax_c.set_title("(c) time average")
    ax_c.set_ylim(z_mm[-1], z_mm[0])
    ax_c.tick_params(labelleft=False)
    return fig, d
