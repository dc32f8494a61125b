"""Reading z_CM(t) for the analysis: run files, or an experiment's text/CSV/NPY export.

* Run files (``.h5``, ``.hdf5``, also an in-progress ``.h5.part``): the time series
  ``z_cm`` (m), its sample rate, the scene (and so f0) and the route. The simulations
  record from t = 0; the first ``scene.run.transient`` seconds are discarded (the scene's
  definition of that field) — or a continuum run's own ``transient_s`` (hydro.simulate) — unless
  ``transient`` is given.
* Text and CSV (``.txt``, ``.dat``, ``.csv``, anything else): columns of numbers separated by
  commas or white space, ``#`` comments, optionally one header line of column names;
  heights in metres. ``column`` picks a column by index (from 0) or header name; it is
  required when there is more than one column. ``fs`` (Hz) is required.
* NumPy ``.npy``: a 1-D array, or 2-D with samples along axis 0 and ``column`` an index.

Several files are several acquisitions of one experiment: they must share fs and f0, and
each is given once. Every input is checked before it is used: a path must be a regular file
(not a folder or a FIFO), ``fs`` and ``f0`` finite and within (0, :data:`MAX_RATE`] Hz, and
z_CM finite with |z_CM| <= :data:`MAX_HEIGHT` m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo.core.errors import AnalysisError
from lfo.core.sampling import first_sample_after

RUN_SUFFIXES = (".h5", ".hdf5", ".part")
#: Largest sample rate or drive frequency (Hz) accepted.
MAX_RATE = 1e9
#: Largest |z_CM| (m) accepted: heights of a laboratory column, far below where the spectra overflow.
MAX_HEIGHT = 1e3


def _check_rate(name: str, value: float | None) -> None:
    if value is not None and not (math.isfinite(value) and 0 < value <= MAX_RATE):
        raise AnalysisError(f"--{name} {value!r} Hz is not allowed; allowed: positive (> 0) and <= {MAX_RATE:g} Hz")


def _check_inputs(paths) -> list[Path]:
    """The paths, each an existing regular file given once (AnalysisError naming the first that is not)."""
    import os

    from lfo.core.output_files import file_kind

    seen = {}
    out = []
    for p in map(Path, paths):
        if not p.exists() and not (p.suffix == ".h5" and Path(str(p) + ".part").exists()):
            raise AnalysisError(f"{p}: no such file")
        real = p if p.exists() else Path(str(p) + ".part")
        kind = file_kind(real)
        if kind is not None:
            raise AnalysisError(f"{p} is {kind}; allowed: a run file or a text/CSV/NPY file")
        key = os.path.realpath(real)
        if key in seen:
            raise AnalysisError(f"{p} is given twice (also as {seen[key]}); give each acquisition once")
        seen[key] = p
        out.append(p)
    return out


def _check_signal(name: str, z: np.ndarray) -> None:
    bad = ~np.isfinite(z)
    if bad.any():
        i = int(np.argmax(bad))
        raise AnalysisError(f"{name}: z_CM sample {i} is {z[i]}; allowed: finite heights in m")
    top = float(np.max(np.abs(z), initial=0.0))
    if top > MAX_HEIGHT:
        raise AnalysisError(f"{name}: z_CM reaches {top:.4g} m; allowed: |z_CM| <= {MAX_HEIGHT:g} m "
                            "(heights in metres)")


@dataclass
class Acquisitions:
    """Signals ready for lfo.analysis.pipeline.analyze: z_CM (m) per file, fs and f0 (Hz)."""

    signals: list[np.ndarray]
    names: list[str]
    fs: float
    f0: float | None
    scene: object | None
    route: str


def read_acquisitions(paths, fs: float | None = None, f0: float | None = None,
                      column: str | None = None, transient: float | None = None) -> Acquisitions:
    """Read every file; fs / f0 given here override nothing: they must agree with run files.

    ``transient`` (s) is cut from the start of run files (default: their scene's
    run.transient); text/CSV/NPY files are used whole.
    """
    if transient is not None and not (math.isfinite(transient) and transient >= 0):
        raise AnalysisError(f"transient = {transient} s: must be a number of seconds >= 0")
    if not paths:
        raise AnalysisError("no input file given")
    _check_rate("fs", fs)
    _check_rate("f0", f0)
    signals, names, rates, drives, scenes, routes = [], [], [], [], [], []
    for p in _check_inputs(paths):
        if p.suffix.lower() in RUN_SUFFIXES:
            z, rate, scene, route = _read_run_file(p, transient)
            _agree(p, "fs", fs, rate)
            _agree(p, "f0", f0, scene.driving.frequency)
            drive = scene.driving.frequency
        else:
            z = _read_npy(p, column) if p.suffix.lower() == ".npy" else _read_text(p, column)
            if fs is None:
                raise AnalysisError(f"{p}: the sample rate is unknown; give it with --fs (Hz)")
            rate, drive, scene, route = fs, f0, None, "signal"
        _check_signal(str(p), z)
        signals.append(z)
        names.append(str(p))
        rates.append(rate)
        drives.append(drive)
        scenes.append(scene)
        routes.append(route)
    for what, values in (("sample rate fs", rates), ("drive frequency f0", drives)):
        known = [(n, v) for n, v in zip(names, values) if v is not None]
        if any(not math.isclose(v, known[0][1], rel_tol=1e-9) for _, v in known):
            listing = ", ".join(f"{n}: {v:g} Hz" for n, v in known)
            raise AnalysisError(f"the acquisitions differ in {what} ({listing}); analyse them separately")
    scene = _common_scene(names, scenes)
    drive = next((d for d in drives if d is not None), f0)
    route = routes[0] if len(set(routes)) == 1 else "mixed"
    return Acquisitions(signals, names, rates[0], drive, scene, route)


def mean_height_above_plate(run, transient: float) -> float:
    """⟨z_CM − ⟨z_plate⟩⟩ (m) after ``transient`` s: the centre of mass above the plate's mean position."""
    keep = slice(first_sample_after(transient, run.fs), None)
    z = run.timeseries("z_cm")[keep]
    plate = run.timeseries("plate_z")[keep]
    return float(np.mean(z) - np.mean(plate))


