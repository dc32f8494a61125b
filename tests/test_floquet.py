"""Floquet modes of the plate-frame periodic state (linear_stability.floquet).

Independent checks:
- a0 → 0 at fixed f0: the periodic state tends to the fixed-wall steady state and the Floquet
  exponents of the discrete period map to the θ-method's image of the fixed-wall eigenvalues,
  λ_eff = ln R(λh)/h (hydro.numerics.theta_stepper.effective_eigenvalue), λ from the shift-invert eigen-solver
  of linear_stability.modes on the same grid. The exponents are even in a0 (a0 → −a0 is a
  half-period shift of the drive), so the deviation is O(Γ²): at Γ = 0.01 well below 1e-3.
  The z_CM weight of the Arnoldi mode (its residue after the velocity kick) must equal the
  eigen-solver's (left and right eigenvectors there, Ritz vectors here).
- Arnoldi on DΦ against a ring-down (kick, stroboscopic z_CM, matrix-pencil fit): two
  measurements of the same multiplier, on the mild scene and (slow) on the default scene.
- The matrix-pencil fit recovers the exponents of a synthetic sum of damped oscillations.
"""

import numpy as np
import pytest

from hydro.numerics.theta_stepper import effective_eigenvalue
from hydro.dynamics_initial import fixed_wall_model
from hydro.fv_operator import FVOperator
from hydro.model import ContinuumModel
from hydro.plate_frame import PeriodMap, periodic_state, plate_frame_operator
from hydro.run_column import continuum_scene, run_grid
from hydro.steady import steady
from lfo.core.errors import SceneError
from lfo.core.scene import Scene
from linear_stability.floquet import damped_modes, floquet_modes, ring_down
from linear_stability.mode_forces import floquet_response, plate_response
from linear_stability.modes import continuum_modes

BASE = Scene.default()


def mild_case(gamma, cells=40, steps=32, wall_friction=0.0):
    """Γ = a0 ω0²/g at the default f0, a thermal wall at a fixed T0 = 40 m g d, e = 0.98, a 50 mm column
    (kinetic side-wall friction μ_w = ``wall_friction``)."""
    a0 = gamma * BASE.driving.gravity / BASE.omega0 ** 2
    scene = continuum_scene(BASE.with_values({"driving.amplitude": a0}), 0.05)
    T0 = 40.0 * scene.mass * scene.driving.gravity * scene.grains.diameter
    model = ContinuumModel(restitution=0.98, wall_restitution=0.98, bottom="thermal",
                           thermal_prefactor=T0 / (scene.mass * (a0 * scene.omega0) ** 2), plate_motion=True,
                           wall_friction=wall_friction, friction_form="kinetic")
    grid = run_grid(scene, cells, 3.0)
    fixed = fixed_wall_model(model)
    state = steady(scene, fixed, grid=grid)
    period_map = PeriodMap(FVOperator(scene, model, grid), steps)
    return state, continuum_modes(scene, fixed, steady=state), period_map


def test_floquet_lfo_tends_to_the_fixed_wall_mode_as_the_stroke_vanishes():
    state, fixed_modes, period_map = mild_case(0.01)
    periodic = periodic_state(period_map, y0=state.state, max_periods=5, ramp_periods=0, progress=False)
    assert periodic.z_cm_mean == pytest.approx(state.operator.z_cm(state.state), rel=1e-5)
    floquet = floquet_modes(period_map, periodic.state)
    expected = effective_eigenvalue(fixed_modes.lfo.eigenvalue, period_map.h, 1.0)
    assert abs(floquet.lfo.eigenvalue - expected) < 1e-3 * abs(expected)
    assert floquet.lfo.residual < 1e-6
    assert floquet.lfo.zcm_weight == pytest.approx(fixed_modes.lfo.zcm_weight, rel=1e-3)
    ringdown = ring_down(period_map, periodic.state, periods=60)
    assert abs(ringdown.lfo.eigenvalue - floquet.lfo.eigenvalue) < 2e-3 * abs(expected)
    assert ringdown.lfo.zcm_weight == pytest.approx(floquet.lfo.zcm_weight, rel=2e-2)


