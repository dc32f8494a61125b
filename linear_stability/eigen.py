"""Eigenmodes of a linearised continuum operator, and which of them is the LFO.

The linearised continuum is the sparse system ``M dx/dt = A x`` (``M`` defaults to the
identity; a finite-element discretisation brings its own mass matrix). Its modes
``x(t) = v exp(λ t)`` solve the generalised eigenproblem ``A v = λ M v``. The modes near an
expected frequency are found by shift-invert Arnoldi: for a shift ``s`` the operator
``(A − s M)⁻¹ M`` has eigenvalues ``μ = 1/(λ − s)``, so the λ closest to ``s`` come first.
One banded LU per shift (:mod:`hydro.numerics.banded_lu`); complex shifts use complex ARPACK, which must run with
single-threaded BLAS (``OMP_NUM_THREADS=1``): it is much slower threaded (docs/measurements.md §4.2).

Which mode is the LFO (docs/physics.md §5.1): the centre of mass is a linear
functional of the state, ``δz_CM = cᵀ x``. After an initial perturbation ``b`` (a kick),
``δz_CM(t) = Σ_j r_j exp(λ_j t)`` with the residues
``r_j = (cᵀ v_j)(w_jᴴ M b)/(w_jᴴ M v_j)`` (``w_j`` the left eigenvectors). The *z_CM weight*
of a mode is ``|r_j|``, in metres per unit kick; the LFO is the oscillatory mode
(Im λ > 0) with the largest weight.

Predictions from a mode ``λ = −σ + iΩ`` (docs/physics.md §5.3, damped oscillator):
``f = Ω/2π`` (Hz), the PSD-peak frequency ``√(Ω² − σ²)/2π`` (0 when Ω ≤ σ: the PSD then
peaks at zero frequency), ``τ = 1/σ`` (s), ``ω_LFO = |λ|``, ``η = 2σ`` and the quality
factor ``Q = ω_LFO/η``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from lfo.core.errors import SolverError
from hydro.numerics.banded_lu import BandedPencil, ReorderedBandedLU

#: |λ| below this fraction of the largest |λ| found marks a neutral (conservation) mode.
NEUTRAL_TOLERANCE = 1e-6
#: Im λ below this fraction of |λ| counts as real (round-off from complex shifts).
REAL_TOLERANCE = 1e-7
#: relative accuracy of the Ritz values of the shift-inverted operator
ARPACK_TOLERANCE = 1e-11
#: Restarts allowed to ARPACK. Shift-invert near an isolated mode converges in a few; a scene
#: that needs hundreds has no well-separated mode near the shift, and failing in seconds with
#: a SolverError beats minutes of iterations (the sweep once saw one call run over 5 minutes).
ARPACK_MAX_RESTARTS = 300
#: systems up to this size are solved densely (ARPACK needs k < n − 1).
DENSE_SIZE = 40
#: seed of the fixed perturbation in ARPACK's start vector (:func:`start_vector`)
START_SEED = 0


@dataclass(frozen=True)
class Mode:
    """One eigenmode ``x(t) = vector · exp(eigenvalue · t)`` (eigenvalue in 1/s).

    ``vector`` is normalised so that its z_CM displacement ``cᵀ v`` is 1 m (or, when the
    mode does not move z_CM at all, to unit Euclidean norm). ``zcm_weight`` is the modulus
    of the z_CM residue after the kick (m per unit kick, see module docstring). ``left`` is the
    left eigenvector w (wᴴ A = λ wᴴ M, unit norm) where the mode was found by :func:`modes_near`,
    else None; the coefficient of a state x on the mode is wᴴ M x / wᴴ M v.
    """

    eigenvalue: complex
    vector: np.ndarray
    zcm_weight: float
    residual: float = 0.0    # ‖A v − λ M v‖ / (|λ| ‖M v‖): how well the eigenpair is resolved
    left: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def decay_rate(self) -> float:
        """σ = −Re λ, 1/s."""
        return -self.eigenvalue.real

    @property
    def angular_frequency(self) -> float:
        """Ω = |Im λ|, rad/s."""
        return abs(self.eigenvalue.imag)

    @property
    def frequency(self) -> float:
        """Ω/2π, Hz: the frequency of the ring-down (Im λ / 2π)."""
        return self.angular_frequency / (2 * np.pi)

    @property
    def psd_peak_frequency(self) -> float:
        """√(Ω² − σ²)/2π, Hz: where the damped oscillator's PSD peaks (0 if Ω ≤ σ)."""
        d = self.angular_frequency**2 - self.decay_rate**2
        return float(np.sqrt(d) / (2 * np.pi)) if d > 0 else 0.0

    @property
    def decay_time(self) -> float:
        """τ = 1/σ, s (inf for an undamped mode, negative for a growing one)."""
        return 1.0 / self.decay_rate if self.decay_rate != 0 else np.inf

    @property
    def omega_lfo(self) -> float:
        """Undamped angular frequency ω_LFO = |λ| = √(Ω² + σ²), rad/s."""
        return abs(self.eigenvalue)

    @property
    def quality_factor(self) -> float:
        """Q = ω_LFO/η with η = 2σ (inf for an undamped mode)."""
        return self.omega_lfo / (2 * self.decay_rate) if self.decay_rate != 0 else np.inf

    @property
    def is_oscillatory(self) -> bool:
        """True for the Im λ > 0 member of a complex pair."""
        return self.eigenvalue.imag > REAL_TOLERANCE * abs(self.eigenvalue)

    def summary(self) -> dict:
        """JSON-ready figures of the mode (SI units)."""
        return {
            "eigenvalue_real": float(self.eigenvalue.real),
            "eigenvalue_imag": float(self.eigenvalue.imag),
            "frequency_hz": float(self.frequency),
            "psd_peak_frequency_hz": float(self.psd_peak_frequency),
            "decay_time_s": float(self.decay_time),
            "quality_factor": float(self.quality_factor),
            "zcm_weight_m": float(self.zcm_weight),
            "residual": float(self.residual),
            "stable": bool(self.decays),
        }

    @property
    def decays(self) -> bool:
        """True for a decaying mode (σ > 0); a growing or neutral one makes its steady state unstable."""
        return self.decay_rate > 0


