"""z_CM from front-view frames, as the experiment measures it (paper §II, Figs. 3 and 4).

For each frame, in the region of interest (ROI):

1. the pixels brighter than a threshold are grain (``invert``: darker; ``auto``: Otsu's
   threshold of the ROI histogram of up to 16 frames spread over the first chunk), and the density profile is the grain
   fraction of each row, ρ_r = (grain pixels in row r) / (ROI width): the horizontal average
   of the black-and-white image (paper Fig. 3b);
2. the plate's top surface e (in rows from the frame's top edge, sub-pixel): scanning up from
   the ROI's bottom row, the first row where ρ falls below 1/2, interpolated linearly between
   that row and the one below. ``plate="auto"`` fits the drive to these edges by least squares
   at the known f0, e(t) = C + A sin(2π f0 t) + B cos(2π f0 t), dropping frames more than
   4 robust standard deviations (and 1 px) off the fit, where grains stacked on the plate
   hide its edge; a row number instead fixes e = ROW (a camera moving with the plate);
3. z_CM = Σ z_r w_r / Σ w_r over the rows whose bottom edge lies at least PLATE_MARGIN_PX
   above the fitted plate, with z_r = (C − r − 1/2) s the row centre's height above the
   plate's mean position and s the scale (m/px); w_r = ρ_r, the paper's method, or with
   ``unstack`` = κ the line-of-sight estimate λ_r = −ln(1 − ρ_r/κ) (:func:`row_weights`).

The image profile cannot tell one grain from grains stacked along the line of sight, so
dense rows are under-weighted (the paper: z_CM over-predicted; where the dense part floats
over a gas, as in the default scene, the under-weighted plug pulls the image z_CM towards
the gas on both sides and the near-plate gas's response at f0 shows stronger); the
frequencies are kept (paper Fig. 4). ``unstack`` undoes the stacking for grains placed at
random along the line of sight.

The result is a run file like any other route's (route "camera"): ``timeseries/`` z_cm and
plate_z (the fitted plate, m) at fs = the camera's frame rate, ``plate_z_detected`` (the
per-frame edge, NaN where none was found) and ``grain_pixels_total``; ``snapshots/`` the
per-frame profile ``grain_pixels`` (uint16, one row per ROI row) at every frame; ``stats/``
the scale, the frame size, ROI, threshold, the plate fit (amplitude, phase φ of plate_z = a sin(2π f0 t + φ),
mean row, frames used, rms residual) and the time-averaged profile ``profile_z`` (m),
``profile_density`` (each row averaged over the frames in which it lies above the plate).
Its scene is the experiment's (or the default) with run.sample_rate = fps,
run.duration = frames / fps, run.transient = 0 and driving.frequency = f0.

Two passes, memory bounded. (1) The frames are read in chunks; each chunk's per-row counts
and plate edges are computed at once (one compiled loop over the chunk) and stored in the
run file's ``.part`` as snapshots ``grain_pixels`` and ``plate_edge_row`` (frame rows), BLOCK
frames at a time, each block followed by a checkpoint (frames read, the threshold, the frame
size). (2) Once every frame is read, the plate is fitted to the stored edges and z_CM is
computed from the stored counts, block by block. Ctrl-C or a full disk leaves the ``.part``
with every finished block; :func:`resume` (``lfo camera --resume cam.h5``) checks that the
input is unchanged (size and modification time), reads on from the first frame after the last
checkpoint, and gives the run file of an uninterrupted read. Any other error (bad input, a
frame without contrast, ...) removes the ``.part``. :func:`reweigh` runs pass (2) alone on the
stored counts of a finished read with other row weights (the paper's and the line-of-sight
reading of one movie from one decoding).
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numba as nb
import numpy as np

from lfo.camera.read import DEFAULT_CHUNK, CameraInputError, open_frames
from lfo.core.errors import UserError

PLATE_MARGIN_PX = 1.0
FIT_OUTLIER_SIGMAS = 4.0
LFO_MAX_FRACTION_OF_F0 = 0.9   # as lfo.analysis.pipeline: an LFO is below 0.9 f0, its period above 1 / (0.9 f0)
BLOCK = 2048                   # frames per stored block: at most this many are read again after an interruption
OPTIONS_ATTR = "camera_options"  # provenance attribute: the input and options, JSON (what resume reads)
SNAPSHOT_FIELDS = ("grain_pixels", "plate_edge_row")    # what the first pass stores per frame


@dataclass
class Roi:
    """Columns x0:x1 and rows z0:z1 of the frame (rows from the top, half-open, Python slices)."""

    x0: int
    x1: int
    z0: int
    z1: int

    @classmethod
    def parse(cls, text: str | None, shape: tuple[int, int]) -> Roi:
        rows, cols = shape
        if text is None:
            return cls(0, cols, 0, rows)
        try:
            xs, zs = text.split(",")
            bounds = [_bound(part, full) for part, full in ((xs, cols), (zs, rows))]
        except ValueError:
            raise UserError(f"--roi {text!r}; allowed: x0:x1,z0:z1 in pixels (columns, rows from the "
                            "top; empty = to the edge)") from None
        (x0, x1), (z0, z1) = bounds
        if not (0 <= x0 < x1 <= cols and 0 <= z0 < z1 <= rows):
            raise UserError(f"--roi {text!r} lies outside the {cols} x {rows} px frame; allowed: "
                            f"0 <= x0 < x1 <= {cols}, 0 <= z0 < z1 <= {rows}")
        return cls(x0, x1, z0, z1)

    @property
    def width(self) -> int:
        return self.x1 - self.x0


def _bound(part: str, full: int) -> tuple[int, int]:
    lo, hi = part.split(":")
    return (int(lo) if lo.strip() else 0), (int(hi) if hi.strip() else full)


@dataclass
class PlateFit:
    """e(t) = mean_row + A sin(ω0 t) + B cos(ω0 t) in rows; plate_z = amplitude sin(ω0 t + phase) in m."""

    mean_row: float
    a: float
    b: float
    omega0: float
    m_per_px: float
    frames_used: int
    rms_px: float
    fitted: bool = True

    def rows(self, t) -> np.ndarray:
        return self.mean_row + self.a * np.sin(self.omega0 * t) + self.b * np.cos(self.omega0 * t)

    def height(self, t) -> np.ndarray:
        """plate_z(t) (m) above its mean position."""
        return (self.mean_row - self.rows(t)) * self.m_per_px

    @property
    def amplitude(self) -> float:
        return math.hypot(self.a, self.b) * self.m_per_px

    @property
    def phase(self) -> float:
        return math.atan2(-self.b, -self.a)


@dataclass
class CameraResult:
    path: Path
    frames: int
    seconds: float                 # wall clock of reading and profiling
    threshold: float
    plate: PlateFit
    roi: Roi
    z: np.ndarray = field(repr=False)            # m, ROI rows
    density: np.ndarray = field(repr=False)      # time-averaged profile
    frames_read: int = 0           # frames read in this call (fewer than ``frames`` when resumed)

    @property
    def fps(self) -> float:
        """Frames read and profiled per second of wall clock, in this call."""
        return self.frames_read / self.seconds


@nb.njit(cache=True)
def _row_counts(frames, threshold, invert, counts, lo, hi):
    """counts[k, r] = pixels of row r of frame k beyond threshold; lo, hi = each frame's extremes."""
    k_n, rows, cols = frames.shape
    for k in range(k_n):
        mn = frames[k, 0, 0]
        mx = mn
        for r in range(rows):
            n = 0
            for c in range(cols):
                v = frames[k, r, c]
                if v < mn:
                    mn = v
                if v > mx:
                    mx = v
                if invert:
                    n += v < threshold
                else:
                    n += v > threshold
            counts[k, r] = n
        lo[k] = mn
        hi[k] = mx


