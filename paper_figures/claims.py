"""The paper's claims about its Figs. 6, 7, 9 and 10, measured on a sweep's rows.

Every decision compares a measured difference with its own propagated standard error: a claim
holds when the effect is at least ``Z`` standard errors in the claimed direction (or, for "no
trend" and "agrees", within ``Z`` of zero). The errors are the rows' jackknife errors
(lfo.analysis.pipeline), carried through the weighted fits of :mod:`lfo.app.sweep.report` (scaled by the
Birge ratio where the points scatter beyond them). Nothing here is tuned to an outcome.

- :func:`alpha_claims`: f_LFO ∝ S_d^(−α) per series; falls (α > Z σ_α) and α compatible with the
  paper's 0.3 (|α − 0.3| < Z σ_α);
- :func:`a0_agreement`: at one (series, S_d), every pair of a0 gives the same f_LFO within Z σ;
- :func:`collapse`: χ²/dof of one weighted power law through every series, f̃ against B and
  f_LFO against S_d; the collapse is better when the first is smaller;
- :func:`tau_trend`: slope of τ/τ_d against B (weighted line) within Z σ of zero, and a constant
  τ/τ_d compatible with the points (χ² test at 5 %);
- :func:`intensity_trends`: ln I_LFO against ln S_d per series and a0 (rises: slope > Z σ) and
  against ln F at one (d, a0, S_d) (falls: slope < −Z σ).
"""

from __future__ import annotations

import itertools
import math

from lfo.app.sweep.report import log_fit, weighted_line
from paper_figures.common import by_series, has, series_key, series_label

Z = 2.0                 # standard errors: the band of every decision
P_CONSTANT = 0.05       # a constant is rejected when its χ² exceeds the upper 5 % point
PAPER_ALPHA = 0.3       # paper §IV, Fig. 6
PAPER_TAU_OVER_TAU_D = 50.0   # paper §IV C, Fig. 9c (simulations)


def alpha_claims(rows) -> list[dict]:
    """Per series with ≥ 3 S_d: α, σ_α, χ²/dof and the two decisions."""
    out = []
    for key, rs in by_series(has(rows, "f_lfo_hz")).items():
        if len({r["S_d"] for r in rs}) < 3:
            continue
        fit = log_fit(rs, "f_lfo_hz", "S_d", log_x=True)
        alpha, err = -fit["slope"], fit["slope_err"]
        out.append({"series": series_label(key), "alpha": alpha, "alpha_err": err, "chi2_dof": fit["chi2_dof"],
                    "points": fit["points"], "falls": alpha > Z * err,
                    "agrees_with_paper": abs(alpha - PAPER_ALPHA) < Z * err})
    return out


def a0_agreement(rows) -> list[dict]:
    """Every pair of a0 at one (series, S_d): Δf_LFO and its error."""
    groups: dict = {}
    for r in has(rows, "f_lfo_hz"):
        groups.setdefault((series_key(r), round(r["S_d"], 6)), []).append(r)
    out = []
    for (key, s_d), rs in groups.items():
        for r1, r2 in itertools.combinations(sorted(rs, key=lambda r: r["a0"]), 2):
            if r1["a0"] == r2["a0"]:
                continue
            diff = r2["f_lfo_hz"] - r1["f_lfo_hz"]
            err = math.hypot(r1["f_lfo_err_hz"] or 0.0, r2["f_lfo_err_hz"] or 0.0)
            out.append({"series": series_label(key), "S_d": s_d, "a0_1_m": r1["a0"], "a0_2_m": r2["a0"],
                        "f1_hz": r1["f_lfo_hz"], "f2_hz": r2["f_lfo_hz"], "diff_hz": diff, "diff_err_hz": err,
                        "agree": abs(diff) < Z * err})
    return out


def collapse(rows) -> dict | None:
    """χ²/dof of one weighted power law through all series: f̃ against B, f_LFO against S_d."""
    rows = has(has(rows, "f_lfo_hz"), "f_tilde")
    if len(by_series(rows)) < 2:
        return None
    b = log_fit(rows, "f_tilde", "B", log_x=True)
    s = log_fit(rows, "f_lfo_hz", "S_d", log_x=True)
    if "slope" not in b or "slope" not in s:
        return None
    dof = b["points"] - 2
    return {"chi2_dof_B": b["chi2_dof"], "chi2_dof_Sd": s["chi2_dof"], "dof": dof,
            "chi2_dof_sigma": math.sqrt(2.0 / dof) if dof > 0 else math.nan,
            "series": len(by_series(rows)), "better_in_B": b["chi2_dof"] < s["chi2_dof"]}


