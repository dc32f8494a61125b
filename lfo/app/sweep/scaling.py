"""Power-law exponents of the time scales over a sweep, against the paper's scalings (paper §III.F).

The paper's time scales are products of powers of F and of the drive's time a0 f0/g:

    τ_osc = a0 f0/g,   τ_heat = F a0 f0/g,   τ_diss = a0 f0/(g ε F),

exponents (0, 1), (1, 1) and (−1, 1) in (F, a0 f0/g), with ε = 1 − e² taken as constant; and the LFO's
decay time τ_lfo ∝ τ_d = a0 f0/(g F) (paper Fig. 9: τ/τ_d ≈ const), (−1, 1). A sweep over F and S_d at fixed
d varies both (S_d = (a0 ω0)²/(g d) makes a0 f0/g = √(S_d d/g)/(2π), whatever a0), and the fit

    ln τ = c + p ln F + q ln(a0 f0/g)

gives the measured exponents (p, q): weighted least squares with σ(ln τ) = σ_τ/τ where the values have
errors (the particles' jackknife errors), the parameter errors from the covariance multiplied by the Birge
ratio √(χ²/dof) when it exceeds 1 (scatter beyond the error bars; :func:`lfo.app.sweep.report.weighted_line`
does the same for one variable); unweighted with the errors from the residuals where they have none (the
modes). Values that are missing, ≤ 0 or unresolved (their 95 % interval includes 0) are left out and counted.
A paper exponent "holds" when it lies within :data:`AGREEMENT_SIGMAS` standard errors of the measured one.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.app.sweep.report import weighted_lstsq

PAPER_EXPONENTS = {"tau_osc": (0.0, 1.0), "tau_heat": (1.0, 1.0), "tau_diss": (-1.0, 1.0), "tau_lfo": (-1.0, 1.0)}
"""(exponent in F, exponent in a0 f0/g) of the paper's scalings (module docstring)."""
AGREEMENT_SIGMAS = 3.0


def drive_time(row: dict, gravity: float = 9.81) -> float:
    """a0 f0/g (s) of a sweep row (its a0 in m, f0 in Hz)."""
    return row["a0"] * row["f0"] / gravity


def power_law(F, X, y, sigma=None) -> dict:
    """Fit ln y = c + p ln F + q ln X (module docstring): {"p", "p_err", "q", "q_err", "c", "chi2_dof", "points",
    "weighted"}; fewer than 4 points or no spread in F or X: {"points"} only."""
    F, X, y = (np.asarray(a, float) for a in (F, X, y))
    n = y.size
    if n < 4 or np.ptp(np.log(F)) == 0 or np.ptp(np.log(X)) == 0:
        return {"points": int(n)}
    A = np.column_stack([np.ones(n), np.log(F), np.log(X)])
    weighted = sigma is not None
    w = (np.asarray(y, float) / np.asarray(sigma, float)) ** 2 if weighted else np.ones(n)   # σ of ln y = σ/y
    coef, cov, chi2_dof = weighted_lstsq(A, np.log(y), w, weighted)
    return {"p": float(coef[1]), "p_err": float(math.sqrt(cov[1, 1])), "q": float(coef[2]),
            "q_err": float(math.sqrt(cov[2, 2])), "c": float(coef[0]), "chi2_dof": chi2_dof if weighted else None,
            "weighted": weighted, "points": int(n)}


def usable(rows, scale: str) -> tuple[list, int]:
    """(rows with a resolved value > 0 of ``scale``, number of the other rows)."""
    good = [r for r in rows if isinstance(r.get(f"{scale}_s"), (int, float)) and r[f"{scale}_s"] > 0
            and r.get(f"{scale}_resolved", True)]
    return good, len(rows) - len(good)


def exponents(rows, scale: str) -> dict:
    """The fit of :func:`power_law` to the rows' ``scale``, with the paper's exponents, their distance in standard
    errors and whether they hold, and how many rows were left out."""
    good, left_out = usable(rows, scale)
    errors = [r.get(f"{scale}_err_s") for r in good]
    sigma = errors if good and all(isinstance(e, (int, float)) and e > 0 for e in errors) else None
    fit = power_law([r["F"] for r in good], [drive_time(r) for r in good], [r[f"{scale}_s"] for r in good], sigma)
    fit["left_out"] = left_out
    paper = PAPER_EXPONENTS[scale]
    fit["paper_p"], fit["paper_q"] = paper
    if "p" in fit:
        for key, value in (("p", paper[0]), ("q", paper[1])):
            z = (fit[key] - value) / fit[f"{key}_err"] if fit[f"{key}_err"] > 0 else math.inf
            fit[f"{key}_sigmas"] = float(z)
            fit[f"{key}_holds"] = bool(abs(z) <= AGREEMENT_SIGMAS)
    return fit
