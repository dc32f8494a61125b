"""The continuum's further ingredients: ε_eff(T) in the operator, kinetic side-wall friction,
contact friction and the TC model in the energy sinks, pseudo-arclength continuation.

Independent references: the exact closed form of ε_eff (hydro.physics.effective_inelasticity), the
constant-e operator (a constant law must give it back), the global energy balance of a steady
state (input at the plate = bulk dissipation + side-wall loss, exact for the conservative
scheme), the kinetic friction formula written out with scipy's erf, and the fold of
x² − λ = 0 at λ = 0 (and of a cubic, x³ − x + λ, at λ = ±2/(3√3)).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import erf

from hydro.physics import closures as cl
from hydro.numerics.continuation import Fold, arclength
from hydro.physics.effective_inelasticity import effective_inelasticity
from hydro.fv_operator import FVOperator
from hydro.grid import Grid
from hydro.physics.inelasticity_table import ROW_PARTICLE, ROW_WALL, inelasticity_lookup, inelasticity_table
from hydro.physics.closures import plate_flux
from hydro.model import ContinuumModel
from hydro.physics.frictional_inelasticity import frictional_inelasticity
from hydro.physics.plate_input import kinetic_plate_flux, plate_impact_rate
from hydro.steady import steady
from hydro.steady_branch import steady_branch
from lfo.core.errors import SceneError
from lfo.core.scene import Scene

DEFAULT = Scene.default()
MILD = DEFAULT.with_values({"grains.layers": 6})
FLOORED = {"contacts.particle.restitution": "power-floor-0.5", "contacts.wall.restitution": "power-floor-0.5"}
"""The power law floored at r_min = 0.5 (far below r̄ = 0.93) on every contact: fast impacts lose more than 1 − 0.93²."""


def constant_law_scene(r_particle, r_wall):
    """The default scene with constant restitution laws (different for pairs and walls)."""
    return DEFAULT.with_values({"contacts.particle.restitution": {"law": "constant", "r0": r_particle},
                                "contacts.wall.restitution": {"law": "constant", "r0": r_wall}})


def _state(op, rng, speed=0.05):
    z = op.grid.centres
    n = np.exp(-z / 0.01) * (1.0 + 0.3 * rng.random(z.size))
    n *= op.mass_per_area / op.grid.integrate(n)
    T = op.scene.mass * op.scene.driving.gravity * 1e-3 * np.geomspace(0.05, 300.0, z.size)[::-1]
    return op.state(n, T, u_faces=speed * rng.standard_normal(z.size - 1))


# --------------------------------------------------------------------------- ε_eff table
@pytest.mark.parametrize("row, partner", [(ROW_PARTICLE, "particle"), (ROW_WALL, "wall")])
def test_table_interpolation_matches_the_closed_form(row, partner):
    """Within 1e-6 from impact speeds of 1 µm/s (below the table: extrapolated) to 300 m/s (above)."""
    table = inelasticity_table(DEFAULT)
    m = DEFAULT.mass
    T = m * np.geomspace(1e-13, 1e4, 5001)
    exact = effective_inelasticity(T, m, DEFAULT.contacts.particle.restitution, partner)
    assert np.max(np.abs(inelasticity_lookup(T, m, table, row) - exact)) < 1e-6


def test_effective_option_with_constant_laws_is_the_constant_model():
    """A constant law tabulates to a constant: the whole right-hand side must be the constant-e one."""
    scene = constant_law_scene(0.9, 0.8)
    grid = Grid.stretched(0.15, 40, 5.0)
    const = FVOperator(scene, ContinuumModel(wall_friction=0.1, friction_form="kinetic"), grid)
    eff = FVOperator(scene, ContinuumModel(inelasticity="effective", wall_friction=0.1, friction_form="kinetic"),
                     grid)
    assert const.params[0] == eff.params[0]
    rng = np.random.default_rng(3)
    for _ in range(3):
        y = _state(const, rng)
        a, b = const.rhs(0.0, y), eff.rhs(0.0, y)
        np.testing.assert_allclose(b, a, rtol=1e-13, atol=0.0)
    e, e_w = eff.restitutions(np.array([1e-9, 1e-6, 1e-3]))
    np.testing.assert_allclose(e, 0.9, rtol=1e-15)
    np.testing.assert_allclose(e_w, 0.8, rtol=1e-15)


def test_effective_restitution_follows_the_local_temperature():
    """Each cell's e is √(1 − ε_eff(T_i)) of the pair law and e_w of the wall law (the floored power law,
    whose e spans 0.5 to 1)."""
    scene = DEFAULT.with_values(FLOORED)
    op = FVOperator(scene, ContinuumModel(inelasticity="effective"), Grid.stretched(0.15, 30, 5.0))
    y = _state(op, np.random.default_rng(4))
    d = op.diagnostics(0.0, y)
    law = scene.contacts.particle.restitution
    m = scene.mass
    np.testing.assert_allclose(d["e"], np.sqrt(1 - effective_inelasticity(d["T"], m, law, "particle")), atol=1e-6)
    np.testing.assert_allclose(d["e_w"], np.sqrt(1 - effective_inelasticity(d["T"], m, law, "wall")), atol=1e-6)
    assert d["e"].min() < 0.9 < 0.97 < d["e"].max()       # hot gas more inelastic, cold plug less


def test_effective_option_refuses_a_fixed_restitution():
    with pytest.raises(SceneError, match="restitution"):
        ContinuumModel(inelasticity="effective", restitution=0.93)
    with pytest.raises(SceneError, match="friction_form"):
        ContinuumModel(friction_form="static")


# --------------------------------------------------------------------------- friction
def test_kinetic_friction_is_mu_p_erf():
    """The momentum rows differ by −(P/A) μ_w p_f erf(u/√(2 T_f/m)) between friction on and off."""
    grid = Grid.stretched(0.15, 30, 5.0)
    mu = 0.08
    off = FVOperator(DEFAULT, ContinuumModel(), grid)
    on = FVOperator(DEFAULT, ContinuumModel(wall_friction=mu, friction_form="kinetic"), grid)
    y = _state(off, np.random.default_rng(5), speed=0.3)
    d = off.diagnostics(0.0, y)
    w = grid.weights
    p_f = w * d["p"][:-1] + (1 - w) * d["p"][1:]
    T_f = w * d["T"][:-1] + (1 - w) * d["T"][1:]
    u = d["u_faces"][1:-1]
    expected = -(4.0 / DEFAULT.container.width_x) * mu * p_f * erf(u / np.sqrt(2 * T_f / DEFAULT.mass))
    got = on.rhs(0.0, y)[on.momentum_slice] - off.rhs(0.0, y)[off.momentum_slice]
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12 * np.abs(expected).max())


# --------------------------------------------------------------------------- kinetic plate
M, N_W, E_W = DEFAULT.mass, 1e8, 0.8
T_W = 76 * M * 9.81e-3                           # the default scene's plate temperature, J


def test_kinetic_plate_reduces_to_J_at_small_plate_speed():
    c = math.sqrt(T_W / M)
    for ratio in (1e-3, 1e-2):
        V = ratio * c
        assert abs(kinetic_plate_flux(N_W, T_W, M, E_W, V) / plate_flux(N_W, T_W, M, E_W, V) - 1) < 3 * ratio ** 2
    assert kinetic_plate_flux(N_W, T_W, M, E_W, 0.0) == pytest.approx(plate_flux(N_W, T_W, M, E_W, 0.0), rel=1e-13)


def test_kinetic_plate_is_the_phase_average_of_the_impact_energy_gain():
    """Brute-force double quadrature of rate × ΔE over incoming speeds and plate phases."""
    c = math.sqrt(T_W / M)
    V = DEFAULT.driving.amplitude * DEFAULT.omega0              # V/c ≈ 1.6 at the default scene

    def at_speed(U):
        def integrand(v):
            f = math.exp(-v * v / (2 * c * c)) / (math.sqrt(2 * math.pi) * c)
            return N_W * f * (U - v) * 0.5 * M * ((U + E_W * (U - v)) ** 2 - v * v)
        return quad(integrand, -12 * c, U, limit=200, epsabs=0, epsrel=1e-12)[0]

    brute = quad(lambda th: at_speed(V * math.cos(th)), 0, 2 * math.pi, limit=200, epsrel=1e-11)[0] / (2 * math.pi)
    assert kinetic_plate_flux(N_W, T_W, M, E_W, V) == pytest.approx(brute, rel=1e-9)


def test_kinetic_plate_fast_limit():
    """V ≫ c: every grain met is hit at ≈ U on the way up, q → m n (1 + e)² V³/(3π)."""
    V = 1e3 * math.sqrt(T_W / M)
    expected = M * N_W * (1 + E_W) ** 2 * V ** 3 / (3 * math.pi)
    assert kinetic_plate_flux(N_W, T_W, M, E_W, V) == pytest.approx(expected, rel=1e-2)


# --------------------------------------------------------------------------- steady states
@pytest.fixture(scope="module")
def effective_mild():
    return steady(MILD, ContinuumModel(inelasticity="effective"), cells=300)


@pytest.fixture(scope="module")
def kinetic_mild():
    return steady(MILD, ContinuumModel(inelasticity="effective", bottom="kinetic", wall_friction=0.08,
                                       friction_form="kinetic"), cells=300)


@pytest.mark.parametrize("which", ["effective_mild", "kinetic_mild"])
def test_energy_balance_closes_with_the_new_options(which, request):
    """Plate input = ∫ (bulk dissipation + side-wall loss) dz, to round-off of the Newton residual."""
    st = request.getfixturevalue(which)
    info = st.diagnostics
    assert info["energy_input"] > 0
    assert abs(info["energy_input"] - info["energy_dissipated"]) <= 1e-9 * info["energy_input"]
    assert 0.0 < info["side_wall_share"] < 1.0
    assert st.is_leidenfrost


def test_effective_inelasticity_cools_the_gas_and_lowers_the_plug():
    """The power law floored at 0.5: at the plate T ≫ m v̄², ε_eff > 1 − 0.93², so the column is colder
    and lower than with e = 0.93."""
    scene = MILD.with_values(FLOORED)
    effective = steady(scene, ContinuumModel(inelasticity="effective"), cells=300)
    const = steady(scene, ContinuumModel(), cells=300)
    assert effective.T_plate < const.T_plate
    assert effective.z_cm < const.z_cm
    e_plate = float(np.sqrt(1 - effective_inelasticity(effective.T_plate, scene.mass,
                                                       scene.contacts.particle.restitution, "particle")))
    assert e_plate < 0.93


# --------------------------------------------------------------------------- continuation
def test_arclength_passes_the_fold_of_x_squared_minus_lambda():
    """x² − λ = 0 from (1, 1) towards smaller λ: the branch turns at λ = 0 (x = 0) and comes back."""
    def residual(x, lam):
        return np.array([x[0] ** 2 - lam])

    def jacobian(x, lam):
        return np.array([[2 * x[0]]]), np.array([-1.0])

    branch = arclength(residual, jacobian, np.array([1.0]), 1.0, direction=-1.0, step=0.1,
                       stop=lambda x, lam: lam > 1.0 and x[0] < 0, max_points=200)
    assert len(branch.folds) == 1
    fold = branch.folds[0]
    assert isinstance(fold, Fold)
    assert abs(fold.parameter) < 1e-8 and abs(fold.x[0]) < 1e-4
    xs = np.array([p[0][0] for p in branch.points])
    lams = np.array([p[1] for p in branch.points])
    np.testing.assert_allclose(xs ** 2, lams, atol=1e-10)
    assert xs.min() < -0.9 and lams.min() >= -1e-12


def test_arclength_finds_both_folds_of_a_cubic():
    """x³ − x + λ = 0: folds at λ = ±2/(3√3), x = ∓1/√3 (an S-shaped branch)."""
    def residual(x, lam):
        return np.array([x[0] ** 3 - x[0] + lam])

    def jacobian(x, lam):
        return np.array([[3 * x[0] ** 2 - 1]]), np.array([1.0])

    x0 = np.array([1.5])
    lam0 = -(1.5 ** 3 - 1.5)
    branch = arclength(residual, jacobian, x0, lam0, direction=1.0, step=0.05,
                       stop=lambda x, lam: x[0] < -1.5, max_points=2000)
    lam_fold = 2 / (3 * math.sqrt(3))
    found = sorted(f.parameter for f in branch.folds)
    np.testing.assert_allclose(found, [-lam_fold, lam_fold], atol=1e-8)


def test_steady_branch_passes_through_the_steady_state():
    """Arclength in ln s and the solver's own continuation (Newton in ln s) meet at s = 1."""
    model = ContinuumModel(restitution=0.97, wall_restitution=0.97)
    branch = steady_branch(MILD, model, cells=200, s_max=1.3, progress=False)
    assert branch.s.max() >= 1.3 and branch.stalled is None and not branch.folds
    assert "no fold" in branch.describe()
    z_at_1 = np.interp(0.0, np.log(branch.s), branch.z_cm)
    assert z_at_1 == pytest.approx(steady(MILD, model, cells=200).z_cm, rel=2e-3)


