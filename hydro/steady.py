"""The steady state of the continuum: u = 0, hydrostatic and energy balance (docs/physics.md §4.1).

With u = 0 the operator of :mod:`hydro.fv_operator` reduces to
    momentum (interior faces):  −(p_k − p_{k−1})/Δz_k − m n_k g = 0,
    energy (cells):             −(q_{i+1} − q_i)/Δz_i − (3/2) n_i ζ_i T_i − Q_side,i = 0,
and the mass constraint Σ_i n_i Δz_i = N/(L_x L_y) closes the system (the discrete mass
equation is satisfied identically). The residual is evaluated by the shared operator itself,
so the steady state is an exact zero of ``op.rhs`` (what the linear-mode analysis needs).

Unknowns: x = (u_i, ln T_i) with u = ln(n/(n_c − n)), n_c the density of φ_c (where χ
diverges): 0 < n < n_c by construction, u ≈ ln n in the near-vacuum under the lid (where n
falls by tens of decades, resolved to full relative precision), and no Newton step can push
the plug through close packing.

Newton: Jacobian by coloured differences (6 residual evaluations, written straight into
LAPACK's banded storage), banded LU with the dense mass row by Sherman–Morrison, damping
by Deuflhard's natural monotonicity test; convergence measured on the weighted residual
(momentum rows relative to m g n, energy rows relative to the local energy throughput).
A Newton step re-uses the evaluation of its accepted line-search point for the new weights.

Continuation (``steady``): the inelasticities ε = 1 − e² and ε_w = 1 − e_w² are scaled by
s, from a nearly elastic s₀ (ε F² ≈ 1e-2, where the column is a nearly isothermal
atmosphere whose temperature follows from one scalar energy balance) up to s = 1, with
adaptive steps in ln s. For the thermal bottom wall the same path is used (at s → 0 the
column is isothermal at T0). The predictor is the secant in ln s with both profiles
registered on the plug's upper edge (the coldest cell): along the path that edge is a front
a few cells wide that moves down by ~150 cells of the default grid, and a plain secant blurs
it instead of moving it, leaving Newton to drag it a cell or two per iteration. Intermediate
points are solved to ``PATH_TOLERANCE`` only (each is the next step's start), s = 1 to
``TOLERANCE``.

Grid sequencing. On grids of more than ``COARSE_CELLS`` cells the path is followed on
``COARSE_CELLS`` cells placed anew at every step by equidistributing |d(u, ln T)/dz| (≈ m g/T,
the inverse barometric length) plus its mean over the column, on the predicted profile; the
state at s = 1 is then interpolated (ln n, ln T) onto the requested grid, where Newton needs
4–6 iterations. If either stage fails, the continuation runs on the requested grid itself, so
what a grid can and cannot solve, and the failure message, are those of that grid.

Resolution. The plug's upper edge is the finest feature: its barometric length T/(m g)
falls to ≈ d/10 at e ≈ 0.93, and a grid that does not resolve it makes Newton's Jacobian
singular — a spurious fold of the branch, which moves with the grid: for the default scene
the continuation stops at e ≈ 0.974, 0.96, 0.942 on 100, 200, 400 stretched cells, reaches
e = 0.93 on 600 and 800 (the default) cells and e = 0.91 on 1600. 200 cells adapted as above
do reach s = 1 for the default scene (F = 8, 12; and F = 8, 12, 16 with the main job's model),
100 do not. A SolverError at a continuation step therefore usually means: more cells.

Failures raise :class:`lfo.core.errors.SolverError` saying what happened and where: the
packing fraction reaching φ_c at a height z, or Newton failing at a continuation step e.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq
from scipy.special import expit

from hydro.physics import closures as cl
from hydro.fv_operator import (BOTTOM_FLUX, BOTTOM_KINETIC, BOTTOM_THERMAL, D_DISS, D_KAPPA, D_Q, D_SIDE, D_T,
                                N_DIAG, P_E, P_EPS_SCALE, P_EW, FVOperator, evaluate)
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.numerics.banded_lu import BandedLU, factor_storage
from hydro.numerics.newton import NewtonFailure
from hydro.numerics.newton import newton as damped_newton
from hydro.physics.plate_input import kinetic_plate_flux
from hydro.numerics.sparse_jacobian import ColouredDifferences, band_colours, band_pattern
from lfo.core.errors import SolverError

DEFAULT_CELLS = 800
"""Enough for the default scene at e = 0.93 (400 stretched cells are not, 600 are)."""
DEFAULT_STRETCH = 20.0
TOLERANCE = 1e-10
"""Newton stops when the weighted residual's max-norm is below this."""
STALL_TOLERANCE = 1e-8
"""Accepted when round-off stalls the line search (the residual's noise floor is ≈ 1e-12)."""
MAX_NEWTON = 15
PATH_TOLERANCE = 1e-3
"""Newton tolerance of the intermediate continuation points: each is only the next step's start."""
PATH_MAX_NEWTON = 7
EASY_NEWTON = 4
"""Newton iterations at an intermediate point: at most; at most for the next step to grow."""
COARSE_CELLS = 200
"""Cells of the solution-adapted grids of the continuation before a larger grid (grid sequencing)."""
MONITOR_CELLS = 1000
"""Cells of the stretched reference grid on which the adapted grids are placed."""
MAX_LOG_STEP = 40.0
"""Largest change of u or ln T in one Newton step."""
START_EPS_F2 = 1e-2
"""ε F² of the first continuation step (nearly elastic, nearly isothermal)."""
MIN_LOG_STEP = 1e-3
INITIAL_LOG_STEP = 0.5
MAX_LOG_STEP_S = 2.0
"""Continuation steps in ln s: first, largest."""
ENERGY_WEIGHT_FLOOR = 1e-4
CONDUCTION_ROUND_OFF = 1e-6
"""Energy rows are weighted by 1/(local throughput + ENERGY_WEIGHT_FLOOR × the column's mean
throughput + CONDUCTION_ROUND_OFF × κT/Δz²): in the near-vacuum under the lid and in nearly
isothermal regions the local balance is a difference of nearly equal conductive fluxes, whose
round-off (≈ 1e-16 κT/Δz²) must not count as a residual."""


