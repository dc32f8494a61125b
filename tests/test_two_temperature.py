"""The two-temperature gas (docs/physics.md §4.13, hydro.physics.anisotropy) against independent numbers.

- the elastic column with an adiabatic plate: the exact state is the isothermal barometric column with
  T_z = T_xy everywhere (equipartition), and the operator must hold it to round-off;
- the uniform elastic gas's linear modes at k → 0: a uniform anisotropy δE_z = −δE_xy relaxes at the
  rate ν_R = p/η_k, which for dilute hard spheres is Grad's 13-moment rate p/η₀ = (16/5)√π n d² √(T/m)
  (Grad 1949; Struchtrup 2005) and at finite density the Enskog value with GD99's η_k at e = 1,
  ν₀ χ (1 + 4φχ)/(1 + 1.6φχ), both written out here, not taken from the code;
- the finite-k modes of the uniform gas against the dispersion relation of the continuous equations,
  written out here (the 4 × 4 matrix of a Fourier mode).
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from hydro.dynamics_initial import isothermal_column
from hydro.fv_operator import FVOperator
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.physics import closures as cl
from lfo.core.scene import Scene

ELASTIC = ContinuumModel(restitution=1.0, wall_restitution=1.0, side_walls=False, bottom="adiabatic",
                         two_temperature=True)


def nearly_uniform_column(layers: float, cells: int, height: float = 0.15):
    """A weak-gravity elastic column whose barometric length is 1e4 heights: a uniform gas to 1e-4."""
    scene = Scene.default().with_values({"container.height": height, "driving.gravity": 1e-2,
                                         "grains.layers": layers})
    op = FVOperator(scene, ELASTIC, Grid.uniform(height, cells))
    T = 1e4 * scene.mass * scene.driving.gravity * height
    return scene, op, isothermal_column(op, T), T


def test_equilibrium_column_is_isotropic_and_steady():
    scene = Scene.default().with_values({"container.height": 0.06})
    op = FVOperator(scene, ELASTIC, Grid.stretched(0.06, 120, 5.0))
    T = 5.0 * scene.mass * scene.driving.gravity * scene.grains.diameter
    y = isothermal_column(op, T)
    d = op.diagnostics(0.0, y)
    T_z = op.vertical_temperature(y)
    T_xy = 0.5 * (3.0 * d["T"] - T_z)
    np.testing.assert_allclose(T_z / T_xy, 1.0, rtol=1e-13)
    # every row of f vanishes to round-off, relative to its own scale
    n = y[op.n_slice]
    momentum = d["rhs"][op.momentum_slice] / (scene.mass * scene.driving.gravity * op.grid.to_faces(n))
    assert np.max(np.abs(momentum)) < 1e-9
    kappa_scale = d["kappa"] * T / op.grid.widths ** 2
    for rows in (op.energy_slice, op.z_energy_slice):
        assert np.max(np.abs(d["rhs"][rows]) / kappa_scale) < 1e-9


def test_anisotropic_start_relaxes_to_equipartition():
    """The elastic column started with T_z = 1.5 T everywhere returns to T_z = T_xy (and keeps its energy)."""
    scene = Scene.default().with_values({"container.height": 0.06})
    op = FVOperator(scene, ELASTIC, Grid.stretched(0.06, 60, 5.0))
    T = 5.0 * scene.mass * scene.driving.gravity * scene.grains.diameter
    y0 = isothermal_column(op, T)
    n = y0[op.n_slice]
    y = op.state(n, np.full(n.size, T), T_z=np.full(n.size, 1.5 * T))
    energy0 = op.grid.integrate(y[op.energy_slice])
    stepper = op.theta_stepper(op.state_scale(y), 1.0, 1)
    nu = op.diagnostics(0.0, y)["anisotropy_exchange"] / (y[op.z_energy_slice] - y[op.energy_slice] / 3.0)
    h = 0.2 / float(np.min(nu[n > 1e-3 * n.max()]))          # steps of a fifth of the slowest relaxation time
    for k in range(150):
        y = stepper.step(k * h, y, h)
    T_z = op.vertical_temperature(y)
    T_now = y[op.energy_slice] / (1.5 * y[op.n_slice])
    dense = y[op.n_slice] > 1e-3 * y[op.n_slice].max()
    np.testing.assert_allclose((T_z / (0.5 * (3.0 * T_now - T_z)))[dense], 1.0, atol=1e-3)
    # elastic, adiabatic: the fluctuation energy changes only by the work against gravity it does
    assert abs(op.grid.integrate(y[op.energy_slice]) / energy0 - 1.0) < 0.2


def enskog_relaxation_rate(n, T, m, d, phi):
    """p/η_k at e = 1 (Enskog; GD99's η_k* = (1 + 1.6 φχ)/χ there), written out: ν₀ χ (1 + 4φχ)/(1 + 1.6φχ)."""
    chi = (1.0 - phi / 2.0) / (1.0 - phi) ** 3
    nu0 = n * T / (5.0 / (16.0 * d * d) * math.sqrt(m * T / math.pi))
    return nu0 * chi * (1.0 + 4.0 * phi * chi) / (1.0 + 1.6 * phi * chi)


@pytest.mark.parametrize("layers", [1.0, 60.0])
def test_uniform_gas_relaxation_mode_is_grads(layers):
    scene, op, y, T = nearly_uniform_column(layers, 16)
    n = float(np.mean(y[op.n_slice]))
    m, d = scene.mass, scene.grains.diameter
    phi = math.pi * d ** 3 / 6.0 * n
    expected = enskog_relaxation_rate(n, T, m, d, phi)
    eigenvalues = np.linalg.eigvals(op.jacobian(0.0, y, central=True).toarray())
    real = eigenvalues[np.abs(eigenvalues.imag) < 1e-6 * np.abs(eigenvalues.real)].real
    closest = real[np.argmin(np.abs(real + expected))]
    assert closest == pytest.approx(-expected, rel=1e-3)
    if phi < 0.01:                   # the dilute limit: Grad's 13-moment rate p/η₀
        grad = 16.0 / 5.0 * math.sqrt(math.pi) * n * d * d * math.sqrt(T / m)
        assert closest == pytest.approx(-grad, rel=6 * phi)


def continuous_modes(k, n, T, m, d, phi):
    """Eigenvalues λ of the uniform elastic two-temperature gas (g = 0) for δ ∝ e^{ikz}, from the continuous
    equations of docs/physics.md §4.13 written out for (δn, δu, δT, δT_z)."""
    chi = float(cl.chi(phi, 0.49, 0.64))
    p_star = 1.0 + 4.0 * phi * chi
    eta0 = 5.0 / (16.0 * d * d) * math.sqrt(m * T / math.pi)
    eta_k = eta0 * (1.0 + 1.6 * phi * chi) / chi
    eta = eta0 * float(cl.eta_star(phi, 1.0, chi))
    gamma_b = eta0 * float(cl.gamma_star(phi, 1.0, chi))
    visc_c = 4.0 / 3.0 * (eta - eta_k) + gamma_b
    kappa = 15.0 / (4.0 * m) * eta0 * float(cl.kappa_star(phi, 1.0, chi))
    nu_r = n * T * p_star / eta_k
    dchi = float(cl.dchi_dphi(phi, 0.49, 0.64))
    dp_dn = T * (p_star + 4.0 * phi * (chi + phi * dchi))         # ∂(n T p*)/∂n at fixed T
    p = n * T * p_star
    # rows: ∂t of (δn, δu, δE, δE_z) with δE = (3/2)(T δn + n δT), δE_z = (1/2)(T δn + n δT_z)
    # δΠ = dp_dn δn + (p/T) δT + n (δT_z − δT);  δq = −κ ik[(3/5) δT_z + (2/5) δT_xy], δT_xy = (3δT − δT_z)/2
    ik = 1j * k
    A = np.zeros((4, 4), dtype=complex)
    A[0, 1] = -n * ik
    A[1, 0] = -ik * dp_dn / (m * n)
    A[1, 1] = -visc_c * k * k / (m * n)
    A[1, 2] = -ik * (p / T - n) / (m * n)
    A[1, 3] = -ik * n / (m * n)
    E, E_z = 1.5 * n * T, 0.5 * n * T
    # −ik δq = −κ k² [(3/5) δT_z + (1/5)(3 δT − δT_z)] = −κ k² [(3/5) δT + (2/5) δT_z]
    dE = np.array([0.0, -(E + p) * ik, -kappa * k * k * 0.6, -kappa * k * k * 0.4], dtype=complex)
    dEz = np.array([0.0, -(E_z + p) * ik, 0.0, -kappa * k * k * 0.6], dtype=complex)
    relax = -nu_r * (np.array([0.5 * T, 0.0, 0.0, 0.5 * n]) - np.array([0.5 * T, 0.0, 0.5 * n, 0.0]))
    dEz = dEz + relax
    # convert the (δE, δE_z) rows to (δT, δT_z) rows: δT = (2δE/3 − T δn)/n, δT_z = (2δE_z − T δn)/n
    A[2] = (2.0 / 3.0 * dE - T * A[0]) / n
    A[3] = (2.0 * dEz - T * A[0]) / n
    return np.linalg.eigvals(A)


@pytest.mark.parametrize("layers", [1.0, 60.0])
def test_uniform_gas_modes_follow_the_dispersion_relation(layers):
    """The FV modes of the nearly uniform column on the lowest wavenumbers k = jπ/H (cos n, T, T_z; sin u,
    the exact eigenfunctions between reflecting adiabatic walls) converge to the continuous relation."""
    cells = 200
    scene, op, y, T = nearly_uniform_column(layers, cells)
    n = float(np.mean(y[op.n_slice]))
    m, d = scene.mass, scene.grains.diameter
    phi = math.pi * d ** 3 / 6.0 * n
    eigenvalues = np.linalg.eigvals(op.jacobian(0.0, y, central=True).toarray())
    H = scene.container.height
    for j in (1, 2, 3):
        for lam in continuous_modes(j * math.pi / H, n, T, m, d, phi):
            nearest = eigenvalues[np.argmin(np.abs(eigenvalues - lam))]
            assert abs(nearest - lam) < 2e-3 * abs(lam), (j, lam, nearest)


@pytest.mark.parametrize("two_temperature", [False, True])
def test_heat_flux_is_bounded_by_the_free_streaming_flux(two_temperature):
    """With ``heat_flux_limit`` every interior flux is q_F/(1 + |q_F|/q_fs), q_fs the energy flux of the grains
    moving up in a half-Maxwellian at the face (n T_z √(T_z/2πm) + n T_xy √(T_z/2πm)), q_F the flux without it."""
    scene = Scene.default().with_values({"container.height": 0.02})
    grid = Grid.stretched(0.02, 40, 3.0)
    base = ContinuumModel(restitution=0.9, wall_restitution=0.9, bottom="adiabatic", two_temperature=two_temperature)
    free, bounded = FVOperator(scene, base, grid), FVOperator(scene, replace(base, heat_flux_limit=True), grid)
    z = grid.centres
    n = 1e8 * np.exp(-z / 2e-3)                                 # a dilute gas with a steep temperature
    T = 1e-6 * (1.0 + 50.0 * np.exp(-z / 1e-3))
    T_z = T * (1.0 + 0.5 * np.exp(-z / 1e-3)) if two_temperature else None
    y = free.state(n, T, T_z=T_z)
    q_F = free.diagnostics(0.0, y)
    q = bounded.diagnostics(0.0, y)
    w = grid.weights
    m = scene.mass
    n_f = w * n[:-1] + (1 - w) * n[1:]
    T_f = w * T[:-1] + (1 - w) * T[1:]
    Tz_f = T_f if T_z is None else w * T_z[:-1] + (1 - w) * T_z[1:]
    Txy_f = 1.5 * T_f - 0.5 * Tz_f
    speed = np.sqrt(Tz_f / (2 * math.pi * m))
    if two_temperature:
        qz_F = q_F["q_z"][1:-1]
        qxy_F = q_F["q"][1:-1] - qz_F
        expected = (qz_F / (1 + np.abs(qz_F) / (n_f * Tz_f * speed))
                    + qxy_F / (1 + np.abs(qxy_F) / (n_f * Txy_f * speed)))
    else:
        qF = q_F["q"][1:-1]
        expected = qF / (1 + np.abs(qF) / (2 * n_f * T_f * speed))
    np.testing.assert_allclose(q["q"][1:-1], expected, rtol=1e-12)
    assert np.max(np.abs(q_F["q"][1:-1]) / (2 * n_f * T_f * speed)) > 1.0     # the bound is reached somewhere
    assert np.all(np.abs(q["q"][1:-1]) <= np.abs(q_F["q"][1:-1]))


def test_steady_state_budgets_close_plate_feeds_T_z():
    """The two-temperature steady state of a vibrated column (main-job closures, plate at rest): the plate's
    flux enters E_z and collisions pass it on, so per column area q(0) = ∫ [ν_R (E_z − E/3) + (T_z/3T) D] dz
    and ∫ ν_R (E_z − E/3) dz = ∫ [(2 T_xy/3T) D + Q_side] dz (D the pair dissipation); T_z > T_xy at the plate,
    less so in the plug (the particles' measured T_z/T_xy(z) is in docs/continuum_vs_particles.md)."""
    from hydro.steady import steady

    scene = Scene.default().with_values({"grains.layers": 6.0})
    model = replace(ContinuumModel.main_job(), two_temperature=True)
    st = steady(scene, model, cells=300)
    op = st.operator
    d = op.diagnostics(0.0, st.state)
    T_z = d["T_z"]
    T_xy = 0.5 * (3.0 * d["T"] - T_z)
    relax = op.grid.integrate(d["anisotropy_exchange"])
    z_loss = op.grid.integrate(d["dissipation"] * T_z / (3.0 * d["T"]))
    xy_loss = op.grid.integrate(d["dissipation"] * 2.0 * T_xy / (3.0 * d["T"]) + d["side_loss"])
    q0 = d["q"][0]
    assert q0 > 0.0
    # to the steady solver's tolerance, except the near-vacuum cells that take T_z = T instead of their
    # E_z balance (hydro.steady_two_temperature), which carry < 1e-4 of the budget
    assert relax + z_loss == pytest.approx(q0, rel=1e-3)
    assert relax == pytest.approx(xy_loss, rel=1e-3)
    assert T_z[0] / T_xy[0] > 1.2
    dense = int(np.argmax(st.n))
    assert T_z[dense] / T_xy[dense] - 1.0 < 0.5 * (T_z[0] / T_xy[0] - 1.0)    # collisions isotropise the plug


def test_scene_table_selects_the_gas():
    from lfo.core.errors import SceneError

    scene = Scene.default().with_values({"continuum.gas": "two-temperature"})
    model = ContinuumModel.from_scene(scene)
    assert model.two_temperature and model.plate_motion
    assert not ContinuumModel.from_scene(Scene.default()).two_temperature
    with pytest.raises(SceneError, match="gas"):
        Scene.default().with_values({"continuum.gas": "three-temperature"})


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the fixed plate's two-temperature gas is 2-4x less anisotropic than the "
                                       "particles' in the first millimetre (docs/continuum_vs_particles.md)")
