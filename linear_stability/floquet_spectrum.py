"""The z_CM spectrum of the time-resolved plate's periodic state under its noise (no noisy time stepping).

The fixed plate's prediction (:mod:`linear_stability.spectrum`) solves the linear response of a steady
state. With the moving plate (:mod:`hydro.plate_frame`) the base state y* is periodic, and the linear
response is that of the period map. Along the periodic orbit, step j of the θ-scheme (step h, rhs
Jacobian J_j at (t_j, y_j), noise increment √h B_j ξ_j of :mod:`hydro.noise`) maps a perturbation and
the step's noise as

    δy_{j+1} = A_j δy_j + L_j √h B_j ξ_j,   L_j = (I − θ h J_j)⁻¹,   A_j = L_j (I + (1 − θ) h J_j),

(the linearised step, to first order in h: the change of J_j with δy is neglected). Over one period,
at drive phase 0,

    x_{k+1} = M x_k + w_k,   M = A_{s−1} ⋯ A_0,   Cov w = W = Σ_j Φ_j h L_j B_j B_jᵀ L_jᵀ Φ_jᵀ,

Φ_j = A_{s−1} ⋯ A_{j+1} (s steps per period), so W comes from the recursion W ← A_j W A_jᵀ +
h L_j B_j B_jᵀ L_jᵀ over one period from W = 0. M is the monodromy matrix (its eigenvalues, the Floquet
multipliers, are checked against :func:`linear_stability.floquet.floquet_modes`' Arnoldi on the
nonlinear map), and the stroboscopic z_CM, z_k = cᵀ x_k (sampled at Δ = 1/f0), has the spectrum
(two-sided, per rad/s, Var z = ∫_{|ω|<π f0} S dω / 2π)

    S(ω) = Δ cᵀ (e^{iωΔ} − M)⁻¹ W (e^{iωΔ} − M)⁻ᴴ c.

Near the LFO (f_LFO < f0/2) this is the continuous z_CM's spectrum up to the aliased tails of the
peak. I_LFO is its peak value and V_T² follows from I_LFO by the paper's eq. (12) with the LFO's η and
ω_LFO, as for the fixed plate (:func:`linear_stability.spectrum.predict_spectrum`). The noise is
that of :func:`linear_stability.noise_covariance.fv_noise_covariance`: Landau–Lifshitz stress and heat
flux in the gas without a taper, the shot noise of the grain–plate collisions at the plate (the
plate frame's inelastic wall at rest, taken at each step's state).

Cost: s rhs Jacobians (one period of steps) and dense products of the state size (3 × cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import minimize_scalar

from hydro.noise import LandauLifshitzNoise
from lfo.core.errors import SceneError, SolverError
from lfo.core.langevin import v_t2_from_intensity
from linear_stability.fv_linearised import zcm_functional

NEUTRAL = 1e-4
"""A multiplier within this of 1 is the conserved mass's (the noise does not excite it); one of modulus
above 1 + NEUTRAL means no stationary spectrum."""


@dataclass(frozen=True)
class PeriodResponse:
    """The linearised period map with its noise: M, W (state units; W in state units² per period)."""

    monodromy: np.ndarray
    noise: np.ndarray
    period: float                # s

    def multipliers(self) -> np.ndarray:
        """Eigenvalues of M by decreasing modulus."""
        mu = np.linalg.eigvals(self.monodromy)
        return mu[np.argsort(-np.abs(mu))]


def period_response(period_map, y_star: np.ndarray, amplitude: float = 1.0, heat_noise: bool = True) -> PeriodResponse:
    """M and W of the period map ``period_map`` (:class:`hydro.plate_frame.PeriodMap`) at its periodic state."""
    op = period_map.op
    steps = period_map._positive_steps(y_star)
    noise = LandauLifshitzNoise(op, rng=None, amplitude=amplitude, min_grains=0.0, heat_noise=heat_noise)
    h, theta, n = period_map.h, period_map.theta, op.n_state
    eye = np.eye(n)
    M, W = eye.copy(), np.zeros((n, n))
    y = np.asarray(y_star, dtype=float)
    for j in range(period_map.steps_per_period):
        t = j * h
        J = steps.stepper.jacobian(t, y).toarray()
        L = scipy.linalg.lu_solve(scipy.linalg.lu_factor(eye - theta * h * J), eye)
        A = L if theta == 1.0 else L @ (eye + (1.0 - theta) * h * J)
        LB = L @ noise.forcing_matrix(y, t)
        M = A @ M
        W = A @ W @ A.T + h * (LB @ LB.T)
        y = period_map.step(y, j)
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(W))):
        raise SolverError("the linearised period map or its noise is not finite")
    return PeriodResponse(monodromy=M, noise=0.5 * (W + W.T), period=period_map.period)


def strobe_psd(response: PeriodResponse, c: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """S(ω) (m² s/rad, two-sided per rad/s) of the stroboscopic cᵀ x_k at ``omega`` (rad/s, 0 < |ω| < π f0)."""
    M, W, dt = response.monodromy, response.noise, response.period
    eye = np.eye(M.shape[0])
    out = np.empty(len(np.atleast_1d(omega)))
    for i, w in enumerate(np.atleast_1d(omega)):
        # yᴴ = cᵀ (e^{iωΔ} − M)⁻¹  ⇔  (e^{iωΔ} − M)ᴴ y = c
        y = np.linalg.solve((np.exp(1j * w * dt) * eye - M).conj().T, c.astype(complex))
        out[i] = dt * float(np.real(np.conj(y) @ (W @ y)))
    return out


@dataclass(frozen=True)
class FloquetSpectrum:
    """The predicted z_CM spectrum of the moving plate around its LFO (SI; as spectrum.PredictedSpectrum)."""

    omega: np.ndarray            # rad/s
    psd: np.ndarray              # m² s/rad
    peak_omega: float            # rad/s
    I_lfo: float                 # m² s/rad
    V_T2: float                  # m²/s², eq. (12) with the mode's η = 2σ and ω_LFO
    lfo_multiplier: complex      # of M nearest to the Arnoldi LFO multiplier (the check of M)
    response: PeriodResponse

    @property
    def f_lfo(self) -> float:
        return self.peak_omega / (2 * np.pi)


def floquet_spectrum(period_map, y_star: np.ndarray, lfo, amplitude: float = 1.0, heat_noise: bool = True,
                     points: int = 121) -> FloquetSpectrum:
    """S(ω) of z_CM on (0, min(3 ω_LFO, 0.95 π f0)) and its refined LFO peak; ``lfo`` the Floquet LFO mode
    (:class:`linear_stability.eigen.Mode`, for the peak's neighbourhood and eq. 12)."""
    if points < 5:
        raise SceneError(f"points = {points!r} is not allowed; use >= 5")
    response = period_response(period_map, y_star, amplitude, heat_noise)
    f0 = 1.0 / response.period
    target = complex(np.exp(lfo.eigenvalue / f0))
    mu = response.multipliers()
    lfo_mu = complex(mu[np.argmin(np.abs(mu - target))])
    others = np.abs(mu[np.abs(mu - 1.0) > NEUTRAL])
    if np.any(others > 1.0 + NEUTRAL):
        raise SolverError(f"the linearised period map has a multiplier of modulus {others.max():.4g} >= 1 (besides "
                          "the conserved mass's 1): no stationary z_CM spectrum")
    c = zcm_functional(period_map.op)
    top = min(3.0 * lfo.omega_lfo, 0.95 * np.pi * f0)
    omega = np.linspace(top / points, top, points)
    psd = strobe_psd(response, c, omega)
    i = int(np.argmax(psd))
    peak, I = float(omega[i]), float(psd[i])
    if 0 < i < points - 1:
        res = minimize_scalar(lambda w: -strobe_psd(response, c, np.array([w]))[0], bounds=(omega[i - 1], omega[i + 1]),
                              method="bounded", options={"xatol": 1e-9 * omega[i + 1]})
        if -res.fun > I:
            peak, I = float(res.x), float(-res.fun)
    V_T2 = float(v_t2_from_intensity(I, lfo.omega_lfo, 2 * lfo.decay_rate))
    return FloquetSpectrum(omega=omega, psd=psd, peak_omega=peak, I_lfo=I, V_T2=V_T2, lfo_multiplier=lfo_mu,
                           response=response)