# --------------------------------------------------------------------------- contact friction, TC model
EFFECTIVE_PLATE = ContinuumModel(inelasticity="effective", bottom="kinetic")
ALL_ON = ContinuumModel(inelasticity="effective", bottom="kinetic", contact_friction=True, tc_model=True,
                        wall_friction=0.08, friction_form="kinetic")


def _with(model, **change):
    return ContinuumModel(**{**vars(model), **change})


@pytest.mark.parametrize("scene_change, model_change", [
    ({"contacts.particle.friction": 0.0, "contacts.wall.friction": 0.0}, {"contact_friction": True}),
    ({"contacts.particle.tangential_restitution": -1.0, "contacts.wall.tangential_restitution": -1.0},
     {"contact_friction": True}),
    ({"contacts.particle.tc": 0.0, "contacts.wall.tc": 0.0}, {"tc_model": True}),
])
@pytest.mark.parametrize("bottom", ["kinetic", "flux", "inelastic"])
def test_smooth_grains_and_tc_zero_leave_the_operator_unchanged_exactly(scene_change, model_change, bottom):
    """μ = 0 or β0 = −1 (no tangential impulse) with contact_friction, and t_c = 0 with tc_model: the
    right-hand side is bit for bit the one without the option."""
    scene = DEFAULT.with_values(scene_change)
    grid = Grid.stretched(0.15, 40, 5.0)
    model = ContinuumModel(inelasticity="effective", bottom=bottom)
    off = FVOperator(scene, model, grid)
    on = FVOperator(scene, _with(model, **model_change), grid)
    rng = np.random.default_rng(11)
    for _ in range(3):
        y = _state(off, rng)
        np.testing.assert_array_equal(on.rhs(0.0, y), off.rhs(0.0, y))     # NaN where both are NaN


