"""Run files are ours alone, survive a full disk, and carry checksums; finished runs extend bitwise.

Real processes where the fault needs them: two writers at once (flock on the .part), a real
file-size limit (RLIMIT_FSIZE) and SIGTERM.
"""

import ctypes
import errno
import os
import resource
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from lfo.app.cli import main
from lfo.core import resources, runfile
from lfo.core.errors import RunFileError
from lfo.core.resources import particle_estimate
from lfo.core.runfile import RunFile, RunFileWriter, part_path
from lfo.core.scene import Scene
from particles.simulate import simulate

ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))


def lfo(*args, preexec_fn=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "lfo.app.cli", *map(str, args)], capture_output=True, text=True,
                          env=ENV, preexec_fn=preexec_fn, timeout=timeout)


def start(*args):
    return subprocess.Popen([sys.executable, "-m", "lfo.app.cli", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)


def one_error_line(stderr: str, *words):
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    for word in words:
        assert word in lines[0], stderr
    return lines[0]


def series_and_snapshots(path):
    with RunFile(path) as rf:
        out = {name: rf.timeseries(name) for name in rf.timeseries_names}
        out["snapshot_t"] = rf.snapshot_times
        if len(out["snapshot_t"]):
            out["positions"] = rf.snapshot("positions")
            out["velocities"] = rf.snapshot("velocities")
        stats = {k: v for k, v in rf.stats.items() if k not in ("cpu_seconds", "events_per_cpu_second")}
        return rf.complete, out, stats


def assert_same_run(a, b):
    assert a[0] and b[0]
    assert a[1].keys() == b[1].keys()
    for name in a[1]:
        np.testing.assert_array_equal(a[1][name], b[1][name], err_msg=name)
    assert a[2].keys() == b[2].keys()
    for name in a[2]:
        np.testing.assert_array_equal(a[2][name], b[2][name], err_msg=name)


def _checkpoint_samples(path):
    """The samples the current checkpoint of the run file ``path`` holds (None without one or while the file
    cannot be read)."""
    try:
        with h5py.File(path, "r", locking=False) as h5:
            slot = h5.attrs.get("checkpoint")
            return None if slot is None else int(h5[_decoded(slot)].attrs["n_samples"])
    except (OSError, KeyError):
        return None


def _decoded(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def wait_for_checkpoint(part, proc, seconds=120, after=None):
    """Until ``proc`` has written a checkpoint to ``part`` holding more than ``after`` samples (any checkpoint
    for None; a resumed run's file starts with the last run's)."""
    end = time.time() + seconds
    while time.time() < end:
        assert proc.poll() is None, proc.communicate()
        samples = _checkpoint_samples(part) if part.exists() else None
        if samples is not None and (after is None or samples > after):
            return
        time.sleep(0.2)
    raise AssertionError("no checkpoint appeared")


# ---------------------------------------------------------------- D1, D4, SIGTERM: real processes
def test_force_and_resume_never_touch_a_run_another_process_writes(tmp_path):
    out = tmp_path / "f.h5"
    first = start("particles", "--duration", 60, "--checkpoint", 0.1, "--out", out, "--quiet")
    try:
        wait_for_checkpoint(part_path(out), first)
        forced = lfo("particles", "--duration", 1, "--out", out, "--force", "--quiet")
        assert forced.returncode == 2
        one_error_line(forced.stderr, "f.h5.part", "another live process")
        second = lfo("particles", "--resume", out, "--quiet")
        assert second.returncode == 2
        one_error_line(second.stderr, "another live process")
        assert first.poll() is None           # the first run went on, untouched
        first.send_signal(signal.SIGTERM)     # SIGTERM: saved, with the same hint as Ctrl-C
        _, err = first.communicate(timeout=120)
    finally:
        if first.poll() is None:
            first.kill()
    assert first.returncode == 143, err
    assert f"continue with: lfo particles --resume {out}" in err and "Traceback" not in err
    with RunFile(part_path(out)) as rf:            # every block of the first run is intact
        assert not rf.complete and len(rf.timeseries("z_cm")) >= 50

    # two resumes at once: the second exits 2 with one line, the first goes on
    resumer = start("particles", "--resume", out, "--quiet")
    try:
        time.sleep(0.5)
        deadline = time.time() + 120
        while True:                            # until the resumer holds the lock
            other = lfo("particles", "--resume", out, "--quiet")
            if "another live process" in other.stderr or time.time() > deadline:
                break
            time.sleep(0.5)
        assert other.returncode == 2
        one_error_line(other.stderr, "another live process")
        assert resumer.poll() is None
        resumer.send_signal(signal.SIGTERM)
        _, err = resumer.communicate(timeout=120)
    finally:
        if resumer.poll() is None:
            resumer.kill()
    assert resumer.returncode == 143 and "continue with" in err


# ---------------------------------------------------------------- D2: a real file-size limit
def test_a_file_size_limit_stops_between_blocks_and_the_run_resumes_bitwise(tmp_path):
    args = dict(duration=2.0, checkpoint_interval=0.2, snapshots_every=25)
    full = series_and_snapshots(simulate(Scene.default(), out=tmp_path / "full.h5", progress=False, **args))
    out = tmp_path / "fs.h5"
    command = ("particles", "--duration", 2, "--checkpoint", 0.2, "--snapshots", 25, "--out", out, "--quiet")
    estimate = particle_estimate(Scene.default(), 2.0, 25, 100).disk_bytes

    def limit_to(size):
        return lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))

    proc = lfo(*command, preexec_fn=limit_to(int(estimate / 2)))     # refused up front, nothing written
    assert proc.returncode == 2
    one_error_line(proc.stderr, "on disk", "file-size limit")
    assert not part_path(out).exists()

    limit = int(estimate) + 64 * 1024    # passes the estimate; the margin kept for HDF5 stops it late in the run
    proc = lfo(*command, preexec_fn=limit_to(limit))
    assert proc.returncode == 2, proc.stderr
    one_error_line(proc.stderr, "file-size limit", "last complete checkpoint", "--resume")
    assert os.path.getsize(part_path(out)) <= limit
    with RunFile(part_path(out)) as rf:
        done = len(rf.timeseries("z_cm"))
        assert not rf.complete and 0 < done < 1000 and done % 100 == 0
    resumed = simulate(resume=out, progress=False)    # space freed: the run goes on
    assert_same_run(full, series_and_snapshots(resumed))


