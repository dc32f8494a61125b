"""Collision rules of particles/contact_rules.py against conservation laws, Coulomb's
law and the restitution formulas of docs/physics.md §3.2–3.4 (random states, many seeds)."""

import types

import numpy as np
import pytest

from lfo.core.errors import SceneError
from particles import contact_rules as cr

Q = 0.4
N_STATES = 400


def params(law="constant", r0=0.9, r_bar=0.93, v_bar=0.3, exponent=0.75, r_min=0.5,
           mu=0.0, beta0=0.0, tc=0.0):
    law_obj = types.SimpleNamespace(law=law, r0=r0, r_bar=r_bar, v_bar=v_bar,
                                    exponent=exponent, r_min=r_min)
    return cr.contact_params(types.SimpleNamespace(
        restitution=law_obj, friction=mu, tangential_restitution=beta0, tc=tc))


def random_params(rng):
    """A random law: constant or power, friction from none to sticking, β0 in [−1, 1]."""
    mu = rng.choice([0.0, rng.uniform(0.01, 0.5), 1e6])
    beta0 = rng.uniform(-1.0, 1.0)
    if rng.random() < 0.5:
        return params("constant", r0=rng.uniform(0.0, 1.0), mu=mu, beta0=beta0)
    return params("power", r_bar=rng.uniform(0.5, 0.99), v_bar=rng.uniform(0.05, 1.0),
                  exponent=rng.uniform(0.1, 1.5), r_min=rng.uniform(0.0, 0.6),
                  mu=mu, beta0=beta0)


def unit(rng):
    n = rng.normal(size=3)
    return n / np.linalg.norm(n)


def random_pair(rng):
    """Velocities (m/s), angular velocities (rad/s), radius (m) and an approaching n̂."""
    radius = rng.uniform(1e-4, 1e-2)
    vel = rng.normal(size=(2, 3))
    omega = rng.normal(size=(2, 3)) / radius
    n = unit(rng)
    if np.dot(vel[0] - vel[1], n) > 0:
        n = -n
    return vel, omega, n, radius


def contact_velocity(vel, omega, n, radius, wall_vel=None):
    """g = v_i − v_j − R (ω_i + ω_j) × n̂ (pair) or v_i − W − R ω_i × n̂ (wall)."""
    if wall_vel is None:
        return vel[0] - vel[1] - radius * np.cross(omega[0] + omega[1], n)
    return vel[0] - wall_vel - radius * np.cross(omega[0], n)


def split(g, n):
    gn = np.dot(g, n) * n
    return gn, g - gn


def energy(vel, omega, radius):
    """Translational plus rotational kinetic energy per unit mass, J/kg."""
    return 0.5 * np.sum(vel ** 2) + 0.5 * Q * radius ** 2 * np.sum(omega ** 2)


def pair_collision(rng):
    vel, omega, n, radius = random_pair(rng)
    p = random_params(rng)
    before = (vel.copy(), omega.copy())
    v_n = cr.collide_pair(vel, omega, 0, 1, n[0], n[1], n[2], radius, p, False)
    return before, (vel, omega), n, radius, p, v_n


def wall_collision(rng):
    vel, omega, n, radius = random_pair(rng)
    wall_vel = rng.normal(size=3)
    if np.dot(vel[0] - wall_vel, n) > 0:
        n = -n
    p = random_params(rng)
    vel, omega = vel[:1].copy(), omega[:1].copy()
    before = (vel.copy(), omega.copy())
    v_n = cr.collide_wall(vel, omega, 0, n[0], n[1], n[2], *wall_vel, radius, p, False)
    return before, (vel, omega), n, radius, p, v_n, wall_vel


# --- restitution laws -------------------------------------------------------------------

def test_constant_law_is_r0_at_every_speed():
    p = params("constant", r0=0.71)
    for v in [0.0, 1e-9, 0.3, 5.0]:
        assert cr.restitution(v, p) == 0.71


@pytest.mark.parametrize("v, expected", [
    (0.3, 0.93),                          # r̄ at v̄: the paper's calibration point
    (0.3 / 16, 1 - 0.07 / 8),            # (1/16)^(3/4) = 1/8
    (0.3 / 81, 1 - 0.07 / 27),           # (1/81)^(3/4) = 1/27
    (0.3 * 16, 0.5),                     # 1 − 0.07·8 = 0.44 < r_min
    (0.0, 1.0),
])
def test_default_power_law_at_chosen_speeds(v, expected):
    p = params("power", r_bar=0.93, v_bar=0.3, exponent=0.75, r_min=0.5)
    assert cr.restitution(v, p) == pytest.approx(expected, abs=1e-14)


