"""Paper Fig. 7: f̃_LFO = f_LFO a0 f0 / g against B = a0 f0 F / √(g L), every series: the collapse.

Symbols by a0, colours by series, as in Fig. 6; the dotted line is one weighted power law
f̃ ∝ B^β through every particle point (:func:`lfo.app.sweep.report.log_fit`); the continuum's
Floquet LFO as lines. The title gives the collapse measure of :mod:`paper_figures.claims`:
χ²/dof of one power law through every series, here and for f_LFO against S_d.
"""

from __future__ import annotations

import numpy as np

from lfo.app.sweep.report import log_fit
from paper_figures.claims import collapse
from paper_figures.common import (CONTINUUM, PARTICLES, FigureInput, a0_legend, draw_continuum, draw_points, figure,
                                  has, plain_log_ticks, point_record, save, series_colors, write_csv)

NUMBER = 7


def draw(data: FigureInput) -> list:
    particles, continuum = data.route(PARTICLES), data.route(CONTINUUM)
    colors = series_colors(particles + continuum)
    fig, axes = figure(1, f"Fig. 7: f̃_LFO against B {data.label}", width=6.0, height=4.8)
    ax = axes[0]
    draw_points(ax, particles, "B", "f_tilde", colors)
    draw_continuum(ax, continuum, "B", "f_tilde", colors)
    records = [{"record": "point", **point_record(r, "f_tilde")} for r in has(particles + continuum, "f_tilde")]
    fit = log_fit(has(particles, "f_tilde"), "f_tilde", "B", log_x=True)
    if "slope" in fit:
        b = np.geomspace(min(r["B"] for r in has(particles, "f_tilde")), max(r["B"] for r in has(particles, "f_tilde")), 50)
        ax.plot(b, np.exp(fit["intercept"]) * b ** fit["slope"], "k:",
                label=f"particles: f̃ ∝ B^β, β = {fit['slope']:.2f} ± {fit['slope_err']:.2f}")
        records.append({"record": "power_law_fit", "beta": fit["slope"], "beta_err": fit["slope_err"],
                        "chi2_dof": fit["chi2_dof"], "points": fit["points"]})
    measure = collapse(particles)
    if measure is not None:
        records.append({"record": "collapse", **measure})
        ax.set_title(f"one power law through all series: χ²/dof = {measure['chi2_dof_B']:.2f} (f̃ vs B) "
                     f"against {measure['chi2_dof_Sd']:.2f} (f_LFO vs S_d)", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("B = a0 f0 F / √(g L)")
    ax.set_ylabel("f̃_LFO = f_LFO a0 f0 / g")
    ax.legend(fontsize=6, loc="upper left")
    a0_legend(ax, has(particles, "f_tilde"), loc="lower right")
    plain_log_ticks(ax)
    stem = "fig7_f_tilde_vs_B"
    write_csv(data.out / f"{stem}.csv", records)
    return save(fig, data.out, stem) + [data.out / f"{stem}.csv"]
