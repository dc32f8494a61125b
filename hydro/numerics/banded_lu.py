"""Banded LU factorisation (LAPACK ?gbtrf / ?gbtrs) for every banded system of the package:
the steady state's Newton steps, the θ-stepper's (I − c J) and the eigen-solver's shifted
pencils A − s M.

The 1-D operators couple each unknown to a few neighbours, but their natural block layout
([n, u, T] blocks) spreads that band over the whole matrix. A reverse Cuthill–McKee ordering
(:func:`band_ordering`) brings it back to a bandwidth of about 10, where the banded LU factors
and solves in O(n · band²), much faster per solve than a general sparse LU (docs/measurements.md §4.1).

Storage is LAPACK's for ?gbtrf: an array of shape (2 kl + ku + 1, n) with A[i, j] in row
kl + ku + i − j of column j; the top kl rows are room for the fill-in.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg.lapack as lapack
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from lfo.core.errors import SolverError

_TRANS = {"N": 0, "T": 1, "H": 2}


def band_ordering(pattern: sp.spmatrix) -> np.ndarray:
    """A permutation that makes ``pattern`` (square, sparse) narrowly banded (reverse Cuthill–McKee)."""
    p = sp.csr_matrix(pattern, dtype=bool)
    return np.asarray(reverse_cuthill_mckee(sp.csr_matrix(p + p.T), symmetric_mode=True))


def factor_storage(kl: int, ku: int, n: int, dtype=float) -> np.ndarray:
    """Zeroed LAPACK factor storage for an n × n band matrix with kl sub- and ku super-diagonals."""
    return np.zeros((2 * kl + ku + 1, n), dtype=dtype)


class BandedLU:
    """The LU factors of a band matrix given in LAPACK factor storage (real or complex).

    ``singular`` is True when a pivot is exactly zero (LAPACK info > 0); ``solve`` must not be
    called then. ``solve(b, trans)`` solves A x = b, Aᵀ x = b ("T") or Aᴴ x = b ("H"); a complex
    right-hand side of a real matrix is solved as its real and imaginary parts.
    """

    def __init__(self, storage: np.ndarray, kl: int, ku: int):
        self.kl, self.ku = int(kl), int(ku)
        self.complex = np.iscomplexobj(storage)
        gbtrf = lapack.zgbtrf if self.complex else lapack.dgbtrf
        self._gbtrs = lapack.zgbtrs if self.complex else lapack.dgbtrs
        self.lub, self.ipiv, info = gbtrf(storage, self.kl, self.ku)
        self.info = int(info)

    @property
    def singular(self) -> bool:
        return self.info > 0

    def solve(self, b: np.ndarray, trans: str = "N") -> np.ndarray:
        b = np.asarray(b)
        if np.iscomplexobj(b) and not self.complex:
            return self.solve(b.real, trans) + 1j * self.solve(b.imag, trans)
        x, _ = self._gbtrs(self.lub, self.kl, self.ku, b.astype(complex if self.complex else float),
                           self.ipiv, trans=_TRANS[trans])
        return x


class ReorderedBandedLU:
    """A :class:`BandedLU` of P A Pᵀ for a band ordering P; ``solve`` takes and returns vectors in
    the original ordering."""

    def __init__(self, storage: np.ndarray, kl: int, ku: int, order: np.ndarray):
        self.lu = BandedLU(storage, kl, ku)
        self.order = order
        self.complex = self.lu.complex

    @property
    def singular(self) -> bool:
        return self.lu.singular

    def solve(self, b: np.ndarray, trans: str = "N") -> np.ndarray:
        b = np.asarray(b)
        if np.iscomplexobj(b) and not self.complex:
            return self.solve(b.real, trans) + 1j * self.solve(b.imag, trans)
        x = self.lu.solve(b[self.order], trans)
        out = np.empty_like(x)
        out[self.order] = x
        return out


class BandedPencil:
    """The pencil A − s M in banded storage, reordered once; :meth:`factor` LU-factors it for a shift s."""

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
        ab = factor_storage(self.kl, self.ku, self.n)
        np.add.at(ab, (self.kl + self.ku + coo.row - coo.col, coo.col), coo.data)
        return ab

    def factor(self, shift: complex) -> ReorderedBandedLU:
        """LU of A − shift·M (real arithmetic when the shift is real); SolverError if singular."""
        if complex(shift).imag != 0:
            ab = self._ab_A - complex(shift) * self._ab_M
        else:
            ab = self._ab_A - float(np.real(shift)) * self._ab_M
        lu = ReorderedBandedLU(ab, self.kl, self.ku, self.order)
        if lu.singular:
            raise SolverError(f"singular matrix in the banded LU (pivot {lu.lu.info}): the shift is an eigenvalue")
        return lu
