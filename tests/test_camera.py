"""The camera route: frames of a particle run, rendering, reading images back to z_CM(t).

Checks against independent numbers: the particle engine's own z_CM, synthetic frames whose
bars and plate stand at known heights, the scene's plate amplitude and phase, and the same
analysis run on the exact signal behind synthetic frames.
"""

import json
import math

import numpy as np
import pytest

from lfo.app import cli
from lfo.core import langevin
from lfo.analysis.pipeline import analyze
from lfo.core.frame_window import FrameWindow
from lfo.camera.profile import measure
from lfo.camera.render import _require_encoder, render_run
from lfo.core.errors import SceneError, UserError
from lfo.core.runfile import RunFile, RunFileWriter, part_path
from lfo.core.scene import Scene
from paper_figures.camera_round_trip import READINGS, over_seeds, seed_rows
from particles.simulate import simulate

tifffile = pytest.importorskip("tifffile")
iio = pytest.importorskip("imageio.v3")
pytest.importorskip("imageio_ffmpeg")

MM = 1e-3
BG, BAR, PLATE = 10, 220, 150


# ---------------------------------------------------------------- synthetic frames
def _band(rows: int, top: float, bottom: float) -> np.ndarray:
    """Coverage (0..1) of each row (edge coordinates r..r+1) by the band top..bottom (rows, sub-pixel)."""
    r = np.arange(rows)
    return np.clip(np.minimum(r + 1, bottom) - np.maximum(r, top), 0, 1)


def synthetic_frames(bar_centres, plate_rows, rows=300, cols=40, bar_px=30.0):
    """8-bit frames: a full-width bar of bar_px rows centred at each bar_centres[k] (edge coordinates)
    over a plate whose top surface is at plate_rows[k], anti-aliased, dark background."""
    frames = np.empty((len(bar_centres), rows, cols), dtype=np.uint8)
    for k, (c, p) in enumerate(zip(bar_centres, plate_rows)):
        bar = _band(rows, c - bar_px / 2, c + bar_px / 2)
        plate = _band(rows, p, rows)
        grey = BG + (BAR - BG) * bar + (PLATE - BG) * plate
        frames[k] = np.rint(grey)[:, None]
    return frames


def test_bars_at_known_heights_come_back_to_half_a_pixel(tmp_path):
    """Bars at known sub-pixel heights over a plate whose top is given (--plate ROW): each frame's z_CM,
    the bar centre's height above the plate, within half a pixel. The same frames with the plate at a
    sub-pixel row: --plate auto finds that row within half a pixel."""
    rng = np.random.default_rng(5)
    centres = rng.uniform(40, 200, 60)
    s = 0.1
    for plate_row, plate in ((250.0, 250), (250.37, "auto")):
        folder = tmp_path / f"frames_{plate}"
        folder.mkdir()
        for k, frame in enumerate(synthetic_frames(centres, np.full(60, plate_row))):
            iio.imwrite(folder / f"f{k:04d}.png", frame)
        result = measure(folder, tmp_path / f"cam_{plate}.h5", fps=500, mm_per_px=s, f0=55.7, plate=plate,
                         progress=False)
        assert abs(result.plate.mean_row - plate_row) <= 0.5
        assert result.plate.amplitude <= 0.5 * s * MM
    with RunFile(tmp_path / "cam_250.h5") as rf:
        z = rf.timeseries("z_cm")
        assert rf.route == "camera"
    assert np.max(np.abs(z - (250.0 - centres) * s * MM)) <= 0.5 * s * MM
    # dark grains on a bright background (--invert) are the same measurement
    tifffile.imwrite(tmp_path / "inverted.tif", 255 - synthetic_frames(centres, np.full(60, 250.0)))
    measure(tmp_path / "inverted.tif", tmp_path / "inv.h5", fps=500, mm_per_px=s, f0=55.7, plate=250, invert=True,
            progress=False)
    with RunFile(tmp_path / "inv.h5") as rf:
        np.testing.assert_array_equal(rf.timeseries("z_cm"), z)


