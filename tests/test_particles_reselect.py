"""Re-selection of stale events and the 4-ary event queue (particles.event_loop, .scheduler).

When a stale pair event pops, the engine queues the earliest still-valid candidate of the
particle's last prediction instead of predicting again. The strong check here: at many
points of a run, the engine's next collision (which particles, which kind, when) is the one
that an engine built afresh from the same state finds, with every event predicted anew.
Event-driven hard spheres are chaotic, so the two are compared one collision at a time, each
time from a fresh copy.
"""

import math

import numpy as np
import pytest
from numba import njit

from lfo.core.scene import Scene
from particles import event_loop as el
from particles.engine import Engine
from particles.initial_state import initial_state
from particles.predict import plate_clear_time
from particles.scheduler import build, leaves_for, new_queue, update
from particles.system import F_A0, F_G, F_PLATE_TOL, F_RADIUS, system_from_scene
from test_particles_scenes import box_scene

COLLISIONS = [el.EV_PAIR, el.EV_WALL, el.EV_PLATE, el.EV_LID]
#: relative agreement of the collision times of the engine and of its fresh copy
#: (the copy starts from positions extrapolated to a common time: round-off only)
TIME_RTOL = 1e-9
#: events (list updates, stale events) allowed before the next collision
MAX_EVENTS_TO_COLLISION = 10_000


def _collisions(engine):
    return engine.counts[COLLISIONS].copy()


def _next_collision(engine):
    """Run to the next collision: (its kind, its local time, the particles it changed)."""
    before = _collisions(engine)
    for _ in range(MAX_EVENTS_TO_COLLISION):
        engine.run(np.inf, max_events=1)
        done = _collisions(engine) - before
        if done.any():
            t = float(engine.tloc.max())      # the collision advanced its particles to t
            return int(np.flatnonzero(done)[0]), t, set(np.flatnonzero(engine.tlast == t))
    raise AssertionError("no collision: the queue keeps returning non-collision events")


def _fresh_copy(engine):
    """An engine built from engine's state at the time of its last processed event."""
    t = float(engine.tloc.max())
    pos, vel = engine.positions_at(t)
    return Engine(engine.system, pos, vel, engine.omega, engine.tlast, engine.streak,
                  engine.counts, engine.acc, t=t, periods=engine.periods)


def _check_next_collisions(engine, checks, events_between):
    """Compare the engine's next collision with a fresh copy's, `checks` times."""
    for _ in range(checks):
        engine.run(np.inf, max_events=events_between)
        copy = _fresh_copy(engine)
        kind, t, who = _next_collision(engine)
        kind_ref, t_ref, who_ref = _next_collision(copy)
        assert (kind, who) == (kind_ref, who_ref)
        assert t == pytest.approx(t_ref, rel=TIME_RTOL, abs=TIME_RTOL * engine.system.period)


def test_dense_box_next_collision_is_the_fresh_engines():
    """phi = 0.45: about a quarter of the events are stale and re-selected."""
    engine = Engine(system_from_scene(box_scene(n=300, phi=0.45, seed=4)),
                    *initial_state(box_scene(n=300, phi=0.45, seed=4)))
    engine.run(np.inf, max_events=20_000)
    stale0 = engine.counts[el.C_INVALID]
    _check_next_collisions(engine, checks=40, events_between=1_500)
    assert engine.counts[el.C_INVALID] - stale0 > 0.15 * 40 * 1_500


def test_column_next_collision_is_the_fresh_engines():
    """The default column (plate, side walls, lid, friction, TC model): re-selection must
    respect the plate, whose root finder only searched up to the earliest event."""
    scene = Scene.default().with_values({"grains.count": 120})
    engine = Engine(system_from_scene(scene), *initial_state(scene))
    engine.run(0.3)
    counts0 = engine.counts.copy()
    _check_next_collisions(engine, checks=40, events_between=1_000)
    done = engine.counts - counts0
    assert done[el.C_INVALID] > 0 and done[el.EV_PLATE] > 0 and done[el.EV_WALL] > 0


def test_plate_clear_time_is_when_the_sphere_can_first_touch_the_plate_top():
    system = system_from_scene(Scene.default())
    g, r, a0, tol = (system.fp[k] for k in (F_G, F_RADIUS, F_A0, F_PLATE_TOL))
    top = r + a0 + tol
    for z, vz in [(5e-3, 0.0), (5e-3, 0.3), (5e-3, -0.3), (top + 1e-9, -2.0), (0.2, 1.5)]:
        s = plate_clear_time(z, vz, g, r, a0, tol)
        assert z + vz * s - 0.5 * g * s * s == pytest.approx(top, rel=1e-12)
        assert vz - g * s < 0.0                               # coming down
        h = np.linspace(0.0, s, 1001)[:-1]
        assert np.all(z + vz * h - 0.5 * g * h * h > top)
    assert plate_clear_time(top - 1e-6, 1.0, g, r, a0, tol) == 0.0
    assert plate_clear_time(5e-3, 1.0, 0.0, r, a0, tol) == math.inf    # never comes down


@njit(cache=True)
def _replay(times, tree, idx, vals):
    """Set times[idx[k]] = vals[k] and update, one by one; returns the winners."""
    out = np.empty(idx.shape[0], np.int64)
    for k in range(idx.shape[0]):
        times[idx[k]] = vals[k]
        update(times, tree, idx[k])
        out[k] = tree[1]
    return out


@pytest.mark.parametrize("n", [1, 3, 5, 17, 300, 4097])
def test_four_ary_tree_yields_the_earliest_time_and_the_lowest_index_on_ties(n):
    leaves = leaves_for(n)
    assert leaves >= n and leaves & (leaves - 1) == 0 and leaves.bit_length() % 2 == 1  # 4^k
    rng = np.random.default_rng(n)
    t = rng.uniform(0, 1, n)
    times, tree = new_queue(n)
    times[:n] = t
    build(times, tree)
    assert tree[1] == np.argmin(t)
    m = 5_000
    idx = rng.integers(n, size=m)
    # coarse values: many ties; and some +inf
    vals = np.where(rng.uniform(size=m) < 0.2, np.inf, np.round(rng.uniform(0, 1, m), 2))
    winners = _replay(times, tree, idx, vals)
    for k in range(m):
        t[idx[k]] = vals[k]
        if t.min() < np.inf:
            assert winners[k] == np.flatnonzero(t == t.min())[0]
    np.testing.assert_array_equal(times[:n], t)
