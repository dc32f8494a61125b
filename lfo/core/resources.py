"""What a run will cost, estimated before it starts, and the room there is for it.

:class:`Estimate` holds a run's output size (bytes on disk), its peak working memory
(bytes) and its CPU time (s, an order of magnitude). :func:`check_estimate` refuses a run
whose output would not fit the free disk (or the process's file-size limit,
``RLIMIT_FSIZE``) or whose memory would exceed :data:`MEMORY_SHARE` of the machine's
physical memory — with the estimate in the message — and prints the estimate of a long
run (> :data:`LONG_RUN_CPU_SECONDS`) on stderr before going on.

:func:`room_for_file` is the number of bytes a file may still grow by: the smaller of the
free space of its file system and what ``RLIMIT_FSIZE`` leaves. The run-file writer checks
it before every block so that a full disk stops a run *between* blocks, at its last
complete checkpoint (:mod:`lfo.core.runfile`). Because another process may fill the disk between
that check and the write, :func:`reserve_past_end` then allocates the block's disk space past the
file's end (Linux ``fallocate(2)`` with ``FALLOC_FL_KEEP_SIZE``): on file systems that honour it
(ext4, XFS, btrfs, tmpfs) the library's writes land in blocks that are already the file's.
Elsewhere (no ``fallocate``, or a file system that refuses it or, as ZFS, accepts it without
reserving) the room check is the only guard. :func:`release_reserved` gives back what a
reservation left unused.
"""

from __future__ import annotations

import ctypes
import errno
import os
import resource
import sys
from dataclasses import dataclass
from pathlib import Path

from lfo.core.errors import UserError

#: Share of the machine's physical memory one run may plan to use.
MEMORY_SHARE = 0.5
#: Runs estimated to take longer than this (CPU s) print their estimate first.
LONG_RUN_CPU_SECONDS = 60.0
#: fallocate(2)'s mode that allocates past the end of a file without changing its size.
FALLOC_FL_KEEP_SIZE = 1
#: errno values of a system or file system that cannot preallocate (nothing is reserved then).
_CANNOT_RESERVE = {errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL, errno.ENODEV, errno.ESPIPE}


class ResourceError(UserError):
    """A run that would not fit the disk or the memory share (refused before it starts)."""


@dataclass(frozen=True)
class Estimate:
    """A run's cost: output bytes, peak working memory in bytes, CPU seconds (order of magnitude)."""

    what: str
    disk_bytes: float
    memory_bytes: float
    cpu_seconds: float | None = None

    def describe(self) -> str:
        cpu = "" if self.cpu_seconds is None else f", ~{_duration(self.cpu_seconds)} CPU"
        return f"{self.what}: ~{_size(self.disk_bytes)} on disk, ~{_size(self.memory_bytes)} memory{cpu}"


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PiB"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.2g} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 86400:.2g} days"


def physical_memory() -> float:
    """Bytes of physical memory of this machine."""
    return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def file_size_limit() -> float:
    """The soft RLIMIT_FSIZE in bytes (inf when unlimited)."""
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    return float("inf") if soft == resource.RLIM_INFINITY else float(soft)


def free_disk(folder: str | Path) -> float:
    """Bytes an unprivileged writer may still put on the file system of ``folder``."""
    st = os.statvfs(folder)
    return float(st.f_bavail * st.f_frsize)


def room_for_file(path: str | Path) -> tuple[float, str]:
    """(bytes the file ``path`` may still grow by, which limit sets it: "free disk" or "file-size limit")."""
    path = Path(path)
    size = path.stat().st_size if path.exists() else 0
    disk = free_disk(path.parent)
    limit = file_size_limit() - size
    return (disk, "free disk") if disk <= limit else (max(limit, 0.0), "file-size limit (ulimit -f)")