def test_power_law_tends_to_one_at_low_speed():
    p = params("power", r_bar=0.93, v_bar=0.3, exponent=0.75, r_min=0.5)
    values = [cr.restitution(v, p) for v in [1e-3, 1e-6, 1e-9, 1e-12]]
    assert all(a < b < 1.0 for a, b in zip(values, values[1:]))
    assert 1.0 - values[-1] < 1e-9


def test_unknown_law_is_a_scene_error():
    with pytest.raises(SceneError, match="'linear'"):
        params("linear")


# --- pair collisions --------------------------------------------------------------------

def test_pair_conserves_linear_momentum():
    rng = np.random.default_rng(1)
    for _ in range(N_STATES):
        (v0, _), (v1, _), *_ = pair_collision(rng)
        np.testing.assert_allclose(v1.sum(axis=0), v0.sum(axis=0), rtol=0, atol=1e-12)


def test_pair_conserves_angular_momentum_about_contact_point():
    """L_c = m R n̂ × (v_i − v_j) + q m R² (ω_i + ω_j), with r_i = c + R n̂, r_j = c − R n̂."""
    rng = np.random.default_rng(2)
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), n, radius, *_ = pair_collision(rng)

        def l_contact(v, w):
            return radius * np.cross(n, v[0] - v[1]) + Q * radius ** 2 * (w[0] + w[1])

        scale = radius * np.abs(v0).max()
        np.testing.assert_allclose(l_contact(v1, w1), l_contact(v0, w0),
                                   rtol=0, atol=1e-12 * scale)


def test_pair_normal_velocity_reverses_with_restitution_at_impact_speed():
    rng = np.random.default_rng(3)
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), n, radius, p, v_n = pair_collision(rng)
        gn0 = np.dot(contact_velocity(v0, w0, n, radius), n)
        gn1 = np.dot(contact_velocity(v1, w1, n, radius), n)
        assert v_n == pytest.approx(-gn0, rel=1e-14)
        assert gn1 == pytest.approx(-cr.restitution(-gn0, p) * gn0, rel=1e-10, abs=1e-14)


def check_coulomb(v0, w0, v1, w1, n, radius, p, wall_vel=None) -> bool:
    """|J_t| <= mu |J_n| for the collision (v0, w0) -> (v1, w1), with equality when the contact
    slides (beta < beta0); True if it slid."""
    jn, jt = split(v1[0] - v0[0], n)      # impulse on i per unit mass
    gt0 = split(contact_velocity(v0, w0, n, radius, wall_vel), n)[1]
    gt1 = split(contact_velocity(v1, w1, n, radius, wall_vel), n)[1]
    v_scale = np.abs(v0).max()
    mu = p[cr.MU]
    assert np.linalg.norm(jt) <= mu * np.linalg.norm(jn) + 1e-14 * v_scale
    sliding = 0 < mu < 1e3 and -np.dot(gt1, gt0) / np.dot(gt0, gt0) < p[cr.BETA0] - 1e-9
    if sliding:
        assert np.linalg.norm(jt) == pytest.approx(mu * np.linalg.norm(jn), rel=1e-10)
    return sliding


def test_pair_coulomb_bound_and_sliding_equality():
    """|J_t| ≤ μ |J_n|, with equality whenever β < β₀ (the contact slides)."""
    rng = np.random.default_rng(4)
    n_sliding = 0
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), n, radius, p, _ = pair_collision(rng)
        n_sliding += check_coulomb(v0, w0, v1, w1, n, radius, p)
    assert n_sliding > 20


def test_pair_sticking_limit_reverses_tangential_velocity_by_beta0():
    rng = np.random.default_rng(5)
    for _ in range(N_STATES):
        vel, omega, n, radius = random_pair(rng)
        beta0 = rng.uniform(-1, 1)
        p = params("constant", r0=rng.uniform(0, 1), mu=1e6, beta0=beta0)
        gt0 = split(contact_velocity(vel, omega, n, radius), n)[1]
        cr.collide_pair(vel, omega, 0, 1, *n, radius, p, False)
        gt1 = split(contact_velocity(vel, omega, n, radius), n)[1]
        np.testing.assert_allclose(gt1, -beta0 * gt0, rtol=0,
                                   atol=1e-12 * np.abs(gt0).max())


