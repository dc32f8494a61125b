"""The Langevin oscillator of lfo.core.langevin against exact results.

Independent references: closed forms of the damped oscillator, numerical quadrature of
S(omega), the stationarity identity Q = Sigma - Phi Sigma Phi^T, a plain Python loop of the
Markov chain, and Bartlett's formula for the sampling error of variances and correlations.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from lfo.core import langevin

DT = 1.0 / 500.0
# (omega_lfo, eta): under-damped (the test signal of the analysis), strongly damped, critical, over-damped
REGIMES = [(2 * math.pi * 10.0, 20.0), (30.0, 40.0), (30.0, 60.0), (30.0, 150.0)]
V_T2 = 4e-3


@pytest.mark.parametrize("omega, eta", REGIMES)
@pytest.mark.parametrize("dt", [1e-6, DT, 0.05])
def test_transition_covariance_keeps_the_stationary_law(omega, eta, dt):
    phi, q = langevin.transition(dt, omega, eta, V_T2)
    sigma = langevin.stationary_covariance(omega, V_T2)
    np.testing.assert_allclose(q, sigma - phi @ sigma @ phi.T, rtol=1e-7, atol=1e-12 * np.abs(q).max())
    assert np.all(np.linalg.eigvalsh(q) >= -1e-14 * np.abs(q).max())


def test_transition_matrix_is_the_damped_oscillator_propagator():
    omega, eta = REGIMES[0]
    s, big = eta / 2, math.sqrt(omega**2 - eta**2 / 4)
    c, si, decay = math.cos(big * DT), math.sin(big * DT), math.exp(-s * DT)
    expected = decay * np.array([[c + s / big * si, si / big],
                                 [-omega**2 * si / big, c - s / big * si]])
    phi, _ = langevin.transition(DT, omega, eta, V_T2)
    np.testing.assert_allclose(phi, expected, rtol=1e-12, atol=1e-15)


def test_sample_is_the_markov_chain_step_by_step():
    omega, eta = REGIMES[0]
    start = np.array([1e-3, -0.02])
    zeta, vel = langevin.sample(200, DT, omega, eta, V_T2, np.random.default_rng(7), start=start)
    phi, q = langevin.transition(DT, omega, eta, V_T2)
    # the same draws as the sampler: one (n-1, 2) block of standard normals, shaped by sqrt(Q)
    w, v = np.linalg.eigh(q)
    noise = np.random.default_rng(7).standard_normal((199, 2)) @ (v * np.sqrt(np.clip(w, 0, None))).T
    x, ref = start.copy(), [start.copy()]
    for e in noise:
        x = phi @ x + e
        ref.append(x)
    ref = np.array(ref)
    np.testing.assert_allclose(zeta, ref[:, 0], rtol=0, atol=1e-12 * np.abs(ref[:, 0]).max())
    np.testing.assert_allclose(vel, ref[:, 1], rtol=0, atol=1e-12 * np.abs(ref[:, 1]).max())


def _bartlett_sd(rho: np.ndarray, lag: int, n: int) -> float:
    """Bartlett's large-n standard deviation of the sample autocorrelation at ``lag``."""
    k = np.arange(-len(rho) + lag + 1, len(rho) - lag)

    def r(j):
        return rho[np.abs(j)]

    terms = r(k + lag) ** 2 + r(k - lag) * r(k + lag) + 2 * r(lag) ** 2 * r(k) ** 2 - 4 * r(lag) * r(k) * r(k + lag)
    return math.sqrt(terms.sum() / n)


def _propagated_correlations(omega, eta, lags):
    """Exact normalised auto-correlations of position and velocity from Phi^k Sigma."""
    phi, _ = langevin.transition(DT, omega, eta, V_T2)
    sigma = langevin.stationary_covariance(omega, V_T2)
    m, pos, vel = np.eye(2), [], []
    for _ in range(lags):
        c = m @ sigma
        pos.append(c[0, 0] / sigma[0, 0])
        vel.append(c[1, 1] / sigma[1, 1])
        m = phi @ m
    return np.array(pos), np.array(vel)


