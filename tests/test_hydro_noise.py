"""Fluctuating hydrodynamics: the stochastic scheme's weak order and the noise amplitude.

The scheme (hydro/numerics/theta_stepper.py) is checked on a linear SDE whose moments are known exactly
(a damped oscillator driven by white noise, the Langevin model of the LFO itself):

    dx = v dt,   dv = (−ω² x − η v) dt + s dW.

Its mean and covariance at time T follow from expm(A T) and Van Loan's block exponential.
"""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import expm, solve_continuous_lyapunov

from hydro.numerics.theta_stepper import LinearlyImplicitStepper, colour_columns

OMEGA2, ETA, S = 4.0, 1.0, 1.0
A = np.array([[0.0, 1.0], [-OMEGA2, -ETA]])
BBT = np.array([[0.0, 0.0], [0.0, S * S]])


def oscillators_rhs(t, y):
    """K independent copies of the oscillator, state (x_1, v_1, x_2, v_2, ...)."""
    out = np.empty_like(y)
    out[0::2] = y[1::2]
    out[1::2] = -OMEGA2 * y[0::2] - ETA * y[1::2]
    return out


def exact_second_moment(t_end, x0):
    """E[x(T)^2] from x(0) = x0: mean from expm, covariance by Van Loan's method."""
    mean = expm(A * t_end) @ x0
    block = np.zeros((4, 4))
    block[:2, :2], block[:2, 2:], block[2:, 2:] = -A, BBT, A.T
    e = expm(block * t_end)
    cov = e[2:, 2:].T @ e[:2, 2:]
    return mean[0] ** 2 + cov[0, 0]


def scheme_second_moment(theta, n_steps, t_end):
    """E[x(T)^2] of the scheme itself, exactly, without Monte Carlo.

    The scheme is affine in the noise increments and they are Gaussian, so
    E[x²] = x̄² + Σ_k (response of x(T) to the increment of step k)², with x̄ the noise-free
    path from (1, 0). All n_steps impulse responses and x̄ run as independent copies in one
    state vector: copy k starts at 0 and receives √h · S on v at step k only.
    """
    copies = n_steps + 1
    stepper = LinearlyImplicitStepper(oscillators_rhs, sp.kron(sp.identity(copies), np.ones((2, 2))),
                                      scale=np.ones(2 * copies), theta=theta)
    h = t_end / n_steps
    y = np.zeros(2 * copies)
    y[2 * n_steps] = 1.0  # the last copy is the noise-free mean path
    for step in range(n_steps):
        dn = np.zeros(2 * copies)
        dn[2 * step + 1] = S * np.sqrt(h)
        y = stepper.step(step * h, y, h, dn)
    x = y[0::2]
    return x[-1] ** 2 + np.sum(x[:-1] ** 2)


def scheme_mean_square(theta, n_steps, h):
    """x̄(T)^2 of the noise-free path from (1, 0) after n_steps steps of h."""
    stepper = LinearlyImplicitStepper(oscillators_rhs, sp.csr_matrix(np.ones((2, 2))),
                                      scale=np.ones(2), theta=theta)
    y = np.array([1.0, 0.0])
    for step in range(n_steps):
        y = stepper.step(step * h, y, h)
    return y[0] ** 2


@pytest.mark.parametrize("theta, order", [(0.5, 2.0), (1.0, 1.0)])
def test_weak_order_on_driven_oscillator(theta, order):
    """The weak error of E[x(T)^2] against the exact moment shrinks as h^order."""
    t_end = 2.0
    exact = exact_second_moment(t_end, np.array([1.0, 0.0]))
    errors = np.array([abs(scheme_second_moment(theta, n, t_end) - exact) for n in (40, 80, 160, 320)])
    observed = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(observed - order) < 0.15), observed


