"""The plate's force in the continuum's LFO mode: the gas spring as the plate feels it.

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

With the time-resolved plate (:mod:`hydro.plate_frame`) the LFO is a Floquet mode of a periodic
state, and :func:`floquet_response` makes the same split of its band component, for the plate,
the side walls and the lid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STEP = 1e-7
"""m; the z_CM amplitude of the difference along the mode."""


def plate_stress(op, y: np.ndarray) -> float:
    """Π_0 (Pa) of a fixed-wall state y: the momentum flux at the plate's cell, the plate's force per area."""
    return float(op.diagnostics(0.0, y)["momentum_flux"][0])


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


@dataclass(frozen=True)
class FloquetForces:
    """The boundary forces of a Floquet mode in the LFO band, split as F_b = −γ_b P − k_b δz_CM.

    ``plate``, ``walls``, ``lid``: (k_b / M in 1/s², γ_b in 1/s). ``newton_residual``:
    |λ P̂ − Σ_b F̂_b − Ŵ| / |λ P̂| of the band components (module docstring of
    :func:`floquet_response`), a check of the bookkeeping.
    """

    plate: tuple[float, float]
    walls: tuple[float, float]
    lid: tuple[float, float]
    newton_residual: float


def floquet_response(period_map, y_star: np.ndarray, mode, epsilon: float = 1e-4) -> FloquetForces:
    """The LFO-band boundary forces of the Floquet ``mode`` of the periodic state y* (drive phase 0).

    A Floquet mode is δX(t) = e^{λt} X̃(t) with X̃ periodic; what a band-pass below the drive keeps
    of it (the particles' fit, :mod:`particles.force_response`) is the zeroth harmonic
    X̂ = ⟨δX(t_j) e^{−λ t_j}⟩ over the period's steps t_j. Each quantity — the plate's force per
    area Π_0, the lid's −Π_{N−1}, the side walls' Σ_k h_k (friction rows), the column's momentum
    per area P = Σ_k h_k G_k and z_CM — is differenced along the mode's real and imaginary parts
    (central differences of the period map's steps, size ``epsilon`` in the scaled variables of
    :class:`linear_stability.floquet.MonodromyProducts`); then F̂_b = −γ_b P̂ − k_b ẑ is two real
    equations for γ_b and k_b. Newton's law for the band components: λ P̂ = Σ_b F̂_b + Ŵ, Ŵ the
    oscillating weight's part, −⟨g_eff(t) Σ_k h_k m δn_f e^{−λt}⟩, which the plate's large
    acceleration makes nonzero.
    """
    import dataclasses

    from hydro.fv_operator import P_G, P_MOTION, P_OMEGA, P_PLATE_ACC, FVOperator

    op = period_map.op
    h, mom, m = op.grid.spacings, op.momentum_slice, op.scene.mass
    free = (FVOperator(op.scene, dataclasses.replace(op.model, wall_friction=0.0), op.grid)
            if op.model.wall_friction > 0.0 else None)

    def quantities(t, y):
        d = op.diagnostics(t, y)
        walls = float(np.dot(h, (d["rhs"] - free.rhs(t, y))[mom])) if free is not None else 0.0
        g_eff = op.params[P_G] - op.params[P_MOTION] * op.params[P_PLATE_ACC] * np.sin(op.params[P_OMEGA] * t)
        weight = -g_eff * m * float(np.dot(h, op.grid.to_faces(y[op.n_slice])))
        return np.array([d["momentum_flux"][0], -d["momentum_flux"][-1], walls, weight,
                         float(np.dot(h, y[mom])), op.z_cm(y)])

    lam = mode.eigenvalue
    plate, lid, walls, weight, momentum, z = floquet_band_components(period_map, y_star, mode, quantities, epsilon)
    column_mass = m * op.mass(y_star)                      # kg per m² of cross-section
    design = np.array([[-momentum.real, -z.real], [-momentum.imag, -z.imag]])

    def split(force):
        rate, stiffness = np.linalg.solve(design, [force.real, force.imag])
        return float(stiffness / column_mass), float(rate)

    residual = abs(lam * momentum - (plate + lid + walls + weight)) / abs(lam * momentum)
    return FloquetForces(plate=split(plate), walls=split(walls), lid=split(lid), newton_residual=float(residual))


def floquet_band_components(period_map, y_star: np.ndarray, mode, quantities, epsilon: float = 1e-4) -> np.ndarray:
    """The zeroth harmonics X̂ = ⟨δX(t_j) e^{−λ t_j}⟩ of ``quantities`` along the Floquet ``mode`` of y*.

    ``quantities(t, y)`` returns a 1-D array of scalars of the state y at time t (SI); δX is their
    linear change along the mode δy(t) = e^{λt} ỹ(t), by central differences of the period map's steps
    (size ``epsilon`` in the scaled variables of :class:`linear_stability.floquet.MonodromyProducts`)
    along the mode's real and imaginary parts, over the period's steps t_j from drive phase 0. X̂ is what
    a band-pass below the drive keeps of δX (:func:`floquet_response`); complex, one per quantity, for
    the mode's own normalisation (divide by another quantity's X̂ for a ratio).
    """
    scale = period_map.fix_scale(y_star)
    times = np.arange(period_map.steps_per_period) * period_map.h

    def along(part):
        step = epsilon / np.linalg.norm(part / scale)
        up, down = y_star + step * part, y_star - step * part
        rows = []
        for j, t in enumerate(times):
            rows.append((np.asarray(quantities(t, up)) - np.asarray(quantities(t, down))) / (2.0 * step))
            up, down = period_map.step(up, j), period_map.step(down, j)
        return np.array(rows)

    delta = along(mode.vector.real) + 1j * along(mode.vector.imag)
    return (delta * np.exp(-mode.eigenvalue * times)[:, None]).mean(axis=0)
