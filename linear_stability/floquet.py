"""Floquet modes of the plate-frame continuum's periodic state: the LFO as a pair of multipliers.

With the time-resolved plate the base state is periodic, y* = Φ(y*) for the one-period map Φ of
:class:`hydro.plate_frame.PeriodMap` (docs/physics.md §5.2). A small perturbation evolves, from one
drive phase 0 to the next, as δy_{k+1} = DΦ(y*) δy_k; the eigenvalues μ_j of the monodromy
map DΦ(y*) are the Floquet multipliers, and a mode of multiplier μ behaves as exp(λ t) at the
stroboscopic times t = k/f0 with the Floquet exponent

    λ = f0 ln μ  (principal branch: |Im λ| ≤ π f0),   μ = exp((−σ ± iΩ)/f0),

so that f_LFO = Ω/2π and τ = 1/σ come from the LFO pair exactly as from a steady state's
eigenvalue (:class:`linear_stability.eigen.Mode`; the stroboscopic sampling at f0 aliases
nothing below f0/2, and f_LFO ≈ 8–12 Hz on the default scene at f0 = 55.7 Hz).

Two independent measurements:

- :func:`floquet_modes`: Arnoldi on DΦ(y*) without forming it, with full (twice repeated
  Gram–Schmidt) re-orthogonalisation. Each product DΦ v is a central difference of two one-period
  integrations, (Φ(y* + εSv) − Φ(y* − εSv))/2ε in the scaled variables x = S⁻¹ δy (S the
  operator's ``state_scale``), ε = ``epsilon``. ε must not be small: with upwind
  advection Φ is only piecewise smooth (the upwind branch, and with it the step's difference
  Jacobian, switches where a face velocity changes sign), with jumps far above round-off.
  On the default scene ε = 1e-7 gives noise, 1e-6 is not yet converged, and ε = 1e-5 … 3e-4
  (one-sided or central) agrees with the ring-down (docs/measurements.md §3.3). The Krylov
  space is started from the kick b of :mod:`linear_stability.fv_linearised` (a uniform
  δu = 1 m/s), so the Ritz pairs give the z_CM residue of every mode after that kick
  (δz_CM(k/f0) = Σ_j r_j μ_j^k, r_j = (cᵀ v_j)(Y⁻¹ e₁)_j ‖b‖ for H = Y Θ Y⁻¹ the Arnoldi
  matrix): the mode's ``zcm_weight``, and the LFO is the oscillatory mode of largest weight (:func:`linear_stability.eigen.lfo_mode`), as for
  the steady state's modes. The residual estimate |h_{m+1,m} e_mᵀ y_j| / |μ_j| says how well
  each Ritz value is converged.
- :func:`ring_down`: the same kick, small, integrated for a number of periods; z_CM at phase 0
  minus that of the unkicked trajectory from the same state (so that a residual drift of an
  imperfectly converged y* cancels), fitted by the matrix-pencil method (:func:`damped_modes`) — a sum
  of damped exponentials whose dominant oscillatory one is the LFO.

At a0 → 0 (fixed f0) the multipliers of the discrete map tend to R(λ h)^steps of the fixed-wall
operator's eigenvalues λ (R the θ-method's amplification factor, h the step): the check of
``tests/test_floquet.py`` against :func:`linear_stability.modes.continuum_modes`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg

from lfo.core.errors import SceneError, SolverError
from lfo.core.progress import progress_bar
from linear_stability.eigen import Mode, lfo_mode
from linear_stability.fv_linearised import velocity_kick, zcm_functional

DEFAULT_KRYLOV = 30
"""Arnoldi steps (one-period integrations) of :func:`floquet_modes`."""
DEFAULT_EPSILON = 1e-4
"""Relative size of the finite-difference perturbation of DΦ v (module docstring: why not smaller)."""
CONVERGED_RESIDUAL = 1e-3
"""A Ritz value whose residual estimate is below this counts as converged."""


@dataclasses.dataclass(frozen=True)
class FloquetModes:
    """Floquet multipliers and modes of one periodic state (SI).

    ``multipliers``: every Ritz value μ_j (complex, by decreasing |μ|); ``modes``: the Im μ ≥ 0
    members as :class:`linear_stability.eigen.Mode` with the Floquet exponent λ = f0 ln μ (1/s),
    by decreasing z_CM weight (m per m/s of kick); ``lfo``: the LFO mode; ``frequency``: f0 (Hz).
    """

    multipliers: np.ndarray
    residuals: np.ndarray
    modes: list[Mode]
    lfo: Mode
    frequency: float
    krylov: int

    @property
    def lfo_multiplier(self) -> complex:
        """μ = exp(λ_LFO / f0)."""
        return complex(np.exp(self.lfo.eigenvalue / self.frequency))


class MonodromyProducts:
    """v ↦ S⁻¹ DΦ(y*) S v by central differences of the period map (module docstring)."""

    def __init__(self, period_map, y_star: np.ndarray, epsilon: float = DEFAULT_EPSILON):
        if not 0.0 < epsilon < 1e-2:
            raise SceneError(f"epsilon = {epsilon!r} is not allowed; use 0 < epsilon < 1e-2")
        self.period_map, self.y_star, self.epsilon = period_map, np.asarray(y_star, dtype=float), epsilon
        self.scale = period_map.fix_scale(self.y_star)
        self.products = 0

    def __call__(self, v: np.ndarray) -> np.ndarray:
        size = np.linalg.norm(v)
        if size == 0.0:
            return np.zeros_like(v)
        step = self.epsilon / size
        up = self.period_map(self.y_star + step * self.scale * v)
        down = self.period_map(self.y_star - step * self.scale * v)
        self.products += 1
        return (up - down) / (2.0 * step * self.scale)


def floquet_modes(period_map, y_star: np.ndarray, krylov: int = DEFAULT_KRYLOV, epsilon: float = DEFAULT_EPSILON,
                  progress: bool = False) -> FloquetModes:
    """Floquet multipliers of the periodic state y* (at drive phase 0) by Arnoldi on DΦ(y*)
    (products by central differences, two periods each; see the module docstring)."""
    op = period_map.op
    if int(krylov) != krylov or krylov < 4:
        raise SceneError(f"krylov = {krylov!r} is not allowed; use an integer >= 4")
    products = MonodromyProducts(period_map, y_star, epsilon)
    S = products.scale
    kick = velocity_kick(op, y_star) / S
    beta = np.linalg.norm(kick)
    V, H = _arnoldi(products, kick / beta, int(krylov), progress)
    m = H.shape[1]
    theta, Y = scipy.linalg.eig(H[:m, :m])
    Y = Y / np.linalg.norm(Y, axis=0)
    residuals = np.abs(H[m, m - 1] * Y[m - 1, :]) / np.maximum(np.abs(theta), 1e-300)
    coords = np.linalg.solve(Y, np.eye(m)[:, 0]) * beta        # the kick on the Ritz vectors
    c_scaled = zcm_functional(op) * S
    f0 = op.scene.driving.frequency
    order = np.argsort(-np.abs(theta))
    modes = []
    for j in order:
        if theta[j].imag < 0.0 or theta[j] == 0.0:
            continue
        v = V[:, :m] @ Y[:, j]
        zv = c_scaled @ v
        vector = S * v / (zv if abs(zv) > 0.0 else 1.0)
        modes.append(Mode(eigenvalue=complex(f0 * np.log(theta[j])), vector=vector,
                          zcm_weight=float(abs(zv * coords[j])), residual=float(residuals[j])))
    modes.sort(key=lambda md: -md.zcm_weight)
    return FloquetModes(multipliers=theta[order], residuals=residuals[order], modes=modes, lfo=lfo_mode(modes),
                        frequency=f0, krylov=m)


def _arnoldi(matvec, v0: np.ndarray, m: int, progress: bool):
    """Orthonormal V (n, m+1) and Hessenberg H (m+1, m) with A V[:, :m] = V H (classical GS, twice)."""
    n = v0.size
    V = np.zeros((n, m + 1))
    H = np.zeros((m + 1, m))
    V[:, 0] = v0
    for j in progress_bar(range(m), disable=not progress, desc="Arnoldi", unit="period"):
        w = matvec(V[:, j])
        if not np.all(np.isfinite(w)):
            raise SolverError(f"the period map gave a non-finite product at Arnoldi step {j}")
        for _ in range(2):
            h = V[:, :j + 1].T @ w
            w -= V[:, :j + 1] @ h
            H[:j + 1, j] += h
        H[j + 1, j] = np.linalg.norm(w)
        if H[j + 1, j] <= 1e-14 * np.linalg.norm(H[:j + 2, j]):       # invariant subspace found
            return V[:, :j + 2], H[:j + 2, :j + 1]
        V[:, j + 1] = w / H[j + 1, j]
    return V, H


@dataclasses.dataclass(frozen=True)
class RingDown:
    """z_CM at drive phase 0 after a kick, relative to the unkicked trajectory's (m), and its fit."""

    times: np.ndarray          # s, k / f0
    signal: np.ndarray         # m
    kick_speed: float          # m/s
    exponents: np.ndarray      # λ (1/s) of the fitted damped exponentials
    amplitudes: np.ndarray     # complex, m
    lfo: Mode                  # the dominant oscillatory term (zcm_weight = |amplitude| / kick_speed, m per m/s, as the Arnoldi residue)