@dataclass(frozen=True)
class SteadyState:
    """A steady Leidenfrost (or not) state. Lengths in m, T in J, n in m⁻³, p in Pa."""

    z: np.ndarray
    n: np.ndarray
    T: np.ndarray
    phi: np.ndarray
    p: np.ndarray
    z_cm: float
    z_density_max: float
    is_leidenfrost: bool
    T_plate: float
    heat_flux_plate: float
    operator: FVOperator = field(repr=False)
    state: np.ndarray = field(repr=False)
    diagnostics: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-ready scalars (SI, plus T in units of m g d)."""
        sc = self.operator.scene
        mgd = sc.mass * sc.driving.gravity * sc.grains.diameter
        return {"z_cm": self.z_cm, "z_density_max": self.z_density_max,
                "is_leidenfrost": self.is_leidenfrost, "phi_max": float(self.phi.max()),
                "T_plate": self.T_plate, "T_plate_over_mgd": self.T_plate / mgd,
                "heat_flux_plate": self.heat_flux_plate, "cells": int(self.z.size),
                "model": {k: v for k, v in vars(self.operator.model).items()},
                **{k: v for k, v in self.diagnostics.items() if np.isscalar(v)}}


def _n_bound(op: FVOperator) -> float:
    """The number density at which χ diverges: φ_c (Torquato form) or φ = 1 (pure CS)."""
    phi_top = op.model.phi_close if op.model.chi_form == "torquato" else 1.0
    return phi_top / (math.pi * op.scene.grains.diameter ** 3 / 6.0)


def density(u: np.ndarray, op: FVOperator) -> np.ndarray:
    """n from the density unknown u = ln(n/(n_c − n)): n = n_c e^u/(1 + e^u), 0 < n < n_c."""
    return _n_bound(op) * expit(u)


def density_unknown(n: np.ndarray, op: FVOperator) -> np.ndarray:
    """u = ln(n/(n_c − n)), the inverse of :func:`density`."""
    return np.log(n) - np.log(_n_bound(op) - n)


class SteadyResidual:
    """F(x) = 0 of the steady state on an operator, x = (u, ln T) of the N cells, u = ln(n/(n_c − n))."""

    def __init__(self, op: FVOperator) -> None:
        self.op = op
        self.N = op.n_cells
        self.target_mass = op.mass_per_area
        self._layout = _band_layout(self.N)
        self.weights = np.ones(2 * self.N - 1)
        self._no_stress, self._no_heat = np.zeros(self.N), np.zeros(self.N - 1)
        self._out = np.empty(op.n_state)
        self._diag = np.zeros((N_DIAG, self.N + 1))
        self._rows = self._key = None

    def local(self, x: np.ndarray) -> np.ndarray:
        """The 2N − 1 local rows (momentum, energy) of f at u = 0, weighted."""
        return self._evaluate(x) * self.weights

    def _evaluate(self, x: np.ndarray) -> np.ndarray:
        """The unweighted local rows at x, with the fields in ``self._diag``: one call of the shared
        kernel (``fv_operator.evaluate``), or none when x and the parameters are those of the last call
        (a Newton step re-weights and re-uses the point its line search has just evaluated)."""
        op = self.op
        if self._key is not None and np.array_equal(x, self._key[0]) and np.array_equal(op.params, self._key[1]):
            return self._rows
        N = self.N
        y = op.state(density(x[:N], op), np.exp(x[N:]))
        evaluate(0.0, y, *op.kernel_args, self._no_stress, self._no_heat, self._out, self._diag)
        self._rows = self._out[op.momentum_slice.start:].copy()        # momentum rows, then energy rows
        self._key = (x.copy(), op.params.copy())
        return self._rows

    def set_weights(self, x: np.ndarray) -> None:
        """Freeze the row weights at x: 1/(m g n_face) and 1/(local energy throughput)."""
        N = self.N
        op = self.op
        self._evaluate(x)
        diag = self._diag
        n = density(x[:N], op)
        nf = op.grid.to_faces(n)
        g = op.scene.driving.gravity
        q = np.abs(diag[D_Q, : N + 1])
        widths = op.grid.widths
        local = diag[D_DISS, :N] + diag[D_SIDE, :N] + (q[:-1] + q[1:]) / widths
        floor = ENERGY_WEIGHT_FLOOR * np.dot(local, widths) / op.grid.height
        conduction = CONDUCTION_ROUND_OFF * diag[D_KAPPA, :N] * diag[D_T, :N] / widths ** 2
        self.weights = np.concatenate([1.0 / (op.scene.mass * g * nf), 1.0 / (local + floor + conduction)])

    def full(self, x: np.ndarray) -> np.ndarray:
        """All 2N rows: local rows and the relative mass defect (Σ n Δz − M)/M."""
        N = self.N
        mass = np.dot(density(x[:N], self.op), self.op.grid.widths)
        return np.append(self.local(x), mass / self.target_mass - 1.0)

    def linearisation(self, x: np.ndarray, f_local: np.ndarray):
        """A solver of J(x) Δ = r (J = ∂F/∂x, 2N × 2N): coloured differences for the local rows,
        the exact dense mass row; banded LU (LAPACK gbsv) with the mass row by Sherman–Morrison.

        In the interleaved ordering the local rows plus a unit last row form a banded B; the
        mass row c differs from that last row by w = c − e_last, so
        J⁻¹r = B⁻¹r − B⁻¹e_last (wᵀB⁻¹r)/(1 + wᵀB⁻¹e_last). Returns ``solve(r) -> Δ``.
        """
        N = self.N
        layout = self._layout
        ab = np.zeros((layout.lower + layout.upper + 1, 2 * N))
        ab[layout.band_index] = layout.differences.entries(self.local, x, np.ones_like(x), f0=f_local)
        last = 2 * N - 1
        ab[layout.upper, last] = 1.0                                  # B's last row: e_last
        n = density(x[:N], self.op)
        w = np.zeros(2 * N)
        w[layout.interleave[:N]] = n * (1.0 - n / _n_bound(self.op)) * self.op.grid.widths / self.target_mass
        w[last] -= 1.0
        factor = lu_banded_factor(ab, layout.lower, layout.upper)
        unit = np.zeros(2 * N)
        unit[last] = 1.0
        b_unit = factor(unit)
        denominator = 1.0 + np.dot(w, b_unit)
        if not np.isfinite(denominator) or denominator == 0.0:
            raise NewtonFailure("singular Jacobian (mass row)", x)

        rows = layout.row_order

        def solve(r: np.ndarray) -> np.ndarray:
            rr = np.empty_like(r)
            rr[rows] = r[:-1]
            rr[last] = r[-1]
            b_r = factor(rr)
            out = b_r - b_unit * (np.dot(w, b_r) / denominator)
            return out[layout.interleave]

        return solve


@dataclass(frozen=True)
class _BandLayout:
    """Where the Jacobian of :class:`SteadyResidual` on N cells lives in banded storage (depends on N only).

    The coloured differences (6 colours) are taken on x = (u, ln T) and rows (momentum faces 1 … N−1,
    energy cells); the LU works with unknowns and rows interleaved cell by cell — unknowns
    (u_0, lnT_0, u_1, lnT_1, …), rows (energy_0, momentum_1, energy_1, …) — where J is banded.
    """

    differences: ColouredDifferences
    lower: int
    upper: int
    band_index: tuple
    interleave: np.ndarray
    """unknown → position"""
    row_order: np.ndarray
    """local row → position"""


@lru_cache(maxsize=16)
def _band_layout(N: int) -> _BandLayout:
    cols = np.concatenate([np.arange(N), np.arange(N)])
    kinds = np.concatenate([np.zeros(N), np.ones(N)]).astype(np.int64)
    rows = np.concatenate([np.arange(1, N), np.arange(N)])   # momentum faces 1..N-1, energy cells
    differences = ColouredDifferences(band_pattern(rows, cols, 1), band_colours(cols, kinds, 1))
    pattern = differences.pattern
    col_of_entry = np.repeat(np.arange(2 * N), np.diff(pattern.indptr))
    row_of_entry = pattern.indices
    new_col = np.where(col_of_entry < N, 2 * col_of_entry, 2 * (col_of_entry - N) + 1)
    new_row = np.where(row_of_entry < N - 1, 2 * row_of_entry + 1, 2 * (row_of_entry - (N - 1)))
    upper = int(np.max(new_col - new_row))
    lower = int(max(np.max(new_row - new_col), 1))
    return _BandLayout(differences, lower, upper, (upper + new_row - new_col, new_col),
                       np.concatenate([2 * np.arange(N), 2 * np.arange(N) + 1]),
                       np.concatenate([2 * np.arange(N - 1) + 1, 2 * np.arange(N)]))


def lu_banded_factor(ab: np.ndarray, lower: int, upper: int):
    """A solver of the band matrix ``ab`` (LAPACK band storage, ``lower`` + ``upper`` + 1 rows),
    by :class:`hydro.numerics.banded_lu.BandedLU`; NewtonFailure when it is singular."""
    storage = factor_storage(lower, upper, ab.shape[1])
    storage[lower:, :] = ab
    lu = BandedLU(storage, lower, upper)
    if lu.singular:
        raise NewtonFailure(f"singular Jacobian (LAPACK dgbtrf info {lu.info})", np.zeros(1))
    return lu.solve


def newton(res: SteadyResidual, x0: np.ndarray, tol: float = TOLERANCE, max_iter: int = MAX_NEWTON):
    """:func:`hydro.numerics.newton.newton` with the steady solver's tolerances and step bound."""
    return damped_newton(res, x0, tol, max_iter, STALL_TOLERANCE, MAX_LOG_STEP)


