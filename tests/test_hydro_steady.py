"""The finite-volume operator and the steady state of the continuum (hydro.fv_operator, hydro.steady).

Independent references: exact conservation laws (mass, global energy balance), a second
discretisation (scipy's solve_bvp on the same equations written as a first-order ODE system),
the dilute near-elastic limit T = √2 m (a0ω0)²/[π (1 − e²) F] (docs/physics.md §3.6), grid
convergence (Richardson), the dense finite-difference Jacobian, a second solution path of the
same discrete equations (grid sequencing against the continuation on the grid itself), and
exact properties of the solver's pieces (equidistribution, the vertex of a parabola).
"""

import math

import numpy as np
import pytest
from scipy.integrate import simpson, solve_bvp, solve_ivp

from hydro.physics import closures as cl
from hydro.fv_operator import FVOperator
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.steady import COARSE_CELLS, _build, _follow_path, _plug_edge, steady
from lfo.core.errors import SceneError, SolverError, UserError
from lfo.core.scene import Scene

DEFAULT = Scene.default()
MILD = DEFAULT.with_values({"grains.layers": 6})          # a Leidenfrost state with a soft plug
MILD_MODEL = ContinuumModel(restitution=0.97, wall_restitution=0.97)


def _random_state(op, rng, speed=0.05):
    z = op.grid.centres
    n = np.exp(-z / 0.01) * (1.0 + 0.3 * rng.random(z.size))
    n *= op.mass_per_area / op.grid.integrate(n)
    T = op.scene.mass * op.scene.driving.gravity * 1e-3 * (50.0 + 20.0 * rng.random(z.size))
    return op.state(n, T, u_faces=speed * rng.standard_normal(z.size - 1))


# ------------------------------------------------------------------------ operator
@pytest.mark.parametrize("advection", ["central", "upwind"])
def test_mass_conserved_to_round_off(advection):
    """Σ Δz dn/dt = 0 for any state (telescoping fluxes), and along a BDF trajectory."""
    op = FVOperator(DEFAULT, ContinuumModel(advection=advection), Grid.stretched(0.15, 40, 5.0))
    rng = np.random.default_rng(1)
    for _ in range(5):
        y = _random_state(op, rng)
        dn = op.rhs(0.0, y)[op.n_slice] * op.grid.widths
        assert abs(dn.sum()) <= 1e-14 * np.abs(dn).sum()
    y0 = _random_state(op, rng, speed=0.01)
    sol = solve_ivp(op.rhs, (0.0, 2e-3), y0, method="BDF", jac_sparsity=op.jac_sparsity(),
                    rtol=1e-6, atol=op.state_scale(y0) * 1e-8)
    assert sol.success
    masses = [op.mass(y) for y in sol.y.T]
    assert np.max(np.abs(np.array(masses) / op.mass_per_area - 1.0)) < 1e-12


@pytest.mark.parametrize("model", [ContinuumModel(), ContinuumModel(bottom="thermal", advection="upwind",
                                                                     wall_friction=0.1)])
def test_jacobian_matches_dense_differences_inside_its_pattern(model):
    op = FVOperator(DEFAULT, model, Grid.stretched(0.15, 16, 5.0))
    y = _random_state(op, np.random.default_rng(2))
    J = op.jacobian(0.3, y, central=True).toarray()
    scale = op.state_scale(y)
    dense = np.empty_like(J)
    for j in range(y.size):
        h = 1e-6 * scale[j]
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        dense[:, j] = (op.rhs(0.3, yp) - op.rhs(0.3, ym)) / (2 * h)
    inside = op.jac_sparsity().toarray()
    assert np.all(dense[~inside] == 0.0)
    assert np.max(np.abs(J - dense)) < 1e-8 * np.max(np.abs(dense))


