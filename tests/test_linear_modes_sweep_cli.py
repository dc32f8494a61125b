"""The eigen sweep (resume, fits) and the ``lfo eigen`` command."""

import json
import math

import numpy as np
import pytest

from lfo.cli import main
from linear_stability.sweep import evaluate_point, fit_scalings, point_scene, read_rows, run_sweep, sweep_model


def test_point_scene_has_the_requested_shaking_strength():
    point = {"d": 0.5e-3, "F": 8, "a0": 2e-3, "S_d": 300.0}
    scene = point_scene(point)
    assert scene.S_d == pytest.approx(300.0, rel=1e-12)
    assert scene.layers == pytest.approx(8, rel=1e-2)          # N rounded to an integer


def test_fits_recover_exact_power_laws():
    rows = []
    for S in (100.0, 200.0, 400.0):
        for F in (8, 12):
            B = 0.1 * F * math.sqrt(S)
            rows.append({"d": 1e-3, "F": F, "a0": 4e-3, "S_d": S, "f_lfo_hz": 7.0 * S**-0.3,
                         "B": B, "f_tilde": 0.02 * B**0.4, "tau_s": 0.1, "tau_over_tau_d": 50.0})
    rows.append({"d": 1e-3, "F": 4, "a0": 4e-3, "S_d": 100.0, "error": "no steady state"})
    rows.append({"d": 1e-3, "F": 4, "a0": 4e-3, "S_d": 200.0, "f_lfo_hz": 1.0, "B": 1.0, "f_tilde": 9.0,
                 "tau_s": -1.0, "tau_over_tau_d": -10.0})       # a growing mode: not fitted
    fit = fit_scalings(rows)
    assert fit["usable"] == 6 and len(fit["unstable"]) == 1
    for series in fit["alpha_by_series"].values():
        assert series["alpha"] == pytest.approx(0.3, abs=1e-12)
    assert fit["beta"] == pytest.approx(0.4, abs=1e-12)
    assert fit["tau_over_tau_d_mean"] == pytest.approx(50.0)
    assert fit["gamma"] == pytest.approx(0.0, abs=1e-12)         # τ/τ_d constant: no B dependence


def test_sweep_resumes_without_recomputing(tmp_path):
    out = tmp_path / "sweep.jsonl"
    point = {"d": 1e-3, "F": 8, "a0": 4e-3, "S_d": 300.0}
    model = sweep_model(bottom="thermal")
    rows = run_sweep([point], out, model=model, cells=200, progress=False)
    assert len(rows) == 1 and "error" not in rows[0], rows
    assert rows[0]["tau_over_tau_d"] == pytest.approx(rows[0]["tau_s"] / point_scene(point).tau_d)
    out.write_text(out.read_text() + '{"d": 0.001, "F"')        # an interrupted write
    again = run_sweep([point], out, model=model, cells=200, progress=False)
    assert len(again) == 1 and again[0] == rows[0]
    assert len(read_rows(out)) == 1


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
    (["eigen", "--report", "x.md"], "--report"),
    (["eigen", "--main-model", "--restitution", "0.9"], "--restitution"),
    (["eigen", "--closures", "constant", "--contact-friction"], "closures"),
    (["eigen", "--main-model", "--wall-friction", "-0.1"], "--wall-friction"),
    (["eigen", "--main-model", "--wall-friction", "measured"], "--calibration-run"),
    (["hydro", "steady", "--restitution", "0.9", "--tc-model"], "closures"),
    (["eigen", "--sweep", "x.jsonl"], "--plate fixed"),
    (["eigen", "--bottom", "thermal"], "--plate fixed"),
])
def test_eigen_command_user_errors(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and needle in err and "\n" not in err


def test_steady_continuum_sees_the_drive_only_through_the_plate_speed():
    """At fixed (d, F, S_d) the plate speed a0 ω0 = √(S_d g d) is fixed, and the phase-averaged
    continuum does not see a0 otherwise: a0 = 1 mm and 4 mm give the same f_LFO, τ, f̃, B and τ/τ_d
    (why paper_design uses one amplitude)."""
    from hydro.model import ContinuumModel

    rows = [evaluate_point({"d": 1e-3, "F": 4, "a0": a0, "S_d": 200.0}, ContinuumModel.main_job(), 400)[0]
            for a0 in (1e-3, 4e-3)]
    assert rows[0]["f0"] == pytest.approx(4 * rows[1]["f0"], rel=1e-12)
    for key in ("f_lfo_hz", "tau_s", "f_tilde", "B", "tau_over_tau_d", "z_cm"):
        assert rows[0][key] == pytest.approx(rows[1][key], rel=1e-8), key


def test_arclength_reaches_the_same_steady_state_as_the_continuation():
    """The sweep's fallback (pseudo-arclength in ln s) and hydro.steady's plain continuation are
    two paths to the same zero of the residual."""
    from hydro.steady import steady
    from hydro.model import ContinuumModel
    from linear_stability.sweep import steady_by_arclength

    scene = point_scene({"d": 1e-3, "F": 4, "a0": 4e-3, "S_d": 200.0})
    a = steady(scene, ContinuumModel.main_job(), cells=200)
    b = steady_by_arclength(scene, ContinuumModel.main_job(), 200)
    assert b.diagnostics["arclength"] == 1
    assert b.z_cm == pytest.approx(a.z_cm, rel=1e-8)
    assert b.T == pytest.approx(a.T, rel=1e-7)


def test_a_point_over_its_time_limit_is_an_error_row(monkeypatch):
    import linear_stability.sweep as sweep

    monkeypatch.setattr(sweep, "POINT_TIMEOUT", 1e-3)
    row, state = sweep.evaluate_point({"d": 1e-3, "F": 4, "a0": 4e-3, "S_d": 200.0}, sweep_model(), 200)
    assert state is None and "longer than" in row["error"]