@nb.njit(cache=True)
def _plate_edges(counts, width, out):
    """The plate's top edge in ROI rows (module docstring, step 2), NaN where the bottom row is not plate."""
    k_n, rows = counts.shape
    half = 0.5 * width
    for k in range(k_n):
        if counts[k, rows - 1] < half:
            out[k] = np.nan
            continue
        r = rows - 1
        while r >= 0 and counts[k, r] >= half:
            r -= 1
        if r < 0:
            out[k] = np.nan
            continue
        below, here = counts[k, r + 1] / width, counts[k, r] / width
        out[k] = r + 0.5 + (0.5 - here) / (below - here)


def otsu_threshold(values: np.ndarray) -> float:
    """Otsu's threshold of integer grey values: the level that maximises the between-class variance
    (the middle of the empty grey levels where that maximum is flat, so that an inverted image gets the
    mirrored level)."""
    hist = np.bincount(values.ravel()).astype(float)
    levels = np.arange(hist.size)
    w0 = np.cumsum(hist)
    m0 = np.cumsum(hist * levels)
    total, mean_all = w0[-1], m0[-1]
    w1 = total - w0
    with np.errstate(invalid="ignore", divide="ignore"):
        between = (mean_all * w0 / total - m0) ** 2 / (w0 * w1)
    between[~np.isfinite(between)] = -1.0
    first = int(np.argmax(between))
    last = first
    while last + 1 < between.size and between[last + 1] >= between[first] * (1 - 1e-12):
        last += 1        # between occupied levels the variance is flat: take the middle of that gap
    return 0.5 * (first + last) + 0.5   # grain: value > threshold


