"""Steady states for the points of a sweep: the plain continuation, then pseudo-arclength, on more cells.

The eigen route of ``lfo sweep`` (:mod:`lfo.app.sweep.tasks`; the paper-range sweep is
``sweeps/eigen_paper.toml``) solves each point's steady state with :func:`point_steady`:
:func:`hydro.steady.steady` (its continuation in the inelasticity) on ``cells`` stretched cells;
where that fails, the pseudo-arclength continuation of the same path (:func:`steady_by_arclength`,
:mod:`hydro.numerics.continuation`), which passes folds of the path in s that the plain continuation cannot;
then both again on twice the cells. A point whose branch turns back before s = 1 (a fold: no
Leidenfrost state of the model there) raises SolverError with that message.
"""

from __future__ import annotations

import math

from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.numerics.newton import NewtonFailure
from hydro.steady import DEFAULT_STRETCH, _build, newton, steady
from hydro.steady_branch import ArclengthPath
from lfo.core.errors import SolverError

ARCLENGTH_STEP = 5.0
"""First arclength step of :func:`steady_by_arclength` (the units of hydro.steady_branch)."""


def steady_by_arclength(scene, model: ContinuumModel, cells: int, max_points: int = 400):
    """The steady state at s = 1 by pseudo-arclength continuation in λ = ln s from the nearly
    elastic start (the path of :func:`hydro.steady.steady`; :mod:`hydro.steady_branch` follows
    the same branch). Raises SolverError at a fold before s = 1 or when the corrector stalls."""
    problem = ArclengthPath(scene, model, Grid.stretched(scene.container.height, cells, DEFAULT_STRETCH))
    branch = problem.follow(0.0, ARCLENGTH_STEP, max_points)
    x, lam = branch.points[-1]
    if lam < 0.0:
        why = branch.stalled or (f"the branch folds at s = {math.exp(branch.folds[0].parameter):.4g}"
                                 if branch.folds else "the branch did not reach s = 1")
        raise SolverError(f"no steady state by arclength on {cells} cells: {why}")
    path = problem.path
    path.op_at(1.0)
    try:
        x, it, norm = newton(problem.res, x)
    except NewtonFailure as fail:
        raise SolverError(f"no steady state by arclength on {cells} cells: Newton at s = 1 failed ({fail})") from None
    return _build(path.op, x, {"newton_iterations": it, "continuation_steps": len(branch.points),
                               "residual": norm, "s_start": path.s_start, "arclength": 1})


def point_steady(scene, model: ContinuumModel, cells: int):
    """(steady state, method, cells): the plain continuation, then arclength, on cells and 2 × cells;
    SolverError with every attempt's message when all fail."""
    errors = []
    for n_cells in (cells, 2 * cells):
        for method, solve in (("continuation", lambda: steady(scene, model, cells=n_cells)),
                              ("arclength", lambda: steady_by_arclength(scene, model, n_cells))):
            try:
                return solve(), method, n_cells
            except SolverError as exc:
                errors.append(f"{method} on {n_cells} cells: {exc}")
    raise SolverError(" | ".join(errors))
