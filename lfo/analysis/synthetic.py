"""Synthetic z_CM(t) with a known LFO: for validating the analysis (tests, benchmarks, users).

z_CM(t) = z_mean + zeta(t) + sum_k A_k sin(2 pi k f0 t + phi_k) + noise,

zeta the Langevin oscillator sampled exactly (lfo.core.langevin.sample), the drive a sinusoid
with harmonics k = 1, 2, ... of amplitudes A_k (m) and random phases, and white
measurement noise of standard deviation ``noise`` (m) per sample.
"""

from __future__ import annotations

import numpy as np

from lfo.core import langevin


def z_cm(n: int, fs: float, omega_lfo: float, eta: float, v_t2: float, rng: np.random.Generator,
         f0: float = 55.7, drive=(1e-3, 3e-4, 1e-4), noise: float = 3e-4, z_mean: float = 0.03) -> np.ndarray:
    """n samples at fs (Hz) of the signal above; units m, rad/s, 1/s, m^2/s^2."""
    zeta, _ = langevin.sample(n, 1.0 / fs, omega_lfo, eta, v_t2, rng)
    t = np.arange(n) / fs
    phases = rng.uniform(0.0, 2 * np.pi, len(drive))
    for k, (amplitude, phase) in enumerate(zip(drive, phases), start=1):
        zeta += amplitude * np.sin(2 * np.pi * k * f0 * t + phase)
    return z_mean + zeta + noise * rng.standard_normal(n)
