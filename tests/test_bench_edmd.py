"""benchmarks/bench_edmd.py --smoke: runs end to end without an EDMD checkout (it says why and
measures ours alone), and its start state and collision rate are those of the hard-sphere fluid:
no two spheres overlap, and ours collides at the Enskog rate with the Carnahan-Starling contact
value, 12 phi g(sigma)/sqrt(pi) = 5.033 pair collisions per particle per tau at phi = 0.30."""

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from particles.min_distance import min_pair_distance

ROOT = Path(__file__).resolve().parent.parent


def test_smoke_mode_without_edmd(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_edmd.py"), "--smoke",
                          "--out", str(tmp_path), "--edmd", str(tmp_path / "no-such-checkout")],
                         env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    assert "EDMD: not run (--edmd" in out.stdout and "not a folder" in out.stdout
    row = re.search(r"^ours\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)", out.stdout, re.MULTILINE)
    assert row, out.stdout
    per_particle_tau, z = float(row.group(3)), float(row.group(4))
    phi = 0.30
    g = (1 - phi / 2) / (1 - phi) ** 3
    assert abs(per_particle_tau / (12 * phi * g / math.sqrt(math.pi)) - 1) < 0.03
    assert abs(z / (1 + 4 * phi * g) - 1) < 0.03
    start = next(tmp_path.glob("start_n500_phi0.30_*.sph"))
    lines = start.read_text().splitlines()
    assert int(lines[0]) == 500
    side = float(lines[1].split()[0])
    assert side == float(lines[1].split()[2])
    assert abs(500 * math.pi / 6 / side**3 - phi) < 1e-12
    pos = np.array([[float(v) for v in line.split()[1:4]] for line in lines[2:]])
    assert pos.shape == (500, 3)
    assert min_pair_distance(np.mod(pos, side), [side] * 3) >= 1.0 - 1e-9   # contacts at sigma, rounded
