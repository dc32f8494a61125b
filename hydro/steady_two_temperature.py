"""The steady state of the two-temperature continuum (``ContinuumModel(two_temperature=True)``).

At u = 0 the operator of :mod:`hydro.fv_operator` reduces to hydrostatic balance with the vertical
normal stress, −(Π_k − Π_{k−1})/Δz_k − m n_k g = 0 with Π = n T_z + n T (p* − 1), and two energy
balances per cell, those of E and of E_z (docs/physics.md §4.13); with the mass constraint the
unknowns are x = (u_i, ln T_i, ln T_z,i), u = ln(n/(n_c − n)) as in :mod:`hydro.steady`.

Method: the one-temperature steady state of the same model on the same grid (:func:`hydro.steady.steady`,
with its continuation in the inelasticity and its grid sequencing) is the start, with T_z = T. The
relaxation rate ν_R is then multiplied by a factor s that goes from ``START_RELAX_SCALE`` (collisions
relax the anisotropy so fast that the gas is isotropic, the start) down to 1 in steps of
``RELAX_STEP``, each point solved by the damped Newton of :mod:`hydro.numerics.newton` with the
Jacobian from the operator's coloured differences (:meth:`hydro.fv_operator.FVOperator.jacobian`)
and a sparse LU. The rows are weighted as in :class:`hydro.steady.SteadyResidual` (momentum rows
relative to m g n, both energy rows relative to the local energy throughput), the E_z rows like the
E rows of their cell. With ``heat_flux_limit`` the start is the one-temperature state without the bound,
whose strength is first raised from ``START_LIMIT`` to 1 (q_fs divided by it) at the isotropic s. A
SolverError says at which point Newton failed.

The near vacuum. Over the plug the density falls by tens of decades; there both ν_R E_z and the
divergence of the heat flux (a difference of nearly equal conductive fluxes, at round-off) vanish
like n², and the E_z balance fixes T_z only to round-off over ν_R: its Jacobian is singular. In the
cells holding less than ``VACUUM_CUTOFF`` of the densest cell's density (the cells that
:mod:`linear_stability.fv_linearised` treats as quasi-static) the E_z row is replaced by T_z = T;
``diagnostics["vacuum_cells_isotropic"]`` counts them.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from hydro.fv_operator import P_FLUX_LIMIT, P_RELAX_SCALE, FVOperator
from hydro.numerics.newton import NewtonFailure
from hydro.numerics.newton import newton as damped_newton
from hydro.steady import (CONDUCTION_ROUND_OFF, EASY_NEWTON, ENERGY_WEIGHT_FLOOR, MAX_LOG_STEP, MAX_NEWTON, STALL_TOLERANCE,
                          TOLERANCE, _build, _n_bound, density, density_unknown, steady)
from lfo.core.errors import SolverError

START_RELAX_SCALE = 1e3
"""ν_R multiplied by this at the start of the continuation (the isotropic limit)."""
RELAX_STEP = 0.25
"""Largest factor of s per continuation step (s = START_RELAX_SCALE … 1); a failed step is retried with
the square root of its factor, down to MAX_RELAX_FACTOR, and an easy one (at most EASY_NEWTON iterations)
squares it for the next."""
MAX_RELAX_FACTOR = 0.99
START_LIMIT = 1e-3
"""With ``heat_flux_limit``: the bound's strength (q_fs divided by it) at the start of its continuation."""
VACUUM_CUTOFF = 1e-4
"""Cells with n below this fraction of the maximum density take T_z = T (module docstring)."""


