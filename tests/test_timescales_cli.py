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


def test_modes_route_fits_the_predicted_responses(capsys, tmp_path, monkeypatch):
    """The modes route fits its predicted responses with the measured routes' fits and keeps the named modes apart:
    stand-ins for the continuum's solution and the sums of modes, with known times — K relaxing as one exponential
    (τ_heat), z_CM ringing as one damped cosine (τ_osc = 1/ω, τ_lfo) — give them back in the table's modes column;
    τ_diss is the drive off's K0/|dK/dt|; the named modes' times are another block."""
    from types import SimpleNamespace

    import numpy as np

    import lfo.app.continuum
    import linear_stability.mode_response

    tau_heat, omega, tau_lfo, K0, rate = 0.22, 90.9, 0.05, 3e-5, -6e-3
    calls = []
    named = {"tau_osc_s": 0.0166, "tau_heat_s": 0.0221, "tau_diss_s": 0.0247, "tau_lfo_s": 0.0575,
             "source": "Floquet modes (stand-in)"}

    def predicted_response(scene, protocol, t, step=0.1, model=None, basis=None, bin_width=None):
        calls.append((protocol, step, len(t), basis))
        if protocol == "drive_off":
            return {"t": t, "kinetic_energy": rate * t, "fluctuation_energy": rate * t, "kinetic_energy_steady_j": K0,
                    "kinetic_energy_rate_w": rate, "cooling_time_s": K0 / abs(rate)}
        sign = 1.0 if protocol == "step_up" else -1.0
        return {"t": t, "kinetic_energy": sign * 1e-5 * -np.expm1(-t / tau_heat),
                "z_cm": sign * 1e-4 * (1 - np.exp(-t / tau_lfo) * np.cos(omega * t)), "unresolved_share": 0.01}

    solution = SimpleNamespace(moving_plate=True, scene=None, model=None, steady=None)
    monkeypatch.setattr(lfo.app.continuum, "scene_continuum", lambda scene, lfo=True: solution)
    monkeypatch.setattr(lfo.app.continuum, "solution_timescales", lambda sol: named)
    monkeypatch.setattr(linear_stability.mode_response, "predicted_response", predicted_response)
    assert main(["timescales", "--routes", "modes", "--json", "--plot", str(tmp_path / "m.png"), "--hold", "0.5",
                 "--workdir", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)["routes"]["modes"]
    times = out["times_s"]
    assert times["tau_heat"] == pytest.approx(tau_heat, rel=1e-3)          # the exp fit's tolerance
    assert times["tau_osc"] == pytest.approx(1 / omega, rel=1e-3)
    assert times["tau_lfo"] == pytest.approx(tau_lfo, rel=1e-3)
    assert times["tau_diss"] == pytest.approx(K0 / abs(rate), rel=1e-12)
    assert set(out["errors_s"].values()) == {None}
    assert out["named_modes"] == named
    scene = Scene.default()
    f0, fs = scene.driving.frequency, scene.run.sample_rate
    held = {kind: round(hold * f0) / f0 for kind, hold in (("drive_off", 0.15), ("step", 0.5))}   # whole periods
    assert sorted(c[:3] for c in calls) == [("drive_off", 0.1, int(held["drive_off"] * fs + 1e-9)),
                                            ("step_down", 0.1, int(held["step"] * f0 + 1e-9)),
                                            ("step_up", 0.1, int(held["step"] * f0 + 1e-9))]
    assert len({id(c[3]) for c in calls}) == 1                # one basis for the three protocols
    assert (tmp_path / "m.png").stat().st_size > 10_000
    assert main(["timescales", "--routes", "modes", "--hold", "0.5", "--workdir", str(tmp_path)]) == 0
    table = capsys.readouterr().out
    assert "named modes (Floquet modes (stand-in)" in table and "tau_diss 24.7 ms" in table


def test_modes_route_keeps_the_named_modes_when_the_fixed_plate_fails(capsys, tmp_path, monkeypatch):
    """A moving-plate scene whose fixed plate has no steady state (a sweep point at strong drive) or whose mode
    search does not converge still reports its named (Floquet) modes, with the failure in a note."""
    from types import SimpleNamespace

    import lfo.app.continuum
    from lfo.core.errors import SolverError

    named = {"tau_osc_s": 0.0166, "tau_heat_s": 0.0221, "tau_diss_s": 0.0247, "tau_lfo_s": 0.0575,
             "source": "Floquet modes (stand-in)"}

    def scene_continuum(scene, lfo=True):
        if scene.continuum.plate == "fixed":
            raise SolverError("no steady state: packing fraction reached phi_c (stand-in)")
        return SimpleNamespace(moving_plate=True, scene=scene, model=None, steady=None)

    monkeypatch.setattr(lfo.app.continuum, "scene_continuum", scene_continuum)
    monkeypatch.setattr(lfo.app.continuum, "solution_timescales", lambda sol: named)
    assert main(["timescales", "--routes", "modes", "--json", "--workdir", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)["routes"]["modes"]
    assert out["named_modes"] == named
    assert out["times_s"] == {}
    assert any("no sums of the fixed plate's modes" in n and "phi_c" in n for n in out["notes"])
