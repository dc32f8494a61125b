"""`lfo run` end to end on a small scene: every route runs, a second call reuses the run file."""

from lfo.cli import main
from lfo.scene import Scene


def test_main_job_on_a_small_scene(tmp_path, capsys):
    scene = Scene.default().with_values({"grains.layers": 4, "run.transient": 1.0})
    path = tmp_path / "small.toml"
    path.write_text(scene.to_toml())
    args = ["run", str(path), "--routes", "particles,continuum", "--duration", "3", "--out",
            str(tmp_path / "out"), "--quiet"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "particles (event-driven)" in out and "continuum (steady state)" in out
    assert "<z_CM> above plate (mm)" in out
    assert "no LFO analysis" in out and "too short" in out  # 2 s analysed: said, not faked
    assert len(list((tmp_path / "out").glob("particles-*.h5"))) == 1
    assert main(args) == 0
    assert "reused" in capsys.readouterr().out


def test_continuum_noise_route_runs_reuses_and_reports_its_linear_mode(tmp_path):
    """The noise-driven continuum route on the default scene, 3 s (too short for an LFO: said,
    not faked); its run file is reused by a second call; the linear mode of its own grid is given."""
    from hydro.grid import Grid
    from hydro.simulate import continuum_scene
    from hydro.steady import steady
    from lfo.routes import continuum_noise_route, main_job_model, noise_run_grid

    scene = Scene.default().with_values({"run.transient": 1.0})
    rough = steady(continuum_scene(scene, 0.03), main_job_model(), grid=Grid.stretched(0.03, 100, 1.0))
    height, cells = noise_run_grid(scene, rough.z_cm)
    assert cells * 0.3 * scene.grains.diameter >= height > 2.5 * rough.z_cm
    summary = continuum_noise_route(scene, tmp_path, 3.0, steady_state=rough, progress=False)
    assert abs(summary.values["z_cm_mean_m"] - rough.z_cm) < 1e-3           # the noise is weak
    assert 7.0 < summary.values["mode_f_lfo_hz"] < 8.5                       # the grid's LFO mode
    assert summary.lfo is None and any("too short" in note for note in summary.notes)
    assert len(list(tmp_path.glob("hydro-noise-*.h5"))) == 1
    again = continuum_noise_route(scene, tmp_path, 3.0, steady_state=rough, progress=False)
    assert any(note.startswith("reused") for note in again.notes)