def test_moving_plate_and_a_langevin_bar_give_the_analysis_of_the_exact_signal(tmp_path, capsys):
    """Frames of a bar following a Langevin oscillator over a plate driven at f0 with known amplitude and
    phase: the plate fit recovers them, z_CM(t) is the bar's height to half a pixel, and lfo analyze on the
    camera run file finds the f_LFO that the same analysis finds on the exact signal."""
    fs, f0, s, n = 250.0, 55.7, 0.1, 10000
    omega, eta = 2 * math.pi * 9.0, 20.0
    rng = np.random.default_rng(11)
    zeta, _ = langevin.sample(n, 1 / fs, omega, eta, (0.8e-3 * omega) ** 2, rng)
    z_true = 8 * MM + zeta                                   # bar centre above the plate's mean position
    t = np.arange(n) / fs
    amp, phase, mean_row = 2.3 * MM, 0.7, 170.0
    plate_z = amp * np.sin(2 * math.pi * f0 * t + phase)
    frames = synthetic_frames(mean_row - z_true / (s * MM), mean_row - plate_z / (s * MM), rows=200, cols=16,
                              bar_px=20.0)
    tifffile.imwrite(tmp_path / "stack.tif", frames)
    result = measure(tmp_path / "stack.tif", tmp_path / "cam.h5", fps=fs, mm_per_px=s, f0=f0, progress=False)
    p = result.plate
    assert abs(p.amplitude - amp) <= 0.05 * s * MM
    assert abs((p.phase - phase + math.pi) % (2 * math.pi) - math.pi) <= 0.02
    assert abs(p.mean_row - mean_row) <= 0.5     # the binarised edge: off by (threshold level - 1/2) px
    with RunFile(tmp_path / "cam.h5") as rf:
        z = rf.timeseries("z_cm")
        assert np.allclose(rf.timeseries("plate_z"), plate_z, atol=0.05 * s * MM)
    assert np.max(np.abs(z - z_true)) <= 0.5 * s * MM
    exact = analyze(z_true, fs, f0)
    capsys.readouterr()
    assert cli.main(["analyze", str(tmp_path / "cam.h5"), "--json"]) == 0
    seen = json.loads(capsys.readouterr().out)
    assert seen["peak_found"] and exact.peak_found
    assert abs(seen["f_lfo_hz"] - exact.f_lfo_hz) <= 0.01 * exact.f_lfo_hz
    assert cli.main(["profile", str(tmp_path / "cam.h5")]) == 0


def test_unstacking_undoes_grains_stacked_along_the_line_of_sight(tmp_path):
    """A Boolean model of discs: a dense band (60 discs, moving) over a dilute gas (25 discs), centres at
    random in x and along the line of sight, so that a pixel shows background with probability exp(-lambda).
    The known centres give z_CM. The paper's horizontal average under-weights the band: z_CM off by > 5 px
    towards the gas; the line-of-sight estimate (--unstack, with kappa = the pixel area of one lone disc over
    pi R^2) brings it within 1 px."""
    rng = np.random.default_rng(2)
    rows, cols, radius, n, plate_row = 300, 60, 4.0, 300, 280
    frames = np.full((n, rows, cols), BG, dtype=np.uint8)
    frames[:, plate_row:] = PLATE
    z_true = np.empty(n)
    for k in range(n):
        band = 120 + 8 * math.sin(2 * math.pi * k / 50)
        zc = np.concatenate([rng.uniform(band - 20, band + 20, rng.poisson(60)), rng.uniform(170, 270, rng.poisson(25))])
        xc = rng.uniform(-radius, cols + radius, zc.size)
        for x, z in zip(xc, zc):
            r0, c0 = int(z - radius), max(int(x - radius), 0)
            yy, xx = np.mgrid[r0:int(z + radius) + 2, c0:max(min(int(x + radius) + 2, cols), c0)] + 0.5
            frames[k, r0:r0 + yy.shape[0], c0:c0 + yy.shape[1]][(xx - x) ** 2 + (yy - z) ** 2 <= radius ** 2] = BAR
        inside = np.abs(xc - cols / 2) <= cols / 2          # the grains of the imaged width
        z_true[k] = np.mean(plate_row - zc[inside])
    tifffile.imwrite(tmp_path / "discs.tif", frames)
    yy, xx = np.mgrid[0:rows, 0:cols] + 0.5
    kappa = np.count_nonzero((xx - 30.3) ** 2 + (yy - 50.6) ** 2 <= radius ** 2) / (math.pi * radius ** 2)
    bias = {}
    for unstack in (None, kappa):
        measure(tmp_path / "discs.tif", tmp_path / f"{unstack}.h5", fps=500, mm_per_px=1.0, f0=55.7, plate=plate_row,
                progress=False, unstack=unstack)
        with RunFile(tmp_path / f"{unstack}.h5") as rf:
            bias[unstack] = rf.timeseries("z_cm").mean() / MM - z_true.mean()     # px (1 mm per px)
    assert bias[None] < -5.0
    assert abs(bias[kappa]) < 1.0


