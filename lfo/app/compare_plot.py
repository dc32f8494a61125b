"""The figure of ``lfo compare``: φ(z) and T(z) of particles and continuum, and the z_CM spectra.

Heights are above the plate's mean position (mm), T in units of m g d. The particles' PSD
is the one-sided per-Hz Welch estimate of the analysis pipeline; the continuum's predicted
spectrum S(ω) (two-sided, per rad/s) is drawn as the same one-sided density S1(f) = 2 S(2πf)
(lfo.core.langevin's convention).
"""

from __future__ import annotations

import numpy as np

from lfo.app.compare import Comparison
from lfo.analysis.plotting import pyplot, save_figure


#: Particle bins with fewer grains than this packing fraction are left out of the T panel
#: (a handful of grains per bin over the whole run: no temperature to speak of).
MIN_PHI_FOR_T = 5e-3


def plot_comparison(c: Comparison, path) -> None:
    """Write the three-panel comparison figure to ``path`` (format from the suffix)."""
    sc = c.scene
    mgd = sc.mass * sc.driving.gravity * sc.grains.diameter
    prof, state = c.particle_profiles, c.continuum_state
    plt = pyplot()
    fig = plt.figure(figsize=(13, 4.8), layout="constrained")
    grid = fig.add_gridspec(1, 3, width_ratios=[1, 1, 1.6])
    ax_phi = fig.add_subplot(grid[0])
    ax_t = fig.add_subplot(grid[1], sharey=ax_phi)
    ax_psd = fig.add_subplot(grid[2])
    ax_phi.plot(prof.phi, prof.z * 1e3, color="C0", label="particles")
    ax_phi.plot(state.phi, state.z * 1e3, color="C3", label="continuum")
    ax_phi.set_xlabel("packing fraction φ")
    ax_phi.set_ylabel("height above the plate's mean position (mm)")
    populated = prof.phi >= MIN_PHI_FOR_T
    ax_t.semilogx(np.where(populated, prof.temperature, np.nan) / mgd, prof.z * 1e3, color="C0",
                  label="particles")
    ax_t.semilogx(state.T / mgd, state.z * 1e3, color="C3", label="continuum")
    ax_t.set_xlabel("granular temperature T / (m g d)")
    for ax in (ax_phi, ax_t):
        ax.axhline(c.row("z_cm").particles, color="C0", lw=0.8, ls=":")
        ax.axhline(c.row("z_cm").continuum, color="C3", lw=0.8, ls=":")
        ax.legend(fontsize=8)
    top = 3 * max(c.row("z_cm").particles, c.row("z_cm").continuum)
    ax_phi.set_ylim(min(prof.z.min(), 0) * 1e3, top)

    if c.particle_curves is not None:
        ax_psd.loglog(c.particle_curves.f[1:], c.particle_curves.psd[1:], color="C0", lw=0.8,
                      label="particles, Welch PSD")
    spec = c.predicted_spectrum
    if spec is not None:                         # the moving plate predicts no noise spectrum
        f_pred = spec.omega / (2 * np.pi)
        keep = f_pred > 0
        ax_psd.loglog(f_pred[keep], 2 * spec.psd[keep], color="C3", lw=1.5,
                      label="continuum, linear response 2 S(2πf)")
    for row, color in ((c.row("f_lfo").particles, "C0"), (c.row("f_lfo").continuum, "C3")):
        if row is not None:
            ax_psd.axvline(row, color=color, lw=0.8, ls=":")
    ax_psd.set_xlim(0.5, 3 * sc.driving.frequency)
    ax_psd.set_xlabel("f (Hz)")
    ax_psd.set_ylabel("PSD of z_CM (m²/Hz, one-sided)")
    ax_psd.legend(fontsize=8)
    fig.suptitle(_title(c), fontsize=10)
    save_figure(fig, path, dpi=130)


def _title(c: Comparison) -> str:
    parts = []
    for key, name in (("z_cm", "z_CM"), ("f_lfo", "f_LFO"), ("tau", "τ")):
        r = c.row(key)
        rel = r.relative_difference
        parts.append(f"{name}: {'—' if rel is None else f'{100 * rel:+.0f} %'}")
    return "continuum against particles: " + ",  ".join(parts)
