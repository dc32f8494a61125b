"""particles.min_distance against scipy's k-d tree (an independent implementation): the same
float, in open and periodic boxes, for random points and for jittered lattices."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from particles.min_distance import min_pair_distance


def kdtree_min(points, box=None) -> float:
    return float(cKDTree(points, boxsize=box).query(points, k=2)[0][:, 1].min())


@pytest.mark.parametrize("n", [2, 3, 17, 400, 3000])
@pytest.mark.parametrize("periodic", [False, True])
def test_random_points_match_kdtree(n, periodic):
    rng = np.random.default_rng(n)
    box = np.array([1.0, 2.5, 0.3])
    points = rng.uniform(0.0, 1.0, (n, 3)) * box
    assert min_pair_distance(points, box if periodic else None) == kdtree_min(points, box if periodic else None)


@pytest.mark.parametrize("periodic", [False, True])
def test_jittered_lattice_matches_kdtree(periodic):
    rng = np.random.default_rng(7)
    d = 1e-3
    side = 12 * d * 1.01
    grid = np.arange(12) * d * 1.01
    points = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), -1).reshape(-1, 3)
    points = points + rng.uniform(-1e-6, 1e-6, points.shape) + 2e-6
    box = np.full(3, side) if periodic else None
    assert min_pair_distance(points, box) == kdtree_min(points, box)


def test_periodic_image_is_closest():
    """Two points near opposite faces are closer through the boundary: 0.2, not 0.8."""
    points = np.array([[0.1, 0.5, 0.5], [0.9, 0.5, 0.5]])
    assert min_pair_distance(points, [1.0, 1.0, 1.0]) == pytest.approx(0.2, abs=1e-15)
    assert min_pair_distance(points) == pytest.approx(0.8, abs=1e-15)


def test_duplicate_points_give_zero():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert min_pair_distance(points) == 0.0
