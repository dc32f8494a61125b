"""No input unbounded, right diagnoses: scene values, scene files, analysis inputs, cost estimates,
the non-finite particle state, unstable linear modes, continuum counters across a resume."""

import os
import sys

import numpy as np
import pytest

from lfo.app.cli import main
from lfo.core.errors import SolverError
from lfo.core.resources import ResourceError, check_estimate, particle_estimate
from lfo.core.scene import Scene


def one_error_line(capsys, *words):
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), captured.err
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def scene_file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


# ---------------------------------------------------------------- D5, D7, D9, D16: bounded values
@pytest.mark.parametrize("table, key, value, limits", [
    ("driving", "frequency", "1e300", (">= 0", "<= 100000 Hz")),
    ("driving", "gravity", "5e-324", (">= 0.01", "<= 10000 m/s^2")),
    ("driving", "gravity", "1e300", (">= 0", "<= 10000")),
    ("driving", "gravity", "1e-300", (">= 0.01", "<= 10000")),
    ("driving", "gravity", "1e6", ("<= 10000",)),
    ("driving", "frequency", "1e9", ("<= 100000",)),
    ("container", "height", "1e300", ("> 0", "<= 100 m")),
    ("run", "sample_rate", "1e300", ("> 0", "<= 1e+06 Hz")),
    ("run", "sample_rate", "1e9", ("> 0", "<= 1e+06 Hz")),
    ("grains", "density", "1e300", (">= 1", "<= 100000 kg/m^3")),
    ("grains", "density", "5e-324", (">= 1", "<= 100000 kg/m^3")),
    ("run", "seed", "100000000000000000000000", (">= 0", "<= 9.22337e+18")),
])
@pytest.mark.parametrize("command", [["scene"], ["hydro", "steady"]])
def test_every_scene_value_is_bounded_both_ways(tmp_path, capsys, table, key, value, limits, command):
    path = scene_file(tmp_path, f"[{table}]\n{key} = {value}\n")
    assert main([*command, path]) == 2
    line = one_error_line(capsys, f"{table}.{key}", *limits)
    assert "Warning" not in line


def test_derived_speeds_are_bounded(tmp_path, capsys):
    assert main(["scene", scene_file(tmp_path, "[driving]\namplitude = 0.5\nfrequency = 1e4\n"
                                                "[container]\nheight = 10.0\n")]) == 2
    one_error_line(capsys, "plate's peak speed", "<= 1000 m/s")
    # D12: a temperature that would overflow the speeds is named with its speed and the limit in J
    assert main(["scene", scene_file(tmp_path, "[run]\ninitial_temperature = 1e300\n")]) == 2
    line = one_error_line(capsys, "run.initial_temperature", "<= 1e+06 J")
    assert main(["scene", scene_file(tmp_path, "[run]\ninitial_temperature = 10.0\n")]) == 2
    m = Scene.default().mass
    line = one_error_line(capsys, "thermal speed", f"T <= {0.5 * m * 1e6:.4g} J")
    assert f"{np.sqrt(20.0 / m):.4g} m/s" in line


# ---------------------------------------------------------------- D6, D18: scene files
def test_deep_nesting_a_fifo_and_a_folder_are_one_line(tmp_path, capsys):
    assert main(["scene", scene_file(tmp_path, "[run]\nseed = " + "[" * 3000 + "]" * 3000 + "\n")]) == 2
    one_error_line(capsys, "nested too deeply")
    fifo = tmp_path / "scene.toml"
    os.mkfifo(fifo)                          # never opened: a reader would block until a writer came
    assert main(["scene", str(fifo)]) == 2
    one_error_line(capsys, "is a FIFO", "regular TOML file")
    assert main(["scene", str(tmp_path)]) == 2
    one_error_line(capsys, "is a folder")


def test_a_scene_with_a_utf8_byte_order_mark_is_read(tmp_path, capsys):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + Scene.default().with_values({"grains.layers": 8.0}).to_toml().encode())
    assert Scene.from_toml(path) == Scene.default().with_values({"grains.layers": 8.0})
    assert main(["scene", str(path), "--json"]) == 0