def fit_plate(t: np.ndarray, edges: np.ndarray, f0: float, m_per_px: float) -> PlateFit:
    """Least-squares fit of e(t) = C + A sin(ω0 t) + B cos(ω0 t) to the finite edges, outliers dropped."""
    omega = 2 * math.pi * f0
    good = np.isfinite(edges)
    if good.sum() < 3 or np.ptp(t[good]) < 1.0 / f0:
        raise UserError(f"the plate edge was found in {int(good.sum())} frames, less than one drive period; "
                        "give --plate ROW, or a ROI that reaches down to the plate")
    design = np.column_stack([np.ones_like(t), np.sin(omega * t), np.cos(omega * t)])
    keep = good.copy()
    for _ in range(20):
        coef, *_ = np.linalg.lstsq(design[keep], edges[keep], rcond=None)
        resid = edges - design @ coef
        spread = 1.4826 * np.median(np.abs(resid[keep] - np.median(resid[keep])))
        new = good & (np.abs(resid) <= max(FIT_OUTLIER_SIGMAS * spread, 1.0))
        if np.array_equal(new, keep):
            break
        keep = new
    rms = float(np.sqrt(np.mean(resid[keep] ** 2)))
    return PlateFit(float(coef[0]), float(coef[1]), float(coef[2]), omega, m_per_px, int(keep.sum()), rms)


@nb.njit(cache=True)
def _moments(counts, n_above, offset, weight, mass, moment, dens_sum, dens_n):
    """Over the rows r < n_above[k] of each frame k: mass[k] = Σ counts[k, r], moment[k] = Σ w_r (offset − r)
    with w_r = weight[counts[k, r]]; dens_sum[r] += counts[k, r] and dens_n[r] += 1 (the time-averaged profile)."""
    k_n = counts.shape[0]
    for k in range(k_n):
        m0 = 0.0
        w0 = 0.0
        m1 = 0.0
        for r in range(n_above[k]):
            c = counts[k, r]
            w = weight[c]
            m0 += c
            w0 += w
            m1 += w * (offset - r)
            dens_sum[r] += c
            dens_n[r] += 1
        mass[k] = m0
        moment[k] = m1 / w0 if w0 > 0 else np.nan


def row_weights(width: int, unstack: float | None) -> np.ndarray:
    """The weight of a row with c = 0..width grain pixels in z_CM (module docstring, step 3).

    Without ``unstack``: c, the paper's horizontal average. With it, the line-of-sight correction
    for grains stacked in depth: if grains lie at random along the line of sight (a Boolean model of
    discs), a pixel of row r shows background with probability exp(−λ_r), λ_r the mean number of
    grains its line of sight crosses, which is proportional to the grains' density at that height
    (convolved with the symmetric chord of one grain, so the centre of mass is kept). With κ =
    ``unstack`` the fraction of one lone grain's disc that reads as grain (shading leaves its dark
    limb below the threshold), the covered fraction of the row is c / (κ W), and
    λ_r = −ln(1 − min(c / (κ W), 1 − 1/(2W))) (a fully covered row counts as one uncovered half-pixel).
    """
    c = np.arange(width + 1, dtype=np.float64)
    if unstack is None:
        return c
    return -np.log1p(-np.minimum(c / (unstack * width), 1.0 - 0.5 / width))


