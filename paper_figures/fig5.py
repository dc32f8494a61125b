"""Paper Fig. 5: the PSD of z_CM(t) for several S_d (a) and several d (b).

(a) the series nearest to the paper's (d = 1 mm, F = 12, a0 = 4 mm), every S_d; (b) the points at
S_d nearest 200 and a0 = 4 mm of the F that has the most diameters (F = 8 in the paper grid).
Each run's Welch PSD (one-sided, m²/Hz; lfo.analysis.pipeline) is solid, its Langevin curve dashed: paper
eq. (PSD) with the run's fitted ω_LFO, η and V_T² (lfo.core.langevin.psd_one_sided_per_hz). The axis
runs to the Nyquist frequency, so the drive f0 and its harmonics stay visible (marked ▼).
"""

from __future__ import annotations

import numpy as np

from lfo.core import langevin
from paper_figures.common import (EXAMPLE, PARTICLES, FigureInput, by_series, figure, has, nearest, run_curves,
                                  save, series_key, write_csv)

NUMBER = 5


def panels(rows) -> tuple[list, list]:
    """The rows of panel (a) (one series, by S_d) and of panel (b) (one S_d, by d)."""
    rows = has(rows, "f_lfo_hz")
    if not rows:
        return [], []
    example = nearest(rows, **EXAMPLE)
    a = [r for r in rows if series_key(r) == series_key(example) and r["a0"] == example["a0"]]
    per_F: dict = {}
    for r in rows:
        per_F.setdefault(round(r["F"], 6), set()).add(r["d"])
    F_b = max(per_F, key=lambda F: (len(per_F[F]), -abs(F - EXAMPLE["F"])))
    b = []
    for key, rs in by_series([r for r in rows if round(r["F"], 6) == F_b]).items():
        pick = nearest(rs, S_d=EXAMPLE["S_d"], a0=EXAMPLE["a0"])
        b.append(pick)
    return sorted(a, key=lambda r: r["S_d"]), sorted(b, key=lambda r: r["d"])


def draw(data: FigureInput) -> list:
    rows_a, rows_b = panels(data.route(PARTICLES))
    fig, axes = figure(2, f"Fig. 5: PSD of z_CM, particles {data.label}")
    records = []
    for ax, rows, what, tag in ((axes[0], rows_a, "S_d", "(a)"), (axes[1], rows_b, "d", "(b)")):
        for i, row in enumerate(rows):
            result, curves = run_curves(data.store, row)
            color = f"C{i}"
            label = (f"S_d = {row['S_d']:.0f}" if what == "S_d" else f"d = {1e3 * row['d']:g} mm") + \
                f" (f0 = {row['f0']:.1f} Hz)"
            keep = curves.f > 0
            ax.loglog(curves.f[keep], curves.psd[keep], "-", color=color, lw=0.8, label=label)
            model = langevin.psd_one_sided_per_hz(curves.f[keep], row["omega_lfo"], row["eta"], row["v_t2"])
            ax.loglog(curves.f[keep], model, "--", color=color, lw=1.2)
            harmonics = row["f0"] * np.arange(1, int(curves.f[-1] // row["f0"]) + 1)
            top = np.interp(harmonics, curves.f, curves.psd)
            ax.plot(harmonics, 3 * top, "v", color=color, ms=4)
            for f, p, m in zip(curves.f[keep], curves.psd[keep], model):
                records.append({"panel": tag, "name": row["name"], "F": row["F"], "d_m": row["d"], "a0_m": row["a0"],
                                "f0_hz": row["f0"], "S_d": row["S_d"], "f_hz": f, "psd_m2_per_hz": p,
                                "langevin_psd_m2_per_hz": m})
        ax.set_xlabel("f (Hz)")
        ax.set_ylabel("PSD of z_CM, one-sided (m²/Hz)")
        first = rows[0] if rows else None
        if first is not None:
            fixed = (f"d = {1e3 * first['d']:g} mm, F = {first['F']:g}, a0 = {1e3 * first['a0']:g} mm" if what == "S_d"
                     else f"F = {first['F']:g}, S_d ≈ {first['S_d']:.0f}, a0 = {1e3 * first['a0']:g} mm")
            ax.set_title(f"{tag} {fixed}; dashed: Langevin fit; ▼ f0 and harmonics", fontsize=8)
        ax.legend(fontsize=7, loc="lower left")
        ax.set_xlim(0.5, None)
    stem = "fig5_psd"
    write_csv(data.out / f"{stem}.csv", records)
    return save(fig, data.out, stem) + [data.out / f"{stem}.csv"]
