"""Every script in benchmarks/ and studies/ answers ``--help``: its imports resolve and its options parse.

One child process of the test's own interpreter runs each script as ``__main__`` with ``--help`` (the
package's imports are loaded once, which keeps this fast); each script's exit code and output come back
as JSON and are checked one test per script.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = sorted(p.relative_to(ROOT).as_posix() for folder in ("benchmarks", "studies")
                 for p in (ROOT / folder).glob("*.py"))

CHILD = r"""
import contextlib, io, json, os, runpy, sys, traceback
out = {}
for script in sys.argv[1:]:
    buffer = io.StringIO()
    sys.argv = [script, "--help"]
    sys.path.insert(0, os.path.dirname(os.path.abspath(script)))   # as `python SCRIPT` has it
    code = None
    try:
        with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(buffer):
            runpy.run_path(script, run_name="__main__")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        code, buffer = -1, io.StringIO(traceback.format_exc())
    sys.path.pop(0)
    out[script] = {"code": code, "output": buffer.getvalue()}
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def answers() -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
               MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-c", CHILD, *SCRIPTS], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_scripts_found():
    assert "benchmarks/bench_particles.py" in SCRIPTS and "studies/plate_frame_lfo.py" in SCRIPTS


@pytest.mark.parametrize("script", SCRIPTS)
def test_script_answers_help(answers, script):
    answer = answers[script]
    assert answer["code"] == 0, answer["output"]
    assert answer["output"].startswith("usage: "), answer["output"]