def isothermal_guess(op: FVOperator) -> np.ndarray:
    """x = (u, ln T) of the isothermal barometric column whose global energy balance holds.

    For the flux wall (and the kinetic plate, with its flux in place of J): T solves J(n_w(T), T) = ∫ [(3/2) n ζ T + Q_side] dz over the barometric
    profile n ∝ exp(−m g z/T) with ∫ n dz = N/A (closures of :mod:`hydro.physics.closures`). For the
    thermal wall T = T0; for walls that only remove energy the hottest bracket end is used.
    """
    from hydro.fv_operator import P_BOTTOM, P_DIAMETER, P_MASS, P_PHI_C, P_PHI_F, P_SIDE_PA, P_TWALL, P_VPLATE
    par = op.params
    m, d, g = par[P_MASS], par[P_DIAMETER], op.scene.driving.gravity
    z, dz = op.grid.centres, op.grid.widths

    def profile(T):
        lam = T / (m * g)
        n = np.exp(-(z - z[0]) / lam)
        return n * op.mass_per_area / np.dot(n, dz)

    def balance(lnT):
        T = math.exp(lnT)
        n = profile(T)
        phi = math.pi * d ** 3 / 6.0 * n
        c = cl.chi(phi, par[P_PHI_F], par[P_PHI_C])
        e, e_w = (float(v) for v in op.restitutions(T))
        p = n * T * cl.pressure_star(phi, e, c)
        loss = 1.5 * n * T * cl.cooling_rate(n, T, m, d, cl.zeta_star(e, c))
        loss = loss + cl.sidewall_loss(p, T, m, e_w, par[P_SIDE_PA])
        n_contact = n[0] * cl.pressure_star(phi[0], e, c[0])
        flux = kinetic_plate_flux if par[P_BOTTOM] == BOTTOM_KINETIC else cl.plate_flux
        gain = flux(n_contact, T, m, e_w, par[P_VPLATE])
        return math.log(max(gain, 1e-300)) - math.log(np.dot(loss, dz))

    if par[P_BOTTOM] == BOTTOM_THERMAL:
        T = par[P_TWALL]
    elif par[P_BOTTOM] in (BOTTOM_FLUX, BOTTOM_KINETIC):
        # coldest bracket end: the barometric layer no denser than phi = 0.1 at the plate
        lam_min = op.mass_per_area * math.pi * d ** 3 / 6.0 / 0.1
        lo = math.log(m * g * lam_min)
        hi = math.log(m * g * lam_min) + 60.0
        if not balance(lo) > 0.0 > balance(hi):
            raise SolverError("no isothermal start for the continuation: the plate's energy flux does not "
                              "balance the dissipation for any temperature of a dilute column")
        T = math.exp(brentq(balance, lo, hi, xtol=1e-12))
    else:
        T = m * g * op.grid.height
    return np.concatenate([density_unknown(profile(T), op), np.full(op.n_cells, math.log(T))])


