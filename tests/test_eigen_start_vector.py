"""A shift-invert search gives one answer for one problem, whatever ran before it and whatever ARPACK started
from.

1. The same search after an unrelated ARPACK call, another search and a moved NumPy global random state gives
   bitwise the same eigenvalues and vectors (ARPACK starts from :func:`linear_stability.eigen.start_vector`).
2. With three start vectors, the search finds every eigenvalue of the dense solve (LAPACK's QR algorithm on
   the whole matrix, an independent computation) that lies nearer to a shift than the k-th nearest, to the
   accuracy of the eigenvalues (about 1e-8 1/s: the slowest density modes of the plug's edge, 1e-3 1/s, have
   relative errors of 1e-6 in either solver), and each pair it returns is resolved to that accuracy. The state
   is the inelastic Leidenfrost state of tests/test_mode_character.py on a coarser grid: its slow spectrum is
   the ladder of density modes (one per cell) in which the thermal and dissipative modes lie.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from hydro.model import ContinuumModel
from hydro.steady import steady
from lfo.core.scene import Scene
from linear_stability.eigen import NEUTRAL_TOLERANCE, START_SEED, modes_near
from linear_stability.fv_linearised import fv_linear_system

SHIFTS = [2 * np.pi * 4.0 * (1j - 0.1), -10.0, -30.0, -60.0]
K = 8
ACCURACY = 1e-7
"""1/s; bound on the eigenvalue and residual errors (the measured worst is 5e-9 1/s)."""


@pytest.fixture(scope="module")
def system():
    st = steady(Scene.default(), ContinuumModel(restitution=0.97, wall_restitution=0.97), cells=200)
    return fv_linear_system(st.operator, st.state).system


def test_a_search_gives_the_same_pairs_whatever_ran_before_it(system):
    first = modes_near(system, SHIFTS, k=K)
    np.random.seed(12345)
    np.random.standard_normal(17)                                           # NumPy's global state moved
    spla.eigs(sp.diags(np.arange(1.0, 101.0)).tocsc(), k=3)                 # an unrelated ARPACK call
    modes_near(system, [-45.0], k=4)                                        # another search first
    again = modes_near(system, SHIFTS, k=K)
    assert [m.eigenvalue for m in again] == [m.eigenvalue for m in first]
    for a, b in zip(again, first):
        assert np.array_equal(a.vector, b.vector)


@pytest.mark.parametrize("seed", [START_SEED, 1, 2])
def test_the_search_finds_every_eigenvalue_nearer_than_the_kth(system, seed):
    dense = scipy.linalg.eigvals(system.A.toarray())
    modes = modes_near(system, SHIFTS, k=K, seed=seed)
    found = np.array([m.eigenvalue for m in modes])
    neutral = NEUTRAL_TOLERANCE * np.abs(found).max()
    for shift in SHIFTS:
        distance = np.abs(dense - shift)
        inside = dense[distance < np.sort(distance)[K - 1] * (1 - 1e-9)]
        for lam in inside:
            lam = np.conj(lam) if lam.imag < 0 else lam          # the search keeps the Im λ > 0 twin
            if abs(lam) <= neutral:
                continue
            error = np.min(np.abs(found - lam))
            assert error <= ACCURACY + 1e-7 * abs(lam), (shift, lam, error)
    for m in modes:
        assert m.residual * abs(m.eigenvalue) < ACCURACY, (m.eigenvalue, m.residual)
