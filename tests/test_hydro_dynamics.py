"""The time-dependent continuum: manufactured solution, relaxation to the steady state, runs.

Manufactured solution (method of manufactured solutions): smooth fields n*, u*, T* that obey
the wall conditions (u = 0 and ∂_z n = ∂_z T = 0 at both walls, so the adiabatic walls carry
no heat flux), and the source s = ∂_t y* − F(y*) with F the CONTINUOUS equations of
docs/physics.md §4.1 written out point-wise below (closures from hydro.physics.closures, derivatives of the
analytic fields by a fourth-order difference with a tiny step). The discrete system
dy/dt = f_h(y) + s then has y* as its solution up to the truncation error: O(Δz²) in space
(BDF at tight tolerance), O(h²) (θ = 1/2) or O(h) (θ = 1) in time.
"""

import importlib
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from hydro.physics import closures as cl
from hydro.numerics.theta_stepper import LinearlyImplicitStepper
from hydro.fv_operator import FVOperator
from hydro.grid import Grid
from hydro.model import ContinuumModel
from lfo.core.scene import Scene

H = 0.02                 # m, column height of the manufactured test
E_GRAIN = 0.9
SCENE = Scene.default().with_values({"container.height": H})
MODEL = ContinuumModel(restitution=E_GRAIN, wall_restitution=E_GRAIN, side_walls=True, bottom="adiabatic",
                       mu_term=True)
M, D, G = SCENE.mass, SCENE.grains.diameter, SCENE.driving.gravity
N0 = 0.2 / (math.pi * D ** 3 / 6)      # φ = 0.2
T0 = M * G * H
U0 = 0.05                # m/s
OMEGA = 2 * math.pi * 5.0
PERIMETER_OVER_AREA = 2 * (1 / SCENE.container.width_x + 1 / SCENE.container.width_y)


def exact(z, t):
    """(n, u, T) of the manufactured solution and their time derivatives."""
    c, s = np.cos(math.pi * z / H), np.sin(math.pi * z / H)
    n = N0 * (1 + 0.2 * c * math.cos(OMEGA * t))
    u = U0 * s * math.sin(OMEGA * t)
    T = T0 * (1 + 0.2 * c * math.sin(OMEGA * t))
    n_t = -N0 * 0.2 * c * OMEGA * math.sin(OMEGA * t)
    u_t = U0 * s * OMEGA * math.cos(OMEGA * t)
    T_t = T0 * 0.2 * c * OMEGA * math.cos(OMEGA * t)
    return n, u, T, n_t, u_t, T_t


def closures(n, T):
    phi = math.pi * D ** 3 / 6 * n
    chi = cl.chi(phi, 0.49, 0.64)
    e0 = cl.eta0(T, M, D)
    k0 = cl.kappa0(T, M, D)
    p = n * T * cl.pressure_star(phi, E_GRAIN, chi)
    visc = e0 * (4 / 3 * cl.eta_star(phi, E_GRAIN, chi) + cl.gamma_star(phi, E_GRAIN, chi))
    kappa = k0 * cl.kappa_star(phi, E_GRAIN, chi)
    mu = T * k0 / n * cl.mu_star(phi, E_GRAIN, chi, cl.dchi_dphi(phi, 0.49, 0.64), 1.0)
    diss = 1.5 * n * T * cl.cooling_rate(n, T, M, D, cl.zeta_star(E_GRAIN, chi))
    side = cl.sidewall_loss(p, T, M, E_GRAIN, PERIMETER_OVER_AREA)
    return p, visc, kappa, mu, diss, side


def d_dz(func, z, t, step=1e-4 * H):
    """Fourth-order central difference of an analytic function of z."""
    return (-func(z + 2 * step, t) + 8 * func(z + step, t) - 8 * func(z - step, t) + func(z - 2 * step, t)) / (12 * step)