@pytest.mark.parametrize("roi, plate", [(None, "auto"), ("2:14,20:", "170")])
def test_reweighing_the_stored_pixels_is_the_second_reading_value_for_value(tmp_path, roi, plate):
    """The paper's and the line-of-sight reading of one movie from one decoding (lfo.camera.profile.reweigh on
    the first reading's stored grain pixels) equal the two readings of the movie made separately, value for
    value: every time series, snapshot and stat, and the recorded options."""
    from lfo.camera.profile import OPTIONS_ATTR, reweigh

    source = _write_ffv1(tmp_path / "acq.avi", _bar_over_plate(300, 250.0))
    read = dict(fps=250.0, mm_per_px=0.1, f0=55.7, roi=roi, plate=plate, progress=False)
    measure(source, tmp_path / "plain.h5", **read)
    separate = measure(source, tmp_path / "separate.h5", **read, unstack=0.7)
    again = reweigh(tmp_path / "plain.h5", tmp_path / "reweighed.h5", 0.7)
    a, b = _run_file_contents(tmp_path / "separate.h5"), _run_file_contents(tmp_path / "reweighed.h5")
    assert a.keys() == b.keys() and len(a["timeseries/z_cm"]) == 300
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    plain = _run_file_contents(tmp_path / "plain.h5")
    assert not np.array_equal(plain["timeseries/z_cm"], b["timeseries/z_cm"])       # the weights did change
    with RunFile(tmp_path / "separate.h5") as s1, RunFile(tmp_path / "reweighed.h5") as s2:
        assert s1.provenance[OPTIONS_ATTR] == s2.provenance[OPTIONS_ATTR]
        assert s1.scene.to_toml() == s2.scene.to_toml()
    assert (again.threshold, again.roi, again.plate) == (separate.threshold, separate.roi, separate.plate)


@pytest.mark.parametrize("compression", [None, "zlib"])
def test_a_tiff_is_opened_once_for_its_frame_count_and_its_frames(tmp_path, monkeypatch, compression):
    """A contiguous stack (memory-mapped) and a compressed TIFF (page by page): one TiffFile per read."""
    from lfo.camera import profile

    opened = []
    original = tifffile.TiffFile
    monkeypatch.setattr(tifffile, "TiffFile", lambda *a, **kw: opened.append(a) or original(*a, **kw))
    tifffile.imwrite(tmp_path / "acq.tif", _bar_over_plate(300, 250.0), compression=compression)
    monkeypatch.setattr(profile, "DEFAULT_CHUNK", 64)
    measure(tmp_path / "acq.tif", tmp_path / "cam.h5", fps=250.0, mm_per_px=0.1, f0=55.7, progress=False)
    assert len(opened) == 1


def test_grain_fill_is_the_projected_lit_cap_of_a_lambertian_sphere():
    """kappa of rendered grains: pixels brighter than a level L are where ambient + (1 - ambient) n.l > L/255,
    a spherical cap of half-angle alpha = arccos(c) about the light l, c = (L/255 - ambient)/(1 - ambient).
    When the whole cap faces the camera (theta + alpha < 90 deg, theta the light's angle to the view), its
    orthographic projection is an ellipse of area pi R^2 sin^2(alpha) cos(theta): kappa = sin^2(alpha) cos(theta)."""
    from lfo.camera.render import AMBIENT, LIGHT, Camera, grain_fill

    scene = Scene.default()
    camera = Camera.for_scene(scene, 50.0, top=0.02)              # R = 25 px: the pixel grid barely matters
    level = 200.0
    alpha = math.acos((level / 255 - AMBIENT) / (1 - AMBIENT))
    theta = math.acos(LIGHT[2])
    assert theta + alpha < math.pi / 2
    assert abs(grain_fill(camera, scene.radius, level) - math.sin(alpha) ** 2 * math.cos(theta)) < 0.01