def z_cm_of(counts: np.ndarray, first_row: int, plate_rows: np.ndarray, mean_row: float, m_per_px: float,
            dens_sum: np.ndarray, dens_n: np.ndarray, weight: np.ndarray):
    """z_CM (m) of each frame's profile above its plate (module docstring, step 3), rows weighted by
    ``weight`` (:func:`row_weights`), and the grain pixels summed there; the rows above the plate are
    added to the profile sums ``dens_sum``, ``dens_n``."""
    n_above = np.clip(np.floor(plate_rows - PLATE_MARGIN_PX).astype(np.int64) - first_row, 0, counts.shape[1])
    mass, moment = np.empty(len(counts)), np.empty(len(counts))
    _moments(counts, n_above, mean_row - first_row - 0.5, weight, mass, moment, dens_sum, dens_n)
    return moment * m_per_px, mass


def measure(source, out, fps: float | None, mm_per_px: float, roi: str | None = None,
            threshold: str | float = "auto", invert: bool = False, plate: str | int = "auto",
            f0: float | None = None, scene=None, overwrite: bool = False, progress: bool = True,
            chunk: int | None = None, unstack: float | None = None) -> CameraResult:
    """Read ``source`` (a path) and write the camera run file ``out``; see the module docstring.

    Ctrl-C (or a full disk) leaves ``out``.part with every finished block of BLOCK frames;
    :func:`resume` continues it. Any other error removes it."""
    from lfo.core.runfile import RunFileWriter
    from lfo.core.scene import Scene

    if fps is None:
        raise UserError("--fps is required: the camera's frame rate in Hz (a video's own playback rate is "
                        "often not the rate it was recorded at)")
    if mm_per_px is None:
        raise UserError("--mm-per-px is required: the image scale in mm per pixel (lfo render prints it)")
    for name, value in (("fps", fps), ("mm-per-px", mm_per_px)):
        if not (value is not None and value > 0 and math.isfinite(value)):
            raise UserError(f"--{name} {value!r}; allowed: a number > 0")
    scene = Scene.default() if scene is None else scene
    f0 = scene.driving.frequency if f0 is None else f0
    if not (f0 > 0 and 2 * f0 < fps):
        raise UserError(f"--f0 {f0!r} Hz; allowed: 0 < f0 < fps / 2 = {fps / 2:g} Hz (the drive must be resolved)")
    _parse_threshold(threshold)
    _parse_plate(plate)
    _check_unstack(unstack)
    frames = open_frames(source, chunk or DEFAULT_CHUNK)
    target = Path(out)
    _check_target(target, overwrite)
    options = {"source": str(Path(source).resolve()), "input": _identity(Path(source)), "fps": float(fps),
               "mm_per_px": float(mm_per_px), "roi": roi, "threshold": str(threshold), "invert": bool(invert),
               "plate": str(plate), "f0": float(f0), "chunk": frames.chunk,
               "unstack": None if unstack is None else float(unstack)}
    run_scene = scene.with_values({"run.sample_rate": float(fps), "run.transient": 0.0,
                                   "driving.frequency": float(f0)})
    writer = RunFileWriter.create(target, run_scene, route="camera", fs=fps, overwrite=True,
                                  attrs={"source": str(source), "threshold_mode": str(threshold), "invert": invert,
                                         "plate_mode": str(plate), OPTIONS_ATTR: json.dumps(options)})
    return _guarded(writer, lambda: _read(writer, options, run_scene, progress))


def reweigh(camera, out, unstack: float | None, overwrite: bool = False) -> CameraResult:
    """The camera run file ``out`` of the input and options of the finished camera run file ``camera``, its
    rows weighted with ``unstack`` (:func:`row_weights`) instead: the per-frame grain pixels and plate edges
    that ``camera`` stores are weighed again, no frame is read. Value for value the file that
    :func:`measure` with the same options and ``unstack`` writes (the threshold is ``camera``'s, which is
    the one measure's "auto" finds again in the same frames). Any error or interruption removes ``out``.part."""
    from lfo.core.runfile import RunFile, RunFileWriter

    started = time.perf_counter()
    _check_unstack(unstack)
    target = Path(out)
    _check_target(target, overwrite)
    with RunFile(camera) as rf:
        text = rf.provenance.get(OPTIONS_ATTR) if rf.route == "camera" and rf.complete else None
        if text is None:
            raise UserError(f"{str(camera)!r} is not a finished camera read (lfo camera); read the frames first")
        options = {**json.loads(text), "unstack": None if unstack is None else float(unstack)}
        attrs = {**{key: rf.provenance[key] for key in ("source", "threshold_mode", "invert", "plate_mode")},
                 OPTIONS_ATTR: json.dumps(options)}
        stats, scene, total = rf.stats, rf.scene, rf.snapshot_times.size
        if "frame_size_px" not in stats:
            raise UserError(f"{str(camera)!r} was read by a version of lfo camera that did not store the frame "
                            "size; read the frames again")
        writer = RunFileWriter.create(target, scene, route="camera", fs=options["fps"], overwrite=True, attrs=attrs)
        try:
            level, shape = float(stats["threshold"]), tuple(int(v) for v in stats["frame_size_px"])
            for start in range(0, total, BLOCK):
                stop = min(start + BLOCK, total)
                writer.append_snapshots(np.arange(start, stop) / options["fps"],
                                        {name: rf.snapshot(name, start, stop) for name in SNAPSHOT_FIELDS},
                                        rows_per_chunk=BLOCK)
            writer.append_block({}, checkpoint={}, checkpoint_attrs={
                "frames_read": total, "threshold": level, "frame_rows": shape[0], "frame_cols": shape[1],
                "reading_done": 1})
            return _finish(writer, options, scene, Roi(*(int(v) for v in stats["roi"])), level, shape, started,
                           total)
        except BaseException:
            writer.close()
            writer.path.unlink(missing_ok=True)
            raise