def _diagnostics_without_and_with(seed, **option):
    """(operator without the option, a random state y, its diagnostics without and with the option)."""
    grid = Grid.stretched(0.15, 40, 5.0)
    off = FVOperator(DEFAULT, EFFECTIVE_PLATE, grid)
    on = FVOperator(DEFAULT, _with(EFFECTIVE_PLATE, **option), grid)
    y = _state(off, np.random.default_rng(seed))
    return off, y, off.diagnostics(0.0, y), on.diagnostics(0.0, y)


def _collision_rate(n, T, p, chi_):
    """ν per grain: Enskog pair rate + side-wall impact rate (hydro.physics.tc_model), written out."""
    m, d, L = DEFAULT.mass, DEFAULT.grains.diameter, DEFAULT.container.width_x
    return (4 * math.sqrt(math.pi) * n * d ** 2 * chi_ * np.sqrt(T / m)
            + (4 / L) * p / (n * T) * np.sqrt(T / (2 * math.pi * m)))


def test_tc_model_scales_the_sinks_by_the_poisson_inelastic_shares():
    """Per cell: bulk dissipation × exp(−2 ν t_c), side-wall loss × exp(−ν t_c), nothing else changes."""
    off, y, a, b = _diagnostics_without_and_with(seed=12, tc_model=True)
    n = y[off.n_slice]
    phi = math.pi * DEFAULT.grains.diameter ** 3 / 6 * n
    nu = _collision_rate(n, a["T"], a["p"], cl.chi(phi, 0.49, 0.64))
    tc = DEFAULT.contacts.particle.tc
    np.testing.assert_allclose(b["dissipation"], a["dissipation"] * np.exp(-2 * nu * tc), rtol=1e-12)
    np.testing.assert_allclose(b["side_loss"], a["side_loss"] * np.exp(-nu * tc), rtol=1e-12)
    np.testing.assert_allclose(b["tc_inelastic_share"], np.exp(-2 * nu * tc), rtol=1e-12)
    assert np.array_equal(b["p"], a["p"]) and np.array_equal(b["kappa"], a["kappa"])
    assert np.exp(-2 * nu * tc).min() < 0.99                  # the test state has cells where it matters