@pytest.mark.parametrize("theta, h", [(0.5, 0.5), (0.5, 0.2), (1.0, 0.5)])
def test_stationary_variance_against_lyapunov(theta, h):
    """Long-run Var x of the scheme (exact, via impulse responses) against A Σ + Σ Aᵀ + BBᵀ = 0.

    θ = 1/2 keeps the exact Σ for any h, even h = 0.5 (1/h comparable to the damping and
    ω/π); θ = 1 has an O(h) deficit.
    """
    sigma = solve_continuous_lyapunov(A, -BBT)[0, 0]
    assert sigma == pytest.approx(S**2 / (2 * ETA * OMEGA2))
    n_steps = int(round(40.0 / h))  # 40 s: memory of the start is e^-20
    var_x = scheme_second_moment(theta, n_steps, n_steps * h) - scheme_mean_square(theta, n_steps, h)
    if theta == 0.5:
        assert var_x == pytest.approx(sigma, rel=1e-6)
    else:
        assert 1 - var_x / sigma > 0.05, var_x / sigma


def test_colouring_separates_columns_sharing_a_row():
    pattern = sp.diags([1.0, 1.0, 1.0], [-1, 0, 1], shape=(9, 9))
    colour = colour_columns(pattern)
    assert colour.max() + 1 == 3
    dense = pattern.toarray().astype(bool)
    for i in range(9):
        cols = np.flatnonzero(dense[i])
        assert len(set(colour[cols])) == len(cols)


# --------------------------------------------------------------------------------------
# The noise amplitude: an elastic isothermal column at rest (canonical ensemble).
#
# Hard spheres have a purely entropic configurational weight exp(−Φ[n] − U/T) with
# U = N m g z_CM, so Var U = T² d⟨U⟩/dT, i.e.
#     Var z_CM = T² / (N m g) · d⟨z_CM⟩/dT,
# which for an ideal barometric gas is Var(z)/N. ⟨z_CM⟩(T) comes from the hydrostatic
# profile (:func:`hydro.dynamics_initial.isothermal_column`), independent of the noise.
# The isothermal column is the operator with the energy equation replaced by dT/dt = 0
# (dE/dt = (3/2) T0 dn/dt), applied to the deterministic and the stochastic increments.
# --------------------------------------------------------------------------------------
from hydro.dynamics_initial import isothermal_column  # noqa: E402
from hydro.fv_operator import FVOperator  # noqa: E402
from hydro.grid import Grid  # noqa: E402
from hydro.model import ContinuumModel  # noqa: E402
from hydro.noise import LandauLifshitzNoise  # noqa: E402
from lfo.core.errors import SceneError  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402

LAMBDA = 0.03  # barometric height T/(m g) of the test column (m); the column is 2 LAMBDA high


def equilibrium_column(cells=16, width=10e-3):
    """Elastic, lossless 12-layer column (N = 1200 for width 10 mm) at T = m g LAMBDA."""
    scene = Scene.default().with_values({"container.height": 2 * LAMBDA, "container.width_x": width,
                                         "container.width_y": width})
    model = ContinuumModel(restitution=1.0, wall_restitution=1.0, side_walls=False, bottom="adiabatic",
                           mu_term=False)
    op = FVOperator(scene, model, Grid.uniform(2 * LAMBDA, cells))
    T0 = scene.mass * scene.driving.gravity * LAMBDA
    return op, T0


def canonical_variance(op, T0):
    """T²/(N m g) d⟨z_CM⟩/dT from hydrostatic columns at T0 (1 ± 1e-3)."""
    sc = op.scene
    dT = 1e-3 * T0
    dz = op.z_cm(isothermal_column(op, T0 + dT)) - op.z_cm(isothermal_column(op, T0 - dT))
    return T0 ** 2 / (sc.n_particles * sc.mass * sc.driving.gravity) * dz / (2 * dT)


def isothermal(op, T0, v):
    v = v.copy()
    v[op.energy_slice] = 1.5 * T0 * v[op.n_slice]
    return v


