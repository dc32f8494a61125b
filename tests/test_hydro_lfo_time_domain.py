"""The time-dependent continuum against the linear modes of the same model on the same grid.

Default scene, main-job model (ε_eff(T), kinetic plate), the column cut at 30 mm with 100
uniform cells (hydro.simulate ``column_height``). The LFO eigenvalue λ = −σ + iΩ comes from
shift-invert ARPACK on the linearised operator (linear_stability.modes); the time-domain
runs integrate the nonlinear equations with the θ-method, which propagates a linear mode
with λ_eff = ln R(λh)/h (hydro.numerics.theta_stepper.effective_eigenvalue) — the number the time domain
must reproduce.

- fast: the ring-down of a 5 % density perturbation (deterministic), fitted by a damped
  cosine plus a slow exponential: frequency and decay rate of λ_eff within 0.2 % and 0.5 %
  (also with the Jacobian reused over 8 steps; the margin: docs/measurements.md §6.1);
- slow: 60 s of the noise-driven run through lfo.analysis.pipeline: f_LFO and τ within 2.5 standard
  errors of the Langevin oscillator with λ_eff.
"""

import numpy as np
import pytest
from scipy.optimize import curve_fit

from hydro.numerics.theta_stepper import effective_eigenvalue
from hydro.grid import Grid
from hydro.run_column import continuum_scene
from hydro.simulate import simulate
from hydro.steady import steady
from lfo.analysis.pipeline import analyze
from lfo.core.result import LFOResult
from lfo.app.routes import NOISE_RUN
from hydro.model import ContinuumModel
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from lfo.analysis.signal_io import read_acquisitions
from linear_stability.modes import continuum_modes

HEIGHT, CELLS, DT = 0.03, 100, 2e-3
SCENE = Scene.default()
MODEL = ContinuumModel.main_job()


@pytest.fixture(scope="module")
def reference():
    """The steady state on the run's grid and its LFO mode."""
    cut = continuum_scene(SCENE, HEIGHT)
    state = steady(cut, MODEL, grid=Grid.stretched(HEIGHT, CELLS, 1.0))
    return state, continuum_modes(cut, MODEL, steady=state).lfo


def run(tmp_path, duration, theta, initial, **kwargs):
    return simulate(SCENE, tmp_path / "run.h5", duration=duration, model=MODEL, cells=CELLS, method="theta",
                    dt=DT, theta=theta, column_height=HEIGHT, stretch=1.0, initial=initial, progress=False,
                    **kwargs)


@pytest.mark.parametrize("theta", [1.0, 0.6])
def test_ring_down_has_the_eigenvalue_the_scheme_gives_the_lfo_mode(reference, tmp_path, theta):
    state, mode = reference
    op = state.operator
    y = op.state(state.n * (1 + 0.05 * np.sin(np.pi * op.grid.centres / HEIGHT)), state.T)
    y[op.n_slice] *= op.mass_per_area / op.mass(y)
    with RunFile(run(tmp_path, 1.5, theta, y)) as rf:
        z = rf.timeseries("z_cm") - state.z_cm
        assert abs(rf.stats["mass_drift"]) < 1e-13
    t = np.arange(1, z.size + 1) / SCENE.run.sample_rate
    keep = t > 0.1
    stepped = effective_eigenvalue(mode.eigenvalue, DT, theta)

    def model(t, a, rate, omega, phase, b, slow):
        return a * np.exp(-rate * t) * np.cos(omega * t + phase) + b * np.exp(-slow * t)

    p, _ = curve_fit(model, t[keep], z[keep], p0=[z[keep][0], -stepped.real, stepped.imag, 0.0, 0.0, 1.0],
                     maxfev=20000)
    assert p[2] == pytest.approx(stepped.imag, rel=2e-3), (p[2] / (2 * np.pi), stepped.imag / (2 * np.pi))
    assert p[1] == pytest.approx(-stepped.real, rel=5e-3), (1 / p[1], -1 / stepped.real)
    if theta == 1.0:   # the check can tell the scheme's damping from the mode's
        assert -stepped.real > 1.3 * mode.decay_rate


@pytest.mark.slow
def test_noise_driven_lfo_through_the_pipeline_matches_the_linear_mode(reference, tmp_path):
    state, mode = reference
    path = run(tmp_path, 60.0, NOISE_RUN["theta"], state.state, noise=True, refresh=NOISE_RUN["refresh"],
               noise_amplitude=NOISE_RUN["noise_amplitude"], heat_noise=NOISE_RUN["heat_noise"],
               snapshot_interval=1.0)
    data = read_acquisitions([path])
    measured = analyze(data.signals, data.fs, data.f0, scene=SCENE, route="hydro")
    stepped = effective_eigenvalue(mode.eigenvalue, DT, NOISE_RUN["theta"])
    expected = LFOResult.from_langevin(abs(stepped), -2 * stepped.real, 0.0, scene=SCENE)
    print(f"f_LFO {measured.f_lfo_hz:.3f} ± {measured.f_lfo_err_hz:.3f} Hz vs {expected.f_lfo_hz:.3f}; "
          f"tau {measured.tau_s:.3f} ± {measured.tau_err_s:.3f} s vs {expected.tau_spectral_s:.3f}")
    assert measured.peak_found
    assert abs(measured.f_lfo_hz - expected.f_lfo_hz) < 2.5 * measured.f_lfo_err_hz
    assert abs(measured.tau_s - expected.tau_spectral_s) < 2.5 * measured.tau_err_s