def steady(scene, model: ContinuumModel | None = None, cells: int = DEFAULT_CELLS,
           grid: Grid | None = None, initial: SteadyState | None = None) -> SteadyState:
    """The steady state of ``scene`` under ``model`` (default :class:`ContinuumModel`).

    ``grid`` defaults to ``Grid.stretched(container height, cells, 20)``. ``initial``: a steady
    state of a nearby scene or model (a sweep's previous point): Newton starts from it, on its
    grid unless ``grid`` is given, and falls back to the continuation when that fails.
    Grids of more than ``COARSE_CELLS`` cells are reached by grid sequencing (the continuation
    on ``COARSE_CELLS`` solution-adapted cells, then Newton on the grid), with the continuation
    on the grid itself as the fallback. Raises SolverError when no steady state is found (see
    the module docstring). A ``two_temperature`` model is solved by
    :func:`hydro.steady_two_temperature.steady_two_temperature` (``initial`` is not used there).
    """
    model = model if model is not None else ContinuumModel()
    if model.plate_motion:
        raise SolverError("model.plate_motion = True has no steady state (the base state is periodic); "
                          "use plate_motion = False with bottom = 'flux' or 'thermal'")
    if model.two_temperature:
        from hydro.steady_two_temperature import steady_two_temperature

        return steady_two_temperature(scene, model, cells, grid)
    height = scene.container.height
    if initial is not None and abs(initial.operator.grid.height - height) <= 1e-12 * height:
        warm = _solve_from(scene, model, grid if grid is not None else initial.operator.grid, initial)
        if warm is not None:
            op, x, it, norm = warm
            return _build(op, x, {"newton_iterations": it, "continuation_steps": 0,
                                  "residual": norm, "s_start": 1.0, "warm_start": 1})
    grid = grid if grid is not None else Grid.stretched(height, cells, DEFAULT_STRETCH)
    if grid.cells > COARSE_CELLS:
        try:
            op, x, info = _follow_path(scene, model, lambda profile: _coarse_grid(height, profile))
        except SolverError:
            pass                                   # the continuation on the grid itself says why
        else:
            fine = _solve_from(scene, model, grid, _build(op, x, {}))
            if fine is not None:
                op, x, it, norm = fine
                info.update({"newton_iterations": info["newton_iterations"] + it, "residual": norm,
                             "coarse_cells": COARSE_CELLS, "target_newton_iterations": it})
                return _build(op, x, info)
    op, x, info = _follow_path(scene, model, lambda profile: grid)
    return _build(op, x, info)


