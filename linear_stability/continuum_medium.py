"""The continuum model's pointwise laws as a :class:`~linear_stability.p2_linearised.Medium`.

The P2 cross-check must linearise the same physics as the finite-volume operator but
share none of its discretisation, so this module composes only the pointwise closures of
:mod:`hydro.physics.closures` with the options of :class:`hydro.model.ContinuumModel`
(docs/physics.md §4):

    p    = n T p*(φ, e, χ)                               (Pa)
    μ_v  = 4η/3 + γ_b = η₀ (4η*/3 + γ*)                    (Pa s)
    κ    = κ₀ κ*,   μ = (T κ₀ / n) μ*  (0 when the μ term is off)
    Λ    = (3/2) n ζ T + Q_side                           (W/m³)
    β    = (P/A) μ_w p / u_s  (the linearisation of −(P/A) μ_w p tanh(u/u_s) at u = 0)
    J    = plate_flux(n_w, T, m, e_w, V) at the plate, V = a₀ω₀ ("flux") or 0 ("inelastic").

The wall density in the plate flux is the contact value n_w = p/T (hard-wall contact
theorem, as for the side walls) — this is an assumption about :mod:`hydro.fv_operator` that
the FV comparison test checks.
"""

from __future__ import annotations

import numpy as np

from hydro.physics import closures as C
from hydro.model import ContinuumModel
from lfo.core.errors import SceneError
from linear_stability.p2_linearised import Medium


def continuum_medium(scene, model: ContinuumModel) -> Medium:
    """Pointwise constitutive laws of ``model`` for the grains, column and drive of ``scene``.

    The P2 cross-check covers the constant-e closures only; a model with the scene's own
    contact laws (``inelasticity="effective"``, ``contact_friction``, ``tc_model``) or a
    calibrated plate is refused with a SceneError rather than silently linearised without them.
    """
    unsupported = [name for name, on in (("inelasticity='effective'", model.inelasticity != "constant"),
                                         ("contact_friction", model.contact_friction),
                                         ("tc_model", model.tc_model),
                                         ("plate_contact_factor", model.plate_contact_factor != 1.0)) if on]
    if unsupported:
        raise SceneError(f"the P2 cross-check does not implement {', '.join(unsupported)}; "
                         "allowed: the constant-e model options (use the finite-volume route)")
    m, d = scene.mass, scene.grains.diameter
    e, e_w = model.grain_restitution(scene), model.wall_restitution_for(scene)
    phi_f, phi_c = model.phi_freeze, (model.phi_close if model.chi_form == "torquato" else 2.0)
    if model.chi_form == "carnahan-starling":
        phi_f = 2.0
    volume = np.pi * d**3 / 6
    walls = scene.container.lateral == "walls"
    per_area = 2.0 * (1.0 / scene.container.width_x + 1.0 / scene.container.width_y) if walls else 0.0

    def chi(n):
        return C.chi(volume * n, phi_f, phi_c)

    def pressure(n, T):
        return n * T * C.pressure_star(volume * n, e, chi(n))

    def viscosity(n, T):
        phi, x = volume * n, chi(n)
        return C.eta0(T, m, d) * (4.0 / 3.0 * C.eta_star(phi, e, x) + C.gamma_star(phi, e, x))

    def conductivity(n, T):
        return C.kappa0(T, m, d) * C.kappa_star(volume * n, e, chi(n))

    def density_heat_flux(n, T):
        if not model.mu_term:
            return np.zeros_like(n)
        phi = volume * n
        form = 1.0 if model.mu_form == "gd99" else 0.0
        mu_s = C.mu_star(phi, e, chi(n), C.dchi_dphi(phi, phi_f, phi_c), form)
        return T * C.kappa0(T, m, d) / n * mu_s

    def sink(n, T):
        cooling = 1.5 * n * T * C.cooling_rate(n, T, m, d, C.zeta_star(e, chi(n)))
        side = C.sidewall_loss(pressure(n, T), T, m, e_w, per_area) if (walls and model.side_walls) else 0.0
        return cooling + side

    def drag(n, T):
        if model.wall_friction == 0.0 or not walls:
            return np.zeros_like(n)
        return per_area * model.wall_friction * pressure(n, T) / model.friction_speed

    plate_speed = {"flux": scene.driving.amplitude * scene.omega0, "inelastic": 0.0}.get(model.bottom)

    def wall_flux(n, T):
        return C.plate_flux(pressure(n, T) / T, T, m, e_w, plate_speed)

    return Medium(grain_mass=m, gravity=scene.driving.gravity, pressure=pressure, viscosity=viscosity,
                  conductivity=conductivity, density_heat_flux=density_heat_flux, sink=sink, drag=drag,
                  wall_flux=wall_flux if plate_speed is not None else None)
