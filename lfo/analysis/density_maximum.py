"""The height of a profile's density maximum, robust against a flat plug (SI units).

The argmax of φ(z) is ill-defined on a plug whose packing fraction is flat to within its noise: it
jumps between the plug's edges from one run length to the next. The height used instead is the
centroid of the profile's top decile, the cells where φ ≥ (1 − TOP_FRACTION) φ_max:

    z_max = Σ z_i φ_i Δz_i / Σ φ_i Δz_i   over those cells,

which is the argmax for a sharp peak and the plug's middle for a flat one. Its uncertainty comes
from the same estimate on blocks of the data (:func:`block_error`): for a particle run, contiguous
blocks of snapshots (particles.profiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: The top decile: cells within this fraction of φ_max below it.
TOP_FRACTION = 0.1


@dataclass(frozen=True)
class DensityMaximum:
    """Where the profile is densest: z (m) of the top decile's centroid, its standard error (m, or None)."""

    z: float
    err: float | None = None


def density_maximum(z: np.ndarray, phi: np.ndarray, widths: np.ndarray | None = None) -> DensityMaximum:
    """The top decile's centroid of φ(z) (module docstring); ``widths``: the cells' Δz (default: equal)."""
    z, phi = np.asarray(z, dtype=float), np.nan_to_num(np.asarray(phi, dtype=float))
    w = np.ones_like(z) if widths is None else np.asarray(widths, dtype=float)
    top = phi >= (1.0 - TOP_FRACTION) * phi.max()
    weight = phi[top] * w[top]
    return DensityMaximum(float(np.dot(z[top], weight) / weight.sum()))


def block_error(z: np.ndarray, block_phi: np.ndarray) -> float | None:
    """Standard error (m) of the top decile's centroid from profiles of B ≥ 2 blocks (rows of
    ``block_phi``) (near-equal sizes): std of the blocks' estimates / √B; None for fewer blocks."""
    b = block_phi.shape[0]
    if b < 2:
        return None
    estimates = [density_maximum(z, row).z for row in block_phi]
    return float(np.std(estimates, ddof=1) / math.sqrt(b))
