"""The scene's [continuum] table, the model it builds, the common LFO record and the robust density maximum."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from hydro.model import ContinuumModel
from hydro.plate_frame import plate_frame_model
from lfo.app.cli import main
from lfo.analysis.density_maximum import block_error, density_maximum
from lfo.core.errors import SceneError
from lfo.core.result import RECORD_KEYS, LFOResult, lfo_record
from lfo.core.scene import DEFAULT_WALL_FRICTION, Scene


def test_default_table_builds_the_moving_plate_full_model():
    """The default is the full closures with the kinetic-form μ_w, in the plate frame (built here independently)."""
    expected = plate_frame_model(dataclasses.replace(ContinuumModel.full(), wall_friction=DEFAULT_WALL_FRICTION,
                                                     friction_form="kinetic"))
    assert ContinuumModel.from_scene(Scene.default()) == expected
    fixed = Scene.default().with_values({"continuum.plate": "fixed", "continuum.contact_friction": False,
                                         "continuum.tc_model": False, "continuum.wall_friction": 0.0})
    assert ContinuumModel.from_scene(fixed) == ContinuumModel.main_job()


def test_table_round_trip_and_errors(tmp_path):
    scene = Scene.default().with_values({"continuum.wall_friction": "measured", "continuum.calibration_run": "r.h5"})
    assert Scene.from_toml_text(scene.to_toml()) == scene
    assert "[continuum]" not in scene.to_toml(continuum=False)
    for bad, word in (({"continuum.wall_friction": "lots"}, "measured"), ({"continuum.closures": "constant"}, "effective"),
                      ({"continuum.wall_friction": "measured"}, "calibration_run"), ({"continuum.cells": 3}, "cells"),
                      ({"continuum.plate": "shaky"}, "moving")):
        with pytest.raises(SceneError, match=word):
            Scene.default().with_values(bad)
    with pytest.raises(SceneError, match="measured"):
        ContinuumModel.from_scene(scene)
    out = tmp_path / "s.toml"
    assert main(["scene", "--write", str(out)]) == 0
    text = out.read_text()
    assert "[continuum]" in text and "gamma_walls" in text and Scene.from_toml(out) == Scene.default()


def test_lfo_record_is_the_same_for_every_route():
    """One key set; values from the Langevin relations: tau = 2/eta, f = sqrt(Omega^2 - eta^2/2)/2pi."""
    keys = {k for pair in RECORD_KEYS for k in pair} | {"reason"}
    r = LFOResult.from_langevin(60.0, 20.0, 1e-6)
    rec = lfo_record(r, 0.011)
    assert set(rec) == keys and set(lfo_record(None)) == keys
    assert rec["tau_s"] == pytest.approx(0.1) and rec["f_lfo_hz"] == pytest.approx(np.sqrt(3600 - 200) / (2 * np.pi))


def test_hydro_steady_and_eigen_give_one_z_cm(capsys):
    """The two commands solve the same scene's continuum: the same z_CM in the same record key."""
    args = ["--plate", "fixed", "--main-model", "--json"]
    assert main(["hydro", "steady", *args]) == 0
    steady = json.loads(capsys.readouterr().out)
    assert main(["eigen", *args]) == 0
    eigen = json.loads(capsys.readouterr().out)
    assert set(steady["lfo"]) == set(eigen["lfo"])
    assert steady["lfo"]["z_cm_mean_m"] == pytest.approx(eigen["lfo"]["z_cm_mean_m"], rel=1e-9)
    assert eigen["lfo"]["f_lfo_hz"] > 0 and eigen["lfo"]["tau_s"] > 0


def test_density_maximum_of_a_peak_and_of_a_flat_plug():
    """A sharp Gaussian peak: its centre; a flat plug with noise below 10 %: the plug's middle, whatever the noise."""
    z = np.linspace(0.0, 0.03, 301)
    peak = 0.4 * np.exp(-0.5 * ((z - 0.0123) / 5e-4) ** 2)
    assert density_maximum(z, peak).z == pytest.approx(0.0123, abs=1e-5)
    rng = np.random.default_rng(3)
    plug = np.where((z > 0.008) & (z < 0.016), 0.5, 0.01)
    estimates = [density_maximum(z, plug * (1 + 0.02 * rng.standard_normal(z.size))).z for _ in range(20)]
    assert np.allclose(estimates, 0.012, atol=2e-4)          # argmax would scatter over 8-16 mm
    blocks = np.array([plug * (1 + 0.02 * rng.standard_normal(z.size)) for _ in range(10)])
    assert 0.0 < block_error(z, blocks) < 2e-4