def _follow_path(scene, model: ContinuumModel, grid_for):
    """The continuation in ln s from the nearly elastic s₀ to s = 1 (module docstring).

    ``grid_for(profile)`` gives the grid of each step (``profile`` is the predicted state as a
    function of z, None for the start): a fixed grid, or one adapted to the prediction. The
    predictor is the secant in ln s registered on the plug's edge (:func:`_predict`);
    intermediate points are solved to ``PATH_TOLERANCE``, s = 1 to ``TOLERANCE``. Returns
    (operator at s = 1, x, info); raises SolverError (:func:`_failure`) when a step fails.
    """
    path = _Continuation(scene, model, grid_for(None))
    s0 = path.s_start
    x = isothermal_guess(path.op_at(s0))
    try:
        x, it, norm = newton(path.res, x, tol=TOLERANCE if s0 >= 1.0 else PATH_TOLERANCE)
    except NewtonFailure as fail:
        raise _failure(path.op, fail, f"the nearly elastic start ({path.describe()})") from None
    iterations, steps = it, 0
    log_s = math.log(s0)
    history = [(log_s, path.op.grid.centres, x)]
    step = INITIAL_LOG_STEP
    height = scene.container.height
    while log_s < 0.0:
        trial = min(0.0, log_s + step)
        last = trial == 0.0
        profile = _predict(history, trial, height)
        grid = grid_for(profile)
        if grid is not path.op.grid:
            path = _Continuation(scene, model, grid)
        path.op_at(math.exp(trial))
        try:
            x_new, it, norm = newton(path.res, profile(grid.centres), tol=TOLERANCE if last else PATH_TOLERANCE,
                                     max_iter=MAX_NEWTON if last else PATH_MAX_NEWTON)
        except NewtonFailure as fail:
            step *= 0.5
            if step < MIN_LOG_STEP:
                raise _failure(path.op, fail, f"continuation step {steps + 1} ({path.describe()}) on "
                               f"{grid.cells} cells") from None
            continue
        iterations += it
        steps += 1
        log_s = trial
        history = [history[-1], (log_s, grid.centres, x_new)]
        step = min(step * (1.5 if it <= EASY_NEWTON else 1.0), MAX_LOG_STEP_S)
    path.op_at(1.0)
    return path.op, history[-1][2], {"newton_iterations": iterations, "continuation_steps": steps,
                                     "residual": norm, "s_start": s0}