def test_pair_energy_never_increases():
    rng = np.random.default_rng(6)
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), _, radius, *_ = pair_collision(rng)
        e0, e1 = energy(v0, w0, radius), energy(v1, w1, radius)
        assert e1 <= e0 * (1 + 1e-13)


@pytest.mark.parametrize("beta0", [-1.0, 1.0])
def test_elastic_smooth_and_perfectly_rough_pairs_conserve_energy(beta0):
    rng = np.random.default_rng(7)
    p = params("constant", r0=1.0, mu=1e6, beta0=beta0)
    for _ in range(100):
        vel, omega, n, radius = random_pair(rng)
        e0 = energy(vel, omega, radius)
        cr.collide_pair(vel, omega, 0, 1, *n, radius, p, False)
        assert energy(vel, omega, radius) == pytest.approx(e0, rel=1e-13)


def test_head_on_elastic_pair_exchanges_velocities():
    vel = np.array([[0.0, 0.0, -1.5], [0.0, 0.0, 0.5]])
    omega = np.zeros((2, 3))
    p = params("constant", r0=1.0)
    v_n = cr.collide_pair(vel, omega, 0, 1, 0.0, 0.0, 1.0, 1e-3, p, False)
    assert v_n == 2.0
    np.testing.assert_array_equal(vel, [[0.0, 0.0, 0.5], [0.0, 0.0, -1.5]])


def test_pair_is_symmetric_under_exchange_of_partners():
    rng = np.random.default_rng(8)
    for _ in range(50):
        vel, omega, n, radius = random_pair(rng)
        p = random_params(rng)
        va, wa = vel.copy(), omega.copy()
        vb, wb = vel[::-1].copy(), omega[::-1].copy()
        cr.collide_pair(va, wa, 0, 1, *n, radius, p, False)
        cr.collide_pair(vb, wb, 0, 1, *(-n), radius, p, False)
        np.testing.assert_allclose(va, vb[::-1], rtol=0, atol=1e-13)
        np.testing.assert_allclose(wa, wb[::-1], rtol=0, atol=1e-13 / radius)


def test_frictionless_collision_touches_no_angular_velocity():
    """μ = 0: ω is neither read nor written (NaN ω leaves the velocities finite)."""
    rng = np.random.default_rng(9)
    vel, _, n, radius = random_pair(rng)
    omega = np.full((2, 3), np.nan)
    cr.collide_pair(vel, omega, 0, 1, *n, radius, params("power", mu=0.0, beta0=0.5), False)
    assert np.isfinite(vel).all() and np.isnan(omega).all()
    cr.collide_wall(vel, omega, 0, *n, 0.0, 0.0, 0.0, radius, params(mu=0.0), False)
    assert np.isfinite(vel).all() and np.isnan(omega).all()


def test_tc_elastic_flag_makes_collision_elastic_and_frictionless():
    rng = np.random.default_rng(10)
    p = params("constant", r0=0.3, mu=0.5, beta0=0.4)
    for _ in range(50):
        vel, omega, n, radius = random_pair(rng)
        w0, e0 = omega.copy(), energy(vel, omega, radius)
        cr.collide_pair(vel, omega, 0, 1, *n, radius, p, True)
        np.testing.assert_array_equal(omega, w0)
        assert energy(vel, omega, radius) == pytest.approx(e0, rel=1e-13)


def test_receding_pair_is_left_alone():
    vel = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    omega = np.ones((2, 3))
    v0, w0 = vel.copy(), omega.copy()
    v_n = cr.collide_pair(vel, omega, 0, 1, 0.0, 0.0, 1.0, 1e-3, params(mu=0.3), False)
    assert v_n == -2.0
    np.testing.assert_array_equal(vel, v0)
    np.testing.assert_array_equal(omega, w0)


# --- wall collisions (infinite mass, moving) -------------------------------------------

def test_wall_angular_momentum_about_contact_point_is_conserved():
    """The impulse acts at the contact point: m R n̂ × v + q m R² ω is unchanged."""
    rng = np.random.default_rng(11)
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), n, radius, *_ = wall_collision(rng)

        def l_contact(v, w):
            return radius * np.cross(n, v[0]) + Q * radius ** 2 * w[0]

        np.testing.assert_allclose(l_contact(v1, w1), l_contact(v0, w0), rtol=0,
                                   atol=1e-12 * radius * np.abs(v0).max())


