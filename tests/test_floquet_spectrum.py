"""The moving plate's predicted z_CM spectrum (linear_stability.floquet_spectrum).

Independent checks:
- the stroboscopic spectrum of x_{k+1} = M x_k + w_k integrates to the stationary variance cᵀ P c of
  the discrete Lyapunov equation P = M P Mᵀ + W (scipy's solver);
- the linearised period map's multipliers (products of the steps' (I − h J)⁻¹) against the Arnoldi
  multipliers of the nonlinear map (linear_stability.floquet) on the mild scene of tests/test_floquet.py,
  where the state is nearly steady and the neglected change of J with δy multiplies f(y*) ≈ 0.
"""

import numpy as np
import pytest
import scipy.linalg

from hydro.plate_frame import periodic_state
from linear_stability.floquet import floquet_modes
from linear_stability.floquet_spectrum import PeriodResponse, floquet_spectrum, strobe_psd
from test_floquet import mild_case


def test_strobe_psd_integrates_to_the_discrete_lyapunov_variance():
    rng = np.random.default_rng(3)
    Q = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    M = Q @ np.diag([0.9, -0.5, 0.3]) @ Q.T + 0.2 * np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 0]])
    B = rng.standard_normal((3, 2))
    W = B @ B.T
    c = rng.standard_normal(3)
    f0 = 50.0
    response = PeriodResponse(monodromy=M, noise=W, period=1.0 / f0)
    omega = np.linspace(1e-6, np.pi * f0, 40001)
    variance = 2.0 * np.trapezoid(strobe_psd(response, c, omega), omega) / (2.0 * np.pi)
    P = scipy.linalg.solve_discrete_lyapunov(M, W)
    assert variance == pytest.approx(c @ P @ c, rel=1e-4)


def test_linearised_period_map_has_the_arnoldi_multipliers():
    state, _, period_map = mild_case(0.01)
    periodic = periodic_state(period_map, y0=state.state, max_periods=5, ramp_periods=0, progress=False)
    floquet = floquet_modes(period_map, periodic.state)
    spectrum = floquet_spectrum(period_map, periodic.state, floquet.lfo, points=21)
    assert abs(spectrum.lfo_multiplier - floquet.lfo_multiplier) < 1e-3 * abs(floquet.lfo_multiplier)
    assert spectrum.I_lfo > 0.0 and abs(spectrum.f_lfo - floquet.lfo.psd_peak_frequency) < 0.1 * floquet.lfo.frequency
