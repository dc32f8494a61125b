"""Transition-regime heat conduction: Sherman's interpolation between Fourier and free-molecular flux.

Across a gas layer of thickness L whose mean free path ℓ is not small against L (a Knudsen layer,
Kn = ℓ/L of order one) the heat flux is neither Fourier's q_c = κ ΔT/L nor the free-molecular one
q_fm. Sherman's interpolation (F. S. Sherman, in *Rarefied Gas Dynamics* 3, 1963; the form of
the transition-regime Fourier problem in Springer, Adv. Heat Transfer 7, 163 (1971)) adds the two
resistances, 1/q = 1/q_c + 1/q_fm. For hard spheres of diameter d both limits are known exactly
(docs/physics.md §4.15, *derived there*):

- Fourier, dilute: κ₀ = (15/(4m)) η₀, η₀ = (5/(16 d²)) √(m T/π);
- free molecular, fully accommodating walls at T ± ΔT/2, small ΔT: each wall emits a half-Maxwellian,
  the mass flux vanishes, q_fm = n √(2T/(π m)) ΔT;

so q_c/q_fm = (75π/64) ℓ/L with ℓ = 1/(√2 π n d²), and Sherman's law is a conductivity
κ_eff = κ/(1 + a Kn), a = 75π/64 (:data:`SHERMAN_CONDUCTION`). At finite density the mean free path is
Enskog's, ℓ = 1/(√2 π n d² χ); ℓ → 0 in the plug, where κ_eff = κ. The same factor multiplies the
density-gradient flux μ ∂_z n (it is part of the same heat flux).

The viscous stress has the same two limits in plane Couette flow (walls at relative speed U, diffuse
reflection): Newton's η₀ U/L and the free-molecular n U √(m T/(2π)) (each wall's emitted half-Maxwellian
carries its velocity), so τ_c/τ_fm = (5π/8) ℓ/L and η_eff = η/(1 + a_η Kn), a_η = 5π/8
(:data:`SHERMAN_VISCOSITY`). The 1-D column's viscous stress is the normal one, (4η/3 + γ_b) ∂_z u; applying
the Couette interpolation to it (``ContinuumModel.knudsen_viscosity``) is an assumption of the model, not a
result of the two limits.

Units SI: n in m⁻³, d and L in m.
"""

from __future__ import annotations

import math

from numba import njit

SHERMAN_CONDUCTION = 75.0 * math.pi / 64.0
"""a = q_c/(q_fm Kn) for dilute hard spheres (≈ 3.68): Fourier's flux over the free-molecular one at Kn = 1."""
SHERMAN_VISCOSITY = 5.0 * math.pi / 8.0
"""a_η = τ_c/(τ_fm Kn) for dilute hard spheres (≈ 1.96): plane Couette flow, Newton's stress η₀ U/L over the
free-molecular one n U √(m T/(2π)) of two diffusely reflecting walls at relative speed U."""


@njit(cache=True, error_model="numpy")
def mean_free_path_scalar(n, d, chi_):
    """Enskog's mean free path ℓ = 1/(√2 π n d² χ) (m): n in m⁻³, d in m, χ the pair correlation at contact."""
    return 1.0 / (math.sqrt(2.0) * math.pi * n * d * d * chi_)


@njit(cache=True, error_model="numpy")
def sherman_factor_scalar(n, d, chi_, length):
    """κ_eff/κ = 1/(1 + a ℓ/L) of Sherman's interpolation across a layer of thickness ``length`` L (m)."""
    return 1.0 / (1.0 + SHERMAN_CONDUCTION * mean_free_path_scalar(n, d, chi_) / length)


@njit(cache=True, error_model="numpy")
def sherman_viscosity_factor_scalar(n, d, chi_, length):
    """η_eff/η = 1/(1 + a_η ℓ/L): the same interpolation for the viscous stress (``length`` L in m)."""
    return 1.0 / (1.0 + SHERMAN_VISCOSITY * mean_free_path_scalar(n, d, chi_) / length)
