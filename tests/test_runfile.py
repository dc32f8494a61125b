"""Run files: round trip, block appends, resume truncation, incomplete and corrupted files."""

import h5py
import numpy as np
import pytest

from lfo.core.errors import RunFileError
from lfo.core.runfile import SCHEMA, RunFile, RunFileWriter, part_path
from lfo.core.scene import Scene


def _write_blocks(path, blocks, finish=True):
    scene = Scene.default().with_values({"run.seed": 3})
    writer = RunFileWriter.create(path, scene, route="test", fs=500.0)
    for k, (z, p) in enumerate(blocks):
        writer.append_block({"z_cm": z, "plate_z": p}, checkpoint={"state": np.full(3, k, dtype=float)},
                            checkpoint_attrs={"block": k})
    return writer.finish() if finish else writer


def test_round_trip_of_blocks_scene_and_provenance(tmp_path):
    rng = np.random.default_rng(0)
    blocks = [(rng.normal(size=n), rng.normal(size=n)) for n in (7, 100, 1)]
    path = _write_blocks(tmp_path / "run.h5", blocks)
    assert path == tmp_path / "run.h5" and not part_path(path).exists()
    with RunFile(path) as rf:
        assert rf.complete and rf.route == "test" and rf.fs == 500.0
        assert rf.scene == Scene.default().with_values({"run.seed": 3})
        np.testing.assert_array_equal(rf.timeseries("z_cm"), np.concatenate([b[0] for b in blocks]))
        np.testing.assert_array_equal(rf.timeseries("plate_z"), np.concatenate([b[1] for b in blocks]))
        assert rf.timeseries("z_cm").dtype == np.float64
        prov = rf.provenance
        assert prov["package_version"] and prov["start_time"] and prov["end_time"]


def test_interrupted_run_is_marked_incomplete_and_keeps_its_blocks(tmp_path):
    writer = _write_blocks(tmp_path / "run.h5", [(np.arange(5.0), np.zeros(5))], finish=False)
    writer.close()
    assert not (tmp_path / "run.h5").exists()
    with RunFile(tmp_path / "run.h5") as rf:  # finds the .part file
        assert not rf.complete
        np.testing.assert_array_equal(rf.timeseries("z_cm"), np.arange(5.0))


def test_resume_truncates_to_the_checkpoint(tmp_path):
    writer = _write_blocks(tmp_path / "run.h5", [(np.arange(4.0), np.zeros(4))], finish=False)
    writer.append_block({"z_cm": np.arange(10.0, 13.0), "plate_z": np.ones(3)})  # no checkpoint
    writer.close()
    resumed = RunFileWriter.resume(tmp_path / "run.h5")
    arrays, attrs = resumed.checkpoint
    assert resumed.n_samples == 4 and attrs["block"] == 0
    np.testing.assert_array_equal(arrays["state"], np.zeros(3))
    resumed.append_block({"z_cm": np.array([4.0]), "plate_z": np.zeros(1)})
    resumed.finish()
    with RunFile(tmp_path / "run.h5") as rf:
        np.testing.assert_array_equal(rf.timeseries("z_cm"), np.arange(5.0))


def test_refuses_to_overwrite_and_to_resume_a_finished_run(tmp_path):
    path = _write_blocks(tmp_path / "run.h5", [(np.zeros(2), np.zeros(2))])
    with pytest.raises(RunFileError, match="already exists"):
        RunFileWriter.create(path, Scene.default(), route="test", fs=500.0)
    with pytest.raises(RunFileError, match="already complete"):
        RunFileWriter.resume(path)


def test_unequal_block_lengths_are_rejected(tmp_path):
    writer = RunFileWriter.create(tmp_path / "r.h5", Scene.default(), route="test", fs=10.0)
    with pytest.raises(ValueError, match="unequal lengths"):
        writer.append_block({"z_cm": np.zeros(3), "plate_z": np.zeros(2)})
    writer.close()


def test_corrupted_file_and_wrong_schema_give_clear_errors(tmp_path):
    path = _write_blocks(tmp_path / "run.h5", [(np.zeros(2000), np.zeros(2000))])
    data = path.read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 3])
    with pytest.raises(RunFileError, match="not a readable HDF5"):
        RunFile(tmp_path / "cut.h5")
    (tmp_path / "text.h5").write_text("hello")
    with pytest.raises(RunFileError, match="not a readable HDF5"):
        RunFile(tmp_path / "text.h5")
    with h5py.File(tmp_path / "other.h5", "w") as handle:
        handle.attrs["schema"] = "someone-else/9"
    with pytest.raises(RunFileError, match="has schema 'someone-else/9'"):
        RunFile(tmp_path / "other.h5")
    with h5py.File(tmp_path / "plain.h5", "w"):
        pass
    with pytest.raises(RunFileError, match="not a granular-lfo run file"):
        RunFile(tmp_path / "plain.h5")
    with pytest.raises(RunFileError, match="does not exist"):
        RunFile(tmp_path / "missing.h5")
    assert SCHEMA.startswith("granular-lfo/run/")


def test_snapshots_and_stats(tmp_path):
    writer = RunFileWriter.create(tmp_path / "r.h5", Scene.default(), route="test", fs=10.0)
    writer.append_snapshots([0.0, 0.1], {"positions": np.ones((2, 4, 3))})
    writer.append_snapshots([0.2], {"positions": np.zeros((1, 4, 3))})
    writer.set_stats({"events": np.array([1, 2, 3]), "energy": 2.5})
    path = writer.finish()
    with RunFile(path) as rf:
        np.testing.assert_array_equal(rf.snapshot_times, [0.0, 0.1, 0.2])
        assert rf.snapshot("positions").shape == (3, 4, 3)
        assert rf.stats["energy"] == 2.5


def test_a_kill_while_a_checkpoint_is_written_leaves_the_previous_one(tmp_path, monkeypatch):
    """Double-buffered checkpoints: a crash after the new slot is filled but before the switch
    resumes from the previous checkpoint, with the samples written after it truncated."""
    scene = Scene.default()
    w = RunFileWriter.create(tmp_path / "r.h5", scene, route="test", fs=10.0)
    w.append_block({"z_cm": np.arange(3.0)}, checkpoint={"x": np.array([1.0])}, checkpoint_attrs={"k": 1})
    w.append_block({"z_cm": np.arange(3.0, 5.0)}, checkpoint={"x": np.array([2.0])}, checkpoint_attrs={"k": 2})
    real_flush = type(w._h5).flush
    calls = []

    def flush_then_die(handle):
        real_flush(handle)
        calls.append(1)
        raise KeyboardInterrupt          # killed right after the new slot reached the disk

    monkeypatch.setattr(type(w._h5), "flush", flush_then_die)
    with pytest.raises(KeyboardInterrupt):
        w.append_block({"z_cm": np.arange(5.0, 9.0)}, checkpoint={"x": np.array([3.0])},
                       checkpoint_attrs={"k": 3})
    monkeypatch.setattr(type(w._h5), "flush", real_flush)
    w._h5.close()
    w._lock.release()                    # the killed process's lock goes with it
    resumed = RunFileWriter.resume(tmp_path / "r.h5")
    arrays, attrs = resumed.checkpoint
    assert calls == [1] and attrs["k"] == 2 and arrays["x"][0] == 2.0
    assert resumed.n_samples == 5
    resumed.close()
