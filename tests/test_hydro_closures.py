"""Closures of hydro.physics.closures against the published values and exact limits (docs/physics.md §4.2–4.5)."""

import math

import numpy as np
import pytest
from numba import njit

from hydro.physics import closures as cl

PHI_F, PHI_C = cl.PHI_FREEZE, cl.PHI_CLOSE


def chi(phi):
    return cl.chi(phi, PHI_F, PHI_C)


def test_tabulated_values_at_e093_phi03():
    """GD99 coefficients at e = 0.93, φ = 0.3 (docs/physics.md §4.5)."""
    e, phi = 0.93, 0.3
    c = chi(phi)
    assert cl.c_star(e) == pytest.approx(-0.0244, abs=5e-5)
    assert cl.pressure_star(phi, e, c) == pytest.approx(3.870, abs=5e-4)
    assert cl.eta_star(phi, e, c) == pytest.approx(3.916, abs=5e-4)
    assert cl.gamma_star(phi, e, c) == pytest.approx(3.510, abs=5e-4)
    assert cl.kappa_star(phi, e, c) == pytest.approx(4.173, abs=5e-4)
    assert cl.zeta_star(e, c) == pytest.approx(0.139, abs=5e-4)


@pytest.mark.parametrize("phi", [0.01, 0.1, 0.3, 0.45, 0.55])
def test_elastic_enskog_limits(phi):
    """At e = 1: η* = (1 + 1.6φχ)²/χ + (768/(25π))φ²χ, κ* = (1 + 2.4φχ)²/χ + (512/(25π))φ²χ,
    no cooling, no density-gradient heat flux, c* = 0."""
    c = chi(phi)
    assert cl.c_star(1.0) == 0.0
    assert cl.eta_star(phi, 1.0, c) == pytest.approx((1 + 1.6 * phi * c) ** 2 / c + 768 / (25 * math.pi) * phi**2 * c,
                                                     rel=1e-13)
    assert cl.kappa_star(phi, 1.0, c) == pytest.approx((1 + 2.4 * phi * c) ** 2 / c + 512 / (25 * math.pi) * phi**2 * c,
                                                       rel=1e-13)
    assert cl.zeta_star(1.0, c) == 0.0
    assert cl.mu_star(phi, 1.0, c, cl.dchi_dphi(phi, PHI_F, PHI_C), 1.0) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("e", [0.5, 0.8, 0.93, 0.99])
def test_dilute_limits(e):
    """φ → 0: χ → 1, p* → 1, γ* → 0 and the dilute coefficients of Brey, Dufty, Kim & Santos
    (1998): η* = 1/(ν_η* − ζ*/2), κ* = (2/3)(1 + c*)/(ν_κ* − 2ζ*), μ* = 2(ζ*κ* + c*/3)/(2ν_κ* − 3ζ*)."""
    phi = 1e-12
    c = chi(phi)
    assert c == pytest.approx(1.0, abs=1e-11)
    assert cl.pressure_star(phi, e, c) == pytest.approx(1.0, abs=1e-11)
    assert cl.gamma_star(phi, e, c) == pytest.approx(0.0, abs=1e-20)
    cs = 32 * (1 - e) * (1 - 2 * e**2) / (81 - 17 * e + 30 * e**2 * (1 - e))
    zs = 5 / 12 * (1 - e**2) * (1 + 3 * cs / 32)
    nu_eta = (1 - (1 - e) ** 2 / 4) * (1 - cs / 64)
    nu_kappa = (1 + e) / 3 * (1 + 33 / 16 * (1 - e) + (19 - 3 * e) * cs / 1024)
    kappa = 2 / 3 * (1 + cs) / (nu_kappa - 2 * zs)
    mu = 2 * (zs * kappa + cs / 3) / (2 * nu_kappa - 3 * zs)
    assert cl.eta_star(phi, e, c) == pytest.approx(1 / (nu_eta - zs / 2), rel=1e-10)
    assert cl.kappa_star(phi, e, c) == pytest.approx(kappa, rel=1e-10)
    for form in (0.0, 1.0):                      # both μ variants agree in the dilute limit
        assert cl.mu_star(phi, e, c, cl.dchi_dphi(phi, PHI_F, PHI_C), form) == pytest.approx(mu, rel=1e-9)


