"""HDF5 run files: what every simulation route writes and the analysis reads.

Layout (schema ``granular-lfo/run/1``)::

    /                 attrs: schema, route ("particles", "hydro", ...), complete (bool)
    /                 attr scene: the scene as TOML text
    /provenance       attrs: package version, git commit (if known), host, python,
                      start and end time (UTC, ISO 8601)
    /timeseries       attr fs (Hz); 1-D datasets of equal length (z_cm, plate_z, ...)
    /snapshots        dataset t (s) and one dataset per field, first axis = snapshot
    /stats            scalars and arrays (profiles, counters)
    /frames           optional camera frames: t (s, f8) and positions (k, N, 3), float32 (m),
                      chunked by FRAME_CHUNK frames (lfo.core.frame_window)
    /checkpoint_0, /checkpoint_1
                      two slots for the state a run resumes from; root attr
                      ``checkpoint`` names the valid one (see below)

Writing is done in blocks (``append_block``), never sample by sample. A run being
written lives at ``RUN.h5.part``; after every block the file is flushed, so an interrupted
run (also ``kill -9`` between blocks) leaves a readable file that says ``complete =
False`` and holds every block written so far. ``finish()`` marks it complete, fsyncs it
and only then renames it to ``RUN.h5`` (``os.replace`` in the same folder: atomic).
``RunFileWriter.resume`` reopens the ``.part`` file, truncates the datasets to the last
checkpoint and hands that checkpoint back; ``resume(..., extend=True)`` continues a
finished ``RUN.h5`` through a copy at ``RUN.h5.part`` (the finished file stays in place
until the longer run replaces it).

Ownership (:mod:`lfo.core.output_files`): the output must be a regular file or a new one; the
writer holds an exclusive ``flock`` on the ``.part`` for its lifetime, so ``--force`` or a
second ``--resume`` never touches a run that a live process is writing (HDF5's own file
locking is off: the writer's lock is the one that counts).

Integrity: every array dataset is chunked with the fletcher32 checksum filter, the time
series and snapshots in chunks of one written block (one block = one chunk, written once),
so a damaged block fails its checksum. ``resume`` reads every kept block back, and
:class:`RunFile` checks them on read; a bad one is refused with its dataset and rows named.

Full disk: before each block the writer compares its size (with a margin for HDF5's
metadata) with the room left — free disk and the ``RLIMIT_FSIZE`` file-size limit
(:func:`lfo.core.resources.room_for_file`) — and stops between blocks with a
:class:`RunFileError` if it would not fit, so the ``.part`` stays at its last complete
checkpoint and resumes once space is freed. Then it reserves that size past the file's end
(:func:`lfo.core.resources.reserve_past_end`), so that another process filling the disk after
the check cannot make HDF5 itself run out of space in the middle of a block (HDF5 cannot recover
from that: its cached metadata can then neither be written nor dropped). A write that fails
anyway (I/O error, file system turned read-only) ends in the same one-line error.

Checkpoints are double-buffered so that a ``kill -9`` while one is written never leaves the
run without a valid one: the new state goes into the slot that is not current, the file is
flushed, and only then does the root attribute ``checkpoint`` switch to it (flushed again).
A kill before the switch resumes from the previous checkpoint; the samples written after it
are truncated, so nothing is lost but the work since then.
"""

from __future__ import annotations

import datetime as _dt
import errno
import os
import shutil
from contextlib import contextmanager
import platform
import socket
import sys
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from lfo import __version__
from lfo.core import provenance
from lfo.core.errors import RunFileError, SceneError
from lfo.core.output_files import RunLock, check_output_path
from lfo.core.resources import release_reserved, reserve_past_end, room_for_file
from lfo.core.scene import Scene

