"""The camera round trip measured as a paired difference: images against grains, seed by seed.

For each seed, a run of the default scene (``run.seed`` = seed) with frames at FRAME_RATE over
``duration`` s after its transient (the paper's acquisition: 2 min at 500 fps) is rendered at
PX_PER_MM (H.264, lfo.camera.render) clean and with every camera defect (DEFECTS), and each
movie is read back (lfo.camera.profile) by the paper's plain row average and with the
line-of-sight correction (``unstack`` = κ of the rendered grains at the read's threshold,
lfo.camera.render.grain_fill). Every signal goes through the one analysis
(lfo.analysis.pipeline.analyze) on the same window.

Per reading and seed: the relative difference d = f_LFO(images) / f_LFO(grains) − 1, the mean
z_CM offset Δz = ⟨z_image⟩ − ⟨z_grains⟩ (m), the correlation of the raw signals and of the
signals low-passed at the grains' f_c. The error of d and Δz
within one record is a delete-one-block jackknife of the pair (JACKKNIFE_BLOCKS contiguous
blocks; each left-out estimate analyses the rest as separate acquisitions); across seeds the
mean and its standard error sd / √n. What a short record (the quick figures' QUICK_RECORD_S)
may miss by: d of each such piece of the records analysed alone, their sd over all pieces.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from paper_figures.fig3_camera import FRAME_RATE, QUICK_RECORD_S
from paper_figures.fig3_camera import read_back as read_back_both

DEFECTS = {"blur_px": 1.0, "noise": 0.05, "lighting": 0.3, "jitter": True}
READINGS = ("plain", "unstacked", "defects", "defects_unstacked")
JACKKNIFE_BLOCKS = 6


def seed_run(folder: Path, seed: int, duration: float) -> Path:
    """The default scene with ``run.seed`` = seed, frames at FRAME_RATE for ``duration`` s after the
    transient, simulated into ``folder`` unless it is there."""
    from lfo.core.scene import Scene
    from particles.simulate import simulate

    path = Path(folder) / f"seed{seed}_{duration:g}s.h5"
    if path.exists():
        return path
    scene = Scene.default().with_values({"run.seed": seed})
    return simulate(scene, out=path, duration=scene.run.transient + duration, progress=False,
                    frames=(FRAME_RATE, scene.run.transient, None))


def read_back(run: Path, folder: Path, defects: bool, unstacked: bool = True) -> dict:
    """Render ``run`` (with DEFECTS if ``defects``) into ``folder`` and read it back (paper_figures.
    fig3_camera.read_back): {"plain" | "defects": camera run file} and, if ``unstacked``, {"unstacked" |
    "defects_unstacked": the same read with --unstack κ}; files already there are reused."""
    from lfo.core.runfile import RunFile

    with RunFile(run) as rf:
        seed = rf.scene.run.seed
    name, corrected = ("defects", "defects_unstacked") if defects else ("plain", "unstacked")
    out = {key: camera_path(run, folder, key) for key in (name, corrected)}
    read_back_both(run, Path(folder) / f"{run.stem}_{name}.mp4", out[name], out[corrected] if unstacked else None,
                   dict(DEFECTS, seed=seed) if defects else None)
    return out if unstacked else {name: out[name]}


def camera_path(run: Path, folder: Path, reading: str) -> Path:
    """The camera run file of ``reading`` (READINGS) of ``run``."""
    return Path(folder) / f"{run.stem}_{'plain_unstacked' if reading == 'unstacked' else reading}.h5"


def signals(run: Path, camera: Path) -> tuple[np.ndarray, np.ndarray, float, float]:
    """z_CM(t) of the grains after the scene's transient and of the images (the frames cover the same
    window), fs and f0, as `lfo analyze` reads them."""
    from lfo.analysis.signal_io import read_acquisitions

    grains, image = (read_acquisitions([p]) for p in (run, camera))
    a, b = grains.signals[0], image.signals[0]
    if len(a) != len(b) or grains.fs != image.fs:
        raise ValueError(f"{run} and {camera} do not cover the same samples ({len(a)} and {len(b)})")
    return a, b, grains.fs, grains.f0


def _f_lfo(pieces, fs, f0) -> float:
    from lfo.analysis.pipeline import analyze

    value = analyze([p for p in pieces if len(p)], fs, f0).f_lfo_hz
    return math.nan if value is None else float(value)


def paired(grains: np.ndarray, image: np.ndarray, fs: float, f0: float, blocks: int = JACKKNIFE_BLOCKS,
           short_s: float = QUICK_RECORD_S) -> dict:
    """The pair's numbers (module docstring): f_LFO of both and their errors from the pipeline, d and
    Δz with delete-one-block jackknife errors, the raw correlation, and d of each ``short_s`` piece
    analysed alone (what a short record gives)."""
    from lfo.analysis.pipeline import analyze

    rg, ri = analyze(grains, fs, f0), analyze(image, fs, f0)
    edges = np.linspace(0, len(grains), blocks + 1).astype(int)
    d_out, dz_out = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        d_out.append(_f_lfo([image[:lo], image[hi:]], fs, f0) / _f_lfo([grains[:lo], grains[hi:]], fs, f0) - 1)
        keep = np.r_[0:lo, hi:len(grains)]
        dz_out.append(image[keep].mean() - grains[keep].mean())
    step = int(round(short_s * fs))
    d_short = [_f_lfo([image[k:k + step]], fs, f0) / _f_lfo([grains[k:k + step]], fs, f0) - 1
               for k in range(0, len(grains) - step + 1, step)]
    return {"f_grains_hz": rg.f_lfo_hz, "f_grains_err_hz": rg.f_lfo_err_hz,
            "f_image_hz": ri.f_lfo_hz, "f_image_err_hz": ri.f_lfo_err_hz,
            "d": ri.f_lfo_hz / rg.f_lfo_hz - 1, "d_err": _jackknife(d_out),
            "dz_m": float(image.mean() - grains.mean()), "dz_err_m": _jackknife(dz_out),
            **dict(zip(("correlation", "correlation_lowpassed"), correlations(grains, image, fs, rg.f_c_hz))),
            "f_c_hz": rg.f_c_hz, "d_short": [float(x) for x in d_short],
            "short_s": short_s}


def _jackknife(left_out) -> float:
    """The delete-one-block jackknife error from the leave-one-out estimates (nan where one is not finite)."""
    from lfo.analysis.pipeline import jackknife_se

    se = jackknife_se(left_out)
    return math.nan if se is None else se


def correlations(grains, image, fs: float, f_c: float) -> tuple[float, float]:
    """Correlation coefficients of two z_CM(t) (same times, rate fs Hz): raw, and both low-passed at f_c (Hz)
    after removing their means (lfo.analysis.decorrelation.lowpass, the pipeline's filter)."""
    from lfo.analysis.decorrelation import lowpass

    low = [lowpass(z - z.mean(), fs, f_c) for z in (grains, image)]
    return float(np.corrcoef(grains, image)[0, 1]), float(np.corrcoef(*low)[0, 1])


def seed_rows(folder: Path, seed: int, duration: float, readings=READINGS, existing: bool = False) -> dict:
    """{reading: paired(...)} for one seed (runs and movies kept in ``folder`` and reused);
    ``existing``: only the readings whose camera files are there, nothing simulated, rendered or read."""
    run = seed_run(folder, seed, duration) if not existing else Path(folder) / f"seed{seed}_{duration:g}s.h5"
    if existing:
        files = {r: camera_path(run, folder, r) for r in readings if camera_path(run, folder, r).exists()}
    else:
        files = {}
        for defects in (False, True):
            wanted = [r for r in readings if r.startswith("defects") == defects]
            if wanted:
                files.update(read_back(run, folder, defects, unstacked=any(r.endswith("unstacked") for r in wanted)))
    return {r: paired(*signals(run, files[r])) for r in readings if r in files}


def over_seeds(rows: list[dict], key: str) -> tuple[float, float]:
    """Mean over seeds of ``key`` and its standard error sd / √n (nan for one seed)."""
    x = np.array([r[key] for r in rows], dtype=float)
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else math.nan
