"""`lfo compare`: the particle side is read from the run file, the continuum side is the steady
state and linear modes of the same scene; each value is checked against an independent
computation from the same inputs."""

import dataclasses
import json

import numpy as np
import pytest

from hydro.model import ContinuumModel

from lfo.app.cli import main
from lfo.app.compare import TARGETS, Row, compare, measured_wall_friction
from lfo.analysis.signal_io import mean_height_above_plate
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from particles.force_response import run_force_response


def test_relative_difference_and_target():
    r = Row("f_lfo", "f_LFO", "Hz", particles=10.0, continuum=9.2, target=TARGETS["f_lfo"])
    assert r.relative_difference == pytest.approx(-0.08)
    assert r.within_target
    assert not Row("tau", "tau", "s", 0.1, 0.131, TARGETS["tau"]).within_target
    assert Row("i", "I", "", None, 1.0).relative_difference is None
    assert Row("i", "I", "", 1.0, 2.0).within_target is None  # no target for this quantity


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A 3 s run of a 4-layer column with snapshots (too short for the LFO analysis and the wall response)."""
    return _run(tmp_path_factory, 3.0)


@pytest.fixture(scope="module")
def wall_run(tmp_path_factory):
    """The same column for 5.5 s: long enough for the wall response's 8 blocks of 1/(2 Hz)."""
    return _run(tmp_path_factory, 5.5)


@pytest.fixture(scope="module")
def default_layer_run(tmp_path_factory):
    """The default 12-layer column for 5.5 s: heavy enough for the time-resolved plate on its 40 mm column
    (with the main job's closures an 8-layer one throws its gas to the top wall in the first strokes)."""
    return _run(tmp_path_factory, 5.5, layers=12)


def _run(tmp_path_factory, duration, layers=4):
    from particles.simulate import simulate

    scene = Scene.default().with_values({"grains.layers": layers, "run.transient": 1.0})
    path = tmp_path_factory.mktemp("compare") / "run.h5"
    simulate(scene, out=path, duration=duration, snapshots_every=25, progress=False)
    return path


def test_compare_reads_both_routes(short_run):
    from hydro.steady import steady

    c = compare(short_run, model=ContinuumModel.main_job(), cells=200)
    with RunFile(short_run) as run:
        n0 = int(round(run.scene.run.transient * run.fs))
        z, plate = run.timeseries("z_cm")[n0:], run.timeseries("plate_z")[n0:]
        scene = run.scene
    assert c.row("z_cm").particles == pytest.approx(1e3 * (z.mean() - plate.mean()), rel=1e-12)
    assert mean_height_above_plate(RunFile(short_run), scene.run.transient) == pytest.approx(
        z.mean() - plate.mean(), rel=1e-12)
    state = steady(scene, ContinuumModel.main_job(), cells=200)
    assert c.row("z_cm").continuum == pytest.approx(1e3 * state.z_cm, rel=1e-9)
    assert c.row("plate_flux").continuum == pytest.approx(state.heat_flux_plate, rel=1e-9)
    # the continuum's steady energy balance: the plate's input is what the bulk and walls dissipate
    assert state.diagnostics["energy_input"] == pytest.approx(state.diagnostics["energy_dissipated"], rel=1e-6)
    # too short for the pipeline: said, not faked
    assert c.particle_lfo is None and c.row("f_lfo").particles is None
    assert any("no LFO analysis" in n for n in c.notes)
    assert c.row("f_lfo").continuum > 0 and c.continuum_lfo.tau_s > 0
    assert c.row("wall_friction_rate").particles is None and any("no force response" in n for n in c.notes)


def test_measured_wall_friction_gives_the_particles_rate(wall_run):
    """The calibrated μ_w makes the continuum's wall friction rate the particles' (a closure
    calibrated on the measured wall stress); the steady state does not depend on μ_w."""

    plain = compare(wall_run, model=ContinuumModel.main_job(), cells=200)
    forces = run_force_response(wall_run)
    # the side walls' friction damps the column's motion (γ_w > 0); the main job has no wall friction
    assert plain.row("wall_friction_rate").particles == forces.walls.rate > 3 * forces.walls.rate_err
    assert plain.row("wall_friction_rate").continuum == 0.0
    assert plain.row("plate_stiffness").particles == forces.plate.stiffness / forces.mass > 0.0
    mu = measured_wall_friction(wall_run, ContinuumModel.main_job(), cells=200)
    model = dataclasses.replace(ContinuumModel.main_job(), wall_friction=mu, friction_form="kinetic")
    c = compare(wall_run, model=model, cells=200)
    assert 0.0 < mu < 1.0
    assert c.row("wall_friction_rate").continuum == pytest.approx(forces.walls.rate, rel=1e-9)
    assert c.row("z_cm").continuum == pytest.approx(plain.row("z_cm").continuum, rel=1e-12)