@dataclass(frozen=True)
class LinearSystem:
    """``M dx/dt = A x`` with the z_CM functional ``c`` and a kick ``b``.

    A: sparse (n, n), 1/s (times M's units). M: sparse (n, n) or None (identity).
    zcm: (n,) array, δz_CM = zcm @ x (m). kick: (n,) initial perturbation used to rank modes
    by their z_CM residue (e.g. a uniform upward velocity of 1 m/s).
    """

    A: sp.spmatrix
    zcm: np.ndarray
    kick: np.ndarray
    M: sp.spmatrix | None = None

    @property
    def size(self) -> int:
        return self.A.shape[0]

    def mass(self) -> sp.spmatrix:
        return sp.identity(self.size, format="csc") if self.M is None else sp.csc_matrix(self.M)

    @cached_property
    def _pencil(self) -> BandedPencil:
        return BandedPencil(self.A, self.mass())

    def shifted_lu(self, shift: complex) -> ReorderedBandedLU:
        """Banded LU of A − shift·M (real arithmetic for a real shift)."""
        return self._pencil.factor(shift)


def start_vector(size: int, seed: int = START_SEED) -> np.ndarray:
    """ARPACK's start vector for a problem of ``size`` unknowns: (1 + g/2)/‖1 + g/2‖, g ~ N(0, 1) from a
    generator seeded with ``seed``.

    It depends on the problem's size alone, so a search gives the same pairs whatever ran before it in the
    process (without it ARPACK starts at random: from fresh entropy, or in the Fortran ARPACK of scipy < 1.17
    from an internal state that every call advances). The ones put weight on every component of the state
    (the linearisations' variables are relative perturbations, so on every field and cell alike; a normal
    vector alone leaves some components with almost none); the perturbation breaks the symmetries that make a
    constant vector orthogonal to modes (the cos(jπz/H) modes of a uniform column sum to zero over its cells).
    """
    v = 1.0 + 0.5 * np.random.default_rng(seed).standard_normal(size)
    return v / np.linalg.norm(v)