def resume(out, progress: bool = True) -> CameraResult:
    """Continue the interrupted read whose run file is ``out`` (``out``.part): the same input and
    options, from the first frame after its last finished block; the result is the uninterrupted one."""
    from lfo.core.errors import RunFileError
    from lfo.core.runfile import RunFileWriter
    from lfo.core.scene import Scene

    writer = RunFileWriter.resume(out)
    try:
        text = writer.provenance.get(OPTIONS_ATTR)
        if text is None:
            raise RunFileError(f"{str(writer.path)!r} is not a camera read; resume it with the command that "
                               "wrote it")
        options = json.loads(text)
        source = Path(options["source"])
        if not source.exists() or _identity(source) != options["input"]:
            raise RunFileError(f"the input {str(source)!r} of {str(writer.path)!r} is missing or has changed "
                               "since the read began; start it again with --force")
        scene = Scene.from_toml_text(writer.scene_text)
    except BaseException:
        writer.close()
        raise
    return _guarded(writer, lambda: _read(writer, options, scene, progress))


def _guarded(writer, read) -> CameraResult:
    """``read()`` (:func:`_read` of ``writer``) with the cleanup of the module docstring: an interruption (or
    a full disk: a RunFileError) keeps the .part with its finished blocks, any other error removes it."""
    from lfo.core.errors import RunFileError

    try:
        return read()
    except (KeyboardInterrupt, RunFileError):
        writer.close()
        raise
    except BaseException:
        writer.close()
        writer.path.unlink(missing_ok=True)
        raise


def _read(writer, options, scene, progress) -> CameraResult:
    """Both passes: the frames to per-row counts and plate edges, stored in blocks with a checkpoint
    after each; then the plate fit and z_CM from the stored counts, the stats, and the finished file."""
    from lfo.core.progress import progress_bar

    started = time.perf_counter()
    source, fps, f0 = options["source"], options["fps"], options["f0"]
    state = writer.checkpoint[1]
    done = int(state.get("frames_read", 0))
    level = state.get("threshold")
    shape = (int(state["frame_rows"]), int(state["frame_cols"])) if "frame_rows" in state else None
    first = done
    box = None if shape is None else Roi.parse(options["roi"], shape)
    if not state.get("reading_done", 0):
        frames = open_frames(source, options["chunk"], start=done)
        counts, edges, pending = [], [], 0
        with progress_bar(total=frames.frames_hint(), initial=done, unit="frame", disable=not progress,
                          desc="reading") as bar, contextlib.closing(iter(frames)) as chunks:   # ffmpeg ends with it
            for block in chunks:
                if box is None:         # the frame size is known from the first chunk on (one size: FrameSource)
                    shape = frames.shape
                    box = Roi.parse(options["roi"], shape)
                view = block[:, box.z0:box.z1, box.x0:box.x1]
                if level is None:
                    level = _threshold(options["threshold"], view)
                    state = {"frames_read": 0, "threshold": level, "frame_rows": shape[0], "frame_cols": shape[1]}
                    writer.append_block({}, checkpoint={}, checkpoint_attrs=state)
                c, e = _profile_chunk(view, box, level, options["invert"], done + pending, source)
                counts.append(c)
                edges.append(e)
                pending += len(c)
                if pending >= BLOCK:
                    done, pending = _store(writer, counts, edges, done, fps, state), 0
                bar.update(len(view))
            done = _store(writer, counts, edges, done, fps, state)
        if done == 0:
            raise CameraInputError(f"{str(source)!r} holds no frames")
        if done / fps < 1.0 / (LFO_MAX_FRACTION_OF_F0 * f0):
            raise UserError(f"{str(source)!r} holds {done} frames = {done / fps:.4g} s at {fps:g} fps, less than "
                            f"one period of any LFO (f_LFO < 0.9 f0 = {LFO_MAX_FRACTION_OF_F0 * f0:.4g} Hz: "
                            f"> {1 / (LFO_MAX_FRACTION_OF_F0 * f0):.4g} s); record longer")
        writer.append_block({}, checkpoint={}, checkpoint_attrs={**state, "frames_read": done, "reading_done": 1})
    return _finish(writer, options, scene, box, level, shape, started, first)


