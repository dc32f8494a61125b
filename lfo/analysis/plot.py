"""The figure of one LFO analysis: PSD with the Langevin fit, z_CM(t), xi(t0) with its envelope.

Matplotlib with the Agg back end (files only). Units on the axes: Hz, m^2/Hz (one-sided
Welch PSD), s, mm.
"""

from __future__ import annotations

import numpy as np

from lfo.analysis.pipeline import Curves
from lfo.analysis.plotting import pyplot, save_figure
from lfo.core.result import LFOResult, format_value


def plot_analysis(result: LFOResult, curves: Curves, path) -> None:
    """Write the three-panel figure of ``result`` to ``path`` (format from the suffix)."""
    plt = pyplot()
    fig = plt.figure(figsize=(11, 8.2), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=[1.15, 1])
    _psd_panel(fig.add_subplot(grid[0, :]), result, curves)
    _signal_panel(fig.add_subplot(grid[1, 0]), result, curves)
    _xi_panel(fig.add_subplot(grid[1, 1]), result, curves)
    title = f"{result.n_acquisitions} acquisition(s), {result.duration_s:.4g} s at {result.fs_hz:g} Hz, " \
            f"f0 = {result.f0_hz:g} Hz"
    if result.peak_found:
        title += (f"\nf_LFO = {format_value(result.f_lfo_hz, result.f_lfo_err_hz)} Hz,  "
                  f"τ = {format_value(result.tau_s, result.tau_err_s)} s,  "
                  f"I_LFO = {format_value(result.i_lfo, result.i_lfo_err)} m² s,  "
                  f"V_T² = {format_value(result.v_t2, result.v_t2_err)} m²/s²")
    else:
        title += f"\n{result.reason}"
    fig.suptitle(title, fontsize=10)
    save_figure(fig, path, dpi=130)


def _psd_panel(ax, result: LFOResult, c: Curves) -> None:
    f, p = c.f[1:], c.psd[1:]
    kept = c.kept[1:]
    ax.loglog(f, np.where(kept, p, np.nan), color="C0", lw=0.8, label="Welch PSD (one-sided)")
    ax.loglog(f, np.where(kept, np.nan, p), color="0.6", lw=0.8, label="masked bins")
    for i, m in enumerate(c.masks):
        ax.axvspan(max(m.lo_hz, f[0]), m.hi_hz, color="0.85" if m.kind == "line" else "0.93", lw=0, zorder=0,
                   label=("masked: drive lines k f0" if m.kind == "line" else "masked: sidebands k f0 ± f_LFO")
                   if i == next(j for j, n in enumerate(c.masks) if n.kind == m.kind) else None)
    if c.model is not None and c.fit_window_hz is not None:
        lo, hi = c.fit_window_hz
        sel = (c.f >= lo) & (c.f <= hi)
        label = "Langevin fit + floor (fit window)" if result.peak_found else "Langevin fit (rejected: no peak)"
        ax.loglog(c.f[sel], c.model[sel], color="C3", lw=1.8, label=label)
        ax.loglog(f, c.model[1:], color="C3", lw=0.8, ls="--", alpha=0.7)
    if result.peak_found:
        ax.axvline(result.f_lfo_hz, color="C3", lw=0.8, ls=":")
        ax.annotate(f"f_LFO = {result.f_lfo_hz:.3g} Hz", (result.f_lfo_hz, np.nanmax(p)), fontsize=8,
                    xytext=(4, -10), textcoords="offset points", color="C3")
    ax.set_xlim(f[0], f[-1])
    finite = p[p > 0]
    ax.set_ylim(finite.min() / 3, finite.max() * 3)
    ax.set_xlabel("f (Hz)")
    ax.set_ylabel("PSD of z_CM (m²/Hz)")
    if result.fit:
        ax.set_title(f"fit: {result.fit['n_bins']} bins, χ²_red = {result.fit['chi2_reduced']:.3g} (log residuals), "
                     f"resolution {result.fit['resolution_hz']:.3g} Hz", fontsize=9)
    ax.legend(fontsize=8, loc="lower left")


def _signal_panel(ax, result: LFOResult, c: Curves) -> None:
    ax.plot(c.t, 1e3 * c.z, color="0.6", lw=0.6, label="z_CM − ⟨z_CM⟩")
    if c.z_filtered is not None:
        ax.plot(c.t, 1e3 * c.z_filtered, color="C0", lw=1.2, label=f"low-pass, f_c = {result.f_c_hz:.3g} Hz")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("z_CM (mm)")
    ax.set_title(f"first {c.t[-1] + (c.t[1] - c.t[0]):.3g} s of {result.sources[0] if result.sources else 'the signal'}",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper right")


def _xi_panel(ax, result: LFOResult, c: Curves) -> None:
    if c.xi is None:
        ax.text(0.5, 0.5, "no LFO peak: no decorrelation analysis", ha="center", va="center",
                transform=ax.transAxes)
        ax.set_axis_off()
        return
    ax.plot(c.t0, c.xi_raw, color="0.7", lw=0.6, label="ξ(t0), unfiltered")
    ax.plot(c.t0, c.xi, color="C0", lw=1.2, label="ξ(t0), low-passed")
    ax.plot(c.t0, c.xi_langevin, color="C2", lw=1, ls="--", label="Langevin ξ of the spectrum fit")
    n = c.n_extrema_used
    ax.plot(c.t_extrema[:n], c.xi_extrema[:n], "o", color="C3", ms=4, label="extrema used")
    if result.tau_s is not None:
        env = np.exp(-c.t0 / result.tau_s)
        ax.plot(c.t0, env, color="C3", lw=1)
        ax.plot(c.t0, -env, color="C3", lw=1, label=f"±exp(−t0/τ), τ = {format_value(result.tau_s, result.tau_err_s, 's')}")
    shown = min(c.t0[-1], 8 * (result.tau_s or result.tau_spectral_s or c.t0[-1] / 8))
    ax.set_xlim(0, shown)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t0 (s)")
    ax.set_ylabel("ξ(t0)")
    ax.set_title("autocorrelation of z_CM" + (f"; 2/η = {result.tau_spectral_s:.3g} s"
                                               if result.tau_spectral_s else ""), fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