def ring_down(period_map, y_star: np.ndarray, periods: int, kick_speed: float = 1e-3, order: int = 6,
              progress: bool = False) -> RingDown:
    """Kick y* by a uniform δu = ``kick_speed`` (m/s), integrate ``periods`` periods, fit z_CM at phase 0."""
    op = period_map.op
    if int(periods) != periods or periods < 3 * order:
        raise SceneError(f"periods = {periods!r} is not allowed; use an integer >= 3 × order = {3 * order}")
    base = np.asarray(y_star, dtype=float)
    y = base + kick_speed * velocity_kick(op, base)
    signal = np.empty(periods)
    for k in progress_bar(range(periods), disable=not progress, desc="ring-down", unit="period"):
        signal[k] = op.z_cm(y) - op.z_cm(base)
        y, base = period_map(y), period_map(base)
    f0 = op.scene.driving.frequency
    exponents, amplitudes = damped_modes(signal, 1.0 / f0, order)
    keep = exponents.imag > 0.0
    if not np.any(keep):
        raise SolverError("the ring-down shows no oscillatory component (no LFO in the stroboscopic z_CM)")
    j = np.flatnonzero(keep)[np.argmax(np.abs(amplitudes[keep]))]
    lfo = Mode(eigenvalue=complex(exponents[j]), vector=np.zeros(0), zcm_weight=float(abs(amplitudes[j]) / kick_speed))
    return RingDown(times=np.arange(periods) / f0, signal=signal, kick_speed=kick_speed, exponents=exponents,
                    amplitudes=amplitudes, lfo=lfo)


def damped_modes(x: np.ndarray, dt: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Matrix-pencil fit x_k ≈ Σ_j a_j exp(λ_j k dt) with ``order`` terms: (λ_j in 1/s, a_j).

    Hua & Sarkar's pencil: the Hankel matrix of x (pencil parameter L = N/3), its rank-``order``
    SVD truncation, the eigenvalues z_j of the shifted right singular vectors' pencil, λ_j =
    ln z_j / dt; the amplitudes by least squares on the Vandermonde matrix of the z_j.
    """
    x = np.asarray(x, dtype=float)
    N = x.size
    L = N // 3
    if order < 1 or order >= L:
        raise SceneError(f"order = {order!r} is not allowed for {N} samples; use 1 <= order < {L}")
    Yh = scipy.linalg.hankel(x[:N - L], x[N - L - 1:])
    _, _, Vh = np.linalg.svd(Yh, full_matrices=False)
    V = Vh[:order].conj().T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    vandermonde = z[None, :] ** np.arange(N)[:, None]
    amplitudes = np.linalg.lstsq(vandermonde, x.astype(complex), rcond=None)[0]
    return np.log(z.astype(complex)) / dt, amplitudes
