"""The noise-driven z_CM spectrum of the linear modes.

Checks, each against an independent computation:
- grid convergence of I_LFO and V_T² with the plate's collision shot noise (and the divergence,
  ∝ the number of cells, of the old Landau–Lifshitz stress at the plate, which this guards);
- Var z_CM from the Lyapunov equation = (1/π) ∫₀^∞ S(ω) dω, the frequency-domain solves
  integrated by quadrature (the paper's two-sided normalisation);
- the Lyapunov variance against a time-domain run of the linearised column driven by the
  time-domain increments of hydro.noise (the θ = 1/2 scheme keeps the exact stationary
  covariance of a linear system for any step).

Scene: main-job model (ε_eff(T) of the scene's contact laws, kinetic plate), d = 0.5 mm,
F = 4, a0 = 4 mm, S_d = 100 (N = 400 grains), which has a steady state on 100 cells.
"""

import numpy as np
import pytest
from scipy.integrate import quad

from hydro.numerics.theta_stepper import LinearlyImplicitStepper
from hydro.noise import LandauLifshitzNoise
from hydro.model import ContinuumModel
from linear_stability.modes import continuum_modes
from linear_stability.noise_covariance import fv_noise_covariance
from linear_stability.spectrum import predict_spectrum, zcm_psd, zcm_variance
from lfo.core.overrides import apply_overrides
from lfo.core.scene import Scene

POINT = {"grains.diameter": 0.5e-3, "grains.layers": 4, "driving.amplitude": 4e-3, "driving.S_d": 100.0}


@pytest.fixture(scope="module")
def modes():
    scene = apply_overrides(Scene.default(), POINT)
    return {cells: continuum_modes(scene, ContinuumModel.main_job(), cells=cells) for cells in (100, 200, 400)}


def predicted(cm, **options):
    spec = predict_spectrum(cm.linearisation.system, fv_noise_covariance(cm.linearisation, **options), cm.lfo)
    return spec.I_lfo, spec.V_T2


def test_intensity_converges_under_refinement(modes):
    """With the plate's shot noise I_LFO converges at first order in the cells (successive changes
    below 1.5 % and shrinking); with the Landau–Lifshitz stress at the plate (``plate_noise =
    "stress"``) it doubles with every doubling of the cells. The figures on this scene:
    docs/measurements.md §4.7."""
    values = np.array([predicted(modes[c]) for c in (100, 200, 400)])
    for column in values.T:                       # I_LFO, then V_T²
        change = np.abs(np.diff(column)) / column[1:]
        assert change[1] < 0.015 and change[0] / change[1] > 1.2, column
    old = np.array([predicted(modes[c], plate_noise="stress")[0] for c in (100, 200, 400)])
    assert np.all(old[1:] / old[:-1] > 1.8), old  # the stress at the plate: I_LFO ∝ cells


def test_lyapunov_variance_equals_the_integrated_spectrum(modes):
    cm = modes[100]
    system = cm.linearisation.system
    Q = fv_noise_covariance(cm.linearisation)
    w_lfo = cm.lfo.omega_lfo

    def S(w):
        return zcm_psd(system, Q, np.array([w]))[0]

    inner = quad(S, 0.0, 20 * w_lfo, points=[cm.lfo.angular_frequency], limit=400, epsrel=1e-9)[0]
    outer = quad(S, 20 * w_lfo, np.inf, limit=400, epsrel=1e-9)[0]
    assert (inner + outer) / np.pi == pytest.approx(zcm_variance(system, Q), rel=1e-4)


def linear_run_variance(cm, duration, h=0.01, seed=3):
    """Var z_CM of dx = A x dt + (reduced hydro.noise increments), θ = 1/2, after 2 s; and its block error."""
    lin = cm.linearisation
    A = lin.system.A.tocsc()
    noise = LandauLifshitzNoise(lin.op, np.random.default_rng(seed), min_grains=0.0)
    stepper = LinearlyImplicitStepper(lambda t, x: A @ x, A != 0, np.ones(A.shape[0]), theta=0.5,
                                      refresh=10**9)
    x = np.zeros(A.shape[0])
    steps = int(round(duration / h))
    z = np.empty(steps)
    for k in range(steps):
        dn = noise.increment(0.0, lin.y0, h) / lin.scale
        x = stepper.step(k * h, x, h, lin.reduce_forcing(dn[:, None])[:, 0])
        z[k] = lin.system.zcm @ x
    z = z[int(2.0 / h):]
    blocks = np.array([np.mean(b**2) for b in np.array_split(z, 10)])
    return np.mean(z**2), blocks.std(ddof=1) / np.sqrt(blocks.size)


def test_time_domain_variance_matches_lyapunov_fast(modes):
    """40 s of the linearised column (τ_LFO = 0.17 s): within 3 block errors and 25 %."""
    cm = modes[100]
    expected = zcm_variance(cm.linearisation.system, fv_noise_covariance(cm.linearisation))
    var, err = linear_run_variance(cm, 40.0)
    assert abs(var - expected) < max(3 * err, 0.05 * expected) and abs(var / expected - 1) < 0.25, (var / expected, err / expected)


@pytest.mark.slow
def test_time_domain_variance_matches_lyapunov_within_five_percent(modes):
    cm = modes[100]
    expected = zcm_variance(cm.linearisation.system, fv_noise_covariance(cm.linearisation))
    var, err = linear_run_variance(cm, 1000.0)
    assert var == pytest.approx(expected, rel=0.05), (var / expected, err / expected)
