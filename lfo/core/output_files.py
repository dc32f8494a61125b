"""Output files that are ours alone: path checks, the run's lock, output folders.

- :func:`check_output_path`: an output is a regular file or a new one in an existing,
  writable folder — never a device, a FIFO, a socket or a folder. Called before any work.
- :class:`RunLock`: an exclusive ``fcntl.flock`` on a run's ``.part`` file for the lifetime
  of the run that writes it. ``--force`` and ``--resume`` take the lock before they touch
  the file, so a second process never truncates or appends to a run that a live process is
  writing; the lock goes with the process (also on ``kill -9``).
- :func:`ensure_folder`: a folder for run files, created if missing; one error line if not.

Every failure is a :class:`~lfo.core.errors.RunFileError` (one line, exit code 2).
"""

from __future__ import annotations

import fcntl
import os
import stat
from pathlib import Path

from lfo.core.errors import RunFileError

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"))


def file_kind(path: str | Path) -> str | None:
    """None for a regular file or a missing path; else what ``path`` is ("a folder", "a FIFO", ...)."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        return f"unreachable ({exc.strerror})"
    if stat.S_ISREG(mode):
        return None
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def check_output_path(*paths: str | Path, option: str = "--out") -> None:
    """RunFileError unless every path is a regular file or new, in an existing writable folder."""
    for path in map(Path, paths):
        kind = file_kind(path)
        if kind is not None:
            raise RunFileError(f"{option} {str(path)!r} is {kind}; allowed: a regular file path or a new one")
        folder = path.parent
        if not folder.is_dir():
            raise RunFileError(f"{option} {str(path)!r}: folder {str(folder)!r} does not exist")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise RunFileError(f"{option} {str(path)!r}: folder {str(folder)!r} is not writable")


def ensure_folder(path: str | Path, option: str = "--out") -> Path:
    """The folder ``path`` (created with its parents if missing), writable; RunFileError otherwise."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise RunFileError(f"{option} {str(path)!r} is {file_kind(path) or 'a file'}; allowed: a folder") from None
    except OSError as exc:
        raise RunFileError(f"{option} {str(path)!r}: cannot create the folder ({exc.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise RunFileError(f"{option} {str(path)!r}: the folder is not writable")
    return path


class RunLock:
    """An exclusive, non-blocking ``flock`` on ``path`` held until :meth:`release`.

    ``create=True`` makes an empty file if there is none (a new run's ``.part``); the file
    is never truncated here. The lock follows the inode, so it still holds after the file
    is renamed into place (write-then-rename).
    """

    def __init__(self, path: str | Path, create: bool = False):
        self.path = Path(path)
        flags = os.O_RDWR | (os.O_CREAT if create else 0)
        try:
            self.fd = os.open(self.path, flags | getattr(os, "O_CLOEXEC", 0), 0o644)
        except FileNotFoundError:
            raise RunFileError(f"no run at {str(self.path)!r}") from None
        except OSError as exc:
            raise RunFileError(f"cannot open {str(self.path)!r} for writing ({exc.strerror})") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(self.fd)
            self.fd = None
            raise RunFileError(f"{str(self.path)!r} is being written by another live process; nothing was "
                               "changed (wait for that run to end, or stop it first)") from None

    def sync(self) -> None:
        """fsync the locked file (before it is renamed into place)."""
        if self.fd is not None:
            os.fsync(self.fd)

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)           # closing the descriptor drops the flock
            self.fd = None
