"""The plate's force in the continuum's LFO mode: the gas spring as the plate feels it (issue 9).

In the finite-volume model the column's momentum per area Σ_k h_k G_k is exactly M ż_CM / A
(mass conservation), and its rate of change is −(Π_{N−1} − Π_0) − g Σ_k h_k m n_k − friction,
Π_i = p_i + m n_i u_i² − σ_i the momentum flux at cell centre i. So the plate's force on the
column is F_plate = A Π_0. In the LFO mode (δz_CM = 1 m, eigenvalue λ, δP = M λ), the complex
ratio R = A δΠ_0 / δz_CM is split as the particles' fit (:mod:`particles.force_response`) splits
the measured force, F_plate = −γ_plate P − k_plate δz:

    R = −k_plate − γ_plate M λ   ⇒   γ_plate = −Im R / (M Im λ),   k_plate = −Re R − γ_plate M Re λ.

k_plate / M (1/s²) compares directly with the particles' (the noise is uncorrelated with z_CM);
γ_plate is the continuum's deterministic damping by the gas and the plate (the particles' γ is
net of their noise, see particles.force_response). δΠ_0 is a central difference of the
operator's cell-0 stress along the mode, with δz_CM = ``STEP`` m.
"""

from __future__ import annotations

import numpy as np

STEP = 1e-7
"""m; the z_CM amplitude of the difference along the mode."""


def plate_stress(op, y: np.ndarray) -> float:
    """Π_0 = p_0 − σ_0 (Pa) of state y: the momentum flux at the plate's cell (u² terms are second order)."""
    d = op.diagnostics(0.0, y)
    u = d["u_faces"]
    return float(d["p"][0] - d["visc"][0] * (u[1] - u[0]) / op.grid.widths[0])


def plate_response(cm) -> tuple[float, float]:
    """(k_plate / M in 1/s², γ_plate in 1/s) of the LFO mode of ``cm`` (linear_stability.modes.ContinuumModes)."""
    lin, mode = cm.linearisation, cm.lfo
    op, y0 = lin.op, lin.y0
    dy = lin.state_perturbation(mode.vector)

    def derivative(part):
        return (plate_stress(op, y0 + STEP * part) - plate_stress(op, y0 - STEP * part)) / (2.0 * STEP)

    area = op.scene.area
    mass = op.scene.mass * op.mass(y0) * area             # kg (op.mass: grains per m²)
    ratio = area * complex(derivative(dy.real), derivative(dy.imag))
    lam = mode.eigenvalue
    rate = -ratio.imag / (mass * lam.imag)
    return float(-ratio.real / mass - rate * lam.real), float(rate)
