"""Paper Fig. 9 (b, c): the decorrelation time τ of z_CM's LFO.

(b) τ against S_d for every series (the paper's panel (a) is the experiment's, which we do not
have); (c) τ/τ_d, τ_d = a0 f0 / (g F), against B with the weighted mean of the particle points
(:func:`lfo.app.sweep.report.tau_statistics`; solid line, its standard error shaded) and the range of
the points (dotted, their minimum and maximum: τ/τ_d > 0 and its spread is skewed, so mean ± std
would reach below 0); the paper's simulations give ≈ 50 (grey dashed).
The continuum's Floquet τ = 1/σ as lines in both panels.
"""

from __future__ import annotations

from lfo.app.sweep.report import tau_statistics
from paper_figures.claims import PAPER_TAU_OVER_TAU_D
from paper_figures.common import (CONTINUUM, PARTICLES, FigureInput, a0_legend, draw_continuum, draw_points, figure,
                                  has, plain_log_ticks, point_record, save, series_colors, write_csv)

NUMBER = 9


def draw(data: FigureInput) -> list:
    particles, continuum = data.route(PARTICLES), data.route(CONTINUUM)
    colors = series_colors(particles + continuum)
    fig, axes = figure(2, f"Fig. 9: decorrelation time τ {data.label}")
    ax = axes[0]
    draw_points(ax, particles, "S_d", "tau_s", colors)
    draw_continuum(ax, continuum, "S_d", "tau_s", colors)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("S_d = (a0 ω0)² / (g d)")
    ax.set_ylabel("τ (s)")
    ax.set_title("(b) τ from the extrema of the low-passed ξ(t0)", fontsize=8)
    low, high = ax.get_ylim()
    ax.set_ylim(low, high * (high / low) ** 0.6)          # headroom on the log axis: the legend above the points
    ax.legend(fontsize=6, loc="upper left", ncol=2)
    a0_legend(ax, has(particles, "tau_s"), loc="upper right")
    plain_log_ticks(ax)
    ax = axes[1]
    draw_points(ax, particles, "B", "tau_over_tau_d", colors, label_series=False)
    draw_continuum(ax, continuum, "B", "tau_over_tau_d", colors)
    records = [{"record": "point", **point_record(r, "tau_s", "tau_over_tau_d")}
               for r in has(particles + continuum, "tau_s")]
    stats = tau_statistics(particles)
    if stats.get("points", 0) > 0:
        ax.axhline(stats["mean"], color="k", lw=1.0,
                   label=f"particles: weighted mean {stats['mean']:.1f} ± {stats['mean_err']:.1f}")
        ax.axhspan(stats["mean"] - stats["mean_err"], stats["mean"] + stats["mean_err"], color="k", alpha=0.12)
        if stats["points"] > 1:
            for bound in ("min", "max"):
                ax.axhline(stats[bound], color="k", ls=":", lw=0.8,
                           label=f"range of the points: {stats['min']:.1f}–{stats['max']:.1f}" if bound == "max" else None)
        records.append({"record": "particles_mean", **stats})
    ax.axhline(PAPER_TAU_OVER_TAU_D, color="0.5", ls="--", lw=1.0, label="paper's simulations: ≈ 50")
    ax.set_xlabel("B = a0 f0 F / √(g L)")
    ax.set_ylabel("τ / τ_d,  τ_d = a0 f0 / (g F)")
    ax.set_title("(c) τ in units of the dissipative time scale", fontsize=8)
    ax.legend(fontsize=6, loc="best")
    stem = "fig9_tau"
    write_csv(data.out / f"{stem}.csv", records)
    return save(fig, data.out, stem) + [data.out / f"{stem}.csv"]
