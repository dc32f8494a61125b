"""Paper Fig. 10: the intensity I_LFO of the LFO and the centre of mass's thermal velocity V_T².

(a) I_LFO (the maximum of the paper's two-sided S(ω), m² s; lfo.core.result) against S_d; (b) the
caption's rescaling Ĩ_LFO = I_LFO / [(a0 f0)⁵ d² / (L² g³ F)] against B; (c) Ṽ_T² = V_T² N / (a0 f0)²
(the paper's non-dimensionalisation of its Fig. 10d) against B. (b) and (c) carry the weighted exponential fit exp(−k B)
(:func:`paper_figures.claims.decay_in_B`, on lfo.app.sweep.report.log_fit). The paper's caption divides
by F, its eq. (ILFOscaling) by F²: the figure draws the caption's; the CSV also gives the equation's
(``i_lfo_tilde``, as in the sweep's table) and the fits of both. The continuum's Floquet route has
no noise amplitude, so no continuum line here.
"""

from __future__ import annotations

import numpy as np

from paper_figures.claims import caption_intensity, decay_in_B
from paper_figures.common import (PARTICLES, FigureInput, a0_legend, draw_points, figure, has, plain_log_ticks,
                                  point_record, save, series_colors, write_csv)

NUMBER = 10


def draw(data: FigureInput) -> list:
    particles = data.route(PARTICLES)
    rows = caption_intensity(particles)
    colors = series_colors(particles)
    fig, axes = figure(3, f"Fig. 10: LFO intensity and thermal velocity, particles {data.label}", width=4.6)
    draw_points(axes[0], particles, "S_d", "i_lfo", colors)
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("S_d = (a0 ω0)² / (g d)")
    axes[0].set_ylabel("I_LFO = max S(ω) (m² s)")
    axes[0].set_title("(a) intensity at f_LFO", fontsize=8)
    axes[0].legend(fontsize=6, loc="upper left")
    a0_legend(axes[0], has(particles, "i_lfo"), loc="lower right")
    plain_log_ticks(axes[0], "x")
    records = [{"record": "point", **point_record(r, "i_lfo", "i_lfo_tilde", "i_lfo_tilde_caption", "v_t2",
                                                  "v_t2_tilde")} for r in rows]
    panels = ((axes[1], "i_lfo_tilde_caption", "(b) Ĩ_LFO, the caption's ÷F (the CSV has eq.'s ÷F² too)",
               "Ĩ_LFO = I_LFO / [(a0f0)⁵ d² / (L² g³ F)]  (caption: ÷F)"),
              (axes[2], "v_t2_tilde", "(c) Ṽ_T²", "Ṽ_T² = V_T² N / (a0 f0)²"))
    for ax, key, title, ylabel in panels:
        draw_points(ax, rows, "B", key, colors, label_series=False)
        fit = decay_in_B(rows, key)
        if "rate" in fit:
            b = np.linspace(min(r["B"] for r in has(rows, key)), max(r["B"] for r in has(rows, key)), 50)
            ax.plot(b, np.exp(fit["intercept"] - fit["rate"] * b), "k-.", lw=1.0,
                    label=f"exp(−k B): k = {fit['rate']:.2f} ± {fit['rate_err']:.2f}")
        records.append({"record": f"exp_fit_{key}", **fit})
        ax.set_yscale("log")
        ax.set_xlabel("B = a0 f0 F / √(g L)")
        ax.set_ylabel(ylabel, fontsize=8)
        ax.set_title(f"{title} against B", fontsize=8)
        plain_log_ticks(ax, "y")
        ax.legend(fontsize=7, loc="upper right")
    records.append({"record": "exp_fit_i_lfo_tilde (equation: ÷F²)", **decay_in_B(rows, "i_lfo_tilde")})
    stem = "fig10_intensity"
    write_csv(data.out / f"{stem}.csv", records)
    return save(fig, data.out, stem) + [data.out / f"{stem}.csv"]