def test_noise_amplitudes_follow_fluctuation_dissipation():
    op, T0 = equilibrium_column()
    y = isothermal_column(op, T0)
    T_c, eta_c, T_f, kappa_f = op.transport_at_flux_points(y)
    s_std, q_std = LandauLifshitzNoise(op, np.random.default_rng(0), min_grains=0).standard_deviations(y, 1e-3)
    area = op.scene.area
    assert s_std == pytest.approx(np.sqrt(2 * T0 * eta_c / (area * op.grid.widths * 1e-3)), rel=1e-12)
    assert q_std == pytest.approx(np.sqrt(2 * kappa_f * T0 ** 2 / (area * op.grid.spacings * 1e-3)), rel=1e-12)


def linearised_z_cm_variance(op, T0, plate_noise="auto"):
    """Stationary Var z_CM of the linearised discrete isothermal column (Lyapunov equation).

    State x = (n, G) with E = (3/2) T0 n slaved; the conserved mass is removed by eliminating
    the top cell's n, and every component is scaled by its typical size.
    """
    N = op.n_cells
    y_eq = isothermal_column(op, T0)
    full_jac = op.jacobian(0.0, y_eq, central=True).toarray()
    x, e = slice(0, 2 * N - 1), op.energy_slice
    jac = full_jac[x, x].copy()
    jac[:, :N] += 1.5 * T0 * full_jac[x, e]
    # noise covariance rate Q = B Bᵀ of the time-domain increments (the energy rows are slaved)
    B = LandauLifshitzNoise(op, None, min_grains=0, plate_noise=plate_noise).forcing_matrix(y_eq)[x]
    Q = B @ B.T
    # reduced coordinates r = x without n_{N-1}: δn_{N-1} = −Σ_i Δz_i δn_i / Δz_{N-1}
    keep = np.r_[np.arange(N - 1), np.arange(N, 2 * N - 1)]
    embed = np.zeros((2 * N - 1, keep.size))
    embed[keep, np.arange(keep.size)] = 1.0
    embed[N - 1, :N - 1] = -op.grid.widths[:N - 1] / op.grid.widths[N - 1]
    scale = op.state_scale(y_eq)[keep]
    jac_r = (jac @ embed)[keep] * scale[None, :] / scale[:, None]
    Q_r = Q[np.ix_(keep, keep)] / np.outer(scale, scale)
    sigma = solve_continuous_lyapunov(jac_r, -Q_r)
    c = np.r_[(op.grid.centres - op.z_cm(y_eq)) * op.grid.widths / op.mass_per_area, np.zeros(N - 1)]
    c_r = (embed.T @ c) * scale
    return c_r @ sigma @ c_r


@pytest.mark.parametrize("cells", [16, 32])
def test_linearised_column_has_canonical_z_cm_variance(cells):
    """Lyapunov equation of the linearised discrete column: Var z_CM within 0.1% of the canonical value."""
    op, T0 = equilibrium_column(cells=cells)
    expected = canonical_variance(op, T0)
    ideal_unbounded = LAMBDA ** 2 / op.scene.n_particles
    assert expected < 0.5 * ideal_unbounded       # the lid matters: the test is not the trivial λ²/N
    assert linearised_z_cm_variance(op, T0) == pytest.approx(expected, rel=1e-3)


def test_plate_shot_noise_leaves_the_equilibrium_column_canonical_in_the_limit():
    """The plate's collision shot noise in place of the wall cells' stress (an elastic wall at rest
    gives impulses only) breaks FDT in those two cells: Var z_CM misses the canonical value by
    O(Δz) (docs/measurements.md §6.3: the figures, and what putting the impulse into face 2 alone did)."""
    misses = []
    for cells in (16, 32, 64):
        op, T0 = equilibrium_column(cells=cells)
        misses.append(abs(linearised_z_cm_variance(op, T0, plate_noise="shot") / canonical_variance(op, T0) - 1))
    order = np.log2(np.array(misses[:-1]) / np.array(misses[1:]))
    assert misses[-1] < 0.05 and np.all(np.diff(misses) < 0) and abs(order[-1] - 1) < 0.25, (misses, order)