class TwoTemperatureResidual:
    """F(x) = 0 of the two-temperature steady state, x = (u, ln T, ln T_z) of the N cells.

    Rows: momentum (faces 1 … N−1), energy E (cells), E_z (cells), weighted, then the relative mass
    defect; the interface :func:`hydro.numerics.newton.newton` expects.
    """

    def __init__(self, op: FVOperator, vacuum: np.ndarray) -> None:
        if op.z_energy_slice is None:
            raise SolverError("TwoTemperatureResidual needs model.two_temperature = True")
        self.op = op
        self.N = op.n_cells
        self.vacuum = np.asarray(vacuum, dtype=bool)
        self.target_mass = op.mass_per_area
        self.weights = np.ones(3 * self.N - 1)

    def _state(self, x: np.ndarray) -> np.ndarray:
        N = self.N
        return self.op.state(density(x[:N], self.op), np.exp(x[N:2 * N]), T_z=np.exp(x[2 * N:]))

    def _rows(self, x: np.ndarray) -> np.ndarray:
        """Momentum, E and E_z rows of f, weighted; ln T_z − ln T in the vacuum's E_z rows."""
        N = self.N
        rows = self.op.rhs(0.0, self._state(x))[self.op.momentum_slice.start:] * self.weights
        rows[2 * N - 1:][self.vacuum] = (x[2 * N:] - x[N:2 * N])[self.vacuum]
        return rows

    def set_weights(self, x: np.ndarray) -> None:
        op, N = self.op, self.N
        d = op.diagnostics(0.0, self._state(x))
        n = density(x[:N], op)
        q = np.abs(d["q"])
        widths = op.grid.widths
        local = d["dissipation"] + d["side_loss"] + (q[:-1] + q[1:]) / widths
        floor = ENERGY_WEIGHT_FLOOR * np.dot(local, widths) / op.grid.height
        conduction = CONDUCTION_ROUND_OFF * d["kappa"] * d["T"] / widths ** 2
        energy = 1.0 / (local + floor + conduction)
        self.weights = np.concatenate([1.0 / (op.scene.mass * op.scene.driving.gravity * op.grid.to_faces(n)),
                                       energy, energy])

    def full(self, x: np.ndarray) -> np.ndarray:
        mass = np.dot(density(x[:self.N], self.op), self.op.grid.widths)
        return np.append(self._rows(x), mass / self.target_mass - 1.0)

    def linearisation(self, x: np.ndarray, f_local: np.ndarray):
        """A sparse-LU solver of J(x) Δ = r, J = ∂F/∂x by the chain rule through y(x)."""
        op, N = self.op, self.N
        y = self._state(x)
        n = y[op.n_slice]
        T = np.exp(x[N:2 * N])
        T_z = np.exp(x[2 * N:])
        J = op.jacobian(0.0, y, central=True)
        rows = np.arange(op.momentum_slice.start, op.n_state)
        dn = n * (1.0 - n / _n_bound(op))
        cells = np.arange(N)
        e0, z0 = op.energy_slice.start, op.z_energy_slice.start
        # y(x): n(u), E = (3/2) n T, E_z = (1/2) n T_z; the momentum stays 0
        Dy = sp.csr_matrix((np.concatenate([dn, 1.5 * T * dn, 1.5 * n * T, 0.5 * T_z * dn, 0.5 * n * T_z]),
                            (np.concatenate([cells, e0 + cells, e0 + cells, z0 + cells, z0 + cells]),
                             np.concatenate([cells, cells, N + cells, cells, 2 * N + cells]))),
                           shape=(op.n_state, 3 * N))
        local = (sp.diags(self.weights) @ (J[rows] @ Dy)).tolil()
        for i in np.flatnonzero(self.vacuum):                 # the vacuum's T_z = T rows
            local.rows[2 * N - 1 + i], local.data[2 * N - 1 + i] = [N + i, 2 * N + i], [-1.0, 1.0]
        local = local.tocsr()
        mass = sp.csr_matrix(np.concatenate([dn * op.grid.widths / self.target_mass, np.zeros(2 * N)])[None, :])
        try:
            lu = splu(sp.vstack([local, mass]).tocsc())
        except RuntimeError as exc:
            raise NewtonFailure(f"singular Jacobian ({exc})", x) from None
        return lu.solve


def steady_two_temperature(scene, model, cells: int, grid=None):
    """The steady state of the two-temperature ``model`` (a :class:`hydro.steady.SteadyState`; module docstring)."""
    isotropic = steady(scene, dataclasses.replace(model, two_temperature=False, heat_flux_limit=False),
                       cells=cells, grid=grid)
    op = FVOperator(scene, model, isotropic.operator.grid)
    x = np.concatenate([density_unknown(isotropic.n, op), np.log(isotropic.T), np.log(isotropic.T)])
    res = TwoTemperatureResidual(op, isotropic.n < VACUUM_CUTOFF * isotropic.n.max())
    op.params[P_RELAX_SCALE] = START_RELAX_SCALE
    iterations, steps = 0, 0
    if model.heat_flux_limit:       # the bound's strength from START_LIMIT to 1, in the isotropic limit
        x, it, st, norm = _continue(op, res, x, P_FLUX_LIMIT, START_LIMIT, 1.0 / RELAX_STEP, "the heat-flux bound")
        iterations, steps = iterations + it, steps + st
    x, it, st, norm = _continue(op, res, x, P_RELAX_SCALE, START_RELAX_SCALE, RELAX_STEP, "the relaxation rate nu_R")
    info = {"newton_iterations": iterations + it, "continuation_steps": steps + st, "residual": norm,
            "isotropic_start_newton_iterations": isotropic.diagnostics.get("newton_iterations", 0),
            "vacuum_cells_isotropic": int(res.vacuum.sum())}
    return _build(op, x, info)


def _continue(op, res, x, index: int, start: float, largest_factor: float, name: str):
    """Newton along op.params[index] from ``start`` to 1 in geometric steps (factor at most ``largest_factor``
    per step, its square root after a failure, its square after an easy step): (x, iterations, steps, norm)."""
    s, factor, iterations, steps = start, largest_factor, 0, 0
    trial = s

    def towards_one(value):
        return min(1.0, value) if largest_factor > 1.0 else max(1.0, value)

    while True:
        op.params[index] = trial
        try:
            x_new, it, norm = damped_newton(res, x, TOLERANCE, MAX_NEWTON, STALL_TOLERANCE, MAX_LOG_STEP)
        except NewtonFailure as fail:
            factor = factor ** 0.5                         # a shorter step in ln s from the last point
            if abs(np.log(factor)) < abs(np.log(MAX_RELAX_FACTOR)):
                raise SolverError(f"no two-temperature steady state: Newton failed at {trial:.4g} x {name} "
                                  f"({fail}); more cells may help") from None
            trial = towards_one(s * factor)
            continue
        x, s = x_new, trial
        iterations += it
        steps += 1
        if s == 1.0:
            return x, iterations, steps, norm
        if it <= EASY_NEWTON:
            factor = factor ** 2 if abs(np.log(factor ** 2)) <= abs(np.log(largest_factor)) else largest_factor
        trial = towards_one(s * factor)
