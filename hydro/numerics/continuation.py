"""Pseudo-arclength continuation of a solution branch F(x, λ) = 0, with fold detection.

Keller's method: the branch is parametrised by its arclength s in the (x, λ) space
(Euclidean norm; choose the units of λ so that its steps compare with those of x). From a
point (x, λ) with unit tangent t = (t_x, t_λ), the predictor is (x, λ) + h t and the
corrector solves by Newton the bordered system

    F(x, λ) = 0,     t_x · (x − x_p) + t_λ (λ − λ_p) = 0,

by block elimination with the solver of J = ∂F/∂x only (so a banded solver can be reused):
J a = F_λ, J b = −F, Δλ = (−N − t_x·b)/(t_λ − t_x·a), Δx = b − a Δλ, N the arclength row.
The bordered matrix stays regular at a simple fold, where J itself is singular; block
elimination loses accuracy only within round-off distance of the fold.

Tangent: t ∝ (−J⁻¹F_λ, 1), oriented to continue the previous one (t·t_prev > 0).
A fold (turning point, where the branch ceases to exist beyond some λ) is where t_λ changes
sign between two accepted points; it is then located by bisection of the step length until
the two bracketing points are closer than ``fold_tolerance`` in arclength, and reported as a
:class:`Fold` (parameter, x) — physics, not a solver failure. The step adapts: halved when a
corrector fails, grown by 1.5 (up to ``max_step``) after an easy one.

Interface: ``residual(x, λ) -> F`` (array like x); ``jacobian(x, λ) -> (J, F_λ)`` with J a dense
matrix or a callable ``solve(r)`` returning J⁻¹r, and F_λ = ∂F/∂λ (array).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lfo.core.errors import SolverError

MAX_CORRECTOR = 12
EASY_CORRECTOR = 4
"""A step whose corrector needed at most this many iterations lets the next step grow."""


@dataclass(frozen=True)
class Fold:
    """A turning point of the branch: λ reaches an extremum there (SI of the caller's λ)."""

    parameter: float
    x: np.ndarray = field(repr=False)
    side: str = ""
    """"max" if the branch exists only for λ below ``parameter`` near the fold, "min" if above."""


@dataclass
class Branch:
    """The accepted points (x, λ) in order of arclength, and the folds passed."""

    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)
    stalled: str | None = None
    """Why the continuation stopped early (``on_stall="return"``), else None."""

    @property
    def parameters(self) -> np.ndarray:
        return np.array([lam for _, lam in self.points])


class _CorrectorFailure(Exception):
    pass


def _solver(J):
    if callable(J):
        return J
    matrix = np.atleast_2d(np.asarray(J, dtype=float))
    return lambda r: np.linalg.solve(matrix, r)


def tangent(jacobian, x, lam, previous=None, direction=1.0):
    """Unit tangent (t_x, t_λ) at a point of the branch, oriented along ``previous`` (or sign(t_λ) = direction)."""
    J, F_lam = jacobian(x, lam)
    a = -_solver(J)(np.asarray(F_lam, dtype=float))
    t = np.append(a, 1.0)
    t /= np.linalg.norm(t)
    reference = previous if previous is not None else np.append(np.zeros_like(a), direction)
    return t if np.dot(t, reference) >= 0.0 else -t


