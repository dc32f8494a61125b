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
    assert windows["step_up/kinetic_energy"] == windows["step_down/z_cm"] == windows["drive_off/fluctuation_energy"] == 3
    assert (tmp_path / "t.png").stat().st_size > 10_000
    assert main(argv) == 0                                  # the runs are reused
    table = capsys.readouterr().out
    assert "tau_heat" in table and "paper scaling" in table and "reused" in table


def test_modes_route_takes_the_linear_modes_modules(capsys, tmp_path, monkeypatch):
    """The modes route imports linear_stability.mode_timescales and .mode_response only when asked for, and
    puts their times in the table and their responses in the figure (here stand-ins with known values)."""
    import sys
    import types

    import numpy as np

    calls = []
    timescales_module = types.ModuleType("linear_stability.mode_timescales")
    timescales_module.mode_timescales = lambda scene, model=None, floquet=None: {
        "tau_osc_s": 0.011, "tau_heat_s": 0.22, "tau_diss_s": 0.033, "tau_lfo_s": 1 / 20.0,
        "lfo_eigenvalue": [-20.0, 90.9]}
    response_module = types.ModuleType("linear_stability.mode_response")

    def predicted_response(scene, protocol, t, step=0.1, model=None):
        calls.append((protocol, step, len(t)))
        return {"kinetic_energy": 1e-5 * np.exp(-t / 0.22), "z_cm": 1e-3 * np.exp(-t / 0.011)}

    response_module.predicted_response = predicted_response
    monkeypatch.setitem(sys.modules, "linear_stability.mode_timescales", timescales_module)
    monkeypatch.setitem(sys.modules, "linear_stability.mode_response", response_module)
    assert main(["timescales", "--routes", "modes", "--json", "--plot", str(tmp_path / "m.png"), "--hold", "0.5",
                 "--workdir", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["routes"]["modes"]["times_s"] == {"tau_osc": 0.011, "tau_heat": 0.22, "tau_diss": 0.033,
                                                 "tau_lfo": 1 / 20.0}        # the LFO's decay time, −1/Re λ
    f0 = Scene.default().driving.frequency
    assert sorted(calls) == [(p, 0.1, int(0.5 * f0)) for p in ("drive_off", "step_down", "step_up")]
    assert (tmp_path / "m.png").stat().st_size > 10_000
