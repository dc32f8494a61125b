"""The plate's and the side walls' forces against the column's motion: the particles' fit
(particles.force_response) recovers known laws from exact synthetic signals and closes Newton's law
on a particle run; the continuum's wall friction rate (hydro.wall_friction) is what its momentum
equation does to a slow rigid motion, and its plate response (linear_stability.mode_forces) closes
Newton's law for the LFO mode."""

import dataclasses

import numpy as np
import pytest

from hydro.fv_operator import FVOperator
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.steady import steady
from hydro.wall_friction import friction_rate_per_mu
from lfo.core import langevin
from lfo.core.errors import AnalysisError, RunFileError
from lfo.core.scene import Scene
from linear_stability.mode_forces import plate_response
from linear_stability.modes import continuum_modes
from particles.force_response import force_response, run_force_response


MASS = 1.24e-3
"""kg; about the default column's N m."""


def synthetic_series(gamma, k, fs=500.0, seconds=200.0, seed=3):
    """Column momentum P = M ζ' and height z = ζ of an exact Langevin oscillator (10 Hz); wall force
    −γ P − k ζ and plate force −(M ω² + k) ζ (a spring), each with white noise and a drive line, their
    impulses the running integrals."""
    rng = np.random.default_rng(seed)
    n, omega = int(seconds * fs), 2 * np.pi * 10.0
    zeta, zeta_dot = langevin.sample(n, 1.0 / fs, omega, 8.0, 5e-4, rng)
    t = np.arange(n) / fs
    series = {"momentum_z": MASS * zeta_dot, "z_cm": 0.01 + zeta}
    for name, force in (("wall_impulse_z", -gamma * MASS * zeta_dot - k * zeta),
                        ("plate_impulse_z", -(MASS * omega ** 2 - k) * zeta)):
        force = force + 0.3 * np.std(force) * rng.standard_normal(n) + 1e-3 * np.sin(2 * np.pi * 55.7 * t)
        series[name] = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) / fs)])
    return series, fs


def test_fit_recovers_known_rates_and_stiffnesses():
    omega2 = (2 * np.pi * 10.0) ** 2
    series, fs = synthetic_series(gamma=20.0, k=-0.8)
    r = force_response(series, fs, MASS, transient=1.0)
    walls, plate = r.walls, r.plate
    assert walls.rate == pytest.approx(20.0, abs=4 * walls.rate_err + 0.3)
    assert walls.stiffness == pytest.approx(-0.8, abs=4 * walls.stiffness_err + 0.02)
    assert plate.stiffness / MASS == pytest.approx(omega2 + 0.8 / MASS, rel=0.02)
    assert abs(plate.rate) < 4 * plate.rate_err + 0.3
    assert 0.0 < walls.rate_err < 1.0 and walls.r2 > 0.8 and plate.r2 > 0.8
    none = force_response(synthetic_series(gamma=0.0, k=0.0)[0], fs, MASS, transient=1.0).walls  # noise only
    assert abs(none.rate) < 4 * none.rate_err + 0.3 and none.r2 < 0.05


def test_fit_refuses_a_bad_band_or_a_short_run():
    series, fs = synthetic_series(gamma=20.0, k=0.0, seconds=10.0)
    with pytest.raises(AnalysisError, match="band"):
        force_response(series, fs, MASS, transient=0.0, band=(30.0, 2.0))
    with pytest.raises(AnalysisError, match="too short"):
        force_response(series, fs, MASS, transient=7.0)


def test_newtons_law_closes_on_a_particle_run(tmp_path):
    """dP/dt = F_plate + F_walls − M g (no lid contact): in a stationary run ⟨P dP/dt⟩ → 0, so the net
    rates add up to zero within the run's drift (P² changes over the run by about ⟨P²⟩ in 1/T)."""
    from particles.simulate import simulate

    scene = Scene.default().with_values({"grains.layers": 4, "run.transient": 1.0})
    r = run_force_response(simulate(scene, out=tmp_path / "c.h5", duration=9.0, progress=False))
    assert r.walls.rate > 3 * r.walls.rate_err                 # the walls' friction damps the motion
    assert r.plate.stiffness > 0.0                             # the gas below is a spring
    assert abs(r.plate.rate + r.walls.rate) < 2.0 / r.duration_s + 3 * (r.plate.rate_err + r.walls.rate_err)