def test_noise_hook_is_affine_and_gravity_hook_follows_the_plate():
    op = FVOperator(DEFAULT, ContinuumModel(plate_motion=True, bottom="inelastic"), Grid.stretched(0.15, 30, 5.0))
    rng = np.random.default_rng(3)
    y = _random_state(op, rng)
    s1, s2 = rng.standard_normal(30), rng.standard_normal(30)
    q1, q2 = rng.standard_normal(29), rng.standard_normal(29)
    f0 = op.rhs(0.0, y)
    df1 = op.rhs(0.0, y, s1, q1) - f0
    df2 = op.rhs(0.0, y, s2, q2) - f0
    df12 = op.rhs(0.0, y, s1 + s2, q1 + q2) - f0
    assert np.allclose(df12, df1 + df2, rtol=1e-6, atol=1e-9 * np.abs(f0).max())
    # in the plate frame gravity is g − a0 ω0² sin(ω0 t): the momentum rhs shifts by m n_f a0 ω0² sin(ω0 t)
    t = 0.2 / DEFAULT.driving.frequency
    w = op.grid.weights
    n = y[op.n_slice]
    n_f = w * n[:-1] + (1 - w) * n[1:]
    shift = op.rhs(t, y)[op.momentum_slice] - f0[op.momentum_slice]
    acc = DEFAULT.driving.amplitude * DEFAULT.omega0 ** 2 * math.sin(DEFAULT.omega0 * t)
    assert np.allclose(shift, DEFAULT.mass * n_f * acc, rtol=1e-9)


def test_bad_model_values_are_user_errors():
    with pytest.raises(SceneError, match="model.bottom = 'hot'"):
        ContinuumModel(bottom="hot")
    with pytest.raises(SceneError, match="restitution"):
        ContinuumModel(restitution=1.5)
    with pytest.raises(SceneError, match="cells = 3"):
        Grid.uniform(0.15, 3)
    with pytest.raises(SolverError, match="plate_motion"):
        steady(DEFAULT, ContinuumModel(plate_motion=True))


# ------------------------------------------------------------------------ steady state
@pytest.fixture(scope="module")
def default_state():
    return steady(DEFAULT)


def test_default_scene_is_a_leidenfrost_state(default_state):
    s = default_state
    print(f"default scene: z_cm = {1e3 * s.z_cm:.3f} mm, density max at {1e3 * s.z_density_max:.3f} mm, "
          f"T_plate = {s.summary()['T_plate_over_mgd']:.1f} m g d, phi_max = {s.phi.max():.3f}")
    assert s.is_leidenfrost
    assert s.z_density_max > 10 * DEFAULT.grains.diameter
    assert s.phi.max() < cl.PHI_CLOSE
    # the steady state is a zero of the shared operator, with the scene's mass
    f = s.operator.rhs(0.0, s.state)
    n = s.n
    g_scale = DEFAULT.mass * DEFAULT.driving.gravity * np.maximum(n[:-1], n[1:])
    assert np.max(np.abs(f[s.operator.momentum_slice]) / g_scale) < 1e-9
    assert s.operator.mass(s.state) == pytest.approx(DEFAULT.n_particles / DEFAULT.area, rel=1e-12)
    # global energy balance: what the plate puts in is dissipated in the bulk and at the side walls
    d = s.diagnostics
    assert d["energy_input"] == pytest.approx(d["energy_dissipated"], rel=1e-9)


def test_grid_convergence_of_z_cm_is_second_order():
    grids = [Grid.stretched(0.15, cells, 20.0) for cells in (100, 200, 400)]
    z = np.array([steady(MILD, MILD_MODEL, grid=g).z_cm for g in grids])
    order = math.log2(abs(z[0] - z[1]) / abs(z[1] - z[2]))
    print(f"z_cm on 100/200/400 cells: {1e3 * z} mm; observed order {order:.3f}")
    assert order > 1.9


