"""The granular temperature profile T(z) of every snapshot of a particle run, on one height grid.

Each snapshot gives T(z) = m <|v − u(z)|²> / 3 in bins of height ``bin_height`` from the plate's lowest
position z = −a0 (:func:`particles.profiles.height_profiles` on that snapshot alone: u(z) the bin's
mean velocity in the snapshot, n − 1 in the denominator). Bins above the snapshot's highest grain, or
with fewer than two grains, are NaN. These are the inputs of the time-resolved profile responses of
:func:`lfo.analysis.step_response.profile_windows`.
"""

from __future__ import annotations

import numpy as np

from lfo.core.runfile import RunFile
from particles.profiles import DEFAULT_BIN_DIAMETERS, height_profiles

#: Snapshots read at a time.
CHUNK = 200


def temperature_snapshots(path, bin_height: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(snapshot times in s, bin centres z in m, T of shape (snapshots, bins) in J) of a particle run file."""
    with RunFile(path) as rf:
        scene = rf.scene
        t = rf.snapshot_times
        dz = DEFAULT_BIN_DIAMETERS * scene.grains.diameter if bin_height is None else bin_height
        rows = []
        for start in range(0, t.size, CHUNK):
            pos = rf.snapshot("positions", start, start + CHUNK)
            vel = rf.snapshot("velocities", start, start + CHUNK)
            rows += [height_profiles(p[None], v[None], scene, dz).temperature for p, v in zip(pos, vel)]
    bins = max((r.size for r in rows), default=0)
    values = np.full((len(rows), bins), np.nan)
    for k, r in enumerate(rows):
        values[k, :r.size] = r
    z = -scene.driving.amplitude + (np.arange(bins) + 0.5) * dz
    return t, z, values