# ---------------------------------------------------------------- D16: estimates up front
def test_the_disk_estimate_matches_a_real_run_file(tmp_path):
    from particles.simulate import simulate

    path = simulate(Scene.default(), out=tmp_path / "r.h5", duration=1.0, snapshots_every=10,
                    checkpoint_interval=0.2, progress=False)
    estimate = particle_estimate(Scene.default(), 1.0, 10, 100)
    assert 0.7 < estimate.disk_bytes / os.path.getsize(path) < 1.3


def test_a_run_that_does_not_fit_is_refused_before_it_starts_and_a_long_one_says_so(tmp_path, capsys, monkeypatch):
    import lfo.core.resources as resources

    long_run = particle_estimate(Scene.default(), 1e4, None, 500)
    # events of the dense bed: N x 22 sqrt(g/d) per simulated second
    assert long_run.cpu_seconds == pytest.approx(300 * 1e4 * 22 * np.sqrt(9.81 / 1e-3) / 1e6)
    check_estimate(long_run, tmp_path / "r.h5")
    assert capsys.readouterr().err.startswith("estimate: 10000 s of N = 300 grains")
    monkeypatch.setattr(resources, "free_disk", lambda folder: 1e5)
    with pytest.raises(ResourceError, match="on disk.*only 97.7 KiB left"):
        check_estimate(long_run, tmp_path / "r.h5")
    monkeypatch.setattr(resources, "physical_memory", lambda: 1e6)
    monkeypatch.setattr(resources, "free_disk", lambda folder: 1e15)
    assert main(["particles", "--duration", "1", "--out", str(tmp_path / "m.h5"), "--quiet"]) == 2
    one_error_line(capsys, "memory", "allowed: <= 488 KiB memory")
    assert not (tmp_path / "m.h5.part").exists()


# ---------------------------------------------------------------- D12: NaN / inf named as such
@pytest.mark.parametrize("speed, named", [(1e300, "speeds overflow: a particle moves at 1e+300 m/s"),
                                          (np.inf, "particle 7 has a non-finite"), (np.nan, "particle 7 has a non-finite")])
def test_a_non_finite_particle_state_is_named_never_a_collapse(tmp_path, monkeypatch, speed, named):
    from particles import simulate as _  # noqa: F401  (the module, not the function)
    from particles.initial_state import initial_state

    module = sys.modules["particles.simulate"]

    def hot(scene):
        pos, vel = initial_state(scene)
        vel[7] = [0.0, 0.0, speed]
        return pos, vel

    monkeypatch.setattr(module, "initial_state", hot)
    with pytest.raises(SolverError) as err:
        module.simulate(Scene.default(), out=tmp_path / "r.h5", duration=0.2, checkpoint_interval=0.1,
                        progress=False)
    message = str(err.value)
    assert "collapse" not in message.replace("not a collapse", "")
    assert message.startswith("the particle state is no longer finite") and named in message


# ---------------------------------------------------------------- D10, D17: analysis inputs
def test_analysis_inputs_are_checked(tmp_path, capsys):
    t = np.arange(20000) / 500.0
    good = tmp_path / "z.txt"
    np.savetxt(good, 0.02 + 1e-3 * np.sin(2 * np.pi * 3.0 * t))
    huge = tmp_path / "huge.txt"
    np.savetxt(huge, 1e298 * (1 + 1e-3 * np.sin(2 * np.pi * 3.0 * t)))
    assert main(["analyze", str(huge), "--fs", "500", "--f0", "55.7"]) == 2
    one_error_line(capsys, "reaches 1.001e+298 m", "|z_CM| <= 1000 m")
    assert main(["analyze", str(good), "--fs", "nan", "--f0", "55.7"]) == 2
    one_error_line(capsys, "--fs nan", "> 0", "<= 1e+09 Hz")
    assert main(["analyze", str(tmp_path), "--fs", "500"]) == 2
    one_error_line(capsys, "is a folder")
    assert main(["analyze", str(good), str(tmp_path / "." / "z.txt"), "--fs", "500", "--f0", "55.7"]) == 2
    one_error_line(capsys, "given twice")