def test_anisotropy_next_to_the_plate_matches_the_particles(tmp_path):
    """T_z/T_xy at 1 and 2 mm above the plate: the particles of the default scene (12 s, snapshots at 100 Hz after
    the 5 s transient) against the two-temperature steady state of the full closures on the plug grid,
    within 30 %. Strict xfail: the miss is documented, and the test says so when it is gone."""
    from hydro.grid import plug_grid
    from hydro.steady import steady
    from particles.profiles import run_profiles
    from particles.simulate import simulate

    scene = Scene.default()
    path = simulate(scene, out=tmp_path / "run.h5", duration=12.0, snapshots_every=5, progress=False)
    pr = run_profiles(path)
    model = replace(ContinuumModel.full(), two_temperature=True)
    st = steady(scene, model, grid=plug_grid(scene, 3000))
    T_z = st.operator.vertical_temperature(st.state)
    for height in (1e-3, 2e-3):
        particles = float(np.interp(height, pr.z, pr.temperature_z / pr.temperature_xy))
        continuum = float(np.interp(height, st.z, T_z / (0.5 * (3.0 * st.T - T_z))))
        assert particles > 1.5                                   # the particles' layer is anisotropic
        assert continuum == pytest.approx(particles, rel=0.3)


def test_plate_shot_noise_sees_the_vertical_temperature():
    """The plate's collision shot noise in the two-temperature gas (hydro.noise.plate_collision_moments at
    FVOperator.plate_contact_state): grains of contact density n p*(φ) reach a wall at rest with the vertical
    velocities of a Maxwellian of temperature T_z, whatever T_xy. Per area and time, with c = √(T_z/m) and the
    half-Maxwellian moments ⟨c_z^k; c_z > 0⟩ = c^k M_k, M_3 = √(2/π), M_4 = 3/2, M_5 = 8/√(2π) (written out here):
    Σ Δp² = m²(1 + e_w)² n p* c³ M_3, Σ Δp ΔE = −½ m²(1 + e_w)(1 − e_w²) n p* c⁴ M_4,
    Σ ΔE² = ¼ m²(1 − e_w²)² n p* c⁵ M_5; p* = 1 + 2(1 + e)φχ with Carnahan–Starling's χ."""
    from hydro.noise import LandauLifshitzNoise

    scene = Scene.default()
    e, e_w = 0.9, 0.8
    model = ContinuumModel(restitution=e, wall_restitution=e_w, side_walls=False, bottom="inelastic",
                           two_temperature=True)
    op = FVOperator(scene, model, Grid.uniform(scene.container.height, 40))
    m, d, N = scene.mass, scene.grains.diameter, op.n_cells
    phi = 0.05
    n = phi / (math.pi * d ** 3 / 6.0)
    chi = (1.0 - phi / 2.0) / (1.0 - phi) ** 3
    contact = n * (1.0 + 2.0 * (1.0 + e) * phi * chi)
    noise = LandauLifshitzNoise(op, np.random.default_rng(0), plate_noise="shot")
    T0 = 50.0 * m * scene.driving.gravity * d
    for T_z, T_xy in ((2.0 * T0, 0.5 * T0), (0.5 * T0, 2.0 * T0), (T0, T0)):
        y = op.state(np.full(N, n), np.full(N, (T_z + 2.0 * T_xy) / 3.0), T_z=np.full(N, T_z))
        L = noise.plate_factor(y, 1.0)
        cov = L @ L.T * op.scene.area                     # L Lᵀ = cov/(A Δt), Δt = 1 s
        c = math.sqrt(T_z / m)
        expected = np.array([
            [m * m * (1 + e_w) ** 2 * contact * c ** 3 * math.sqrt(2 / math.pi),
             -0.5 * m * m * (1 + e_w) * (1 - e_w ** 2) * contact * c ** 4 * 1.5],
            [0.0, 0.25 * m * m * (1 - e_w ** 2) ** 2 * contact * c ** 5 * 8 / math.sqrt(2 * math.pi)]])
        expected[1, 0] = expected[0, 1]
        np.testing.assert_allclose(cov, expected, rtol=1e-10)