def test_contact_friction_adds_the_frictional_loss_per_collision():
    """Bulk and side-wall sinks grow by (ε_n + ε_f)/ε_n with ε_f of hydro.physics.frictional_inelasticity."""
    _, _, a, b = _diagnostics_without_and_with(seed=13, contact_friction=True)
    m = DEFAULT.mass
    for partner, loss, key in (("particle", "dissipation", "e"), ("wall", "side_loss", "e_w")):
        eps_n = 1 - a[key] ** 2
        eps_f = frictional_inelasticity(a["T"], m, DEFAULT.contacts, partner)
        np.testing.assert_allclose(b[loss], a[loss] * (eps_n + eps_f) / eps_n, rtol=1e-6)
    assert np.array_equal(b["e"], a["e"]) and np.array_equal(b["p"], a["p"])


def test_plate_impact_rate_is_the_phase_averaged_flux_of_grains_met():
    """Brute force: ⟨∫_{v<U} n f(v)(U − v) dv⟩_θ by scipy quad; V = 0 is the wall at rest, n √(T/2πm)."""
    c = math.sqrt(T_W / M)
    V = DEFAULT.driving.amplitude * DEFAULT.omega0

    def at_speed(U):
        f = lambda v: math.exp(-v * v / (2 * c * c)) / (math.sqrt(2 * math.pi) * c) * (U - v)  # noqa: E731
        return N_W * quad(f, -12 * c, U, epsabs=0, epsrel=1e-12)[0]

    brute = quad(lambda th: at_speed(V * math.cos(th)), 0, 2 * math.pi, limit=200, epsrel=1e-11)[0] / (2 * math.pi)
    assert plate_impact_rate(N_W, T_W, M, V) == pytest.approx(brute, rel=1e-9)
    assert plate_impact_rate(N_W, T_W, M, 0.0) == pytest.approx(N_W * math.sqrt(T_W / (2 * math.pi * M)), rel=1e-14)


