"""Paper Fig. 6: f_LFO against S_d; (a) the series of d = 1 mm (F = 8, 12, 16 in the paper grid),
(b) the series of the F with most diameters (F = 8: d = 0.5, 1, 2.5 mm).

Open symbols by a0 (the paper's), colours by series, error bars the jackknife standard errors;
per series the weighted power law f_LFO ∝ S_d^(−α) of :func:`lfo.app.sweep.report.log_fit` (dotted,
α in the legend) and the continuum's Floquet LFO (route ``floquet``) as a solid line.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.app.sweep.report import log_fit
from paper_figures.common import (CONTINUUM, PARTICLES, FigureInput, a0_legend, by_series, draw_continuum,
                                  draw_points, figure, has, plain_log_ticks, point_record, save, series_colors,
                                  series_label, write_csv)

NUMBER = 6


def panel_rows(rows, routes: tuple[str, ...] = (PARTICLES, CONTINUUM)) -> dict:
    """{route: (rows of panel (a), rows of panel (b))}: (a) d nearest 1 mm, (b) the F with the most
    diameters, both chosen on every route's rows together so that a panel's lines and symbols agree."""
    if not rows:
        return {route: ([], []) for route in routes}
    d_a = min({r["d"] for r in rows}, key=lambda d: abs(math.log(d / 1e-3)))
    per_F: dict = {}
    for r in rows:
        per_F.setdefault(round(r["F"], 6), set()).add(r["d"])
    F_b = max(per_F, key=lambda F: (len(per_F[F]), -abs(F - 8.0)))
    return {route: ([r for r in rows if r["route"] == route and r["d"] == d_a],
                    [r for r in rows if r["route"] == route and round(r["F"], 6) == F_b]) for route in routes}


def alpha_fits(rows) -> dict:
    """series -> the weighted fit of ln f_LFO against ln S_d (slope = −α)."""
    return {key: log_fit(rs, "f_lfo_hz", "S_d", log_x=True) for key, rs in by_series(has(rows, "f_lfo_hz")).items()}


def draw(data: FigureInput) -> list:
    particles, continuum = data.route(PARTICLES), data.route(CONTINUUM)
    colors = series_colors(particles + continuum)
    fig, axes = figure(2, f"Fig. 6: f_LFO against S_d {data.label}")
    records = []
    panels = panel_rows(particles + continuum)
    (pa, pb), (ca, cb) = panels[PARTICLES], panels[CONTINUUM]
    for ax, prow, crow, tag in ((axes[0], pa, ca, "(a)"), (axes[1], pb, cb, "(b)")):
        draw_points(ax, prow, "S_d", "f_lfo_hz", colors)
        draw_continuum(ax, crow, "S_d", "f_lfo_hz", colors)
        groups = by_series(has(prow, "f_lfo_hz"))
        for key, fit in alpha_fits(prow).items():
            if "slope" not in fit:
                continue
            s_d = [r["S_d"] for r in groups[key]]
            s = np.geomspace(min(s_d), max(s_d), 50)
            ax.plot(s, np.exp(fit["intercept"]) * s ** fit["slope"], ":", color=colors[key],
                    label=f"fit: α = {-fit['slope']:.2f} ± {fit['slope_err']:.2f}")
            records.append({"panel": tag, "record": "alpha_fit", "series": series_label(key),
                            "alpha": -fit["slope"], "alpha_err": fit["slope_err"], "chi2_dof": fit["chi2_dof"],
                            "points": fit["points"]})
        records += [{"panel": tag, "record": "point", **point_record(r, "f_lfo_hz")} for r in has(prow + crow, "f_lfo_hz")]
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("S_d = (a0 ω0)² / (g d)")
        ax.set_ylabel("f_LFO (Hz)")
        fixed = (f"d = {1e3 * prow[0]['d']:g} mm" if tag == "(a)" else f"F = {prow[0]['F']:g}") if prow else ""
        ax.set_title(f"{tag} {fixed}; symbols: particles, lines: continuum (Floquet)", fontsize=8)
        ax.legend(fontsize=6, loc="best")
        a0_legend(ax, has(prow, "f_lfo_hz"))
        plain_log_ticks(ax)
    stem = "fig6_f_lfo_vs_Sd"
    write_csv(data.out / f"{stem}.csv", records)
    return save(fig, data.out, stem) + [data.out / f"{stem}.csv"]
