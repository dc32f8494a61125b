"""The log beside a particle run: header, one thermo line per simulated second from the run
file's own samples, written as the run goes, appended on resume."""

import numpy as np
import pytest

from lfo.core.runfile import RunFile, RunFileWriter
from lfo.core.runlog import COLLISION_SERIES, log_path, read_thermo
from lfo.core.scene import Scene
from particles.simulate import simulate

DURATION, CHECKPOINT = 2.5, 0.5


def run(path):
    return simulate(Scene.default(), out=path, duration=DURATION, checkpoint_interval=CHECKPOINT, progress=False)


def expected_rows(path):
    """(t, KE, z_CM, collisions) at t = 0, 1, 2 s, straight from the run file."""
    with RunFile(path) as rf:
        fs = rf.fs
        series = {name: rf.timeseries(name) for name in ("kinetic_energy", "z_cm", *COLLISION_SERIES)}
    k = np.arange(0, DURATION, 1.0) * fs
    k = k.astype(int)
    collisions = sum(series[name][k] for name in COLLISION_SERIES)
    return np.column_stack([k / fs, series["kinetic_energy"][k], series["z_cm"][k], collisions])


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    return run(tmp_path_factory.mktemp("runlog") / "full.h5")


def test_log_lines_are_the_run_files_samples(full_run):
    path = full_run
    log = log_path(path)
    assert log == path.with_name("full.log")
    text = log.read_text()
    assert text.startswith("# ") and "granular-lfo" in text and "numba" in text
    assert '#   kind = "column"' in text                     # the scene, as TOML
    assert "# finished: 2.5 s simulated" in text
    rows = read_thermo(log)
    np.testing.assert_allclose(rows[:, :4], expected_rows(path), rtol=2e-6, atol=0)
    assert np.all(rows[:, 4] > 1e4)                          # events per CPU second


def test_log_is_written_as_the_run_goes_and_appended_on_resume(tmp_path, monkeypatch, full_run):
    original = RunFileWriter.append_block
    seen = {"calls": 0}

    def crash_on_fifth_block(self, *args, **kwargs):
        seen["calls"] += 1
        if seen["calls"] == 5:   # samples up to t = 2 s written, the checkpoint at 2 s not yet
            seen["log"] = read_thermo(tmp_path / "cut.log")
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(RunFileWriter, "append_block", crash_on_fifth_block)
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path / "cut.h5")
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    np.testing.assert_array_equal(seen["log"][:, 0], [0.0, 1.0])   # flushed before the crash

    path = simulate(resume=tmp_path / "cut.h5", progress=False)
    text = log_path(path).read_text()
    assert text.count("# resumed") == 1 and "at t = 2 s" in text
    rows = read_thermo(log_path(path))
    np.testing.assert_allclose(rows[:, :4], expected_rows(path), rtol=2e-6, atol=0)
    # the same trajectory as an uninterrupted run, so the same lines
    np.testing.assert_array_equal(rows[:, :4], read_thermo(log_path(full_run))[:, :4])


def test_a_new_run_starts_a_new_log(tmp_path):
    path = simulate(Scene.default(), out=tmp_path / "a.h5", duration=1.2, progress=False)
    simulate(Scene.default(), out=path, duration=1.5, overwrite=True, progress=False)
    rows = read_thermo(log_path(path))
    np.testing.assert_array_equal(rows[:, 0], [0.0, 1.0])
    assert log_path(path).read_text().count("# run file") == 1
