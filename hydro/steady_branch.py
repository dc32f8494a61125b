"""The branch of steady states against the inelasticity, by pseudo-arclength continuation:
where does the Leidenfrost state cease to exist?

Parameter: λ = ln s, s the factor multiplying every inelasticity of the model — ε = 1 − e² and
ε_w = 1 − e_w² for constant restitution, the whole ε_eff(T) laws for
``inelasticity = "effective"`` (the same path as the continuation inside
:func:`hydro.steady.steady`; s = 1 is the model itself, s > 1 more dissipative grains).
Unknowns and residual: those of :class:`hydro.steady.SteadyResidual` (u = ln(n/(n_c − n)),
ln T in each cell; momentum and energy rows, the mass row), with the row weights refreshed at
each accepted point; a point is accepted at the steady solver's noise floor (weighted
max-norm ``STALL_TOLERANCE``, 1e-8). Continuation: :func:`hydro.numerics.continuation.arclength` (J⁻¹ by the steady
solver's banded LU; ∂F/∂λ by a forward difference in λ of step ``DLAMBDA``).

A fold of this branch in s is a physical statement — no steady state of this model exists for
more dissipative grains (at this grid) — and is reported as such by :class:`SteadyBranch`; it is
a property of the continuum only if it stays put when the grid is refined (compare ``cells``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hydro.numerics.continuation import Branch, arclength
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.numerics.newton import NewtonFailure
from hydro.steady import DEFAULT_STRETCH, STALL_TOLERANCE, _Continuation, density, isothermal_guess, newton
from lfo.core.errors import SolverError
from lfo.core.progress import progress_bar

S_END = 0.999
"""The path ends where s × (largest inelasticity) reaches this (e → 0 would follow)."""
DLAMBDA = 1e-6
"""Forward-difference step in ln s for ∂F/∂λ."""


@dataclass
class SteadyBranch:
    """Points (s, z_CM in m) of the steady branch and its folds (values of s, and e there for a constant law)."""

    s: np.ndarray
    z_cm: np.ndarray
    phi_max: np.ndarray
    folds: list = field(default_factory=list)
    stalled: str | None = None
    cells: int = 0
    effective: bool = False
    e_of_s: object = None

    def describe(self) -> str:
        """One line per fold, as physics."""
        lines = []
        if self.stalled is not None:
            s = self.s[-1]
            where = f"s = {s:.5g}" if self.effective else f"e = {self.e_of_s(s):.5f} (s = {s:.5g})"
            lines.append(f"the branch could not be continued beyond {where} on {self.cells} cells "
                         f"(phi_max = {self.phi_max[-1]:.4f}, z_CM = {1e3 * self.z_cm[-1]:.2f} mm): {self.stalled}")
        elif not self.folds:
            return (f"no fold for s in [{self.s.min():.4g}, {self.s.max():.4g}] on {self.cells} cells: "
                    "the steady state exists along the whole path")
        for fold in self.folds:
            s = math.exp(fold.parameter)
            what = f"s = {s:.5g} times the scene's inelasticities" if self.effective else \
                f"e = {self.e_of_s(s):.5f} (s = {s:.5g})"
            if fold.side == "max":
                lines.append(f"the Leidenfrost state ceases to exist beyond {what} on {self.cells} cells "
                             "(fold; the branch turns back towards smaller s)")
            else:
                lines.append(f"the branch turns again at {what} on {self.cells} cells "
                             "(fold; back towards larger s)")
        return "\n".join(lines)


class ArclengthPath:
    """The steady problem F(x, λ) = 0 on ``grid`` as a function of λ = ln s, ready for
    :func:`hydro.numerics.continuation.arclength`: its start x0 at λ0 = ln s₀ (Newton from the
    isothermal guess at the nearly elastic start), ``residual``, ``jacobian`` (the banded LU of
    ∂F/∂x and the forward difference ∂F/∂λ) and ``accept`` (refreshes the row weights at an
    accepted point). Used by :func:`steady_branch` and by linear_stability.sweep.
    """

    def __init__(self, scene, model: ContinuumModel, grid: Grid) -> None:
        self.path = _Continuation(scene, model, grid)
        self.res = self.path.res
        self.lam0 = math.log(self.path.s_start)
        try:
            self.x0, _, _ = newton(self.res, isothermal_guess(self.path.op_at(self.path.s_start)))
        except NewtonFailure as fail:
            raise SolverError(f"no steady state at the nearly elastic start of the branch: {fail}") from None
        path = self.path
        self.largest = (max(path.eps, path.eps_w) if not path.effective
                        else float(np.exp(path.op.inelasticity_table.max())))

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray:
        if math.exp(lam) * self.largest >= 1.0:    # e would be imaginary: not a state (the corrector backs off)
            return np.full(x.size, np.nan)
        self.path.op_at(math.exp(lam))
        return self.res.full(x)

    def jacobian(self, x: np.ndarray, lam: float):
        F = self.residual(x, lam)
        try:
            solve = self.res.linearisation(x, F[:-1])
        except NewtonFailure as fail:
            raise np.linalg.LinAlgError(str(fail)) from None
        F_lam = (self.residual(x, lam + DLAMBDA) - F) / DLAMBDA
        self.path.op_at(math.exp(lam))
        return solve, F_lam

    def accept(self, x: np.ndarray, lam: float) -> None:
        self.path.op_at(math.exp(lam))
        self.res.set_weights(x)

    def follow(self, lam_max: float, step: float, max_points: int, progress=None) -> Branch:
        """The branch from (x0, λ0) towards larger λ until λ >= ``lam_max`` or back below λ0, by
        :func:`hydro.numerics.continuation.arclength` (first step ``step``, at most 10× that; a stalled corrector
        ends it with the reason in ``Branch.stalled``); ``progress(x, λ)`` at each accepted point,
        default :meth:`accept`."""
        lam0 = self.lam0
        return arclength(self.residual, self.jacobian, self.x0, lam0, direction=1.0, step=step, max_step=10 * step,
                         stop=lambda x, lam: lam >= lam_max or lam < lam0 - 1e-9, max_points=max_points,
                         progress=self.accept if progress is None else progress, tol=STALL_TOLERANCE,
                         fold_tolerance=1e-3, on_stall="return")


def steady_branch(scene, model: ContinuumModel | None = None, cells: int = 800, s_max: float = 2.0,
                  step: float = 5.0, max_points: int = 400, progress: bool = True) -> SteadyBranch:
    """Continue the steady branch from nearly elastic grains to s = ``s_max`` (or until it returns below s₀).

    ``s_max`` is clipped where the most inelastic contact would reach e² = 1 − S_END.
    """
    model = model if model is not None else ContinuumModel()
    grid = Grid.stretched(scene.container.height, cells, DEFAULT_STRETCH)
    problem = ArclengthPath(scene, model, grid)
    path, x0, lam0 = problem.path, problem.x0, problem.lam0
    largest = problem.largest
    s_max = min(s_max, S_END / largest) if largest > 0 else s_max

    z = grid.centres
    bar = progress_bar(total=None, desc="steady branch", disable=not progress, unit="pt")
    zcm, phi_max = [], []
    grain_volume = math.pi * scene.grains.diameter ** 3 / 6.0

    def record(x, lam):
        n = density(x[: grid.cells], path.op)
        zcm.append(float(np.dot(n * grid.widths, z) / np.dot(n, grid.widths)))
        phi_max.append(float(grain_volume * n.max()))
        problem.accept(x, lam)
        bar.update(1)
        bar.set_postfix(s=f"{math.exp(lam):.4g}", z_cm_mm=f"{1e3 * zcm[-1]:.2f}")

    record(x0, lam0)
    branch = problem.follow(math.log(s_max), step, max_points, progress=record)
    bar.close()
    s = np.exp(branch.parameters)
    eps = path.eps
    return SteadyBranch(s=s, z_cm=np.array(zcm), phi_max=np.array(phi_max), folds=branch.folds,
                        stalled=branch.stalled, cells=cells, effective=path.effective,
                        e_of_s=lambda v: math.sqrt(max(1.0 - v * eps, 0.0)))