def _predict(history, trial: float, height: float):
    """The state predicted at ln s = ``trial`` from the last two points of ``history``, as a function of z.

    ``history``: [(ln s, cell centres z (m), x = (u, ln T))]. The secant in ln s, taken with both
    profiles registered on the plug's cold upper edge (:func:`_plug_edge`, extrapolated along
    the secant too): the edge is a front a few cells wide that moves by many cells along the
    path, and a plain secant would blur it instead of moving it. Each profile is mapped
    piecewise linearly in z (0 and H fixed, its edge onto the predicted edge). Without an
    interior edge in both profiles it is the plain secant; from one point, that point.
    """
    if len(history) == 1:
        _, z, x = history[0]
        return lambda zq: _resample(zq, z, x)
    (l1, z1, x1), (l2, z2, x2) = history[-2:]
    r = (trial - l2) / (l2 - l1)
    e1, e2 = _plug_edge(z1, x1[z1.size:]), _plug_edge(z2, x2[z2.size:])
    edge = None if e1 is None or e2 is None else e2 + r * (e2 - e1)
    if edge is None or not 0.0 < edge < height:
        return lambda zq: (1.0 + r) * _resample(zq, z2, x2) - r * _resample(zq, z1, x1)

    def registered(zq, e_old):
        """Where a profile with its edge at e_old has what the prediction has at zq."""
        return np.where(zq <= edge, zq * (e_old / edge), e_old + (zq - edge) * ((height - e_old) / (height - edge)))

    return lambda zq: (1.0 + r) * _resample(registered(zq, e2), z2, x2) - r * _resample(registered(zq, e1), z1, x1)


