"""docs/tutorial.py runs as written (as py-pde runs its examples), on its 20 s particle run."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The particles' F = 8 reference under the default (cited) contact law: the 60 s run of
#: studies/results/particles_reference.md (an independent, three times longer run of the same scene).
F8_F_LFO_HZ, F8_F_LFO_ERR_HZ = 6.92, 0.10


def test_tutorial_runs_and_its_particles_meet_the_reference(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, str(ROOT / "docs" / "tutorial.py"), "--out", str(tmp_path)],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    for name in ("analysis.png", "steady.png", "modes.png", "compare.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG", name
    assert (tmp_path / "f8.log").exists()
    summary = json.loads((tmp_path / "summary.json").read_text())
    particles, continuum = summary["particles"], summary["continuum"]
    assert particles["peak_found"] and continuum["peak_found"]
    # the 20 s run against the 60 s reference, within 4 combined standard errors
    sd = math.hypot(particles["f_lfo_err_hz"], F8_F_LFO_ERR_HZ)
    assert abs(particles["f_lfo_hz"] - F8_F_LFO_HZ) < 4 * sd
    # the comparison's rows carry the same two records
    assert summary["rows"]["f_lfo"]["particles"] == particles["f_lfo_hz"]
    assert summary["rows"]["f_lfo"]["continuum"] == pytest.approx(continuum["f_lfo_hz"], rel=1e-9)
