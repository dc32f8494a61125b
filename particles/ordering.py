"""Spatial order of the particle storage: Morton (Z-order) codes of the grains' cells.

Neighbours in space are then near each other in memory, so a prediction, which reads the
state of ~15 neighbours, touches a few cache lines and pages instead of ~15 scattered ones
(Morton, IBM report (1966); the sorting used by event-driven codes at large N). The order
is a function of the positions and of the grains' original numbers only (ties go to the
lower original number), so two engines with the same state in any storage order sort it
the same way.
"""

from __future__ import annotations

import numpy as np

#: bits per axis of a Morton code (three axes in one 64-bit integer)
AXIS_BITS = 21


def _spread(k: np.ndarray) -> np.ndarray:
    """Bits b of k (< 2**21) moved to bit 3b (the standard magic-number bit spreading)."""
    k = k.astype(np.uint64) & np.uint64(0x1FFFFF)
    k = (k | (k << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    k = (k | (k << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    k = (k | (k << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    k = (k | (k << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    k = (k | (k << np.uint64(2))) & np.uint64(0x1249249249249249)
    return k


def morton_codes(pos: np.ndarray, origin, size) -> np.ndarray:
    """Morton code of each row of pos (N, 3) (m) on the grid of boxes of ``size`` (m, per
    axis) starting at ``origin`` (m); coordinates outside the grid are clamped."""
    cells = np.floor((pos - np.asarray(origin, float)) / np.asarray(size, float))
    cells = np.clip(cells, 0, 2**AXIS_BITS - 1).astype(np.uint64)
    return _spread(cells[:, 0]) | (_spread(cells[:, 1]) << np.uint64(1)) | (_spread(cells[:, 2]) << np.uint64(2))


def spatial_order(pos: np.ndarray, number: np.ndarray, origin, size) -> np.ndarray:
    """The permutation that sorts the grains by Morton code, ties by their original
    ``number``: row k of the sorted storage is row ``perm[k]`` of the present one."""
    return np.lexsort((number, morton_codes(pos, origin, size)))
