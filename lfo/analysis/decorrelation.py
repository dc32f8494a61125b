"""Decorrelation time tau of the LFO from the autocorrelation of z_CM (paper §III.C).

The paper low-pass filters z_CM at f_c = f_LFO + (f0 - f_LFO)/2, computes
xi(t0) = <z(t + t0) z(t)>_t / <z^2>_t of the filtered signal, and fits the successive maxima
with exp(-t0 / tau). Here:

* the filter is a Butterworth low-pass of order 8 run forwards and backwards
  (``scipy.signal.sosfiltfilt``): zero phase, amplitude gain 1 / (1 + (f / f_c)^16), i.e.
  -6 dB at f_c, 1 - 6e-4 at f_c / 1.6 and 2e-4 at the drive of the default scene;
* xi is estimated within blocks (the unbiased lag products sum_i z_i z_(i+k) / (n - k)
  pooled over blocks), so leave-one-block-out replicates are free;
* the envelope is sampled at the maxima *and* minima: for the Langevin oscillator the
  extrema of xi sit at t_k = k pi / Omega with xi(t_k) = (-1)^k exp(-t_k / tau), exactly
  (lfo.core.langevin.autocorrelation), so |xi| at every extremum lies on the same envelope;
* the fit is the paper's y = exp(-t0 / tau) through xi(0) = 1, with the autocovariance
  first cleared of white measurement noise: the filtered noise (floor = the white level of
  the spectrum fit, one-sided m^2/Hz) adds floor * int |H|^4 cos(2 pi f t0) df, which is
  subtracted. Left in, it would raise C(0) only, lower xi at every t0 > 0 by a common
  factor and bias tau low (docs/measurements.md §5.1). A free amplitude
  would absorb this too but nearly doubles the scatter of tau;
* extrema are used while they decrease and stay above 3 sigma_xi, sigma_xi^2 =
  sum_(k = -inf..inf) xi(k)^2 / n (Bartlett's large-lag variance of an estimated autocorrelation); each
  is weighted by its own Bartlett variance, which grows from 0 at t0 = 0 to sigma_xi^2
  (weights a^2 alone give tau a larger scatter: docs/measurements.md §5.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.signal import butter, sosfiltfilt, sosfreqz

FILTER_ORDER = 8


@lru_cache(maxsize=8)
def lowpass_sos(fs: float, f_c: float) -> np.ndarray:
    """Second-order sections of the Butterworth low-pass of order FILTER_ORDER at f_c (Hz)."""
    return butter(FILTER_ORDER, f_c, btype="low", fs=fs, output="sos")


def lowpass(x: np.ndarray, fs: float, f_c: float) -> np.ndarray:
    """Zero-phase Butterworth low-pass of order FILTER_ORDER at f_c (Hz), forwards and backwards."""
    return sosfiltfilt(lowpass_sos(fs, f_c), x)


def lag_product_sums(x: np.ndarray, max_lag: int) -> np.ndarray:
    """sum_i x_i x_(i+k) for k = 0..max_lag within one block (FFT, zero-padded)."""
    n = len(x)
    nfft = 1 << math.ceil(math.log2(n + max_lag + 1))
    spec = np.fft.rfft(x, nfft)
    return np.fft.irfft(spec * np.conj(spec), nfft)[: max_lag + 1]


def white_noise_autocovariance(floor: float, fs: float, f_c: float, max_lag: int) -> np.ndarray:
    """Autocovariance (m^2), lags 0..max_lag, of white noise of one-sided density floor (m^2/Hz)
    after the low-pass: r(k) = int_0^(fs/2) floor |H(f)|^4 cos(2 pi f k / fs) df, H the digital
    Butterworth filter (squared twice: it runs forwards and backwards).
    """
    sos = lowpass_sos(fs, f_c)
    m = 1 << max(16, math.ceil(math.log2(4 * (max_lag + 1))))
    _, h = sosfreqz(sos, worN=np.linspace(0.0, fs / 2, m // 2 + 1), fs=fs)
    return 0.5 * floor * fs * np.fft.irfft(np.abs(h) ** 4, m)[: max_lag + 1]


def pooled_xi(sums: np.ndarray, counts: np.ndarray, white: np.ndarray | None = None) -> np.ndarray:
    """xi(k) = [C(k) - w(k)] / [C(0) - w(0)], C(k) = sum of block lag sums / sum of pair counts.

    w is the autocovariance of the filtered white measurement noise (or None for none).
    """
    c = sums.sum(axis=0) / counts.sum(axis=0)
    if white is not None:
        c = c - white
    return c / c[0]


def xi_noise(xi: np.ndarray, n_samples: int) -> float:
    """Bartlett's large-lag standard deviation of an estimated autocorrelation (dimensionless)."""
    return math.sqrt((2.0 * np.sum(xi**2) - 1.0) / n_samples)