def _bvp_reference(scene, model):
    """z_CM and T(0) from solve_bvp on the steady equations as the ODE system (ln n, ln T, q, M):

    p_n n' + p_T T' = −m g n,  μ n' + κ T' = −q,  q' = −(3/2) n ζ T − Q_side,  M' = n;
    M(0) = 0, M(H) = N/A, q(H) = 0, q(0) = J(n(0) p*(0), T(0)).
    """
    e, e_w = model.restitution, model.wall_restitution
    m, d, g, H = scene.mass, scene.grains.diameter, scene.driving.gravity, scene.container.height
    V = scene.driving.amplitude * scene.omega0
    pa = 2 * (1 / scene.container.width_x + 1 / scene.container.width_y)
    total = scene.n_particles / scene.area
    vol = math.pi * d ** 3 / 6

    def rhs(z, Y):
        n, T, q = np.exp(Y[0]), np.exp(Y[1]), Y[2]
        phi = vol * n
        c, dc = cl.chi(phi, 0.49, 0.64), cl.dchi_dphi(phi, 0.49, 0.64)
        ps = cl.pressure_star(phi, e, c)
        p_n = T * (ps + phi * 2 * (1 + e) * (c + phi * dc))
        p_T = n * ps
        k0 = cl.kappa0(T, m, d)
        kappa = k0 * cl.kappa_star(phi, e, c)
        mu = T * k0 / n * cl.mu_star(phi, e, c, dc, 1.0)
        loss = 1.5 * n * T * cl.cooling_rate(n, T, m, d, cl.zeta_star(e, c)) + cl.sidewall_loss(n * T * ps, T, m, e_w, pa)
        det = p_n * kappa - p_T * mu
        dn = (-m * g * n * kappa + p_T * q) / det
        dT = (-q * p_n + mu * m * g * n) / det
        return np.vstack([dn / n, dT / T, -loss, n])

    def bc(a, b):
        n0, T0 = math.exp(a[0]), math.exp(a[1])
        contact = n0 * cl.pressure_star(vol * n0, e, cl.chi(vol * n0, 0.49, 0.64))
        return np.array([a[3], b[3] - total, b[2], a[2] - cl.plate_flux(contact, T0, m, e_w, V)])

    # initial guess: a coarse FV solution (only a guess; solve_bvp converges to its own solution)
    guess = steady(scene, model, grid=Grid.stretched(H, 100, 20.0))
    faces = guess.operator.grid.faces
    z = np.concatenate([[0.0], guess.z, [H]])
    q_faces = guess.operator.diagnostics(0.0, guess.state)["q"]
    M_faces = np.concatenate([[0.0], np.cumsum(guess.n * guess.operator.grid.widths)])
    Y0 = np.vstack([np.log(np.interp(z, guess.z, guess.n)), np.log(np.interp(z, guess.z, guess.T)),
                    np.interp(z, faces, q_faces), np.interp(z, faces, M_faces)])
    sol = solve_bvp(rhs, bc, z, Y0, tol=1e-6, max_nodes=50000, bc_tol=1e-10)
    assert sol.success, sol.message
    zf = np.linspace(0.0, H, 100001)
    nf = np.exp(sol.sol(zf)[0])
    return simpson(zf * nf, x=zf) / simpson(nf, x=zf), math.exp(sol.y[1, 0])


def test_newton_agrees_with_solve_bvp():
    z_bvp, T_bvp = _bvp_reference(MILD, MILD_MODEL)
    coarse, fine = (steady(MILD, MILD_MODEL, grid=Grid.stretched(0.15, c, 20.0)) for c in (200, 400))
    z_rich = fine.z_cm + (fine.z_cm - coarse.z_cm) / 3.0          # second order: Richardson
    print(f"z_cm: bvp {1e3 * z_bvp:.6f} mm, FV 400 {1e3 * fine.z_cm:.6f}, Richardson {1e3 * z_rich:.6f}")
    assert fine.z_cm == pytest.approx(z_bvp, rel=2e-4)
    assert z_rich == pytest.approx(z_bvp, rel=2e-5)
    assert fine.T_plate == pytest.approx(T_bvp, rel=1e-4)


