"""The README's ``lfo analyze examples/acq1.txt examples/acq2.txt --fs 500 --f0 55.7`` line, run as
written, recovers the true LFO stated in the files' headers; the files are what their script makes."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from lfo.app.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def readme_line():
    """The README's command that analyses the example acquisitions, as words."""
    lines = [line.split("#")[0].strip() for line in (ROOT / "README.md").read_text().splitlines()]
    found = [line for line in lines if line.startswith("lfo analyze examples/acq1.txt")]
    assert len(found) == 1, "the README names the example acquisitions once"
    return shlex.split(found[0])


def truth(path):
    """The true parameters from a file's header comment."""
    head = "\n".join(line for line in path.read_text().splitlines()[:10] if line.startswith("#"))
    value = {k: float(v) for k, v in re.findall(r"(f_LFO|tau|I_LFO) = ([0-9.e+-]+)", head)}
    return value["f_LFO"], value["tau"], value["I_LFO"]


def test_readme_line_recovers_the_true_lfo(monkeypatch, capsys):
    argv = readme_line()
    assert argv[:2] == ["lfo", "analyze"]
    monkeypatch.chdir(ROOT)
    assert main(argv[1:]) == 0
    text = capsys.readouterr().out
    assert "LFO analysis of 2 acquisition(s): 120 s at 500 Hz, f0 = 55.7 Hz" in text

    assert main(argv[1:] + ["--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    f_true, tau_true, i_true = truth(EXAMPLES / "acq1.txt")
    assert truth(EXAMPLES / "acq2.txt") == (f_true, tau_true, i_true)
    # the analysis's calibrated tolerances (tests/test_analysis.py), and within 4 standard errors
    assert r["f_lfo_hz"] == pytest.approx(f_true, rel=0.02)
    assert abs(r["f_lfo_hz"] - f_true) < 4 * r["f_lfo_err_hz"]
    assert r["tau_s"] == pytest.approx(tau_true, rel=0.10)
    assert abs(r["tau_s"] - tau_true) < 4 * r["tau_err_s"]
    assert r["i_lfo"] == pytest.approx(i_true, rel=0.15)


def test_the_files_are_what_the_script_writes(tmp_path):
    done = subprocess.run([sys.executable, str(EXAMPLES / "make_acquisitions.py"), "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr
    for name in ("acq1.txt", "acq2.txt"):
        assert (tmp_path / name).read_bytes() == (EXAMPLES / name).read_bytes(), name
