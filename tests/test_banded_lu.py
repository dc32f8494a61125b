"""The one banded LU (hydro.numerics.banded_lu) against dense LAPACK solves of the same matrices."""

import numpy as np
import pytest
import scipy.sparse as sp

from hydro.numerics.banded_lu import BandedLU, BandedPencil, factor_storage
from lfo.core.errors import SolverError


def scrambled_band(n, width, rng, dtype=float):
    """A random band matrix of half-width ``width`` under a random symmetric permutation."""
    dense = np.zeros((n, n), dtype=dtype)
    for k in range(-width, width + 1):
        values = rng.standard_normal(n - abs(k))
        if dtype is complex:
            values = values + 1j * rng.standard_normal(n - abs(k))
        dense += np.diag(values, k)
    dense += 4 * width * np.eye(n)
    perm = rng.permutation(n)
    return dense[np.ix_(perm, perm)]


def test_band_lu_solves_like_a_dense_solve_in_all_three_transposes():
    rng = np.random.default_rng(1)
    n, kl, ku = 40, 2, 3
    dense = np.zeros((n, n))
    for k in range(-kl, ku + 1):
        dense += np.diag(rng.standard_normal(n - abs(k)), k)
    dense += 5 * np.eye(n)
    storage = factor_storage(kl, ku, n)
    for i in range(n):
        for j in range(max(0, i - kl), min(n, i + ku + 1)):
            storage[kl + ku + i - j, j] = dense[i, j]
    lu = BandedLU(storage, kl, ku)
    b = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    assert not lu.singular
    np.testing.assert_allclose(lu.solve(b), np.linalg.solve(dense, b), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lu.solve(b, "T"), np.linalg.solve(dense.T, b), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lu.solve(b, "H"), np.linalg.solve(dense.conj().T, b), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("shift", [0.7, 0.3 + 2.0j])
def test_reordered_pencil_recovers_the_band_and_solves_a_minus_s_m(shift):
    rng = np.random.default_rng(2)
    n = 60
    A = scrambled_band(n, 2, rng)
    M = np.diag(rng.uniform(0.5, 2.0, n))
    pencil = BandedPencil(sp.csr_matrix(A), sp.csr_matrix(M))
    assert pencil.kl <= 8 and pencil.ku <= 8           # RCM finds a narrow band again
    b = rng.standard_normal(n)
    lu = pencil.factor(shift)
    np.testing.assert_allclose(lu.solve(b), np.linalg.solve(A - shift * M, b), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(lu.solve(b, "H"), np.linalg.solve((A - shift * M).conj().T, b),
                               rtol=1e-10, atol=1e-12)


def test_a_singular_pencil_is_a_solver_error():
    A = sp.identity(5, format="csr")
    with pytest.raises(SolverError, match="singular"):
        BandedPencil(A, sp.identity(5, format="csr")).factor(1.0)
