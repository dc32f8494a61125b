"""The Langevin oscillator of the paper's eq. (Langevin), exactly.

    zeta'' = -eta zeta' - omega_lfo^2 zeta + xi(t),   <xi(t) xi(t')> = 2 eta V_T^2 delta(t - t')

zeta = z_CM - <z_CM> (m), omega_lfo the oscillator frequency (rad/s), eta = 2/tau the
damping (1/s), V_T^2 the centre-of-mass velocity variance (m^2/s^2). The relations below
are exact (docs/physics.md §6.1); none uses the small-eta approximation.

PSD conventions (stated in every function that returns a density):

* ``psd_two_sided`` is the paper's S(omega) of eq. (PSD): two-sided, per rad/s, with
  <zeta^2> = integral S(omega) d omega / (2 pi) over -inf..inf.
* ``psd_one_sided_per_hz`` is what Welch's method returns (scipy ``scaling="density"``):
  one-sided, per Hz, <zeta^2> = integral S1(f) df over 0..inf, so S1(f) = 2 S(2 pi f).
* The intensity I_LFO is the maximum of the paper's S(omega), which makes
  I_LFO = 2 V_T^2 / [eta (omega_lfo^2 - eta^2/4)] (paper eq. ILFO) hold exactly.

``sample`` draws the position–velocity Ornstein–Uhlenbeck process at a fixed time step
with its exact discrete-time transition (matrix exponential and Van Loan covariance), not
with Euler steps, so the sampled process has the exact stationary statistics for any dt.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import cholesky, expm
from scipy.signal import lfilter, lfiltic


def psd_two_sided(omega, omega_lfo: float, eta: float, v_t2: float) -> np.ndarray:
    """Paper eq. (PSD): S(omega) = 2 eta V_T^2 / [(omega_lfo^2 - omega^2)^2 + eta^2 omega^2].

    Two-sided density per rad/s (m^2 s), normalised so that <zeta^2> = int S d omega / 2 pi.
    """
    omega = np.asarray(omega, dtype=float)
    return 2.0 * eta * v_t2 / ((omega_lfo**2 - omega**2) ** 2 + (eta * omega) ** 2)


def psd_one_sided_per_hz(f, omega_lfo: float, eta: float, v_t2: float) -> np.ndarray:
    """One-sided density per Hz (m^2/Hz), S1(f) = 2 S(2 pi f); the normalisation of Welch."""
    return 2.0 * psd_two_sided(2.0 * math.pi * np.asarray(f, dtype=float), omega_lfo, eta, v_t2)


def has_peak(omega_lfo: float, eta: float) -> bool:
    """True when S(omega) has its maximum at omega > 0, i.e. omega_lfo^2 > eta^2 / 2."""
    return omega_lfo**2 > 0.5 * eta**2


def peak_angular_frequency(omega_lfo: float, eta: float) -> float:
    """Where S(omega) is maximal: sqrt(omega_lfo^2 - eta^2/2) (rad/s); 0 when over-damped."""
    return math.sqrt(max(omega_lfo**2 - 0.5 * eta**2, 0.0))


def omega_lfo_from_peak(omega_peak: float, eta: float) -> float:
    """Inverse of :func:`peak_angular_frequency`: omega_lfo = sqrt(omega_peak^2 + eta^2/2)."""
    return math.sqrt(omega_peak**2 + 0.5 * eta**2)


def intensity(omega_lfo: float, eta: float, v_t2: float) -> float:
    """I_LFO = max of the paper's S(omega) (two-sided, per rad/s; m^2 s).

    With a peak (omega_lfo^2 > eta^2/2) this is 2 V_T^2 / [eta (omega_lfo^2 - eta^2/4)],
    paper eq. (ILFO) without its small-eta approximation; otherwise S(0).
    """
    return float(psd_two_sided(peak_angular_frequency(omega_lfo, eta), omega_lfo, eta, v_t2))


def v_t2_from_intensity(i_lfo: float, omega_lfo: float, eta: float) -> float:
    """Invert paper eq. (ILFO): V_T^2 = I_LFO eta (omega_lfo^2 - eta^2/4) / 2 (m^2/s^2).

    Valid when S has a peak at omega > 0 (omega_lfo^2 > eta^2/2).
    """
    return 0.5 * i_lfo * eta * (omega_lfo**2 - 0.25 * eta**2)


def variance(omega_lfo: float, v_t2: float) -> float:
    """Stationary position variance <zeta^2> = V_T^2 / omega_lfo^2 (m^2)."""
    return v_t2 / omega_lfo**2


def autocorrelation(t, omega_lfo: float, eta: float) -> np.ndarray:
    """Normalised autocorrelation xi(t) = <zeta(s+t) zeta(s)> / <zeta^2>.

    With sigma = eta/2 and Omega = sqrt(omega_lfo^2 - sigma^2):
    xi(t) = exp(-sigma |t|) [cos(Omega t) + (sigma/Omega) sin(Omega |t|)]; the same
    expression continued to imaginary Omega (cosh, sinh) when over-damped, and
    exp(-sigma |t|)(1 + sigma |t|) at critical damping. Its extrema sit at t = k pi / Omega
    with values (-1)^k exp(-sigma t): they lie exactly on the envelope exp(-t / tau).
    """
    t = np.abs(np.asarray(t, dtype=float))
    sigma = 0.5 * eta
    big_omega = np.sqrt(complex(omega_lfo**2 - sigma**2))
    # sin(Omega t)/Omega written with sinc so that Omega -> 0 is regular
    sin_over_omega = t * np.sinc(big_omega * t / math.pi)
    return np.exp(-sigma * t) * np.real(np.cos(big_omega * t) + sigma * sin_over_omega)


def transition(dt: float, omega_lfo: float, eta: float, v_t2: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact one-step map of the state X = (zeta, zeta') over a time step dt (s).

    dX = A X dt + G dW with A = [[0, 1], [-omega_lfo^2, -eta]] and noise 2 eta V_T^2 on the
    velocity. Returns (Phi, Q): X(t + dt) = Phi X(t) + e, e ~ N(0, Q), Phi = expm(A dt),
    Q = int_0^dt expm(A s) G G^T expm(A s)^T ds by Van Loan's block exponential
    (C. Van Loan, IEEE Trans. Autom. Control 23, 395 (1978)), accurate for any dt.
    """
    a = np.array([[0.0, 1.0], [-omega_lfo**2, -eta]])
    ggt = np.array([[0.0, 0.0], [0.0, 2.0 * eta * v_t2]])
    block = np.zeros((4, 4))
    block[:2, :2] = -a
    block[:2, 2:] = ggt
    block[2:, 2:] = a.T
    e = expm(block * dt)
    phi = e[2:, 2:].T
    q = phi @ e[:2, 2:]
    return phi, 0.5 * (q + q.T)


