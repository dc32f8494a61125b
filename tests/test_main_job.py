"""`lfo run` end to end on a small scene: every route runs, a second call reuses the run file."""

from lfo.app.cli import main
from lfo.core.scene import Scene

#: The fixed-plate main-job model as [continuum] values (lfo.app.commands.common.MAIN_MODEL).
FIXED_MAIN = {"continuum.plate": "fixed", "continuum.contact_friction": False, "continuum.tc_model": False,
              "continuum.wall_friction": 0.0, "continuum.plug_grid": 0}


def test_main_job_on_a_small_scene(tmp_path, capsys):
    scene = Scene.default().with_values({"grains.layers": 4, "run.transient": 1.0, **FIXED_MAIN})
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


def test_main_job_reports_a_continuum_that_cannot_be_solved(tmp_path, capsys, monkeypatch):
    """A continuum solve that fails (here: made to fail, since the moving plate's start-up now reaches the
    periodic state of every scene of the paper grid) is said below the table, the routes that need its state
    are named as skipped, and lfo run exits 0 with the particles' results intact."""
    from lfo.app import routes
    from lfo.core.errors import SolverError

    def failing(scene):
        raise SolverError("the plate-frame state lost positivity at t = 0.1 s (cell 3); try continuum.plate = \"fixed\"")

    monkeypatch.setattr(routes, "continuum_route", failing)
    path = tmp_path / "small.toml"
    path.write_text(Scene.default().with_values({"grains.layers": 4, "run.transient": 1.0}).to_toml())
    assert main(["run", str(path), "--routes", "continuum,eigen", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "no continuum state: the plate-frame state lost positivity" in out
    assert "eigen: no continuum state to start from" in out


def test_continuum_noise_route_measures_the_lfo_of_its_own_linear_mode(tmp_path):
    """The noise-driven continuum route keeps its docstring's promise: the f_LFO and τ that the
    analysis pipeline measures on its z_CM(t) agree, within their error bars, with the LFO mode of
    the same model on the same grid as the θ-method propagates it (``mode_f_lfo_hz``,
    ``mode_tau_s``: ARPACK on the linearised operator, then hydro.numerics.theta_stepper.effective_eigenvalue);
    its run file is reused by a second call.

    Scene: the default one at a0 = 2 mm with the power law floored at 0.5 (``power-floor-0.5``, where
    the seeds below were measured; with the cited law the pipeline finds no LFO peak in this 18 s run
    of seed 1), whose LFO (τ ≈ 0.11 s, ≈ 10 Hz) is broad enough for the
    pipeline to resolve in 17 s of analysed signal (Welch bins of 0.98 Hz need ≥ 16.4 s; the default
    scene's 1.1 Hz wide peak needs the 0.49 Hz bins of ≥ 33 s). Error bars: the jackknife's
    standard errors over n_blocks blocks, as a 99 % Student-t interval (n_blocks − 1 degrees of
    freedom; 8 blocks here: 3.5 standard errors). Measured over seeds 1–5 of this scene (18 s):
    |f_LFO − mode| ≤ 1.4 standard errors, |τ − mode| ≤ 3.2. In 34 s runs f_LFO sits 1.1–3.1
    standard errors (≈ 2 %) below the mode in all five: a bias that longer runs would resolve."""
    from scipy.stats import t as student_t

    from lfo.app.continuum import scene_continuum
    from lfo.app.routes import continuum_noise_route, noise_run_grid

    scene = Scene.default().with_values({"driving.amplitude": 2e-3, "run.transient": 1.0, **FIXED_MAIN,
                                         "contacts.particle.restitution": "power-floor-0.5",
                                         "contacts.wall.restitution": "power-floor-0.5"})
    solution = scene_continuum(scene, lfo=False)
    state = solution.steady
    height, cells = noise_run_grid(scene, state.z_cm)
    assert cells * 0.3 * scene.grains.diameter >= height > 2.5 * state.z_cm
    summary = continuum_noise_route(scene, tmp_path, 18.0, solution, progress=False)
    assert abs(summary.values["z_cm_mean_m"] - state.z_cm) < 1e-3           # the noise is weak
    measured = summary.lfo
    assert measured is not None and measured.peak_found, summary.notes
    interval = student_t.ppf(0.995, measured.n_blocks - 1)
    f_mode, tau_mode = summary.values["mode_f_lfo_hz"], summary.values["mode_tau_s"]
    assert abs(measured.f_lfo_hz - f_mode) < interval * measured.f_lfo_err_hz, (measured.f_lfo_hz, f_mode)
    assert abs(measured.tau_s - tau_mode) < interval * measured.tau_err_s, (measured.tau_s, tau_mode)
    assert len(list(tmp_path.glob("hydro-noise-*.h5"))) == 1
    again = continuum_noise_route(scene, tmp_path, 18.0, solution, progress=False)
    assert any(note.startswith("reused") for note in again.notes)
