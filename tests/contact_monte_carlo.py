"""Seeded Monte-Carlo of the particle engine's own contact rule in a Maxwellian gas with rotation:
the energy changes per collision that :mod:`hydro.physics.frictional_inelasticity` computes by
quadrature, measured by colliding sampled pairs (or grain–wall impacts) with
:func:`particles.contact_rules.collide_pair` / :func:`~particles.contact_rules.collide_wall`.

Units: T/m and T_r/m in m²/s² (energy per grain mass), the radius in m. Results are per
collision, in units of T: ε = −⟨ΔE_tr⟩/T (normal + tangential translational loss) and
ρ = ⟨ΔE_rot⟩/T (rotational gain), each with its standard error.

Sampling: velocities Gaussian with variance T/m per component, angular velocities Gaussian with
variance T_r/I = T_r/(q m R²); pairs: an isotropic contact normal; walls: the fixed normal x̂
of a wall at rest. A sample counts when it approaches (v_n > 0), with weight v_n (the
collision rate of a Maxwellian gas is proportional to the normal approach speed).
It is the tests' independent oracle for the continuum's frictional closures, so it lives
beside the tests and not in the continuum package (which never imports the particle engine).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfo.core.contact_law import Q_INERTIA
from particles.contact_rules import collide_pair, collide_wall, contact_params


@njit(cache=True)
def _kinetic_energies(vel, omega, k, inertia):
    """(translational, rotational) kinetic energy per unit mass of the first k grains (m²/s²)."""
    e_tr = 0.0
    e_rot = 0.0
    for a in range(k):
        for c in range(3):
            e_tr += 0.5 * vel[a, c] ** 2
            e_rot += 0.5 * inertia * omega[a, c] ** 2
    return e_tr, e_rot


@njit(cache=True)
def _sample(samples, t_over_m, tr_over_m, radius, p, pair, seed):
    np.random.seed(seed)
    sv = math.sqrt(t_over_m)
    sw = math.sqrt(tr_over_m / Q_INERTIA) / radius
    inertia = Q_INERTIA * radius * radius          # I/m
    k = 2 if pair else 1
    vel = np.empty((2, 3))
    omega = np.empty((2, 3))
    sums = np.zeros(6)                             # Σw, Σw e_tr, Σw e_tr², Σw e_rot, Σw e_rot², Σw²
    for _ in range(samples):
        for a in range(k):
            for c in range(3):
                vel[a, c] = sv * np.random.standard_normal()
                omega[a, c] = sw * np.random.standard_normal()
        if pair:
            nx, ny, nz = np.random.standard_normal(), np.random.standard_normal(), np.random.standard_normal()
            norm = math.sqrt(nx * nx + ny * ny + nz * nz)
            nx, ny, nz = nx / norm, ny / norm, nz / norm
        else:
            nx, ny, nz = 1.0, 0.0, 0.0
        e_tr0, e_rot0 = _kinetic_energies(vel, omega, k, inertia)
        if pair:
            v_n = collide_pair(vel, omega, 0, 1, nx, ny, nz, radius, p, False)
        else:
            v_n = collide_wall(vel, omega, 0, nx, ny, nz, 0.0, 0.0, 0.0, radius, p, False)
        if v_n <= 0.0:
            continue
        e_tr1, e_rot1 = _kinetic_energies(vel, omega, k, inertia)
        d_tr = (e_tr1 - e_tr0) / t_over_m
        d_rot = (e_rot1 - e_rot0) / t_over_m
        sums[0] += v_n
        sums[1] += v_n * d_tr
        sums[2] += v_n * d_tr * d_tr
        sums[3] += v_n * d_rot
        sums[4] += v_n * d_rot * d_rot
        sums[5] += v_n * v_n
    return sums


def collision_energy_changes(t_over_m, tau, contact_law, radius, partner="particle", samples=400_000, seed=1):
    """(ε, σ_ε, ρ, σ_ρ): −⟨ΔE_tr⟩/T and ⟨ΔE_rot⟩/T per collision and their standard errors.

    ``t_over_m``: T/m (m²/s²); ``tau``: T_r/T; ``contact_law``: an ``lfo.core.scene.ContactLaw``.
    """
    if partner not in ("particle", "wall"):
        raise ValueError(f"partner = {partner!r}; allowed: 'particle' or 'wall'")
    sums = _sample(int(samples), float(t_over_m), float(tau * t_over_m), float(radius),
                   contact_params(contact_law), partner == "particle", int(seed))
    w = sums[0]
    n_eff = w * w / sums[5]                      # effective sample size of the weighted mean
    out = []
    for first, second in ((sums[1], sums[2]), (sums[3], sums[4])):
        mean = first / w
        var = second / w - mean * mean
        out += [mean, math.sqrt(max(var, 0.0) / n_eff)]
    return -out[0], out[1], out[2], out[3]
