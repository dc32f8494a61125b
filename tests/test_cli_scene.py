"""The `lfo` command: scene printing, JSON, writing, and one-line errors with exit code 2."""

import json
import subprocess
import sys

import pytest

from lfo.app.cli import main
from lfo.core.scene import Scene


def test_scene_json_has_scene_and_derived(capsys):
    assert main(["scene", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["scene"]["grains"]["diameter"] == 1e-3
    for key in ("N", "F", "Gamma", "S_d", "B", "tau_osc", "tau_heat", "tau_d"):
        assert key in out["derived"]
    assert out["derived"]["N"] == 300


def test_scene_write_then_read_back(tmp_path, capsys):
    target = tmp_path / "scene.toml"
    assert main(["scene", "--write", str(target)]) == 0
    assert Scene.from_toml(target) == Scene.default()
    assert main(["scene", "--write", str(target)]) == 2  # refuses to overwrite
    assert "already exists" in capsys.readouterr().err


@pytest.mark.parametrize("toml, words", [
    ("[grains]\ndiameter = 6e-3\n", "grains.diameter"),
    ("[grains]\nlayers = 200\n", "taller than"),
    ("[contacts.particle]\nrestitution = { law = \"constant\", r0 = 1.5 }\n", "r0 = 1.5"),
    ("[driving]\namplitude = 0.0\n", "driving.amplitude"),
    ("[driving]\nfrequency = -1.0\n", "driving.frequency"),
    ("[grains]\nlayers = 12\ncount = 300\n", "both given"),
    ("[grains]\ndiamter = 1e-3\n", "did you mean 'diameter'"),
    ("[grains]\ndiameter = \"big\"\n", "wrong type"),
])
def test_bad_scene_gives_one_line_and_exit_code_2(tmp_path, toml, words):
    path = tmp_path / "bad.toml"
    path.write_text(toml)
    proc = subprocess.run([sys.executable, "-m", "lfo.app.cli", "scene", str(path)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0]
    assert "Traceback" not in proc.stderr


def test_missing_scene_file(capsys):
    assert main(["scene", "/nonexistent/scene.toml"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_run_rejects_an_unknown_route(capsys):
    assert main(["run", "--routes", "particles,magic"]) == 2
    err = capsys.readouterr().err
    assert "unknown route 'magic'" in err
