"""The continuum's own time scales, estimated from its steady state (docs/physics.md §4.12, paper §III.D).

At the plate (temperature T_w, density n_w, packing φ_w, χ_w):

    λ  = T_w/(m g)                     gravitational height of the hot gas (m)
    c0 = √(T_w/m)                      thermal speed (m/s)
    ℓ  = 1/(√2 π n_w d² χ_w)           Enskog mean free path (m)
    τ_osc  ~ λ/c0,   τ_heat ~ λ²/(ℓ c0),   τ_diss ~ ℓ/(ε c0),   ε = 1 − e²

and the paper's scalings (from the drive alone): τ_osc = a0 f0/g, τ_heat = F a0 f0/g,
τ_diss = a0 f0/(g ε F), τ_d = a0 f0/(g F). The ratios say how far the continuum's hot gas
is from the naive T ∝ m (a0 ω0)² picture behind the scalings.
"""

from __future__ import annotations

import math

from hydro.physics import closures as cl


def continuum_timescales(steady, model, scene) -> dict[str, float]:
    """Continuum estimates and paper scalings of τ_osc, τ_heat, τ_diss (s), with λ, ℓ, c0."""
    m, d, g = scene.mass, scene.grains.diameter, scene.driving.gravity
    e = model.grain_restitution(scene)
    eps = 1.0 - e * e
    T_w, n_w = float(steady.T[0]), float(steady.n[0])
    phi_w = math.pi * d**3 / 6 * n_w
    phi_f = model.phi_freeze if model.chi_form == "torquato" else 2.0
    chi_w = float(cl.chi(phi_w, phi_f, model.phi_close))
    lam = T_w / (m * g)
    c0 = math.sqrt(T_w / m)
    ell = 1.0 / (math.sqrt(2.0) * math.pi * n_w * d * d * chi_w)
    a0f0 = scene.driving.amplitude * scene.driving.frequency
    F = scene.layers
    out = {
        "gas_height_m": lam, "thermal_speed_m_s": c0, "mean_free_path_m": ell,
        "tau_osc_continuum": lam / c0, "tau_heat_continuum": lam**2 / (ell * c0),
        "tau_diss_continuum": ell / (eps * c0) if eps > 0 else math.inf,
        "tau_osc_paper": a0f0 / g, "tau_heat_paper": F * a0f0 / g,
        "tau_diss_paper": a0f0 / (g * eps * F) if eps > 0 else math.inf,
        "tau_d_paper": a0f0 / (g * F),
    }
    for name in ("osc", "heat", "diss"):
        out[f"ratio_{name}"] = out[f"tau_{name}_continuum"] / out[f"tau_{name}_paper"]
    return out