def test_continuum_plate_response_closes_newtons_law_for_the_mode():
    """M λ² δz = F_plate + F_walls for the LFO mode: without wall friction k_plate/M = |λ|² and
    γ_plate = −2 Re λ; with it γ_plate + γ_walls = −2 Re λ (the lid and the vacuum carry nothing),
    to the 3 % by which the mode's u(z) is not the rigid motion that γ_walls is defined on. That 3 % is
    the non-rigidity of the main-job model's mode under the floor law r_min = 0.5, the scene this
    check is made on; under the cited law the mode is further from rigid (4.1 %)."""
    scene = Scene.default().with_values({"contacts.particle.restitution": "power-floor-0.5",
                                         "contacts.wall.restitution": "power-floor-0.5"})
    model = ContinuumModel.main_job()
    k, gamma = plate_response(continuum_modes(scene, model, cells=400))
    lam = continuum_modes(scene, model, cells=400).lfo.eigenvalue
    assert k == pytest.approx(abs(lam) ** 2, rel=2e-3) and gamma == pytest.approx(-2 * lam.real, rel=1e-2)
    walled = dataclasses.replace(model, wall_friction=0.03, friction_form="kinetic")
    cm = continuum_modes(scene, walled, cells=400)
    k_w, gamma_w = plate_response(cm)
    rate = 0.03 * friction_rate_per_mu(cm.steady.operator, cm.steady.state)
    assert gamma_w + rate == pytest.approx(-2 * cm.lfo.eigenvalue.real, rel=3e-2)
    assert k_w == pytest.approx(k, rel=2e-2)                   # friction damps; it hardly moves the spring


def test_continuum_rate_is_what_the_momentum_equation_does_to_a_slow_rigid_motion():
    """Uniform u on every interior face: the difference of the momentum rows with and without
    kinetic friction, summed over the face spacings, is −γ_w (Σ h m n_f) u to O(u²)."""
    scene = Scene.default()
    model = ContinuumModel.main_job()
    state = steady(scene, model)
    mu, u = 0.05, 1e-6
    for form in ("kinetic", "regularised"):
        ops = [FVOperator(scene, dataclasses.replace(model, wall_friction=w, friction_form=form),
                          state.operator.grid) for w in (0.0, mu)]
        n = state.n
        y = ops[0].state(n, state.T, np.full(n.size - 1, u))
        h = ops[0].grid.spacings
        momentum = np.dot(h, scene.mass * ops[0].grid.to_faces(n)) * u
        rows = [op.rhs(0.0, y)[op.momentum_slice] for op in ops]
        force = np.dot(h, rows[1] - rows[0])
        assert force == pytest.approx(-mu * friction_rate_per_mu(ops[1], y) * momentum, rel=1e-5), form
    periodic = scene.with_values({"container.lateral": "periodic"})
    op = FVOperator(periodic, ContinuumModel(), Grid.stretched(0.15, 50, 20.0))
    assert friction_rate_per_mu(op, op.state(np.full(50, 1e8), np.full(50, 1e-7))) == 0.0


def test_a_run_without_side_walls_is_refused(tmp_path):
    from particles.simulate import simulate

    scene = Scene.default().with_values({"container.lateral": "periodic", "grains.layers": 2})
    path = simulate(scene, out=tmp_path / "p.h5", duration=0.2, progress=False)
    with pytest.raises(RunFileError, match="side walls"):
        run_force_response(path)


@pytest.mark.parametrize("form", ["kinetic", "regularised"])
def test_plate_frame_rate_is_the_slope_at_the_walls_slip(form):
    """In the plate frame the gas slips past the walls (at rest in the lab) at u + dz0/dt: a slow
    rigid δu changes the summed momentum rows by −μ_w γ_w(t)/μ_w M δu, with the slope of the
    friction law at that slip — smaller than at rest, where the law saturates."""
    from hydro.plate_frame import plate_frame_operator

    scene, mu, du = Scene.default(), 0.05, 1e-6
    model = ContinuumModel.main_job()
    ops = [plate_frame_operator(scene, dataclasses.replace(model, wall_friction=w, friction_form=form), 40, 0.04, 3.0)
           for w in (0.0, mu)]
    grid = ops[0].grid
    n = 1e8 * np.exp(-grid.centres / 0.005) + 1e3
    T = np.full(n.size, 10 * scene.mass * 9.81 * scene.grains.diameter)
    t = 0.3 / scene.driving.frequency
    y0, y1 = (ops[1].state(n, T, np.full(n.size - 1, u)) for u in (0.0, du))
    force = np.dot(grid.spacings, (ops[1].rhs(t, y1) - ops[0].rhs(t, y1) - ops[1].rhs(t, y0) + ops[0].rhs(t, y0))
                   [ops[0].momentum_slice])
    momentum = np.dot(grid.spacings, scene.mass * grid.to_faces(n)) * du
    rate = friction_rate_per_mu(ops[1], y0, t)
    assert force == pytest.approx(-mu * rate * momentum, rel=1e-4)
    assert rate < friction_rate_per_mu(ops[1], y0, 0.25 / scene.driving.frequency)   # cos = 0: no slip
