"""`lfo analyze` end to end: text, CSV, NPY and run files in; JSON, text and a plot out.

The signals carry a known LFO (exact Langevin oscillator, omega_lfo = 2 pi 10 Hz,
tau = 0.1 s, plus drive and noise); user errors must end with exit code 2 and one line.
"""

import json
import math

import numpy as np
import pytest

from lfo.analysis import synthetic
from lfo.app.cli import main
from lfo.core.runfile import RunFileWriter
from lfo.core.scene import Scene

FS, F0 = 500.0, 55.7
OMEGA, ETA, V_T2 = 2 * math.pi * 10.0, 20.0, 4e-3
F_PEAK = math.sqrt(OMEGA**2 - ETA**2 / 2) / (2 * math.pi)
REQUIRED = ("f_lfo_hz", "f_lfo_err_hz", "tau_s", "tau_err_s", "i_lfo", "i_lfo_err", "v_t2", "f_tilde", "B",
            "tau_over_tau_d", "masked", "fit")


@pytest.fixture(scope="module")
def signals():
    rng = np.random.default_rng(77)
    return [synthetic.z_cm(60000, FS, OMEGA, ETA, V_T2, rng, f0=F0) for _ in range(5)]


def run_cli(capsys, *argv):
    code = main(["analyze", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def test_text_columns_give_the_known_lfo(tmp_path, capsys, signals):
    files = []
    for i, z in enumerate(signals):
        files.append(tmp_path / f"acq{i}.txt")
        np.savetxt(files[-1], z, fmt="%.10g", header="z_cm in m")
    code, out, err = run_cli(capsys, *files, "--fs", FS, "--f0", F0, "--json")
    assert code == 0, err
    record = json.loads(out)
    assert all(key in record for key in REQUIRED)
    assert record["peak_found"] and record["n_acquisitions"] == 5
    assert record["f_lfo_hz"] == pytest.approx(F_PEAK, rel=0.02)
    assert record["tau_s"] == pytest.approx(2 / ETA, rel=0.10)
    assert record["v_t2"] == pytest.approx(V_T2, rel=0.15)
    assert record["B"] is None and record["f_tilde"] is None     # no scene given
    assert record["sources"] == [str(f) for f in files]


def test_csv_with_header_and_a_scene_gives_the_dimensionless_groups(tmp_path, capsys, signals):
    path = tmp_path / "camera.csv"
    t = np.arange(len(signals[0])) / FS
    np.savetxt(path, np.column_stack([t, signals[0]]), delimiter=",", header="t,z_cm", comments="")
    scene_file = tmp_path / "scene.toml"
    scene_file.write_text(Scene.default().to_toml())
    code, out, err = run_cli(capsys, path, "--fs", FS, "--f0", F0, "--column", "z_cm", "--scene", scene_file,
                             "--json")
    assert code == 0, err
    record = json.loads(out)
    a0f0 = 4e-3 * 55.7
    assert record["B"] == pytest.approx(12.07, abs=0.01)
    assert record["f_tilde"] == pytest.approx(record["f_lfo_hz"] * a0f0 / 9.81, rel=1e-9)
    assert record["tau_over_tau_d"] == pytest.approx(record["tau_s"] * 9.81 * 12 / a0f0, rel=1e-9)


def test_run_files_and_the_plot(tmp_path, capsys, signals):
    scene = Scene.default()
    files = []
    for i, z in enumerate(signals[:3]):
        path = tmp_path / f"run{i}.h5"
        with RunFileWriter.create(path, scene.with_values({"run.seed": i + 1}), route="particles", fs=FS) as w:
            for block in np.array_split(z, 4):
                w.append_block({"z_cm": block})
            w.finish()
        files.append(path)
    png = tmp_path / "lfo.png"
    code, out, err = run_cli(capsys, *files, "--plot", png)
    assert code == 0, err
    assert "f_LFO" in out and "tau/tau_d" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 30_000
    code, out, _ = run_cli(capsys, *files, "--json")
    record = json.loads(out)
    assert record["route"] == "particles" and record["f0_hz"] == F0 and record["B"] is not None
    assert record["f_lfo_hz"] == pytest.approx(F_PEAK, rel=0.02)


def test_the_transient_of_run_files_is_cut(tmp_path, capsys, signals):
    scene = Scene.default()                                      # run.transient = 5 s
    n_cut = int(scene.run.transient * FS)
    z = signals[0].copy()
    z[:n_cut] = 0.03 + 0.1 * np.sin(2 * np.pi * 0.7 * np.arange(n_cut) / FS)  # a slow 10 cm settling swing
    path = tmp_path / "settling.h5"
    with RunFileWriter.create(path, scene, route="particles", fs=FS) as w:
        w.append_block({"z_cm": z})
        w.finish()
    code, out, err = run_cli(capsys, path, "--json")
    assert code == 0, err
    cut = json.loads(out)
    assert cut["duration_s"] == pytest.approx(len(z) / FS - scene.run.transient)
    assert cut["tau_s"] == pytest.approx(2 / ETA, rel=0.15)
    code, out, err = run_cli(capsys, path, "--json", "--transient", "0")
    whole = json.loads(out)
    assert whole["duration_s"] == pytest.approx(len(z) / FS)
    assert whole["tau_s"] is None or abs(whole["tau_s"] / (2 / ETA) - 1) > 0.15   # the swing spoils xi(t0)
    _expect_user_error(capsys, [path, "--transient", "500"], "all within the transient")


def test_npy_input(tmp_path, capsys, signals):
    path = tmp_path / "z.npy"
    np.save(path, np.column_stack([signals[1], signals[2]]))
    code, out, err = run_cli(capsys, path, "--fs", FS, "--f0", F0, "--column", "1", "--json")
    assert code == 0, err
    assert json.loads(out)["f_lfo_hz"] == pytest.approx(F_PEAK, rel=0.02)


def test_no_peak_is_a_result_not_an_error(tmp_path, capsys):
    rng = np.random.default_rng(1)
    t = np.arange(60000) / FS
    path = tmp_path / "white.txt"
    np.savetxt(path, 1e-3 * np.sin(2 * np.pi * F0 * t) + 5e-4 * rng.standard_normal(t.size))
    code, out, err = run_cli(capsys, path, "--fs", FS, "--f0", F0, "--json")
    assert code == 0, err
    record = json.loads(out)
    assert record["peak_found"] is False and record["f_lfo_hz"] is None and record["tau_s"] is None
    assert record["reason"].startswith("no LFO peak found")
    code, out, _ = run_cli(capsys, path, "--fs", FS, "--f0", F0)
    assert "no LFO peak found" in out


def _expect_user_error(capsys, argv, message):
    code, _out, err = run_cli(capsys, *argv)
    assert code == 2
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err


def test_user_errors_exit_with_code_2(tmp_path, capsys, signals):
    good = tmp_path / "good.txt"
    np.savetxt(good, signals[0][:20000])
    bad = tmp_path / "nan.txt"
    z = signals[0][:20000].copy()
    z[777] = np.nan
    np.savetxt(bad, z)
    two = tmp_path / "two.csv"
    np.savetxt(two, np.column_stack([z, z]), delimiter=",")
    words = tmp_path / "words.txt"
    words.write_text("0.1\n0.2\nabc\n")
    _expect_user_error(capsys, [bad, "--fs", FS, "--f0", F0], "sample 777")
    _expect_user_error(capsys, [good, "--f0", F0], "--fs")
    _expect_user_error(capsys, [good, "--fs", FS], "f0 unknown")
    _expect_user_error(capsys, [good, "--fs", 100, "--f0", F0], "need fs > 2 f0")
    _expect_user_error(capsys, [good, "--fs", -5, "--f0", F0], "positive")
    _expect_user_error(capsys, [two, "--fs", FS, "--f0", F0], "--column")
    _expect_user_error(capsys, [two, "--fs", FS, "--f0", F0, "--column", "5"], "out of range")
    _expect_user_error(capsys, [words, "--fs", FS, "--f0", F0], "words.txt:3: 'abc' is not a number")
    _expect_user_error(capsys, [tmp_path / "missing.txt", "--fs", FS, "--f0", F0], "no such file")
    short = tmp_path / "short.txt"
    np.savetxt(short, signals[0][:500])
    _expect_user_error(capsys, [short, "--fs", FS, "--f0", F0], "too short")


def test_run_files_must_agree(tmp_path, capsys, signals):
    paths = []
    for i, f0 in enumerate((55.7, 40.0)):
        path = tmp_path / f"run{i}.h5"
        with RunFileWriter.create(path, Scene.default().with_values({"driving.frequency": f0}), route="particles",
                                  fs=FS) as w:
            w.append_block({"z_cm": signals[i][:20000]})
            w.finish()
        paths.append(path)
    _expect_user_error(capsys, paths, "differ in drive frequency f0")
    _expect_user_error(capsys, [paths[0], "--fs", 400], "contradicts the run file")
