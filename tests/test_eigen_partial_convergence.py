"""A shift-invert search that converges only some of its eigenpairs keeps those (ARPACK's converged pairs)."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from lfo.core.errors import SolverError
from linear_stability import eigen


def _system(n=200):
    """A diagonal system with the eigenvalues −1 … −n (1/s): exact pairs to compare with."""
    lam = -np.arange(1.0, n + 1.0)
    return eigen.LinearSystem(sp.diags(lam).tocsc(), np.ones(n), np.ones(n)), lam


def test_partially_converged_pairs_are_kept_and_exact(monkeypatch):
    system, lam = _system()
    shift = -10.2
    real_eigs = spla.eigs

    def eigs(op, k, **kw):                      # ARPACK returns 3 of the k pairs, then gives up
        mu, vecs = real_eigs(op, k=k, **kw)
        raise spla.ArpackNoConvergence("stand-in", mu[:3], vecs[:, :3])

    monkeypatch.setattr(eigen.spla, "eigs", eigs)
    found, vecs = eigen._shift_invert(system, shift, 6)
    assert found.size == 3
    for value, v in zip(found, vecs.T):
        j = int(np.argmin(np.abs(lam - value.real)))
        assert value == pytest.approx(lam[j], abs=1e-8)
        assert np.linalg.norm(system.A @ v - value * v) < 1e-8 * np.linalg.norm(v) * abs(value)


def test_no_converged_pair_is_one_solver_error(monkeypatch):
    system, _ = _system()

    def eigs(op, k, **kw):
        raise spla.ArpackNoConvergence("stand-in", np.zeros(0), np.zeros((system.size, 0)))

    monkeypatch.setattr(eigen.spla, "eigs", eigs)
    with pytest.raises(SolverError, match="0 of 6 eigenvalues"):
        eigen._shift_invert(system, -10.2, 6)