SCHEMA = "granular-lfo/run/1"
#: The two checkpoint groups that take turns (module docstring).
CHECKPOINT_SLOTS = ("checkpoint_0", "checkpoint_1")
PART_SUFFIX = ".part"
#: Frames per HDF5 chunk of ``frames/positions``.
FRAME_CHUNK = 64
#: Bytes kept free beyond a block's payload for HDF5's metadata (B-trees, heaps, superblock).
METADATA_MARGIN = 256 * 1024
#: Largest chunk (bytes) of a time series or snapshot dataset; longer blocks span several chunks.
MAX_CHUNK_BYTES = 64 * 1024**2


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def final_path(path: str | Path) -> Path:
    """The finished run's path for ``RUN.h5`` or ``RUN.h5.part``."""
    path = Path(path)
    return path.with_name(path.name[: -len(PART_SUFFIX)]) if path.name.endswith(PART_SUFFIX) else path


def part_path(path: str | Path) -> Path:
    """The in-progress path ``RUN.h5.part`` of a run ``RUN.h5``."""
    path = final_path(path)
    return path.with_name(path.name + PART_SUFFIX)


def _as_f8(name: str, values) -> np.ndarray:
    array = np.asarray(values)
    if array.dtype.kind in "iub":
        return array
    if array.dtype.kind != "f":
        raise TypeError(f"run-file dataset {name!r} must be numeric, got dtype {array.dtype}")
    return array.astype("f8", copy=False)


