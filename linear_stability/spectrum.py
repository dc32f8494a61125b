"""Predicted spectrum of z_CM from the linear response to noise (no time stepping).

For ``M dx/dt = A x + ξ(t)`` with white noise ``⟨ξ(t) ξ(t')ᵀ⟩ = Q δ(t − t')`` (Q symmetric,
positive semi-definite; units of x² M² per second) and ``δz_CM = cᵀ x``, the stationary
spectrum of z_CM is

    S(ω) = cᵀ G(ω) Q G(ω)ᴴ c,   G(ω) = (iω M − A)⁻¹,

in the paper's normalisation: two-sided, per rad/s, with ``Var z_CM = ∫ S dω / 2π``
(docs/physics.md §5.4, §6.2; for the Langevin oscillator ζ'' + η ζ' + ω_L² ζ = ξ,
⟨ξξ⟩ = 2ηV_T² δ, this is S = 2ηV_T² / [(ω_L² − ω²)² + η²ω²]). Each frequency costs one
sparse LU solve of ``(A − iωM)ᴴ y = c`` (banded LU), then ``S = yᴴ Q y``.

I_LFO is the LFO peak of S (docs/physics.md §6.1), located by bounded refinement of the
best grid point. V_T² is obtained from I_LFO with the mode's η and ω_LFO by the paper's
eq. (12), I_LFO = 2V_T² / [η (ω_LFO² − η²/4)], i.e. as the particle route's Langevin
reading of a measured peak would give it. (For the FV continuum, the noise at the plate is the
shot noise of the plate collisions, :mod:`hydro.noise`; the grid convergence of I_LFO is in
:mod:`linear_stability.noise_covariance`.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.optimize import minimize_scalar

from lfo.core.errors import SolverError
from lfo.core.langevin import v_t2_from_intensity
from linear_stability.eigen import LinearSystem, Mode

NEUTRAL_GAP = 1e-2
"""A smallest |λ| below this fraction of the next one is the neutral mode of mass conservation."""


def zcm_psd(system: LinearSystem, noise, omega: np.ndarray) -> np.ndarray:
    """S(ω) of z_CM (m² s/rad, two-sided, per rad/s) at the angular frequencies ``omega`` (rad/s).

    noise: Q as a sparse or dense (n, n) matrix (or anything with ``@``).
    """
    c = np.asarray(system.zcm, dtype=complex)
    out = np.empty(len(np.atleast_1d(omega)))
    for i, w in enumerate(np.atleast_1d(omega)):
        # (A − iωM)ᴴ y = c (the sign of y does not matter in S); + 1e-300j keeps ω = 0 complex
        y = system.shifted_lu(1j * w + 1e-300j).solve(c, trans="H")
        out[i] = np.real(np.conj(y) @ (noise @ y))
    return out


def zcm_variance(system: LinearSystem, noise) -> float:
    """Stationary Var z_CM = cᵀ P c (m²) = ∫ S dω / 2π, exactly, from the Lyapunov equation.

    P solves B P + P Bᵀ + M⁻¹ Q M⁻ᵀ = 0 with B = M⁻¹ A (dense: meant for the 1-D systems
    here, up to a few thousand unknowns). The conservation of mass gives B a neutral mode
    (λ ≈ 0 up to the round-off of the difference Jacobian, either sign), which the noise does
    not excite; it is deflated to −|λ₁| (λ₁ the next smallest) when it is separated from the
    rest by a factor ``NEUTRAL_GAP``, which leaves P on the other modes unchanged. Every other
    mode must decay.
    """
    M = system.mass().toarray()
    B = np.linalg.solve(M, system.A.toarray())
    Qd = noise.toarray() if sp.issparse(noise) else np.asarray(noise)
    Qt = np.linalg.solve(M, np.linalg.solve(M, Qd).T).T
    lam, left, right = scipy.linalg.eig(B, left=True, right=True)
    order = np.argsort(np.abs(lam))
    j, k = order[0], order[1]
    if abs(lam[j]) < NEUTRAL_GAP * abs(lam[k]):
        r, l = right[:, j], left[:, j]
        B = np.real(B - (lam[j] + abs(lam[k])) * np.outer(r, np.conj(l)) / (np.conj(l) @ r))
        lam[j] = -abs(lam[k])
    if np.any(lam.real >= 0):
        raise SolverError(f"Var z_CM needs a stable system: an eigenvalue {lam[np.argmax(lam.real)]:.4g} 1/s "
                          "does not decay")
    P = scipy.linalg.solve_continuous_lyapunov(B, -Qt)
    return float(system.zcm @ P @ system.zcm)


@dataclass(frozen=True)
class PredictedSpectrum:
    """The z_CM spectrum predicted from the linear response, and its LFO figures (SI)."""

    omega: np.ndarray          # rad/s
    psd: np.ndarray            # S(ω), two-sided per rad/s, m² s/rad
    peak_omega: float          # rad/s, refined maximum of S
    I_lfo: float               # max S, m² s/rad
    V_T2: float                # m²/s², from I_LFO by eq. (12) with the mode's η, ω_LFO
    mode: Mode                 # the LFO eigenmode used for η and ω_LFO

    @property
    def f_lfo(self) -> float:
        """Frequency of the PSD maximum, Hz."""
        return self.peak_omega / (2 * np.pi)


def predict_spectrum(system: LinearSystem, noise, mode: Mode, omega: np.ndarray | None = None) -> PredictedSpectrum:
    """S(ω) on a grid around the LFO mode, its refined LFO peak I_LFO, and V_T² (eq. 12).

    The LFO peak is the local maximum of S nearest to the mode's PSD-peak frequency (slow
    non-oscillatory modes can make S(0) larger still; they are not the LFO).
    """
    if omega is None:
        omega = np.linspace(0.0, 3 * mode.omega_lfo, 241)
    psd = zcm_psd(system, noise, omega)
    if not np.all(np.isfinite(psd)) or np.any(psd < 0):
        raise SolverError("predicted z_CM spectrum is not finite and non-negative: the noise "
                          "covariance Q must be symmetric positive semi-definite and A stable")
    peaks = [j for j in range(1, len(omega) - 1) if psd[j] >= psd[j - 1] and psd[j] >= psd[j + 1]]
    target = 2 * np.pi * mode.psd_peak_frequency
    i = min(peaks, key=lambda j: abs(omega[j] - target)) if peaks else int(np.argmin(abs(omega - target)))
    peak_omega, I_lfo = float(omega[i]), float(psd[i])
    if peaks:
        res = minimize_scalar(lambda w: -zcm_psd(system, noise, np.array([w]))[0],
                              bounds=(omega[i - 1], omega[i + 1]), method="bounded",
                              options={"xatol": 1e-9 * omega[i + 1]})
        if -res.fun > I_lfo:
            peak_omega, I_lfo = float(res.x), float(-res.fun)
    V_T2 = v_t2_from_intensity(I_lfo, mode.omega_lfo, 2 * mode.decay_rate)
    return PredictedSpectrum(omega=np.asarray(omega), psd=psd, peak_omega=peak_omega,
                             I_lfo=I_lfo, V_T2=float(V_T2), mode=mode)