def z_cm_variance_in_time(duration, dt=0.02, seed=11):
    """Var z_CM of the noisy isothermal column over ``duration`` s (after 2 s), and its block error."""
    op, T0 = equilibrium_column()
    y = isothermal_column(op, T0)
    stepper = LinearlyImplicitStepper(lambda t, x: isothermal(op, T0, op.rhs(t, x)), op.jac_sparsity(),
                                      op.state_scale(y), theta=0.5, linear_rows=np.arange(op.n_cells))
    noise = LandauLifshitzNoise(op, np.random.default_rng(seed), min_grains=0, heat_noise=False)
    n_steps = int(round(duration / dt))
    z = np.empty(n_steps)
    for k in range(n_steps):
        y = stepper.step(k * dt, y, dt, isothermal(op, T0, noise.increment(k * dt, y, dt)))
        z[k] = op.z_cm(y)
    z = z[int(2.0 / dt):]
    blocks = np.array([np.var(b) for b in np.array_split(z, 10)])
    assert op.mass(y) == pytest.approx(op.mass_per_area, rel=1e-13)
    return np.var(z), blocks.std() / np.sqrt(blocks.size), canonical_variance(op, T0)


def test_noisy_column_z_cm_variance_fast():
    """100 s of the stochastic run: Var z_CM within 3 standard errors (≈ 20%) of the canonical value."""
    var, err, expected = z_cm_variance_in_time(100.0)
    assert abs(var - expected) < max(3 * err, 0.05 * expected), (var / expected, err / expected)
    assert abs(var / expected - 1) < 0.25


@pytest.mark.slow
def test_noisy_column_z_cm_variance_within_ten_percent():
    var, err, expected = z_cm_variance_in_time(1000.0)
    assert var == pytest.approx(expected, rel=0.10), (var / expected, err / expected)


# --------------------------------------------------------------------------------------
# The plate's collision shot noise (hydro.noise.plate_collision_moments) and the identity
# between the time-domain increments and the forcing matrix the linear prediction uses.
# --------------------------------------------------------------------------------------
from scipy.integrate import quad  # noqa: E402

from hydro.noise import plate_collision_moments  # noqa: E402
from hydro.physics.plate_input import kinetic_plate_flux  # noqa: E402


def collision_sums_by_quadrature(n_w, T_w, m, e_w, V, phases=64):
    """⟨Σ Δp⟩, ⟨Σ ΔE⟩, ⟨Σ Δp²⟩, ⟨Σ Δp ΔE⟩, ⟨Σ ΔE²⟩ per area and time, by quadrature over the
    Maxwellian velocities v < U at each plate phase (no truncated-moment algebra)."""
    c = np.sqrt(T_w / m)
    sums = np.zeros(5)
    for theta in 2 * np.pi * np.arange(phases) / phases:
        U = V * np.cos(theta)

        def moment(q):
            def integrand(v):
                w = U - v
                dp, dE = m * (1 + e_w) * w, m * (1 + e_w) * U * w - 0.5 * m * (1 - e_w**2) * w**2
                return n_w * w * np.exp(-0.5 * (v / c) ** 2) / (np.sqrt(2 * np.pi) * c) * q(dp, dE)
            return quad(integrand, -12 * c, U, epsabs=0, epsrel=1e-11)[0]

        sums += [moment(lambda p, E: p), moment(lambda p, E: E), moment(lambda p, E: p * p),
                 moment(lambda p, E: p * E), moment(lambda p, E: E * E)]
    return sums / phases


