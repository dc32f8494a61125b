"""Energy input of a sinusoidally vibrating plate into a Maxwellian gas, valid at any plate
speed (the ``bottom = "kinetic"`` option of :class:`hydro.model.ContinuumModel`; docs/physics.md §4.10).

Model (derived here; the phase-averaged first-impact flux of kinetic theory). The plate moves
with U(θ) = V cos θ, V = a0 ω0, and meets a gas of density n_w (contact density, m⁻³) and
temperature T_w (J) that is Maxwellian and at rest in the mean frame: vertical velocities v
Gaussian with variance c² = T_w/m. Grains with v < U hit it at the rate n_w f(v)(U − v) per
unit area (the flux through a moving surface — exact for any amplitude as long as the gas
next to the plate is this Maxwellian), with a relative approach speed w = U − v, and leave with
v' = U + e_w w, gaining ΔE = (m/2)[2(1 + e_w) U w − (1 − e_w²) w²]. With a = U/c and the
standard normal density and distribution φ, Φ, the truncated Gaussian moments give, per
unit area and time at plate phase θ,

    Q(U) = (m n_w / 2) { 2(1 + e_w) U c² [(1 + a²) Φ(a) + a φ(a)]
                         − (1 − e_w²) c³ [(a² + 2) φ(a) + (a³ + 3a) Φ(a)] },

and the plate's energy flux into the gas is q(0) = ⟨Q(V cos θ)⟩ over θ uniform in [0, 2π)
(impacts at every phase; trapezoidal rule with ``PHASES`` nodes, spectrally accurate because
Q is smooth and periodic in θ).

Limits (tests/test_hydro_ingredients.py):
- V/c → 0: the O(V²) expansion is the small-amplitude flux J of docs/physics.md §4.10,
  n_w √(2mT_w/π) V² (1 + e_w)(1 + 3e_w)/8 − n_w (1 − e_w²) T_w √(T_w/(2πm)) — so J is this
  model's small-*speed* limit (V ≪ √(T_w/m)), not a small-amplitude one;
- V = 0: the loss at an inelastic wall at rest, exactly;
- V/c → ∞: the plate hits every grain it meets at speed ≈ U on its way up,
  q → m n_w (1 + e_w)² V³/(3π).

What it leaves out: the grains the plate itself launched (the incoming gas is assumed
Maxwellian at rest, i.e. re-thermalised before its next impact: valid when the mean free path
at the plate is short compared with the distance V/ω0 = a0 a grain travels in a plate period;
at the default scene a0 = 4 d against ℓ ≈ a few d, marginal), gravity during the approach
(g/ω0 ≪ c), and the plate's displacement (the gas is uniform over the stroke). e_w is a
single value per evaluation (the caller's; with ``inelasticity = "effective"`` the wall
ε_eff at T_w, i.e. thermal impact speeds rather than the relative speeds w).
"""

from __future__ import annotations

import math

from numba import njit, vectorize

PHASES = 64
"""Trapezoidal nodes over the plate phase (error < 1e-14 relative for V/c ≤ 10)."""

_SQRT_2PI = math.sqrt(2.0 * math.pi)


@njit(cache=True, error_model="numpy")
def phase_flux_scalar(n_w, T_w, m, e_w, U):
    """Q(U): energy flux (W/m²) into the gas while the plate moves at speed U (m/s, upward > 0)."""
    c = math.sqrt(T_w / m)
    a = U / c
    pdf = math.exp(-0.5 * a * a) / _SQRT_2PI
    cdf = 0.5 * math.erfc(-a / math.sqrt(2.0))
    gain = 2.0 * (1.0 + e_w) * U * c * c * ((1.0 + a * a) * cdf + a * pdf)
    loss = (1.0 - e_w * e_w) * c ** 3 * ((a * a + 2.0) * pdf + (a ** 3 + 3.0 * a) * cdf)
    return 0.5 * m * n_w * (gain - loss)


@njit(cache=True, error_model="numpy")
def kinetic_plate_flux_scalar(n_w, T_w, m, e_w, v_plate):
    """q(0) = ⟨Q(V cos θ)⟩_θ (W/m²), V = ``v_plate`` = a0 ω0 (m/s); n_w contact density (m⁻³), T_w (J)."""
    total = 0.0
    for j in range(PHASES):
        total += phase_flux_scalar(n_w, T_w, m, e_w, v_plate * math.cos(2.0 * math.pi * j / PHASES))
    return total / PHASES


@njit(cache=True, error_model="numpy")
def plate_impact_rate_scalar(n_w, T_w, m, v_plate):
    """Impacts per unit plate area and time (m⁻² s⁻¹): ⟨n_w c [a Φ(a) + φ(a)]⟩_θ, a = V cos θ / c.

    The grains with v < U at the rate n_w f(v)(U − v), integrated over v (same model as the flux);
    at V = 0 it is the flux of a wall at rest, n_w √(T_w/(2π m)). Used for the plate's frictional
    loss (rate × ε_f T_w) and the TC model's elastic share (:mod:`hydro.fv_operator`).
    """
    c = math.sqrt(T_w / m)
    total = 0.0
    for j in range(PHASES):
        a = v_plate * math.cos(2.0 * math.pi * j / PHASES) / c
        total += a * 0.5 * math.erfc(-a / math.sqrt(2.0)) + math.exp(-0.5 * a * a) / _SQRT_2PI
    return n_w * c * total / PHASES


kinetic_plate_flux = vectorize(["float64(float64, float64, float64, float64, float64)"],
                               cache=True)(kinetic_plate_flux_scalar.py_func)
kinetic_plate_flux.__doc__ = kinetic_plate_flux_scalar.__doc__

plate_impact_rate = vectorize(["float64(float64, float64, float64, float64)"],
                              cache=True)(plate_impact_rate_scalar.py_func)
plate_impact_rate.__doc__ = plate_impact_rate_scalar.__doc__
