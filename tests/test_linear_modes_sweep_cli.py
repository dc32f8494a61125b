"""The ``lfo eigen`` command, the eigen route of ``lfo sweep`` and its steady-state fallbacks."""

import json
import math

import numpy as np
import pytest

from lfo.app.cli import main
from lfo.core.overrides import apply_overrides
from lfo.core.scene import Scene
from lfo.app.sweep.file import sweep_from_dict
from lfo.app.sweep.tasks import run_task


def test_eigen_command_json(capsys):
    assert main(["eigen", "--plate", "fixed", "--restitution", "0.97", "--cells", "200", "--json", "--modes", "3"]) == 0
    record, out = (lambda d: (d["lfo"], d["eigen"]))(json.loads(capsys.readouterr().out))
    lfo = out["lfo"]
    lam = complex(lfo["eigenvalue_real"], lfo["eigenvalue_imag"])
    assert lfo["frequency_hz"] == pytest.approx(lam.imag / (2 * np.pi))
    assert lfo["quality_factor"] == pytest.approx(abs(lam) / (-2 * lam.real))
    assert lfo["psd_peak_frequency_hz"] == pytest.approx(math.sqrt(lam.imag**2 - lam.real**2) / (2 * np.pi))
    assert len(out["modes"]) == 3 and out["modes"][0] == lfo     # the LFO has the largest z_CM weight
    assert record["f_lfo_hz"] == pytest.approx(lfo["psd_peak_frequency_hz"], rel=1e-9)   # the common record: PSD peak
    assert record["tau_s"] == pytest.approx(-1.0 / lam.real, rel=1e-9)


@pytest.mark.parametrize("argv, needle", [
    (["eigen", "--modes", "0"], "--modes 0"),
    (["eigen", "--guess", "-3"], "--guess"),
    (["eigen", "/nonexistent/scene.toml"], "scene.toml"),
    (["eigen", "--main-model", "--restitution", "0.9"], "--restitution"),
    (["eigen", "--closures", "constant", "--contact-friction"], "closures"),
    (["eigen", "--main-model", "--wall-friction", "-0.1"], "--wall-friction"),
    (["eigen", "--main-model", "--wall-friction", "measured"], "--calibration-run"),
    (["hydro", "steady", "--restitution", "0.9", "--tc-model"], "closures"),
    (["eigen", "--plot", "modes.png"], "--plate fixed"),
    (["eigen", "--bottom", "thermal"], "--plate fixed"),
])
def test_eigen_command_user_errors(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and needle in err and "\n" not in err


def test_steady_continuum_sees_the_drive_only_through_the_plate_speed(tmp_path):
    """At fixed (d, F, S_d) the plate speed a0 ω0 = √(S_d g d) is fixed, and the phase-averaged
    continuum does not see a0 otherwise: a0 = 1 mm and 4 mm give the same f_LFO, τ, f̃, B and τ/τ_d
    (why sweeps/eigen_paper.toml uses one amplitude). Run as two tasks of the sweep's eigen route."""
    sweep = sweep_from_dict({"set": {"grains.diameter": 1e-3, "grains.layers": 4, "container.height": 0.05},
                             "grid": {"driving.amplitude": [1e-3, 4e-3], "driving.S_d": [200.0]},
                             "routes": {"eigen": {"cells": 400, "spectrum": False}}})
    rows = [run_task(task, tmp_path) for task in sweep.tasks()]
    assert [r["status"] for r in rows] == ["ok", "ok"], rows
    assert rows[0]["f0"] == pytest.approx(4 * rows[1]["f0"], rel=1e-12)
    for key in ("f_lfo_hz", "tau_s", "f_tilde", "B", "tau_over_tau_d", "z_cm_mean_m"):
        assert rows[0][key] == pytest.approx(rows[1][key], rel=1e-8), key
    assert rows[0]["tau_over_tau_d"] == pytest.approx(rows[0]["tau_s"] * 9.81 * rows[0]["F"]
                                                      / (rows[0]["a0"] * rows[0]["f0"]), rel=1e-12)


def test_arclength_reaches_the_same_steady_state_as_the_continuation():
    """The sweep's fallback (pseudo-arclength in ln s) and hydro.steady's plain continuation are
    two paths to the same zero of the residual."""
    from hydro.steady import steady
    from hydro.model import ContinuumModel
    from linear_stability.sweep import steady_by_arclength

    scene = apply_overrides(Scene.default(), {"grains.layers": 4, "driving.S_d": 200.0})
    a = steady(scene, ContinuumModel.main_job(), cells=200)
    b = steady_by_arclength(scene, ContinuumModel.main_job(), 200)
    assert b.diagnostics["arclength"] == 1
    assert b.z_cm == pytest.approx(a.z_cm, rel=1e-8)
    assert b.T == pytest.approx(a.T, rel=1e-7)