def _mount_tmpfs(folder, size):
    folder.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                                           capture_output=True).returncode:
        pytest.skip("needs root to mount a small tmpfs")


def test_a_full_disk_before_and_during_a_run_loses_nothing(tmp_path):
    args = dict(duration=2.0, checkpoint_interval=0.2, snapshots_every=25)
    full = series_and_snapshots(simulate(Scene.default(), out=tmp_path / "full.h5", progress=False, **args))
    estimate = particle_estimate(Scene.default(), 2.0, 25, 100).disk_bytes
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, f"{int(estimate / 1024) + 64}k")
    try:
        out = disk / "r.h5"
        proc = lfo("particles", "--duration", 2, "--checkpoint", 0.2, "--snapshots", 25, "--out", out, "--quiet")
        assert proc.returncode == 2
        one_error_line(proc.stderr, "free disk", "last complete checkpoint", "--resume")
        subprocess.run(["mount", "-o", "remount,size=64m", str(disk)], check=True)
        assert_same_run(full, series_and_snapshots(simulate(resume=out, progress=False)))

        # another writer fills the disk while the run goes on (extended to 30 s, so it is still running)
        before = _checkpoint_samples(out)                   # the resumed file starts with its checkpoint
        run = start("particles", "--resume", out, "--duration", 30, "--quiet")
        wait_for_checkpoint(part_path(out), run, after=before)
        filler = disk / "filler"
        subprocess.run(["dd", "if=/dev/zero", f"of={filler}", "bs=64k"], capture_output=True)
        _, err = run.communicate(timeout=300)
        assert run.returncode == 2, err
        one_error_line(err, "free disk", "last complete checkpoint", "--resume")
        filler.unlink()
        writer = RunFileWriter.resume(out)            # the last checkpoint is intact: every block checks
        n = writer.n_samples
        writer.close()
        with RunFile(part_path(out)) as rf:
            assert n >= 1000 and n % 100 == 0
            np.testing.assert_array_equal(rf.timeseries("z_cm")[:1000], full[1]["z_cm"])
    finally:
        subprocess.run(["umount", "-l", str(disk)])


def test_a_disk_filled_between_the_room_check_and_the_write_stops_the_run_cleanly(tmp_path, monkeypatch, capsys):
    """Another process takes the room the check saw: the writer's reservation fails, not HDF5 mid-block
    (which leaves a file it can neither flush nor close; the process then crashed at exit)."""
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, "400k")
    try:
        args = dict(duration=1.0, checkpoint_interval=0.2, snapshots_every=25)
        full = series_and_snapshots(simulate(Scene.default(), out=tmp_path / "full.h5", progress=False, **args))
        for module in (runfile, resources):         # the check sees room that is not there
            monkeypatch.setattr(module, "room_for_file", lambda path: (float("inf"), "free disk"))
        out = disk / "r.h5"
        assert main(["particles", "--duration", "1", "--checkpoint", "0.2", "--snapshots", "25", "--out", str(out),
                     "--quiet"]) == 2
        one_error_line(capsys.readouterr().err, "reserving", "No space left on device", "last complete checkpoint",
                       "--resume")
        monkeypatch.undo()
        subprocess.run(["mount", "-o", "remount,size=64m", str(disk)], check=True)
        assert_same_run(full, series_and_snapshots(simulate(resume=out, progress=False)))
    finally:
        subprocess.run(["umount", "-l", str(disk)])