def _agree(path: Path, name: str, given: float | None, stored: float) -> None:
    if given is not None and not math.isclose(given, stored, rel_tol=1e-9):
        raise AnalysisError(f"{path}: --{name} {given:g} Hz contradicts the run file's {name} = {stored:g} Hz")


def _read_run_file(path: Path, transient: float | None):
    from lfo.core.runfile import RunFile  # h5py only when run files are read

    with RunFile(path) as rf:
        z, fs, scene, route = rf.timeseries("z_cm"), rf.fs, rf.scene, rf.route
        own = rf.provenance.get("transient_s")      # a continuum run's own start-up transient
    cut = (scene.run.transient if own is None else float(own)) if transient is None else transient
    skip = first_sample_after(cut, fs)
    if skip >= len(z):
        source = "--transient" if transient is not None else "the run's transient_s" if own is not None else "scene run.transient"
        raise AnalysisError(f"{path} holds {len(z) / fs:.4g} s of z_cm, all within the transient of {cut:g} s "
                            f"that is discarded ({source}); run longer than {cut:g} s or give --transient")
    return np.asarray(z[skip:], dtype=float), fs, scene, route


def _physical(scene) -> dict:
    """The scene without its [run] table (seed, duration, sampling) and its [continuum] model."""
    d = scene.to_dict()
    d.pop("run", None)
    d.pop("continuum", None)
    return d


def _common_scene(names, scenes):
    """The scene shared by all run files (seeds and run lengths may differ), or None."""
    known = [(n, s) for n, s in zip(names, scenes) if s is not None]
    if not known:
        return None
    first_name, first = known[0]
    for name, s in known[1:]:
        if _physical(s) != _physical(first):
            raise AnalysisError(f"{name} and {first_name} hold different scenes; acquisitions of one "
                                "analysis must come from one scene (only [run] may differ)")
    return first


def _read_npy(path: Path, column: str | None) -> np.ndarray:
    try:
        data = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise AnalysisError(f"{path}: no such file") from None
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path}: not a readable .npy file ({exc})") from None
    if data.ndim == 1:
        if column not in (None, "0"):
            raise AnalysisError(f"{path} holds one column; --column {column} does not exist")
        return _as_float(path, data)
    if data.ndim != 2:
        raise AnalysisError(f"{path} holds an array of shape {data.shape}; expected 1-D or 2-D (samples, columns)")
    return _as_float(path, data[:, _column_index(path, column, data.shape[1], None)])


def _read_text(path: Path, column: str | None) -> np.ndarray:
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise AnalysisError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise AnalysisError(f"{path}: cannot be read as text ({exc})") from None
    lines = [ln.split("#", 1)[0].strip() for ln in text.splitlines()]
    numbered = [(i + 1, ln) for i, ln in enumerate(lines) if ln]
    if not numbered:
        raise AnalysisError(f"{path}: holds no data")
    delimiter = "," if "," in numbered[0][1] else None
    header = None
    if not _is_numeric_row(numbered[0][1], delimiter):
        header = [h.strip() for h in numbered[0][1].split(delimiter)]
        numbered = numbered[1:]
    width = len(header) if header else len(numbered[0][1].split(delimiter)) if numbered else 0
    if not numbered:
        raise AnalysisError(f"{path}: holds a header but no data")
    col = _column_index(path, column, width, header)
    rows = [ln.split(delimiter) for _, ln in numbered]
    if all(len(r) == width for r in rows):
        try:
            return np.array([r[col] for r in rows], dtype=float)
        except ValueError:
            pass  # find and name the offending line below
    for (lineno, _), fields in zip(numbered, rows):
        if len(fields) != width:
            raise AnalysisError(f"{path}:{lineno}: {len(fields)} columns where the file has {width}")
        try:
            float(fields[col])
        except ValueError:
            raise AnalysisError(f"{path}:{lineno}: {fields[col].strip()!r} is not a number") from None
    raise AssertionError("unreachable: every field parsed")


def _is_numeric_row(line: str, delimiter) -> bool:
    try:
        [float(x) for x in line.split(delimiter)]
    except ValueError:
        return False
    return True


def _column_index(path: Path, column: str | None, width: int, header: list[str] | None) -> int:
    if column is None:
        if width == 1:
            return 0
        names = f" ({', '.join(header)})" if header else ""
        raise AnalysisError(f"{path} has {width} columns{names}; choose z_CM with --column (index from 0 or name)")
    if header and column in header:
        return header.index(column)
    try:
        index = int(column)
    except ValueError:
        known = f"; names: {', '.join(header)}" if header else "; the file has no header, give an index"
        raise AnalysisError(f"{path}: no column named {column!r}{known}") from None
    if not 0 <= index < width:
        raise AnalysisError(f"{path}: --column {index} out of range; the file has columns 0..{width - 1}")
    return index


def _as_float(path: Path, data: np.ndarray) -> np.ndarray:
    if data.dtype.kind not in "iuf":
        raise AnalysisError(f"{path}: holds {data.dtype} data; z_CM must be numbers (m)")
    return data.astype(float)