def extrema(xi: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values of the local maxima and minima of xi after its first zero crossing,
    parabola-refined (the first is the minimum near half an LFO period)."""
    negative = np.flatnonzero(xi < 0)
    if negative.size == 0:
        return np.empty(0), np.empty(0)
    d = np.diff(xi)
    k = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:])) + 1
    k = k[(k >= negative[0]) & (k < len(xi) - 1)]
    y0, y1, y2 = xi[k - 1], xi[k], xi[k + 1]
    denom = y0 - 2 * y1 + y2
    shift = np.where(denom != 0, 0.5 * (y0 - y2) / np.where(denom != 0, denom, 1.0), 0.0)
    shift = np.clip(shift, -0.5, 0.5)
    return (k + shift) * dt, y1 - 0.25 * (y0 - y2) * shift


def envelope_points(t: np.ndarray, values: np.ndarray, threshold: float) -> int:
    """How many leading extrema to fit: while |xi| decreases and stays above threshold."""
    a = np.abs(values)
    n = 0
    while n < len(a) and a[n] > threshold and (n == 0 or a[n] < a[n - 1]):
        n += 1
    return n


def xi_variance(xi: np.ndarray, lags: np.ndarray, n_samples: int) -> np.ndarray:
    """Bartlett's variance of an estimated autocorrelation at integer ``lags`` (M. S. Bartlett,
    J. R. Stat. Soc. Suppl. 8, 27 (1946)): (1/n) sum_k [rho(k+h)^2 + rho(k-h) rho(k+h)
    + 2 rho(h)^2 rho(k)^2 - 4 rho(h) rho(k) rho(k+h)], with xi for rho (0 beyond its last lag)."""
    m = len(xi)
    k = np.arange(-m + 1, m)

    def rho(j):
        j = np.abs(j)
        return np.where(j < m, xi[np.minimum(j, m - 1)], 0.0)

    out = []
    for h in lags:
        r_h = xi[h]
        out.append(np.sum(rho(k + h) ** 2 + rho(k - h) * rho(k + h) + 2 * r_h**2 * rho(k) ** 2
                          - 4 * r_h * rho(k) * rho(k + h)) / n_samples)
    return np.array(out)


def fit_decay_time(t: np.ndarray, a: np.ndarray, var: np.ndarray) -> float:
    """Fit a = exp(-t / tau) (through 1 at t = 0) by weighted log least squares; tau (s).

    ``var`` is the variance of each |xi| estimate; ln a then has variance var / a^2, so
    the weights are a^2 / var: tau = -sum(w t^2) / sum(w t ln a).
    """
    w = a**2 / var
    return float(-np.sum(w * t**2) / np.sum(w * t * np.log(a)))


@dataclass(frozen=True)
class DecayFit:
    """The exponential envelope of xi(t0): tau (s) and the extrema used."""

    tau: float | None
    t_extrema: np.ndarray
    xi_extrema: np.ndarray
    n_used: int
    noise: float
    reason: str | None


def fit_decay(xi: np.ndarray, dt: float, n_samples: int, n_use: int | None = None) -> DecayFit:
    """tau from the envelope of xi's extrema; ``n_use`` fixes the number of extrema (replicates).

    Without ``n_use`` the extrema are taken while they decrease and exceed 3 sigma_xi. With
    none, tau is None and ``reason`` says why; so it is when the extrema do not decay.
    """
    t, v = extrema(xi, dt)
    noise = xi_noise(xi, n_samples)
    n = envelope_points(t, v, 3.0 * noise) if n_use is None else min(n_use, len(t))
    if n < 1:
        return DecayFit(None, t, v, n, noise,
                        f"xi(t0) has no extremum above its noise level 3 x {noise:.2g}")
    a = np.abs(v[:n])
    if np.any(a >= 1.0):
        return DecayFit(None, t, v, n, noise, "the extrema of xi(t0) do not decay")
    var = xi_variance(xi, np.rint(t[:n] / dt).astype(int), n_samples)
    return DecayFit(fit_decay_time(t[:n], a, var), t, v, n, noise, None)