@pytest.mark.parametrize("V", [0.0, 0.3, 1.4, 5.0])
def test_plate_collision_moments_against_quadrature(V):
    n_w, T_w, m, e_w = 2e8, 1e-6, 4.1e-6, 0.9
    means, cov = plate_collision_moments(n_w, T_w, m, e_w, V)
    expected = collision_sums_by_quadrature(n_w, T_w, m, e_w, V)
    got = np.array([means[0], means[1], cov[0, 0], cov[0, 1], cov[1, 1]])
    assert got == pytest.approx(expected, rel=1e-8)
    # independent limits: the mean energy flux is hydro.physics.plate_input's; at rest the mean momentum
    # flux is the kinetic pressure on a wall of restitution e_w, (1 + e_w)/2 n T
    assert means[1] == pytest.approx(kinetic_plate_flux(n_w, T_w, m, e_w, V), rel=1e-10)
    if V == 0.0:
        assert means[0] == pytest.approx(0.5 * (1 + e_w) * n_w * T_w, rel=1e-12)


def kinetic_column(cells=24, two_temperature=False):
    """A driven column (kinetic plate, effective inelasticity) with a non-trivial state: the
    isothermal profile with a velocity field, so that the viscous work of the noise is non-zero
    (with ``two_temperature`` also T_z ≠ T)."""
    scene = Scene.default()
    model = ContinuumModel(inelasticity="effective", bottom="kinetic", two_temperature=two_temperature)
    op = FVOperator(scene, model, Grid.stretched(scene.container.height, cells, 5.0))
    T0 = 60 * scene.mass * scene.driving.gravity * scene.grains.diameter
    y = isothermal_column(op, T0)
    n, _, T = op.fields(y)
    z = op.grid.faces[1:-1]
    T = T * (1 + 0.2 * np.cos(op.grid.centres / 0.01))
    y = op.state(n, T, 0.05 * np.sin(z / 0.004), T_z=1.3 * T if two_temperature else None)
    return op, y


@pytest.mark.parametrize("plate_noise, two_temperature", [("auto", False), ("stress", False), ("auto", True)])
def test_increment_is_the_forcing_matrix_applied_to_the_same_normals(plate_noise, two_temperature):
    """ΔN of the time domain = √Δt B ξ with B the matrix behind the predicted Q (one noise model)."""
    op, y = kinetic_column(two_temperature=two_temperature)
    dt = 1e-3
    noise = LandauLifshitzNoise(op, np.random.default_rng(5), min_grains=1.0, plate_noise=plate_noise)
    increment = noise.increment(0.3, y, dt)
    xi = np.random.default_rng(5).standard_normal(noise.n_sources)
    B = noise.forcing_matrix(y, t=0.3)
    assert np.sqrt(dt) * B @ xi == pytest.approx(increment, rel=1e-7, abs=1e-9 * np.abs(increment).max())
    assert noise.plate_shot == (plate_noise == "auto")
    assert np.any(B[:, -2:] != 0) == noise.plate_shot


def test_plate_impulse_conserves_momentum_and_enters_above_the_wall_stencil():
    """A unit plate impulse rate adds 1 Pa to the column's momentum, nothing to faces 1 (the stencil
    of the plate law) or above face 3, and w_2 + w_3 = 1 to faces 2 and 3."""
    op, y = kinetic_column()
    noise = LandauLifshitzNoise(op, None, min_grains=0.0)
    response = op.rhs(0.0, y, extra_stress=noise.plate_stress) - op.rhs(0.0, y)
    momentum = response[op.momentum_slice] * op.grid.spacings
    assert momentum.sum() == pytest.approx(1.0, rel=1e-9)
    assert momentum[0] == pytest.approx(0.0, abs=1e-9) and np.all(np.abs(momentum[3:]) < 1e-9)
    assert np.all(response[op.n_slice] == 0)


def test_unknown_plate_noise_is_a_scene_error():
    op, _ = kinetic_column()
    with pytest.raises(SceneError, match="plate_noise = 'bogus'"):
        LandauLifshitzNoise(op, None, plate_noise="bogus")
