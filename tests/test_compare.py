"""`lfo compare`: the particle side is read from the run file, the continuum side is the steady
state and linear modes of the same scene; each value is checked against an independent
computation from the same inputs."""

import numpy as np
import pytest

from lfo.cli import main
from lfo.compare import TARGETS, Row, compare
from lfo.signal_io import mean_height_above_plate
from lfo.runfile import RunFile
from lfo.scene import Scene


def test_relative_difference_and_target():
    r = Row("f_lfo", "f_LFO", "Hz", particles=10.0, continuum=8.6, target=TARGETS["f_lfo"])
    assert r.relative_difference == pytest.approx(-0.14)
    assert r.within_target
    assert not Row("tau", "tau", "s", 0.1, 0.131, TARGETS["tau"]).within_target
    assert Row("i", "I", "", None, 1.0).relative_difference is None
    assert Row("i", "I", "", 1.0, 2.0).within_target is None  # no target for this quantity


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A 3 s run of a 4-layer column with snapshots (too short for the LFO analysis)."""
    from particles.simulate import simulate

    scene = Scene.default().with_values({"grains.layers": 4, "run.transient": 1.0})
    path = tmp_path_factory.mktemp("compare") / "run.h5"
    simulate(scene, out=path, duration=3.0, snapshots_every=25, progress=False)
    return path


def test_compare_reads_both_routes(short_run):
    from hydro.steady import steady
    from lfo.routes import main_job_model

    c = compare(short_run, cells=200)
    with RunFile(short_run) as run:
        n0 = int(round(run.scene.run.transient * run.fs))
        z, plate = run.timeseries("z_cm")[n0:], run.timeseries("plate_z")[n0:]
        scene = run.scene
    assert c.row("z_cm").particles == pytest.approx(1e3 * (z.mean() - plate.mean()), rel=1e-12)
    assert mean_height_above_plate(RunFile(short_run), scene.run.transient) == pytest.approx(
        z.mean() - plate.mean(), rel=1e-12)
    state = steady(scene, main_job_model(), cells=200)
    assert c.row("z_cm").continuum == pytest.approx(1e3 * state.z_cm, rel=1e-9)
    assert c.row("plate_flux").continuum == pytest.approx(state.heat_flux_plate, rel=1e-9)
    # the continuum's steady energy balance: the plate's input is what the bulk and walls dissipate
    assert state.diagnostics["energy_input"] == pytest.approx(state.diagnostics["energy_dissipated"], rel=1e-6)
    # too short for the pipeline: said, not faked
    assert c.particle_lfo is None and c.row("f_lfo").particles is None
    assert any("no LFO analysis" in n for n in c.notes)
    assert c.row("f_lfo").continuum > 0 and c.continuum_lfo.tau_s > 0


def test_compare_command(short_run, tmp_path, capsys):
    out = tmp_path / "cmp.png"
    assert main(["compare", "--run", str(short_run), "--cells", "200", "--plot", str(out)]) == 0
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
    assert not np.any([p.suffix == ".png" for p in tmp_path.iterdir()])