def continuous_rhs(z, t):
    """(∂_t n, ∂_t G, ∂_t E) demanded by the continuous equations at the exact fields."""
    def fields(zz, tt):
        n, u, T = exact(zz, tt)[:3]
        return n, u, T

    def u_z(zz, tt):
        return d_dz(lambda a, b: fields(a, b)[1], zz, tt)

    def sigma(zz, tt):
        n, u, T = fields(zz, tt)
        return closures(n, T)[1] * u_z(zz, tt)

    def heat_flux(zz, tt):
        n, u, T = fields(zz, tt)
        _, _, kappa, mu, _, _ = closures(n, T)
        T_z = d_dz(lambda a, b: fields(a, b)[2], zz, tt)
        n_z = d_dz(lambda a, b: fields(a, b)[0], zz, tt)
        return -kappa * T_z - mu * n_z

    n, u, T = fields(z, t)
    p, visc, kappa, mu, diss, side = closures(n, T)
    f_n = -d_dz(lambda a, b: fields(a, b)[0] * fields(a, b)[1], z, t)
    momentum_flux = lambda a, b: (closures(fields(a, b)[0], fields(a, b)[2])[0]
                                  + M * fields(a, b)[0] * fields(a, b)[1] ** 2 - sigma(a, b))
    f_G = -d_dz(momentum_flux, z, t) - M * n * G
    energy_flux = lambda a, b: 1.5 * fields(a, b)[0] * fields(a, b)[2] * fields(a, b)[1] + heat_flux(a, b)
    f_E = -d_dz(energy_flux, z, t) + (sigma(z, t) - p) * u_z(z, t) - diss - side
    return f_n, f_G, f_E


def exact_state(op, t):
    zc, zf = op.grid.centres, op.grid.faces[1:-1]
    n_c, _, T_c = exact(zc, t)[:3]
    n_f, u_f = exact(zf, t)[:2]
    y = np.empty(op.n_state)
    y[op.n_slice] = n_c
    y[op.momentum_slice] = M * n_f * u_f
    y[op.energy_slice] = 1.5 * n_c * T_c
    return y


def source_table(op, t_end, points=201):
    """s(t) as a cubic spline in t through ``points`` exact evaluations (interpolation error ≈ 1e-9)."""
    times = np.linspace(0.0, t_end, points)
    return CubicSpline(times, np.array([source(op, t) for t in times]))


def source(op, t):
    """s = ∂_t y* − F(y*) at the cell centres (n, E) and interior faces (G)."""
    zc, zf = op.grid.centres, op.grid.faces[1:-1]
    n, u, T, n_t, u_t, T_t = exact(zc, t)
    f_n, _, f_E = continuous_rhs(zc, t)
    nf, uf, _, nf_t, uf_t, _ = exact(zf, t)
    _, f_G, _ = continuous_rhs(zf, t)
    s = np.empty(op.n_state)
    s[op.n_slice] = n_t - f_n
    s[op.momentum_slice] = M * (nf_t * uf + nf * uf_t) - f_G
    s[op.energy_slice] = 1.5 * (n_t * T + n * T_t) - f_E
    return s


def field_error(op, y, t):
    """Largest relative error of n, u (against U0) and T."""
    n, u, T = op.fields(y)
    n_x, _, T_x = exact(op.grid.centres, t)[:3]
    u_x = exact(op.grid.faces, t)[1]
    return max(np.abs(n / n_x - 1).max(), np.abs(u - u_x).max() / U0, np.abs(T / T_x - 1).max())


T_END = 0.05


def manufactured_operator(cells):
    return FVOperator(SCENE, MODEL, Grid.uniform(H, cells))


def test_manufactured_solution_converges_second_order_in_space():
    errors = []
    for cells in (12, 24, 48):
        op = manufactured_operator(cells)
        s = source_table(op, T_END)
        sol = solve_ivp(lambda t, y: op.rhs(t, y) + s(t), (0, T_END), exact_state(op, 0.0),
                        method="BDF", jac_sparsity=op.jac_sparsity(), rtol=1e-10,
                        atol=1e-12 * op.state_scale(exact_state(op, 0.0)))
        assert sol.status == 0
        errors.append(field_error(op, sol.y[:, -1], T_END))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8), (errors, orders)


