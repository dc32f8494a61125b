"""numba's on-disk cache in a directory named after a hash of the package's own sources.

numba checks a cached kernel against the modification time and size of the file that
defines it only, not of the files whose functions it inlines (contact rules, predictors,
index constants): after an edit there, numba would load the kernel compiled from the old
code. Keyed on every source file of the packages instead, a changed tree never finds the
old tree's kernels: it compiles into a directory of its own.

:func:`use_source_keyed_cache` runs when any of the packages is imported (each package's
``__init__`` imports this module first, before a ``cache=True`` function is compiled). It
sets ``NUMBA_CACHE_DIR`` to ``<base>/<key>``, with ``<base>`` the user's ``NUMBA_CACHE_DIR``
or else ``$XDG_CACHE_HOME/granular-lfo/numba`` (``~/.cache/granular-lfo/numba``), in the
environment (child processes inherit it, and numba reads it when first imported) and, when
numba is imported already, in ``numba.config`` (numba reads ``config.CACHE_DIR`` when it
creates a function's cache, at decoration). A directory whose name is the key already
(a child process's inherited setting) is kept as it is.

Directories of older trees are left in place (another worktree may still use them); delete
``<base>`` to reclaim the space.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

#: the packages whose sources the key covers: every package of the distribution
PACKAGES = ("lfo", "particles", "hydro", "linear_stability")
#: the distribution's name, the default base's folder
DIST_NAME = "granular-lfo"
#: the length of the key (hex digits of the SHA-1)
KEY_LENGTH = 16


def source_root() -> Path:
    """The folder that holds the packages (the repository, or site-packages): this module is
    ``lfo/core/jit_cache.py`` below it."""
    return Path(__file__).resolve().parents[2]


def source_files(root: Path | str) -> list[str]:
    """The ``.py`` files of the packages below ``root``, relative to it (``/``-separated),
    sorted; ``__pycache__`` left out."""
    root = os.fspath(root)
    files = []
    for package in PACKAGES:
        for folder, subfolders, names in os.walk(os.path.join(root, package)):
            subfolders[:] = [d for d in subfolders if d != "__pycache__"]
            rel = os.path.relpath(folder, root).replace(os.sep, "/")
            files.extend(f"{rel}/{name}" for name in names if name.endswith(".py"))
    return sorted(files)


def source_key(root: Path | str) -> str:
    """Hex SHA-1 prefix of the relative paths and bytes of :func:`source_files` (os calls
    rather than pathlib: about 2 ms for 80 files)."""
    root = os.fspath(root)
    digest = hashlib.sha1()
    for rel in source_files(root):
        digest.update(rel.encode())
        digest.update(b"\0")
        fd = os.open(os.path.join(root, rel), os.O_RDONLY)
        try:
            digest.update(os.read(fd, os.fstat(fd).st_size))
        finally:
            os.close(fd)
        digest.update(b"\0")
    return digest.hexdigest()[:KEY_LENGTH]


def default_base() -> Path:
    """``$XDG_CACHE_HOME/granular-lfo/numba``, ``~/.cache/granular-lfo/numba`` without it."""
    cache_home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(cache_home) / DIST_NAME / "numba"


def keyed_cache_dir(current: str, key: str) -> str:
    """The cache directory for sources with ``key`` given the current ``NUMBA_CACHE_DIR``
    (empty: unset): ``<current or default base>/<key>``, or ``current`` if it is keyed already."""
    if current and Path(current).name == key:
        return current
    return str(Path(current) / key) if current else str(default_base() / key)


def use_source_keyed_cache() -> str:
    """Point numba's cache at the directory of this source tree's key; returns it."""
    cache_dir = keyed_cache_dir(os.environ.get("NUMBA_CACHE_DIR", ""), source_key(source_root()))
    os.environ["NUMBA_CACHE_DIR"] = cache_dir
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.reload_config()     # sees the changed environment and re-reads it
        config.CACHE_DIR = cache_dir
    return cache_dir


CACHE_DIR = use_source_keyed_cache()