# ---------------------------------------------------------------- interrupt and resume
def _write_ffv1(path, frames, fps=250):
    import imageio_ffmpeg

    gen = imageio_ffmpeg.write_frames(str(path), frames.shape[:0:-1], pix_fmt_in="gray", pix_fmt_out="gray",
                                      codec="ffv1", fps=fps, macro_block_size=1, ffmpeg_log_level="error")
    gen.send(None)
    for frame in frames:
        gen.send(np.ascontiguousarray(frame))
    gen.close()
    return path


def _bar_over_plate(n, fs):
    """n frames (200 x 16 px at 0.1 mm/px) of a bar oscillating at 7 Hz with noise over a plate at 55.7 Hz."""
    rng = np.random.default_rng(3)
    z_bar = 8 * MM + 0.8 * MM * np.sin(2 * math.pi * 7.0 * np.arange(n) / fs) + rng.normal(0, 0.1 * MM, n)
    plate = 2 * MM * np.sin(2 * math.pi * 55.7 * np.arange(n) / fs)
    return synthetic_frames(170 - z_bar / (0.1 * MM), 170 - plate / (0.1 * MM), rows=200, cols=16, bar_px=20.0)


def _run_file_contents(path):
    """Every time series, snapshot field and stat of a run file, as arrays."""
    import h5py

    with h5py.File(path, "r") as h5:
        return {f"{group}/{name}": np.asarray(h5[group][name][()])
                for group in ("timeseries", "snapshots", "stats") for name in h5[group]}


