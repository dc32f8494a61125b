"""The continuum's side-wall friction as a damping rate of the column's momentum (issue 9).

With ``wall_friction`` μ_w (:mod:`hydro.model`), the momentum equation at interior face k has
the sink (P/A) μ_w p_k s(u_k, T_k) (N/m³; faces hold the cells' linear interpolations, as in
:mod:`hydro.fv_operator`), s = erf(u/√(2T/m)) ("kinetic" form) or tanh(u/u_s) ("regularised").
For a slow rigid motion u of the whole column, s ≈ s' u with s' = √(2m/(πT)) or 1/u_s, and the
total force is −γ_w M u with

    γ_w / μ_w = Σ_k h_k (P/A) p_k s'_k / Σ_k h_k m n_k        (1/s),

h_k the face spacings and M u the column's momentum per area. It is what
:func:`particles.force_response.force_response` measures on the particles (γ_walls), so
μ_w = γ_w,particles / (γ_w / μ_w) is the kinetic-form coefficient that reproduces the
particles' measured wall stress against the slip velocity.
"""

from __future__ import annotations

import math

import numpy as np

from hydro.fv_operator import P_USLIP, P_WALLS_PA


def friction_rate_per_mu(op, y: np.ndarray) -> float:
    """γ_w / μ_w (1/s) of the state y (e.g. a steady state's) on the operator ``op`` (its grid and
    friction form; 0 without side walls)."""
    d = op.diagnostics(0.0, y)
    at_faces = op.grid.to_faces
    m, h = op.scene.mass, op.grid.spacings
    if op.model.friction_form == "kinetic":
        sign_slope = np.sqrt(2.0 * m / (math.pi * at_faces(d["T"])))
    else:
        sign_slope = 1.0 / op.params[P_USLIP]
    slope = op.params[P_WALLS_PA] * at_faces(d["p"]) * sign_slope
    return float(np.dot(h, slope) / np.dot(h, m * at_faces(y[op.n_slice])))