def test_analysis_cuts_a_continuum_runs_own_transient(tmp_path):
    """A run file with transient_s in its provenance is cut there, not at the scene's run.transient."""
    from lfo.core.runfile import RunFileWriter
    from lfo.analysis.signal_io import read_acquisitions

    scene = Scene.default()
    fs = scene.run.sample_rate
    w = RunFileWriter.create(tmp_path / "c.h5", scene, route="hydro", fs=fs, attrs={"transient_s": 0.5})
    w.append_block({"z_cm": np.linspace(0, 1, int(3 * fs)), "plate_z": np.zeros(int(3 * fs))})
    w.finish()
    data = read_acquisitions([tmp_path / "c.h5"])
    assert data.signals[0].size == int(3 * fs) - int(0.5 * fs)


def test_hydro_run_noise_takes_the_tables_settings(tmp_path):
    """--noise on the default model: the moving plate with the table's noise settings."""
    from lfo.core.runfile import RunFile

    out = tmp_path / "noise.h5"
    assert main(["hydro", "run", "--noise", "--duration", "0.05", "--out", str(out), "--quiet"]) == 0
    c = Scene.default().continuum
    with RunFile(out) as rf:
        settings = json.loads(rf.provenance["settings"])
        assert json.loads(rf.provenance["model"])["plate_motion"]
    assert settings["noise"] and settings["noise_amplitude"] == c.noise_amplitude
    assert settings["heat_noise"] == c.heat_noise and settings["noise_min_grains"] == c.noise_min_grains


def test_hydro_run_failure_names_the_settings_and_leaves_nothing(tmp_path, capsys):
    """At the fluctuation-dissipation amplitude the plate frame's dilute gas loses positivity at once."""
    out = tmp_path / "fd.h5"
    assert main(["hydro", "run", "--noise", "--noise-amplitude", "1", "--heat-noise", "--duration", "0.05",
                 "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--noise-amplitude" in err and "continuum.noise_amplitude" in err
    assert list(tmp_path.iterdir()) == []


def test_particle_run_name_ignores_the_continuum_table():
    """Another continuum model does not make the main job simulate the particles again."""
    from lfo.app.routes import run_file_name

    scene = Scene.default()
    other = scene.with_values({"continuum.plate": "fixed"})
    assert run_file_name(scene, "particles", 60.0) == run_file_name(other, "particles", 60.0)
    assert run_file_name(scene, "particles", 60.0) != run_file_name(scene.with_values({"run.seed": 2}), "particles", 60.0)


def test_run_and_hydro_steady_give_one_z_cm_for_the_default_model(tmp_path, capsys):
    """lfo run's continuum and Floquet columns and lfo hydro steady solve the same moving-plate model: one
    z_CM; the Floquet record's f_LFO is the PSD peak of its mode, below the ring-down frequency."""
    assert main(["run", "--routes", "continuum,eigen", "--json", "--out", str(tmp_path)]) == 0
    routes = json.loads(capsys.readouterr().out)["routes"]
    assert main(["hydro", "steady", "--json"]) == 0
    steady = json.loads(capsys.readouterr().out)
    z = {name: r["lfo"]["z_cm_mean_m"] for name, r in routes.items()}
    assert len(z) == 2 and all(v == pytest.approx(steady["lfo"]["z_cm_mean_m"], rel=1e-12) for v in z.values())
    floquet = routes["Floquet (moving plate)"]["lfo"]
    assert floquet["i_lfo"] is None and floquet["reason"] is None
    assert 2.0 / floquet["tau_s"] < 2 * np.pi * floquet["f_lfo_hz"]          # under-damped
