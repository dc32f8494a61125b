"""Interrupted and resumed particle runs reproduce the uninterrupted trajectory bitwise."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from lfo.core.runfile import RunFile, RunFileWriter, part_path
from lfo.core.scene import Scene
from particles.simulate import simulate

DURATION, CHECKPOINT, SNAPSHOTS = 0.3, 0.05, 20


def contents(path):
    with RunFile(path) as rf:
        series = {name: rf.timeseries(name) for name in rf.timeseries_names}
        snaps = {"t": rf.snapshot_times}
        if len(snaps["t"]):
            snaps.update(positions=rf.snapshot("positions"), velocities=rf.snapshot("velocities"))
        stats = {k: v for k, v in rf.stats.items() if k not in ("cpu_seconds", "events_per_cpu_second")}
        return rf.complete, series, snaps, stats


def assert_bitwise_equal(a, b):
    complete_a, series_a, snaps_a, stats_a = a
    complete_b, series_b, snaps_b, stats_b = b
    assert complete_a and complete_b
    assert series_a.keys() == series_b.keys()
    for name in series_a:
        np.testing.assert_array_equal(series_a[name], series_b[name], err_msg=name)
    for name in snaps_a:
        np.testing.assert_array_equal(snaps_a[name], snaps_b[name], err_msg=name)
    assert stats_a.keys() == stats_b.keys()
    for name in stats_a:
        np.testing.assert_array_equal(stats_a[name], stats_b[name], err_msg=name)


def run_full(path):
    return simulate(Scene.default(), out=path, duration=DURATION, snapshots_every=SNAPSHOTS,
                    checkpoint_interval=CHECKPOINT, progress=False)


def test_resume_after_interruption_is_bitwise_identical(tmp_path, monkeypatch):
    full = contents(run_full(tmp_path / "full.h5"))
    assert len(full[1]["z_cm"]) == round(DURATION * 500)

    calls = {"n": 0}
    original = RunFileWriter.append_block

    def crash_on_third_block(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt   # as Ctrl-C (or a kill) between two checkpoints
        return original(self, *args, **kwargs)

    monkeypatch.setattr(RunFileWriter, "append_block", crash_on_third_block)
    with pytest.raises(KeyboardInterrupt):
        run_full(tmp_path / "cut.h5")
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    with RunFile(part_path(tmp_path / "cut.h5")) as rf:
        assert not rf.complete
        assert len(rf.timeseries("z_cm")) == 2 * round(CHECKPOINT * 500)
    resumed = simulate(resume=tmp_path / "cut.h5", progress=False)
    assert_bitwise_equal(full, contents(resumed))


@pytest.mark.slow
def test_resume_after_kill_9_is_bitwise_identical(tmp_path):
    # 12 s: long enough that the child is still running when killed (~3 simulated s per CPU-s)
    full = contents(simulate(Scene.default(), out=tmp_path / "full.h5", duration=12.0,
                             checkpoint_interval=0.25, progress=False))
    out = tmp_path / "killed.h5"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    cmd = [sys.executable, "-m", "lfo.app.cli", "particles", "--duration", "12", "--checkpoint",
           "0.25", "--out", str(out), "--quiet"]
    child = subprocess.Popen(cmd, env=env)
    deadline = time.monotonic() + 300
    while not part_path(out).exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    first_size = part_path(out).stat().st_size
    while part_path(out).stat().st_size == first_size and time.monotonic() < deadline:
        time.sleep(0.2)                              # wait for the first checkpoint block
    time.sleep(1.5)
    assert child.poll() is None, "the run ended before it could be killed"
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert part_path(out).exists()
    subprocess.run([sys.executable, "-m", "lfo.app.cli", "particles", "--resume", str(out), "--quiet"],
                   env=env, check=True)
    assert_bitwise_equal(full, contents(out))


def test_resume_refuses_a_checkpoint_that_does_not_match_its_checksum(tmp_path, monkeypatch):
    """A checkpoint left half-replaced (kill -9 inside an HDF5 write) is refused, not resumed."""
    import h5py

    from lfo.core.errors import RunFileError

    original = RunFileWriter.append_block

    def crash_on_second_block(self, *args, **kwargs):
        if self.n_samples > 0:
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(RunFileWriter, "append_block", crash_on_second_block)
    with pytest.raises(KeyboardInterrupt):
        run_full(tmp_path / "cut.h5")
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    with h5py.File(part_path(tmp_path / "cut.h5"), "r+") as handle:
        handle[handle.attrs["checkpoint"]]["counts"][0] -= 1    # one array from another checkpoint
    with pytest.raises(RunFileError, match="checksum"):
        simulate(resume=tmp_path / "cut.h5", progress=False)
