"""The finite-volume operator of the 1-D continuum: d/dt(state) = f(t, state). THE shared one.

Equations (docs/physics.md §4.1), conservative form, z upward from the plate (plate frame):

    ∂_t n            = −∂_z (n u)
    ∂_t (m n u)      = −∂_z (p + m n u² − σ) − m n g_eff(t) − f_wall
    ∂_t E            = −∂_z (E u + q) − p ∂_z u + σ ∂_z u − (3/2) n ζ T − Q_side,   E = (3/2) n T
    σ = (4η/3 + γ_b) ∂_z u,    q = −κ ∂_z T − μ ∂_z n,
    g_eff(t) = g − a0 ω0² sin(ω0 t) if ``model.plate_motion`` else g   (t absolute, s),
    f_wall = (P/A) μ_w p tanh(w/u_s) or (P/A) μ_w p erf(w/√(2T/m))   (side-wall friction, off by default),
    w = u the slip past the side walls, which stand still in the lab: w = u + a0 ω0 cos(ω0 t) in the plate frame.

Restitution: constant e, e_w (``par[P_E]``, ``par[P_EW]``), or with ``inelasticity = "effective"``
e = √(1 − s ε_eff(T)) and e_w = √(1 − s ε_eff,wall(T)) at each cell's T (the plate's T_w at the
bottom wall), ε_eff from the per-scene table of :mod:`hydro.physics.inelasticity_table` (kernel argument
``table``), s = ``par[P_EPS_SCALE]``.

Energy sinks. The energy lost per pair collision is ε T with ε = 1 − e² (normal law only, the
default) or, with ``model.contact_friction``, ε = 1 − e² + s ε_f(T) (the frictional part of
:mod:`hydro.physics.frictional_inelasticity`, table rows ROW_*_FRICTION); likewise ε_w = 1 − e_w² (+ s ε_f,wall)
per wall impact. With ``model.tc_model`` both are multiplied by the inelastic share of the TC model,
f = exp(−2 ν t_c) (pairs) and f_w = exp(−ν t_c) (walls), ν the collision rate per grain
(:mod:`hydro.physics.tc_model`). Then (3/2) n ζ T uses ζ* = ``cooling_star(f ε, e, χ)`` and
Q_side = ``wall_loss(p, T, m, f_w ε_w, P/A)``; the transport closures keep e.

The closures are :mod:`hydro.physics.closures`; the options :class:`hydro.model.ContinuumModel`.

Discretisation (staggered, second order on smooth grids, :class:`hydro.grid.Grid`):
n, E in cells i = 0 … N−1; the momentum density G = m n u on the interior faces k = 1 … N−1
(face k between cells k−1 and k). Faces 0 (plate) and N (top) are walls: u = 0, no mass
flux, NOT part of the state. Face values are linear interpolations with ``grid.weights``;
gradients at face k are differences over ``grid.spacings``. Mass is conserved to round-off
by construction: Σ_i Δz_i dn_i/dt telescopes to the wall fluxes, which are zero.
The mass flux n u is G/m itself. The advected E (faces) and m n u (cell centres) are
central (linear interpolation, the default: smooth, right for linearisation about u = 0) or
first-order upwind (``model.advection = "upwind"``, for violent time-resolved runs); both
stay inside the stencil below.

Bottom wall (face 0): wall values n_w, T_w are log-linear extrapolations from cells 0 and 1
(second order, positive); the contact density is p_w/T_w = n_w p*(φ_w), times
``model.plate_contact_factor`` (1 by default).
  "flux":      q(0) = J(p_w/T_w, T_w) of docs/physics.md §4.10 with V = a0 ω0;
  "kinetic":   q(0) = the phase-averaged flux of :mod:`hydro.physics.plate_input` at (p_w/T_w, T_w), V = a0 ω0;
  "thermal":   q(0) = −κ_0 (T_0 − T0)/z_c[0] − μ_0 (n_1 − n_0)/(z_c[1] − z_c[0]),  T0 = c m (a0ω0)²;
  "inelastic": q(0) = J with V = 0 (the loss at an inelastic wall at rest);
  "adiabatic": q(0) = 0.
For "flux", "kinetic" and "inelastic", ``model.contact_friction`` subtracts the plate's frictional
loss R ε_f,wall(T_w) T_w, R = ``plate_impact_rate`` (V = a0 ω0 for "kinetic", else 0), and
``model.tc_model`` mixes q(0) = f_w q(0; e_w, friction) + (1 − f_w) q(0; e_w = 1, no friction)
with f_w at the plate's (n_w, T_w).
Top wall (face N, z = H = container height): reflecting and adiabatic.

State vector ``y`` (float64, length 3N − 1, or 4N − 1 with ``two_temperature``; SI):
    y[0 : N]          n_i    number density in cell i (m⁻³)
    y[N : 2N−1]       G_k    momentum density m n u at interior face k = 1 … N−1 (kg m⁻² s⁻¹)
    y[2N−1 : 3N−1]    E_i    = (3/2) n_i T_i, energy density of the fluctuations (J m⁻³)
    y[3N−1 : 4N−1]    E_z,i  = (1/2) n_i T_z,i, its vertical part (``two_temperature`` only)
The slices are ``op.n_slice``, ``op.momentum_slice``, ``op.energy_slice`` and ``op.z_energy_slice``
(None without the option).

Two temperatures (``model.two_temperature``, docs/physics.md §4.13, :mod:`hydro.physics.anisotropy`):
the momentum flux is Π = n T_z + n T (p* − 1) + m n u u_c − σ_c with only the collisional viscosity in
σ_c; the side-wall friction and loss see the horizontal stress p_xx = n T_xy + n T (p* − 1) and T_xy;
the plate law sees the vertical T_z at the plate and its flux q(0) goes into E_z;

    ∂_t E_z = −∂_z(E_z u + q_z) + (σ_c − Π_p) ∂_z u − ν_R (E_z − E/3) − (T_z/3T)(3/2) n ζ T,
    q_z = (3/5)(−κ ∂_z T_z − μ ∂_z n),   q = q_z + (2/5)(−κ ∂_z T_xy − μ ∂_z n),

Π_p = n T_z + n T (p* − 1), and the E equation is the one above with Π_p for p, σ_c for σ and this q
(GD99's q when T_z = T); at the plate q_z(0) = q(0).

Transition-regime conduction (``model.knudsen_length`` L > 0, docs/physics.md §4.15): κ and μ of every cell
times Sherman's 1/(1 + a ℓ/L), ℓ Enskog's mean free path of the cell (:mod:`hydro.physics.knudsen_layer`);
with ``model.knudsen_viscosity`` (one temperature) also 4η/3 + γ_b × 1/(1 + a_η ℓ/L).

Free-streaming bound (``model.heat_flux_limit``, docs/physics.md §4.14): each interior-face flux q_F of
the above becomes q_F/(1 + |q_F|/q_fs), q_fs the energy flux of the half-Maxwellian at the face's n and
temperatures (:func:`hydro.physics.anisotropy.free_streaming_flux_scalar`: n T_z √(T_z/2πm) for the
z-energy, n T_xy √(T_z/2πm) for the xy-energy; their sum at T_z = T_xy = T for the one-temperature q).

Usage
-----
>>> op = FVOperator(Scene.default(), ContinuumModel(), Grid.stretched(0.15, 400, 20))
>>> y = op.state(n, T)                    # u = 0 (or op.state(n, T, u_faces))
>>> dydt = op.rhs(t, y)                   # one numba call; or op.rhs(t, y, extra_stress=s, extra_heat_flux=q)
>>> J = op.jacobian(t, y)                 # scipy.sparse CSC, coloured FD (15 evaluations; central=True: 30)
>>> S = op.jac_sparsity()                 # CSC bool pattern, for solve_ivp(..., jac_sparsity=S)
>>> op.z_cm(y); op.fields(y); op.diagnostics(t, y); op.transport_at_flux_points(y)
>>> op.restitutions(T)                    # (e, e_w) the operator uses at temperatures T (J)

Noise hook: ``extra_stress`` (N, Pa, at cell centres, where σ lives) is added to σ in the
momentum flux AND in the viscous work σ ∂_z u; ``extra_heat_flux`` (N−1, W/m², at interior
faces, where q lives) is added to q. The right-hand side is affine in both.

For jitted callers: ``hydro.fv_operator.evaluate(t, y, *op.kernel_args, extra_stress,
extra_heat_flux, out, diag)`` is the kernel itself (``op.kernel_args`` = grid arrays, parameter
vector and ε_eff table); ``diag`` is a (N_DIAG, N+1) work array filled with the rows named D_*.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.sparse as sp
from numba import njit

from hydro.physics import anisotropy as an
from hydro.physics import closures as cl
from hydro.physics import knudsen_layer as kl
from hydro.numerics.theta_stepper import LinearlyImplicitStepper
from hydro.grid import Grid
from hydro.physics import tc_model as tc
from hydro.physics.inelasticity_table import (ROW_PARTICLE, ROW_PARTICLE_FRICTION, ROW_WALL, ROW_WALL_FRICTION,
                                      inelasticity_at, inelasticity_table)
from hydro.model import ContinuumModel
from hydro.physics.plate_input import kinetic_plate_flux_scalar, plate_impact_rate_scalar
from hydro.numerics.sparse_jacobian import ColouredDifferences, band_colours, band_pattern
from lfo.core.errors import SceneError

# ------------------------------------------------------------------ parameter vector layout
P_MASS, P_DIAMETER, P_E, P_EW, P_G, P_PLATE_ACC, P_OMEGA, P_MOTION, P_VPLATE, P_BOTTOM, \
    P_TWALL, P_PHI_F, P_PHI_C, P_MU_ON, P_MU_LN, P_SIDE_PA, P_FRICTION, P_USLIP, P_UPWIND, \
    P_EFFECTIVE, P_EPS_SCALE, P_FRICTION_KINETIC, P_CONTACT_FRICTION, P_TC_PAIR, P_TC_WALL, P_WALLS_PA, \
    P_PLATE_CONTACT, P_VISC_SCALE, P_COND_SCALE, P_TWO_T, P_RELAX_SCALE, P_FLUX_LIMIT, P_KINETIC_VISC, \
    P_KNUDSEN_LENGTH, P_KNUDSEN_VISC, N_PAR = range(36)
"""P_EFFECTIVE: 1 for ``inelasticity = "effective"`` (e, e_w from the ε_eff table at the local T);
P_EPS_SCALE: s multiplying ε_eff there (1 for the model; the steady solver's continuation
lowers it); P_FRICTION_KINETIC: 1 for ``friction_form = "kinetic"``; P_CONTACT_FRICTION: 1 for
``contact_friction``; P_TC_PAIR, P_TC_WALL: t_c (s) of the pair and wall laws with ``tc_model``
(else 0); P_WALLS_PA: P/A of the lateral walls (m⁻¹; 0 if periodic), for the wall impact rate;
P_PLATE_CONTACT: ``plate_contact_factor`` (multiplies the plate's contact density); P_VISC_SCALE,
P_COND_SCALE: ``viscosity_scale``, ``conduction_scale`` (multiply 4η/3 + γ_b and κ, μ); P_TWO_T: 1 for
``two_temperature`` (the field E_z); P_RELAX_SCALE: multiplies the anisotropy's relaxation rate ν_R (1 for
the model; the two-temperature steady solver's continuation starts it large); P_FLUX_LIMIT: 1 for
``heat_flux_limit`` (the free-streaming bound of the heat flux; q_fs is divided by it, so values in (0, 1)
weaken the bound: the two-temperature steady solver's continuation), 0 without; P_KINETIC_VISC:
``kinetic_viscosity_blend`` (share of (4/3) η_k added to the two-temperature gas's stress); P_KNUDSEN_LENGTH:
``knudsen_length`` L (m; 0: off), Sherman's transition-regime conduction κ, μ × 1/(1 + a ℓ/L); P_KNUDSEN_VISC: 1 for
``knudsen_viscosity`` (4η/3 + γ_b × 1/(1 + a_η ℓ/L) as well)."""
BOTTOM_ADIABATIC, BOTTOM_THERMAL, BOTTOM_FLUX, BOTTOM_INELASTIC, BOTTOM_KINETIC = 0.0, 1.0, 2.0, 3.0, 4.0
"""Codes of the plate condition in ``par[P_BOTTOM]`` (``model.bottom``, see hydro.model)."""
BOTTOM_CODE = {"adiabatic": BOTTOM_ADIABATIC, "thermal": BOTTOM_THERMAL, "flux": BOTTOM_FLUX,
               "inelastic": BOTTOM_INELASTIC, "kinetic": BOTTOM_KINETIC}

# ------------------------------------------------------------------ diagnostic rows
D_T, D_P, D_VISC, D_KAPPA, D_MU, D_DISS, D_SIDE, D_Q, D_KAPPA_F, D_T_F, D_U, D_N_F, D_E, D_EW, \
    D_EPS, D_EPS_W, D_TC_PAIR, D_PI, D_TZ, D_PXX, D_RELAX, D_QZ, D_TZ_F, N_DIAG = range(24)
"""Rows of ``diag`` (length N+1 each; cell rows use [0:N], face rows [0:N+1]):
T (J), p (Pa), 4η/3 + γ_b (Pa s), κ (m⁻¹ s⁻¹), μ (W m² per unit n-gradient), dissipation (3/2) n ζ T
(W/m³), Q_side (W/m³) in cells; total heat flux q incl. the extra one (W/m², faces 0 … N; face 0 is
the wall flux), κ, T, u (m/s) and n at faces (interpolated; the wall faces hold the cell-0 /
cell-(N−1) values for κ, T, n and u = 0); e and e_w used in each cell; the loss per collision ε and
per wall impact ε_w (in units of T, TC share included), the TC model's inelastic pair share f, and the
momentum flux Π = p + m n u u_c − σ at cell centres (Pa); T_z (J), the horizontal normal stress p_xx (Pa)
and the exchange ν_R (E_z − E/3) from E_z to E_xy (W/m³) in cells (T_z = T, p_xx = p, 0 without
``two_temperature``); the flux of E_z at the faces, q_z (W/m², two temperatures only); T_z at the faces
(interpolated as T; the face T without ``two_temperature``)."""

STENCIL_REACH = 2
"""Every component of f at position r (cell i or face k ↦ position i or k) depends on state
components at positions r − 2 … r + 2 only."""


@njit(cache=True, error_model="numpy")
def restitution_at(T, m, par, table, row):
    """The restitution the operator uses at temperature T (J): constant, or √(1 − s ε_eff(T/m))."""
    if par[P_EFFECTIVE] == 0.0:
        return par[P_E] if row == ROW_PARTICLE else par[P_EW]
    return math.sqrt(1.0 - par[P_EPS_SCALE] * inelasticity_at(T / m, table, row))


@njit(cache=True, error_model="numpy")
def evaluate(t, y, zc, dz, h, w, par, table, extra_stress, extra_heat, out, diag):
    """The right-hand side f(t, y) into ``out`` (3N − 1) and the fields into ``diag`` (numba kernel)."""
    N = zc.size
    m = par[P_MASS]
    d = par[P_DIAMETER]
    phi_f = par[P_PHI_F]
    phi_c = par[P_PHI_C]
    grain_volume = math.pi * d ** 3 / 6.0
    i_mom = N
    i_en = 2 * N - 1
    i_z = 3 * N - 1
    two_t = par[P_TWO_T] != 0.0

    # ---- cell fields
    for i in range(N):
        n = y[i]
        T = y[i_en + i] / (1.5 * n)
        e = restitution_at(T, m, par, table, ROW_PARTICLE)
        e_w = restitution_at(T, m, par, table, ROW_WALL)
        diag[D_E, i] = e
        diag[D_EW, i] = e_w
        phi = grain_volume * n
        c = cl.chi_scalar(phi, phi_f, phi_c)
        # the dimensionless coefficients shared by the closures, each evaluated once (closures' _given forms)
        cs = cl.c_star_scalar(e)
        zs = cl.cooling_star_given(1.0 - e * e, c, cs)
        ps = cl.pressure_star_scalar(phi, e, c)
        eta_k = cl.eta_k_star_given(phi, e, c, cs, zs)
        gamma = cl.gamma_star_given(phi, e, c, cs)
        nu_kappa = cl.nu_kappa_star_given(e, c, cs)
        kappa_k = cl.kappa_k_star_given(phi, e, c, cs, ps, zs, nu_kappa)
        p = n * T * ps
        et0 = cl.eta0_scalar(T, m, d)
        k0 = 3.75 / m * et0
        diag[D_T, i] = T
        if two_t:       # the kinetic normal stresses are n T_z and n T_xy (hydro.physics.anisotropy)
            T_z = 2.0 * y[i_z + i] / n
            diag[D_TZ, i] = T_z
            diag[D_P, i] = p + n * (T_z - T)
            diag[D_PXX, i] = p + n * (0.5 * (3.0 * T - T_z) - T)
            diag[D_VISC, i] = par[P_VISC_SCALE] * et0 * (an.collisional_viscosity_star_given(phi, e, c, eta_k, gamma)
                                                          + par[P_KINETIC_VISC] * 4.0 / 3.0 * eta_k)
            diag[D_RELAX, i] = (par[P_RELAX_SCALE] * an.relaxation_rate_given(n, T, et0, ps, eta_k, zs)
                                * (y[i_z + i] - y[i_en + i] / 3.0))
        else:
            diag[D_TZ, i] = T
            diag[D_P, i] = p
            diag[D_PXX, i] = p
            diag[D_VISC, i] = par[P_VISC_SCALE] * et0 * (4.0 / 3.0 * cl.eta_star_given(phi, e, c, eta_k, gamma)
                                                          + gamma)
            if par[P_KNUDSEN_VISC] != 0.0:
                diag[D_VISC, i] *= kl.sherman_viscosity_factor_scalar(n, d, c, par[P_KNUDSEN_LENGTH])
            diag[D_RELAX, i] = 0.0
        conduction = par[P_COND_SCALE]
        if par[P_KNUDSEN_LENGTH] > 0.0:     # Sherman's transition-regime conduction (hydro.physics.knudsen_layer)
            conduction *= kl.sherman_factor_scalar(n, d, c, par[P_KNUDSEN_LENGTH])
        diag[D_KAPPA, i] = conduction * k0 * cl.kappa_star_given(phi, e, c, cs, kappa_k)
        if par[P_MU_ON] != 0.0:
            diag[D_MU, i] = conduction * T * k0 / n * cl.mu_star_given(
                phi, e, c, cl.dchi_dphi_scalar(phi, phi_f, phi_c), par[P_MU_LN], cs, ps, zs, nu_kappa, kappa_k)
        else:
            diag[D_MU, i] = 0.0
        eps, eps_w, f_pair = _losses_per_collision(n, T, p, c, e, e_w, par, table)
        diag[D_EPS, i] = eps
        diag[D_EPS_W, i] = eps_w
        diag[D_TC_PAIR, i] = f_pair
        diag[D_DISS, i] = 1.5 * n * T * cl.cooling_rate_scalar(n, T, m, d, cl.cooling_star_given(eps, c, cs))
        if two_t:       # side-wall impacts change the horizontal velocity: contact density p_xx/T_xy
            diag[D_SIDE, i] = cl.wall_loss_scalar(diag[D_PXX, i], 0.5 * (3.0 * T - diag[D_TZ, i]), m, eps_w,
                                                  par[P_SIDE_PA])
        else:
            diag[D_SIDE, i] = cl.wall_loss_scalar(p, T, m, eps_w, par[P_SIDE_PA])

    # ---- interior faces: interpolated fields, velocity, heat flux
    for k in range(1, N):
        wk = w[k - 1]
        nf = wk * y[k - 1] + (1.0 - wk) * y[k]
        diag[D_N_F, k] = nf
        diag[D_U, k] = y[i_mom + k - 1] / (m * nf)
        diag[D_T_F, k] = wk * diag[D_T, k - 1] + (1.0 - wk) * diag[D_T, k]
        if two_t:
            diag[D_TZ_F, k] = wk * diag[D_TZ, k - 1] + (1.0 - wk) * diag[D_TZ, k]
        else:
            diag[D_TZ_F, k] = diag[D_T_F, k]
        kf = wk * diag[D_KAPPA, k - 1] + (1.0 - wk) * diag[D_KAPPA, k]
        diag[D_KAPPA_F, k] = kf
        muf = wk * diag[D_MU, k - 1] + (1.0 - wk) * diag[D_MU, k]
        if two_t:       # Grad's 3/5 : 2/5 split, each part driven by its own temperature's gradient
            dT_z = diag[D_TZ, k] - diag[D_TZ, k - 1]
            dT_xy = 1.5 * (diag[D_T, k] - diag[D_T, k - 1]) - 0.5 * dT_z
            dn = y[k] - y[k - 1]
            q_z = an.Z_ENERGY_FLUX_SHARE * (-(kf * dT_z + muf * dn) / h[k - 1] + extra_heat[k - 1])
            q_xy = (1.0 - an.Z_ENERGY_FLUX_SHARE) * (-(kf * dT_xy + muf * dn) / h[k - 1] + extra_heat[k - 1])
            if par[P_FLUX_LIMIT] != 0.0:
                T_zf = diag[D_TZ_F, k]
                T_xyf = 1.5 * diag[D_T_F, k] - 0.5 * T_zf
                q_z = an.limited_flux_scalar(q_z, an.free_streaming_flux_scalar(nf, T_zf, T_zf, m) / par[P_FLUX_LIMIT])
                q_xy = an.limited_flux_scalar(q_xy,
                                              an.free_streaming_flux_scalar(nf, T_xyf, T_zf, m) / par[P_FLUX_LIMIT])
            diag[D_QZ, k] = q_z
            diag[D_Q, k] = q_z + q_xy
        else:
            q = (-(kf * (diag[D_T, k] - diag[D_T, k - 1]) + muf * (y[k] - y[k - 1])) / h[k - 1]
                 + extra_heat[k - 1])
            if par[P_FLUX_LIMIT] != 0.0:
                T_f = diag[D_T_F, k]
                q = an.limited_flux_scalar(q, 2.0 * an.free_streaming_flux_scalar(nf, T_f, T_f, m) / par[P_FLUX_LIMIT])
            diag[D_Q, k] = q
    for k in (0, N):
        j = 0 if k == 0 else N - 1
        diag[D_N_F, k] = y[j]
        diag[D_U, k] = 0.0
        diag[D_T_F, k] = diag[D_T, j]
        diag[D_TZ_F, k] = diag[D_TZ, j]
        diag[D_KAPPA_F, k] = diag[D_KAPPA, j]
    diag[D_Q, N] = 0.0

    # ---- bottom wall heat flux
    bottom = par[P_BOTTOM]
    if bottom == BOTTOM_ADIABATIC:
        q0 = 0.0
    elif bottom == BOTTOM_THERMAL:
        q0 = (-diag[D_KAPPA, 0] * (diag[D_T, 0] - par[P_TWALL]) / zc[0]
              - diag[D_MU, 0] * (y[1] - y[0]) / h[0])
    else:   # with two temperatures the plate meets the vertical one (its impacts change c_z only)
        n_w, n_contact, T_w, chi_w, e_w = plate_contact(y[0], y[1], diag[D_TZ, 0], diag[D_TZ, 1], zc[0], h[0],
                                                        par, table)
        q0 = _plate_flux(n_w, n_contact, T_w, chi_w, e_w, bottom, par, table)
    diag[D_Q, 0] = q0
    diag[D_QZ, 0] = q0
    diag[D_QZ, N] = 0.0

    # ---- mass
    for i in range(N):
        g_lo = y[i_mom + i - 1] if i > 0 else 0.0
        g_hi = y[i_mom + i] if i < N - 1 else 0.0
        out[i] = -(g_hi - g_lo) / (m * dz[i])

    # ---- momentum on interior faces: cell stresses first (σ, m n u_c²), then differences
    g_eff = par[P_G] - par[P_MOTION] * par[P_PLATE_ACC] * math.sin(par[P_OMEGA] * t)
    # the side walls stand still in the lab (as in particles/): in the plate frame the gas
    # slips past them at u + dz0/dt, z0 = a0 sin(ω0 t)
    v_walls = par[P_MOTION] * par[P_VPLATE] * math.cos(par[P_OMEGA] * t)
    upwind = par[P_UPWIND] != 0.0
    for i in range(N):
        diag[D_PI, i] = _momentum_flux(i, y, dz, diag, extra_stress, m, upwind)
    for k in range(1, N):
        flux_hi = diag[D_PI, k]
        flux_lo = diag[D_PI, k - 1]
        nf = diag[D_N_F, k]
        friction = 0.0
        if par[P_FRICTION] != 0.0:
            pf = w[k - 1] * diag[D_PXX, k - 1] + (1.0 - w[k - 1]) * diag[D_PXX, k]
            slip = diag[D_U, k] + v_walls
            if par[P_FRICTION_KINETIC] != 0.0:
                sign = math.erf(slip / math.sqrt(2.0 * diag[D_TZ_F, k] / m))
            else:
                sign = math.tanh(slip / par[P_USLIP])
            friction = par[P_FRICTION] * pf * sign
        out[i_mom + k - 1] = -(flux_hi - flux_lo) / h[k - 1] - m * nf * g_eff - friction

    # ---- energy in cells
    for i in range(N):
        s = (diag[D_U, i + 1] - diag[D_U, i]) / dz[i]
        sigma = diag[D_VISC, i] * s + extra_stress[i]
        f_hi = _energy_flux(i + 1, N, diag[D_Q, i + 1], y, i_en, w, diag[D_U, i + 1], upwind)
        f_lo = _energy_flux(i, N, diag[D_Q, i], y, i_en, w, diag[D_U, i], upwind)
        out[i_en + i] = (-(f_hi - f_lo) / dz[i] + (sigma - diag[D_P, i]) * s
                         - diag[D_DISS, i] - diag[D_SIDE, i])
        if two_t:       # E_z: all the compression work and the plate's flux, 3/5 of q inside (Grad)
            fz_hi = _energy_flux(i + 1, N, diag[D_QZ, i + 1], y, i_z, w, diag[D_U, i + 1], upwind)
            fz_lo = _energy_flux(i, N, diag[D_QZ, i], y, i_z, w, diag[D_U, i], upwind)
            out[i_z + i] = (-(fz_hi - fz_lo) / dz[i] + (sigma - diag[D_P, i]) * s - diag[D_RELAX, i]
                            - diag[D_DISS, i] * diag[D_TZ, i] / (3.0 * diag[D_T, i]))


@njit(cache=True, error_model="numpy")
def _losses_per_collision(n, T, p, chi_, e, e_w, par, table):
    """(f ε, f_w ε_w, f): energy lost per pair collision and per wall impact in units of T, TC share f.

    ε = 1 − e² (+ s ε_f(T) with contact friction), ε_w likewise; f = exp(−2 ν t_c), f_w = exp(−ν t_c)
    with the TC model (both 1 without it), ν = :func:`hydro.physics.tc_model.collision_rate_scalar`.
    """
    m = par[P_MASS]
    eps = 1.0 - e * e
    eps_w = 1.0 - e_w * e_w
    if par[P_CONTACT_FRICTION] != 0.0:
        eps += par[P_EPS_SCALE] * inelasticity_at(T / m, table, ROW_PARTICLE_FRICTION)
        eps_w += par[P_EPS_SCALE] * inelasticity_at(T / m, table, ROW_WALL_FRICTION)
    f_pair = 1.0
    if par[P_TC_PAIR] != 0.0 or par[P_TC_WALL] != 0.0:
        rate = tc.collision_rate_scalar(n, T, m, par[P_DIAMETER], chi_, p, par[P_WALLS_PA])
        f_pair = tc.inelastic_pair_fraction_scalar(rate, par[P_TC_PAIR])
        eps *= f_pair
        eps_w *= tc.inelastic_wall_fraction_scalar(rate, par[P_TC_WALL])
    return eps, eps_w, f_pair


@njit(cache=True, error_model="numpy")
def plate_contact(n0, n1, T0, T1, zc0, h0, par, table):
    """The gas as the plate sees it: (n_w, n_contact = p_w/T_w in m⁻³, T_w in J, χ_w, e_w).

    n_w and T_w by log-linear extrapolation from cells 0 and 1 (centres zc0 and zc0 + h0,
    m) to z = 0; the contact density n_w p*(φ_w) times ``plate_contact_factor``.
    """
    a = zc0 / h0
    n_w = n0 * (n0 / n1) ** a
    T_w = T0 * (T0 / T1) ** a
    m = par[P_MASS]
    phi_w = math.pi * par[P_DIAMETER] ** 3 / 6.0 * n_w
    e = restitution_at(T_w, m, par, table, ROW_PARTICLE)
    e_w = restitution_at(T_w, m, par, table, ROW_WALL)
    chi_w = cl.chi_scalar(phi_w, par[P_PHI_F], par[P_PHI_C])
    n_contact = par[P_PLATE_CONTACT] * n_w * cl.pressure_star_scalar(phi_w, e, chi_w)
    return n_w, n_contact, T_w, chi_w, e_w


@njit(cache=True, error_model="numpy")
def _plate_flux(n_w, n_contact, T_w, chi_w, e_w, bottom, par, table):
    """q(0) (W/m²) of the "flux" (2), "inelastic" (3) and "kinetic" (4) plates, with friction and TC.

    n_w: extrapolated density at the plate, n_contact = p_w/T_w its contact value (m⁻³), T_w (J).
    """
    m = par[P_MASS]
    v_plate = par[P_VPLATE] if bottom != BOTTOM_INELASTIC else 0.0
    if bottom == BOTTOM_KINETIC:
        q0 = kinetic_plate_flux_scalar(n_contact, T_w, m, e_w, v_plate)
    else:
        q0 = cl.plate_flux_scalar(n_contact, T_w, m, e_w, v_plate)
    if par[P_CONTACT_FRICTION] != 0.0:
        rate_v = v_plate if bottom == BOTTOM_KINETIC else 0.0
        eps_f = par[P_EPS_SCALE] * inelasticity_at(T_w / m, table, ROW_WALL_FRICTION)
        q0 -= plate_impact_rate_scalar(n_contact, T_w, m, rate_v) * eps_f * T_w
    if par[P_TC_WALL] != 0.0:
        rate = tc.collision_rate_scalar(n_w, T_w, m, par[P_DIAMETER], chi_w, n_contact / par[P_PLATE_CONTACT] * T_w,
                                     par[P_WALLS_PA])
        f_w = tc.inelastic_wall_fraction_scalar(rate, par[P_TC_WALL])
        if bottom == BOTTOM_KINETIC:
            elastic = kinetic_plate_flux_scalar(n_contact, T_w, m, 1.0, v_plate)
        else:
            elastic = cl.plate_flux_scalar(n_contact, T_w, m, 1.0, v_plate)
        q0 = f_w * q0 + (1.0 - f_w) * elastic
    return q0


@njit(cache=True, error_model="numpy")
def _momentum_flux(i, y, dz, diag, extra_stress, m, upwind):
    """p + (m n u) u_c − σ at the centre of cell i, u_c the mean of the two face velocities.

    The advected momentum m n u is m n_i u_c (central) or, with ``upwind``, G of the face
    upstream of the cell centre (zero at a wall).
    """
    N = dz.size
    u_lo = diag[D_U, i]
    u_hi = diag[D_U, i + 1]
    sigma = diag[D_VISC, i] * (u_hi - u_lo) / dz[i] + extra_stress[i]
    u_c = 0.5 * (u_lo + u_hi)
    if upwind:
        k = i if u_c > 0.0 else i + 1                  # upstream face
        advected = y[N + k - 1] if 0 < k < N else 0.0
    else:
        advected = m * y[i] * u_c
    return diag[D_P, i] + advected * u_c - sigma


@njit(cache=True, error_model="numpy")
def _face_value(k, y, offset, w, u, upwind):
    """Cell field y[offset + i] at interior face k: linear interpolation, or the upstream cell."""
    if upwind:
        return y[offset + k - 1] if u > 0.0 else y[offset + k]
    wk = w[k - 1]
    return wk * y[offset + k - 1] + (1.0 - wk) * y[offset + k]


@njit(cache=True, error_model="numpy")
def _energy_flux(k, N, q, y, offset, w, u, upwind):
    """Flux (W/m²) of the energy field y[offset + i] through face k of N cells: the conductive flux q,
    plus the field advected at the face velocity u on interior faces (the bottom and top faces carry
    none)."""
    if 0 < k < N:
        return q + _face_value(k, y, offset, w, u, upwind) * u
    return q


def parameter_vector(scene, model: ContinuumModel) -> np.ndarray:
    """The numba parameter vector (layout P_*) of ``scene`` under ``model`` (SI)."""
    if not scene.is_column:
        raise SceneError(f"container.kind = {scene.container.kind!r} is not allowed for the continuum; use 'column'")
    par = np.zeros(N_PAR)
    omega = scene.omega0
    a0 = scene.driving.amplitude
    par[P_MASS] = scene.mass
    par[P_DIAMETER] = scene.grains.diameter
    par[P_E] = model.grain_restitution(scene)
    par[P_EW] = model.wall_restitution_for(scene)
    par[P_G] = scene.driving.gravity
    par[P_PLATE_ACC] = a0 * omega ** 2
    par[P_OMEGA] = omega
    par[P_MOTION] = 1.0 if model.plate_motion else 0.0
    par[P_VPLATE] = a0 * omega
    par[P_BOTTOM] = BOTTOM_CODE[model.bottom]
    par[P_TWALL] = model.thermal_prefactor * scene.mass * (a0 * omega) ** 2
    par[P_PHI_F] = model.phi_freeze if model.chi_form == "torquato" else 2.0
    par[P_PHI_C] = model.phi_close
    par[P_MU_ON] = 1.0 if model.mu_term else 0.0
    par[P_MU_LN] = 1.0 if model.mu_form == "gd99" else 0.0
    walls = scene.container.lateral == "walls"
    perimeter_over_area = 2.0 * (1.0 / scene.container.width_x + 1.0 / scene.container.width_y)
    par[P_SIDE_PA] = perimeter_over_area if (walls and model.side_walls) else 0.0
    par[P_FRICTION] = perimeter_over_area * model.wall_friction if walls else 0.0
    par[P_USLIP] = model.friction_speed
    par[P_UPWIND] = 1.0 if model.advection == "upwind" else 0.0
    par[P_EFFECTIVE] = 1.0 if model.inelasticity == "effective" else 0.0
    par[P_EPS_SCALE] = 1.0
    par[P_FRICTION_KINETIC] = 1.0 if model.friction_form == "kinetic" else 0.0
    par[P_CONTACT_FRICTION] = 1.0 if model.contact_friction else 0.0
    par[P_TC_PAIR] = scene.contacts.particle.tc if model.tc_model else 0.0
    par[P_TC_WALL] = scene.contacts.wall.tc if model.tc_model else 0.0
    par[P_WALLS_PA] = perimeter_over_area if walls else 0.0
    par[P_VISC_SCALE] = model.viscosity_scale
    par[P_COND_SCALE] = model.conduction_scale
    par[P_PLATE_CONTACT] = model.plate_contact_factor
    par[P_TWO_T] = 1.0 if model.two_temperature else 0.0
    par[P_RELAX_SCALE] = 1.0
    par[P_FLUX_LIMIT] = 1.0 if model.heat_flux_limit else 0.0
    par[P_KINETIC_VISC] = model.kinetic_viscosity_blend
    par[P_KNUDSEN_LENGTH] = model.knudsen_length
    par[P_KNUDSEN_VISC] = 1.0 if model.knudsen_viscosity else 0.0
    return par


class FVOperator:
    """The discretised continuum of a scene on a grid (see the module docstring for the API).

    ``grid`` defaults to ``Grid.stretched(container height, cells, ratio=20)``.
    """

    def __init__(self, scene, model: ContinuumModel | None = None, grid: Grid | None = None,
                 cells: int = 400) -> None:
        self.scene = scene
        self.model = model if model is not None else ContinuumModel()
        self.grid = grid if grid is not None else Grid.stretched(scene.container.height, cells, 20.0)
        if abs(self.grid.height - scene.container.height) > 1e-12 * scene.container.height:
            raise SceneError(f"grid height {self.grid.height!r} m differs from container.height "
                             f"{scene.container.height!r} m")
        self.params = parameter_vector(scene, self.model)
        self.inelasticity_table = (inelasticity_table(scene, friction=self.model.contact_friction)
                                   if self.model.inelasticity == "effective" else np.zeros((4, 2)))
        g = self.grid
        self.kernel_args = (g.centres, g.widths, g.spacings, g.weights, self.params, self.inelasticity_table)
        N = g.cells
        self.n_cells = N
        two_t = self.model.two_temperature
        self.n_state = 4 * N - 1 if two_t else 3 * N - 1
        self.n_slice = slice(0, N)
        self.momentum_slice = slice(N, 2 * N - 1)
        self.energy_slice = slice(2 * N - 1, 3 * N - 1)
        self.z_energy_slice = slice(3 * N - 1, 4 * N - 1) if two_t else None
        self._zero_stress = np.zeros(N)
        self._zero_heat = np.zeros(N - 1)
        self._diag = np.zeros((N_DIAG, N + 1))
        self._positions = np.concatenate([np.arange(N), np.arange(1, N), np.arange(N)]
                                         + ([np.arange(N)] if two_t else []))

    @functools.cached_property
    def _pattern(self) -> sp.csc_matrix:
        """The Jacobian's sparsity (built on first use: the steady solver's coarse steps never need it)."""
        return band_pattern(self._positions, self._positions, STENCIL_REACH)

    @functools.cached_property
    def _fd(self) -> ColouredDifferences:
        """Coloured finite differences on :attr:`_pattern` (unknown kinds: n cells, u faces, T cells)."""
        N = self.n_cells
        kinds = np.concatenate([np.zeros(N), np.ones(N - 1), np.full(N, 2)]
                               + ([np.full(N, 3)] if self.z_energy_slice is not None else [])).astype(np.int64)
        return ColouredDifferences(self._pattern, band_colours(self._positions, kinds, STENCIL_REACH))

    # ------------------------------------------------------------------ state <-> fields
    @property
    def mass_per_area(self) -> float:
        """N / (Lx Ly), the number of grains per unit cross-section (m⁻²)."""
        return self.scene.n_particles / self.scene.area

    def state(self, n: np.ndarray, T: np.ndarray, u_faces: np.ndarray | None = None,
              T_z: np.ndarray | None = None) -> np.ndarray:
        """State vector from cell n (m⁻³), T (J) and optionally the interior-face u (N−1, m/s) and, with
        ``two_temperature``, the vertical temperature T_z (J; default T_z = T, the isotropic gas)."""
        N = self.n_cells
        y = np.empty(self.n_state)
        y[self.n_slice] = n
        y[self.energy_slice] = 1.5 * np.asarray(n) * np.asarray(T)
        if self.z_energy_slice is not None:
            y[self.z_energy_slice] = 0.5 * np.asarray(n) * np.asarray(T if T_z is None else T_z)
        elif T_z is not None:
            raise SceneError("T_z is only a field of the model with two_temperature = True")
        if u_faces is None:
            y[self.momentum_slice] = 0.0
        else:
            y[self.momentum_slice] = self.scene.mass * self.grid.to_faces(y[:N]) * np.asarray(u_faces)
        return y

    def vertical_temperature(self, y: np.ndarray) -> np.ndarray:
        """T_z = 2 E_z/n in cells (J); T itself for the one-temperature model."""
        if self.z_energy_slice is None:
            return y[self.energy_slice] / (1.5 * y[self.n_slice])
        return 2.0 * y[self.z_energy_slice] / y[self.n_slice]

    def fields(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(n in cells, u on all N+1 faces with u = 0 at the walls, T in cells)."""
        d = self.diagnostics(0.0, y)
        return y[self.n_slice].copy(), d["u_faces"], d["T"]

    def z_cm(self, y: np.ndarray) -> float:
        """Centre of mass ∫ z n dz / ∫ n dz (m)."""
        n = y[self.n_slice]
        return float(np.dot(n * self.grid.widths, self.grid.centres) / np.dot(n, self.grid.widths))

    def mass(self, y: np.ndarray) -> float:
        """∫ n dz (grains per m² of cross-section); conserved by the operator to round-off."""
        return self.grid.integrate(y[self.n_slice])

    # ------------------------------------------------------------------ evaluation
    def rhs(self, t: float, y: np.ndarray, extra_stress: np.ndarray | None = None,
            extra_heat_flux: np.ndarray | None = None) -> np.ndarray:
        """f(t, y) (new array). Optional noise fluxes: stress at cells (N), heat flux at interior faces (N−1)."""
        out = np.empty(self.n_state)
        evaluate(t, y, *self.kernel_args,
                 self._zero_stress if extra_stress is None else extra_stress,
                 self._zero_heat if extra_heat_flux is None else extra_heat_flux, out, self._diag)
        return out

    def diagnostics(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        """Named fields at (t, y): cell T, p, visc (4η/3+γ_b), kappa, mu, dissipation, side_loss, e, e_w,
        loss_per_collision ε, loss_per_wall_impact ε_w (units of T), tc_inelastic_share f,
        momentum_flux Π = p + m n u u_c − σ (Pa; Π_0 is the plate's force per area on the column);
        face q (N+1, with the wall flux at face 0), u_faces (N+1) and the f(t, y) as ``rhs``; T_z, p_xx and
        anisotropy_exchange ν_R (E_z − E/3) (W/m³) of the two-temperature gas (T, p and 0 without it), and its
        E_z flux q_z at the faces (N+1; two temperatures only)."""
        out = np.empty(self.n_state)
        diag = np.zeros((N_DIAG, self.n_cells + 1))
        evaluate(t, y, *self.kernel_args, self._zero_stress, self._zero_heat, out, diag)
        N = self.n_cells
        names = {"T": D_T, "p": D_P, "visc": D_VISC, "kappa": D_KAPPA, "mu": D_MU,
                 "dissipation": D_DISS, "side_loss": D_SIDE, "e": D_E, "e_w": D_EW,
                 "loss_per_collision": D_EPS, "loss_per_wall_impact": D_EPS_W, "tc_inelastic_share": D_TC_PAIR,
                 "T_z": D_TZ, "p_xx": D_PXX, "anisotropy_exchange": D_RELAX}
        result = {name: diag[row, :N].copy() for name, row in names.items()}
        result["q"] = diag[D_Q].copy()
        result["q_z"] = diag[D_QZ].copy()
        result["u_faces"] = diag[D_U].copy()
        result["momentum_flux"] = diag[D_PI, :N].copy()
        result["rhs"] = out
        return result

    def restitutions(self, T) -> tuple[np.ndarray, np.ndarray]:
        """(e, e_w) that the operator uses at temperatures ``T`` (J), with the current parameters."""
        t = np.atleast_1d(np.asarray(T, dtype=np.float64))
        m = self.scene.mass
        e = np.array([restitution_at(v, m, self.params, self.inelasticity_table, ROW_PARTICLE) for v in t])
        e_w = np.array([restitution_at(v, m, self.params, self.inelasticity_table, ROW_WALL) for v in t])
        return e.reshape(np.shape(T)), e_w.reshape(np.shape(T))

    def plate_contact_state(self, y: np.ndarray) -> tuple[float, float, float]:
        """(contact density p_w/T_w in m⁻³, T_w in J, e_w) at the plate, as the plate law sees them: T_w is
        extrapolated from the vertical temperature T_z of cells 0 and 1 (T with one temperature; a plate
        impact changes c_z only, docs/physics.md §4.13)."""
        n = y[self.n_slice]
        T_z = self.vertical_temperature(y)
        g = self.grid
        _, n_contact, T_w, _, e_w = plate_contact(n[0], n[1], T_z[0], T_z[1], g.centres[0], g.spacings[0],
                                                  self.params, self.inelasticity_table)
        return float(n_contact), float(T_w), float(e_w)

    def transport_at_flux_points(self, y: np.ndarray):
        """(T_c, η_tot_c = 4η/3 + γ_b at cells, T_f, κ_f at interior faces) — where σ and q live."""
        d = np.zeros((N_DIAG, self.n_cells + 1))
        out = np.empty(self.n_state)
        evaluate(0.0, y, *self.kernel_args, self._zero_stress, self._zero_heat, out, d)
        N = self.n_cells
        return d[D_T, :N].copy(), d[D_VISC, :N].copy(), d[D_T_F, 1:N].copy(), d[D_KAPPA_F, 1:N].copy()

    # ------------------------------------------------------------------ Jacobian
    def jac_sparsity(self) -> sp.csc_matrix:
        """Boolean CSC pattern (n_state × n_state) containing every non-zero of ∂f/∂y."""
        return self._pattern.copy()

    def theta_stepper(self, scale: np.ndarray, theta: float, refresh: int = 1):
        """The linearly implicit θ-method of :mod:`hydro.numerics.theta_stepper` on this operator (its sparsity,
        colouring, and the mass rows, which are linear in the state)."""
        return LinearlyImplicitStepper(self.rhs, self.jac_sparsity(), scale, theta=theta, colours=self._fd.colours,
                                       linear_rows=np.arange(self.n_cells), refresh=refresh)

    def state_scale(self, y: np.ndarray) -> np.ndarray:
        """Typical size of each state component (for difference steps and tolerances)."""
        scale = np.abs(y).copy()
        n = y[self.n_slice]
        T = y[self.energy_slice] / (1.5 * n)
        nf, Tf = self.grid.to_faces(n), self.grid.to_faces(T)
        scale[self.momentum_slice] = np.maximum(scale[self.momentum_slice],
                                                self.scene.mass * nf * np.sqrt(Tf / self.scene.mass))
        return scale

    def jacobian(self, t: float, y: np.ndarray, central: bool = False, terms=None) -> sp.csc_matrix:
        """∂f/∂y at (t, y), CSC, by coloured differences (15 evaluations; ``central``: 30, ≈1e-10 rel.).

        ``terms``: the function (t, y) -> array of the state's size differentiated instead of ``self.rhs``, on
        the same stencil: a group of f's terms (:mod:`linear_stability.mode_character`) or f with more
        around it (a drive ramp, a count of evaluations: :mod:`hydro.simulate`)."""
        func = self.rhs if terms is None else terms
        return self._fd.jacobian(lambda x: func(t, x), y, self.state_scale(y), central=central)
