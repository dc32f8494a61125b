"""The paper's Fig. 3 from a camera run file: (a) frames over one drive period, (b) the
kymograph of the density profile, (c) the time-averaged density profile."""

from __future__ import annotations

import numpy as np

from lfo.core.runfile import RunFile

KYMOGRAPH_S = 1.0      # seconds of the profile shown in (b)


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
            "rows": slice(top, len(z)), "m_per_px": float(stats["m_per_px"]),
            "roi": stats["roi"].astype(int)}


def plot_fig3(run_path, out, stills=None, stills_t=None) -> dict:
    """Draw Fig. 3 to ``out``; ``stills`` (k, rows, cols) are ROI frames over one drive period.
    Returns the arrays behind it (:func:`fig3_data`)."""
    from lfo.analysis.plotting import save_figure

    fig, d = draw_fig3(run_path, stills, stills_t)
    save_figure(fig, out)
    return d


def draw_fig3(run_path, stills=None, stills_t=None):
    """The Fig. 3 matplotlib figure and its data."""
    from lfo.analysis.plotting import pyplot

    d = fig3_data(run_path)
    rows = d["rows"]
    z_mm = d["z"][rows] * 1e3
    plt = pyplot()
    k = 0 if stills is None else len(stills)
    strip = (np.concatenate([np.pad(s[rows], ((0, 0), (0, 3))) for s in stills], axis=1) if k
             else np.zeros((len(z_mm), 1)))
    px_mm = d["m_per_px"] * 1e3
    width_a = strip.shape[1] * px_mm / (z_mm[0] - z_mm[-1])        # (a) drawn at equal scale in x and z
    fig = plt.figure(figsize=(5 * width_a + 8, 6))
    grid = fig.add_gridspec(1, 3, width_ratios=[5 * width_a, 5.5, 2], wspace=0.25)
    ax_a = fig.add_subplot(grid[0])
    if k:
        ax_a.imshow(strip, cmap="gray", aspect="auto", interpolation="nearest",
                    extent=(0, strip.shape[1] * px_mm, z_mm[-1], z_mm[0]))
        ax_a.set_xticks([(i + 0.5) * strip.shape[1] * px_mm / k for i in range(k)])
        ax_a.set_xticklabels([f"{1e3 * (t - stills_t[0]):.0f}" for t in stills_t], fontsize=7)
        ax_a.set_xlabel("t (ms)")
    ax_a.set_ylabel("z above the plate's mean position (mm)")
    ax_a.set_title("(a) one drive period")
    ax_a.set_ylim(z_mm[-1], z_mm[0])
    ax_b = fig.add_subplot(grid[1], sharey=ax_a)
    ax_b.imshow(d["kymograph"][rows], aspect="auto", cmap="magma", origin="upper", interpolation="nearest",
                extent=(d["t"][0], d["t"][-1], z_mm[-1], z_mm[0]), vmin=0, vmax=1)
    ax_b.plot(d["t"], d["z_cm"] * 1e3, color="c", lw=0.8, label="z_CM")
    ax_b.plot(d["t"], d["plate_z"] * 1e3, color="w", lw=0.6, label="plate (fit)")
    ax_b.set_ylim(z_mm[-1], z_mm[0])
    ax_b.set_xlabel("t (s)")
    ax_b.set_title("(b) density profile")
    ax_b.legend(fontsize=7, loc="upper right")
    ax_c = fig.add_subplot(grid[2], sharey=ax_a)
    ax_c.plot(d["density"][rows], z_mm, color="k")
    ax_c.set_xlabel("grain fraction of the row")
    ax_c.set_title("(c) time average")
    ax_c.set_ylim(z_mm[-1], z_mm[0])
    return fig, d
