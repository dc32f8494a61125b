"""Damped Newton's method with the affine-invariant natural monotonicity test (Deuflhard,
*Newton Methods for Nonlinear Problems*, Springer 2004, §3.3), for residuals that supply
their own linear solver."""

from __future__ import annotations

import math

import numpy as np


def newton(res, x0: np.ndarray, tol: float, max_iter: int, stall_tolerance: float, max_step: float):
    """Damped Newton on ``res`` from x0. Returns (x, iterations, max-norm) or raises NewtonFailure.

    ``res`` gives ``set_weights(x)`` (row weights of the norm, fixed over one step),
    ``full(x)`` (the weighted residual F, whose last row is global) and
    ``linearisation(x, F[:-1])`` (a solver of J(x) Δ = r; it raises NewtonFailure when J is
    singular). ``max_step`` bounds the largest component of one step.

    Globalisation by the affine-invariant natural monotonicity test (Deuflhard): a damped step
    x + λΔx is accepted when the simplified Newton correction there, J(x)⁻¹F(x + λΔx), is
    shorter than (1 − λ/4)|Δx|. Being independent of how the rows are scaled, it is not fooled
    by the near-vacuum rows whose weighted residuals are hypersensitive. Converged when the
    weighted max-norm is below ``tol`` (or below ``stall_tolerance`` once the corrections stall
    at round-off).
    """
    x = x0.copy()
    res.set_weights(x)
    F = res.full(x)
    norm = max_norm(F)
    if not math.isfinite(norm):
        raise NewtonFailure("residual not finite at the initial guess", x)
    lam = 1.0
    for it in range(1, max_iter + 1):
        try:
            solve = res.linearisation(x, F[:-1])
        except NewtonFailure as fail:
            raise NewtonFailure(str(fail), x) from None
        dx = solve(-F)
        if not np.all(np.isfinite(dx)):
            raise NewtonFailure("Newton step not finite (singular Jacobian)", x)
        size = float(np.linalg.norm(dx))
        if size < 1e-13 * max(1.0, float(np.linalg.norm(x))) and norm < stall_tolerance:
            return x, it, norm
        lam = min(1.0, 4.0 * lam, max_step / float(np.abs(dx).max()))
        while True:
            x_new = x + lam * dx
            F_new = res.full(x_new)
            if np.all(np.isfinite(F_new)):
                correction = float(np.linalg.norm(solve(-F_new)))
                if correction <= (1.0 - 0.25 * lam) * size or (correction <= size and lam < 1e-3):
                    break
            lam *= 0.5
            if lam < 1e-8:
                if norm < stall_tolerance:
                    return x, it, norm
                raise NewtonFailure(f"damping failed (residual {norm:.3g})", x_new)
        x = x_new
        res.set_weights(x)
        F = res.full(x)
        norm = max_norm(F)
        if norm < tol:
            return x, it, norm
    if norm < stall_tolerance:
        return x, max_iter, norm
    raise NewtonFailure(f"no convergence in {max_iter} iterations (residual {norm:.3g})", x)


class NewtonFailure(Exception):
    """Newton did not converge; ``x`` is the last iterate."""

    def __init__(self, message: str, x: np.ndarray) -> None:
        super().__init__(message)
        self.x = x


def max_norm(F: np.ndarray) -> float:
    """Max-norm (convergence test); inf when not finite."""
    return float(np.max(np.abs(F))) if np.all(np.isfinite(F)) else math.inf