def test_a_reservation_allocates_past_the_end_and_is_given_back(tmp_path):
    path = tmp_path / "f"
    path.write_bytes(b"x" * 1000)

    def allocated():
        return os.stat(path).st_blocks * 512

    before = allocated()
    if not resources.reserve_past_end(path, 1 << 20):
        pytest.skip("this file system cannot preallocate")
    assert os.path.getsize(path) == 1000 and allocated() >= before + (1 << 20)
    resources.release_reserved(path)
    assert os.path.getsize(path) == 1000 and allocated() < before + (1 << 16)


def _failing_fallocate(code):
    def fallocate(fd, mode, offset, length):
        ctypes.set_errno(code)
        return -1
    return fallocate


def test_without_preallocation_the_run_writes_as_before_and_a_full_disk_is_an_error(tmp_path, monkeypatch, capsys):
    path = tmp_path / "f"
    path.write_bytes(b"x")
    monkeypatch.setattr(resources, "_FALLOCATE", _failing_fallocate(errno.ENOSPC))
    with pytest.raises(OSError) as refused:
        resources.reserve_past_end(path, 4096)
    assert refused.value.errno == errno.ENOSPC
    monkeypatch.setattr(resources, "_FALLOCATE", _failing_fallocate(errno.EOPNOTSUPP))   # e.g. NFS 3
    assert resources.reserve_past_end(path, 4096) is False
    out = tmp_path / "r.h5"
    assert main(["particles", "--duration", "0.3", "--checkpoint", "0.1", "--out", str(out), "--quiet"]) == 0
    with RunFile(out) as rf:
        assert rf.complete and rf.timeseries("z_cm").size == 150


def test_a_write_that_fails_anyway_is_one_line_and_the_checkpoint_stays(tmp_path, monkeypatch, capsys):
    """A write error the room check cannot foresee (I/O error, a file system turned read-only)."""
    calls = {"n": 0}
    original = h5py.Dataset.resize

    def failing_resize(self, *a, **k):
        calls["n"] += 1
        if calls["n"] > 40:
            raise OSError(30, "Read-only file system")
        return original(self, *a, **k)

    monkeypatch.setattr(h5py.Dataset, "resize", failing_resize)
    out = tmp_path / "r.h5"
    assert main(["particles", "--duration", "0.5", "--checkpoint", "0.1", "--out", str(out), "--quiet"]) == 2
    one_error_line(capsys.readouterr().err, "Read-only file system", "last complete checkpoint", "--resume")
    monkeypatch.setattr(h5py.Dataset, "resize", original)
    full = series_and_snapshots(simulate(Scene.default(), out=tmp_path / "full.h5", duration=0.5,
                                         checkpoint_interval=0.1, progress=False))
    assert_same_run(full, series_and_snapshots(simulate(resume=out, progress=False)))


# ---------------------------------------------------------------- D3: devices, FIFOs, folders
def test_out_must_be_a_regular_file_or_a_new_one_checked_before_any_simulation(tmp_path, capsys, monkeypatch):
    ps = sys.modules[simulate.__module__]

    monkeypatch.setattr(ps, "initial_state", lambda scene: pytest.fail("simulated before checking --out"))
    fifo = tmp_path / "pipe.h5"
    os.mkfifo(fifo)
    (tmp_path / "dir.h5").mkdir()
    for target, kind in ((os.devnull, "character device"), (fifo, "FIFO"), (tmp_path / "dir.h5", "folder")):
        assert main(["particles", "--duration", "1", "--out", str(target), "--force", "--quiet"]) == 2
        assert kind in one_error_line(capsys.readouterr().err)
    assert os.path.exists(os.devnull) and not os.path.isfile(os.devnull)
    assert not os.path.exists(os.devnull + ".part")


# ---------------------------------------------------------------- D8: unwritable output folders
@pytest.mark.parametrize("command", [["run", "--routes", "particles", "--duration", "6"],
                                     ["compare", "--duration", "6"]])
def test_an_output_folder_that_cannot_be_made_is_one_line(tmp_path, capsys, command):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main([*command, "--out", str(blocker / "out"), "--quiet"]) == 2
    one_error_line(capsys.readouterr().err, "cannot create the folder")


