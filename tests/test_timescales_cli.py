"""``lfo timescales``: user errors are one line with exit code 2; a small particle run gives the table, the JSON
and the figure, with the paper's scalings computed from the scene's drive (a0 f0/g, F a0 f0/g, a0 f0/(g ε F))."""

import json

import pytest

from lfo.app.cli import main
from lfo.core.scene import Scene

SMALL = ["--set", "grains.layers=4", "--hold", "0.2", "--repeats", "3", "--start", "0.3"]


@pytest.mark.parametrize("argv, words", [
    (["--routes", "particles,bogus"], ["--routes bogus", "particles,continuum,modes"]),
    (["--duration", "1.0", "--start", "0.5", "--hold", "1.0"], ["--duration 1.0", ">= 2.5"]),
    (["--seeds", "0"], ["--seeds 0", ">= 1"]),
    (["--step", "5"], ["driving.schedule_step = 5", "<= 1"]),
    (["--hold", "0.001"], ["driving.schedule_hold = 0.001", "one drive period"]),
])
def test_user_errors_are_one_line(argv, words, capsys, tmp_path):
    assert main(["timescales", "--workdir", str(tmp_path), "--quiet", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err
    for word in words:
        assert word in err


def test_particle_route_table_json_and_plot(capsys, tmp_path):
    argv = ["timescales", *SMALL, "--routes", "particles", "--workdir", str(tmp_path), "--quiet"]
    assert main([*argv, "--json", "--plot", str(tmp_path / "t.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    scene = Scene.default().with_values({"grains.layers": 4})
    a0f0_g = scene.driving.amplitude * scene.driving.frequency / scene.driving.gravity
    paper = out["paper_s"]
    assert paper["tau_osc"] == pytest.approx(a0f0_g, rel=1e-12)
    assert paper["tau_heat"] == pytest.approx(4 * a0f0_g, rel=1e-12)
    assert paper["tau_diss"] == pytest.approx(a0f0_g / (4 * paper["epsilon"]), rel=1e-12)
    windows = out["routes"]["particles"]["windows"]
    assert windows["step_up/kinetic_energy"] == windows["step_down/z_cm"] == windows["drive_off/mechanical_energy"] == 3
    assert (tmp_path / "t.png").stat().st_size > 10_000
    assert main(argv) == 0                                  # the runs are reused
    table = capsys.readouterr().out
    assert "tau_heat" in table and "paper scaling" in table and "reused" in table