def _shift_invert(system: LinearSystem, shift: complex, k: int,
                  seed: int = START_SEED) -> tuple[np.ndarray, np.ndarray]:
    """The k eigenpairs of A v = λ M v closest to ``shift`` (λ in 1/s); fewer when ARPACK converges only some.
    ARPACK starts from :func:`start_vector` (``seed``) and draws any further vector from a generator seeded
    alike (without one it would draw from the operating system's entropy)."""
    M = system.mass()
    if system.size <= DENSE_SIZE:
        lam, vecs = scipy.linalg.eig(system.A.toarray(), M.toarray())
        ok = np.isfinite(lam)
        lam, vecs = lam[ok], vecs[:, ok]
        nearest = np.argsort(np.abs(lam - shift))[:k]
        return lam[nearest], vecs[:, nearest]
    lu = system.shifted_lu(shift)
    dtype = complex if lu.complex else float
    if system.M is None:
        matvec = lu.solve
    else:
        def matvec(x):
            return lu.solve(np.asarray(M @ x, dtype=dtype))
    op = spla.LinearOperator(system.A.shape, matvec=matvec, dtype=dtype)
    k = min(k, system.size - 2)
    try:
        mu, vecs = spla.eigs(op, k=k, which="LM", tol=ARPACK_TOLERANCE, ncv=min(system.size - 1, max(2 * k + 1, 4 * k)),
                             maxiter=ARPACK_MAX_RESTARTS, v0=start_vector(system.size, seed).astype(dtype),
                             rng=np.random.default_rng(seed))       # a restart's vectors after a breakdown
    except spla.ArpackNoConvergence as exc:
        if len(exc.eigenvalues) == 0:
            raise SolverError(f"ARPACK did not converge near shift {shift} 1/s in {ARPACK_MAX_RESTARTS} restarts "
                              f"(0 of {k} eigenvalues): no isolated mode near the shift; try other cells or another "
                              "shift") from exc
        mu, vecs = exc.eigenvalues, exc.eigenvectors        # the pairs that converged, to the same tolerance
    return shift + 1.0 / mu, vecs


def _near(lam: complex) -> complex:
    """The shift of the inverse iterations at an eigenvalue λ (1/s): 1e-10 relative off λ (A − σM stays
    regular) and off the real axis (a complex factorisation, which the left vector of a complex λ needs)."""
    return complex(lam) * (1 + 1e-10) + 1e-12j * max(abs(lam), 1.0)


def _left_vector(system: LinearSystem, lam: complex, lu: ReorderedBandedLU | None = None) -> np.ndarray:
    """Left eigenvector w (wᴴ A = λ wᴴ M) by three steps of inverse iteration (Aᴴ solves; ``lu``: the LU of
    A − σM at σ = :func:`_near` (λ), if already factored)."""
    lu = system.shifted_lu(_near(lam)) if lu is None else lu
    w = np.ones(system.size, dtype=complex)
    for _ in range(3):
        w = lu.solve(w, trans="H")
        w /= np.linalg.norm(w)
    return w


def _refined(system: LinearSystem, lam: complex, v: np.ndarray, lu: ReorderedBandedLU) -> np.ndarray:
    """ARPACK's right vector v after one step of inverse iteration at λ (``lu``: of A − σM at
    σ = :func:`_near` (λ)), unit norm and real for a real λ; v itself where that does not lower the residual.

    ARPACK converges the pairs of the shift-inverted operator, which bounds the residual ‖A v − λ M v‖ only by
    tol ‖A − sM‖ ‖v‖: for a mode far from the shift s of a stiff operator up to 1e-6 of |λ| ‖M v‖, and by how
    much depends on the Krylov space (the start vector). After the step it is |λ − λ_exact|/|λ| and round-off.
    Not so in a numerically defective cluster (a ring of eigenvalues of a non-normal block, whose points each
    solve moves by its own round-off): there ARPACK's vector stays."""
    x = lu.solve(np.asarray(system.mass() @ v, dtype=complex))
    if lam.imag == 0.0:                       # the complex shift's phase off a real mode
        j = np.argmax(np.abs(x))
        x = (x * (abs(x[j]) / x[j])).real
    x = x / np.linalg.norm(x)
    return x if _residual(system, lam, x) < _residual(system, lam, v) else v / np.linalg.norm(v)