def _finish(writer, options, scene, box: Roi, level, shape, started: float, first: int) -> CameraResult:
    """The second pass over the stored grain pixels and plate edges: the plate fit, z_CM and the stats, and
    the finished file (``first``: the frames stored before this call, not read by it)."""
    fps, f0, m_per_px = options["fps"], options["f0"], options["mm_per_px"] * 1e-3
    total = writer.n_snapshots
    t = np.arange(total) / fps
    edges = writer.snapshot("plate_edge_row")
    fit = _plate_fit(options["plate"], t, edges, f0, m_per_px, shape)
    z, density = _write_series(writer, t, edges, fit, box, level, m_per_px, fps, options.get("unstack"), shape)
    writer.set_scene(scene.with_values({"run.duration": total / fps}))
    target = writer.finish()
    return CameraResult(target, total, time.perf_counter() - started, level, fit, box, z, density,
                        frames_read=total - first)


def _profile_chunk(view, box: Roi, level, invert, first: int, source):
    """Per-row grain pixel counts (k, rows) and the plate edge (k,) in frame rows of a chunk of ROI views."""
    counts = np.empty(view.shape[:2], dtype=np.uint16)
    lo = np.empty(len(view), dtype=view.dtype)
    hi = np.empty(len(view), dtype=view.dtype)
    _row_counts(view, _integer_level(level, invert, view.dtype), invert, counts, lo, hi)
    _check_contrast(lo, hi, first, source, view.dtype)
    edges = np.empty(len(view))
    _plate_edges(counts, box.width, edges)
    return counts, edges + box.z0


def _store(writer, counts: list, edges: list, done: int, fps: float, state: dict) -> int:
    """Append the pending chunks as one block of snapshots, then a checkpoint after them; empties the lists."""
    if not counts:
        return done
    c, e = np.concatenate(counts), np.concatenate(edges)
    writer.append_snapshots(np.arange(done, done + len(c)) / fps, dict(zip(SNAPSHOT_FIELDS, (c, e))),
                            rows_per_chunk=BLOCK)
    done += len(c)
    state["frames_read"] = done
    writer.append_block({}, checkpoint={}, checkpoint_attrs=state)
    counts.clear()
    edges.clear()
    return done


def _identity(path: Path) -> list:
    """What tells a changed input on resume: a file's size and modification time; for a folder,
    its number of entries and its modification time (which adding or removing a frame changes)."""
    info = path.stat()
    return [len(list(path.iterdir())) if path.is_dir() else info.st_size, info.st_mtime_ns]


def _check_target(target: Path, overwrite: bool) -> None:
    from lfo.core.errors import RunFileError
    from lfo.core.runfile import part_path

    if not target.parent.is_dir():
        raise RunFileError(f"cannot write {str(target)!r}: directory {str(target.parent)!r} does not exist")
    if not overwrite:
        for existing in (target, part_path(target)):
            if existing.exists():
                raise RunFileError(f"{str(existing)!r} already exists; pass --force to replace it")


def _parse_threshold(threshold) -> float | None:
    """None for "auto", else the grey level (UserError for anything else)."""
    if threshold == "auto":
        return None
    try:
        return float(threshold)
    except (TypeError, ValueError):
        raise UserError(f"--threshold {threshold!r}; allowed: auto or a grey level") from None