def check_estimate(estimate: Estimate, out: str | Path, announce: bool = True) -> None:
    """Refuse (ResourceError) a run that does not fit; print the estimate of a long one on stderr."""
    disk_room, limit = room_for_file(out)
    if estimate.disk_bytes > disk_room:
        raise ResourceError(f"{estimate.describe()}; only {_size(disk_room)} left ({limit} at "
                            f"{str(Path(out).parent)!r}); shorten the run, lower run.sample_rate or free space")
    share = MEMORY_SHARE * physical_memory()
    if estimate.memory_bytes > share:
        raise ResourceError(f"{estimate.describe()}; allowed: <= {_size(share)} memory "
                            f"({MEMORY_SHARE:.0%} of this machine's {_size(physical_memory())}); use fewer grains "
                            "or cells, or a lower run.sample_rate")
    if announce and estimate.cpu_seconds is not None and estimate.cpu_seconds > LONG_RUN_CPU_SECONDS:
        print(f"estimate: {estimate.describe()}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------------------
# The estimates of the two time-dependent routes (from the scene alone)
# --------------------------------------------------------------------------------------
#: Event-driven engine: bytes of working state per grain (measured: 2.56 kB with the neighbour
#: lists, cells and event queue of the default scene and of N = 1200), with headroom.
PARTICLE_STATE_BYTES = 4096
#: Events per grain per simulated second, over sqrt(g/d) (measured 20.6-22 on the default scene at
#: g = 9.81 and 100 m/s^2: a dense bed under gravity collides on the time scale sqrt(d/g)).
EVENTS_PER_GRAIN_SQRT_G_OVER_D = 22.0
#: Events per CPU second of the engine (measured 0.9-2.2 M on the default scene; the low end).
EVENTS_PER_CPU_SECOND = 1.0e6
#: CPU seconds of one linearly implicit continuum step: fixed part and per cell (measured, default scene,
#: refresh 1: 2.6 ms on 30 cells, 9.8 ms on 300 cells)
THETA_STEP_SECONDS = 2e-3
THETA_STEP_SECONDS_PER_CELL = 3e-5
#: Time series per sample of a particle run (z_cm, plate_z, energies, momenta, counters, fluxes).
PARTICLE_SERIES = 17


def particle_estimate(scene, duration: float, snapshots_every: int | None, checkpoint_samples: int,
                      frames: int = 0) -> Estimate:
    """Output, memory and CPU time of an event-driven run of ``duration`` s with ``frames`` camera
    frames (positions, float32) (SI; order of magnitude).

    Events ~ N × (22 sqrt(g/d) + v_T/d) per simulated second, v_T = sqrt(2 T0/m) of an initial gas.
    """
    import math

    n = scene.n_particles
    samples = duration * scene.run.sample_rate
    snapshots = samples / snapshots_every if snapshots_every else 0.0
    state = n * 11 * 8
    disk = samples * PARTICLE_SERIES * 8 + snapshots * n * 6 * 8 + frames * n * 3 * 4 + 2 * state + 64 * 1024
    block = checkpoint_samples * (PARTICLE_SERIES + 24) * 8 * 2
    snapshot_block = (checkpoint_samples / snapshots_every if snapshots_every else 0.0) * n * 6 * 8
    memory = n * PARTICLE_STATE_BYTES + block + snapshot_block
    g, d = scene.driving.gravity, scene.grains.diameter
    speed = math.sqrt(2 * scene.run.initial_temperature / scene.mass)
    events = n * duration * (EVENTS_PER_GRAIN_SQRT_G_OVER_D * math.sqrt(g / d) + speed / d)
    return Estimate(f"{duration:g} s of N = {n} grains ({events:.2g} events)", disk, memory,
                    events / EVENTS_PER_CPU_SECOND)


def continuum_estimate(scene, duration: float, cells: int, checkpoint_interval: float,
                       snapshot_interval: float, step: float | None) -> Estimate:
    """Output and memory of a continuum run of ``duration`` s on ``cells`` cells; the CPU time of the
    fixed-step route (``step`` s; None for solve_ivp, whose cost depends on its step control)."""
    fs = scene.run.sample_rate
    state = 3 * cells + 1
    disk = duration * fs * 3 * 8 + duration / snapshot_interval * (3 * cells + 1) * 8 + 64 * 1024
    memory = 2 * max(1.0, checkpoint_interval * fs) * state * 8 + 200 * state * 8
    cpu = None if step is None else duration / step * (THETA_STEP_SECONDS + THETA_STEP_SECONDS_PER_CELL * cells)
    return Estimate(f"{duration:g} s of the continuum on {cells} cells", disk, memory, cpu)


def _fallocate():
    """libc's ``fallocate64(fd, mode, offset, len)`` (64-bit offsets on every ABI; else ``fallocate``), or None
    where there is neither (not Linux)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None
    function = getattr(libc, "fallocate64", None) or getattr(libc, "fallocate", None)
    if function is None:
        return None
    function.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_longlong, ctypes.c_longlong]
    function.restype = ctypes.c_int
    return function


_FALLOCATE = _fallocate()


def reserve_past_end(path: str | Path, nbytes: float) -> bool:
    """Allocate ``nbytes`` of disk past the end of the existing file ``path``, its size unchanged.

    Returns True when the space is the file's, False where the system or file system cannot
    preallocate (nothing reserved; the caller's room check is then all there is). Raises OSError
    (ENOSPC, EDQUOT, EFBIG, ...) when the space is not there.
    """
    if _FALLOCATE is None:
        return False
    fd = os.open(path, os.O_WRONLY)
    try:
        if _FALLOCATE(fd, FALLOC_FL_KEEP_SIZE, os.fstat(fd).st_size, max(int(nbytes), 1)) == 0:
            return True
        code = ctypes.get_errno()
    finally:
        os.close(fd)
    if code in _CANNOT_RESERVE:
        return False
    raise OSError(code, os.strerror(code))


def release_reserved(path: str | Path) -> None:
    """Give back the disk a reservation left past the end of ``path``: a truncation to its own size, which
    ext4, XFS, btrfs and tmpfs take as "drop the blocks past the end" (an NFS client may skip it; the
    reservation, at most one block's, then stays with the file)."""
    os.truncate(path, os.stat(path).st_size)
