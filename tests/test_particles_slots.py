"""The engine's list and candidate slots: sized from the longest list seen, grown when a run
needs more, and never a cause of a different trajectory (particles.engine, .event_loop).

The reference is the same engine with every list able to hold the geometric maximum of
neighbours (System.list_capacity) and room for that many candidates: no growth can happen
there. An engine that starts with almost no spare slots must grow many times and still give
bitwise the same state: a neighbour dropped at an overflow, or a step redone from a different
state, would change a velocity at once.
"""

import math

import numpy as np
import pytest

from lfo.core.scene import Scene
from particles import engine as engine_module
from particles import event_loop as el
from particles.engine import Engine, STATE_ARRAYS
from particles.initial_state import initial_state
from particles.system import system_from_scene
from test_particles_scenes import box_scene


def _run(scene, monkeypatch, spare, first, events=None, t_stop=math.inf):
    with monkeypatch.context() as m:
        m.setattr(engine_module, "LIST_SPARE", spare)
        m.setattr(engine_module, "CAND_SPARE", spare)
        m.setattr(engine_module, "FIRST_LIST_SLOTS", first)
        engine = Engine(system_from_scene(scene), *initial_state(scene))
        slots0 = engine.nbr.shape[1], engine.cand_s.shape[1]
        sample_t = np.linspace(0.0, 1e-3, 7)
        _, samples = engine.run(t_stop, sample_t=sample_t, max_events=events or 2**62)
        slots1 = engine.nbr.shape[1], engine.cand_s.shape[1]
        engine.checkpoint_boundary(engine.next_event_time)
    return engine, (slots0, slots1), samples


@pytest.mark.parametrize("case", ["box", "column"])
def test_growing_slots_change_no_bit(case, monkeypatch):
    if case == "box":
        scene, kw = box_scene(n=400, phi=0.5, seed=3), dict(events=60_000)
    else:
        scene, kw = Scene.default(), dict(t_stop=0.05)
    big, _, samples_big = _run(scene, monkeypatch, spare=200, first=200, **kw)
    tight, (start, end), samples_tight = _run(scene, monkeypatch, spare=0, first=1, **kw)
    assert big.nbr.shape[1] == big.system.list_capacity               # never grew
    # the tight engine had to grow its lists and its candidates during the run
    assert end[0] > start[0] and end[1] > start[1]
    assert tight.events == big.events and tight.counts[el.EV_PAIR] > 10 * scene.n_particles
    for name in STATE_ARRAYS:
        np.testing.assert_array_equal(getattr(tight, name), getattr(big, name), err_msg=name)
    for key in samples_big:
        np.testing.assert_array_equal(samples_tight[key], samples_big[key], err_msg=key)


def test_box_at_phi_half_needs_at_most_600_bytes_per_particle():
    """All the engine's arrays, divided by N (the lists at phi = 0.5 hold ~15 grains)."""
    scene = box_scene(n=4000, phi=0.5, seed=1)
    engine = Engine(system_from_scene(scene), *initial_state(scene))
    engine.run(math.inf, max_events=100_000)
    # at least what the lists, the kept candidates and the state take by themselves
    lower = sum(getattr(engine, k).nbytes for k in ("nbr", "back", "cand_s", "cand_j", "omega", "tlast"))
    assert engine.bytes_per_particle() >= lower / 4000 + 7 * 8          # + position, velocity, clock
    assert engine.bytes_per_particle() <= 600
