"""The smallest distance between two of a set of points, open or periodic box, numpy only.

Used to size the jitter of the start lattice (:mod:`particles.initial_state`). It gives the
same float as ``scipy.spatial.cKDTree(points, boxsize=box).query(points, k=2)[0][:, 1].min()``:
each distance is ``sqrt((dx*dx + dy*dy) + dz*dz)`` of the minimum-image differences, wrapped
as cKDTree wraps them (``dx + L`` below ``-L/2``, ``dx - L`` above ``L/2``), so that a start
state does not change by a bit; numpy only, because importing scipy.spatial costs about half a
CPU-second, as much as the rest of a short ``lfo particles`` run.

Method: a grid of cubic cells whose side ``h`` is the distance from the first point to its
nearest other point (an upper bound of the smallest distance), the points sorted by cell, and
for each of the 14 neighbouring cell offsets not below (0, 0, 0) (the other 13 give the same pairs
reversed) all pairs of a point and the points of that cell: the closest pair is at most ``h``
apart, so it lies in neighbouring cells.
"""

from __future__ import annotations

import itertools

import numpy as np


def _wrap(dx: np.ndarray, box: float | None) -> np.ndarray:
    """Minimum-image difference along one axis, as cKDTree computes it (m)."""
    if box is None:
        return dx
    half = 0.5 * box
    return np.where(dx < -half, box + dx, np.where(dx > half, dx - box, dx))


def _distances(points: np.ndarray, i: np.ndarray, j: np.ndarray, box) -> np.ndarray:
    d = [_wrap(points[j, axis] - points[i, axis], None if box is None else box[axis]) for axis in range(3)]
    return np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


def min_pair_distance(points, box=None) -> float:
    """Smallest distance between two different points of ``points`` (n, 3), in their unit;
    ``box`` the periodic box lengths (3,) with all points in [0, box), or None (no wrap).
    Needs n >= 2."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    n = points.shape[0]
    if n < 2:
        raise ValueError("min_pair_distance needs at least two points")
    box = None if box is None else np.broadcast_to(np.asarray(box, dtype=np.float64), (3,))
    others = np.arange(1, n)
    h = float(_distances(points, np.zeros(n - 1, np.int64), others, box).min())
    if h == 0.0:
        return 0.0
    lo = np.zeros(3) if box is not None else points.min(axis=0)
    ncell = np.maximum(1, np.floor((box if box is not None else points.max(axis=0) - lo) / h)).astype(np.int64)
    cxyz = np.minimum(((points - lo) / h).astype(np.int64), ncell - 1)
    key = lambda c: (c[..., 2] * ncell[1] + c[..., 1]) * ncell[0] + c[..., 0]
    order = np.argsort(key(cxyz), kind="stable")
    sorted_keys = key(cxyz)[order]
    best = h
    for offset in (o for o in itertools.product((-1, 0, 1), repeat=3) if o >= (0, 0, 0)):
        nb = cxyz + np.array(offset)
        if box is not None:
            nb %= ncell
            inside = np.ones(n, bool)
        else:
            inside = np.all((nb >= 0) & (nb < ncell), axis=1)
        nb_key = key(nb)
        start = np.searchsorted(sorted_keys, nb_key, side="left")
        count = np.where(inside, np.searchsorted(sorted_keys, nb_key, side="right") - start, 0)
        total = int(count.sum())
        if total == 0:
            continue
        i = np.repeat(np.arange(n), count)
        first = np.repeat(np.cumsum(count) - count, count)
        j = order[np.repeat(start, count) + np.arange(total) - first]
        keep = i != j
        if keep.any():
            best = min(best, float(_distances(points, i[keep], j[keep], box).min()))
    return best