def tau_trend(rows) -> dict | None:
    """τ/τ_d against B: the weighted line's slope with the error propagated from the runs alone (not
    scaled by the scatter, which would hide a trend in it), and the χ² of a constant τ/τ_d.
    No trend beyond the errors: |slope| < Z σ_slope and the constant's χ² below the upper
    ``P_CONSTANT`` point of χ²(points − 1)."""
    from scipy.stats import chi2

    rows = [r for r in has(rows, "tau_over_tau_d") if (r.get("tau_over_tau_d_err") or 0) > 0]
    if len({r["B"] for r in rows}) < 3:
        return None
    x = [r["B"] for r in rows]
    y = [r["tau_over_tau_d"] for r in rows]
    sigma = [r["tau_over_tau_d_err"] for r in rows]
    fit = weighted_line(x, y, sigma)
    slope_err = fit["slope_err"] / math.sqrt(max(fit["chi2_dof"], 1.0))
    w = [1.0 / e**2 for e in sigma]
    mean = sum(wi * yi for wi, yi in zip(w, y)) / sum(w)
    chi2_constant = sum(wi * (yi - mean) ** 2 for wi, yi in zip(w, y))
    dof = len(rows) - 1
    limit = float(chi2.isf(P_CONSTANT, dof))
    return {"slope_per_B": fit["slope"], "slope_err": slope_err, "points": fit["points"], "mean": mean,
            "chi2_constant": chi2_constant, "dof": dof, "chi2_limit": limit,
            "no_trend": abs(fit["slope"]) < Z * slope_err and chi2_constant < limit}


def intensity_trends(rows) -> dict:
    """{"S_d": per (series, a0) with ≥ 2 S_d, "F": per (d, a0, S_d) with ≥ 2 F}: slopes of ln I_LFO
    and decisions."""
    rows = has(rows, "i_lfo")
    in_s = []
    for key, rs in by_series(rows).items():
        for a0 in sorted({r["a0"] for r in rs}):
            same = [r for r in rs if r["a0"] == a0]
            if len({r["S_d"] for r in same}) < 2:
                continue
            fit = log_fit(same, "i_lfo", "S_d", log_x=True)
            in_s.append({"series": series_label(key), "a0_m": a0, "slope": fit["slope"], "slope_err": fit["slope_err"],
                         "points": fit["points"], "rises": fit["slope"] > Z * fit["slope_err"]})
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["d"], r["L"], r["a0"], round(r["S_d"], 6)), []).append(r)
    in_f = []
    for (d, L, a0, s_d), rs in sorted(groups.items()):
        if len({round(r["F"], 6) for r in rs}) >= 2:
            fit = log_fit(rs, "i_lfo", "F", log_x=True)
            in_f.append({"d_m": d, "a0_m": a0, "S_d": s_d, "slope": fit["slope"], "slope_err": fit["slope_err"],
                         "points": fit["points"], "falls": fit["slope"] < -Z * fit["slope_err"]})
    return {"S_d": in_s, "F": in_f}


def caption_intensity(rows) -> list[dict]:
    """Copies of ``rows`` with the Fig. 10 caption's rescaling, I_LFO / [(a0 f0)^5 d² / (L² g³ F)]
    = i_lfo_tilde / F (the rows' i_lfo_tilde is the equation's, with F²), as ``i_lfo_tilde_caption``
    with its ``*_err``."""
    out = []
    for r in has(rows, "i_lfo_tilde"):
        err = r.get("i_lfo_tilde_err")
        out.append({**r, "i_lfo_tilde_caption": r["i_lfo_tilde"] / r["F"],
                    "i_lfo_tilde_caption_err": None if err is None else err / r["F"]})
    return out


def decay_in_B(rows, key: str) -> dict:
    """The exponential decay rate k of ``key`` ∝ exp(−k B) (lfo.app.sweep.report.log_fit)."""
    fit = log_fit(has(rows, key), key, "B", log_x=False)
    if "slope" not in fit:
        return {"points": fit["points"]}
    return {"rate": -fit["slope"], "rate_err": fit["slope_err"], "intercept": fit["intercept"],
            "chi2_dof": fit["chi2_dof"], "points": fit["points"]}
