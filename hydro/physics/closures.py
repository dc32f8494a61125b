"""Constitutive closures of the 1-D continuum: Enskog–Garzó–Dufty for inelastic hard spheres.

This module is docs/physics.md §4.2–4.5, §4.9 and the flux J of §4.10 written as code.
Notation: ``phi`` packing fraction (π n d³/6), ``e`` normal restitution, ``chi`` pair
correlation at contact, ``n`` number density (m⁻³), ``T`` granular temperature in energy
units (J, T = m⟨c²⟩/3), ``m`` grain mass (kg), ``d`` diameter (m). Starred quantities are
dimensionless (Garzó & Dufty, PRE 59, 5895 (1999), "GD99"; MFIX's ``gt_pde_gd``
implementation was used to check them).

Each closure exists twice, from one definition: ``name_scalar`` is the compiled float
function (``@njit``; call it from jitted code — :mod:`hydro.fv_operator` does) and ``name``
is its float64 numba ufunc for numpy arrays or floats from Python (broadcasting like any
ufunc). Calling the ufuncs from jitted code also works but costs more per call
(docs/measurements.md §2.1). Nothing here clips: a packing fraction at or above φ_c gives
χ = +inf (no state exists there) and the caller decides.

Pair correlation χ(φ) — :func:`chi`:
    Carnahan–Starling χ_CS = (1 − φ/2)/(1 − φ)³ for φ < φ_f; above φ_f (the freezing point,
    0.49) the Torquato form χ = χ_CS(φ_f)(φ_c − φ_f)/(φ_c − φ), which is continuous at φ_f
    and diverges at random close packing φ_c (0.64). Passing φ_f ≥ 1 gives pure CS.

Transport (all ∝ the dilute shear viscosity η₀ = (5/(16 d²))√(m T/π)):
    p  = n T p*,            p* = 1 + 2(1 + e) φ χ
    η  = η₀ η*,  γ_b = η₀ γ*,  κ = κ₀ κ* with κ₀ = (15/(4 m)) η₀,
    μ  = (T κ₀ / n) μ*      (heat flux q = −κ ∂_z T − μ ∂_z n)
    ζ  = ν₀ ζ*,  ν₀ = n T / η₀   (cooling rate, s⁻¹; energy loss (3/2) n ζ T per volume)

The μ question (docs/physics.md §4.4). GD99 write the density-gradient coefficient with
(1 + φ ∂_φ ln χ); MFIX's (commented-out) implementation uses (1 + φ dχ/dφ) in two of the
three places. The logarithmic form is the one that follows from ∂(n χ)/∂n = χ(1 + φ ∂_φ ln χ)
(the cooling rate and the collisional transfer are ∝ n χ), so it is the default here;
``mu_star(..., dlnchi_form=0.0)`` selects the MFIX variant for comparison. Both agree as
φ → 0 and both vanish at e = 1, so dilute and elastic checks cannot tell them apart; in the
plug (φ ≈ 0.5, χ ≈ 6) they differ by a factor of several. Switch μ off with the model
option ``mu_term=False`` (:class:`hydro.model.ContinuumModel`).

Walls (per unit volume of the column; ``perimeter_over_area`` is 2(1/L_x + 1/L_y), 4/L for
a square column of width L):
    side-wall loss  Q_side = (P/A)(1 − e_w²) n_w T √(T/(2π m)),  n_w = p/T (hard-wall contact
                    theorem: the density in contact with a hard wall is p/T);
    vibrating-plate flux J(n_w, T_w) of docs/physics.md §4.10 (small amplitude, dilute gas at the wall):
                    J = n_w √(2 m T_w/π) V² (1 + e_w)(1 + 3 e_w)/8 − n_w (1 − e_w²) T_w √(T_w/(2π m)),
                    V = a₀ ω₀; the second term alone is the loss at a wall at rest.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

PHI_FREEZE = 0.49
"""φ_f: above it χ follows the Torquato form (docs/physics.md §4.2)."""
PHI_CLOSE = 0.64
"""φ_c: random close packing, where the Torquato χ diverges."""

_F8 = "float64"


def _vectorised(scalar, n_args: int):
    """The float64 numba ufunc of a scalar closure (numpy broadcasting; same docstring)."""
    ufunc = vectorize([f"{_F8}({', '.join([_F8] * n_args)})"], cache=True)(scalar.py_func)
    ufunc.__doc__ = scalar.__doc__
    return ufunc


# ---------------------------------------------------------------------------- χ(φ)
@njit(cache=True, error_model="numpy")
def chi_scalar(phi, phi_f, phi_c):
    """Pair correlation at contact χ(φ): CS below φ_f, Torquato above; +inf at and beyond φ_c."""
    if phi < phi_f:
        if phi >= 1.0:
            return math.inf
        return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3
    if phi >= phi_c:
        return math.inf
    chi_f = (1.0 - 0.5 * phi_f) / (1.0 - phi_f) ** 3
    return chi_f * (phi_c - phi_f) / (phi_c - phi)


@njit(cache=True, error_model="numpy")
def dchi_dphi_scalar(phi, phi_f, phi_c):
    """dχ/dφ of :func:`chi`: (5/2 − φ)/(1 − φ)⁴ (CS), χ_CS(φ_f)(φ_c − φ_f)/(φ_c − φ)² above φ_f."""
    if phi < phi_f:
        return (2.5 - phi) / (1.0 - phi) ** 4
    chi_f = (1.0 - 0.5 * phi_f) / (1.0 - phi_f) ** 3
    return chi_f * (phi_c - phi_f) / (phi_c - phi) ** 2


# --------------------------------------------------------------- dimensionless (GD99)
# Each coefficient is written once, as ``name_given`` taking the Sonine coefficient c*, the cooling rate ζ*,
# p* and the kinetic parts it is built from; ``name_scalar`` evaluates those and calls it. The operator's
# cell loop (hydro.fv_operator) evaluates c*, ζ*, p*, η_k*, γ*, ν_κ* and κ_k* once per cell and calls the
# ``_given`` forms: the same floating-point operations, so the same bits.
@njit(cache=True, error_model="numpy")
def c_star_scalar(e):
    """Sonine coefficient of the homogeneous cooling state, c* = 32(1−e)(1−2e²)/[81 − 17e + 30e²(1−e)]."""
    return 32.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e))


@njit(cache=True, error_model="numpy")
def pressure_star_scalar(phi, e, chi_):
    """p* = p/(n T) = 1 + 2(1 + e) φ χ."""
    return 1.0 + 2.0 * (1.0 + e) * phi * chi_


@njit(cache=True, error_model="numpy")
def cooling_star_given(eps, chi_, cs):
    """ζ* = (5/12) χ ε (1 + 3c*/32) with c* = ``cs`` (:func:`cooling_star_scalar`)."""
    return (5.0 / 12.0) * chi_ * eps * (1.0 + 3.0 * cs / 32.0)


@njit(cache=True, error_model="numpy")
def cooling_star_scalar(eps, e, chi_):
    """ζ* = (5/12) χ ε (1 + 3c*(e)/32) for an energy loss per collision ε T (ε = 1 − e² for smooth spheres).

    ε may hold more than the normal restitution's 1 − e² (friction, the TC model: hydro.fv_operator);
    the Sonine correction c* stays that of the normal e.
    """
    return cooling_star_given(eps, chi_, c_star_scalar(e))


@njit(cache=True, error_model="numpy")
def zeta_star_scalar(e, chi_):
    """Cooling rate ζ* = ζ/ν₀ = (5/12) χ (1 − e²)(1 + 3c*/32)."""
    return cooling_star_scalar(1.0 - e * e, e, chi_)


@njit(cache=True, error_model="numpy")
def gamma_star_given(phi, e, chi_, cs):
    """γ* of :func:`gamma_star_scalar` with c* = ``cs``."""
    return (128.0 / (5.0 * math.pi)) * phi * phi * chi_ * (1.0 + e) * (1.0 - cs / 32.0)


@njit(cache=True, error_model="numpy")
def gamma_star_scalar(phi, e, chi_):
    """Bulk viscosity γ* = γ_b/η₀ = (128/(5π)) φ² χ (1 + e)(1 − c*/32)."""
    return gamma_star_given(phi, e, chi_, c_star_scalar(e))


@njit(cache=True, error_model="numpy")
def eta_k_star_given(phi, e, chi_, cs, zs):
    """η_k* of :func:`eta_k_star_scalar` with c* = ``cs`` and ζ* = ``zs`` (that of the normal e)."""
    nu_eta = chi_ * (1.0 - 0.25 * (1.0 - e) ** 2) * (1.0 - cs / 64.0)
    return (1.0 - 0.4 * (1.0 + e) * (1.0 - 3.0 * e) * phi * chi_) / (nu_eta - 0.5 * zs)


@njit(cache=True, error_model="numpy")
def eta_k_star_scalar(phi, e, chi_):
    """Kinetic part of the shear viscosity η_k* = [1 − (2/5)(1 + e)(1 − 3e) φ χ] / (ν_η* − ζ*/2), GD99."""
    cs = c_star_scalar(e)
    return eta_k_star_given(phi, e, chi_, cs, cooling_star_given(1.0 - e * e, chi_, cs))


@njit(cache=True, error_model="numpy")
def eta_star_given(phi, e, chi_, eta_k, gamma):
    """η* of :func:`eta_star_scalar` from its kinetic part η_k* = ``eta_k`` and γ* = ``gamma``."""
    return eta_k * (1.0 + 0.8 * phi * chi_ * (1.0 + e)) + 0.6 * gamma


@njit(cache=True, error_model="numpy")
def eta_star_scalar(phi, e, chi_):
    """Shear viscosity η* = η/η₀ = η_k*[1 + (4/5) φ χ (1 + e)] + (3/5) γ*."""
    return eta_star_given(phi, e, chi_, eta_k_star_scalar(phi, e, chi_), gamma_star_scalar(phi, e, chi_))


@njit(cache=True, error_model="numpy")
def nu_kappa_star_given(e, chi_, cs):
    """ν_κ* of :func:`nu_kappa_star_scalar` with c* = ``cs``."""
    return (chi_ / 3.0) * (1.0 + e) * (1.0 + (33.0 / 16.0) * (1.0 - e) + (19.0 - 3.0 * e) * cs / 1024.0)


@njit(cache=True, error_model="numpy")
def nu_kappa_star_scalar(e, chi_):
    """Collision frequency of the heat flux ν_κ* = (χ/3)(1 + e)[1 + (33/16)(1 − e) + (19 − 3e)c*/1024]."""
    return nu_kappa_star_given(e, chi_, c_star_scalar(e))


@njit(cache=True, error_model="numpy")
def kappa_k_star_given(phi, e, chi_, cs, ps, zs, nu_kappa):
    """κ_k* of :func:`kappa_k_star_scalar` with c* = ``cs``, p* = ``ps``, ζ* = ``zs`` and ν_κ* = ``nu_kappa``."""
    num = (2.0 / 3.0) * (1.0 + 0.5 * (1.0 + ps) * cs + 0.6 * phi * chi_ * (1.0 + e) ** 2
                         * (2.0 * e - 1.0 + (0.5 * (1.0 + e) - 5.0 / (3.0 * (1.0 + e))) * cs))
    return num / (nu_kappa - 2.0 * zs)


@njit(cache=True, error_model="numpy")
def kappa_k_star_scalar(phi, e, chi_):
    """Kinetic part of the conductivity κ_k* (GD99; docs/physics.md §4.3)."""
    cs = c_star_scalar(e)
    return kappa_k_star_given(phi, e, chi_, cs, pressure_star_scalar(phi, e, chi_),
                              cooling_star_given(1.0 - e * e, chi_, cs), nu_kappa_star_given(e, chi_, cs))


@njit(cache=True, error_model="numpy")
def kappa_star_given(phi, e, chi_, cs, kappa_k):
    """κ* of :func:`kappa_star_scalar` with c* = ``cs`` and its kinetic part κ_k* = ``kappa_k``."""
    return (kappa_k * (1.0 + 1.2 * phi * chi_ * (1.0 + e))
            + (256.0 / (25.0 * math.pi)) * phi * phi * chi_ * (1.0 + e) * (1.0 + 7.0 * cs / 32.0))


@njit(cache=True, error_model="numpy")
def kappa_star_scalar(phi, e, chi_):
    """Conductivity κ* = κ/κ₀ = κ_k*[1 + (6/5) φ χ (1 + e)] + (256/(25π)) φ² χ (1 + e)(1 + 7c*/32)."""
    return kappa_star_given(phi, e, chi_, c_star_scalar(e), kappa_k_star_scalar(phi, e, chi_))


@njit(cache=True, error_model="numpy")
def mu_star_given(phi, e, chi_, dchi, dlnchi_form, cs, ps, zs, nu_kappa, kappa_k):
    """μ* of :func:`mu_star_scalar` with c* = ``cs``, p* = ``ps``, ζ* = ``zs``, ν_κ* = ``nu_kappa`` and
    κ_k* = ``kappa_k``."""
    dfac = dchi / chi_ if dlnchi_form != 0.0 else dchi
    num = ((1.0 + phi * dfac) * zs * kappa_k
           + (ps / 3.0 + (2.0 / 3.0) * phi * (1.0 + e) * (chi_ + phi * dchi)) * cs
           - 0.8 * phi * chi_ * (1.0 + 0.5 * phi * dfac) * (1.0 + e)
           * (e * (1.0 - e) + 0.25 * (4.0 / 3.0 + e * (1.0 - e)) * cs))
    mu_k = 2.0 * num / (2.0 * nu_kappa - 3.0 * zs)
    return mu_k * (1.0 + 1.2 * phi * chi_ * (1.0 + e))


@njit(cache=True, error_model="numpy")
def mu_star_scalar(phi, e, chi_, dchi, dlnchi_form):
    """Density-gradient heat-flux coefficient μ* = μ n/(T κ₀) (GD99), μ* = μ_k*[1 + (6/5) φ χ (1 + e)].

    μ_k* = 2[(1 + φ D) ζ* κ_k* + (p*/3 + (2/3) φ (1 + e)(χ + φ χ')) c*
            − (4/5) φ χ (1 + (φ/2) D)(1 + e)(e(1 − e) + (1/4)(4/3 + e(1 − e)) c*)] / (2ν_κ* − 3ζ*)
    with χ' = dχ/dφ (``dchi``) and D = χ'/χ = ∂_φ ln χ when ``dlnchi_form`` is 1 (GD99, the
    default of the model) or D = χ' when it is 0 (MFIX's variant). Vanishes at e = 1.
    """
    cs = c_star_scalar(e)
    return mu_star_given(phi, e, chi_, dchi, dlnchi_form, cs, pressure_star_scalar(phi, e, chi_),
                         cooling_star_given(1.0 - e * e, chi_, cs), nu_kappa_star_given(e, chi_, cs),
                         kappa_k_star_scalar(phi, e, chi_))


# ------------------------------------------------------------------- dimensional (SI)
@njit(cache=True, error_model="numpy")
def eta0_scalar(T, m, d):
    """Dilute shear viscosity η₀ = (5/(16 d²)) √(m T/π) (Pa s)."""
    return 5.0 / (16.0 * d * d) * math.sqrt(m * T / math.pi)


@njit(cache=True, error_model="numpy")
def kappa0_scalar(T, m, d):
    """Dilute conductivity κ₀ = (15/(4m)) η₀ (W m⁻¹ per unit T, i.e. m⁻¹ s⁻¹ with T in J)."""
    return 3.75 / m * eta0_scalar(T, m, d)


@njit(cache=True, error_model="numpy")
def cooling_rate_scalar(n, T, m, d, zeta_s):
    """ζ = ν₀ ζ* with ν₀ = n T/η₀ (s⁻¹); the energy loss per volume is (3/2) n ζ T."""
    return n * T * zeta_s / eta0_scalar(T, m, d)


@njit(cache=True, error_model="numpy")
def wall_loss_scalar(p, T, m, eps_w, perimeter_over_area):
    """Q_side = (P/A) ε_w n_w T √(T/(2π m)) with n_w = p/T (W/m³), ε_w T the loss per wall impact."""
    return perimeter_over_area * eps_w * p * math.sqrt(T / (2.0 * math.pi * m))


@njit(cache=True, error_model="numpy")
def sidewall_loss_scalar(p, T, m, e_w, perimeter_over_area):
    """Q_side = (P/A)(1 − e_w²) n_w T √(T/(2π m)) with n_w = p/T (W/m³)."""
    return wall_loss_scalar(p, T, m, 1.0 - e_w * e_w, perimeter_over_area)


@njit(cache=True, error_model="numpy")
def plate_flux_scalar(n_w, T_w, m, e_w, v_plate):
    """Energy flux J (W/m²) into the gas from a wall vibrating with speed amplitude ``v_plate``.

    J = n_w √(2 m T_w/π) V² (1 + e_w)(1 + 3e_w)/8 − n_w (1 − e_w²) T_w √(T_w/(2π m));
    with V = 0 it is the (negative) loss at an inelastic wall at rest.
    """
    gain = n_w * math.sqrt(2.0 * m * T_w / math.pi) * v_plate * v_plate * (1.0 + e_w) * (1.0 + 3.0 * e_w) / 8.0
    loss = n_w * (1.0 - e_w * e_w) * T_w * math.sqrt(T_w / (2.0 * math.pi * m))
    return gain - loss


# ------------------------------------------------- vectorised (numpy) versions, same names
chi = _vectorised(chi_scalar, 3)
dchi_dphi = _vectorised(dchi_dphi_scalar, 3)
c_star = _vectorised(c_star_scalar, 1)
pressure_star = _vectorised(pressure_star_scalar, 3)
zeta_star = _vectorised(zeta_star_scalar, 2)
cooling_star = _vectorised(cooling_star_scalar, 3)
gamma_star = _vectorised(gamma_star_scalar, 3)
eta_star = _vectorised(eta_star_scalar, 3)
nu_kappa_star = _vectorised(nu_kappa_star_scalar, 2)
kappa_k_star = _vectorised(kappa_k_star_scalar, 3)
kappa_star = _vectorised(kappa_star_scalar, 3)
mu_star = _vectorised(mu_star_scalar, 5)
eta0 = _vectorised(eta0_scalar, 3)
kappa0 = _vectorised(kappa0_scalar, 3)
cooling_rate = _vectorised(cooling_rate_scalar, 5)
sidewall_loss = _vectorised(sidewall_loss_scalar, 5)
wall_loss = _vectorised(wall_loss_scalar, 5)
plate_flux = _vectorised(plate_flux_scalar, 5)
