"""The finite-volume operator of :mod:`hydro.fv_operator`, linearised at a steady state.

``A = ∂f/∂y`` at the steady state ``y0`` (f the FV right-hand side; coloured central
differences, ≈1e-10 relative), in the operator's own variables y = [n, m n u, (3/2) n T],
(and E_z = (1/2) n T_z of the two-temperature gas, which is kept and slaved like E), made dimensionless by the diagonal similarity x = y / s with s = ``op.state_scale(y0)``
(relative perturbations; the eigenvalues do not change, the LU's conditioning does).

The near vacuum. Above the plug the steady density falls by tens of decades (to 1e-26 of
the plug's at the lid). There the linear operator's rates (viscous and conductive
relaxation, ν/Δz² with ν = μ_v/(m n) while μ_v does not vanish as n → 0) reach 1e30 s⁻¹,
and eigenpairs of the full column are round-off (huge residuals, spurious growing modes;
docs/measurements.md §4.4). But those rates are 1e7 and more times the LFO's, so the near vacuum
(cells with n < ``vacuum_cutoff`` × max n) follows the rest quasi-statically:

* its momentum and energy perturbations x_f are eliminated exactly in that limit,
  x_f = −A_ff⁻¹ A_fa x_a, leaving A_eff = A_aa − A_af A_ff⁻¹ A_fa on the kept part
  (relative error |λ|/rate ≲ 1e-7). Physically: the dilute gas is a viscous slab between
  the plug and the lid that drags on the plug, and an insulating one;
* its density perturbations, carrying < 1e-6 of the mass, are held at zero.

The LFO eigenvalue so obtained does not depend on the cutoff and agrees with the nonlinear FV
ring-down of the whole column, while holding the vacuum at rest instead (a wall at the cutoff)
makes σ depend on the cutoff (docs/measurements.md §4.4).

The z_CM functional is δz_CM = Σ_i z_i Δz_i δn_i / Σ_i Δz_i n_i (mass being conserved), the
kick a uniform δu = 1 m/s on the interior faces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from lfo.core.errors import SolverError
from linear_stability.eigen import LinearSystem

DEFAULT_VACUUM_CUTOFF = 1e-6
"""Cells with n below this fraction of the maximum density follow quasi-statically."""


@dataclass(frozen=True)
class FVLinearisation:
    """The linear system of the kept part of the column and how to read its vectors."""

    system: LinearSystem
    op: object             # hydro.fv_operator.FVOperator
    y0: np.ndarray         # steady state (full column)
    keep: np.ndarray       # indices of the kept (dynamic) state components
    fast: np.ndarray       # indices of the quasi-static vacuum components
    slaved: np.ndarray     # x_f = −slaved @ x_a  (A_ff⁻¹ A_fa, dense)
    coupling: object       # A_af (sparse), kept rows × fast columns
    fast_lu: object        # SuperLU of A_ff (None without a vacuum)
    scale: np.ndarray      # y = scale * x, all components
    top_cell: int          # last cell above the density cutoff
    z_top: float           # m, the top face of that cell

    def reduce_forcing(self, forcing: np.ndarray) -> np.ndarray:
        """Forcing columns (full scaled state × k) as seen by the kept part: F_a − A_af A_ff⁻¹ F_f."""
        reduced = forcing[self.keep]
        if self.fast_lu is not None:
            reduced = reduced - self.coupling @ self.fast_lu.solve(forcing[self.fast])
        return reduced

    def state_perturbation(self, vector: np.ndarray) -> np.ndarray:
        """The full-column δy (FV variables) of a kept-part vector, vacuum included."""
        dx = np.zeros(self.op.n_state, dtype=np.result_type(vector, float))
        dx[self.keep] = vector
        dx[self.fast] = -self.slaved @ vector
        return self.scale * dx

    def fields(self, vector: np.ndarray) -> dict[str, np.ndarray]:
        """δn (cells, 1/m³), δu (interior faces, m/s), δT (cells, J) of a mode, whole column."""
        op = self.op
        dy = self.state_perturbation(vector)
        n0, _, T0 = op.fields(self.y0)
        nf = op.grid.to_faces(n0)
        dn = dy[op.n_slice]
        return {"z_cells": op.grid.centres, "z_faces": op.grid.faces[1:-1], "n": dn,
                "u": dy[op.momentum_slice] / (op.scene.mass * nf),
                "T": (dy[op.energy_slice] - 1.5 * T0 * dn) / (1.5 * n0)}


def zcm_functional(op) -> np.ndarray:
    """c with δz_CM = c · δy (m per state unit): the linearised ∫ z n dz / ∫ n dz at fixed mass."""
    c = np.zeros(op.n_state)
    c[op.n_slice] = op.grid.centres * op.grid.widths / op.mass_per_area
    return c


def velocity_kick(op, y: np.ndarray) -> np.ndarray:
    """δy of a uniform upward velocity δu = 1 m/s on the interior faces at fixed n, T (per m/s)."""
    n, _, T = op.fields(y)
    return op.state(n, T, np.ones(op.n_cells - 1)) - op.state(n, T)


def fv_linear_system(op, y0: np.ndarray, vacuum_cutoff: float = DEFAULT_VACUUM_CUTOFF) -> FVLinearisation:
    """``dx/dt = A_eff x`` of the FV operator ``op`` (:class:`hydro.fv_operator.FVOperator`) at ``y0``."""
    if not 0.0 <= vacuum_cutoff < 1.0:
        raise SolverError(f"vacuum_cutoff = {vacuum_cutoff!r} is not allowed; use 0 <= cutoff < 1")
    N = op.n_cells
    n = y0[op.n_slice]
    top = int(np.nonzero(n >= vacuum_cutoff * n.max())[0].max())
    if top < 3:
        raise SolverError(f"only {top + 1} cells above vacuum_cutoff = {vacuum_cutoff}: refine the grid")
    keep = [np.arange(top + 1), N + np.arange(top), 2 * N - 1 + np.arange(top + 1)]
    fast = [N + np.arange(top, N - 1), 2 * N - 1 + np.arange(top + 1, N)]
    if op.z_energy_slice is not None:                   # E_z of the two-temperature gas, like E
        keep.append(3 * N - 1 + np.arange(top + 1))
        fast.append(3 * N - 1 + np.arange(top + 1, N))
    keep, fast = np.concatenate(keep), np.concatenate(fast)
    scale = op.state_scale(y0)
    A = (sp.diags(1.0 / scale) @ op.jacobian(0.0, y0, central=True) @ sp.diags(scale)).tocsr()
    A_eff = A[keep][:, keep]
    slaved = np.zeros((fast.size, keep.size))
    coupling, fast_lu = A[keep][:, fast], None
    if fast.size:
        A_fa = A[fast][:, keep]
        coupled = np.unique(A_fa.nonzero()[1])
        try:
            fast_lu = splu(sp.csc_matrix(A[fast][:, fast]))
        except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
            raise SolverError(f"the near-vacuum block of the linearised operator ({fast.size} unknowns) is "
                              f"singular ({exc}); try more cells or another vacuum cut-off") from None
        slaved[:, coupled] = fast_lu.solve(A_fa[:, coupled].toarray())
        A_eff = A_eff - sp.csr_matrix(coupling @ slaved)
    zcm, kick = zcm_functional(op), velocity_kick(op, y0)
    system = LinearSystem(A=sp.csc_matrix(A_eff), zcm=(zcm * scale)[keep], kick=(kick / scale)[keep])
    return FVLinearisation(system=system, op=op, y0=y0, keep=keep, fast=fast, slaved=slaved,
                           coupling=coupling, fast_lu=fast_lu, scale=scale, top_cell=top, z_top=float(op.grid.faces[top + 1]))
