"""Neighbour lists miss no collision: the engine against a brute-force all-pairs reference.

The reference below is an independent event-driven code: after every collision it tests
every pair at each of its 27 periodic images (no cells, no lists, no queue) and moves every
sphere to the next collision. Event-driven hard spheres are chaotic, so two exact codes
agree to round-off only for a few collisions per sphere; that is enough: one missed or
spurious collision changes a velocity by O(1).
"""

import math

import numpy as np
import pytest

from lfo.core.scene import Scene
from particles import event_loop as el
from particles.engine import Engine
from particles.initial_state import initial_state
from particles.neighbours import CODE_BITS, CODE_MASK
from particles.system import F_SKIN, system_from_scene
from test_particles_scenes import box_scene

IMAGES = np.array([(ox, oy, oz) for ox in (-1, 0, 1) for oy in (-1, 0, 1) for oz in (-1, 0, 1)],
                  float)


def brute_force_box(pos, vel, d, side, t_end):
    """Elastic spheres in a periodic cube to time t_end (s); returns (pos, vel, collisions)."""
    pos, vel = pos.copy(), vel.copy()
    n = len(pos)
    iu, ju = np.triu_indices(n, 1)
    t, collisions = 0.0, 0
    while True:
        dr = (pos[iu] - pos[ju])[:, None, :] + IMAGES[None] * side       # (pairs, 27, 3)
        dv = (vel[iu] - vel[ju])[:, None, :]
        b = np.sum(dr * dv, axis=-1)
        v2 = np.sum(dv * dv, axis=-1)
        c = np.sum(dr * dr, axis=-1) - d * d
        disc = b * b - v2 * c
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where((b < 0) & (disc > 0), c / (np.sqrt(np.maximum(disc, 0)) - b), np.inf)
        k = np.unravel_index(np.argmin(s), s.shape)
        step = s[k]
        if t + step >= t_end:
            return np.mod(pos + vel * (t_end - t), side), vel, collisions
        t += step
        pos += vel * step
        i, j = iu[k[0]], ju[k[0]]
        normal = dr[k] + dv[k[0], 0] * step
        normal /= np.linalg.norm(normal)
        dvn = np.dot(vel[i] - vel[j], normal)
        vel[i] -= dvn * normal
        vel[j] += dvn * normal
        collisions += 1


@pytest.mark.parametrize("skin", [0.02, 0.6])
def test_lists_give_the_brute_force_trajectory(skin):
    """40 spheres at phi = 0.3, ~6 collisions per sphere: the same state to 1e-5 (in d and
    in m/s at a thermal speed of 1 m/s; round-off differences grow ~1e-16 -> ~1e-7 here).
    A tiny skin and a large one (clipped to L/3 - d = 0.37 d by the box's 4.1 d period)."""
    scene = box_scene(n=40, phi=0.3, seed=3)
    system = system_from_scene(scene, skin_rel=skin)
    d, side = scene.grains.diameter, scene.container.width_x
    assert system.fp[F_SKIN] == pytest.approx(min(skin * d, side / 3 - d))
    pos0, vel0 = initial_state(scene)
    engine = Engine(system, pos0, vel0)
    t_end = 2.5e-3
    engine.run(t_end)
    pos, vel = engine.positions_at(t_end)
    ref_pos, ref_vel, collisions = brute_force_box(pos0, vel0, d, side, t_end)
    assert collisions == engine.counts[el.EV_PAIR] and collisions > 3 * 40
    gap = np.mod(pos - ref_pos + side / 2, side) - side / 2
    assert np.abs(gap).max() < 1e-5 * d
    np.testing.assert_allclose(vel, ref_vel, atol=1e-5)


def test_lists_are_symmetric_and_complete_after_many_updates():
    """After 1e5 events every pair of list centres within d + skin is in both lists, with
    the image that brings it in range, and no list holds anyone else; each entry knows the
    slot of its opposite entry."""
    scene = box_scene(n=300, phi=0.45, seed=4)
    engine = Engine(system_from_scene(scene), *initial_state(scene))
    engine.run(math.inf, max_events=100_000)
    assert engine.counts[el.EV_LIST] > 5_000                       # many list updates happened
    d, skin = scene.grains.diameter, engine.system.fp[F_SKIN]
    side = scene.container.width_x
    cen = engine.cen
    expected = set()
    for i in range(len(cen)):
        rel = cen[i] - cen                                 # i minus j
        rel -= side * np.round(rel / side)
        for j in np.flatnonzero(np.sum(rel**2, axis=1) < (d + skin) ** 2):
            if j != i:
                expected.add((i, int(j)))
    found = set()
    for i in range(len(cen)):
        for entry in engine.nbr[i, :engine.nnbr[i]]:
            j, code = int(entry) >> CODE_BITS, int(entry) & CODE_MASK
            found.add((i, j))
            shifted = cen[i] - cen[j] - engine.image[code]
            assert np.sum(shifted**2) < (d + skin) ** 2 * (1 + 1e-9)
    for i in range(len(cen)):                              # back slots point at each other
        for k in range(engine.nnbr[i]):
            j, q = engine.nbr[i, k] >> CODE_BITS, engine.back[i, k]
            assert engine.nbr[j, q] >> CODE_BITS == i and engine.back[j, q] == k
            assert (engine.nbr[j, q] & CODE_MASK) == 26 - (engine.nbr[i, k] & CODE_MASK)
    assert found == expected
    # every grain is still within skin/2 of its list centre
    pos, _ = engine.positions_at(engine.next_event_time)
    off = pos - cen
    off -= side * np.round(off / side)
    assert np.linalg.norm(off, axis=1).max() <= skin / 2 * (1 + 1e-12)


def test_column_trajectory_does_not_depend_on_the_skin():
    """The default column (gravity, side walls, vibrating plate, friction, TC) from its packed
    bed with a tiny and a large skin: very different lists and list updates, the same
    collisions, so the same state to round-off grown by chaos (~1e-6 d and ~1e-6 m/s after
    0.02 s); a missed or spurious collision would change a velocity by O(0.1 m/s)."""
    scene = Scene.default()
    pos0, vel0 = initial_state(scene)
    states = []
    for skin in (0.02, 0.6):
        engine = Engine(system_from_scene(scene, skin_rel=skin), pos0, vel0)
        engine.run(0.02)
        states.append((engine.positions_at(0.02), engine.counts.copy()))
    ((pos_a, vel_a), counts_a), ((pos_b, vel_b), counts_b) = states
    assert counts_a[el.EV_PAIR] == counts_b[el.EV_PAIR] and counts_a[el.EV_PAIR] > 10 * scene.n_particles
    assert counts_a[el.EV_LIST] > 5 * counts_b[el.EV_LIST]                 # the tiny skin updates far more often
    assert np.abs(pos_a - pos_b).max() < 1e-4 * scene.grains.diameter
    np.testing.assert_allclose(vel_a, vel_b, atol=1e-4)