def test_wall_normal_velocity_reverses_and_coulomb_bound_holds():
    rng = np.random.default_rng(12)
    n_sliding = 0
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), n, radius, p, v_n, wall = wall_collision(rng)
        gn0 = np.dot(contact_velocity(v0, w0, n, radius, wall), n)
        gn1 = np.dot(contact_velocity(v1, w1, n, radius, wall), n)
        assert v_n == pytest.approx(-gn0, rel=1e-14)
        assert gn1 == pytest.approx(-cr.restitution(-gn0, p) * gn0, rel=1e-10, abs=1e-14)
        n_sliding += check_coulomb(v0, w0, v1, w1, n, radius, p, wall)
    assert n_sliding > 20


def test_wall_sticking_limit_reverses_tangential_velocity_by_beta0():
    rng = np.random.default_rng(13)
    for _ in range(N_STATES):
        vel, omega, n, radius = random_pair(rng)
        vel, omega = vel[:1].copy(), omega[:1].copy()
        wall = rng.normal(size=3)
        if np.dot(vel[0] - wall, n) > 0:
            n = -n
        beta0 = rng.uniform(-1, 1)
        p = params("constant", r0=rng.uniform(0, 1), mu=1e6, beta0=beta0)
        gt0 = split(contact_velocity(vel, omega, n, radius, wall), n)[1]
        cr.collide_wall(vel, omega, 0, *n, *wall, radius, p, False)
        gt1 = split(contact_velocity(vel, omega, n, radius, wall), n)[1]
        np.testing.assert_allclose(gt1, -beta0 * gt0, rtol=0,
                                   atol=1e-12 * np.abs(gt0).max())


def test_wall_energy_in_wall_frame_never_increases():
    rng = np.random.default_rng(14)
    for _ in range(N_STATES):
        (v0, w0), (v1, w1), _, radius, _, _, wall = wall_collision(rng)
        e0, e1 = energy(v0 - wall, w0, radius), energy(v1 - wall, w1, radius)
        assert e1 <= e0 * (1 + 1e-13)


def test_elastic_moving_wall_reflects_in_its_own_frame():
    """A plate moving up at U hit by a grain falling at −u: the grain leaves at u + 2U."""
    vel = np.array([[0.3, -0.2, -1.0]])
    omega = np.zeros((1, 3))
    v_n = cr.collide_wall(vel, omega, 0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 1e-3,
                          params(r0=1.0), False)
    assert v_n == 1.5
    np.testing.assert_allclose(vel, [[0.3, -0.2, 2.0]], rtol=0, atol=1e-15)


def test_receding_from_wall_is_left_alone():
    vel = np.array([[0.0, 0.0, 0.6]])   # faster upwards than the plate (0.5 m/s)
    omega = np.ones((1, 3))
    v_n = cr.collide_wall(vel, omega, 0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 1e-3,
                          params(mu=0.3), False)
    assert v_n == pytest.approx(-0.1)
    np.testing.assert_array_equal(vel, [[0.0, 0.0, 0.6]])
    np.testing.assert_array_equal(omega, np.ones((1, 3)))


# --- parameters from a Scene -------------------------------------------------------------

def test_default_scene_law_matches_scene_restitution_and_paper_values():
    from lfo.core.scene import Scene
    law = Scene.default().contacts.particle
    p = cr.contact_params(law)
    assert cr.restitution(0.3, p) == pytest.approx(0.93, abs=1e-15)
    assert p[cr.MU] == 0.08          # the paper's mu_s = mu_d
    speeds = [0.0, 1e-3, 0.05, 0.3, 1.0, 10.0]
    np.testing.assert_allclose([cr.restitution(v, p) for v in speeds],
                               law.restitution.coefficient(speeds), rtol=1e-15)


def test_constant_scene_law_has_no_power_parameters():
    from lfo.core.scene import ContactLaw, Restitution
    p = cr.contact_params(ContactLaw(restitution=Restitution(
        law="constant", r0=0.8, r_bar=None, v_bar=None, exponent=None, r_min=None)))
    assert p[cr.LAW] == cr.LAW_CONSTANT and p[cr.R0] == 0.8
    assert np.isnan(p[[cr.R_BAR, cr.V_BAR, cr.EXPONENT, cr.R_MIN]]).all()