@pytest.mark.parametrize("theta, order, refresh", [(0.5, 2.0, 1), (1.0, 1.0, 1), (1.0, 1.0, 3)])
def test_manufactured_solution_converges_in_time_at_the_scheme_order(theta, order, refresh):
    """Fixed grid; the θ-scheme against a tight BDF solution of the same semi-discrete system.
    With ``refresh`` = 3 (Jacobian reused over 3 steps: a W-method) θ = 1 keeps order 1."""
    op = manufactured_operator(24)
    s = source_table(op, T_END)
    rhs = lambda t, y: op.rhs(t, y) + s(t)
    y0 = exact_state(op, 0.0)
    ref = solve_ivp(rhs, (0, T_END), y0, method="BDF", jac_sparsity=op.jac_sparsity(), rtol=1e-11,
                    atol=1e-13 * op.state_scale(y0)).y[:, -1]
    scale = op.state_scale(y0)
    errors = []
    for steps in (10, 20, 40):
        stepper = LinearlyImplicitStepper(rhs, op.jac_sparsity(), scale, theta=theta, colours=op._fd.colours,
                                          refresh=refresh)
        h, y = T_END / steps, y0.copy()
        for k in range(steps):
            y = stepper.step(k * h, y, h)
        errors.append(np.abs((y - ref) / scale).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - order) < 0.25), (errors, orders)


# --------------------------------------------------------------------------------------
# Runs through hydro.simulate: relaxation to the steady state, run files, resume.
# --------------------------------------------------------------------------------------
hydro_simulate = importlib.import_module("hydro.simulate")   # the module, even if hydro exports the function
from hydro.simulate import simulate  # noqa: E402
from hydro.steady import steady  # noqa: E402
from lfo.core.runfile import RunFile  # noqa: E402

RELAX_MODEL = ContinuumModel(restitution=0.98, wall_restitution=0.98)   # e = 0.93 has no steady state yet


def test_perturbed_steady_state_relaxes_back(tmp_path):
    """A 5% density perturbation of the steady Leidenfrost state decays; mass stays exact."""
    scene = Scene.default()
    st = steady(scene, RELAX_MODEL, grid=Grid.stretched(scene.container.height, 100, 20.0))
    op = st.operator
    y = op.state(st.n * (1 + 0.05 * np.sin(np.pi * op.grid.centres / scene.container.height)), st.T)
    y[op.n_slice] *= op.mass_per_area / op.mass(y)
    path = simulate(scene, tmp_path / "relax.h5", duration=3.0, model=RELAX_MODEL, cells=100,
                    initial=y, progress=False)
    with RunFile(path) as rf:
        z = rf.timeseries("z_cm")
        n_last = rf.snapshot("n")[-1]
        assert rf.complete and rf.route == "hydro" and z.size == 1500
        assert abs(rf.stats["mass_drift"]) < 1e-12
    start, end = abs(op.z_cm(y) - st.z_cm), abs(z[-1] - st.z_cm)
    assert end < 0.15 * start, (start, end)
    assert np.abs(n_last - st.n).max() < 0.2 * np.abs(y[op.n_slice] - st.n).max()


def equilibrium_scene():
    scene = Scene.default().with_values({"container.height": 0.06, "run.sample_rate": 100.0, "run.seed": 5})
    model = ContinuumModel(restitution=1.0, wall_restitution=1.0, side_walls=False, bottom="adiabatic",
                           mu_term=False)
    return scene.with_values({"run.initial_temperature": scene.mass * 9.81 * 0.03}), model