def test_measured_walls_calibrate_on_compares_own_steady_state(wall_run):
    """compare(..., measured_walls=True) reuses its steady state for the calibration: the same μ_w as
    measured_wall_friction's own solve, and the run's wall friction rate."""

    c = compare(wall_run, model=ContinuumModel.main_job(), cells=200, measured_walls=True)
    model = c.continuum_state.operator.model
    assert model.friction_form == "kinetic"
    assert model.wall_friction == pytest.approx(measured_wall_friction(wall_run, ContinuumModel.main_job(), cells=200),
                                                rel=1e-9)
    assert c.row("wall_friction_rate").continuum == pytest.approx(c.row("wall_friction_rate").particles, rel=1e-9)


def test_compare_command(short_run, tmp_path, capsys):
    out = tmp_path / "cmp.png"
    assert main(["compare", "--run", str(short_run), "--main-model", "--cells", "200", "--plot", str(out)]) == 0
    text = capsys.readouterr().out
    assert "<z_CM> above the plate (mm)" in text and "plate energy flux" in text
    assert out.stat().st_size > 10_000


def test_compare_user_errors(short_run, tmp_path, capsys):
    assert main(["compare", "--run", str(tmp_path / "missing.h5")]) == 2
    assert "missing.h5" in capsys.readouterr().err
    scene = tmp_path / "s.toml"
    scene.write_text(Scene.default().to_toml())
    assert main(["compare", str(scene), "--run", str(short_run)]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["compare", "--run", str(short_run), "--cells", "5"]) == 2
    assert "--cells" in capsys.readouterr().err
    assert main(["compare", "--run", str(short_run), "--wall-friction", "lots"]) == 2
    assert "--wall-friction 'lots'" in capsys.readouterr().err
    assert not np.any([p.suffix == ".png" for p in tmp_path.iterdir()])


def test_plate_frame_rows_with_walls_calibrated_on_the_run(default_layer_run):
    """The time-resolved plate's rows: the particle side is the fixed-wall rows' own; the plate
    frame's μ_w makes the period-mean wall friction rate the run's γ_walls (to the calibration's
    2 %); the band forces obey Newton's law (mode_forces.floquet_response) to O(λ h)."""
    from hydro.wall_friction import period_friction_rate_per_mu

    c = compare(default_layer_run, plate_frame="measured")
    forces = run_force_response(default_layer_run)
    assert c.row("pf_z_cm").particles == c.row("z_cm").particles
    assert c.row("pf_f_lfo").particles == c.row("f_lfo").particles
    assert c.row("pf_wall_friction_rate").particles == forces.walls.rate
    assert c.row("pf_plate_stiffness").continuum > 0.0
    pf = c.plate_frame
    assert c.row("pf_f_lfo").continuum == pytest.approx(pf.lfo.frequency, rel=1e-9)
    rate = pf.model.wall_friction * period_friction_rate_per_mu(pf.period_map, pf.state.state)
    assert rate == pytest.approx(forces.walls.rate, rel=0.02)
    assert pf.forces.newton_residual < 0.05
    assert any(note.startswith("plate frame: mu_w") for note in c.notes)


def test_compare_json_of_the_moving_plate(default_layer_run, capsys):
    """The default model's comparison: its rows are the moving plate's (the Floquet LFO, the period-mean
    z_CM), each route carries the common LFO record, and the plate frame's band forces fill the force rows."""
    assert main(["compare", "--run", str(default_layer_run), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["particles"]["lfo"]) == set(out["continuum"]["lfo"])
    rows, lfo = out["compare"]["rows"], out["continuum"]["lfo"]
    assert out["continuum"]["moving_plate"] and "plate_gas_rate" in rows and "pf_z_cm" not in rows
    assert rows["z_cm"]["continuum"] == pytest.approx(1e3 * lfo["z_cm_mean_m"], rel=1e-12)
    assert rows["f_lfo"]["continuum"] == pytest.approx(lfo["f_lfo_hz"], rel=1e-12)
    assert rows["plate_stiffness"]["continuum"] > 0 and lfo["i_lfo"] is None