def _residual(system: LinearSystem, lam: complex, v: np.ndarray) -> float:
    """‖A v − λ M v‖ / (|λ| ‖M v‖) of a pair (λ in 1/s)."""
    Mv = system.mass() @ v
    return float(np.linalg.norm(system.A @ v - lam * Mv) / (max(abs(lam), 1e-300) * np.linalg.norm(Mv)))


def _mode(system: LinearSystem, lam: complex, v: np.ndarray) -> Mode:
    M = system.mass()
    lu = system.shifted_lu(_near(lam))
    w = _left_vector(system, lam, lu)
    v = _refined(system, lam, v, lu)
    residue = (system.zcm @ v) * (np.conj(w) @ (M @ system.kick)) / (np.conj(w) @ (M @ v))
    zv = system.zcm @ v
    scale = zv if abs(zv) > 1e-12 * np.linalg.norm(system.zcm) * np.linalg.norm(v) else np.linalg.norm(v)
    return Mode(eigenvalue=complex(lam), vector=v / scale, zcm_weight=float(abs(residue)),
                residual=_residual(system, lam, v), left=w)


def modes_near(system: LinearSystem, shifts, k: int = 6, seed: int = START_SEED) -> list[Mode]:
    """Eigenmodes closest to each shift (1/s; complex for oscillatory guesses), merged.

    An eigenvalue found from two shifts is kept once, with the better resolved of its two pairs (smaller
    residual); neutral modes (|λ| ≈ 0: the conservation of mass gives one) and the Im λ < 0 twins of complex
    pairs are dropped. Every vector is refined by a step of inverse iteration (:func:`_refined`). ARPACK
    starts from :func:`start_vector` (``seed``). Sorted by decreasing z_CM weight.
    """
    found: list[tuple[complex, np.ndarray, float]] = []
    for s in np.atleast_1d(shifts):
        lam, vecs = _shift_invert(system, s, k, seed)
        for j, lj in enumerate(lam):
            if lj.imag < -REAL_TOLERANCE * abs(lj):
                continue
            if abs(lj.imag) <= REAL_TOLERANCE * abs(lj):
                lj = complex(lj.real, 0.0)
            pair = (lj, vecs[:, j], _residual(system, lj, vecs[:, j]))
            same = [i for i, (l0, _, _) in enumerate(found) if abs(lj - l0) <= 1e-7 * max(abs(lj), 1.0)]
            if not same:
                found.append(pair)
            elif pair[2] < found[same[0]][2]:
                found[same[0]] = pair
    if not found:
        raise SolverError(f"no eigenvalues found near shifts {list(np.atleast_1d(shifts))}")
    scale = max(abs(l) for l, _, _ in found)
    out = [_mode(system, l, v) for l, v, _ in found if abs(l) > NEUTRAL_TOLERANCE * scale]
    return sorted(out, key=lambda m: -m.zcm_weight)


def merged(known: list[Mode], more: list[Mode]) -> list[Mode]:
    """``known`` followed by the modes of ``more`` whose eigenvalue is not already there (within 1e-7 relative,
    the tolerance of :func:`modes_near`; a mode of ``known`` is kept as it is, where :func:`modes_near` keeps
    the better resolved of two pairs)."""
    out = list(known)
    for mode in more:
        if not any(abs(mode.eigenvalue - m.eigenvalue) <= 1e-7 * max(abs(mode.eigenvalue), 1.0) for m in out):
            out.append(mode)
    return out


def lfo_mode(modes: list[Mode]) -> Mode:
    """The oscillatory mode with the largest z_CM weight (the LFO)."""
    osc = [m for m in modes if m.is_oscillatory]
    if not osc:
        raise SolverError("no oscillatory mode among the computed modes: the steady state has no "
                          "LFO near the guessed frequencies (try other --guess values)")
    return max(osc, key=lambda m: m.zcm_weight)


def slow_modes(modes: list[Mode]) -> list[Mode]:
    """The non-oscillatory modes (real λ), slowest decay first."""
    return sorted([m for m in modes if not m.is_oscillatory], key=lambda m: m.decay_rate)
