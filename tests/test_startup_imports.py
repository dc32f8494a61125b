"""Start-up of a particle run: `lfo particles` imports only its own route. A fresh interpreter
runs a short particle simulation through the command line and must not have imported the
continuum, the linear modes, the camera, plotting, sweeps or SciPy's linear algebra, sparse
matrices and k-d trees (each costs a sizeable share of the whole process's CPU time:
benchmarks/bench_startup.py measures it); and the command line registers only the sub-command
it is given."""

import json
import os
import subprocess
import sys
from pathlib import Path

from lfo.app.cli import COMMANDS, _commands_to_register, build_parser

ROOT = Path(__file__).resolve().parent.parent
NOT_NEEDED = ("hydro", "linear_stability", "lfo.camera", "lfo.analysis", "lfo.app.sweep", "matplotlib", "dask",
              "pde", "skfem", "ase", "scipy.linalg", "scipy.sparse", "scipy.spatial", "scipy.integrate",
              "scipy.optimize", "scipy.signal")

CHILD = """
import json, sys
from lfo.app.cli import main
code = main(["particles", "--duration", "0.002", "--out", sys.argv[1], "--quiet"])
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def test_particle_run_imports_only_its_route(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path / "run.h5")], env=env,
                         capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["code"] == 0
    loaded = [m for m in result["modules"] if any(m == p or m.startswith(p + ".") for p in NOT_NEEDED)]
    assert loaded == []
    assert "lfo.app.commands.hydro" not in result["modules"]


def test_only_the_named_command_is_registered():
    assert _commands_to_register(["particles", "--duration", "1"]) == ("particles",)
    assert _commands_to_register(["--help"]) == COMMANDS
    assert _commands_to_register(["no-such-command"]) == COMMANDS
    assert _commands_to_register([]) == COMMANDS
    choices = build_parser(["particles"])._subparsers._group_actions[0].choices
    assert list(choices) == ["particles"]
    assert set(build_parser(["--help"])._subparsers._group_actions[0].choices) >= {"particles", "hydro", "run"}