def _plug_edge(z: np.ndarray, log_T: np.ndarray) -> float | None:
    """Height (m) of the interior minimum of T — the cold upper edge of the plug — or None.

    The vertex of the parabola through the coldest cell and its two neighbours (sub-cell).
    """
    i = int(np.argmin(log_T))
    if i == 0 or i == z.size - 1:
        return None
    (z0, z1, z2), (f0, f1, f2) = z[i - 1:i + 2], log_T[i - 1:i + 2]
    slope = (f1 - f0) / (z1 - z0)
    curvature = ((f2 - f1) / (z2 - z1) - slope) / (z2 - z0)
    if not curvature > 0.0:
        return float(z1)
    return float(min(max(0.5 * (z0 + z1) - 0.5 * slope / curvature, z0), z2))


def _resample(zq: np.ndarray, z: np.ndarray, x: np.ndarray) -> np.ndarray:
    """x = (u, ln T) given at centres z, at the heights zq (linear, extrapolated beyond the ends)."""
    N = z.size
    return np.concatenate([_interp_extrapolate(zq, z, x[:N]), _interp_extrapolate(zq, z, x[N:])])


def _coarse_grid(height: float, profile) -> Grid:
    """``COARSE_CELLS`` cells equidistributing |d(u, ln T)/dz| + its mean (half the cells follow
    the profile's arclength, half are uniform) on the predicted ``profile``; stretched at the start.

    |du/dz| ≈ m g/T is the inverse barometric length, so the cells follow the thinnest layers —
    the plug's upper edge above all, whose under-resolution is what stops a continuation on a
    coarse stretched grid (module docstring).
    """
    if profile is None:
        return Grid.stretched(height, COARSE_CELLS, DEFAULT_STRETCH)
    ref = _monitor_reference(height)
    z = ref.centres
    x = profile(z)
    N = z.size
    slope = np.hypot(np.gradient(x[:N], z), np.gradient(x[N:], z))
    mean = ref.integrate(slope) / height
    return Grid.equidistributed(COARSE_CELLS, ref, slope + (mean if mean > 0.0 else 1.0 / height))


@lru_cache(maxsize=8)
def _monitor_reference(height: float) -> Grid:
    """The fine grid on which :func:`_coarse_grid` samples its monitor."""
    return Grid.stretched(height, MONITOR_CELLS, DEFAULT_STRETCH)


def _solve_from(scene, model: ContinuumModel, grid: Grid, initial: SteadyState):
    """Newton on ``grid`` at the target parameters from ``initial``'s profile (interpolated in
    ln n and ln T, rescaled to the scene's mass): (operator, x, iterations, residual), or None."""
    op = FVOperator(scene, model, grid)
    res = SteadyResidual(op)
    z = grid.centres
    n0 = np.exp(_interp_extrapolate(z, initial.z, np.log(initial.n)))
    n0 *= op.mass_per_area / np.dot(n0, grid.widths)
    if np.any(n0 >= _n_bound(op)):
        return None
    x0 = np.concatenate([density_unknown(n0, op), _interp_extrapolate(z, initial.z, np.log(initial.T))])
    try:
        x, it, norm = newton(res, x0)
    except NewtonFailure:
        return None
    return op, x, it, norm