def stationary_covariance(omega_lfo: float, v_t2: float) -> np.ndarray:
    """Stationary covariance of (zeta, zeta'): diag(V_T^2 / omega_lfo^2, V_T^2)."""
    return np.diag([v_t2 / omega_lfo**2, v_t2])


def sample(n: int, dt: float, omega_lfo: float, eta: float, v_t2: float,
           rng: np.random.Generator, start: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """n exact samples (zeta_k, zeta'_k) at times k dt, k = 0..n-1 (m, m/s).

    The chain X_{k+1} = Phi X_k + e_k uses the exact (Phi, Q) of :func:`transition`; the start
    is drawn from the stationary law unless ``start = (zeta_0, zeta'_0)`` is given. The
    recursion runs in C through the equivalent second-order filter of each component
    (Cayley–Hamilton: X_{k+2} - tr(Phi) X_{k+1} + det(Phi) X_k = e_{k+1} + (Phi - tr(Phi)) e_k).
    """
    if n < 1:
        raise ValueError(f"n = {n}: at least one sample is needed")
    phi, q = transition(dt, omega_lfo, eta, v_t2)
    if start is None:
        start = cholesky(stationary_covariance(omega_lfo, v_t2), lower=True) @ rng.standard_normal(2)
    x0 = np.asarray(start, dtype=float)
    noise = _rows_times(rng.standard_normal((max(n - 1, 0), 2)), _sqrt_psd(q))
    if n == 1:
        return x0[:1].copy(), x0[1:].copy()
    x1 = phi @ x0 + noise[0]
    trace, det = np.trace(phi), np.linalg.det(phi)
    denominator = [1.0, -trace, det]
    forcing = noise[1:] + _rows_times(noise[:-1], phi - trace * np.eye(2))   # row k drives X_{k+2}
    out = []
    for comp in range(2):
        zi = lfiltic([1.0], denominator, y=[x1[comp], x0[comp]])
        rest, _ = lfilter([1.0], denominator, forcing[:, comp], zi=zi)
        out.append(np.concatenate(([x0[comp], x1[comp]], rest)))
    return out[0], out[1]


def _rows_times(x: np.ndarray, m: np.ndarray) -> np.ndarray:
    """x @ m.T for an (n, 2) array, written out: a threaded BLAS is slow on such thin products."""
    return x[:, :1] * m[:, 0] + x[:, 1:] * m[:, 1]


def _sqrt_psd(q: np.ndarray) -> np.ndarray:
    """A matrix L with L L^T = q for a symmetric positive semi-definite 2x2 q."""
    w, v = np.linalg.eigh(q)
    return v * np.sqrt(np.clip(w, 0.0, None))