def test_dilute_near_elastic_limit():
    """εF² ≪ 1 (here 0.0025): T = √2 m V²/[π (1 − e²) F] with the flux wall J and an elastic plate.

    The limit holds for the vibrating-wall flux J with e_w = 1 (J = n_w √(2mT/π) V²) and without
    side-wall losses; an inelastic plate adds the loss n_w (1 − e_w²) T √(T/2πm), which shifts T by
    a factor 1/(1 + 1/(√2 π F)) — the thermal wall simply imposes T = T0 and has no such limit.
    """
    e, F = 0.995, 0.5
    scene = DEFAULT.with_values({"grains.diameter": 1e-4, "grains.layers": F, "container.height": 0.3,
                                 "driving.amplitude": 1.5e-4})
    model = ContinuumModel(restitution=e, wall_restitution=1.0, side_walls=False)
    s = steady(scene, model, cells=200)
    V = scene.driving.amplitude * scene.omega0
    expected = math.sqrt(2) * scene.mass * V ** 2 / (math.pi * (1 - e ** 2) * scene.layers)
    lam = expected / (scene.mass * scene.driving.gravity)
    print(f"dilute limit: T_plate / formula = {s.T_plate / expected:.4f}, λ = {1e3 * lam:.1f} mm, "
          f"phi(0) = {s.phi[0]:.2e}, T spread {s.T.max() / s.T.min() - 1:.2e}")
    assert lam < scene.container.height / 8
    assert s.T_plate == pytest.approx(expected, rel=0.02)
    assert not s.is_leidenfrost


def test_single_layer_at_low_shaking_is_not_a_density_inversion():
    scene = DEFAULT.with_values({"grains.layers": 1, "driving.amplitude": 0.5e-3})
    assert scene.S_d < 5
    s = steady(scene, ContinuumModel(), cells=200)
    assert not s.is_leidenfrost
    assert s.z_density_max == s.z[0]
    assert np.all(np.diff(s.n) < 0)


def test_thermal_wall_imposes_t0():
    s = steady(MILD, ContinuumModel(restitution=0.97, wall_restitution=0.97, bottom="thermal"),
               grid=Grid.stretched(0.15, 200, 20.0))
    T0 = MILD.mass * (MILD.driving.amplitude * MILD.omega0) ** 2
    assert s.T_plate == pytest.approx(T0, rel=1e-3)
    assert s.is_leidenfrost


def test_failure_is_explicit():
    """On a fixed grid too coarse for the plug's edge, Newton fails: one clear SolverError line."""
    with pytest.raises(SolverError) as info:
        steady(DEFAULT, ContinuumModel(), grid=Grid.stretched(0.15, 60, 20.0))
    message = str(info.value)
    assert isinstance(info.value, UserError)
    assert "\n" not in message and "e = 0.9" in message
    assert "continuation step" in message or "phi_c" in message


def test_grid_sequencing_and_the_continuation_on_the_grid_find_the_same_state():
    """Two solution paths of the same discrete equations on 400 stretched cells: the continuation on
    COARSE_CELLS solution-adapted cells followed by Newton on the 400 cells (what ``steady`` does), and
    the continuation on the 400 cells themselves (its fallback)."""
    grid = Grid.stretched(0.15, 400, 20.0)
    sequenced = steady(MILD, MILD_MODEL, grid=grid)
    assert sequenced.diagnostics["coarse_cells"] == COARSE_CELLS
    op, x, info = _follow_path(MILD, MILD_MODEL, lambda profile: grid)
    direct = _build(op, x, info)
    assert sequenced.z_cm == pytest.approx(direct.z_cm, rel=1e-12)
    assert np.max(np.abs(np.log(sequenced.n / direct.n))) < 1e-8
    assert np.max(np.abs(np.log(sequenced.T / direct.T))) < 1e-8


def test_failure_on_a_sequenced_grid_is_that_of_the_grid():
    """300 stretched cells do not hold the default scene at e = 0.93 (hydro.steady: the branch folds near
    e = 0.95 there): whatever the coarse stage found, the error is the continuation's on the 300 cells."""
    with pytest.raises(SolverError, match="on 300 cells") as info:
        steady(DEFAULT, ContinuumModel(), grid=Grid.stretched(0.15, 300, 20.0))
    message = str(info.value)
    assert "\n" not in message and "continuation step" in message and "e = 0.9" in message


