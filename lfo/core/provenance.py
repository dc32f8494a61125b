"""Provenance stamps for result files: which code, which numba, which command, which machine.

Every script in ``benchmarks/`` and ``studies/`` that writes a result file stamps it here, so a
table can be traced to the commit and the machine that produced it and rerun with the same
command:

- :func:`stamp` — the record as a dict (JSON files: under a ``"provenance"`` key);
- :func:`markdown_stamp` — the same as a few markdown lines under the page's title;
- :func:`write_markdown` — writes a page with its stamp and keeps the hand-written reading that
  follows :data:`READING_MARKER` in the file it replaces;
- :func:`png_metadata` — for ``savefig(..., metadata=png_metadata())``; :func:`stamp_png` adds it to a
  PNG that a command wrote.

The commit is ``git rev-parse HEAD`` of the source tree this module runs from, followed by
``dirty`` when ``git status`` lists a changed or new file outside the result folders
(:data:`RESULT_FOLDERS`, which the scripts themselves write), and empty outside a git checkout.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

#: Root of the source tree (the folder that holds ``lfo/``; this module is ``lfo/core/provenance.py``).
REPOSITORY = Path(__file__).resolve().parents[2]
#: Folders the scripts write their results into: changes there do not make the tree dirty.
RESULT_FOLDERS = ("benchmarks/results", "studies/results")
#: A line in a result page after which the text is hand-written and kept when the page is rewritten.
READING_MARKER = "<!-- reading: written by hand, kept when the script rewrites this page -->"


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=REPOSITORY, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def commit() -> str:
    """``<sha>`` of HEAD, ``<sha> dirty`` if the tree differs from it, ``""`` outside git."""
    head = _git("rev-parse", "HEAD")
    if not head:
        return ""
    excluded = [f":(exclude){folder}" for folder in RESULT_FOLDERS]
    status = _git("status", "--porcelain", "--", ".", *excluded)
    return head.strip() + (" dirty" if status is None or status.strip() else "")


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what :mod:`platform` knows."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict:
    """Host, CPU model, logical cores, 1/5/15-minute load average, OS."""
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = []
    return {"host": platform.node(), "cpu": cpu_model(), "cores": os.cpu_count(), "load_average": load,
            "os": platform.platform()}


def load_text() -> str:
    """The 1/5/15-minute load average now, as text (for a benchmark's "after" line)."""
    return _load(machine()["load_average"])


def command() -> str:
    """The command line that runs this process, with OMP_NUM_THREADS when it is set."""
    argv = [Path(sys.executable).name, *sys.argv] if sys.argv and sys.argv[0] else [Path(sys.executable).name]
    threads = os.environ.get("OMP_NUM_THREADS")
    return (f"OMP_NUM_THREADS={threads} " if threads is not None else "") + shlex.join(argv)


def stamp() -> dict:
    """The provenance record of a result written now (UTC time, ISO 8601)."""
    return {"commit": commit(), "numba": numba.__version__, "numpy": np.__version__,
            "python": platform.python_version(), "command": command(), "machine": machine(),
            "time": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}


def _load(values) -> str:
    return "/".join(f"{x:g}" for x in values) or "unknown"


def _machine_text(m: dict) -> str:
    return f"{m['host']}, {m['cpu']}, {m['cores']} cores, load average {_load(m['load_average'])} (1/5/15 min)"


def markdown_stamp(record: dict | None = None) -> str:
    """The stamp as markdown lines (commit, versions, command, machine), ending in a blank line."""
    r = record or stamp()
    return (f"Commit: `{r['commit'] or 'unknown'}` · numba {r['numba']} · numpy {r['numpy']} · "
            f"python {r['python']} · {r['time']}  \n"
            f"Command: `{r['command']}`  \n"
            f"Machine: {_machine_text(r['machine'])}\n\n")


def png_metadata(record: dict | None = None) -> dict:
    """PNG text chunks: the stamp as one ``Description`` line, and the software versions."""
    r = record or stamp()
    return {"Description": f"commit {r['commit'] or 'unknown'}; command: {r['command']}; "
                           f"machine: {_machine_text(r['machine'])}; {r['time']}",
            "Software": f"granular-lfo, numba {r['numba']}, numpy {r['numpy']}, python {r['python']}"}


def stamp_png(path: str | Path, record: dict | None = None) -> Path:
    """Add the stamp's text chunks to a PNG that another program wrote (pixels unchanged)."""
    import matplotlib.image as mpimg

    path = Path(path)
    part = path.with_name(path.name + ".part.png")
    mpimg.imsave(part, mpimg.imread(path), metadata=png_metadata(record))
    part.replace(path)
    return path


def write_markdown(path: str | Path, title: str, body: str, record: dict | None = None) -> Path:
    """Write ``# title``, the stamp and ``body`` to ``path``; keep the old file's text from
    :data:`READING_MARKER` on (the hand-written reading of the table). Returns the path."""
    path = Path(path)
    kept = ""
    if path.exists():
        old = path.read_text()
        if READING_MARKER in old:
            kept = "\n" + old[old.index(READING_MARKER):]
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    part.write_text(f"# {title}\n\n{markdown_stamp(record)}{body.rstrip()}\n{kept}")
    part.replace(path)                    # a reader never sees a half-written page
    return path