def test_floquet_forces_tend_to_the_fixed_wall_split_as_the_stroke_vanishes():
    """The band component of the Floquet LFO's plate force (time domain, the period map's steps)
    against the fixed-wall eigenmode's (its eigenvector, mode_forces.plate_response) at Γ = 0.01;
    and Newton's law λ P̂ = Σ F̂ of the band components to O(λ h) of the steps (|λ| h ≈ 0.03)."""
    state, fixed_modes, period_map = mild_case(0.01)
    periodic = periodic_state(period_map, y0=state.state, max_periods=5, ramp_periods=0, progress=False)
    forces = floquet_response(period_map, periodic.state, floquet_modes(period_map, periodic.state).lfo)
    stiffness, rate = plate_response(fixed_modes)
    assert forces.plate[0] == pytest.approx(stiffness, rel=3e-3)
    assert forces.plate[1] == pytest.approx(rate, rel=3e-3)
    assert forces.walls == (0.0, 0.0)
    assert forces.newton_residual < 0.03


def test_floquet_forces_obey_newton_with_wall_friction():
    state, _, period_map = mild_case(0.01, wall_friction=0.05)
    periodic = periodic_state(period_map, y0=state.state, max_periods=5, ramp_periods=0, progress=False)
    forces = floquet_response(period_map, periodic.state, floquet_modes(period_map, periodic.state).lfo)
    assert forces.walls[1] > 0.0                     # the walls damp the LFO
    assert forces.newton_residual < 0.03


def test_matrix_pencil_recovers_damped_oscillations():
    dt = 1.0 / 55.7
    t = np.arange(80) * dt
    lam1, lam2 = complex(-5.0, 2 * np.pi * 9.0), complex(-30.0, 2 * np.pi * 20.0)
    x = 1e-3 * np.exp(lam1.real * t) * np.cos(lam1.imag * t + 0.3) + 2e-4 * np.exp(lam2.real * t) * np.cos(lam2.imag * t)
    exponents, amplitudes = damped_modes(x, dt, 4)
    for lam, amp in ((lam1, 5e-4), (lam2, 1e-4)):
        j = np.argmin(np.abs(exponents - lam))
        assert abs(exponents[j] - lam) < 1e-8 * abs(lam)
        assert abs(amplitudes[j]) == pytest.approx(amp, rel=1e-8)
    with pytest.raises(SceneError, match="order"):
        damped_modes(x, dt, 40)


def default_lfo(cells, steps, column_height, periods):
    """Periodic state of the default scene (main-job closures, time-resolved plate) and its LFO two ways."""
    op = plate_frame_operator(BASE, ContinuumModel.main_job(), cells, column_height, 3.0)
    period_map = PeriodMap(op, steps)
    periodic = periodic_state(period_map, tolerance=1e-8, max_periods=periods, progress=False)
    assert periodic.converged
    return floquet_modes(period_map, periodic.state), ring_down(period_map, periodic.state, periods=60)


def test_default_scene_floquet_lfo_agrees_with_its_ring_down_coarse():
    floquet, ringdown = default_lfo(cells=40, steps=32, column_height=0.04, periods=150)
    lam = floquet.lfo.eigenvalue
    assert floquet.lfo.residual < 1e-4
    assert abs(ringdown.lfo.eigenvalue - lam) < 0.03 * abs(lam)
    assert 0.0 < floquet.lfo.decay_rate and abs(np.exp(lam / BASE.driving.frequency)) < 1.0


@pytest.mark.slow
def test_default_scene_floquet_lfo_agrees_with_its_ring_down_and_is_converged_in_the_step():
    """100 cells, 40 mm column: θ = 1 reaches the periodic state, θ = 1/2 (second order) measures it;
    Arnoldi and ring-down agree, and doubling the steps per period moves f_LFO by < 1 % and τ by < 5 %."""
    op = plate_frame_operator(BASE, ContinuumModel.main_job(), 100, 0.04, 3.0)
    reached = periodic_state(PeriodMap(op, 64), tolerance=1e-8, max_periods=300, progress=False)
    lfo = {}
    for steps in (64, 128):
        period_map = PeriodMap(op, steps, theta=0.5)
        periodic = periodic_state(period_map, y0=reached.state, tolerance=1e-8, max_periods=300, ramp_periods=0,
                                  progress=False)
        assert periodic.converged
        floquet = floquet_modes(period_map, periodic.state)
        ringdown = ring_down(period_map, periodic.state, periods=60)
        assert floquet.lfo.residual < 1e-6
        assert abs(ringdown.lfo.eigenvalue - floquet.lfo.eigenvalue) < 0.01 * abs(floquet.lfo.eigenvalue)
        lfo[steps] = floquet.lfo
    assert lfo[64].frequency == pytest.approx(lfo[128].frequency, rel=0.01)
    assert lfo[64].decay_time == pytest.approx(lfo[128].decay_time, rel=0.05)