def test_chi_continuous_at_freezing_and_divergent_at_close_packing():
    below, above = chi(np.nextafter(PHI_F, 0.0)), chi(PHI_F)
    assert above == pytest.approx(below, rel=1e-13)
    assert chi(PHI_F) == pytest.approx((1 - PHI_F / 2) / (1 - PHI_F) ** 3, rel=1e-14)
    gaps = np.array([1e-2, 1e-4, 1e-6])
    values = chi(PHI_C - gaps)
    # Torquato: χ (φ_c − φ) is constant = χ_CS(φ_f)(φ_c − φ_f)
    assert np.allclose(values * gaps, chi(PHI_F) * (PHI_C - PHI_F), rtol=1e-9)
    assert math.isinf(chi(PHI_C)) and math.isinf(chi(0.7))


def test_carnahan_starling_pressure_identity():
    """Elastic Z = p/(nT) = 1 + 4φχ_CS equals the CS equation of state (docs/physics.md §3.6)."""
    table = {0.1: 1.521, 0.2: 2.406, 0.3: 3.974, 0.4: 6.926, 0.45: 9.385}
    for phi, z in table.items():
        assert cl.pressure_star(phi, 1.0, chi(phi)) == pytest.approx(z, abs=1e-3)
        assert cl.pressure_star(phi, 1.0, chi(phi)) == pytest.approx(
            (1 + phi + phi**2 - phi**3) / (1 - phi) ** 3, rel=1e-13)


def test_dchi_dphi_matches_difference_quotient():
    for phi in (0.05, 0.3, 0.48, 0.5, 0.6):
        h = 1e-7
        numeric = (chi(phi + h) - chi(phi - h)) / (2 * h)
        assert cl.dchi_dphi(phi, PHI_F, PHI_C) == pytest.approx(numeric, rel=1e-6)


def test_mu_forms_differ_in_the_dense_regime():
    """The GD99 (∂ ln χ) and MFIX (dχ/dφ) variants are different functions at φ = 0.3."""
    phi, e = 0.3, 0.93
    c, dc = chi(phi), cl.dchi_dphi(phi, PHI_F, PHI_C)
    assert abs(cl.mu_star(phi, e, c, dc, 1.0) / cl.mu_star(phi, e, c, dc, 0.0) - 1.0) > 0.1


def test_dimensional_closures():
    m, d, T, n = 4.1e-6, 1e-3, 3e-5, 2e8
    eta0 = 5 / (16 * d**2) * math.sqrt(m * T / math.pi)
    assert cl.eta0(T, m, d) == pytest.approx(eta0, rel=1e-14)
    assert cl.kappa0(T, m, d) == pytest.approx(15 / (4 * m) * eta0, rel=1e-14)
    # dilute cooling rate ζ = (16/5) n d² √(πT/m) ζ*  (ν₀ = n T/η₀)
    assert cl.cooling_rate(n, T, m, d, 0.1) == pytest.approx(16 / 5 * n * d**2 * math.sqrt(math.pi * T / m) * 0.1,
                                                           rel=1e-13)
    # a wall at rest only removes energy; an elastic resting wall is neutral
    assert cl.plate_flux(n, T, m, 0.9, 0.0) < 0.0
    assert cl.plate_flux(n, T, m, 1.0, 0.0) == 0.0
    assert cl.plate_flux(n, T, m, 1.0, 0.5) == pytest.approx(n * math.sqrt(2 * m * T / math.pi) * 0.25, rel=1e-14)
    assert cl.sidewall_loss(n * T, T, m, 0.9, 800.0) == pytest.approx(
        800.0 * 0.19 * n * T * math.sqrt(T / (2 * math.pi * m)), rel=1e-14)


def test_closures_vectorise_and_compile_inside_numba():
    phi = np.linspace(0.01, 0.6, 7)
    c = chi(phi)
    assert c.shape == phi.shape
    expected = np.array([cl.kappa_star(p, 0.9, ci) for p, ci in zip(phi, c)])

    @njit
    def inside(phis):
        out = np.empty_like(phis)
        for i in range(phis.size):
            out[i] = cl.kappa_star_scalar(phis[i], 0.9, cl.chi_scalar(phis[i], PHI_F, PHI_C))
        return out

    assert np.allclose(inside(phi), expected, rtol=1e-15)
    assert cl.kappa_star_scalar(0.3, 0.9, cl.chi_scalar(0.3, PHI_F, PHI_C)) == cl.kappa_star(0.3, 0.9, chi(0.3))