@pytest.mark.parametrize("omega, eta", [REGIMES[0], REGIMES[3]])
def test_sampled_variances_and_autocorrelation_are_exact(omega, eta):
    n = 400_000
    zeta, vel = langevin.sample(n, DT, omega, eta, V_T2, np.random.default_rng(11))
    rho, rho_v = _propagated_correlations(omega, eta, 4000)
    # sample variance of a Gaussian process: relative sd sqrt((2/n) sum_k rho(k)^2)
    for series, truth, r in ((zeta, V_T2 / omega**2, rho), (vel, V_T2, rho_v)):
        sd = math.sqrt(2.0 * (2 * np.sum(r**2) - 1.0) / n)
        assert abs(np.mean(series**2) / truth - 1) < 4 * sd
    zc = zeta - zeta.mean()
    spectrum = np.fft.rfft(zc, 2 * n)
    acov = np.fft.irfft(np.abs(spectrum) ** 2)[:200] / np.arange(n, n - 200, -1)
    for lag in (5, 25, 50, 100):
        assert abs(acov[lag] / acov[0] - rho[lag]) < 4 * _bartlett_sd(rho, lag, n), lag


@pytest.mark.parametrize("omega, eta", REGIMES)
def test_autocorrelation_is_the_propagated_covariance(omega, eta):
    expected, _ = _propagated_correlations(omega, eta, 300)
    np.testing.assert_allclose(langevin.autocorrelation(np.arange(300) * DT, omega, eta), expected,
                               rtol=1e-9, atol=1e-12)


def test_autocorrelation_extrema_lie_on_the_envelope():
    omega, eta = REGIMES[0]
    big = math.sqrt(omega**2 - eta**2 / 4)
    t = np.arange(1, 8) * math.pi / big
    np.testing.assert_allclose(langevin.autocorrelation(t, omega, eta),
                               (-1.0) ** np.arange(1, 8) * np.exp(-eta / 2 * t), rtol=1e-12)
    # and they are extrema: the derivative vanishes there
    h = 1e-7
    slope = (langevin.autocorrelation(t + h, omega, eta) - langevin.autocorrelation(t - h, omega, eta)) / (2 * h)
    assert np.all(np.abs(slope) < 1e-6)


@pytest.mark.parametrize("omega, eta", REGIMES)
def test_psd_integrates_to_the_variance(omega, eta):
    options = {"limit": 400, "epsabs": 0, "epsrel": 1e-11}
    two_sided, _ = quad(lambda w: langevin.psd_two_sided(w, omega, eta, V_T2), -np.inf, np.inf, **options)
    one_sided, _ = quad(lambda f: langevin.psd_one_sided_per_hz(f, omega, eta, V_T2), 0, np.inf, **options)
    assert two_sided / (2 * math.pi) == pytest.approx(V_T2 / omega**2, rel=1e-8)
    assert one_sided == pytest.approx(V_T2 / omega**2, rel=1e-8)
    assert langevin.variance(omega, V_T2) == pytest.approx(V_T2 / omega**2, rel=1e-15)


def test_intensity_is_the_maximum_of_the_paper_spectrum():
    omega, eta = REGIMES[0]
    w = np.linspace(0, 3 * omega, 2_000_001)
    s = langevin.psd_two_sided(w, omega, eta, V_T2)
    i_lfo = langevin.intensity(omega, eta, V_T2)
    assert i_lfo == pytest.approx(s.max(), rel=1e-9)
    assert i_lfo == pytest.approx(2 * V_T2 / (eta * (omega**2 - eta**2 / 4)), rel=1e-12)
    assert langevin.peak_angular_frequency(omega, eta) == pytest.approx(w[np.argmax(s)], abs=2 * w[1])
    assert langevin.v_t2_from_intensity(i_lfo, omega, eta) == pytest.approx(V_T2, rel=1e-12)
    w_peak = langevin.peak_angular_frequency(omega, eta)
    assert langevin.omega_lfo_from_peak(w_peak, eta) == pytest.approx(omega, rel=1e-12)
    # the Welch (one-sided, per Hz) value at the peak is twice I_LFO
    assert langevin.psd_one_sided_per_hz(w_peak / (2 * math.pi), omega, eta, V_T2) == pytest.approx(2 * i_lfo)


def test_overdamped_spectrum_has_no_peak():
    omega, eta = REGIMES[3]
    assert not langevin.has_peak(omega, eta)
    assert langevin.peak_angular_frequency(omega, eta) == 0.0
    assert langevin.intensity(omega, eta, V_T2) == pytest.approx(2 * eta * V_T2 / omega**4)
    assert langevin.has_peak(*REGIMES[0])
