"""``lfo sweep`` on real dask.distributed processes: the same trajectories as ``lfo particles``, a killed
worker, an interrupted driver, an invalid point, an external scheduler; the sweep file and the fits."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from lfo.app.cli import main
from lfo.core.errors import UserError
from lfo.core.overrides import apply_overrides
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from lfo.app.sweep.file import read_sweep, sweep_from_dict
from lfo.app.sweep.report import fit_report, weighted_line
from lfo.app.sweep.store import read_table

LFO = [sys.executable, "-m", "lfo.app.cli"]
#: A small column: F = 3 layers of 1 mm grains (N = 75) under a 50 mm lid, 0.5 s transient.
TINY = {"container.height": 0.05, "grains.layers": 3, "run.transient": 0.5}


def _toml_value(value) -> str:
    return json.dumps(value)


def write_sweep(path: Path, grid: dict | None = None, points: list | None = None, duration: float = 1.5,
                base: dict = TINY, seeds=None) -> Path:
    lines = ["[set]"] + [f'"{k}" = {_toml_value(v)}' for k, v in base.items()]
    if grid:
        lines += ["[grid]"] + [f'"{k}" = {_toml_value(v)}' for k, v in grid.items()]
    for point in points or []:
        lines += ["[[point]]"] + [f'"{k}" = {_toml_value(v)}' for k, v in point.items()]
    lines += ["[routes.particles]", f"duration = {duration}"]
    if seeds:
        lines.append(f"seeds = {seeds}")
    path.write_text("\n".join(lines) + "\n")
    return path


def z_cm(path) -> np.ndarray:
    with RunFile(path) as rf:
        return rf.timeseries("z_cm")


def row_files(out: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in (out / "rows").glob("*.json")}


# ---------------------------------------------------------------------------------------- sweep file
def test_grid_times_points_less_excluded():
    sweep = sweep_from_dict({"grid": {"driving": {"S_d": [100, 200]}, "grains.layers": [4, 8]},
                             "point": [{"grains.diameter": 1e-3}, {"grains.diameter": 0.5e-3}],
                             "exclude": [{"grains.diameter": 0.5e-3, "driving.S_d": 200}],
                             "routes": {"particles": {"duration": 2.0, "seeds": [1, 2]}, "eigen": {}}})
    assert len(sweep.points) == 2 * 4 - 2
    tasks = sweep.tasks()
    assert len(tasks) == 6 * (2 + 1)                         # two seeds for particles, none for eigen
    assert len({t.name for t in tasks}) == len(tasks)        # seeds and routes give different scenes/names
    scene = tasks[0].scene()
    assert scene.S_d == pytest.approx(100.0, rel=1e-12) and scene.run.seed == 1


def test_the_papers_grid_is_expressible():
    """The paper's simulations: d = 1 mm with F = 8, 12, 16; F = 8 with d = 0.5, 1, 2.5 mm in a column
    L = 10d, 5d, 2d wide (5 mm each); a0 = 1 to 4 mm; S_d = 100 to 500 (f0 from S_d at each a0)."""
    points = [{"grains.diameter": 1e-3, "grains.layers": F} for F in (8, 12, 16)]
    points += [{"grains.diameter": d, "grains.layers": 8, "container.width_x": w * d, "container.width_y": w * d}
               for d, w in ((0.5e-3, 10), (2.5e-3, 2))]
    sweep = sweep_from_dict({"point": points, "grid": {"driving.amplitude": [1e-3, 2e-3, 4e-3],
                                                       "driving.S_d": [100.0, 200.0, 300.0, 500.0]},
                             "routes": {"particles": {"duration": 60.0}}})
    tasks = sweep.tasks()
    assert len(tasks) == 5 * 3 * 4
    for task in tasks:
        scene = task.scene()
        assert scene.S_d == pytest.approx(task.changes["driving.S_d"], rel=1e-12)
        assert scene.driving.amplitude == task.changes["driving.amplitude"]
        assert scene.width == pytest.approx(5e-3, rel=1e-12)
        assert scene.layers == pytest.approx(task.changes["grains.layers"], rel=0.02)


@pytest.mark.parametrize("raw, words", [
    ({"grid": {"grains.layers": 4}, "routes": {"eigen": {}}}, "grid.grains.layers"),
    ({"routes": {"particle": {}}}, "unknown route 'particle'"),
    ({"routes": {"particles": {"seeds": [1, 1]}}}, "seeds"),
    ({"routes": {"eigen": {"model": "full"}}}, "routes.eigen.model"),
    ({"routes": {"eigen": {"model": "scene"}}}, "routes.eigen.model"),
    ({"routes": {"eigen": {"duration": 3}}}, "routes.eigen.duration"),
    ({"grid": {"grains.layers": [4]}, "point": [{"grains.layers": 8}], "routes": {"eigen": {}}}, "both give"),
    ({}, "no [routes.NAME]"),
    ({"set": {"grains.diamter": 1e-3}, "routes": {"eigen": {}}}, "did you mean 'diameter'"),
])
def test_bad_sweep_file_is_one_line(raw, words):
    with pytest.raises(UserError) as caught:
        sweep_from_dict(raw)
    assert words in str(caught.value) and "\n" not in str(caught.value)


def test_floquet_route_takes_the_scenes_model():
    from hydro.model import ContinuumModel
    from lfo.app.sweep.tasks import _model

    sweep = sweep_from_dict({"routes": {"floquet": {"model": "scene"}}})
    task = sweep.tasks()[0]
    scene = task.scene()
    assert task.options["model"] == "scene"
    assert _model("scene", scene) == ContinuumModel.from_scene(scene)
    assert _model("scene", scene).contact_friction and _model("scene", scene).wall_friction > 0.0


def test_bad_sweep_file_exits_2(tmp_path, capsys):
    (tmp_path / "s.toml").write_text('[routes.eigen]\ncells = 5\n')
    assert main(["sweep", str(tmp_path / "s.toml"), "--dry-run"]) == 2
    assert main(["sweep", str(tmp_path / "missing.toml"), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "routes.eigen.cells = 5" in err[0] and "does not exist" in err[1]


def test_shaking_strength_override_matches_its_definition():
    """S_d = (a0 ω0)² / (g d) (paper eq. Sd): holding a0 sets f0, holding f0 sets a0."""
    base = Scene.default()
    at_amplitude = apply_overrides(base, {"driving.S_d": 300.0, "grains.diameter": 0.5e-3})
    a0, f0 = at_amplitude.driving.amplitude, at_amplitude.driving.frequency
    assert a0 == base.driving.amplitude
    assert (a0 * 2 * math.pi * f0) ** 2 / (9.81 * 0.5e-3) == pytest.approx(300.0, rel=1e-12)
    at_frequency = apply_overrides(base, {"driving.S_d": 300.0, "driving.hold": "frequency"})
    assert at_frequency.driving.frequency == base.driving.frequency
    assert at_frequency.S_d == pytest.approx(300.0, rel=1e-12)
    assert at_frequency.driving.amplitude == pytest.approx(base.driving.amplitude * math.sqrt(300.0 / base.S_d))


@pytest.mark.parametrize("argv, words", [
    (["particles", "--set", "grains.layers=-2", "--out", "x.h5"], "grains.layers"),
    (["hydro", "steady", "--set", "driving.S_d=0"], "driving.S_d"),
    (["eigen", "--set", "driving.hold=frequency"], "without driving.S_d"),
    (["scene", "--set", "grains"], "KEY=VALUE"),
    (["particles", "--resume", "x.h5", "--set", "grains.layers=4"], "--set"),
])
def test_bad_set_is_one_line_exit_2(argv, words):
    proc = subprocess.run(LFO + argv, capture_output=True, text=True, timeout=120)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and lines[0].startswith("error:") and words in lines[0], proc.stderr


def test_dry_run_lists_points_groups_and_estimate(tmp_path, capsys):
    path = write_sweep(tmp_path / "s.toml", grid={"driving.S_d": [200, 300]}, duration=30.0)
    assert main(["sweep", str(path), "--dry-run"]) == 0
    out = capsys.readouterr().out
    scene = apply_overrides(Scene.default(), {**TINY, "driving.S_d": 300})
    assert f"{scene.Gamma:8.2f}" in out and "300.0" in out and f"{scene.B:7.2f}" in out
    assert "   75 " in out                                    # N
    assert "estimated CPU time 5 s" in out                   # 2 × 30 s / (3 s/CPU-s) × 75/300 = 5 s


# ---------------------------------------------------------------------------------------- fits
def test_fits_recover_exact_laws_and_match_an_independent_weighted_fit(tmp_path):
    rng = np.random.default_rng(3)
    rows = []
    for F in (8.0, 12.0):
        for S in (100.0, 200.0, 300.0, 500.0):
            B = 0.2 * F * math.sqrt(S)
            f = 7.0 * F**0.2 * S**-0.3
            rows.append({"name": f"{F}-{S}", "status": "ok", "route": "particles", "F": F, "d": 1e-3, "L": 5e-3,
                         "S_d": S, "B": B, "f_lfo_hz": f, "f_lfo_err_hz": 0.01 * f * (1 + rng.random()),
                         "f_tilde": 0.02 * B**0.4, "f_tilde_err": 1e-3,
                         "tau_over_tau_d": 50.0, "tau_over_tau_d_err": 2.0,
                         "i_lfo_tilde": 3.0 * math.exp(-0.7 * B), "i_lfo_tilde_err": 0.1 * math.exp(-0.7 * B),
                         "v_t2_tilde": 5.0 * math.exp(-0.2 * B), "v_t2_tilde_err": None})
    rows.append({"name": "bad", "status": "failed", "route": "particles", "message": "no steady state"})
    (tmp_path / "summary.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    fits = fit_report(tmp_path)["routes"]["particles"]
    assert [a["alpha"] for a in fits["alpha_by_series"]] == pytest.approx([0.3, 0.3], abs=1e-12)
    assert fits["f_tilde_vs_B"]["exponent"] == pytest.approx(0.4, abs=1e-12)
    assert fits["tau_over_tau_d"]["mean"] == pytest.approx(50.0) and fits["tau_over_tau_d"]["std"] == 0.0
    assert fits["decay_in_B"]["i_lfo_tilde"]["rate"] == pytest.approx(0.7, abs=1e-12)
    assert fits["decay_in_B"]["v_t2_tilde"]["rate"] == pytest.approx(0.2, abs=1e-12)   # unweighted: no errors
    assert main(["sweep", "--report", str(tmp_path)]) == 0
    written = json.loads((tmp_path / "report.json").read_text())
    assert written["failed"] == 1
    assert written["routes"]["particles"]["f_tilde_vs_B"]["exponent"] == pytest.approx(0.4, abs=1e-12)
    assert "| f̃ ∝ B^β: β | 0.400 ± " in (tmp_path / "report.md").read_text()
    # noisy data: slope and its error against numpy's weighted polyfit (an independent implementation)
    x = np.linspace(0, 1, 12)
    sigma = 0.05 + 0.1 * x
    y = 1.0 + 2.0 * x + sigma * rng.standard_normal(12)
    fit = weighted_line(x, y, sigma)
    coef, cov = np.polyfit(x, y, 1, w=1 / sigma, cov="unscaled")
    scale = max(fit["chi2_dof"], 1.0)
    assert fit["slope"] == pytest.approx(coef[0], rel=1e-10)
    assert fit["slope_err"] == pytest.approx(math.sqrt(cov[0, 0] * scale), rel=1e-10)


# ---------------------------------------------------------------------------------------- on dask
def test_sweep_rows_are_bitwise_the_one_by_one_runs_and_rebuild_identically(tmp_path):
    grid = {"driving.S_d": [200.0, 300.0], "grains.layers": [3, 4]}
    path = write_sweep(tmp_path / "s.toml", grid=grid)
    out = tmp_path / "store"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "2", "--quiet"]) == 0
    rows = read_table(out)
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    for row in rows:
        sets = [f"{k}={v}" for k, v in {**TINY, "driving.S_d": row["driving.S_d"],
                                        "grains.layers": row["grains.layers"]}.items()]
        single = tmp_path / f"single-{row['point']}.h5"
        argv = ["particles", *sum((["--set", s] for s in sets), []), "--duration", "1.5", "--out", str(single), "--quiet"]
        assert main(argv) == 0
        swept, alone = z_cm(out / row["run_file"]), z_cm(single)
        assert swept.dtype == alone.dtype == np.float64 and swept.tobytes() == alone.tobytes()
        assert row["z_cm_mean_m"] > 0 and row["cpu_seconds"] > 0 and row["events"] > 0
    table = (out / "summary.csv").read_bytes(), (out / "summary.jsonl").read_bytes()
    mtimes = row_files(out)
    (out / "summary.csv").unlink()
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 0        # nothing to run: rebuilt
    assert ((out / "summary.csv").read_bytes(), (out / "summary.jsonl").read_bytes()) == table
    assert row_files(out) == mtimes


def test_invalid_point_is_one_failed_row_and_the_others_complete(tmp_path, capsys):
    path = write_sweep(tmp_path / "s.toml", points=[{"driving.S_d": 200.0}, {"grains.layers": -3},
                                                    {"driving.S_d": 300.0}], duration=1.0)
    out = tmp_path / "store"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 1
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "2 of 3 tasks finished" in last and "1 failed" in last and str(out / "failed.txt") in last
    rows = read_table(out)
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(rows) == 3 and len(failed) == 1
    assert "grains.layers" in failed[0]["message"] and "\n" not in failed[0]["message"]
    assert failed[0]["grains.layers"] == -3
    assert (out / "failed.txt").read_text().count("\n") == 1


def _part_has_checkpoint(runs: Path) -> bool:
    for part in runs.glob("*.h5.part"):
        try:
            with h5py.File(part, "r", locking=False) as handle:
                if handle.attrs.get("checkpoint") is not None:
                    return True
        except OSError:
            pass
    return False


def test_killed_worker_is_retried_and_every_task_appears_once(tmp_path):
    from distributed import Client, LocalCluster

    from lfo.app.sweep.run import run_sweep
    from particles.simulate import simulate

    base = {"container.height": 0.05, "grains.layers": 12, "run.transient": 0.5}   # N = 300: ~1 CPU-s per 3 s
    path = write_sweep(tmp_path / "s.toml", points=[{"driving.S_d": 200.0}, {"driving.S_d": 300.0}],
                       duration=6.0, base=base)
    tasks = read_sweep(path).tasks()
    out = tmp_path / "store"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        result = {}
        driver = threading.Thread(target=lambda: result.update(outcome=run_sweep(
            tasks, out, scheduler=cluster.scheduler_address, progress=False, say=lambda *_: None)))
        driver.start()
        deadline = time.time() + 300
        while not _part_has_checkpoint(out / "runs") and time.time() < deadline:
            time.sleep(0.05)
        busy = [w for w, keys in client.processing().items() if keys]
        assert busy, "no task running"
        pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        driver.join(timeout=600)
        assert not driver.is_alive()
    outcome = result["outcome"]
    assert outcome.complete and outcome.tasks == 2
    rows = read_table(out)
    assert sorted(r["name"] for r in rows) == sorted(t.name for t in tasks)          # each exactly once
    assert not list(out.rglob("*.part"))
    # the killed task resumed from its checkpoint: bitwise the uninterrupted trajectory
    for task, row in zip(tasks, sorted(rows, key=lambda r: r["point"])):
        reference = simulate(task.scene(), out=tmp_path / f"ref-{task.point}.h5", duration=6.0, progress=False)
        assert z_cm(out / row["run_file"]).tobytes() == z_cm(reference).tobytes()


def test_interrupted_driver_resumes_without_recomputing_finished_tasks(tmp_path):
    path = write_sweep(tmp_path / "s.toml", grid={"driving.S_d": [150.0, 200.0, 250.0, 300.0, 350.0, 400.0, 450.0, 500.0]},
                       duration=3.0, base={"container.height": 0.05, "grains.layers": 6, "run.transient": 0.5})
    out = tmp_path / "store"
    argv = LFO + ["sweep", str(path), "--out", str(out), "--workers", "2", "--quiet"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    # Ctrl-C on a driver in the foreground: SIGINT at its default disposition, also when the test run
    # itself was started in the background (which makes a shell ignore SIGINT for its children)
    driver = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 300
    while len(row_files(out) if (out / "rows").exists() else {}) < 1 and time.time() < deadline:
        time.sleep(0.05)
    driver.send_signal(signal.SIGINT)
    _, err = driver.communicate(timeout=120)
    assert driver.returncode == 130, err
    finished = row_files(out)
    assert 1 <= len(finished) < 8, "interrupt came too late to test resuming"
    before = {json.loads((out / "rows" / name).read_text())["name"]: json.loads((out / "rows" / name).read_text())
              for name in finished}
    runs = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")}
    again = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert f"{len(finished)} already finished" in again.stdout
    after = {r["name"]: r for r in read_table(out)}
    assert len(after) == 8
    for name, row in before.items():
        assert after[name]["cpu_seconds"] == row["cpu_seconds"]
    assert {n: t for n, t in row_files(out).items() if n in finished} == finished
    assert {n: t for n, t in ((p.name, p.stat().st_mtime_ns) for p in (out / "runs").glob("*.h5")) if n in runs} == runs


def test_external_scheduler_and_two_workers(tmp_path):
    cli = Path(sys.executable).with_name("dask")              # the `dask` command of this environment
    dask, worker = [str(cli), "scheduler"], [str(cli), "worker"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                      "--scheduler-file", str(info)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline, address = time.time() + 60, None
        while address is None and time.time() < deadline:
            try:
                address = json.loads(info.read_text())["address"]
            except (FileNotFoundError, json.JSONDecodeError):     # not written yet, or half written
                time.sleep(0.1)
        assert address, "dask scheduler did not start"
        for _ in range(2):
            procs.append(subprocess.Popen(worker + ["--scheduler-file", str(info), "--nthreads", "1", "--host",
                                                    "127.0.0.1", "--no-dashboard"], env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
            path = write_sweep(tmp_path / "s.toml", grid={"driving.S_d": [200.0, 300.0]}, duration=1.0)
            out = tmp_path / "store"
            proc = subprocess.run(LFO + ["sweep", str(path), "--out", str(out), "--scheduler", address, "--quiet"],
                                  env=env, capture_output=True, text=True, timeout=600)
            assert proc.returncode == 0, proc.stderr
            assert f"scheduler {address}: 2 workers" in proc.stdout
            rows = read_table(out)
            assert len(rows) == 2 and all(r["status"] == "ok" for r in rows)
    finally:
        for proc in procs:
            proc.terminate()
        for proc in procs:
            proc.wait(timeout=30)
