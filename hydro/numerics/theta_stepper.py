"""Fixed-step, linearly implicit time stepping for the stiff continuum (with or without noise).

The scheme is the linearly implicit θ-method (a one-stage Rosenbrock / "θ-Maruyama" method):

    (I − θ h J_n) Δ = h f(t_n + h/2, y_n) + ΔN_n,        y_{n+1} = y_n + Δ,

with J_n = ∂f/∂y at (t_n, y_n) (finite differences over a colouring of the Jacobian's sparsity
pattern), h the step in seconds and ΔN_n the stochastic increment of the step (the integral of
the noise forcing over [t_n, t_n + h], drawn by :mod:`hydro.noise`; zero without noise).

Orders (checked in ``tests/test_hydro_noise.py``):

- deterministic: order 2 for θ = 1/2 (linearly implicit trapezoidal rule with the exact
  Jacobian and f taken at the step's midpoint time), order 1 for θ ≠ 1/2;
- stochastic, additive noise: weak order 2 for θ = 1/2 and weak order 1 for θ = 1. For a
  linear system dX = A X dt + B dW the θ = 1/2 scheme reproduces the exact stationary
  covariance Σ (A Σ + Σ Aᵀ + B Bᵀ = 0) for ANY step h, because
  (I − hA/2) Σ (I − hA/2)ᵀ − (I + hA/2) Σ (I + hA/2)ᵀ = −h (AΣ + ΣAᵀ) = h B Bᵀ;
  θ = 1 damps the variance of a mode with rate λ by 1/(1 + λh/2). θ = 1/2 is therefore the
  choice for equilibrium checks (the fluctuations do not depend on the step); hydro.simulate
  defaults to θ = 1 because θ = 1/2 leaves the stiffest (near-vacuum) modes undamped.
- multiplicative noise (amplitudes depending on n, T, taken at y_n: Itô): weak order 1.

θ = 1/2 is A-stable but not L-stable (very stiff modes are not damped but flip sign each
step); θ = 1 is L-stable and is the robust choice for the extreme scenes.

One step costs ``n_colours + 2`` evaluations of f (one more with ``linear_rows``) and one
banded LU solve; with ``refresh = k`` the Jacobian and the LU are reused over k steps
(see :class:`LinearlyImplicitStepper`). Steps that would leave a negative density or
energy are redone in halves by :mod:`hydro.numerics.positive_steps`.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.sparse as sp

from hydro.numerics.banded_lu import BandedLU, band_ordering, factor_storage
from hydro.numerics.sparse_jacobian import ColouredDifferences
from lfo.core.errors import SolverError

Rhs = Callable[[float, np.ndarray], np.ndarray]


def colour_columns(sparsity: sp.spmatrix) -> np.ndarray:
    """Greedy colouring of the columns of a sparsity pattern.

    Two columns get different colours when they have a non-zero in a common row, so all
    columns of one colour can be perturbed together in a finite-difference Jacobian
    (Curtis–Powell–Reid). Returns the colour (0, 1, ...) of every column.
    """
    s = sp.csc_matrix(sparsity, dtype=bool)
    conflicts = (s.T @ s).tolil()
    colour = np.full(s.shape[1], -1, dtype=np.int64)
    for j in range(s.shape[1]):
        used = {colour[k] for k in conflicts.rows[j] if colour[k] >= 0}
        c = 0
        while c in used:
            c += 1
        colour[j] = c
    return colour


class LinearlyImplicitStepper:
    """The linearly implicit θ-method above, one fixed step at a time.

    Parameters
    ----------
    rhs : f(t, y) -> dy/dt (SI units of the state per second).
    sparsity : sparsity pattern of ∂f/∂y.
    scale : typical magnitude of each state component (finite-difference steps).
    theta : 1/2 (trapezoidal, default) or up to 1 (linearly implicit Euler, L-stable).
    colours : a colouring of the sparsity's columns (e.g. the operator's band colouring);
        None: a greedy one (:func:`colour_columns`).
    linear_rows : indices of components whose f is linear in y and independent of t (the
        mass equation of the finite-volume operator, f_n = −∂_z(G)/m). Their increment is
        recomputed as h f(t, y + θΔ), equal to the solved one in exact arithmetic but
        telescoping exactly, so the conserved total of those rows (the mass) stays conserved
        to round-off; a finite-difference Jacobian alone would let it drift by ≈ 1e-8 per step.
    refresh : the Jacobian is re-evaluated every ``refresh`` steps (1: every step, the default;
        the order statements of the module docstring assume it). In between, J_n is the last
        one evaluated: a W-method, still consistent (order 1 for any θ; θ = 1/2 loses its second
        order). The band LU of I − θhJ is kept while J and h stay the same. A step costs
        2 + (n_colours + 1)/refresh evaluations of f; :meth:`refresh_now` forces a new J.

    The matrix I − θhJ is factorised as a band matrix (LAPACK dgbtrf/dgbtrs) after a reverse
    Cuthill–McKee ordering of the pattern.
    """

    def __init__(self, rhs: Rhs, sparsity: sp.spmatrix, scale: np.ndarray, theta: float = 0.5,
                 colours: np.ndarray | None = None, linear_rows: np.ndarray | None = None,
                 refresh: int = 1):
        if not 0.5 <= theta <= 1.0:
            raise SolverError(f"theta = {theta} is not allowed: use 0.5 <= theta <= 1")
        if int(refresh) != refresh or refresh < 1:
            raise SolverError(f"refresh = {refresh!r} is not allowed: use an integer >= 1")
        self.rhs = rhs
        self.theta = float(theta)
        self.scale = np.asarray(scale, dtype=float)
        self.refresh = int(refresh)
        pattern = sp.csc_matrix(sparsity, dtype=bool)
        pattern.sort_indices()
        self.differences = ColouredDifferences(pattern, colour_columns(pattern) if colours is None else colours)
        self.linear_rows = None if linear_rows is None else np.asarray(linear_rows, dtype=np.int64)
        self._band = BandedSystem(pattern)
        self._jac = None
        self._age = 0
        self.evaluations = 0          # Jacobian evaluations so far

    def jacobian(self, t: float, y: np.ndarray, f0: np.ndarray | None = None) -> sp.csc_matrix:
        """∂f/∂y at (t, y) by coloured forward differences (CSC, entries in pattern order)."""
        return self.differences.jacobian(lambda x: self.rhs(t, x), y, self.scale, f0=f0)

    def refresh_now(self) -> None:
        """Evaluate the Jacobian afresh at the next step (e.g. after a rejected step)."""
        self._jac = None

    def step(self, t: float, y: np.ndarray, h: float, noise_increment: np.ndarray | None = None,
             drive: np.ndarray | None = None) -> np.ndarray:
        """Advance y from t to t + h; ``noise_increment`` is ΔN (state units), or None.

        ``drive``, if given, is h f(t + h/2, y) + ΔN evaluated by the caller (e.g. in one call of
        an operator that is affine in its noise fluxes); ``noise_increment`` is then ignored.
        """
        if drive is None:
            drive = h * self.rhs(t + 0.5 * h, y)
            if noise_increment is not None:
                drive = drive + noise_increment
        if self._jac is None or self._age >= self.refresh:
            self._jac = self.jacobian(t, y)
            self._age = 0
            self.evaluations += 1
            self._band.forget()
        self._age += 1
        delta = self._band.solve_shifted(self._jac.data, self.theta * h, drive)
        if not np.all(np.isfinite(delta)):
            raise SolverError(f"the implicit step from t = {t:.6g} s with h = {h:.3g} s gave a "
                              "non-finite state (singular or overflowing linear system)")
        if self.linear_rows is not None:
            delta[self.linear_rows] = h * self.rhs(t + 0.5 * h, y + self.theta * delta)[self.linear_rows]
        return y + delta


class BandedSystem:
    """Solves (I − c J) x = b for J on a fixed sparsity pattern, as a band matrix.

    The pattern is reordered by reverse Cuthill–McKee; ``solve_shifted`` takes J's entries in
    the pattern's CSC order and keeps the LU factors for the next call with the same c, until
    :meth:`forget` (call it when J changes).
    """

    def __init__(self, pattern: sp.csc_matrix):
        n = pattern.shape[0]
        perm = band_ordering(pattern)
        inverse = np.empty(n, dtype=np.int64)
        inverse[perm] = np.arange(n)
        rows = inverse[pattern.indices]
        cols = inverse[np.repeat(np.arange(n), np.diff(pattern.indptr))]
        self.lower = int(max(0, np.max(rows - cols)))
        self.upper = int(max(0, np.max(cols - rows)))
        # LAPACK factor storage: row (lower + upper + r − c) of column c
        self._entry_index = (self.lower + self.upper + rows - cols) * n + cols
        self._diag_index = (self.lower + self.upper) * n + np.arange(n)
        self._perm, self._inverse, self._n = perm, inverse, n
        self._factors = None

    def forget(self) -> None:
        self._factors = None

    def solve_shifted(self, jac_values: np.ndarray, c: float, b: np.ndarray) -> np.ndarray:
        """x of (I − c J) x = b, or NaNs when I − c J is singular."""
        n = self._n
        if self._factors is None or self._factors[0] != c:
            band = factor_storage(self.lower, self.upper, n).ravel()
            band[self._entry_index] = -c * jac_values
            band[self._diag_index] += 1.0
            lu = BandedLU(band.reshape(2 * self.lower + self.upper + 1, n), self.lower, self.upper)
            if lu.singular:
                self._factors = None
                return np.full(n, np.nan)
            self._factors = (c, lu)
        return self._factors[1].solve(b[self._perm])[self._inverse]


def effective_eigenvalue(eigenvalue: complex, h: float, theta: float) -> complex:
    """The eigenvalue (1/s) that the θ-method with step h (s) gives a linear mode of eigenvalue λ.

    One step multiplies the mode by R(λh) = (1 + (1 − θ) λh) / (1 − θ λh); the mode then
    evolves as exp(λ_eff t) at the step times with λ_eff = ln R(λh) / h (principal branch).
    For λ = −σ + iΩ: θ = 1/2 keeps |R| = e^(−σh) to O((Ωh)²σh) (no numerical damping of an
    undamped mode), θ > 1/2 adds the damping (θ − 1/2) Ω² h + O(h²), θ = 1 damps by Ω² h / 2.
    """
    z = complex(eigenvalue) * h
    return complex(np.log((1.0 + (1.0 - theta) * z) / (1.0 - theta * z))) / h