def test_equidistributed_grid_follows_its_density():
    """Equidistributing the cell density of the stretched map, dξ/dz ∝ 1/(z + H/(r − 1)), gives the
    stretched grid (up to the reference grid's resolution); its own cell density gives a grid back exactly."""
    H, ratio = 0.15, 20.0
    fine = Grid.uniform(H, 20000)
    grid = Grid.equidistributed(50, fine, 1.0 / (fine.centres + H / (ratio - 1.0)))
    assert np.max(np.abs(grid.faces - Grid.stretched(H, 50, ratio).faces)) < 1e-6 * H
    ref = Grid.stretched(H, 300, ratio)
    assert np.allclose(Grid.equidistributed(150, ref, 1.0 / ref.widths).faces, ref.faces[::2], rtol=1e-12, atol=0.0)
    with pytest.raises(SceneError, match="grid density"):
        Grid.equidistributed(50, ref, -1.0 / ref.widths)


def test_plug_grid_is_uniform_below_its_top_and_grows_smoothly_above():
    """Grid.plug: ``fine_cells`` equal cells on [0, top], then cells in one geometric progression that
    starts at the fine width; plug_grid puts the top at 3 × the packed height π F d / 3."""
    H, top, fine = 0.15, 0.035, 700
    g = Grid.plug(H, top, fine, top_cells=50)
    assert g.cells == fine + 50 and g.faces[0] == 0.0 and g.faces[-1] == H
    assert np.allclose(g.widths[:fine], top / fine, rtol=1e-12)
    q = g.widths[fine + 1:] / g.widths[fine:-1]
    assert np.allclose(q[:-1], q[0], rtol=1e-9) and q[0] > 1.0           # the last cell absorbs round-off
    assert g.widths[fine] == pytest.approx(top / fine, rel=1e-9)
    assert np.sum(g.widths) == pytest.approx(H, rel=1e-14)
    from hydro.grid import plug_grid
    packed = math.pi * DEFAULT.layers * DEFAULT.grains.diameter / 3.0
    assert plug_grid(DEFAULT, 1000).faces[1000] == pytest.approx(3.0 * packed, rel=1e-12)
    with pytest.raises(SceneError, match="fine_top"):
        Grid.plug(H, 0.2, 100)
    with pytest.raises(SceneError, match="do not fit"):
        Grid.plug(H, 0.149, 100)


def test_plug_edge_is_the_vertex_of_the_coldest_cells():
    """The continuation's predictor registers profiles on the minimum of T: exact for a parabola in ln T."""
    z = Grid.stretched(0.15, 200, 20.0).centres
    z_star = z[87] + 0.3 * (z[88] - z[87])
    assert _plug_edge(z, 3.0 * ((z - z_star) / 0.01) ** 2 - 18.0) == pytest.approx(z_star, rel=1e-10)
    assert _plug_edge(z, -z) is None                       # T rising to the lid: no interior minimum


@pytest.mark.slow
def test_default_scene_on_a_fine_fixed_grid_has_no_fold():
    """On 1600 stretched cells the default scene's branch reaches e = 0.91 and, at e = 0.93, agrees
    with the default 800 cells (second order: the difference is ≈ 3/4 of the 800-cell error)."""
    fine = steady(DEFAULT, ContinuumModel(), cells=1600)
    default = steady(DEFAULT)
    print(f"z_cm: 1600 cells {1e3 * fine.z_cm:.4f} mm, 800 cells {1e3 * default.z_cm:.4f} mm")
    assert fine.is_leidenfrost
    assert default.z_cm == pytest.approx(fine.z_cm, rel=1e-3)
    colder = steady(DEFAULT, ContinuumModel(restitution=0.91, wall_restitution=0.91), cells=1600)
    assert colder.is_leidenfrost and colder.z_cm < fine.z_cm
