"""One ball on the plate: exact bouncing against analytic results (docs/physics.md §3.6)."""

import dataclasses
import math

import numpy as np
import pytest

from lfo.core.scene import Scene
from particles import event_loop as el
from particles.engine import Engine
from particles.system import F_A0, F_CURV, F_G, F_OMEGA0, system_from_scene


def one_ball_scene(r0):
    law = {"restitution": {"law": "constant", "r0": r0}, "friction": 0.0, "tc": 0.0}
    return Scene.from_dict({"container": {"lid": False},
                            "grains": {"count": 1},
                            "contacts": {"particle": law, "wall": law}})


def ball(system, z, vz=0.0):
    return Engine(system, [[2.5e-3, 2.5e-3, z]], [[0.0, 0.0, vz]])


def test_elastic_ball_on_fixed_plate_keeps_its_apex_over_1e4_bounces():
    system = system_from_scene(one_ball_scene(1.0))
    fp = system.fp.copy()
    fp[F_A0], fp[F_OMEGA0], fp[F_CURV] = 0.0, 0.0, fp[F_G]   # a plate at rest at z = 0
    system = dataclasses.replace(system, fp=fp)
    g, r, z0 = fp[F_G], 0.5e-3, 10e-3
    engine = ball(system, z0)
    while engine.counts[el.EV_PLATE] < 10_000:
        engine.run(np.inf, max_events=100_000)
    pos, vel = engine.positions_at(engine.next_event_time)
    apex = pos[0, 2] + vel[0, 2] ** 2 / (2 * g)
    assert apex == pytest.approx(z0, rel=1e-9)
    # the bounce period is the free-fall time 2 sqrt(2 h / g) of the drop height h = z0 - R
    t = engine.time + (engine.next_event_time - engine.t)
    period = 2 * math.sqrt(2 * (z0 - r) / g)
    assert engine.counts[el.EV_PLATE] == pytest.approx(t / period + 0.5, abs=1.0)


def test_bounce_on_vibrating_plate_follows_the_collision_rule_at_the_found_time():
    e = 0.8
    system = system_from_scene(one_ball_scene(e))
    g, a0, w0, r = system.fp[F_G], system.fp[F_A0], system.fp[F_OMEGA0], 0.5e-3
    engine = ball(system, 6e-3)
    checked = 0
    t_prev = 0.0
    while checked < 300:
        i = engine.tree[1]
        t = engine.next_event_time
        if engine.ev_type[i] == el.EV_PLATE:
            pos, vel = engine.positions_at(t)
            # no earlier contact since the previous event (fine scan of the gap)
            s = np.linspace(t_prev, t, 2001)[1:-1]
            dt = s - engine.tloc[0]
            gap = (engine.pos[0, 2] + engine.vel[0, 2] * dt - 0.5 * g * dt**2 - r
                   - a0 * np.sin(w0 * s))
            assert (gap > 0).all()
            plate_z, plate_v = a0 * math.sin(w0 * t), a0 * w0 * math.cos(w0 * t)
            assert pos[0, 2] - r - plate_z == pytest.approx(0.0, abs=1e-13)
            v_in = vel[0, 2]
            assert v_in < plate_v
            engine.run(np.inf, max_events=1)
            assert engine.vel[0, 2] == pytest.approx(plate_v - e * (v_in - plate_v), rel=1e-12, abs=1e-15)
            checked += 1
        else:
            engine.run(np.inf, max_events=1)
        t_prev = t
        if engine.t + 1.0 < t:
            # as simulate() does at checkpoints: shift the clock by whole plate periods so
            # that local times (and their round-off) stay small
            engine.checkpoint_boundary(engine.next_event_time)
            t_prev = engine.t
