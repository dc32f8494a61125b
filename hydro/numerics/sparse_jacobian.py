"""Sparse Jacobians by coloured finite differences (Curtis–Powell–Reid).

Columns that share no row of the sparsity pattern get one colour; perturbing all columns of
a colour at once gives all their entries from one function evaluation. For the banded
operators of :mod:`hydro.fv_operator` the colouring is known from the stencil, so the number
of evaluations does not grow with the grid (15 for the time-dependent state, 10 for the
steady unknowns). Forward differences cost one evaluation per colour and are accurate to
≈ √ε_mach ≈ 1e-8 relative; central differences cost two and reach ≈ ε_mach^(2/3) ≈ 4e-11.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.sparse as sp

FORWARD_STEP = np.sqrt(np.finfo(float).eps)
CENTRAL_STEP = np.cbrt(np.finfo(float).eps)


class ColouredDifferences:
    """Finite-difference Jacobian of a vector function on a fixed sparsity pattern.

    ``pattern``: square or rectangular sparse pattern (rows: outputs, columns: inputs);
    ``colours``: colour of every column; columns of one colour must share no row.
    """

    def __init__(self, pattern: sp.spmatrix, colours: np.ndarray) -> None:
        p = sp.csc_matrix(pattern, dtype=bool)
        p.sort_indices()
        self.pattern = p
        self.colours = np.asarray(colours, dtype=np.int64)
        self.rows = p.indices.astype(np.int64)
        self.entry_cols = np.repeat(np.arange(p.shape[1]), np.diff(p.indptr))
        self.groups = [np.flatnonzero(self.colours == c) for c in range(int(self.colours.max()) + 1)]
        entry_colour = self.colours[self.entry_cols]
        self.group_entries = [np.flatnonzero(entry_colour == c) for c in range(len(self.groups))]

    @property
    def n_colours(self) -> int:
        return len(self.groups)

    def jacobian(self, func: Callable[[np.ndarray], np.ndarray], x: np.ndarray, scale: np.ndarray,
                 f0: np.ndarray | None = None, central: bool = False) -> sp.csc_matrix:
        """J = ∂func/∂x at ``x`` as a CSC matrix on the pattern (the values of :meth:`entries`)."""
        data = self.entries(func, x, scale, f0=f0, central=central)
        return sp.csc_matrix((data, self.pattern.indices, self.pattern.indptr), shape=self.pattern.shape)

    def entries(self, func: Callable[[np.ndarray], np.ndarray], x: np.ndarray, scale: np.ndarray,
                f0: np.ndarray | None = None, central: bool = False) -> np.ndarray:
        """The non-zeros of ∂func/∂x at ``x``, in the order of the CSC ``pattern`` (its ``.data``).

        ``scale`` (same shape as x, > 0) is the typical size of each input; the step of column
        j is δ · max(|x_j|, scale_j) with δ = √ε (forward) or ε^(1/3) (central). Callers that
        store the Jacobian in their own layout (banded LAPACK storage) use this directly.
        """
        delta = CENTRAL_STEP if central else FORWARD_STEP
        steps = delta * np.maximum(np.abs(x), scale)
        if not central and f0 is None:
            f0 = func(x)
        data = np.empty(self.rows.size)
        for cols, entries in zip(self.groups, self.group_entries):
            xp = x.copy()
            xp[cols] += steps[cols]
            h = np.zeros_like(x)
            h[cols] = xp[cols] - x[cols]                 # the step actually taken (round-off)
            if central:
                xm = x.copy()
                xm[cols] -= steps[cols]
                h[cols] += x[cols] - xm[cols]
                df = func(xp) - func(xm)
            else:
                df = func(xp) - f0
            data[entries] = df[self.rows[entries]] / h[self.entry_cols[entries]]
        return data


def band_colours(positions: np.ndarray, kinds: np.ndarray, reach: int) -> np.ndarray:
    """Colours for a stencil in which an output at position r depends on inputs at r−reach … r+reach.

    Inputs with equal ``kind`` and positions congruent modulo 2·reach+1 share no output, so the
    colour is kind · (2 reach + 1) + position mod (2 reach + 1).
    """
    period = 2 * reach + 1
    return np.asarray(kinds, dtype=np.int64) * period + np.asarray(positions, dtype=np.int64) % period


def band_pattern(row_positions: np.ndarray, col_positions: np.ndarray, reach: int) -> sp.csc_matrix:
    """Pattern with a non-zero wherever |row position − column position| ≤ ``reach``."""
    order = np.argsort(col_positions, kind="stable")
    sorted_pos = col_positions[order]
    lo = np.searchsorted(sorted_pos, row_positions - reach)
    hi = np.searchsorted(sorted_pos, row_positions + reach + 1)
    counts = hi - lo
    rows = np.repeat(np.arange(row_positions.size), counts)
    starts = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
    cols = order[starts + np.arange(rows.size)]
    return sp.csc_matrix((np.ones(rows.size, dtype=bool), (rows, cols)),
                         shape=(row_positions.size, col_positions.size))
