"""Paper Fig. 8: the autocorrelation ξ(t0) of z_CM (paper §III C).

(a) ξ(t0) of the raw and of the low-passed z_CM (zero-phase Butterworth at f_c = f_LFO + (f0 −
f_LFO)/2) for the run nearest the paper's (a0 = 4 mm, d = 1 mm, F = 12, S_d = 200); (b) the
low-passed ξ(t0) of the d = 1 mm, a0 = 4 mm runs at the S_d nearest 200, one per F, with the
extrema the fit used and the fitted envelope ±exp(−t0/τ) (dashed). The curves are the pipeline's
own (lfo.analysis.pipeline.analyze_with_curves), so τ is the one in the store's row.
"""

from __future__ import annotations

import numpy as np

from paper_figures.common import EXAMPLE, PARTICLES, FigureInput, figure, has, nearest, run_curves, save, write_csv

NUMBER = 8
LAG_TAUS = 4.0          # ξ is drawn to t0 = 4 τ of the slowest run


def panel_b_rows(rows, example) -> list:
    """One row per F at the example's d and a0, the S_d nearest the example's."""
    same = [r for r in rows if r["d"] == example["d"] and r["a0"] == example["a0"]]
    per_F: dict = {}
    for r in same:
        per_F.setdefault(round(r["F"], 6), []).append(r)
    return [nearest(rs, S_d=EXAMPLE["S_d"]) for F, rs in sorted(per_F.items())]


def draw(data: FigureInput) -> list:
    rows = has(data.route(PARTICLES), "tau_s")
    fig, axes = figure(2, f"Fig. 8: autocorrelation ξ(t0) of z_CM, particles {data.label}")
    records = []
    example = nearest(rows, **EXAMPLE)
    if example is not None:
        _, c = run_curves(data.store, example)
        lag = c.t0 <= LAG_TAUS * example["tau_s"]
        axes[0].plot(c.t0[lag], c.xi_raw[lag], "-", color="tab:blue", lw=0.7, label="raw z_CM")
        axes[0].plot(c.t0[lag], c.xi[lag], "-", color="tab:red", lw=1.2,
                     label=f"low-passed at f_c = {example['f_c_hz']:.1f} Hz")
        axes[0].set_title(f"(a) a0 = {1e3 * example['a0']:g} mm, f0 = {example['f0']:.1f} Hz, "
                          f"S_d = {example['S_d']:.0f}, F = {example['F']:g}, d = {1e3 * example['d']:g} mm", fontsize=8)
        records += [{"panel": "(a)", "name": example["name"], "F": example["F"], "S_d": example["S_d"], "t0_s": t,
                     "xi_raw": xr, "xi_lowpassed": x} for t, xr, x in zip(c.t0[lag], c.xi_raw[lag], c.xi[lag])]
    picks = panel_b_rows(rows, example) if example is not None else []
    t_max = LAG_TAUS * max((r["tau_s"] for r in picks), default=0.0)
    for i, row in enumerate(picks):
        _, c = run_curves(data.store, row)
        lag = c.t0 <= t_max
        color = f"C{i}"
        axes[1].plot(c.t0[lag], c.xi[lag], "-", color=color, lw=1.0,
                     label=f"F = {row['F']:g} (S_d = {row['S_d']:.0f}): τ = {1e3 * row['tau_s']:.0f} ± "
                           f"{1e3 * (row['tau_err_s'] or 0):.0f} ms")
        used = slice(0, c.n_extrema_used)
        axes[1].plot(c.t_extrema[used], c.xi_extrema[used], "o", color=color, ms=3, mfc="none")
        t = np.linspace(0.0, t_max, 200)
        env = np.exp(-t / row["tau_s"])
        axes[1].plot(t, env, "--", color=color, lw=0.8)
        axes[1].plot(t, -env, "--", color=color, lw=0.8)
        records += [{"panel": "(b)", "name": row["name"], "F": row["F"], "S_d": row["S_d"], "t0_s": tt,
                     "xi_lowpassed": x, "envelope_fit": float(np.exp(-tt / row["tau_s"]))}
                    for tt, x in zip(c.t0[lag], c.xi[lag])]
        records += [{"panel": "(b)", "record": "extremum_used", "name": row["name"], "F": row["F"], "t0_s": tt,
                     "xi_lowpassed": x} for tt, x in zip(c.t_extrema[used], c.xi_extrema[used])]
    if picks:
        axes[1].set_title(f"(b) low-passed, d = {1e3 * picks[0]['d']:g} mm, a0 = {1e3 * picks[0]['a0']:g} mm; "
                          "dashed: ±exp(−t0/τ) fit to the extrema ○", fontsize=8)
    for ax in axes:
        ax.axhline(0.0, color="k", lw=0.4)
        ax.set_xlabel("t0 (s)")
        ax.set_ylabel("ξ(t0)")
        ax.legend(fontsize=7, loc="upper right")
    stem = "fig8_autocorrelation"
    write_csv(data.out / f"{stem}.csv", records)
    return save(fig, data.out, stem) + [data.out / f"{stem}.csv"]
