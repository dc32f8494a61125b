"""A ball bouncing on a (nearly) still plate with e = 0.5 makes infinitely many collisions
in the finite time sqrt(2h/g)(1 + e)/(1 − e) (McNamara & Young 1992): the run must stop
with a CollapseError naming the plate, the time and a remedy — by the collision-streak
rule, and, with that rule switched off, by the stalled-time rule — never hang, and leave
a finished run file with every sample before the collapse."""

import dataclasses
import importlib
import math
import time

import numpy as np
import pytest

from lfo.core.errors import CollapseError
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from particles.system import I_COLLAPSE_STREAK, system_from_scene

# the module (the package attribute particles.simulate is the function)
sim = importlib.import_module("particles.simulate")
LAW = {"restitution": {"law": "constant", "r0": 0.5}, "friction": 0.0, "tc": 0.0}


def ball_scene():
    return Scene.from_dict({"grains": {"count": 1},
                            "driving": {"amplitude": 1e-9, "frequency": 10.0},
                            "contacts": {"particle": LAW, "wall": LAW},
                            "run": {"initial_temperature": 1e-12}})


def expected_collapse_time(scene):
    """Upper bound sqrt(2h/g)(1+e)/(1-e) on the end of the bounces, with h = 2 mm above
    the ball's start (one ball of a 'gas' starts on the plate's top, moving at ~1 um/s)."""
    h = 2e-3
    e = 0.5
    return math.sqrt(2 * h / scene.driving.gravity) * (1 + e) / (1 - e)


@pytest.mark.parametrize("streak_rule", [True, False])
def test_ball_collapsing_on_the_plate_stops_with_a_message(tmp_path, monkeypatch, streak_rule):
    scene = ball_scene()
    if not streak_rule:
        def without_streak_rule(s):
            system = system_from_scene(s)
            ip = system.ip.copy()
            ip[I_COLLAPSE_STREAK] = 2**62
            return dataclasses.replace(system, ip=ip)
        monkeypatch.setattr(sim, "system_from_scene", without_streak_rule)
    out = tmp_path / "ball.h5"
    start = time.monotonic()
    with pytest.raises(CollapseError) as info:
        sim.simulate(scene, out=out, duration=5.0, progress=False)
    assert time.monotonic() - start < 120
    message = str(info.value)
    assert "\n" not in message and "the plate" in message and "TC model" in message
    assert ("stalled" in message) != streak_rule
    t_collapse = float(message.split("at t = ")[1].split(" s")[0])
    assert 0 < t_collapse < expected_collapse_time(scene)
    with RunFile(out) as rf:
        assert rf.complete and "inelastic collapse" in rf.stats["end_reason"]
        z = rf.timeseries("z_cm")
        assert len(z) == math.floor(t_collapse * rf.fs) + 1
        assert np.all(z > 0)
