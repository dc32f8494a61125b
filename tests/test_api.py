"""``import lfo``: fast, lazy, and its calls give the common record from paths or arrays."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lfo
from lfo.analysis import synthetic
from lfo.app.cli import main
from lfo.core.errors import AnalysisError, UserError
from lfo.core.result import LFOResult

ROOT = Path(__file__).resolve().parents[1]
FS, F0 = 500.0, 55.7
OMEGA, ETA, V_T2 = 2 * math.pi * 10.0, 20.0, 4e-3
F_TRUE = math.sqrt(OMEGA**2 - ETA**2 / 2) / (2 * math.pi)


def test_import_lfo_loads_nothing_else():
    code = ("import sys, lfo; heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numpy', 'h5py', 'scipy', 'numba', 'particles', 'hydro', 'linear_stability') "
            "or m in ('lfo.app.api', 'lfo.app.cli', 'lfo.app.commands')); print(heavy)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_the_main_objects_are_reached():
    from lfo import Scene, analyze, simulate   # from-imports go through the module __getattr__
    from lfo.app.api import analyze as api_analyze, simulate as api_simulate
    from lfo.core.scene import Scene as scene_class

    assert (Scene, analyze, simulate) == (scene_class, api_analyze, api_simulate)
    assert callable(lfo.eigen) and callable(lfo.comparison)
    assert {"Scene", "simulate", "analyze", "steady", "eigen", "hydro_run", "comparison"} <= set(dir(lfo))
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        lfo.nonexistent


@pytest.fixture(scope="module")
def signals():
    rng = np.random.default_rng(7)
    return [synthetic.z_cm(int(60 * FS), FS, OMEGA, ETA, V_T2, rng, f0=F0) for _ in range(2)]


def test_analyze_takes_text_files_and_arrays_alike(signals, tmp_path):
    paths = []
    for k, z in enumerate(signals):
        paths.append(tmp_path / f"acq{k}.txt")
        np.savetxt(paths[-1], z, header="z_CM (m)")
    from_files = lfo.analyze(paths, fs=FS, f0=F0)
    from_arrays = lfo.analyze(signals, fs=FS, f0=F0)
    assert isinstance(from_files.lfo, LFOResult)
    assert from_files.lfo.f_lfo_hz == pytest.approx(from_arrays.lfo.f_lfo_hz, rel=1e-9)   # same data
    assert from_files.lfo.f_lfo_hz == pytest.approx(F_TRUE, rel=0.02)
    assert from_files.lfo.sources == [str(p) for p in paths]
    assert from_files.plot(tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(AnalysisError, match="fs=HZ"):
        lfo.analyze(signals[0])
    with pytest.raises(AnalysisError, match="sample rate is unknown"):
        lfo.analyze(paths[0])


#: A fixed plate without the frictional closures on the stretched grid: the cheap continuum (a few s).
FIXED = {"continuum.plate": "fixed", "continuum.contact_friction": False, "continuum.tc_model": False,
         "continuum.plug_grid": 0}


def _command_json(capsys, *argv) -> dict:
    """What ``lfo ARGV --json`` prints."""
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_fixed_plate_steady_and_eigen_give_the_commands_numbers(capsys, tmp_path):
    scene = lfo.Scene.default().with_values(FIXED)
    sets = [f"--set={k}={str(v).lower()}" for k, v in FIXED.items()]
    state = lfo.steady(scene)
    assert state.z_cm == pytest.approx(_command_json(capsys, "hydro", "steady", *sets)["lfo"]["z_cm_mean_m"], rel=1e-12)
    assert state.state.z_cm == state.z_cm and state.summary()["is_leidenfrost"]
    modes = lfo.eigen(scene)
    record = _command_json(capsys, "eigen", *sets)["lfo"]
    assert modes.lfo.f_lfo_hz == pytest.approx(record["f_lfo_hz"], rel=1e-9)
    assert modes.lfo.tau_s == pytest.approx(record["tau_s"], rel=1e-9)
    assert state.lfo.f_lfo_hz == pytest.approx(record["f_lfo_hz"], rel=1e-9)     # the same LFO from the state
    mode = modes.modes.lfo
    # the record is the LFO mode's Langevin oscillator: PSD maximum sqrt(Omega^2 - sigma^2)/2 pi, tau = 1/sigma
    assert modes.lfo.f_lfo_hz == pytest.approx(math.sqrt(mode.omega_lfo**2 - 2 * mode.decay_rate**2) / (2 * math.pi),
                                               rel=1e-12)
    assert modes.lfo.tau_s == pytest.approx(1 / mode.decay_rate, rel=1e-12)
    assert modes.lfo.v_t2 > 0 and modes.floquet is None          # the noise-driven spectrum of the fixed plate
    assert modes.plot(tmp_path / "m.png").read_bytes()[:4] == b"\x89PNG"
    assert state.plot(tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"


def test_the_default_moving_plate_gives_the_floquet_lfo_of_lfo_eigen(capsys, tmp_path):
    scene = lfo.Scene.default()
    state = lfo.steady(scene)                     # periodic state and Floquet LFO in one solve (about 20 s)
    record = _command_json(capsys, "eigen")["lfo"]
    assert state.z_cm == pytest.approx(record["z_cm_mean_m"], rel=1e-9)
    assert state.lfo.f_lfo_hz == pytest.approx(record["f_lfo_hz"], rel=1e-9)
    assert state.lfo.tau_s == pytest.approx(record["tau_s"], rel=1e-9)
    modes = lfo.eigen(scene, steady=state)
    assert modes.lfo is state.lfo and modes.z_cm == state.z_cm
    mode = modes.floquet.lfo          # the Floquet mode as a Langevin oscillator: PSD peak, tau = 1/sigma
    assert modes.lfo.f_lfo_hz == pytest.approx(math.sqrt(mode.omega_lfo**2 - 2 * mode.decay_rate**2) / (2 * math.pi),
                                               rel=1e-12)
    assert modes.lfo.tau_s == pytest.approx(1 / mode.decay_rate, rel=1e-12)
    assert state.summary()["moving_plate"] and state.summary()["z_cm_mean_m"] == state.z_cm
    assert state.plot(tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    for what in (lambda: state.state, lambda: modes.modes, lambda: modes.plot(tmp_path / "m.png")):
        with pytest.raises(UserError, match="continuum.plate"):
            what()
    assert not (tmp_path / "m.png").exists()


def test_hydro_run_integrates_the_scene_as_lfo_hydro_run(tmp_path, capsys):
    """The same scene through the API and the command: the same model, settings and z_CM(t) (seeded noise)."""
    from lfo.core.runfile import RunFile

    api = lfo.hydro_run(lfo.Scene.default(), tmp_path / "api.h5", duration=0.05, noise=True, progress=False)
    assert main(["hydro", "run", "--noise", "--duration", "0.05", "--out", str(tmp_path / "cli.h5"), "--quiet"]) == 0
    with RunFile(api) as a, RunFile(tmp_path / "cli.h5") as c:
        assert json.loads(a.provenance["model"]) == json.loads(c.provenance["model"])
        assert json.loads(a.provenance["model"])["plate_motion"]
        assert json.loads(a.provenance["settings"]) == json.loads(c.provenance["settings"])
        np.testing.assert_array_equal(a.timeseries("z_cm"), c.timeseries("z_cm"))
    quicker = lfo.hydro_run(lfo.Scene.default(), tmp_path / "dt.h5", duration=0.01, dt=1.0 / (55.7 * 32),
                            progress=False)
    with RunFile(quicker) as rf:                          # a setting overrides the table's default
        assert json.loads(rf.provenance["settings"])["dt"] == pytest.approx(1.0 / (55.7 * 32), rel=1e-12)
    # at the fluctuation-dissipation amplitude the plate frame's dilute gas loses positivity at once
    from lfo.core.errors import SolverError

    failed = tmp_path / "fd"
    failed.mkdir()
    with pytest.raises(SolverError):
        lfo.hydro_run(lfo.Scene.default(), failed / "fd.h5", duration=0.05, noise=True, noise_amplitude=1.0,
                      heat_noise=True, progress=False)
    assert list(failed.iterdir()) == []