def test_contact_friction_needs_the_effective_inelasticity():
    with pytest.raises(SceneError, match="contact_friction"):
        ContinuumModel(contact_friction=True)


@pytest.fixture(scope="module")
def all_on_mild():
    return steady(MILD, ALL_ON, cells=300)


def test_energy_balance_closes_with_every_option_on(all_on_mild):
    """Plate input (with its frictional and TC parts) = ∫ (bulk + side-wall sinks) dz, to the Newton residual."""
    info = all_on_mild.diagnostics
    assert info["energy_input"] > 0
    assert abs(info["energy_input"] - info["energy_dissipated"]) <= 1e-9 * info["energy_input"]
    assert all_on_mild.is_leidenfrost


def test_friction_cools_and_compacts_the_column(kinetic_mild, all_on_mild):
    """More loss per collision (ε_f ≈ 0.2 against ε_n ≈ 0.02–0.3): a colder plate and a lower centre of
    mass than with the normal law alone (the same model without contact_friction and tc_model)."""
    assert all_on_mild.T_plate < kinetic_mild.T_plate
    assert all_on_mild.z_cm < kinetic_mild.z_cm


def test_plate_at_rest_loses_the_same_per_impact_as_a_side_wall():
    """bottom = "inelastic" with friction and TC: q(0) = −R T_w f_w (ε_n,w + ε_f,w), R = n_c √(T_w/(2πm))
    the impact rate at a wall at rest, ε from hydro.physics.effective_inelasticity + hydro.physics.frictional_inelasticity,
    f_w = exp(−ν t_c) with ν written out (n_w, T_w: the operator's log-linear extrapolation to z = 0)."""
    grid = Grid.stretched(0.15, 40, 5.0)
    model = ContinuumModel(inelasticity="effective", bottom="inelastic", contact_friction=True, tc_model=True)
    op = FVOperator(DEFAULT, model, grid)
    dense = _state(op, np.random.default_rng(14))
    y = op.state(0.3 * dense[op.n_slice], dense[op.energy_slice] / (1.5 * dense[op.n_slice]))   # φ_w ≈ 0.2
    d = op.diagnostics(0.0, y)
    n, T, z = y[op.n_slice], d["T"], grid.centres
    a = z[0] / (z[1] - z[0])
    n_w, T_w = n[0] * (n[0] / n[1]) ** a, T[0] * (T[0] / T[1]) ** a
    m, dia = DEFAULT.mass, DEFAULT.grains.diameter
    phi_w = math.pi * dia ** 3 / 6 * n_w
    chi_w = float(cl.chi(phi_w, 0.49, 0.64))
    e_w = float(np.sqrt(1 - effective_inelasticity(T_w, m, DEFAULT.contacts.particle.restitution, "particle")))
    n_c = n_w * (1 + 2 * (1 + e_w) * phi_w * chi_w)
    eps = (effective_inelasticity(T_w, m, DEFAULT.contacts.wall.restitution, "wall")
           + frictional_inelasticity(T_w, m, DEFAULT.contacts, "wall"))
    f_w = math.exp(-float(_collision_rate(n_w, T_w, n_c * T_w, chi_w)) * DEFAULT.contacts.wall.tc)
    expected = -n_c * math.sqrt(T_w / (2 * math.pi * m)) * T_w * f_w * float(eps)
    assert d["q"][0] == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("bottom", ["kinetic", "flux", "inelastic"])
