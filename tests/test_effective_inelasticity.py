"""ε_eff(T) of hydro/physics/effective_inelasticity.py: closed form against quadrature, exact
limits, and against a Monte-Carlo Maxwellian gas (which checks the flux weighting and
the 4T/m vs 2T/m speed scales of pairs and walls). The frictional part ε_f(T) of
hydro/physics/frictional_inelasticity.py: exact smooth limits, the rough-sphere homogeneous-cooling
result for constant β, and a Monte-Carlo of the particle engine's own contact rule."""

import math

import numpy as np
import pytest

from contact_monte_carlo import collision_energy_changes
from hydro.physics.effective_inelasticity import (effective_inelasticity,
                                          effective_inelasticity_quadrature,
                                          effective_restitution)
from hydro.physics.frictional_inelasticity import frictional_inelasticity, rotation_ratio
from hydro.physics.inelasticity_table import (ROW_PARTICLE_FRICTION, ROW_WALL_FRICTION, inelasticity_lookup,
                                      inelasticity_table, table_grid)
from lfo.core.contact_law import NAMED_RESTITUTION
from lfo.core.scene import ContactLaw, Contacts, Restitution, Scene

MASS = 7.9e3 * math.pi / 6 * 1e-3 ** 3          # 1 mm steel bead, kg
DEFAULT = NAMED_RESTITUTION["power-floor-0.5"]   # r̄ = 0.93 at 0.3 m/s, p = 3/4, r_min = 0.5


def temperature_for_speed(s, partner):
    """T (J) at which the speed scale sqrt(κ T / m) equals s (m/s)."""
    return MASS * np.asarray(s) ** 2 / {"particle": 4.0, "wall": 2.0}[partner]


def power(r_bar=0.93, v_bar=0.3, exponent=0.75, r_min=0.5):
    return Restitution(law="power", r_bar=r_bar, v_bar=v_bar, exponent=exponent, r_min=r_min)


def cap_speed(law):
    """Impact speed (m/s) above which the power law sits at r_min."""
    return law.v_bar * ((1 - law.r_min) / (1 - law.r_bar)) ** (1 / law.exponent)


SPEEDS = np.geomspace(1e-3, 20.0, 40)            # speed scales s, m/s


@pytest.mark.parametrize("partner", ["particle", "wall"])
def test_constant_law_gives_one_minus_r0_squared(partner):
    law = Restitution(law="constant", r0=0.7, r_bar=None, v_bar=None, exponent=None, r_min=None)
    eps = effective_inelasticity(temperature_for_speed(SPEEDS, partner), MASS, law, partner)
    assert np.all(eps == 1 - 0.7 ** 2)


@pytest.mark.parametrize("partner", ["particle", "wall"])
@pytest.mark.parametrize("law", [power(), power(exponent=0.2, r_min=0.0),
                                 power(r_bar=0.8, v_bar=1.0, exponent=1.5, r_min=0.3)])
