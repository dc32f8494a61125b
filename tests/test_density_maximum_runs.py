"""The density maximum of a particle run does not depend on the run's length beyond its block error.

The argmax of the default scene's flat plug jumps between the plug's edges with the run length (seed
1: 14.4 mm after 45 s, 11.6 mm after 60 s); the top decile's centroid (lfo.analysis.density_maximum) of the same
runs must agree within twice the combined standard error of its snapshot blocks (particles.profiles).
"""

from __future__ import annotations

import math

import pytest

from lfo.core.scene import Scene
from particles.profiles import run_profiles


def _density_maximum(tmp_path, scene, duration):
    from particles.simulate import simulate

    path = tmp_path / f"run-{duration:g}.h5"
    simulate(scene, out=path, duration=duration, snapshots_every=25, progress=False)
    p = run_profiles(path)
    return p.z_density_max, p.z_density_max_err


def _check(tmp_path, scene, short, long):
    (z1, e1), (z2, e2) = _density_maximum(tmp_path, scene, short), _density_maximum(tmp_path, scene, long)
    assert e1 > 0 and e2 > 0
    assert abs(z1 - z2) <= 2.0 * math.hypot(e1, e2), (z1, e1, z2, e2)
    assert 8 * scene.grains.diameter < z1 < 16 * scene.grains.diameter     # lifted above the plate: Leidenfrost


def test_density_maximum_agrees_between_run_lengths(tmp_path):
    """CI version: the default scene for 12 s and 16 s (seed 1)."""
    _check(tmp_path, Scene.default(), 12.0, 16.0)


@pytest.mark.slow
def test_density_maximum_agrees_at_45_and_60_s(tmp_path):
    """The reported instability: the default scene, seed 1, cut at 45 s and at 60 s."""
    _check(tmp_path, Scene.default(), 45.0, 60.0)
