"""The default column (power law, friction, TC): no overlap with each other, the walls,
the plate or the lid at any snapshot; the centre of mass stays above the plate."""

import numpy as np
from scipy.spatial import cKDTree

from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from particles.simulate import simulate


def test_default_column_never_overlaps(tmp_path):
    scene = Scene.default()
    path = simulate(scene, out=tmp_path / "col.h5", duration=0.6, snapshots_every=5, progress=False)
    d, a0, w0 = scene.grains.diameter, scene.driving.amplitude, scene.omega0
    c = scene.container
    tol = 1e-10 * d
    with RunFile(path) as rf:
        times, positions = rf.snapshot_times, rf.snapshot("positions")
        assert len(times) == 60
        for t, pos in zip(times, positions):
            dist, _ = cKDTree(pos).query(pos, k=2)
            assert dist[:, 1].min() > d - tol
            assert pos[:, :2].min() > d / 2 - tol
            assert pos[:, 0].max() < c.width_x - d / 2 + tol
            assert pos[:, 1].max() < c.width_y - d / 2 + tol
            assert pos[:, 2].min() > a0 * np.sin(w0 * t) + d / 2 - tol
            assert pos[:, 2].max() < c.height - d / 2 + tol
        assert rf.stats["tc_elastic"] > 0 and rf.stats["events_plate"] > 0
