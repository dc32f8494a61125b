"""The paper's fits of a sweep's table (``lfo sweep --report DIR``), per route, with uncertainties.

From the rows with status "ok" of ``DIR/summary.jsonl`` (paper §IV; definitions in lfo.core.dimensionless):

- α of f_LFO ∝ S_d^(−α) per series of fixed (F, d, L) — the points of a series may differ in a0
  (paper Fig. 6: the data collapse on S_d whatever a0; paper: α ≈ 0.3);
- β of f̃ = f_LFO a0 f0 / g ∝ B^β over all points (paper Fig. 7);
- τ/τ_d: weighted mean with its standard error, and the spread (standard deviation) of the points
  (paper Fig. 9c: ≈ constant);
- the exponential decay rates k of Ĩ_LFO ∝ exp(−k B) and Ṽ_T² ∝ exp(−k B) (paper Fig. 10c, d).

Every fit is weighted least squares in ln y with σ(ln y) = σ_y / y from the rows' jackknife errors
(``*_err``); the parameter errors are the covariance's, multiplied by the Birge ratio √(χ²/dof) when
that exceeds 1 (scatter beyond the error bars). Rows without errors (the linear routes) are fitted
unweighted, with the errors from the residuals. A value ≤ 0 or missing leaves the row out of that fit.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lfo.core.errors import UserError
from lfo.app.sweep.store import TABLE_JSONL, read_table

REPORT_MD = "report.md"
REPORT_JSON = "report.json"
#: F is a real number (N rounded): series keys round it to this many digits.
SERIES_DIGITS = 6


def weighted_lstsq(A, y, w, weighted: bool):
    """Least squares of y on the columns of A with weights w: (coefficients, their covariance, χ²/dof).
    Weighted (w = 1/σ²): the covariance is scaled by χ²/dof when that exceeds 1 (Birge); unweighted (w = 1):
    the errors come from the residuals (covariance × χ²/dof; nan without degrees of freedom)."""
    cov = np.linalg.inv(A.T @ (w[:, None] * A))
    coef = cov @ (A.T @ (w * y))
    dof = y.size - A.shape[1]
    chi2_dof = float(np.sum(w * (y - A @ coef) ** 2)) / dof if dof > 0 else math.nan
    if not weighted or chi2_dof > 1.0:
        cov = cov * chi2_dof
    return coef, cov, chi2_dof


def weighted_line(x, y, sigma=None) -> dict:
    """Fit y = a + b x by (weighted) least squares: {"slope", "slope_err", "intercept", "intercept_err",
    "chi2_dof", "points"}; ``sigma``: the errors of y (None: unweighted, errors from the residuals)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = x.size
    if n < 2 or np.ptp(x) == 0:
        return {"points": int(n)}
    weighted = sigma is not None
    w = 1.0 / np.asarray(sigma, float) ** 2 if weighted else np.ones(n)
    coef, cov, chi2_dof = weighted_lstsq(np.vstack([np.ones(n), x]).T, y, w, weighted)
    return {"slope": float(coef[1]), "slope_err": float(math.sqrt(cov[1, 1])), "intercept": float(coef[0]),
            "intercept_err": float(math.sqrt(cov[0, 0])), "chi2_dof": chi2_dof if weighted else None,
            "weighted": weighted, "points": int(n)}


def _usable(rows, key, x_key):
    """Rows with key > 0 and x_key finite; (x, y, σ_y or None)."""
    good = [r for r in rows if isinstance(r.get(key), (int, float)) and r[key] > 0 and r.get(x_key) is not None]
    x = [r[x_key] for r in good]
    y = [r[key] for r in good]
    errs = [r.get(key + "_err") if key + "_err" in r else r.get(_ERR.get(key, "")) for r in good]
    sigma = errs if good and all(isinstance(e, (int, float)) and e > 0 for e in errs) else None
    return np.asarray(x, float), np.asarray(y, float), None if sigma is None else np.asarray(sigma, float)


_ERR = {"f_lfo_hz": "f_lfo_err_hz", "tau_s": "tau_err_s"}


def log_fit(rows, key, x_key, log_x: bool) -> dict:
    """ln y against ln x (power law) or x (exponential), weighted by σ(ln y) = σ_y / y."""
    x, y, sigma = _usable(rows, key, x_key)
    return weighted_line(np.log(x) if log_x else x, np.log(y), None if sigma is None else sigma / y)


def tau_statistics(rows) -> dict:
    x, y, sigma = _usable(rows, "tau_over_tau_d", "B")
    if y.size == 0:
        return {"points": 0}
    if sigma is not None:
        w = 1.0 / sigma**2
        mean = float(np.sum(w * y) / np.sum(w))
        err = float(math.sqrt(1.0 / np.sum(w)))
        if y.size > 1:
            chi2_dof = float(np.sum(w * (y - mean) ** 2)) / (y.size - 1)
            err *= math.sqrt(max(chi2_dof, 1.0))
    else:
        mean = float(y.mean())
        err = float(y.std(ddof=1) / math.sqrt(y.size)) if y.size > 1 else math.nan
    return {"mean": mean, "mean_err": err, "std": float(y.std(ddof=1)) if y.size > 1 else math.nan,
            "min": float(y.min()), "max": float(y.max()), "weighted": sigma is not None, "points": int(y.size)}


