"""LU of a sparse matrix with a narrow band after reordering (LAPACK gbtrf/gbtrs).

The 1-D operators here couple each unknown to a few neighbours, but their natural block
layout ([n, u, T] blocks) spreads that band over the whole matrix. A reverse Cuthill–McKee
ordering of the pattern brings it back to a bandwidth of ~10, where LAPACK's banded LU
factors and solves in O(n · band²), much faster per solve than SuperLU on the default
column (docs/measurements.md §4.1). Solves with A, Aᵀ and Aᴴ are supported.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg.lapack as lapack
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from lfo.errors import SolverError

_TRANS = {"N": 0, "T": 1, "H": 2}


def band_ordering(pattern: sp.spmatrix) -> np.ndarray:
    """A permutation that makes ``pattern`` (square, sparse) narrowly banded."""
    p = sp.csr_matrix(pattern, dtype=bool)
    return reverse_cuthill_mckee(sp.csr_matrix(p + p.T), symmetric_mode=True)


class BandedPencil:
    """The pencil A − s M in banded storage, reordered once; ``factor(s)`` LU-factors it for a shift s."""

    def __init__(self, A: sp.spmatrix, M: sp.spmatrix):
        self.n = A.shape[0]
        self.order = band_ordering(abs(sp.csr_matrix(A)) + abs(sp.csr_matrix(M)))
        pA = sp.coo_matrix(sp.csr_matrix(A)[self.order][:, self.order])
        pM = sp.coo_matrix(sp.csr_matrix(M)[self.order][:, self.order])
        rows = np.concatenate([pA.row, pM.row])
        cols = np.concatenate([pA.col, pM.col])
        self.kl = int(max(0, (rows - cols).max()))
        self.ku = int(max(0, (cols - rows).max()))
        self._ab_A = self._banded(pA)
        self._ab_M = self._banded(pM)

    def _banded(self, coo: sp.coo_matrix) -> np.ndarray:
        ab = np.zeros((2 * self.kl + self.ku + 1, self.n))
        np.add.at(ab, (self.kl + self.ku + coo.row - coo.col, coo.col), coo.data)
        return ab

    def factor(self, shift: complex) -> "BandedLU":
        """LU of A − shift·M (real arithmetic when the shift is real)."""
        if complex(shift).imag != 0:
            return BandedLU(self._ab_A - complex(shift) * self._ab_M, self)
        return BandedLU(self._ab_A - float(np.real(shift)) * self._ab_M, self)


class BandedLU:
    """A factored shifted pencil; ``solve(b, trans="N"|"T"|"H")`` solves B x = b (or Bᵀ, Bᴴ)."""

    def __init__(self, ab: np.ndarray, pencil: BandedPencil):
        self.pencil = pencil
        self.complex = np.iscomplexobj(ab)
        gbtrf = lapack.zgbtrf if self.complex else lapack.dgbtrf
        self._gbtrs = lapack.zgbtrs if self.complex else lapack.dgbtrs
        self.lub, self.ipiv, info = gbtrf(ab, pencil.kl, pencil.ku)
        if info > 0:
            raise SolverError(f"singular matrix in the banded LU (pivot {info}): the shift is an eigenvalue")

    def solve(self, b: np.ndarray, trans: str = "N") -> np.ndarray:
        b = np.asarray(b)
        if np.iscomplexobj(b) and not self.complex:
            return self.solve(b.real, trans) + 1j * self.solve(b.imag, trans)
        order = self.pencil.order
        x, info = self._gbtrs(self.lub, self.pencil.kl, self.pencil.ku,
                              b[order].astype(complex if self.complex else float), self.ipiv,
                              trans=_TRANS[trans])
        out = np.empty_like(x)
        out[order] = x
        return out
