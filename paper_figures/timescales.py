"""Beyond the paper: the time scales τ_osc, τ_heat, τ_diss and the LFO's decay τ_lfo over F and S_d, in units of
the drive's time a0 f0/g, from the particles (points, ± one standard error; open: unresolved) and the continuum's
linear modes (lines: their predicted responses to the same protocol, fitted as the particles'), with the paper's scalings (grey dashed: τ_osc = a0 f0/g, τ_heat = F a0 f0/g,
τ_diss = a0 f0/(g ε F) with the grid's mean ε, τ_lfo = 50 a0 f0/(g F), paper Fig. 9c). A scaling that holds
is a straight line of the paper's slope whatever S_d; the fitted exponents (:mod:`lfo.app.sweep.scaling`) are
written under each panel. Drawn by ``studies/timescale_scaling.py`` from its rows.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfo.analysis.plotting import pyplot, save_figure
from lfo.app.sweep.scaling import drive_time
from lfo.app.timescales import SCALES
from lfo.core import provenance
from paper_figures.claims import PAPER_TAU_OVER_TAU_D
from paper_figures.common import write_csv

STEM = "timescales"
TITLES = {"tau_osc": "τ_osc = 1/ω of z_CM's ringing", "tau_heat": "τ_heat: kinetic energy after a step",
          "tau_diss": "τ_diss: cooling after the drive stops", "tau_lfo": "τ_lfo: decay of z_CM's ringing"}


def paper_curve(scale: str, F: np.ndarray, epsilon: float) -> np.ndarray:
    """The paper's τ/(a0 f0/g) at F (module docstring)."""
    return {"tau_osc": np.ones_like(F), "tau_heat": F, "tau_diss": 1.0 / (epsilon * F),
            "tau_lfo": PAPER_TAU_OVER_TAU_D / F}[scale]


def draw(particles: list[dict], modes: list[dict], fits: dict, out: Path) -> list[Path]:
    """Write ``out/timescales.png`` and ``out/timescales.csv``; returns their paths."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(SCALES), figsize=(4.6 * len(SCALES), 5.0))
    s_values = sorted({r["S_d"] for r in particles + modes if r.get("S_d") is not None})
    colours = {s: plt.cm.viridis(k / max(1, len(s_values) - 1)) for k, s in enumerate(s_values)}
    eps = [r["epsilon"] for r in particles + modes if r.get("epsilon")]
    records = []
    for ax, scale in zip(axes, SCALES):
        for s in s_values:
            rows = sorted((r for r in particles if r["S_d"] == s and r.get(f"{scale}_s")), key=lambda r: r["F"])
            for r in rows:
                x = drive_time(r)
                resolved = r.get(f"{scale}_resolved")
                ax.errorbar(r["F"], r[f"{scale}_s"] / x, yerr=(r.get(f"{scale}_err_s") or 0.0) / x, fmt="o",
                            color=colours[s], mfc=colours[s] if resolved else "none", ms=5, capsize=2)
                records.append({"route": "particles", "scale": scale, "F": r["F"], "S_d": s, "a0f0_g_s": x,
                                "tau_s": r[f"{scale}_s"], "tau_err_s": r.get(f"{scale}_err_s"), "resolved": resolved})
            line = sorted((r for r in modes if r["S_d"] == s and r.get(f"{scale}_s") and r.get(f"{scale}_resolved", True)),
                          key=lambda r: r["F"])
            if line:
                ax.plot([r["F"] for r in line], [r[f"{scale}_s"] / drive_time(r) for r in line], "-",
                        color=colours[s], lw=1.2, label=f"S_d = {s:g}")
                records += [{"route": "modes", "scale": scale, "F": r["F"], "S_d": s, "a0f0_g_s": drive_time(r),
                             "tau_s": r[f"{scale}_s"]} for r in line]
        F = np.geomspace(4, 16, 20)
        ax.plot(F, paper_curve(scale, F, float(np.mean(eps)) if eps else 1.0), "--", color="0.5", lw=1.2,
                label="paper scaling")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks([4, 8, 12, 16], ["4", "8", "12", "16"])
        ax.xaxis.set_minor_formatter(plt.NullFormatter())
        ax.set_xlabel("F (layers)")
        ax.set_ylabel(f"{scale} / (a0 f0/g)")
        ax.set_title(TITLES[scale], fontsize=9)
        ax.text(0.5, -0.2, _fit_text(fits, scale), transform=ax.transAxes, ha="center", va="top", fontsize=7.5)
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle("Time scales over F and S_d (d = 1 mm, a0 = 4 mm): particles (points; open = unresolved), "
                 "linear modes (lines), paper (grey dashed)", fontsize=10)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    png = out / f"{STEM}.png"
    save_figure(fig, png)
    provenance.stamp_png(png)
    return [png, write_csv(out / f"{STEM}.csv", records)]


def _fit_text(fits: dict, scale: str) -> str:
    lines = []
    for route in ("particles", "modes"):
        f = fits.get(route, {}).get(scale, {})
        if "p" in f:
            lines.append(f"{route}: τ ∝ F^({f['p']:.2f} ± {f['p_err']:.2f}) (a0f0/g)^({f['q']:.2f} ± {f['q_err']:.2f})")
        else:
            lines.append(f"{route}: no fit ({f.get('points', 0)} points)")
    paper = fits.get("modes", fits.get("particles", {})).get(scale, {})
    if "paper_p" in paper:
        lines.append(f"paper: F^{paper['paper_p']:g} (a0f0/g)^{paper['paper_q']:g}")
    return "\n".join(lines)
