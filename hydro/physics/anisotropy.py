"""The two-temperature gas: the relaxation of T_z towards T_xy and the split of the energy fluxes.

docs/physics.md §4.13 written as code. The gas carries two temperatures, the vertical
T_z = m⟨c_z²⟩ and the horizontal T_xy = m⟨c_x²⟩ = m⟨c_y²⟩, with T = (T_z + 2 T_xy)/3; the
continuum's fields are E = (3/2) n T and E_z = (1/2) n T_z (:mod:`hydro.fv_operator`). Units:
n in m⁻³, T in J, m in kg, d in m, rates in s⁻¹.

The kinetic normal stress n T_z is the anisotropy itself, so the only viscous stress left is the
collisional transfer part, σ_c = (4 η_c/3 + γ_b) ∂_z u with η_c = η − η_k (GD99: η* = η_k*[1 +
(4/5)φχ(1 + e)] + (3/5)γ*, η_k = η₀ η_k* the kinetic part). The compression work −Π ∂_z u goes into
E_z, collisions move energy from E_z to E_xy at the rate ν_R (E_z − E/3), and pair dissipation takes
its share T_z/(3T) from E_z (the energy lost in a collision comes from the relative velocity's
components in proportion to their variances). In a slowly varying flow the anisotropy then obeys

    ∂_t(E_z − E/3) = −(2/3) Π ∂_z u − (ν_R + ζ)(E_z − E/3)   ⇒   n(T_z − T) = −(4/3) [Π/(ν_R + ζ)] ∂_z u,

and the model gives back the Navier–Stokes kinetic normal stress −(4/3) η_k ∂_z u exactly when

    ν_R = p/η_k − ζ_e        (p = n T p*, ζ_e = ν₀ ζ*(e) the cooling rate of the normal e).

This fixes ν_R from kinetic theory with no free constant. For elastic dilute hard spheres it is
Grad's 13-moment relaxation rate of the pressure deviator, ν_R = p/η₀ = (16/5)√π n d² √(T/m), i.e.
4/5 of the Enskog collision frequency 4√π n d² √(T/m) (Grad, Comm. Pure Appl. Math. 2, 331 (1949);
Struchtrup, *Macroscopic transport equations for rarefied gas flows*, Springer 2005, §3.2 and §4.1:
for hard spheres the 13-moment production of the stress gives the first Chapman–Enskog viscosity
η₀, whose relaxation time is η₀/p). At finite density and e < 1 it is GD99's first Sonine kinetic
viscosity η_k* = [1 − (2/5)(1 + e)(1 − 3e)φχ]/(ν_η* − ζ*/2) that ν_R reproduces.

The flux of E_z: Grad's closure of the third moment, Q_ijk = (2/5)(q_i δ_jk + q_j δ_ik + q_k δ_ij),
gives the flux of (1/2) m c_z² as Q_zzz/2 = (3/5) q_z and that of (1/2) m (c_x² + c_y²) as (2/5) q_z
(Grad 1949; Struchtrup 2005, §3.2). In an anisotropic gas each part is driven by the gradient of its
own temperature — the relaxation (BGK) estimate of the third moment, Q_zzz = −(3/ν)(n T_z/m) ∂_z T_z,
depends on T_z alone — so

    q_z = (3/5)(−κ ∂_z T_z − μ ∂_z n),   q_xy = (2/5)(−κ ∂_z T_xy − μ ∂_z n),   q = q_z + q_xy,

GD99's κ and μ, and GD99's q = −κ ∂_z T − μ ∂_z n whenever T_z = T. (Driving q_z by ∂_z T instead lets
conduction drain E_z below zero where the dilute gas is anisotropic and collisions are rare.) At the
plate the whole energy flux q(0) goes into E_z: a plate impact changes c_z only.

The free-streaming bound (docs/physics.md §4.14). A gas whose mean free path is long against the
gradient (the Knudsen layer at the plate, the near vacuum of a gap) cannot carry more energy than its
grains moving one way do: for a Maxwellian of density n and temperatures T_z, T_xy, the grains with
c_z > 0 carry the z-energy flux n ⟨(1/2) m c_z³⟩_{c_z>0} = n T_z √(T_z/(2π m)) and the xy-energy flux
n T_xy √(T_z/(2π m)). A Fourier flux q_F is bounded by it harmonically, q = q_F/(1 + |q_F|/q_fs), the
standard flux limiter of rarefied-gas and plasma transport (Fourier when |q_F| ≪ q_fs, q_fs at most).
"""

from __future__ import annotations

import math

from numba import njit

from hydro.physics import closures as cl

Z_ENERGY_FLUX_SHARE = 0.6
"""Q_zzz/2 over q_z in Grad's 13-moment closure: the share of the heat flux that carries z-energy."""


@njit(cache=True, error_model="numpy")
def collisional_viscosity_star_given(phi, e, chi_, eta_k, gamma):
    """(4/3) η_c* + γ*, η_c* = η* − η_k*: the viscous stress left beside the kinetic anisotropy (dimensionless),
    from the cell's η_k* = ``eta_k`` and γ* = ``gamma`` (:mod:`hydro.physics.closures`, the ``_given`` forms)."""
    return 4.0 / 3.0 * (cl.eta_star_given(phi, e, chi_, eta_k, gamma) - eta_k) + gamma


@njit(cache=True, error_model="numpy")
def relaxation_rate_given(n, T, eta0, ps, eta_k, zs):
    """ν_R = (n T/η₀)(p*/η_k* − ζ*(e)) (s⁻¹): the rate at which collisions relax E_z − E/3 (besides the cooling's
    share; module docstring), from the cell's η₀ (Pa s), p* = ``ps``, η_k* = ``eta_k`` and ζ* = ``zs``; ν_R/ν₀ = 1
    for elastic dilute spheres."""
    return n * T / eta0 * (ps / eta_k - zs)


@njit(cache=True, error_model="numpy")
def free_streaming_flux_scalar(n, T_carried, T_z, m):
    """n T_carried √(T_z/(2π m)) (W/m²): the flux of the energy (1/2) m c_i² (i of temperature T_carried) that the
    grains with c_z > 0 of a Maxwellian carry (T_carried = T_z: the z-energy; T_xy: the xy-energy)."""
    return n * T_carried * math.sqrt(T_z / (2.0 * math.pi * m))


@njit(cache=True, error_model="numpy")
def limited_flux_scalar(q, q_free):
    """q/(1 + |q|/q_free): the flux q bounded by the free-streaming flux q_free > 0 (W/m²)."""
    return q / (1.0 + abs(q) / q_free)
