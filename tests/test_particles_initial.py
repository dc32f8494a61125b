"""Initial states: no overlap, inside the container, deterministic from the seed."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from lfo.core.errors import SceneError
from lfo.core.scene import Scene
from particles.initial_state import initial_state
from test_particles_scenes import box_scene


def min_distance(pos, boxsize=None):
    dist, _ = cKDTree(pos, boxsize=boxsize).query(pos, k=2)
    return dist[:, 1].min()


@pytest.mark.parametrize("changes", [{}, {"grains.layers": 30.0},
                                     {"container.width_x": 7.3e-3, "container.width_y": 2.2e-3},
                                     {"container.lateral": "periodic"}])
def test_packed_bed_rests_on_the_plate_without_overlap(changes):
    scene = Scene.default().with_values(changes)
    pos, vel = initial_state(scene)
    d, c = scene.grains.diameter, scene.container
    assert pos.shape == (scene.n_particles, 3) and (vel == 0).all()
    assert min_distance(pos) > d
    assert (pos[:, 2] > 0.5 * d).all() and pos[:, 2].min() < 0.51 * d      # on the plate at z0 = 0
    if c.lateral == "walls":
        assert (pos[:, 0] > 0.5 * d).all() and (pos[:, 0] < c.width_x - 0.5 * d).all()
        assert (pos[:, 1] > 0.5 * d).all() and (pos[:, 1] < c.width_y - 0.5 * d).all()
    # a bed, not a gas: no taller than twice the simple-cubic stack of F layers
    assert pos[:, 2].max() < 2 * scene.layers * d


def test_states_are_deterministic_from_the_seed():
    a = initial_state(Scene.default())
    b = initial_state(Scene.default())
    c = initial_state(Scene.default().with_values({"run.seed": 2}))
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("phi", [0.1, 0.45, 0.55])
def test_box_gas_has_no_overlap_and_the_temperature(phi):
    scene = box_scene(n=700, phi=phi)
    pos, vel = initial_state(scene)
    side = np.array([scene.container.width_x, scene.container.width_y, scene.container.height])
    assert min_distance(pos, side) > scene.grains.diameter
    assert ((pos >= 0) & (pos < side)).all()
    temperature = scene.mass * np.mean(np.sum(vel**2, axis=1)) / 3
    assert temperature == pytest.approx(scene.run.initial_temperature, rel=1e-12)
    np.testing.assert_allclose(vel.sum(axis=0), 0.0, atol=1e-12)


def test_column_gas_fills_the_column_at_the_temperature():
    scene = Scene.default().with_values({"run.initial_temperature": 1e-6})
    pos, vel = initial_state(scene)
    d = scene.grains.diameter
    assert min_distance(pos) > d
    assert pos[:, 2].min() > scene.driving.amplitude + 0.5 * d
    assert pos[:, 2].max() > 0.5 * scene.container.height
    assert pos[:, 2].max() < scene.container.height - 0.5 * d
    assert scene.mass * np.mean(np.sum(vel**2, axis=1)) / 3 == pytest.approx(1e-6, rel=1e-12)


def test_a_box_without_temperature_is_refused():
    scene = box_scene(n=100, phi=0.1).with_values({"run.initial_temperature": 0.0})
    with pytest.raises(SceneError, match="initial_temperature"):
        initial_state(scene)