def test_noisy_run_resumes_bit_identically(tmp_path, monkeypatch):
    """Interrupted (Ctrl-C) after its second checkpoint, resumed: the same samples to the last bit."""
    scene, model = equilibrium_scene()
    kwargs = dict(duration=0.4, model=model, cells=16, noise=True, checkpoint_interval=0.1, progress=False)
    full = simulate(scene, tmp_path / "full.h5", **kwargs)
    write = hydro_simulate._Run._write
    calls = []

    def write_then_interrupt(self, *args):
        write(self, *args)
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(hydro_simulate._Run, "_write", write_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        simulate(scene, tmp_path / "cut.h5", **kwargs)
    monkeypatch.setattr(hydro_simulate._Run, "_write", write)
    assert (tmp_path / "cut.h5.part").exists() and not (tmp_path / "cut.h5").exists()
    resumed = simulate(None, tmp_path / "cut.h5", resume=True, progress=False)
    with RunFile(full) as a, RunFile(resumed) as b:
        assert a.timeseries("z_cm").size == 40
        np.testing.assert_array_equal(a.timeseries("z_cm"), b.timeseries("z_cm"))
        np.testing.assert_array_equal(a.snapshot("T"), b.snapshot("T"))
        assert np.std(a.timeseries("z_cm")) > 0.0          # the noise is on


def test_cli_hydro_run_writes_a_run_file_and_rejects_missing_out(tmp_path, capsys):
    from lfo.app.cli import main

    out = tmp_path / "cli.h5"
    assert main(["hydro", "run", "--duration", "0.02", "--cells", "40", "--out", str(out), "--quiet"]) == 0
    with RunFile(out) as rf:
        assert rf.complete and rf.timeseries("z_cm").size == 10 and rf.route == "hydro"
    assert main(["hydro", "run"]) == 2
    assert "--out" in capsys.readouterr().err
    cut = tmp_path / "cut.h5"
    assert main(["hydro", "run", "--duration", "0.02", "--cells", "40", "--out", str(cut), "--quiet", "--noise",
                 "--column-height", "0.03", "--stretch", "1", "--theta", "0.6", "--refresh", "4",
                 "--noise-amplitude", "0.005", "--no-heat-noise"]) == 0
    with RunFile(cut) as rf:
        assert rf.complete and rf.stats["z_cells"][-1] < 0.03
    assert main(["hydro", "run", "--duration", "0.02", "--out", str(tmp_path / "x.h5"), "--column-height", "1"]) == 2
    assert "column_height" in capsys.readouterr().err


# --------------------------------------------------------------------------------------
# Positivity: the bisection of rejected steps.
# --------------------------------------------------------------------------------------
def sp_identity(n):
    import scipy.sparse as sp

    return sp.identity(n, format="csc")


def test_rejected_step_is_bisected_with_the_same_wiener_increment():
    """dy = −y dt + dW-type noise on E, with the first try of a step forced to "fail": its two
    halves must receive Brownian-bridge increments that add up to the rejected one, and the
    result must be the scheme's two half steps with those increments."""
    from hydro.numerics.positive_steps import PositiveSteps

    class Op:                      # a two-component "operator": state (n, E), f = −y + noise on E
        n_slice, energy_slice, momentum_slice = slice(0, 1), slice(1, 2), slice(2, 2)
        grid = type("G", (), {"centres": np.zeros(1), "widths": np.ones(1)})()

        def rhs(self, t, y, extra_stress=None, extra_heat_flux=None):
            out = -y.copy()
            if extra_stress is not None:
                out[1] += extra_stress[0]
            return out

    class Noise:                   # σ̃ and the plate's q̃_w, each 0.1 ξ/√h: ΔN_E = 0.1 √h (ξ0 + ξ1)
        n_sources = 2

        def fluxes(self, y, h, xi):
            return np.array([0.1 * xi[0] / np.sqrt(h)]), np.zeros(0), 0.1 * xi[1] / np.sqrt(h)

    calls = []

    class Stepper(LinearlyImplicitStepper):
        def step(self, t, y, h, noise_increment=None, drive=None):
            calls.append((h, drive - h * (-y)))                 # the noise part of the drive
            out = super().step(t, y, h, drive=drive)
            return -out if len(calls) == 1 else out          # the first try "fails"

    op = Op()
    stepper = Stepper(op.rhs, sp_identity(2), np.ones(2), theta=1.0)
    steps = PositiveSteps(op, stepper, Noise(), np.random.default_rng(3), vacuum_grains=0.0)
    y0 = np.array([1.0, 1.0])
    y = steps.advance(0.0, y0, 0.02)
    (h0, dn0), (h1, dn1), (h2, dn2) = calls
    assert (h1, h2) == (0.01, 0.01) and steps.rejected == 1
    assert dn0[0] == 0.0 and dn0[1] != 0.0
    np.testing.assert_allclose(dn1 + dn2, dn0, rtol=1e-12)     # the same Wiener path
    y_half = (y0 + dn1) / 1.01                                  # implicit Euler on y' = −y
    np.testing.assert_allclose(y, (y_half + dn2) / 1.01, rtol=1e-12)


def test_failure_confined_to_the_near_vacuum_is_repaired_with_the_mass_conserved():
    """A step whose only non-positive cell held < 1e-3 grains: that cell gets its old n, E back
    and the column's mass is restored exactly; a failure in a cell with more grains is bisected."""
    from hydro.numerics.positive_steps import PositiveSteps

    scene = Scene.default().with_values({"container.height": 0.03})
    grid = Grid.uniform(0.03, 8)
    op = FVOperator(scene, ContinuumModel(), grid)
    n = np.full(8, 1e8)
    n[-1] = 1e-3 / (scene.area * grid.widths[-1]) / 10          # 1e-4 grains in the top cell
    y = op.state(n, np.full(8, 1e-6))
    bad = y.copy()
    bad[op.energy_slice.start + 7] = -1e-12                    # E < 0 in the near-vacuum cell
    bad[op.n_slice] *= 1 + 1e-9                                # and some mass error elsewhere
    steps = PositiveSteps(op, None)
    fixed = steps._repair_vacuum(y, bad)
    assert fixed[op.energy_slice][7] == pytest.approx(y[op.energy_slice][7], rel=1e-8)
    assert op.mass(fixed) == pytest.approx(op.mass(bad), rel=1e-15)
    assert steps.repairs == 1
    bad[op.energy_slice.start + 3] = -1.0                      # a cell with many grains: no repair
    assert steps._repair_vacuum(y, bad) is None


def test_time_resolved_plate_puts_f0_and_its_harmonics_into_z_cm(tmp_path):
    """Mild scene: Γ = a0 ω0²/g = 1/2 (the grains never leave a rigid plate), energy from a hot
    wall (T0 = 2000 m (a0 ω0)² ≈ 40 m g d), e = 0.98; the plate frame's gravity
    g − a0 ω0² sin(ω0 t) must show in z_CM as lines at f0 and 2 f0 (the second harmonic from the
    column's nonlinear response) far above the spectrum around them (lfo.analysis.spectrum's line test)."""
    from lfo.analysis import spectrum

    base = Scene.default()
    scene = base.with_values({"driving.amplitude": 0.5 * base.driving.gravity / base.omega0 ** 2})
    model = ContinuumModel(restitution=0.98, wall_restitution=0.98, bottom="thermal", thermal_prefactor=2000.0,
                           plate_motion=True)
    path = simulate(scene, tmp_path / "plate.h5", duration=3.0, model=model, cells=60, method="theta",
                    column_height=0.05, stretch=3.0, refresh=4, progress=False)
    with RunFile(path) as rf:
        z = rf.timeseries("z_cm_plate_frame")[250:]          # 0.5 s transient cut
        assert abs(rf.stats["mass_drift"]) < 1e-13
    fs, f0 = scene.run.sample_rate, scene.driving.frequency
    nperseg = spectrum.segment_length(fs, 1.0)
    sums, count = spectrum.segment_sums(z, fs, nperseg)
    f, psd = spectrum.frequencies(fs, nperseg), sums / count
    for k, contrast in ((1, 1e6), (2, 1e3)):
        c = spectrum.fold(k * f0, fs)
        line = spectrum.Mask("line", k, 0, c, c - 2.0, c + 2.0)
        assert spectrum.line_visible(f, psd, line, ratio=contrast), k
    between = spectrum.Mask("line", 0, 0, 1.5 * f0, 1.5 * f0 - 2.0, 1.5 * f0 + 2.0)
    assert not spectrum.line_visible(f, psd, between, ratio=10.0)     # no line where there is no harmonic