# ---------------------------------------------------------------- D13: checksums per block
def _interrupted_run(path, monkeypatch, blocks=3):
    calls = {"n": 0}
    original = RunFileWriter.append_block

    def stop(self, *a, **k):
        calls["n"] += 1
        if calls["n"] > blocks:
            raise KeyboardInterrupt
        return original(self, *a, **k)

    monkeypatch.setattr(RunFileWriter, "append_block", stop)
    with pytest.raises(KeyboardInterrupt):
        simulate(Scene.default(), out=path, duration=1.0, checkpoint_interval=0.1, progress=False)
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    return part_path(path)


def test_damaged_data_blocks_are_refused_with_the_block_named(tmp_path, monkeypatch):
    part = _interrupted_run(tmp_path / "r.h5", monkeypatch)
    with h5py.File(part, "r", locking=False) as h5:
        info = h5["timeseries/collisions_pair"].id.get_chunk_info(1)
    with open(part, "r+b") as fh:                     # random bytes over the second block
        fh.seek(info.byte_offset)
        fh.write(np.random.default_rng(3).bytes(info.size))
    with pytest.raises(RunFileError, match=r"block 1 of /timeseries/collisions_pair \(rows 50-99\)"):
        simulate(resume=tmp_path / "r.h5", progress=False)
    with RunFile(part) as rf, pytest.raises(RunFileError, match="block 1 of /timeseries/collisions_pair"):
        rf.timeseries("collisions_pair")


# ---------------------------------------------------------------- D14 and extending a finished run
@pytest.mark.parametrize("short", [0.3, 0.35, 0.05])
def test_extending_a_finished_run_is_bitwise_the_longer_run(tmp_path, short):
    """0.3 s ends on the checkpoint grid (0.1 s); 0.35 s and 0.05 s end off it (the extension goes back
    to the grid, or to t = 0)."""
    args = dict(checkpoint_interval=0.1, snapshots_every=10, progress=False)
    full = series_and_snapshots(simulate(Scene.default(), out=tmp_path / "full.h5", duration=0.5, **args))
    first = simulate(Scene.default(), out=tmp_path / "ext.h5", duration=short, **args)
    extended = simulate(resume=first, duration=0.5, progress=False)
    assert extended == first and not part_path(first).exists()
    assert_same_run(full, series_and_snapshots(extended))


def test_a_shorter_duration_than_done_is_refused(tmp_path, monkeypatch, capsys):
    part = _interrupted_run(tmp_path / "r.h5", monkeypatch)          # holds 0.3 s
    assert main(["particles", "--resume", str(tmp_path / "r.h5"), "--duration", "0.2", "--quiet"]) == 2
    one_error_line(capsys.readouterr().err, "shorter than the 0.3 s", "allowed: >= 0.3 s")
    with RunFile(part) as rf:
        assert len(rf.timeseries("z_cm")) == 150
    finished = simulate(Scene.default(), out=tmp_path / "done.h5", duration=0.2, progress=False)
    assert main(["particles", "--resume", str(finished), "--duration", "0.1", "--quiet"]) == 2
    one_error_line(capsys.readouterr().err, "shorter than the 0.2 s")
    assert main(["particles", "--resume", str(finished), "--quiet"]) == 2
    one_error_line(capsys.readouterr().err, "already complete", "longer duration")


# ---------------------------------------------------------------- D11: closed pipes
def _closed_pipe_run(*args, timeout=300):
    read, write = os.pipe()
    os.close(read)                                   # the reader is gone before anything is written
    try:
        return subprocess.run([sys.executable, "-m", "lfo.app.cli", *map(str, args)], stdout=write,
                              stderr=subprocess.PIPE, text=True, env=ENV, timeout=timeout)
    finally:
        os.close(write)


def test_a_closed_stdout_ends_quietly(tmp_path):
    fs = 500.0
    t = np.arange(int(40 * fs)) / fs
    z = 0.02 + 1e-3 * np.sin(2 * np.pi * 3.0 * t) + 1e-4 * np.random.default_rng(1).standard_normal(t.size)
    with RunFileWriter.create(tmp_path / "r.h5", Scene.default().with_values({"run.transient": 0.0}),
                              route="particles", fs=fs) as w:
        w.append_block({"z_cm": z}, checkpoint={"x": np.zeros(1)})
        w.finish()
    for args in (["scene", "--json"], ["scene"], ["analyze", tmp_path / "r.h5", "--json"], ["eigen"]):
        proc = _closed_pipe_run(*args)
        assert proc.returncode == 141 and proc.stderr == "", (args, proc.stderr)