def _correct(residual, jacobian, x_p, lam_p, t, tol):
    """Newton on the bordered system from the predicted point; returns (x, λ, iterations)."""
    x, lam = x_p.copy(), lam_p
    t_x, t_lam = t[:-1], t[-1]
    for it in range(1, MAX_CORRECTOR + 1):
        F = np.asarray(residual(x, lam), dtype=float)
        N = float(np.dot(t_x, x - x_p) + t_lam * (lam - lam_p))
        if not np.all(np.isfinite(F)):
            raise _CorrectorFailure("residual not finite")
        if np.max(np.abs(F)) < tol and abs(N) < tol:
            return x, lam, it - 1
        J, F_lam = jacobian(x, lam)
        solve = _solver(J)
        a = solve(np.asarray(F_lam, dtype=float))
        b = solve(-F)
        denominator = t_lam - float(np.dot(t_x, a))
        d_lam = (-N - float(np.dot(t_x, b))) / denominator
        dx = b - a * d_lam
        if not (np.all(np.isfinite(dx)) and math.isfinite(d_lam)):
            raise _CorrectorFailure("singular bordered system")
        x, lam = x + dx, lam + d_lam
    F = np.asarray(residual(x, lam), dtype=float)
    if np.all(np.isfinite(F)) and np.max(np.abs(F)) < tol:
        return x, lam, MAX_CORRECTOR
    raise _CorrectorFailure("corrector did not converge")


def arclength(residual, jacobian, x0, lam0, direction=1.0, step=0.1, max_step=None, min_step=None,
              stop=None, max_points=1000, tol=1e-10, fold_tolerance=1e-10, progress=None,
              on_stall="raise") -> Branch:
    """Continue the branch through (x0, λ0) (a solution) starting towards sign(dλ) = ``direction``.

    ``stop(x, λ) -> bool`` ends the continuation after an accepted point; ``max_points`` bounds it.
    ``progress(x, λ)`` is called at each accepted point. Raises SolverError when the step falls
    below ``min_step`` (default step × 1e-6) without a converged corrector — or, with
    ``on_stall="return"``, returns the branch so far with the reason in ``Branch.stalled``.
    """
    max_step = step * 10.0 if max_step is None else max_step
    min_step = step * 1e-6 if min_step is None else min_step
    x, lam = np.asarray(x0, dtype=float).copy(), float(lam0)
    branch = Branch(points=[(x.copy(), lam)])
    t = tangent(jacobian, x, lam, direction=direction)
    h = step
    while len(branch.points) < max_points:
        while True:
            try:
                x_new, lam_new, iterations = _correct(residual, jacobian, x + h * t[:-1], lam + h * t[-1], t, tol)
                t_new = tangent(jacobian, x_new, lam_new, previous=t)
                break
            except (_CorrectorFailure, np.linalg.LinAlgError):
                h *= 0.5
                if h < min_step:
                    message = (f"continuation stalled at parameter {lam:.10g} (dλ/ds = {t[-1]:.3g} there, "
                               f"{len(branch.points)} points): no converged point within arclength {min_step:.3g}")
                    if on_stall == "return":
                        branch.stalled = message
                        return branch
                    raise SolverError(message) from None
        if t_new[-1] * t[-1] < 0.0:
            branch.folds.append(_locate_fold(residual, jacobian, x, lam, t, h, tol, fold_tolerance))
        x, lam, t = x_new, lam_new, t_new
        branch.points.append((x.copy(), lam))
        if progress is not None:
            progress(x, lam)
        if stop is not None and stop(x, lam):
            break
        if iterations <= EASY_CORRECTOR:
            h = min(1.5 * h, max_step)
    return branch


def _locate_fold(residual, jacobian, x, lam, t, h, tol, fold_tolerance) -> Fold:
    """Bisect the step from (x, λ) along t until t_λ's sign change is bracketed within ``fold_tolerance``."""
    lo, hi = 0.0, h
    best = (x, lam)
    while hi - lo > fold_tolerance:
        mid = 0.5 * (lo + hi)
        try:
            xm, lm, _ = _correct(residual, jacobian, x + mid * t[:-1], lam + mid * t[-1], t, tol)
            tm = tangent(jacobian, xm, lm, previous=t)
        except (_CorrectorFailure, np.linalg.LinAlgError):
            break
        if tm[-1] * t[-1] > 0.0:
            lo = mid
        else:
            hi = mid
        best = (xm, lm)
    return Fold(parameter=float(best[1]), x=best[0].copy(), side="max" if t[-1] > 0 else "min")