class RunFileWriter:
    """Writes a run file block by block; see the module docstring for the layout."""

    def __init__(self, handle: h5py.File, path: Path, lock: RunLock):
        self._h5 = handle
        self.path = path  # the .part file while writing
        self._lock = lock
        #: True when the .part is a copy of a finished run made to extend it (resume(extend=True))
        self.copied = False

    # ------------------------------------------------------------------ opening
    @classmethod
    def create(cls, path: str | Path, scene: Scene, route: str, fs: float,
               overwrite: bool = False, attrs: dict[str, Any] | None = None) -> RunFileWriter:
        """Start a new run file at ``path`` (written as ``path.part`` until finished).

        Refuses to replace an existing finished or in-progress run unless ``overwrite``.
        """
        target, part = final_path(path), part_path(path)
        check_output_path(target, part)
        if not overwrite:
            for existing in (target, part):
                if existing.exists():
                    raise RunFileError(f"{str(existing)!r} already exists; pass overwrite (--force) "
                                       "or resume it (--resume)")
        if not (fs > 0 and np.isfinite(fs)):
            raise RunFileError(f"sample rate fs = {fs!r} Hz; allowed: > 0")
        existed = part.exists()
        lock = RunLock(part, create=True)        # before the file is truncated
        try:
            handle = h5py.File(part, "w", locking=False)
        except OSError as exc:
            if not existed:
                part.unlink(missing_ok=True)
            lock.release()
            raise RunFileError(f"cannot write {str(part)!r}: {exc}") from None
        handle.attrs["schema"] = SCHEMA
        handle.attrs["route"] = route
        handle.attrs["complete"] = False
        handle.attrs["scene"] = scene.to_toml()
        prov = handle.create_group("provenance")
        prov.attrs.update({"package_version": __version__, "git_commit": provenance.commit(),
                           "host": socket.gethostname(), "python": sys.version.split()[0],
                           "platform": platform.platform(), "start_time": _now(), "end_time": ""})
        for key, value in (attrs or {}).items():
            prov.attrs[key] = value
        series = handle.create_group("timeseries")
        series.attrs["fs"] = float(fs)
        handle.create_group("snapshots")
        handle.create_group("stats")
        writer = cls(handle, part, lock)
        with writer._writing(0):
            handle.flush()
        return writer

    @classmethod
    def resume(cls, path: str | Path, extend: bool = False) -> RunFileWriter:
        """Reopen an interrupted run (``RUN.h5`` or ``RUN.h5.part``) to continue it.

        ``extend``: a finished ``RUN.h5`` (and no ``.part``) is copied to ``RUN.h5.part``
        and continued from there. Datasets are truncated to the last checkpoint, so that
        the continued run appends exactly where the checkpointed state stands; every kept
        block is checked against its checksum.
        """
        part, target = part_path(path), final_path(path)
        check_output_path(target, part)
        existed = part.exists()
        if not existed:
            if not target.exists():
                raise RunFileError(f"no interrupted run at {str(part)!r} to resume")
            if not extend:
                raise RunFileError(f"{str(target)!r} is already complete; nothing to resume "
                                   "(give a longer duration to extend it)")
            _check_readable(target)
            lock = RunLock(part, create=True)
            try:
                with open(target, "rb") as src, open(part, "r+b") as dst:
                    dst.truncate(0)
                    shutil.copyfileobj(src, dst, 1024**2)
            except OSError as exc:
                lock.release()
                part.unlink(missing_ok=True)
                raise RunFileError(f"cannot copy {str(target)!r} to {str(part)!r} to extend it "
                                   f"({exc.strerror}); {str(target)!r} is unchanged") from None
        else:
            lock = RunLock(part)                 # a second writer stops here, before any change
        try:
            _check_readable(part)
            handle = h5py.File(part, "r+", locking=False)
        except BaseException:
            lock.release()
            raise
        writer = cls(handle, part, lock)
        writer.copied = not existed
        try:
            if _current_checkpoint(handle) is None:
                raise RunFileError(f"{str(part)!r} holds no checkpoint to resume from; start the run anew")
            with writer._writing(0):
                handle.attrs["complete"] = False
                writer._truncate_to_checkpoint()
            writer.verify()
        except BaseException:
            writer.abandon()
            raise
        return writer

    # ------------------------------------------------------------------ writing
    @property
    def n_samples(self) -> int:
        """Number of samples in the time series."""
        series = self._h5["timeseries"]
        return min((series[name].shape[0] for name in series), default=0)

    @property
    def n_snapshots(self) -> int:
        snaps = self._h5["snapshots"]
        return snaps["t"].shape[0] if "t" in snaps else 0

    @property
    def n_frames(self) -> int:
        return self._h5["frames"]["t"].shape[0] if "frames" in self._h5 else 0

    def append_frames(self, t, positions) -> None:
        """Append camera frames: times ``t`` (s, shape (k,)) and positions (k, N, 3) (m, stored float32),
        in chunks of FRAME_CHUNK frames with checksums."""
        t = np.atleast_1d(np.asarray(t, dtype="f8"))
        positions = np.asarray(positions, dtype="f4")
        if positions.ndim != 3 or positions.shape[0] != t.shape[0]:
            raise ValueError(f"frames of shape {positions.shape} for {t.shape[0]} times")
        group = self._h5.require_group("frames")
        with self._writing(t.nbytes + positions.nbytes):
            _append(group, "positions", positions, rows_per_chunk=FRAME_CHUNK)
            _append(group, "t", t, rows_per_chunk=4096)
            self._h5.flush()

    def append_block(self, block: dict[str, Any], checkpoint: dict[str, Any] | None = None,
                     checkpoint_attrs: dict[str, Any] | None = None) -> None:
        """Append equal-length 1-D arrays to ``timeseries/``, then store ``checkpoint``, flush."""
        lengths = {name: np.shape(values)[0] for name, values in block.items()}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"time-series block of unequal lengths: {lengths}")
        series = self._h5["timeseries"]
        if len(series) and set(block) != set(series):
            raise ValueError(f"time-series block names {sorted(block)} differ from the file's {sorted(series)}")
        arrays = {name: _as_f8(name, values) for name, values in block.items()}
        size = sum(a.nbytes for a in arrays.values()) + sum(np.asarray(v).nbytes for v in (checkpoint or {}).values())
        with self._writing(size):
            for name, values in arrays.items():
                _append(series, name, values)
            if checkpoint is not None:
                self._write_checkpoint(checkpoint, checkpoint_attrs or {})
            self._h5.flush()

    def append_snapshots(self, t, fields: dict[str, Any], rows_per_chunk: int = 1) -> None:
        """Append snapshots: times ``t`` (s, shape (k,)) and fields of shape (k, ...); a new dataset is
        chunked by ``rows_per_chunk`` snapshots (a route appending many small snapshots per block
        gives its block length: one block, one chunk)."""
        t = np.atleast_1d(np.asarray(t, dtype="f8"))
        snaps = self._h5["snapshots"]
        arrays = {name: _as_f8(name, values) for name, values in fields.items()}
        for name, values in arrays.items():
            if values.shape[0] != t.shape[0]:
                raise ValueError(f"snapshot field {name!r} has {values.shape[0]} entries for {t.shape[0]} times")
        with self._writing(t.nbytes + sum(a.nbytes for a in arrays.values())):
            for name, values in arrays.items():
                _append(snaps, name, values, rows_per_chunk=rows_per_chunk)
            _append(snaps, "t", t, rows_per_chunk=rows_per_chunk)
            self._h5.flush()

    def set_stats(self, stats: dict[str, Any]) -> None:
        """Store (replace) named scalars or arrays in ``stats/``."""
        group = self._h5["stats"]
        with self._writing(sum(np.asarray(v).nbytes for v in stats.values())):
            for name, value in stats.items():
                if name in group:
                    del group[name]
                if isinstance(value, str):
                    group.create_dataset(name, data=value)
                else:
                    _create_checked(group, name, _as_f8(name, value))
            self._h5.flush()

    @property
    def checkpoint(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """The last checkpoint: (arrays, attributes)."""
        name = _current_checkpoint(self._h5)
        if name is None:
            return {}, {}
        group = self._h5[name]
        return {key: _verified(group[key], self.path) for key in group}, dict(group.attrs)

    @property
    def provenance(self) -> dict[str, Any]:
        return {key: _decoded(value) for key, value in self._h5["provenance"].attrs.items()}

    @property
    def scene_text(self) -> str:
        """The run's scene as TOML text."""
        return _decoded(self._h5.attrs["scene"])

    @property
    def stats(self) -> dict[str, Any]:
        group = self._h5["stats"]
        return {name: _decoded(_verified(group[name], self.path)) for name in group}

    def snapshot(self, name: str, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Snapshots start..stop-1 of field ``name`` written so far (a route that works on its own
        stored snapshots, e.g. a second pass over them)."""
        snaps = self._h5["snapshots"]
        if name not in snaps:
            raise RunFileError(f"{str(self.path)!r} has no snapshot field {name!r}")
        return _verified(snaps[name], self.path, start, stop)

    def set_scene(self, scene: Scene) -> None:
        """Replace the stored scene (a route that knows e.g. its duration only at the end)."""
        with self._writing(0):
            self._h5.attrs["scene"] = scene.to_toml()
            self._h5.flush()

    def clear_data(self) -> None:
        """Drop every sample, snapshot and checkpoint (a run that starts again from t = 0 in this file)."""
        with self._writing(0):
            for group in ("timeseries", "snapshots"):
                for name in list(self._h5[group]):
                    del self._h5[group][name]
            for slot in CHECKPOINT_SLOTS:
                if slot in self._h5:
                    del self._h5[slot]
            self._h5.attrs.pop("checkpoint", None)
            self._h5.flush()

    @property
    def checkpoints(self) -> dict[str, dict[str, Any]]:
        """Every checkpoint slot in the file: {slot name: its attributes} (the current one and the one before)."""
        return {name: dict(self._h5[name].attrs) for name in CHECKPOINT_SLOTS if name in self._h5}

    def use_checkpoint(self, slot: str) -> None:
        """Make ``slot`` (an earlier one of :attr:`checkpoints`) current and truncate the data to it."""
        if slot not in self._h5:
            raise RunFileError(f"{str(self.path)!r} has no checkpoint {slot!r}")
        with self._writing(0):
            self._h5.attrs["checkpoint"] = slot
            self._truncate_to_checkpoint()
        self.verify()

    def verify(self) -> None:
        """Read back every block of the time series, snapshots, stats and current checkpoint:
        RunFileError naming the first one whose checksum (or HDF5 read) fails."""
        groups = ["timeseries", "snapshots", "stats", _current_checkpoint(self._h5)]
        for group in filter(None, groups):
            for dataset in self._h5[group].values():
                _check_blocks(dataset, self.path)

    def finish(self) -> Path:
        """Mark the run complete, fsync it and rename it into place (atomic). Returns the final path."""
        target = final_path(self.path)
        check_output_path(target)
        with self._writing(0):
            self._h5.attrs["complete"] = True
            self._h5["provenance"].attrs["end_time"] = _now()
            self._h5.flush()
            self._h5.close()
            release_reserved(self.path)
            self._lock.sync()
            os.replace(self.path, target)
            _sync_folder(target.parent)
        self._lock.release()
        self.path = target
        return target

    def close(self) -> None:
        """Close without finishing: the ``.part`` file stays, marked incomplete; the lock is released."""
        try:
            if self._h5.id.valid:
                self._h5["provenance"].attrs["end_time"] = _now()
                self._h5.close()
        except (OSError, RuntimeError):     # a failed write left HDF5 unable to flush: the last flush stands
            pass
        finally:
            try:
                release_reserved(self.path)
            except OSError:
                pass
            self._lock.release()

    def abandon(self) -> None:
        """Close; a copy made to extend a finished run is removed again (the finished run is untouched)."""
        if self.copied:
            try:
                if self._h5.id.valid:
                    self._h5.close()
            except (OSError, RuntimeError):
                pass
            self.path.unlink(missing_ok=True)      # still under the lock
        self.close()

    @contextmanager
    def _writing(self, payload: int):
        """Room for ``payload`` bytes plus METADATA_MARGIN first, else stop between blocks; that room reserved
        past the file's end while the block is written, and given back after it; any failed write becomes one
        RunFileError saying where the run stands."""
        room, limit = room_for_file(self.path)
        needed = 1.1 * payload + METADATA_MARGIN
        if needed > room:
            raise RunFileError(f"not enough room to write the next block of {str(self.path)!r}: it needs "
                               f"~{needed / 1024**2:.3g} MiB and the {limit} leaves {room / 1024**2:.3g} MiB; "
                               f"{self._where()}")
        try:        # another process may take the room before HDF5 writes: make it the file's first
            reserve_past_end(self.path, needed)
        except OSError as exc:
            what = {errno.ENOSPC: "not enough free disk", errno.EDQUOT: "not enough disk quota"}.get(
                exc.errno, "no disk could be reserved")
            raise RunFileError(f"{what} for the next block of {str(self.path)!r}: reserving "
                               f"~{needed / 1024**2:.3g} MiB past its end failed ({_reason(exc)}); "
                               f"{self._where()}") from None
        try:
            yield
        except (OSError, RuntimeError) as exc:
            raise RunFileError(f"writing {str(self.path)!r} failed ({_reason(exc)}); {self._where()}") from None
        try:        # the block is written: what it left of the reservation is the disk's again
            release_reserved(self.path)
        except OSError:     # finish() has renamed the file (and released it before)
            pass

    def _where(self) -> str:
        try:
            attrs = self._h5[_current_checkpoint(self._h5)].attrs
            at = f"t = {float(attrs['t']):.6g} s" if "t" in attrs else f"sample {int(attrs['n_samples'])}"
        except Exception:          # the file may not be readable any more in this process
            at = "its last checkpoint"
        return (f"the run stands at its last complete checkpoint ({at}); free space or fix the file system, "
                f"then continue with --resume {str(final_path(self.path))!r}")

    def __enter__(self) -> RunFileWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ internals
    def _write_checkpoint(self, arrays: dict[str, Any], attrs: dict[str, Any]) -> None:
        """Fill the slot that is not current, flush, then make it current (module docstring)."""
        slot = CHECKPOINT_SLOTS[1] if _current_checkpoint(self._h5) == CHECKPOINT_SLOTS[0] else CHECKPOINT_SLOTS[0]
        if slot in self._h5:
            del self._h5[slot]
        group = self._h5.create_group(slot)
        for name, values in arrays.items():
            _create_checked(group, name, _as_f8(name, values))
        group.attrs.update(attrs)
        group.attrs["n_samples"] = self.n_samples
        group.attrs["n_snapshots"] = self.n_snapshots
        group.attrs["n_frames"] = self.n_frames
        self._h5.flush()
        self._h5.attrs["checkpoint"] = slot

    def _truncate_to_checkpoint(self) -> None:
        attrs = self._h5[_current_checkpoint(self._h5)].attrs
        for group_name, count in (("timeseries", int(attrs["n_samples"])),
                                  ("snapshots", int(attrs["n_snapshots"])),
                                  ("frames", int(attrs.get("n_frames", 0)))):
            for dataset in self._h5[group_name].values() if group_name in self._h5 else ():
                dataset.resize(min(dataset.shape[0], count), axis=0)
        self._h5.flush()


def _current_checkpoint(handle: h5py.File) -> str | None:
    """The name of the valid checkpoint group, or None when the run has none yet."""
    name = handle.attrs.get("checkpoint")
    if name is None:
        return None
    name = _decoded(name)
    return name if name in handle else None


def _append(group: h5py.Group, name: str, values: np.ndarray, rows_per_chunk: int | None = None) -> None:
    """Append rows; a new dataset gets chunks of ``rows_per_chunk`` rows (default: this first block's
    length, capped at MAX_CHUNK_BYTES), each with a fletcher32 checksum."""
    if name not in group:
        row_bytes = max(1, values[:1].nbytes if values.shape[0] else values.itemsize)
        rows = rows_per_chunk or max(1, values.shape[0])
        rows = max(1, min(rows, MAX_CHUNK_BYTES // row_bytes))
        group.create_dataset(name, data=values, maxshape=(None, *values.shape[1:]),
                             chunks=(rows, *values.shape[1:]), fletcher32=True, dtype=values.dtype)
        return
    dataset = group[name]
    if dataset.shape[1:] != values.shape[1:]:
        raise ValueError(f"dataset {name!r} has rows of shape {dataset.shape[1:]}, block has {values.shape[1:]}")
    start = dataset.shape[0]
    dataset.resize(start + values.shape[0], axis=0)
    dataset[start:] = values


def _create_checked(group: h5py.Group, name: str, values: np.ndarray) -> None:
    """A dataset with a fletcher32 checksum (arrays; scalars and empty arrays are stored plainly)."""
    if values.ndim and values.size:
        group.create_dataset(name, data=values, chunks=values.shape, fletcher32=True)
    else:
        group.create_dataset(name, data=values)


def _verified(dataset: h5py.Dataset, path: Path, start: int = 0, stop: int | None = None) -> np.ndarray:
    """The dataset (rows start..stop-1 of one with rows), read; RunFileError naming the block (chunk
    rows) whose checksum fails."""
    try:
        return dataset[start:stop] if dataset.shape else dataset[()]
    except (OSError, RuntimeError):
        _check_blocks(dataset, path)
        raise RunFileError(f"{str(path)!r} is corrupted: {dataset.name} cannot be read") from None


def _check_blocks(dataset: h5py.Dataset, path: Path) -> None:
    """Read ``dataset`` block by block (its chunks' rows): RunFileError naming the first that fails."""
    if not dataset.shape:
        try:
            dataset[()]
        except (OSError, RuntimeError) as exc:
            raise RunFileError(f"{str(path)!r} is corrupted: {dataset.name} cannot be read ({_reason(exc)})") from None
        return
    rows = dataset.chunks[0] if dataset.chunks else max(1, dataset.shape[0])
    for start in range(0, dataset.shape[0], rows):
        try:
            dataset[start:start + rows]
        except (OSError, RuntimeError) as exc:
            raise RunFileError(f"{str(path)!r} is corrupted: block {start // rows} of {dataset.name} (rows "
                               f"{start}-{min(start + rows, dataset.shape[0]) - 1}) fails its checksum "
                               f"({_reason(exc)}); the data cannot be trusted") from None


def _reason(exc: BaseException) -> str:
    """The innermost reason of an h5py error, one line."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text[-200:]


def _sync_folder(folder: Path) -> None:
    """fsync a folder, so that a rename in it is durable (where the platform allows)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _decoded(value):
    """h5py returns stored strings as bytes: give them back as str."""
    return value.decode("utf-8") if isinstance(value, bytes) else value


def _check_readable(path: Path) -> None:
    try:
        with h5py.File(path, "r", locking=False) as handle:
            schema = handle.attrs.get("schema")
    except FileNotFoundError:
        raise RunFileError(f"run file {str(path)!r} does not exist") from None
    except OSError as exc:
        raise RunFileError(f"{str(path)!r} is not a readable HDF5 run file (corrupted or another "
                           f"format): {exc}") from None
    if schema is None:
        raise RunFileError(f"{str(path)!r} is an HDF5 file but not a granular-lfo run file (no schema)")
    if schema != SCHEMA:
        raise RunFileError(f"{str(path)!r} has schema {schema!r}; this version reads {SCHEMA!r}")


class RunFile:
    """Read-only view of a run file (finished ``RUN.h5`` or in-progress ``RUN.h5.part``)."""

    def __init__(self, path: str | Path):
        path = Path(path)
        if not path.exists() and part_path(path).exists():
            path = part_path(path)
        _check_readable(path)
        self.path = path
        self._h5 = h5py.File(path, "r", locking=False)
        try:
            self.scene = Scene.from_toml_text(self._h5.attrs["scene"], source=f"{path}:scene")
        except SceneError as exc:
            self._h5.close()
            raise RunFileError(f"{str(path)!r} holds a scene this version rejects: {exc}") from None

    @property
    def route(self) -> str:
        return str(self._h5.attrs["route"])

    @property
    def complete(self) -> bool:
        return bool(self._h5.attrs["complete"])

    @property
    def provenance(self) -> dict[str, Any]:
        return dict(self._h5["provenance"].attrs)

    @property
    def fs(self) -> float:
        """Sample rate of the time series (Hz)."""
        return float(self._h5["timeseries"].attrs["fs"])

    @property
    def timeseries_names(self) -> list[str]:
        return list(self._h5["timeseries"])

    def timeseries(self, name: str) -> np.ndarray:
        series = self._h5["timeseries"]
        if name not in series:
            raise RunFileError(f"{str(self.path)!r} has no time series {name!r}; it has "
                               f"{', '.join(series) or 'none'}")
        return _verified(series[name], self.path)

    def required_timeseries(self, names) -> dict[str, np.ndarray]:
        """The named series; one RunFileError naming all that are missing (a run written by an
        older engine: run it again)."""
        missing = [name for name in names if name not in self.timeseries_names]
        if missing:
            raise RunFileError(f"{str(self.path)!r} has no {', '.join(missing)} series (written by an older "
                               "engine); run it again with `lfo particles`")
        return {name: self.timeseries(name) for name in names}

    @property
    def snapshot_times(self) -> np.ndarray:
        snaps = self._h5["snapshots"]
        return _verified(snaps["t"], self.path) if "t" in snaps else np.empty(0)

    def snapshot(self, name: str, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Snapshots start..stop-1 of field ``name`` (default all)."""
        snaps = self._h5["snapshots"]
        if name not in snaps:
            raise RunFileError(f"{str(self.path)!r} has no snapshot field {name!r}")
        return _verified(snaps[name], self.path, start, stop)

    @property
    def frame_times(self) -> np.ndarray:
        """Times of the stored camera frames (s); empty without frames."""
        return _verified(self._h5["frames"]["t"], self.path) if "frames" in self._h5 else np.empty(0)

    def frame_positions(self, start: int, stop: int) -> np.ndarray:
        """Positions (m, float32) of frames start..stop-1, shape (k, N, 3): read a window at a time."""
        if "frames" not in self._h5:
            raise RunFileError(f"{str(self.path)!r} holds no frames; run `lfo particles` with --frames RATE")
        return _verified(self._h5["frames"]["positions"], self.path, start, stop)

    @property
    def stats(self) -> dict[str, Any]:
        group = self._h5["stats"]
        return {name: _decoded(_verified(group[name], self.path)) for name in group}

    def close(self) -> None:
        self._h5.close()

    def __enter__(self) -> RunFile:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