# ---------------------------------------------------------------- D15: a growing mode is not the LFO
def test_a_growing_mode_is_marked_unstable_and_never_the_lfo(tmp_path, capsys):
    """The S_d = 2000 scene of the report, on the fixed plate's linear modes: the JSON's ``stable`` is
    whether every mode decays, each mode carries its own flag, and only a stable state has an LFO."""
    import json

    path = scene_file(tmp_path, "[driving]\namplitude = 0.01265\n")     # S_d = 2000
    scene = Scene.from_toml(path)
    assert scene.S_d == pytest.approx(2000, rel=2e-3)
    assert main(["eigen", path, "--plate", "fixed", "--main-model", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    modes = out["eigen"]["modes"] + out["eigen"]["growing_modes"]
    assert out["stable"] == all(m["eigenvalue_real"] < 0 for m in modes)
    assert all(m["stable"] == (m["eigenvalue_real"] < 0) for m in modes)
    assert (out["lfo"] is None) == (not out["stable"])
    for mode in out["eigen"]["growing_modes"]:
        assert mode["stable"] is False and mode["decay_time_s"] == pytest.approx(-1.0 / mode["eigenvalue_real"])


def test_the_json_of_an_unstable_state_has_no_lfo():
    from types import SimpleNamespace

    from lfo.app.commands.eigen import eigen_json

    cm = SimpleNamespace(stable=False, lfo=object())          # its "LFO" is the growing mode: never reported
    out = eigen_json(cm, Scene.default(), {"stable": False, "growing_modes": [{"stable": False}]})
    assert out["stable"] is False and out["lfo"] is None and out["eigen"]["growing_modes"]


def test_the_table_of_an_unstable_state_says_unstable(capsys):
    from types import SimpleNamespace

    from lfo.app.commands.eigen import _print_table
    from linear_stability.eigen import Mode

    grow = Mode(eigenvalue=complex(0.43, 2 * np.pi * 3.26), vector=np.zeros(1), zcm_weight=2e-2)
    decay = Mode(eigenvalue=complex(-28.9, 2 * np.pi * 19.4), vector=np.zeros(1), zcm_weight=5e-5)
    z = np.linspace(0.0, 0.1, 101)
    st = SimpleNamespace(z_cm=0.048, z_density_max=0.054, T_plate=1.0, z=z, phi=np.exp(-((z - 0.054) / 0.01) ** 2),
                         operator=SimpleNamespace(grid=SimpleNamespace(widths=np.full(z.size, 1e-3))))
    scene = Scene.default()
    cm = SimpleNamespace(steady=st, scene=scene, linearisation=SimpleNamespace(z_top=0.06), modes=[grow, decay],
                         lfo=grow, growing=[grow], stable=False, slow=[],
                         timescales={f"tau_{k}_{w}": 1.0 for k in ("osc", "heat", "diss")
                                     for w in ("continuum", "paper")})
    _print_table(cm, 6, None)
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("warning: the steady state is linearly unstable")
    assert lines[3].startswith("unstable") and not any(ln.startswith("LFO") for ln in lines)
    assert f"{-1 / 0.43:.4g}" in lines[3]             # its growth time, tau = 1/Re(lambda) < 0


# ---------------------------------------------------------------- D19: counters survive a resume
def test_continuum_counters_count_from_the_run_start_across_a_resume(tmp_path, monkeypatch):
    from hydro.simulate import simulate
    from lfo.core.runfile import RunFile, RunFileWriter

    args = dict(duration=0.3, method="theta", cells=30, checkpoint_interval=0.1, progress=False)
    calls = {"n": 0}
    original = RunFileWriter.append_block

    def stop_at_the_third(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self, *a, **k)

    monkeypatch.setattr(RunFileWriter, "append_block", stop_at_the_third)
    with pytest.raises(KeyboardInterrupt):
        simulate(Scene.default(), tmp_path / "r.h5", **args)
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    path = simulate(None, tmp_path / "r.h5", resume=True, progress=False)
    with RunFile(path) as rf:
        stats = rf.stats
    # theta route, no rejected step: one step per 1 ms (half the 2 ms sample interval) over 0.3 s,
    # one Jacobian per step (refresh 1)
    assert stats["rejected_steps"] == 0 and stats["step_s"] == pytest.approx(1e-3)
    assert stats["steps"] == 300 and stats["jacobians"] == 300
    assert stats["wall_time_s"] > 0
