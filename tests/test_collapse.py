"""Inelastic collapse: a dense bed with constant e = 0.5 and no TC model must stop with
CollapseError (naming the pair, the time and a remedy) within a bounded wall time, leaving
a finished run file with the samples up to the collapse; with the TC model on, the same
bed runs on.

A resting bed with a constant e < 1 collapses for a physical reason: a grain bouncing on
a support with e < 1 makes infinitely many collisions in the finite time
2 v0 / (g (1 − e)) (McNamara & Young, Phys. Fluids A 4, 496 (1992)). Each simulation runs
in a child process killed after CHILD_TIMEOUT_S, so a hanging engine fails the test
instead of hanging CI.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lfo.core.runfile import RunFile

CHILD_TIMEOUT_S = 300     # kills a hanging engine (includes a cold numba compile)
MAX_RUN_WALL_S = 120      # the engine must stop within this (s), a cold JIT compile included

CHILD = r"""
import json, sys, time
from lfo.core.errors import UserError
from lfo.core.scene import Scene
from particles.simulate import simulate

tc, duration, temperature = (float(a) for a in sys.argv[1:4])
out = sys.argv[4]
law = {"restitution": {"law": "constant", "r0": 0.5}, "friction": 0.0, "tc": tc}
scene = Scene.from_dict({"grains": {"layers": 12.0},
                         "contacts": {"particle": law, "wall": law},
                         "run": {"duration": duration, "transient": 0.0,
                                 "initial_temperature": temperature}})
start = time.monotonic()
try:
    path = simulate(scene, out, progress=False)
    report = {"error": None, "path": str(path)}
except UserError as exc:
    report = {"error": type(exc).__name__, "message": str(exc)}
report["wall_s"] = time.monotonic() - start
print(json.dumps(report))
"""


def run_child(tc, duration, out, temperature=0.0):
    done = subprocess.run([sys.executable, "-c", CHILD, str(tc), str(duration), str(temperature),
                           str(out)],
                          capture_output=True, text=True, timeout=CHILD_TIMEOUT_S)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("temperature", [0.0, 1e-6])
def test_dense_bed_with_constant_restitution_collapses_with_message(tmp_path, temperature):
    """temperature 0: a packed bed at rest; 1e-6 J: a gas that falls into a bed first."""
    out = tmp_path / "collapse.h5"
    report = run_child(tc=0.0, duration=5.0, out=out, temperature=temperature)
    assert report["error"] == "CollapseError"
    assert report["wall_s"] < MAX_RUN_WALL_S
    message = report["message"]
    assert "\n" not in message and "inelastic collapse" in message
    assert re.search(r"particle \d+ and (particle \d+|the plate|a side wall|the lid)", message)
    t_collapse = float(re.search(r"at t = ([0-9.eE+-]+) s", message).group(1))
    assert 0.0 <= t_collapse < 5.0
    assert "tc" in message and "restitution" in message          # the remedies
    with RunFile(Path(out)) as rf:
        assert rf.complete
        assert rf.stats["end_reason"] in message
        z_cm = rf.timeseries("z_cm")
        # every sample at n / fs <= t_collapse was written, none after it
        assert len(z_cm) == int(t_collapse * rf.fs) + 1
        assert (z_cm > 0).all()


def test_same_bed_with_tc_model_does_not_collapse(tmp_path):
    out = tmp_path / "tc.h5"
    report = run_child(tc=1e-5, duration=0.05, out=out)
    assert report["error"] is None, report
    with RunFile(Path(report["path"])) as rf:
        assert rf.complete and rf.stats["end_reason"] == "duration reached"
        assert len(rf.timeseries("z_cm")) == round(0.05 * rf.fs)
        assert rf.stats["tc_elastic"] > 0