class _Continuation:
    """The operator and residual along the path ε → s ε, ε_w → s ε_w (s₀ → 1).

    With ``inelasticity = "effective"`` the whole ε_eff(T) laws are scaled (``P_EPS_SCALE``),
    and the start uses their largest value (the cap, 1 − r_min², for the power law).
    """

    def __init__(self, scene, model: ContinuumModel, grid: Grid) -> None:
        self.op = FVOperator(scene, model, grid)
        self.res = SteadyResidual(self.op)
        self.effective = model.inelasticity == "effective"
        self.e_target, self.ew_target = self.op.params[P_E], self.op.params[P_EW]
        self.eps = 1.0 - self.e_target ** 2
        self.eps_w = 1.0 - self.ew_target ** 2
        if self.effective:
            biggest = float(np.exp(self.op.inelasticity_table.max()))
        else:
            biggest = max(self.eps, self.eps_w)
        self.s_start = min(1.0, START_EPS_F2 / (biggest * scene.layers ** 2)) if biggest > 0 else 1.0

    def op_at(self, s: float) -> FVOperator:
        if self.effective:
            self.op.params[P_EPS_SCALE] = s
        else:
            self.op.params[P_E] = math.sqrt(1.0 - s * self.eps)
            self.op.params[P_EW] = math.sqrt(1.0 - s * self.eps_w)
        return self.op

    def describe(self) -> str:
        """Where the path is, for messages."""
        if self.effective:
            return f"s = {self.op.params[P_EPS_SCALE]:.6f} of the scene's effective inelasticities"
        return f"e = {self.op.params[P_E]:.6f}, e_w = {self.op.params[P_EW]:.6f}; target e = {self.e_target:.4f}"


def _interp_extrapolate(z: np.ndarray, zp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """Linear interpolation, linear extrapolation beyond the end samples."""
    out = np.interp(z, zp, fp)
    lo, hi = z < zp[0], z > zp[-1]
    out[lo] = fp[0] + (z[lo] - zp[0]) * (fp[1] - fp[0]) / (zp[1] - zp[0])
    out[hi] = fp[-1] + (z[hi] - zp[-1]) * (fp[-1] - fp[-2]) / (zp[-1] - zp[-2])
    return out


def _failure(op: FVOperator, fail: NewtonFailure, where: str) -> SolverError:
    N = op.n_cells
    n = density(fail.x[:N], op)
    phi = math.pi * op.scene.grains.diameter ** 3 / 6.0 * n
    i = int(np.argmax(phi))
    phi_c = op.model.phi_close
    if phi[i] >= 0.98 * phi_c:
        return SolverError(f"no steady state: packing fraction reached phi_c = {phi_c} "
                           f"(phi = {phi[i]:.3f} at z = {1e3 * op.grid.centres[i]:.2f} mm) at {where}")
    return SolverError(f"no steady state: Newton failed at {where}: {fail}; more cells may help "
                       "(the plug's upper edge must be resolved, see hydro.steady)")


def _build(op: FVOperator, x: np.ndarray, info: dict) -> SteadyState:
    N = op.n_cells
    n = density(x[:N], op)
    T = np.exp(x[N:2 * N])
    y = op.state(n, T, T_z=None if op.z_energy_slice is None else np.exp(x[2 * N:]))
    d = op.diagnostics(0.0, y)
    z = op.grid.centres
    phi = math.pi * op.scene.grains.diameter ** 3 / 6.0 * n
    a = z[0] / (z[1] - z[0])
    T_plate = float(T[0] * (T[0] / T[1]) ** a)
    n_plate = float(n[0] * (n[0] / n[1]) ** a)
    i_max = int(np.argmax(n))
    inversion = n[i_max] / n_plate
    dz = op.grid.widths
    info = dict(info)
    info["energy_input"] = float(d["q"][0])
    info["energy_dissipated"] = float(np.dot(d["dissipation"] + d["side_loss"], dz))
    info["side_wall_share"] = float(np.dot(d["side_loss"], dz) / max(info["energy_dissipated"], 1e-300))
    info["density_inversion_ratio"] = float(inversion)
    info["max_rhs_relative"] = float(np.max(np.abs(d["rhs"][op.momentum_slice])
                                            / (op.scene.mass * op.scene.driving.gravity * np.maximum(
                                                n[:-1], n[1:]))))
    return SteadyState(z=z.copy(), n=n, T=T, phi=phi, p=d["p"], z_cm=op.z_cm(y),
                       z_density_max=float(z[i_max]), is_leidenfrost=bool(i_max > 0 and inversion > 1.01),
                       T_plate=T_plate, heat_flux_plate=float(d["q"][0]), operator=op, state=y,
                       diagnostics=info)
