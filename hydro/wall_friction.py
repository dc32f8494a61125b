"""The continuum's side-wall friction as a damping rate of the column's momentum (docs/physics.md §4.9).

With ``wall_friction`` μ_w (:mod:`hydro.model`), the momentum equation at interior face k has
the sink (P/A) μ_w p_k s(w_k, T_k) (N/m³; faces hold the cells' linear interpolations, as in
:mod:`hydro.fv_operator`), s = erf(w/√(2T/m)) ("kinetic" form) or tanh(w/u_s) ("regularised"),
w_k the slip past the side walls: u_k, plus dz0/dt = a0 ω0 cos(ω0 t) in the plate frame (the
walls stand still in the lab). For a slow rigid change δu of the whole column's velocity the
force changes by −γ_w M δu with

    γ_w / μ_w = Σ_k h_k (P/A) p_k s'(w_k) / Σ_k h_k m n_k        (1/s),

s' = ds/dw = (2/√π) exp(−w²/c²)/c, c = √(2T/m), or sech²(w/u_s)/u_s; h_k the face spacings and
M δu the column's momentum per area. At rest (w = 0, the steady state) s' = √(2m/(πT)) or 1/u_s.
It is what :func:`particles.force_response.force_response` measures on the particles (γ_walls),
so μ_w = γ_w,particles / (γ_w / μ_w) is the coefficient that reproduces the particles' measured
wall stress against the slip velocity. In the plate frame the slip swings with the plate's
velocity (up to a0 ω0 = 1.4 m/s on the default scene, several thermal speeds in the plug), which
saturates s: the LFO-band rate is the period mean of γ_w(t)
(:func:`period_friction_rate_per_mu`).
"""

from __future__ import annotations

import math

import numpy as np

from hydro.fv_operator import P_OMEGA, P_USLIP, P_VPLATE, P_WALLS_PA
from lfo.core.errors import SolverError


def friction_rate_per_mu(op, y: np.ndarray, t: float = 0.0) -> float:
    """γ_w / μ_w (1/s) of the state y at time t (s; it matters in the plate frame only) on the
    operator ``op`` (its grid and friction form; 0 without side walls)."""
    d = op.diagnostics(t, y)
    at_faces = op.grid.to_faces
    m, h = op.scene.mass, op.grid.spacings
    slip = d["u_faces"][1:-1] + (op.params[P_VPLATE] * math.cos(op.params[P_OMEGA] * t) if op.model.plate_motion else 0.0)
    if op.model.friction_form == "kinetic":
        c = np.sqrt(2.0 * at_faces(d["T"]) / m)
        sign_slope = 2.0 / math.sqrt(math.pi) * np.exp(-(slip / c) ** 2) / c
    else:
        u_s = op.params[P_USLIP]
        sign_slope = (1.0 - np.tanh(slip / u_s) ** 2) / u_s
    slope = op.params[P_WALLS_PA] * at_faces(d["p"]) * sign_slope
    return float(np.dot(h, slope) / np.dot(h, m * at_faces(y[op.n_slice])))


def period_friction_rate_per_mu(period_map, y: np.ndarray) -> float:
    """Period mean of :func:`friction_rate_per_mu` (1/s) along the period map's steps from the state
    y at drive phase 0 (a periodic state of :mod:`hydro.plate_frame`), at the steps' start times."""
    rates = []
    for j in range(period_map.steps_per_period):
        rates.append(friction_rate_per_mu(period_map.op, y, j * period_map.h))
        y = period_map.step(y, j)
    return float(np.mean(rates))


CALIBRATION_START, CALIBRATION_TOLERANCE, CALIBRATION_SOLVES = 0.05, 0.02, 4
"""μ_w of the first solve of :func:`calibrated_wall_friction`, the relative change of μ_w that ends it, and
the most solves it makes."""


def calibrated_wall_friction(solve, gamma_walls: float):
    """The μ_w of the plate-frame continuum whose period-mean wall friction rate is ``gamma_walls`` (1/s, e.g.
    the particles' measured γ_walls): the fixed point μ_w = γ_walls / (γ_w/μ_w)(periodic state at μ_w).

    ``solve(mu)`` returns (period map, periodic state y at drive phase 0) at μ_w = mu. The rate per μ_w
    changes little with μ_w (the friction shifts the state a little), so two or three solves settle it to
    CALIBRATION_TOLERANCE. Returns (μ_w, what ``solve`` returned for it); SolverError if CALIBRATION_SOLVES
    do not settle it.
    """
    if not gamma_walls > 0.0:
        raise SolverError(f"a wall friction rate of {gamma_walls:.4g} 1/s cannot be calibrated; it must be > 0")
    mu = CALIBRATION_START
    for _ in range(CALIBRATION_SOLVES):
        solved = solve(mu)
        new = gamma_walls / period_friction_rate_per_mu(*solved)
        if abs(new / mu - 1.0) < CALIBRATION_TOLERANCE:
            return mu, solved
        mu = new
    raise SolverError(f"the wall friction's calibration did not settle in {CALIBRATION_SOLVES} solves "
                      f"(last μ_w {mu:.4g})")