def test_closed_form_with_cap_matches_quadrature(law, partner):
    temps = temperature_for_speed(SPEEDS, partner)
    exact = effective_inelasticity(temps, MASS, law, partner)
    quad = effective_inelasticity_quadrature(temps, MASS, law.coefficient, partner,
                                             kink_speed=cap_speed(law), nodes=200)
    np.testing.assert_allclose(exact, quad, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("exponent", [0.2, 0.75, 1.5])
def test_closed_form_without_cap_matches_quadrature(exponent):
    law = Restitution(law="power", r_bar=0.93, v_bar=0.3, exponent=exponent, r_min=None)

    def uncapped(v):
        return 1 - 0.07 * (v / 0.3) ** exponent

    temps = temperature_for_speed(SPEEDS[SPEEDS < 2.0], "particle")
    exact = effective_inelasticity(temps, MASS, law)
    quad = effective_inelasticity_quadrature(temps, MASS, uncapped, nodes=200)
    np.testing.assert_allclose(exact, quad, rtol=1e-8, atol=1e-14)


def test_power_law_vanishes_at_low_temperature_as_leading_term():
    """ε_eff → 2 c Γ(2 + p/2) s^p as T → 0, so ε_eff → 0 (no over-dissipation when cold)."""
    s = np.array([1e-3, 1e-5, 1e-7])
    eps = effective_inelasticity(temperature_for_speed(s, "particle"), MASS, DEFAULT)
    leading = 2 * (0.07 / 0.3 ** 0.75) * math.gamma(2.375) * s ** 0.75
    np.testing.assert_allclose(eps / leading, 1.0, rtol=2e-3)
    assert np.all(np.diff(eps) < 0) and eps[-1] < 1e-5
    assert effective_inelasticity(0.0, MASS, DEFAULT) == 0.0


@pytest.mark.parametrize("partner", ["particle", "wall"])
def test_cap_sets_the_high_temperature_limit(partner):
    hot = temperature_for_speed([1e3, 1e5], partner)
    eps = effective_inelasticity(hot, MASS, DEFAULT, partner)
    np.testing.assert_allclose(eps, 1 - 0.5 ** 2, rtol=1e-4)
    np.testing.assert_allclose(effective_restitution(hot, MASS, DEFAULT, partner), 0.5, rtol=1e-4)


def test_effective_inelasticity_increases_with_temperature():
    eps = effective_inelasticity(temperature_for_speed(SPEEDS, "particle"), MASS, DEFAULT)
    assert np.all(np.diff(eps) > 0) and eps[-1] < 0.75


def monte_carlo_inelasticity(temperature, law, partner, rng, n=400_000):
    """Energy-weighted mean of 1 − e² over the impacts of a sampled Maxwellian gas."""
    sigma = math.sqrt(temperature / MASS)
    v = rng.normal(0.0, sigma, size=(n, 3))
    if partner == "particle":
        v = v - rng.normal(0.0, sigma, size=(n, 3))       # relative velocity of a pair
    normal = rng.normal(size=(n, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]    # isotropic contact normal
    g_n = -np.einsum("ij,ij->i", v, normal)
    hit = g_n > 0                                        # approaching
    rate = g_n[hit]                                      # collision rate ∝ approach speed
    loss = rate * g_n[hit] ** 2
    return np.sum(loss * (1 - law.coefficient(g_n[hit]) ** 2)) / np.sum(loss)


@pytest.mark.parametrize("partner", ["particle", "wall"])
def test_against_monte_carlo_maxwellian_gas(partner):
    rng = np.random.default_rng(42)
    temperature = MASS * 0.2 ** 2                        # thermal speed 0.2 m/s
    law = power(r_min=0.0)
    mc = monte_carlo_inelasticity(temperature, law, partner, rng)
    assert effective_inelasticity(temperature, MASS, law, partner) == pytest.approx(mc, rel=0.01)
    other = {"particle": "wall", "wall": "particle"}[partner]
    assert effective_inelasticity(temperature, MASS, law, other) != pytest.approx(mc, rel=0.1)


# --------------------------------------------------------------------------- friction (ε_f)
Q = 0.4
RADIUS = 0.5e-3


def constant(r0):
    return Restitution(law="constant", r0=r0, r_bar=None, v_bar=None, exponent=None, r_min=None)


def both(law):
    return Contacts(particle=law, wall=law)


@pytest.mark.parametrize("partner", ["particle", "wall"])
@pytest.mark.parametrize("change", [{"friction": 0.0}, {"tangential_restitution": -1.0}])
def test_smooth_limits_give_no_frictional_loss_exactly(change, partner):
    """μ = 0 or β0 = −1: no tangential impulse, ε_f = 0 exactly (the normal-only ε_eff is left)."""
    law = ContactLaw(**{"restitution": DEFAULT, **change})
    eps = frictional_inelasticity(temperature_for_speed(SPEEDS, partner), MASS, both(law), partner)
    assert np.all(eps == 0.0)


@pytest.mark.parametrize("r0", [1.0, 0.9])
@pytest.mark.parametrize("beta", [-0.6, 0.0, 0.4, 1.0])
def test_constant_tangential_restitution_is_the_rough_sphere_result(beta, r0):
    """μ → ∞ (β = β0 always): Huthmann & Zippelius 1997 / Luding et al. 1998, 3-D homogeneous cooling.

    dT_tr ∝ −A T + B T_r, dT_rot ∝ B T − C T_r with A = (1 − e²)/4 + η(1 − η), B = η²/q,
    C = (η/q)(1 − η/q), η = q(1 + β)/(2(1 + q)): the rotational balance gives T_r/T = B/C and
    the translational loss per collision is 4(A − B²/C) T, of which ε_f = 4(A − B²/C) − (1 − e²).
    """
    eta = Q * (1 + beta) / (2 * (1 + Q))
    A = (1 - r0 ** 2) / 4 + eta * (1 - eta)
    B, C = eta ** 2 / Q, eta / Q * (1 - eta / Q)
    law = ContactLaw(restitution=constant(r0), friction=1e12, tangential_restitution=beta, tc=0.0)
    temps = temperature_for_speed(np.array([1e-3, 0.1, 10.0]), "particle")
    tau = rotation_ratio(temps, MASS, both(law))
    eps = frictional_inelasticity(temps, MASS, both(law))
    np.testing.assert_allclose(tau, B / C, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(eps, 4 * (A - B ** 2 / C) - (1 - r0 ** 2), rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(frictional_inelasticity(temps, MASS, both(law), "wall"), eps, rtol=1e-10, atol=1e-13)
    if beta == 1.0:                       # perfectly rough: the tangential impulse conserves energy
        assert np.all(np.abs(eps) < 1e-12)


def test_coulomb_limited_constant_law_does_not_depend_on_temperature():
    """With constant e the rule has no speed scale, so ε_f(T) and T_r/T are the same at every T."""
    law = ContactLaw(restitution=constant(0.9), friction=0.08, tangential_restitution=0.4, tc=0.0)
    temps = temperature_for_speed(SPEEDS, "particle")
    eps = frictional_inelasticity(temps, MASS, both(law))
    np.testing.assert_allclose(eps, eps[0], rtol=1e-12)
    assert 0.0 < eps[0] < 4 * (0.2 * 0.8 - 0.2 ** 3 / (Q - 0.2))       # below the sticking (μ → ∞) value


@pytest.mark.parametrize("speed", [0.03, 1.0])
def test_quadrature_against_a_monte_carlo_of_the_engines_own_rule(speed):
    """The default contact law (power law, μ = 0.08, β0 = 0.4): pairs and walls collided by
    particles.contact_rules in a sampled Maxwellian gas at the quadrature's T_r. The energy lost
    per collision must match, and rotation must neither gain nor lose on average (its balance)."""
    contacts = Scene.default().contacts
    t_over_m = speed ** 2
    tau = float(rotation_ratio(MASS * t_over_m, MASS, contacts))
    for partner, law in (("particle", contacts.particle), ("wall", contacts.wall)):
        T = MASS * t_over_m
        expected = (effective_inelasticity(T, MASS, law.restitution, partner)
                    + frictional_inelasticity(T, MASS, contacts, partner))
        eps, d_eps, rot, d_rot = collision_energy_changes(t_over_m, tau, law, RADIUS, partner,
                                                          samples=200_000, seed=7)
        assert abs(eps - expected) < 4 * d_eps and d_eps < 0.01 * expected
        if partner == "particle":
            assert abs(rot) < 4 * d_rot


def test_friction_rows_of_the_table_match_the_direct_computation():
    """The splined rows against ε_f computed directly between the spline's knots (< 1e-7)."""
    scene = Scene.default()
    table = inelasticity_table(scene, friction=True)
    x = table_grid()
    T = scene.mass * np.exp(0.5 * (x[:-1] + x[1:])[7::113])
    for row, partner in ((ROW_PARTICLE_FRICTION, "particle"), (ROW_WALL_FRICTION, "wall")):
        exact = frictional_inelasticity(T, scene.mass, scene.contacts, partner)
        assert np.max(np.abs(inelasticity_lookup(T, scene.mass, table, row) - exact)) < 1e-7
    plain = inelasticity_table(scene)
    assert np.all(np.exp(plain[ROW_PARTICLE_FRICTION]) < 1e-299)          # nothing without friction