def test_plate_contact_factor_scales_the_plate_flux(bottom):
    """Every term of q(0) (gain, loss, friction, TC mixture) is ∝ the contact density: q(0; c) = c q(0; 1)."""
    grid = Grid.stretched(0.15, 40, 5.0)
    model = ContinuumModel(inelasticity="effective", bottom=bottom, contact_friction=True, tc_model=True)
    dense = _state(FVOperator(DEFAULT, model, grid), np.random.default_rng(15))
    one = FVOperator(DEFAULT, model, grid)
    y = one.state(0.3 * dense[one.n_slice], dense[one.energy_slice] / (1.5 * dense[one.n_slice]))
    scaled = FVOperator(DEFAULT, _with(model, plate_contact_factor=0.6), grid)
    assert scaled.diagnostics(0.0, y)["q"][0] == pytest.approx(0.6 * one.diagnostics(0.0, y)["q"][0], rel=1e-12)
    with pytest.raises(SceneError, match="plate_contact_factor"):
        ContinuumModel(plate_contact_factor=0.0)


def test_transport_scales_multiply_the_closures_and_nothing_else():
    """viscosity_scale and conduction_scale (sensitivity knobs) multiply 4η/3 + γ_b and κ, μ of the
    closures; the pressure, the sinks and a u = 0 state's momentum rows do not change."""
    scene = Scene.default()
    grid = Grid.stretched(scene.container.height, 40, 5.0)
    z = grid.centres
    n, T = 1e8 * np.exp(-z / 0.01) + 1e5, 2e-7 * (1.0 + z / 0.05)   # m^-3, J
    plain = FVOperator(scene, ContinuumModel(), grid)
    scaled = FVOperator(scene, ContinuumModel(viscosity_scale=0.5, conduction_scale=3.0), grid)
    d0, d1 = (op.diagnostics(0.0, op.state(n, T)) for op in (plain, scaled))
    np.testing.assert_allclose(d1["visc"], 0.5 * d0["visc"], rtol=1e-14)
    np.testing.assert_allclose(d1["kappa"], 3.0 * d0["kappa"], rtol=1e-14)
    np.testing.assert_allclose(d1["mu"], 3.0 * d0["mu"], rtol=1e-14)
    for name in ("p", "dissipation", "side_loss"):
        np.testing.assert_array_equal(d1[name], d0[name])
    np.testing.assert_array_equal(d1["rhs"][plain.momentum_slice], d0["rhs"][plain.momentum_slice])
    with pytest.raises(SceneError, match="conduction_scale"):
        ContinuumModel(conduction_scale=0.0)