def _threshold(threshold, sample: np.ndarray) -> float:
    value = _parse_threshold(threshold)
    if value is None:
        lo, hi = int(sample.min()), int(sample.max())
        if lo == hi:
            return float(lo)      # uniform frames: _check_contrast names them
        return otsu_threshold(sample[:: max(1, len(sample) // 16)])
    top = np.iinfo(sample.dtype).max
    if not 0 <= value < top:
        raise UserError(f"--threshold {value:g}; allowed: auto or a grey level in [0, {top}) for "
                        f"{sample.dtype.itemsize * 8}-bit frames")
    return value


def _integer_level(level: float, invert: bool, dtype):
    """The integer L with (v > L) == (v > level), or (v < L) == (v < level) when inverted, for integer v."""
    top = np.iinfo(dtype).max
    return dtype.type(min(math.ceil(level) if invert else math.floor(level), top))


def _check_contrast(lo, hi, first: int, source, dtype) -> None:
    flat = np.flatnonzero(lo == hi)
    if flat.size:
        k = int(flat[0])
        value = int(lo[k])
        what = ("all black" if value == 0 else "all white" if value == np.iinfo(dtype).max
                else f"uniform grey {value}")
        raise CameraInputError(f"{str(source)!r}: frame {first + k} is {what} in the ROI (no contrast): "
                               "check the exposure, --roi and the input")


def _check_unstack(unstack) -> None:
    if unstack is not None and not (0 < unstack <= 1):
        raise UserError(f"--unstack {unstack!r}; allowed: 0 < K <= 1, the fraction of a lone grain's disc "
                        "that reads as grain")


def _parse_plate(plate) -> int | None:
    """None for "auto", else the plate's row (UserError for anything else)."""
    if plate == "auto":
        return None
    try:
        return int(plate)
    except (TypeError, ValueError):
        raise UserError(f"--plate {plate!r}; allowed: auto or the frame row of the plate's top surface") from None


def _plate_fit(plate, t, edges, f0, m_per_px, shape) -> PlateFit:
    row = _parse_plate(plate)
    if row is None:
        return fit_plate(t, edges, f0, m_per_px)
    if not 0 < row <= shape[0]:
        raise UserError(f"--plate {row}; allowed: a row 1..{shape[0]} of the {shape[0]}-row frame")
    return PlateFit(float(row), 0.0, 0.0, 2 * math.pi * f0, m_per_px, 0, 0.0, fitted=False)


def _write_series(writer, t, edges, fit: PlateFit, box: Roi, level, m_per_px, fps, unstack, shape):
    """The time series in blocks of BLOCK frames from the stored counts, then the stats."""
    rows = box.z1 - box.z0
    dens_sum, dens_n = np.zeros(rows), np.zeros(rows)
    weight = row_weights(box.width, unstack)
    for start in range(0, len(t), BLOCK):
        stop = min(start + BLOCK, len(t))
        block = writer.snapshot("grain_pixels", start, stop)
        z, mass = z_cm_of(block, box.z0, fit.rows(t[start:stop]), fit.mean_row, m_per_px, dens_sum, dens_n,
                          weight)
        bad = np.flatnonzero(mass == 0)
        if bad.size:
            raise UserError(f"frame {start + int(bad[0])} has no grain pixel above the plate in the ROI; "
                            "check --roi, --threshold, --invert and --plate")
        writer.append_block({"z_cm": z, "plate_z": fit.height(t[start:stop]),
                             "plate_z_detected": (fit.mean_row - edges[start:stop]) * m_per_px,
                             "grain_pixels_total": mass})
    z_rows = (fit.mean_row - box.z0 - np.arange(rows) - 0.5) * m_per_px
    with np.errstate(invalid="ignore", divide="ignore"):
        density = dens_sum / dens_n / box.width
    writer.set_stats({"m_per_px": m_per_px, "fps": fps, "frame_size_px": np.array(shape),
                      "roi": np.array([box.x0, box.x1, box.z0, box.z1]),
                      "roi_width_px": box.width, "threshold": level, "plate_fitted": int(fit.fitted),
                      "plate_amplitude": fit.amplitude, "plate_phase": fit.phase,
                      "plate_mean_row": fit.mean_row, "plate_fit_frames": fit.frames_used,
                      "plate_fit_rms_px": fit.rms_px, "profile_z": z_rows, "profile_density": density,
                      "unstack_fill": 0.0 if unstack is None else unstack})
    return z_rows, density