@pytest.mark.parametrize("kind", ["ffv1", "tiff", "png"])
def test_an_interrupted_read_resumes_to_the_uninterrupted_result(tmp_path, monkeypatch, capsys, kind):
    """Ctrl-C after the fourth stored block (its snapshots written, its checkpoint not: the worst moment)
    leaves the .part; lfo camera --resume continues from the last checkpoint and writes the same run file
    as a read never interrupted, value for value. Video (frames skipped inside ffmpeg), TIFF and folder."""
    from lfo.camera import profile
    from lfo.core.runfile import RunFileWriter

    n, fs = 1000, 250.0
    frames = _bar_over_plate(n, fs)
    if kind == "ffv1":
        source = _write_ffv1(tmp_path / "acq.avi", frames)
    elif kind == "tiff":
        source = tmp_path / "acq.tif"
        tifffile.imwrite(source, frames, compression="zlib")        # compressed: read page by page
    else:
        source = tmp_path / "pngs"
        source.mkdir()
        for k, frame in enumerate(frames):
            iio.imwrite(source / f"f{k:04d}.png", frame)
    monkeypatch.setattr(profile, "BLOCK", 96)
    monkeypatch.setattr(profile, "DEFAULT_CHUNK", 32)
    whole = measure(source, tmp_path / "whole.h5", fps=fs, mm_per_px=0.1, f0=55.7, progress=False)

    original, calls = RunFileWriter.append_snapshots, {"n": 0}

    def interrupted_after_fourth(self, *args, **kw):
        original(self, *args, **kw)
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt

    monkeypatch.setattr(RunFileWriter, "append_snapshots", interrupted_after_fourth)
    cut = tmp_path / "cut.h5"
    assert cli.main(["camera", str(source), "--fps", "250", "--mm-per-px", "0.1", "--f0", "55.7", "--out",
                     str(cut), "--quiet"]) == 130
    monkeypatch.setattr(RunFileWriter, "append_snapshots", original)
    assert part_path(cut).exists() and not cut.exists()
    with RunFile(part_path(cut)) as rf:
        assert not rf.complete and rf.snapshot_times.size == 4 * 96      # the fourth block is not checkpointed
    capsys.readouterr()
    assert cli.main(["camera", "--resume", str(cut), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert f"{n} frames" in out and f"read and profiled {n - 3 * 96} frames" in out    # from the checkpoint on
    assert cut.exists() and not part_path(cut).exists()
    a, b = _run_file_contents(tmp_path / "whole.h5"), _run_file_contents(cut)
    assert a.keys() == b.keys() and len(a["timeseries/z_cm"]) == n
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert abs(whole.plate.amplitude - 2 * MM) <= 0.05 * 0.1 * MM


CHILD = """
import sys, time
from lfo.app import cli
from lfo.camera import profile
from lfo.core.runfile import RunFileWriter
profile.BLOCK = 96
original = RunFileWriter.append_snapshots
def slowed(self, *args, **kw):
    original(self, *args, **kw)
    print("stored", flush=True)
    time.sleep(0.3)
RunFileWriter.append_snapshots = slowed
sys.exit(cli.main(sys.argv[1:]))
"""


def test_ctrl_c_on_lfo_camera_keeps_the_finished_blocks_and_stops_ffmpeg(tmp_path, monkeypatch):
    """A real SIGINT to `lfo camera` on a video while it reads (blocks slowed to 0.3 s): exit 130 with the
    resume hint, no ffmpeg left running, the .part with the stored blocks; --resume gives the run file of a
    read never interrupted."""
    import os
    import signal
    import subprocess
    import sys

    from lfo.camera import profile

    source = _write_ffv1(tmp_path / "acq.avi", _bar_over_plate(1000, 250.0))
    cut = tmp_path / "cut.h5"
    argv = ["camera", str(source), "--fps", "250", "--mm-per-px", "0.1", "--f0", "55.7", "--out", str(cut), "--quiet"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    child = subprocess.Popen([sys.executable, "-c", CHILD, *argv], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert child.stdout.readline() == "stored\n" and child.stdout.readline() == "stored\n"
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=120)
    assert child.returncode == 130, err
    assert f"continue with: lfo camera --resume {cut}" in err
    assert part_path(cut).exists() and not cut.exists()
    left = [p for p in os.listdir("/proc") if p.isdigit() and str(source).encode() in _cmdline(p)]
    assert not left, "ffmpeg still runs"
    with RunFile(part_path(cut)) as rf:
        assert 2 * 96 <= rf.snapshot_times.size < 1000
    assert cli.main(["camera", "--resume", str(cut), "--quiet"]) == 0
    monkeypatch.setattr(profile, "BLOCK", 96)
    measure(source, tmp_path / "whole.h5", fps=250.0, mm_per_px=0.1, f0=55.7, progress=False)
    a, b = _run_file_contents(tmp_path / "whole.h5"), _run_file_contents(cut)
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def _cmdline(pid: str) -> bytes:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return fh.read()
    except OSError:
        return b""


def test_resume_refuses_a_changed_input_and_a_finished_read(tmp_path, capsys, monkeypatch):
    from lfo.camera import profile
    from lfo.core.runfile import RunFileWriter

    source = _tiff(tmp_path / "acq.tif", _good_frames(300))
    monkeypatch.setattr(profile, "BLOCK", 64)

    def interrupt(self, *args, **kw):
        raise KeyboardInterrupt

    original = RunFileWriter.append_snapshots
    monkeypatch.setattr(RunFileWriter, "append_snapshots", interrupt)
    capsys.readouterr()
    assert cli.main(["camera", str(source), "--fps", "500", "--mm-per-px", "0.1", "--out",
                     str(tmp_path / "cam.h5"), "--quiet"]) == 130
    assert f"continue with: lfo camera --resume {tmp_path / 'cam.h5'}" in capsys.readouterr().err
    monkeypatch.setattr(RunFileWriter, "append_snapshots", original)
    assert cli.main(["camera", "--resume", str(tmp_path / "cam.h5"), "--fps", "500"]) == 2
    assert "give none of --fps" in capsys.readouterr().err
    _tiff(source, _good_frames(301))
    assert cli.main(["camera", "--resume", str(tmp_path / "cam.h5"), "--quiet"]) == 2
    assert "has changed since the read began" in capsys.readouterr().err
    assert cli.main(["camera", str(source), "--fps", "500", "--mm-per-px", "0.1", "--out",
                     str(tmp_path / "cam.h5"), "--quiet", "--force"]) == 0
    capsys.readouterr()
    assert cli.main(["camera", "--resume", str(tmp_path / "cam.h5"), "--quiet"]) == 2
    assert "already complete" in capsys.readouterr().err


# ---------------------------------------------------------------- frames of a particle run
def test_frames_are_the_engine_state_at_the_frame_times(tmp_path):
    """Every stored frame's mean height is the run's z_CM series at that sample (the engine's own sum)."""
    path = simulate(Scene.default(), out=tmp_path / "run.h5", duration=0.4, checkpoint_interval=0.1,
                    progress=False, frames=(250.0, 0.1, 0.3))
    with RunFile(path) as rf:
        t = rf.frame_times
        np.testing.assert_allclose(t, np.arange(25, 75) / 250.0, rtol=0, atol=1e-12)
        pos = rf.frame_positions(0, t.size)
        z_cm = rf.timeseries("z_cm")[np.rint(t * rf.fs).astype(int)]
    assert pos.dtype == np.float32 and pos.shape == (50, 300, 3)
    np.testing.assert_allclose(pos[..., 2].astype(float).mean(axis=1), z_cm, atol=1e-7)
    # the lossless writers agree frame by frame: a folder of PNGs and a multi-page TIFF
    for out in ("pngs", "stack.tif"):
        assert render_run(path, tmp_path / out, {"px_per_mm": 8.0}, progress=False)["frames"] == 50
    pngs = np.stack([iio.imread(f) for f in sorted((tmp_path / "pngs").iterdir())])
    np.testing.assert_array_equal(pngs, tifffile.imread(tmp_path / "stack.tif"))
    assert pngs.shape[1:] == (1248, 44)       # (150 + 6) mm x 8 px/mm; 5 mm x 8 px/mm + 2 x 2 margin


def test_frames_survive_an_interruption_bitwise(tmp_path, monkeypatch):
    kwargs = dict(duration=0.3, checkpoint_interval=0.05, progress=False, frames=(500.0, 0.02, 0.27))
    full = simulate(Scene.default(), out=tmp_path / "full.h5", **kwargs)
    original, calls = RunFileWriter.append_block, {"n": 0}

    def crash_on_third(self, *args, **kw):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self, *args, **kw)

    monkeypatch.setattr(RunFileWriter, "append_block", crash_on_third)
    with pytest.raises(KeyboardInterrupt):
        simulate(Scene.default(), out=tmp_path / "cut.h5", **kwargs)
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    assert part_path(tmp_path / "cut.h5").exists()
    resumed = simulate(resume=tmp_path / "cut.h5", progress=False)
    with RunFile(full) as a, RunFile(resumed) as b:
        np.testing.assert_array_equal(a.frame_times, b.frame_times)
        np.testing.assert_array_equal(a.frame_positions(0, 10**6), b.frame_positions(0, 10**6))


def test_frame_window_is_checked():
    with pytest.raises(SceneError, match="does not divide"):
        FrameWindow.from_rate(300.0, 500.0, 1.0)
    with pytest.raises(SceneError, match="frame window"):
        FrameWindow.from_rate(500.0, 500.0, 1.0, 0.5, 2.0)
    w = FrameWindow.from_rate(250.0, 500.0, 1.0, 0.101, 0.2)
    assert list(w.samples(0, 500)) == list(range(52, 100, 2))
    assert list(w.samples(60, 70)) == [60, 62, 64, 66, 68]


def test_round_trip_of_a_short_particle_run(tmp_path):
    """CI-sized round trip (2.5 s of the default scene, frames at 250 Hz from 0.5 s, H.264): the plate's
    fitted amplitude and phase are the scene's a0 and 2 pi f0 T0 to 0.05 px / 0.01 rad, and the image z_CM(t)
    follows the grains' z_CM(t) (correlation > 0.9, mean within 2 d). f_LFO needs ~40 s: slow test below."""
    scene = Scene.default()
    run = simulate(scene, out=tmp_path / "run.h5", duration=2.5, progress=False, frames=(250.0, 0.5, None))
    assert cli.main(["render", str(run), "--out", str(tmp_path / "movie.mp4"), "--quiet"]) == 0
    assert cli.main(["camera", str(tmp_path / "movie.mp4"), "--fps", "250", "--mm-per-px", "0.1",
                     "--scene", str(run), "--out", str(tmp_path / "cam.h5"), "--quiet",
                     "--plot", str(tmp_path / "fig3.png")]) == 0
    with RunFile(tmp_path / "cam.h5") as cam, RunFile(run) as rf:
        z_img = cam.timeseries("z_cm")
        z_grains = rf.timeseries("z_cm")[250::2]
        stats = cam.stats
    assert len(z_img) == len(z_grains) == 500
    assert abs(stats["plate_amplitude"] - scene.driving.amplitude) <= 0.05 * 0.1 * MM
    expected_phase = (scene.omega0 * 0.5) % (2 * math.pi)
    assert abs((stats["plate_phase"] - expected_phase + math.pi) % (2 * math.pi) - math.pi) <= 0.01
    assert np.corrcoef(z_img, z_grains)[0, 1] > 0.9
    assert abs(z_img.mean() - z_grains.mean()) < 2 * scene.grains.diameter
    assert (tmp_path / "fig3.png").stat().st_size > 0


# ---------------------------------------------------------------- bad input
def _tiff(path, frames):
    tifffile.imwrite(path, np.asarray(frames, dtype=np.uint8))
    return path


def _good_frames(n=40):
    return synthetic_frames(np.full(n, 100.0), np.full(n, 250.0))


def _bad_inputs(tmp_path):
    text = tmp_path / "notes.mp4"
    text.write_text("not a video\n")
    avi = tmp_path / "good.avi"
    import imageio_ffmpeg

    gen = imageio_ffmpeg.write_frames(str(avi), (40, 300), pix_fmt_in="gray", pix_fmt_out="gray", codec="ffv1",
                                      fps=500, macro_block_size=1, ffmpeg_log_level="error")
    gen.send(None)
    for frame in _good_frames():
        gen.send(np.ascontiguousarray(frame))
    gen.close()
    nocodec = tmp_path / "nocodec.avi"
    nocodec.write_bytes(avi.read_bytes().replace(b"FFV1", b"ZZZZ"))
    sizes = tmp_path / "sizes"
    sizes.mkdir()
    for k, frame in enumerate(_good_frames(5)):
        iio.imwrite(sizes / f"f{k}.png", frame if k != 3 else frame[:-2])
    black = _tiff(tmp_path / "black.tif", np.zeros((40, 300, 40)))
    white = _tiff(tmp_path / "white.tif", np.full((40, 300, 40), 255))
    good = _tiff(tmp_path / "good.tif", _good_frames())
    short = _tiff(tmp_path / "short.tif", _good_frames(5))
    base = ["--fps", "500", "--mm-per-px", "0.1"]
    return [
        ("not a video", [str(text), *base], "is not a video"),
        ("missing codec", [str(nocodec), *base], "no decoder for its video codec"),
        ("changing size", [str(sizes), *base], "frame 3 is 40 x 298 px"),
        ("all black", [str(black), *base], "frame 0 is all black"),
        ("all white", [str(white), *base], "frame 0 is all white"),
        ("ROI outside", [str(good), *base, "--roi", "0:40,100:400"], "lies outside the 40 x 300 px frame"),
        ("no fps", [str(good), "--mm-per-px", "0.1"], "--fps is required"),
        ("too short", [str(short), *base], "less than one period of any LFO"),
    ]


def test_bad_inputs_end_in_one_line_and_exit_2(tmp_path, capsys):
    for label, args, message in _bad_inputs(tmp_path):
        out = tmp_path / f"{label.replace(' ', '_')}.h5"
        capsys.readouterr()
        assert cli.main(["camera", *args, "--out", str(out), "--quiet"]) == 2, label
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: ") and message in err, (label, err)
        assert not out.exists() and not part_path(out).exists(), label
    assert cli.main(["camera", str(tmp_path / "good.avi"), "--fps", "500", "--mm-per-px", "0.1",
                     "--out", str(tmp_path / "ok.h5"), "--quiet"]) == 0
    capsys.readouterr()
    assert cli.main(["render", str(tmp_path / "ok.h5"), "--out", str(tmp_path / "m.mp4"), "--quiet"]) == 2
    assert "holds no frames" in capsys.readouterr().err
    import imageio_ffmpeg

    with pytest.raises(UserError, match="has no libnothere encoder"):
        _require_encoder(imageio_ffmpeg.get_ffmpeg_exe(), "libnothere", tmp_path / "m.mp4")


# ---------------------------------------------------------------- the full round trip (slow)
SEEDS, RECORD_S = (1, 2, 3), 120.0
# measured by studies/camera_round_trip.py (studies/results/camera_round_trip.md), the same protocol;
# ± is the standard error of the seed mean
PLAIN_REASON = (
    "a bias, not scatter: f_LFO of the images +6.31 +- 0.19 % off the grains' 8.99 Hz (seeds 1-3). The image "
    "z_CM is the grains' through a filter whose gain rises with frequency (|H| 0.82 at 5 Hz, 0.95 at 9 Hz, 1.19 "
    "at 13 Hz; coherence 0.99 at f_LFO): the row average saturates where grains stack in depth and under-weights "
    "the dense plug. The spectra's maximum bin is the same; the Langevin fit's peak moves with the tilt "
    "(omega 57.5 -> 61.4 1/s, eta 15.9 -> 19.3 1/s). Read with --unstack: +1.64 +- 0.11 %")
DEFECTS_REASON = ("the same bias with blur 1 px, noise 0.05, lighting 0.3 and jitter: +5.74 +- 0.30 % (seeds 1 and 3; "
                  "seed 2's defect movie was not made)")
OFFSET_REASON = ("paper Fig. 4: the image over-predicts z_CM. Measured: the image's mean z_CM is 0.474 +- 0.001 mm "
                 "below the grains' (+0.021 mm with --unstack): the dense plug floats over a gas, and under-weighting "
                 "it pulls the image z_CM down; no over-prediction")
RAW_REASON = ("the raw z_CM(t) of images and grains correlate at 0.74 (0.95 below f_c): the under-weighted plug makes "
              "the near-plate gas's response at f0 3x stronger in the image; read with --unstack: 0.92")


@pytest.fixture(scope="module")
def round_trips(tmp_path_factory):
    """paper_figures.camera_round_trip on seeds 1-3 of the default scene, each 120 s at 500 fps after its
    transient (the paper's acquisition), H.264 at 10 px/mm clean and with every camera defect, read back
    plainly and with the line-of-sight correction: {reading: [the pair's numbers of each seed]}."""
    folder = tmp_path_factory.mktemp("round_trips")
    rows = [seed_rows(folder, seed, RECORD_S) for seed in SEEDS]
    return {reading: [r[reading] for r in rows] for reading in READINGS}


@pytest.mark.slow
@pytest.mark.parametrize("reading, bound", [
    pytest.param("plain", 0.02, marks=pytest.mark.xfail(strict=True, reason=PLAIN_REASON)),
    pytest.param("defects", 0.03, marks=pytest.mark.xfail(strict=True, reason=DEFECTS_REASON)),
    ("unstacked", 0.02), ("defects_unstacked", 0.03)])
def test_f_lfo_of_the_images_is_the_grains_over_seeds(round_trips, reading, bound):
    """f_LFO of the images within 2 % of the grains' (3 % with blur, noise, uneven lighting and jitter): the
    seed mean of d = f_image / f_grains - 1 and its standard error both inside the bound (|d| + 2 SE)."""
    d, se = over_seeds(round_trips[reading], "d")
    assert abs(d) + 2 * se <= bound, (d, se)


@pytest.mark.slow
@pytest.mark.parametrize("reading", ["plain", "defects", "unstacked", "defects_unstacked"])
def test_the_lowpassed_z_cm_of_the_images_follows_the_grains_above_0_9(round_trips, reading):
    """Below the analysis's f_c the two z_CM(t) correlate above 0.9 in every seed (measured 0.95; the raw
    signals of the plain reading less, 0.74: the test below)."""
    assert min(r["correlation_lowpassed"] for r in round_trips[reading]) > 0.9


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=OFFSET_REASON)
def test_the_image_over_predicts_the_mean_z_cm(round_trips):
    dz, se = over_seeds(round_trips["plain"], "dz_m")
    assert dz - 2 * se > 0.1 * Scene.default().grains.diameter


@pytest.mark.slow
@pytest.mark.parametrize("reading", [
    pytest.param("plain", marks=pytest.mark.xfail(strict=True, reason=RAW_REASON)), "unstacked"])
def test_the_raw_image_z_cm_follows_the_grains_above_0_9(round_trips, reading):
    """The raw z_CM(t) signals correlate above 0.9 in every seed (with the line-of-sight correction,
    measured 0.92)."""
    assert min(r["correlation"] for r in round_trips[reading]) > 0.9