def route_fits(rows) -> dict:
    """The fits of one route's rows (module docstring)."""
    series: dict[tuple, list] = {}
    for r in rows:
        if None not in (r.get("F"), r.get("d"), r.get("L")):
            series.setdefault((round(r["F"], SERIES_DIGITS), r["d"], r["L"]), []).append(r)
    alphas = []
    for (F, d, L), rs in sorted(series.items()):
        fit = log_fit(rs, "f_lfo_hz", "S_d", log_x=True)
        entry = {"F": F, "d": d, "L": L, "points": fit["points"]}
        if "slope" in fit:
            entry.update(alpha=-fit["slope"], alpha_err=fit["slope_err"], chi2_dof=fit["chi2_dof"])
        alphas.append(entry)
    beta = log_fit(rows, "f_tilde", "B", log_x=True)
    decays = {}
    for key in ("i_lfo_tilde", "v_t2_tilde"):
        fit = log_fit(rows, key, "B", log_x=False)
        decays[key] = {"points": fit["points"]} if "slope" not in fit else {
            "rate": -fit["slope"], "rate_err": fit["slope_err"], "chi2_dof": fit["chi2_dof"], "points": fit["points"]}
    return {"rows": len(rows), "alpha_by_series": alphas,
            "f_tilde_vs_B": {"points": beta["points"]} if "slope" not in beta else {
                "exponent": beta["slope"], "exponent_err": beta["slope_err"], "chi2_dof": beta["chi2_dof"],
                "points": beta["points"]},
            "tau_over_tau_d": tau_statistics(rows),
            "decay_in_B": decays}


def fit_report(out: str | Path) -> dict:
    """The report of the store ``out``: {"store", "rows", "failed", "routes": {route: fits}}."""
    out = Path(out)
    rows = read_table(out)
    if not rows:
        raise UserError(f"--report {str(out)!r}: no {TABLE_JSONL} with rows there; run lfo sweep SWEEP.toml "
                        f"--out {out} first")
    ok = [r for r in rows if r["status"] == "ok"]
    routes = sorted({r["route"] for r in ok})
    return {"store": str(out), "rows": len(rows), "failed": len(rows) - len(ok),
            "routes": {route: route_fits([r for r in ok if r["route"] == route]) for route in routes}}


def _pm(value, err, digits=3) -> str:
    if value is None:
        return "—"
    if err is None or not math.isfinite(err):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {err:.{digits}f}"


def markdown(report: dict) -> str:
    """The report as markdown: one section per route."""
    lines = [f"# Sweep report: {report['store']}", "",
             f"{report['rows']} rows, {report['failed']} failed. Weighted least squares in ln y "
             "(σ(ln y) = σ_y/y from the rows' jackknife errors; errors × √(χ²/dof) when that exceeds 1; "
             "unweighted with residual errors where the rows have none). Paper: α ≈ 0.3, τ/τ_d ≈ const, "
             "Ĩ_LFO and Ṽ_T² decay exponentially in B."]
    for route, fits in report["routes"].items():
        beta, tau = fits["f_tilde_vs_B"], fits["tau_over_tau_d"]
        lines += ["", f"## {route} ({fits['rows']} rows)", "", "| quantity | value | points | χ²/dof |",
                  "|---|---|---|---|",
                  f"| f̃ ∝ B^β: β | {_pm(beta.get('exponent'), beta.get('exponent_err'))} | {beta['points']} | "
                  f"{_chi(beta)} |",
                  f"| τ/τ_d: weighted mean | {_pm(tau.get('mean'), tau.get('mean_err'), 1)} | {tau['points']} | |",
                  f"| τ/τ_d: spread (std of the points) | {_pm(tau.get('std'), None, 1)} | {tau['points']} | |"]
        for key, label in (("i_lfo_tilde", "Ĩ_LFO ∝ exp(−k B): k"), ("v_t2_tilde", "Ṽ_T² ∝ exp(−k B): k")):
            d = fits["decay_in_B"][key]
            lines.append(f"| {label} | {_pm(d.get('rate'), d.get('rate_err'))} | {d['points']} | {_chi(d)} |")
        lines += ["", "| series F | d (mm) | L (mm) | α (f_LFO ∝ S_d^−α) | points | χ²/dof |", "|---|---|---|---|---|---|"]
        for a in fits["alpha_by_series"]:
            lines.append(f"| {a['F']:g} | {1e3 * a['d']:g} | {1e3 * a['L']:g} | {_pm(a.get('alpha'), a.get('alpha_err'))} "
                         f"| {a['points']} | {_chi(a)} |")
    return "\n".join(lines) + "\n"


def _chi(fit: dict) -> str:
    value = fit.get("chi2_dof")
    return "" if value is None or not math.isfinite(value) else f"{value:.2f}"


def write_report(out: str | Path, report: dict) -> tuple[Path, Path]:
    """Write DIR/report.md and DIR/report.json; returns their paths."""
    out = Path(out)
    md, js = out / REPORT_MD, out / REPORT_JSON
    md.write_text(markdown(report))
    js.write_text(json.dumps(_finite(report), indent=2) + "\n")
    return md, js


def _finite(value):
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
