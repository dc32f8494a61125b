"""The Scene: derived groups against hand-computed values, TOML round trip, rejections."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lfo.core.errors import SceneError
from lfo.core.scene import Scene

G = 9.81


def test_default_scene_derived_groups_match_hand_computation():
    # Paper Fig. 8 scene; values computed by hand from a0 = 4 mm, f0 = 55.7 Hz, d = 1 mm,
    # L = 5 mm, F = 12 (docs/physics.md §1.4).
    d = Scene.default().derived()
    assert d["N"] == 300
    assert d["F"] == pytest.approx(12.0)
    assert d["S_d"] == pytest.approx(199.8, abs=0.05)
    assert d["Gamma"] == pytest.approx(49.9, abs=0.05)
    assert d["B"] == pytest.approx(12.07, abs=0.005)
    assert d["tau_osc"] == pytest.approx(22.7e-3, abs=0.05e-3)
    assert d["tau_d"] == pytest.approx(1.89e-3, abs=0.005e-3)
    assert d["tau_heat"] == pytest.approx(12 * 0.0040 * 55.7 / G, rel=1e-12)
    assert d["m"] == pytest.approx(7.9e3 * math.pi * 1e-9 / 6, rel=1e-12)


def test_f_c_lies_between_lfo_and_drive():
    scene = Scene.default()
    assert scene.f_c(10.0) == pytest.approx(10.0 + (55.7 - 10.0) / 2)


def test_count_and_layers_agree():
    scene = Scene.default().with_values({"grains.count": 100})
    assert scene.layers == pytest.approx(4.0)
    assert scene.grains.layers is None


def test_periodic_box_from_packing_fraction():
    scene = Scene.from_dict({"container": {"kind": "periodic-box", "width_x": 0.01, "width_y": 0.01,
                                           "height": 0.01},
                             "grains": {"packing_fraction": 0.3}})
    assert scene.driving.gravity == 0.0
    assert scene.packing_fraction_mean == pytest.approx(0.3, rel=2e-3)
    assert "S_d" not in scene.derived()


def test_toml_round_trip_default_and_modified():
    for scene in (Scene.default(),
                  Scene.default().with_values({"contacts.wall.restitution": {"law": "constant", "r0": 0.8},
                                               "container.lid": False, "run.seed": 7,
                                               "grains.count": 123})):
        assert Scene.from_toml_text(scene.to_toml()) == scene


def test_wall_contacts_fall_back_to_particle_contacts():
    scene = Scene.from_dict({"contacts": {"particle": {"friction": 0.2, "restitution": {"law": "constant",
                                                                                      "r0": 0.9}}}})
    assert scene.contacts.wall.friction == 0.2
    assert scene.contacts.wall.restitution.r0 == 0.9


def test_power_law_restitution_values():
    law = Scene.from_dict({"contacts": {"particle": {"restitution": "power-floor-0.5"}}}).contacts.particle.restitution
    assert law.coefficient(0.3) == pytest.approx(0.93)
    assert law.coefficient(0.0) == pytest.approx(1.0)
    assert law.coefficient(0.1) == pytest.approx(1 - 0.07 * (1 / 3) ** 0.75)
    assert law.coefficient(100.0) == pytest.approx(0.5)  # the r_min cap


def test_the_default_restitution_is_the_cited_saturating_law():
    """McNamara & Falcon (2005) as the paper cites it: r(v) = 1 − (1 − r̄)(v/v̄)^(3/4) below
    v̄ = 0.3 m/s and r = r̄ = 0.93 at and above it, for pairs and walls alike."""
    scene = Scene.default()
    for law in (scene.contacts.particle.restitution, scene.contacts.wall.restitution):
        np.testing.assert_allclose(law.coefficient([0.0, 0.1, 0.2]), 1 - 0.07 * (np.array([0.0, 0.1, 0.2]) / 0.3) ** 0.75)
        np.testing.assert_array_equal(law.coefficient([0.3, 1.4, 100.0]), 0.93)
    # a plate impact at 1.4 m/s keeps 0.93^2 of its normal energy: it loses 13.5 %
    assert 1 - scene.contacts.wall.restitution.coefficient(1.4) ** 2 == pytest.approx(0.1351, abs=1e-4)


def test_a_named_restitution_law_and_an_unknown_name():
    scene = Scene.from_dict({"contacts": {"particle": {"restitution": "mcnamara-falcon"}}})
    assert scene == Scene.default()
    with pytest.raises(SceneError, match=r"'mcnamara-falcn' is not a named restitution law.*did you mean 'mcnamara-falcon'"):
        Scene.from_dict({"contacts": {"particle": {"restitution": "mcnamara-falcn"}}})


@pytest.mark.parametrize("changes, key", [
    ({"grains.diameter": 6e-3}, "grains.diameter"),
    ({"grains.layers": 200}, "taller than container.height"),
    ({"contacts.particle.restitution": {"law": "constant", "r0": 1.2}}, "restitution.r0"),
    ({"contacts.wall.restitution": {"law": "power", "r_bar": -0.1}}, "restitution.r_bar"),
    ({"driving.amplitude": 0.0}, "driving.amplitude"),
    ({"driving.frequency": -5.0}, "driving.frequency"),
    ({"grains.diamter": 1e-3}, "did you mean 'diameter'"),
    ({"grains.diameter": "1mm"}, "wrong type"),
    ({"container.lid": 1}, "wrong type"),
    ({"container.kind": "colum"}, "did you mean 'column'"),
    ({"run.transient": 100.0}, "run.transient"),
    ({"contacts.particle.restitution": {"law": "constant", "r_bar": 0.9}}, "not used by law"),
])
def test_rejections_name_the_key(changes, key):
    with pytest.raises(SceneError) as info:
        Scene.default().with_values(changes)
    message = str(info.value)
    assert key in message
    assert "\n" not in message
    assert any(word in message for word in ("allowed", "did you mean", "it takes"))


def test_layers_and_count_both_given():
    with pytest.raises(SceneError, match="layers and count are both given"):
        Scene.from_dict({"grains": {"layers": 12, "count": 300}})


def test_invalid_toml_and_missing_file(tmp_path):
    with pytest.raises(SceneError, match="not valid TOML"):
        Scene.from_toml_text("[grains\n")
    with pytest.raises(SceneError, match="does not exist"):
        Scene.from_toml(tmp_path / "nope.toml")


_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**30), st.floats(allow_nan=True),
                    st.text(max_size=8), st.lists(st.integers(), max_size=2),
                    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2))


def _leaf_paths(tree, prefix=()):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _leaf_paths(value, prefix + (key,))
        yield prefix + (key,)


_PATHS = sorted(set(_leaf_paths(Scene.default().to_dict())) | {("grains", "count"), ("bogus",),
                                                                ("run", "sede")})


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(edits=st.lists(st.tuples(st.sampled_from(_PATHS), _VALUES), min_size=1, max_size=4))
def test_random_edits_end_in_scene_error_or_a_valid_scene(edits):
    raw = Scene.default().to_dict()
    for path, value in edits:
        node = raw
        for part in path[:-1]:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        if value is None:
            node.pop(path[-1], None)
        else:
            node[path[-1]] = value
    try:
        scene = Scene.from_dict(raw)
    except SceneError as exc:
        assert "\n" not in str(exc)
        return
    assert Scene.from_toml_text(scene.to_toml()) == scene
