"""The options of the 1-D continuum model, in one frozen dataclass.

:class:`ContinuumModel` holds every modelling choice of docs/physics.md §4 that is not a scene
value; the scene (:class:`lfo.core.scene.Scene`) gives the grains, the container and the drive.
``ContinuumModel()`` is the library's reference point (constant e, small-amplitude plate flux); the
named constructors give the validated models: :meth:`ContinuumModel.main_job` (the scene's contact
laws as ε_eff(T), the finite-speed plate input), :meth:`ContinuumModel.full` (plus contact friction
and the TC model) and :meth:`ContinuumModel.from_scene`, the model a scene's ``[continuum]`` table
describes — the one every command uses. Change one option with
``dataclasses.replace(model, bottom="thermal")`` or ``ContinuumModel(bottom="thermal")``.
A value that is not allowed raises :class:`lfo.core.errors.SceneError` naming the option.

Options and defaults
--------------------
restitution : float or None (default None)
    The effective constant grain–grain restitution e used by every closure. None takes the
    scene's nominal value: r0 for the constant law, r̄ (0.93 at v̄ = 0.3 m/s) for the power law.
wall_restitution : float or None (default None)
    Grain–wall (plate and side walls) restitution e_w; None: the scene's wall law, nominal value.
inelasticity : "constant" (default) | "effective"
    How e enters the closures.
    - "constant": e = ``restitution`` (or the scene law's nominal value) in every closure, e_w
      likewise at the plate and the side walls;
    - "effective": the scene's own restitution laws, averaged over the impact speeds of a
      Maxwellian gas at the local temperature (docs/physics.md §4.6, :mod:`hydro.physics.effective_inelasticity`):
      e(T) = √(1 − ε_eff(T)) of ``contacts.particle`` (pairs) in every closure (p*, η*, γ*,
      κ*, μ*, ζ*), e_w(T) = √(1 − ε_eff,wall(T)) of ``contacts.wall`` at the plate and the side
      walls, each at its own cell's (or the plate's) T; tabulated by :mod:`hydro.physics.inelasticity_table`.
      ``restitution`` and ``wall_restitution`` must then be None.
contact_friction : bool (default False)
    Add the frictional (tangential) dissipation of the scene's Walton rule (Coulomb ``friction``
    μ, ``tangential_restitution`` β₀ of ``contacts.particle`` and ``contacts.wall``) to the energy
    sinks: ε = ε_eff + ε_f(T) per collision, ε_f the translational energy lost through the
    tangential impulse in a Maxwellian gas whose rotational temperature is set by its own
    steady balance (:mod:`hydro.physics.frictional_inelasticity`, tabulated per scene). It enters the
    cooling rate ζ, the side-wall loss and the plate's loss term; the transport closures (p*, η*,
    γ*, κ*, μ*) keep the normal e (friction changes the normal impulse not at all, and the
    tangential momentum transfer is not modelled). Needs ``inelasticity = "effective"``.
    μ = 0 or β₀ = −1 give ε_f = 0: the model without the option, exactly.
tc_model : bool (default False)
    The scene's TC model (``contacts.particle.tc``, ``contacts.wall.tc``): the energy sinks of
    pair collisions scale with exp(−2 ν t_c), those of wall and plate impacts with exp(−ν t_c), ν
    the collision rate per grain (:mod:`hydro.physics.tc_model`, with the derivation); at the plate the
    elastic impacts act as a wall with e_w = 1. t_c = 0 leaves the model unchanged, exactly.
plate_contact_factor : float (default 1.0)
    Multiplies the contact density p_w/T_w that the "flux", "kinetic" and "inelastic" plates meet
    (every term of their q(0) is proportional to it): the share of the gas next to the plate that a
    plate of finite stroke actually touches. 1 is the model as derived; any other value is a
    constant to be calibrated on steady data (the particles' measured plate flux) and named.
chi_form : "torquato" (default) | "carnahan-starling"
    χ(φ): CS below ``phi_freeze`` and the Torquato form diverging at ``phi_close`` above it, or
    CS everywhere (diverges only at φ = 1).
phi_freeze, phi_close : 0.49, 0.64
mu_term : bool (default True)
    Keep the density-gradient heat flux −μ ∂_z n (GD99). ``mu_form`` "gd99" (default, with
    ∂_φ ln χ) or "mfix" (with dχ/dφ); see :mod:`hydro.physics.closures`.
side_walls : bool (default True)
    Energy loss at the side walls, Q_side = (P/A)(1 − e_w²) (p/T) T √(T/(2π m)), for a scene
    with lateral walls (a laterally periodic scene never has it).
wall_friction : float (default 0.0)
    Coulomb coefficient μ_w of the side-wall friction, a momentum sink −(P/A) μ_w p s(u, T)
    (docs/physics.md §4.9); 0 switches it off. ``friction_form`` chooses the smoothed sign s:
    - "regularised" (default): s = tanh(u/u_s), u_s = ``friction_speed`` (default 1e-3 m/s);
    - "kinetic": s = erf(u/√(2T/m)), the mean of sign(c_z) over the Maxwellian grains hitting
      the wall (vertical velocity c_z = u + Gaussian of variance T/m; every impact sliding,
      tangential impulse μ_w × the normal one, whose rate per wall area is p). No free speed.
      It neglects sticking impacts and the horizontal slip component (which lowers the
      small-u slope from √(2/π) to √(π/8) in units of √(m/T)); both make it an upper bound.
    At u = 0 both vanish: friction does not carry weight in the steady state (the static
    Janssen indeterminacy is not modelled); it damps motion, i.e. it enters the linear modes.
two_temperature : bool (default False)
    The gas carries two temperatures, T_z (vertical) and T_xy (horizontal), T = (T_z + 2 T_xy)/3: one
    more field E_z = n T_z/2 per cell (docs/physics.md §4.13, :mod:`hydro.physics.anisotropy`). The kinetic
    normal stress is n T_z (only the collisional viscosity stays in σ), the compression work and the
    plate's energy flux go into E_z, collisions relax E_z towards E/3 at the rate ν_R = p/η_k − ζ (which
    gives back GD99's kinetic viscosity in slow flows and Grad's 13-moment rate p/η₀ for dilute elastic
    spheres), 3/5 of the heat flux carries z-energy (Grad's closure), the plate law meets T_z, the side
    walls T_xy. No constant is added. Off until validated against the particles
    (docs/continuum_vs_particles.md).
heat_flux_limit : bool (default False)
    Bound every interior heat flux by the free-streaming flux of the gas at the face (docs/physics.md §4.14,
    :mod:`hydro.physics.anisotropy`): q = q_F/(1 + |q_F|/q_fs), q_F the Fourier (GD99, or with two
    temperatures Grad-split) flux, q_fs the energy flux that a half-Maxwellian carries one way — the most
    the gas can carry when the mean free path is long against the gradient (a Knudsen layer). Fourier
    wherever |q_F| ≪ q_fs; no constant.
knudsen_length : float (default 0.0, off)
    L (m) > 0: the heat-flux coefficients κ, μ become Sherman's transition-regime values κ/(1 + a ℓ/L),
    ℓ Enskog's local mean free path, a = 75π/64 from the dilute hard spheres' Fourier and free-molecular
    fluxes (docs/physics.md §4.15, :mod:`hydro.physics.knudsen_layer`): the conduction across a gas layer
    of thickness L whose Knudsen number ℓ/L is of order one. L → ∞ (ℓ/L → 0) is the Navier–Stokes gas.
    Off until validated against the particles (docs/continuum_vs_particles.md).
knudsen_viscosity : bool (default False)
    With ``knudsen_length``: the viscous stress coefficient 4η/3 + γ_b too becomes η/(1 + a_η ℓ/L), a_η = 5π/8
    from plane Couette flow's Newton and free-molecular stresses (docs/physics.md §4.15).
kinetic_viscosity_blend : float (default 0.0)
    Sensitivity only, with ``two_temperature``: adds this share of GD99's Navier–Stokes kinetic viscosity
    (4/3) η_k to the collisional stress, on top of the anisotropy that already is the kinetic stress (1
    counts it twice). ``studies/two_temperature_gas.py`` lowers it to 0 from the one-temperature moving
    plate's state; every route uses 0.
viscosity_scale, conduction_scale : float (default 1.0)
    Multiply the closures' 4η/3 + γ_b and the heat-flux coefficients κ, μ. For sensitivity
    studies only (``studies/gas_damping_sensitivity.py``: which transport damps the LFO); every
    route uses 1, and any other value is not a closure.
bottom : "flux" (default) | "kinetic" | "thermal" | "inelastic" | "adiabatic"
    The plate (z = 0, u = 0):
    - "flux": the small-amplitude vibrating-wall energy flux J(n_w, T_w) of docs/physics.md §4.10;
    - "kinetic": the phase-averaged first-impact flux of a plate moving at U = a0 ω0 cos θ into
      the Maxwellian gas at the plate, to all orders in a0 ω0 / √(T_w/m) (:mod:`hydro.physics.plate_input`;
      J is its small-speed limit);
    - "thermal": T(0) = T0 = ``thermal_prefactor`` · m (a0 ω0)²  (prefactor default 1.0, the
      naive estimate of docs/physics.md §2.6);
    - "inelastic": an impermeable inelastic wall at rest, q(0) = −(p_w/T_w)(1 − e_w²) T_w √(T_w/(2πm)),
      the choice for the time-resolved plate (``plate_motion=True``), where energy enters through
      the oscillating gravity;
    - "adiabatic": q(0) = 0 (for equilibrium tests: with e = e_w = 1 the exact state is barometric).
thermal_prefactor : float (default 1.0)
plate_motion : bool (default False)
    Time-resolved plate in the plate's frame: gravity becomes g_eff(t) = g − a0 ω0² sin(ω0 t),
    t the absolute time in s (docs/physics.md §4.10). The steady state needs False.
advection : "central" (default) | "upwind"
    Advected energy and momentum in :mod:`hydro.fv_operator`: linear interpolation (smooth, for
    steady states and linear modes) or first-order upwind (robust for violent transients).
The top is always a reflecting adiabatic wall at the container height (u = 0, q = 0).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from lfo.core.errors import SceneError

BOTTOM_KINDS = ("flux", "kinetic", "thermal", "inelastic", "adiabatic")
CHI_FORMS = ("torquato", "carnahan-starling")
MU_FORMS = ("gd99", "mfix")
INELASTICITY_KINDS = ("constant", "effective")
FRICTION_FORMS = ("regularised", "kinetic")
ADVECTION_KINDS = ("central", "upwind")


@dataclass(frozen=True)
class ContinuumModel:
    """Modelling choices of the continuum (see the module docstring for each default)."""

    restitution: float | None = None
    wall_restitution: float | None = None
    inelasticity: str = "constant"
    contact_friction: bool = False
    tc_model: bool = False
    plate_contact_factor: float = 1.0
    chi_form: str = "torquato"
    phi_freeze: float = 0.49
    phi_close: float = 0.64
    mu_term: bool = True
    mu_form: str = "gd99"
    side_walls: bool = True
    wall_friction: float = 0.0
    friction_speed: float = 1e-3
    friction_form: str = "regularised"
    two_temperature: bool = False
    heat_flux_limit: bool = False
    knudsen_length: float = 0.0
    knudsen_viscosity: bool = False
    kinetic_viscosity_blend: float = 0.0
    viscosity_scale: float = 1.0
    conduction_scale: float = 1.0
    bottom: str = "flux"
    thermal_prefactor: float = 1.0
    plate_motion: bool = False
    advection: str = "central"

    def __post_init__(self) -> None:
        _choice("bottom", self.bottom, BOTTOM_KINDS)
        _choice("chi_form", self.chi_form, CHI_FORMS)
        _choice("mu_form", self.mu_form, MU_FORMS)
        _choice("inelasticity", self.inelasticity, INELASTICITY_KINDS)
        _choice("advection", self.advection, ADVECTION_KINDS)
        _choice("friction_form", self.friction_form, FRICTION_FORMS)
        if self.inelasticity == "effective":
            for name in ("restitution", "wall_restitution"):
                if getattr(self, name) is not None:
                    raise SceneError(f"model.{name} = {getattr(self, name)!r} is not allowed with "
                                     "inelasticity = 'effective' (the scene's laws are used); use None")
        if self.contact_friction and self.inelasticity != "effective":
            raise SceneError(f"model.contact_friction = True is not allowed with inelasticity = "
                             f"{self.inelasticity!r}; use inelasticity = 'effective'")
        for name in ("restitution", "wall_restitution"):
            value = getattr(self, name)
            if value is not None and not 0.0 < value <= 1.0:
                raise SceneError(f"model.{name} = {value!r} is not allowed; use 0 < e <= 1 or None (scene value)")
        if not 0.0 < self.phi_freeze < self.phi_close < 1.0:
            raise SceneError(f"model.phi_freeze = {self.phi_freeze!r}, phi_close = {self.phi_close!r} "
                             "are not allowed; need 0 < phi_freeze < phi_close < 1")
        if self.wall_friction < 0.0:
            raise SceneError(f"model.wall_friction = {self.wall_friction!r} is not allowed; use >= 0")
        if self.friction_speed <= 0.0:
            raise SceneError(f"model.friction_speed = {self.friction_speed!r} m/s is not allowed; use > 0")
        if not self.plate_contact_factor > 0.0:
            raise SceneError(f"model.plate_contact_factor = {self.plate_contact_factor!r} is not allowed; use > 0")
        if not 0.0 <= self.kinetic_viscosity_blend <= 1.0:
            raise SceneError(f"model.kinetic_viscosity_blend = {self.kinetic_viscosity_blend!r} is not allowed; "
                             "use 0 <= blend <= 1")
        if not self.knudsen_length >= 0.0:
            raise SceneError(f"model.knudsen_length = {self.knudsen_length!r} m is not allowed; use L > 0 (m), or 0 (off)")
        if self.knudsen_viscosity and not self.knudsen_length > 0.0:
            raise SceneError("model.knudsen_viscosity = True is not allowed without a knudsen_length L > 0 (m)")
        if self.knudsen_viscosity and self.two_temperature:
            raise SceneError("model.knudsen_viscosity = True is not allowed with two_temperature = True "
                             "(the two-temperature gas's kinetic stress is its anisotropy); use one of them")
        for name in ("viscosity_scale", "conduction_scale"):
            if not getattr(self, name) > 0.0:
                raise SceneError(f"model.{name} = {getattr(self, name)!r} is not allowed; use > 0")
        if self.thermal_prefactor <= 0.0:
            raise SceneError(f"model.thermal_prefactor = {self.thermal_prefactor!r} is not allowed; use > 0")

    @classmethod
    def main_job(cls) -> ContinuumModel:
        """The scene's own contact laws averaged over impact speeds (ε_eff(T)) and the plate's energy
        input at finite plate speed (``bottom = "kinetic"``), plate at rest: z_CM within 10 % of the
        particles for F = 8, 12, 16 (studies/results/continuum_ingredients.md)."""
        return cls(inelasticity="effective", bottom="kinetic")

    @classmethod
    def full(cls) -> ContinuumModel:
        """:meth:`main_job` with the scene's tangential friction and TC model in the energy sinks; its
        fixed-plate steady state needs the plug grid (``hydro.grid.plug_grid(scene, 3000)``)."""
        return dataclasses.replace(cls.main_job(), contact_friction=True, tc_model=True)

    @classmethod
    def from_scene(cls, scene, wall_friction: float | None = None) -> ContinuumModel:
        """The model of ``scene.continuum`` (:class:`lfo.core.scene.Continuum`), the one function that reads it.

        closures "effective": :meth:`main_job`'s ε_eff(T); "constant": the scene laws' nominal e.
        ``contact_friction``, ``tc_model`` as the table says; ``gas = "two-temperature"``: ``two_temperature``; a numeric ``wall_friction`` is the
        kinetic-form μ_w. ``plate = "moving"``: the time-resolved plate
        (:func:`hydro.plate_frame.plate_frame_model`: plate frame, inelastic plate, upwind advection);
        "fixed": the finite-speed plate input at rest, with the table's ``advection``.
        ``wall_friction`` (μ_w) replaces the table's value; it is required when the table says
        "measured" (the caller calibrates it on the named particle run, :mod:`lfo.app.continuum`).
        """
        c = scene.continuum
        mu = c.wall_friction if wall_friction is None else wall_friction
        if mu == "measured":
            raise SceneError("continuum.wall_friction = 'measured' needs its calibration on a particle run "
                             "(continuum.calibration_run, lfo.app.continuum.scene_continuum); or give a number mu_w >= 0")
        model = cls(inelasticity=c.closures, contact_friction=c.contact_friction, tc_model=c.tc_model,
                    bottom="kinetic", advection=c.advection, two_temperature=c.gas == "two-temperature")
        if mu > 0.0:
            model = dataclasses.replace(model, wall_friction=float(mu), friction_form="kinetic")
        if c.plate == "moving":
            from hydro.plate_frame import plate_frame_model

            model = plate_frame_model(model)
        return model

    def grain_restitution(self, scene) -> float:
        """The effective constant e for ``scene`` (the option, or the scene law's nominal value)."""
        return self.restitution if self.restitution is not None else scene.contacts.particle.restitution.nominal

    def wall_restitution_for(self, scene) -> float:
        """The effective constant e_w for ``scene``."""
        if self.wall_restitution is not None:
            return self.wall_restitution
        return scene.contacts.wall.restitution.nominal


def _choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise SceneError(f"model.{name} = {value!r} is not allowed; use one of {', '.join(allowed)}")
