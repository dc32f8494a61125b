"""The text log beside a run file, as LAMMPS writes ``log.lammps``: ``RUN.h5`` -> ``RUN.log``.

A header (the command, the package and library versions, the host, the scene as TOML) and
then one "thermo" line per simulated second, written and flushed as the run goes, so that
``tail -f RUN.log`` follows it. A resumed run appends a new header saying where it resumed;
a new run (also ``--force``) starts the file afresh. Columns (SI):

    t_s            simulated time of the sample (s)
    KE_J           kinetic energy, translational plus rotational, at that sample (J)
    z_cm_m         centre-of-mass height at that sample (m)
    collisions     collisions (pair, wall, plate, lid) since the run started
    events_per_s   events per CPU second of this process so far

The values are the run file's samples at t = 0, 1, 2, ... s (the first sample at or after each
whole second), so the log and ``timeseries/`` agree exactly.
"""

from __future__ import annotations

import platform
import shlex
import socket
import sys
from pathlib import Path

import numpy as np

from lfo import __version__
from lfo.core.runfile import final_path
from lfo.core.sampling import first_sample_after

#: Thermo columns: (name, width, format).
COLUMNS = (("t_s", 10, ".3f"), ("KE_J", 13, ".6e"), ("z_cm_m", 13, ".6e"), ("collisions", 12, "d"),
           ("events_per_s", 13, ".4g"))
#: Run-file series whose sum is the ``collisions`` column.
COLLISION_SERIES = ("collisions_pair", "collisions_wall", "collisions_plate", "collisions_lid")


def log_path(run_path) -> Path:
    """``RUN.log`` beside the run file ``RUN.h5`` (or ``RUN.h5.part``)."""
    return final_path(run_path).with_suffix(".log")


def command_line() -> str:
    """This process's command line, as it could be typed again."""
    return shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv and sys.argv[0] else "python"


def versions() -> str:
    """granular-lfo, Python, numpy and numba versions, and the host."""
    import numba

    return (f"granular-lfo {__version__}, Python {platform.python_version()}, numpy {np.__version__}, "
            f"numba {numba.__version__}, host {socket.gethostname()}")


class RunLog:
    """Thermo lines of a particle run (see the module docstring)."""

    def __init__(self, run_path, scene, fs: float, resumed_at: float | None = None):
        self.path = log_path(run_path)
        self.fs = float(fs)
        self._next_second = 0 if resumed_at is None else _first_second_at_or_after(resumed_at, self.fs)
        self._file = open(self.path, "a" if resumed_at is not None else "w", encoding="utf-8")
        head = [f"# {command_line()}", f"# {versions()}"]
        if resumed_at is None:
            head += [f"# run file {final_path(run_path)}, fs = {self.fs:g} Hz; scene:"]
            head += [f"#   {line}" if line else "#" for line in scene.to_toml().splitlines()]
        else:
            head += [f"# resumed {final_path(run_path)} at t = {resumed_at:.6g} s (from its last checkpoint)"]
        head.append("# " + " ".join(f"{name:>{width}}" for name, width, _ in COLUMNS)[2:])
        self._write(head)

    def block(self, first_sample: int, series: dict, events_per_s: float) -> None:
        """Thermo lines for the whole seconds whose sample lies in this block of run-file samples
        (``series`` as appended to ``timeseries/``, starting at sample ``first_sample``)."""
        if not series:
            return
        n = len(series["z_cm"])
        lines = []
        while True:
            k = first_sample_after(self._next_second, self.fs) - first_sample
            if k >= n:
                break
            collisions = int(round(sum(float(series[name][k]) for name in COLLISION_SERIES)))
            values = ((first_sample + k) / self.fs, float(series["kinetic_energy"][k]),
                      float(series["z_cm"][k]), collisions, float(events_per_s))
            lines.append(" ".join(f"{v:>{w}{fmt}}" for v, (_, w, fmt) in zip(values, COLUMNS)))
            self._next_second += 1
        self._write(lines)

    def note(self, text: str) -> None:
        """A comment line (how the run ended)."""
        self._write([f"# {text}"])

    def close(self) -> None:
        self._file.close()

    def _write(self, lines) -> None:
        if lines:
            self._file.write("\n".join(lines) + "\n")
            self._file.flush()


def _first_second_at_or_after(t: float, fs: float) -> int:
    """The first whole second whose sample (first_sample_after) is at or after time t."""
    k = max(0, int(np.floor(t)))
    while first_sample_after(k, fs) < first_sample_after(t, fs):
        k += 1
    return k


def read_thermo(path) -> np.ndarray:
    """The thermo lines of a log as an array (rows, len(COLUMNS)); comment lines skipped."""
    rows = [line.split() for line in Path(path).read_text(encoding="utf-8").splitlines()
            if line.strip() and not line.startswith("#")]
    return np.array(rows, dtype=float).reshape(-1, len(COLUMNS))
