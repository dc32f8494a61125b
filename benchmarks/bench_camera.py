"""Speed of the camera route: reading + profiling frames per second, and rendering frames per second.

    OMP_NUM_THREADS=1 taskset -c 0 python benchmarks/bench_camera.py [--frames 2000] [--repeats 3]

Reading + profiling: a 100 x 1500 px 8-bit greyscale acquisition (a 5 mm column at 20 px/mm,
75 mm tall: 300 shaded grains over a plate driven at 55.7 Hz, each grain on its own smooth
path, so that consecutive frames are alike as in a real recording), written once as H.264
(mp4, yuv420p, crf 8), FFV1 (avi), MJPEG (avi, q 2), uncompressed (avi: what high-speed
cameras export), a multi-page TIFF stack and a folder of PNGs. For each, the median of
``--repeats`` runs of

- decoding alone: ffmpeg (one thread) decoding into its null muxer (``-f null -``: no pixel
  conversion, no pipe) for a video, the frame reader (lfo.camera.read) alone for a TIFF or a folder;
- ``lfo.camera.profile.measure`` end to end (decode, threshold, row counts, plate edge, plate
  fit, z_CM, the run file written with its checkpoints);
- then ``lfo.camera.profile.reweigh``: a second reading (``--unstack``) from the last read's stored
  grain pixels, no frame decoded.

Reported: frames per CPU second (this process + ffmpeg's: the rate on one core, whatever else
the machine runs) and frames per wall second (meaningful on an idle core: run it under
``taskset -c 0``, which also puts ffmpeg on that core; the affinity is printed). The target:
>= 2000 frames/s on one core (the paper's 2 min at 500 fps read in under 30 s). A format whose
decoding alone is slower than that cannot meet it: the decoder bounds it, not the profiling.

Rendering: ``lfo.camera.render.render_chunk`` of the default scene's camera (10 px/mm,
54 x 1560 px) on N = 300 grains, clean and with every defect (blur, noise, lighting, jitter);
frames per second of rendering alone (encoding excluded).

Other processes on the machine share its cores: the load average is printed before and after.

Measured (2026-12-20, the 2-core VM, `taskset -c 0`, load average 20-24 from other jobs, so only the
per-CPU-second columns mean anything; frames per CPU second, medians of 3; decoding alone / read +
profile):

    H.264 mp4     612 /  450   no   decode-bound (libx264 High, yuv420p, crf 8, one decoding thread)
    FFV1 avi      662 /  561   no   decode-bound (range coder, one thread)
    MJPEG avi    1623 / 1086   no   decode-bound (the decoder alone is below 2000/s)
    raw avi      7826 / 2780   yes  (ffmpeg only copies; the pipe and the profile share the rest)
    TIFF stack  82443 / 15473  yes  (memory-mapped: the profile is the cost)
    PNG folder    486 /  441   no   decode-bound (zlib inflate in imageio/Pillow)

The reader is not what limits: ffmpeg decoding into its null muxer (no pixel conversion, no pipe)
is the bound, and asking it for grey (the Y plane of yuv input) costs 0-10 % on top. PyAV 18.1
(libavcodec in-process, thread_count = 1, the Y plane straight into numpy) decodes at the same
rate (H.264 556/s, FFV1 689/s, MJPEG 1883/s; raw AVI 29000/s, where the target is met already),
so it is not a dependency. H.264 decodes faster at a lower bitrate or without CABAC, but no
setting tried reaches 2000/s on one core: crf 18 826/s, crf 8 with -tune fastdecode 1240/s, crf
18 with -tune fastdecode 1469/s. A compressed video cannot reach 2000 frames/s on one core because
its decoder alone cannot; the paper's 2 min at 500 fps (60000 frames) is read in ~22 s from an
uncompressed AVI, ~4 s from a TIFF stack, ~130 s from H.264 (one core). Its second reading
(reweigh) runs at ~30000 frames per CPU second (2026-12-20, `taskset -c 0`, load 4-5): ~2 s.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from lfo.camera.profile import measure, reweigh  # noqa: E402
from lfo.camera.read import open_frames  # noqa: E402
from lfo.camera.render import Camera, render_chunk  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402

FPS = 500.0
#: (label, file name, ffmpeg encoder, output pixel format, encoder options)
VIDEOS = (("H.264 mp4", "acq.mp4", "libx264", "yuv420p", ["-crf", "8", "-preset", "veryfast"]),
          ("FFV1 avi", "acq_ffv1.avi", "ffv1", "gray", []),
          ("MJPEG avi", "acq_mjpeg.avi", "mjpeg", "yuvj420p", ["-q:v", "2"]),
          ("raw avi", "acq_raw.avi", "rawvideo", "gray", []))


def acquisition_frames(n: int, rng) -> np.ndarray:
    """n frames of 1500 x 100 px: 300 grains (d = 1 mm) moving on smooth paths in the lowest 45 mm
    (each coordinate a random mean plus two sinusoids of random frequency 2..40 Hz), the plate at 55.7 Hz."""
    camera = Camera(px_per_m=2e4, width=0.005, z_bottom=-0.006, z_top=0.069, margin_px=0)
    assert camera.shape == (1500, 100), camera.shape
    t = np.arange(n)[:, None] / FPS
    pos = np.empty((n, 300, 3), dtype=np.float32)
    for axis, (lo, hi, swing) in enumerate(((1e-3, 4e-3, 0.5e-3), (1e-3, 4e-3, 0.5e-3), (0.012, 0.035, 4e-3))):
        mean = rng.uniform(lo, hi, 300)
        wave = sum(swing * np.sin(2 * np.pi * rng.uniform(2, 40, 300) * t + rng.uniform(0, 2 * np.pi, 300))
                   for _ in range(2))
        pos[..., axis] = mean + wave
    plate = 4e-3 * np.sin(2 * np.pi * 55.7 * t[:, 0])
    return render_chunk(camera, pos, plate, 5e-4, np.arange(n))


def write_inputs(frames: np.ndarray, folder: Path) -> dict:
    import imageio.v3 as iio
    import imageio_ffmpeg
    import tifffile

    inputs = {}
    for label, name, codec, fmt, params in VIDEOS:
        path = folder / name
        gen = imageio_ffmpeg.write_frames(str(path), frames.shape[:0:-1], pix_fmt_in="gray", pix_fmt_out=fmt,
                                          codec=codec, fps=FPS, macro_block_size=1, ffmpeg_log_level="error",
                                          output_params=params)
        gen.send(None)
        for f in frames:
            gen.send(np.ascontiguousarray(f))
        gen.close()
        inputs[label] = path
    tifffile.imwrite(folder / "acq.tif", frames, bigtiff=True)
    inputs["TIFF stack"] = folder / "acq.tif"
    pngs = folder / "pngs"
    pngs.mkdir()
    for k, f in enumerate(frames):
        iio.imwrite(pngs / f"frame_{k:06d}.png", f)
    inputs["PNG folder"] = pngs
    return inputs


def cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(call, repeats: int) -> tuple[float, float]:
    """Medians of (wall s, CPU s of this process and its children) over ``repeats`` calls."""
    walls, cpus = [], []
    for _ in range(repeats):
        c0, k0, w0 = time.process_time(), cpu_children(), time.perf_counter()
        call()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0 + cpu_children() - k0)
    return float(np.median(walls)), float(np.median(cpus))


def decode_only(path: Path):
    """Decoding alone: ffmpeg (one thread) into its null muxer, or the frame reader."""
    if path.is_dir() or path.suffix == ".tif":
        return lambda: [chunk.max() for chunk in open_frames(path)]      # touches every pixel
    import imageio_ffmpeg

    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-nostdin", "-loglevel", "error", "-threads", "1", "-i", str(path),
           "-threads", "1", "-f", "null", "-"]
    return lambda: subprocess.run(cmd, check=True)


def bench_reading(frames: np.ndarray, repeats: int, folder: Path) -> None:
    inputs = write_inputs(frames, folder)
    n = len(frames)
    measure(inputs["TIFF stack"], folder / "warm.h5", fps=FPS, mm_per_px=0.05, overwrite=True, progress=False)
    print(f"reading + profiling {n} frames of 100 x 1500 px (median of {repeats}; frames/s per CPU second "
          "= on one core):")
    print(f"  {'input':11s} {'MB':>7s}  {'decode alone':>12s}  {'read + profile':>14s}  {'wall':>7s}  "
          f"{'decode share':>12s}  >= 2000/s")
    for label, path in inputs.items():
        _, decode_cpu = timed(decode_only(path), repeats)
        wall, cpu = timed(lambda: measure(path, folder / "cam.h5", fps=FPS, mm_per_px=0.05, overwrite=True,
                                          progress=False), repeats)
        size = (sum(p.stat().st_size for p in path.iterdir()) if path.is_dir() else path.stat().st_size) / 1e6
        print(f"  {label:11s} {size:7.1f}  {n / decode_cpu:10.0f}/s  {n / cpu:12.0f}/s  {n / wall:5.0f}/s  "
              f"{min(decode_cpu / cpu, 1):11.0%}  {'yes' if n / cpu >= 2000 else 'no'}")
    wall, cpu = timed(lambda: reweigh(folder / "cam.h5", folder / "unstacked.h5", 0.78, overwrite=True), repeats)
    print(f"  the second reading from the first one's stored grain pixels (reweigh, --unstack 0.78): "
          f"{n / cpu:.0f}/s per CPU second, {n / wall:.0f}/s wall")


def bench_rendering(repeats: int, n: int, rng) -> None:
    scene = Scene.default()
    pos = np.empty((n, 300, 3), dtype=np.float32)
    pos[..., 0] = rng.uniform(5e-4, 4.5e-3, (n, 300))
    pos[..., 1] = rng.uniform(5e-4, 4.5e-3, (n, 300))
    pos[..., 2] = rng.uniform(0.005, 0.03, (n, 300))
    plate = 4e-3 * np.sin(2 * np.pi * 55.7 * np.arange(n) / 500.0)
    print(f"rendering {n} frames of N = 300 (median of {repeats}):")
    for label, defects in (("clean", {}), ("blur+noise+lighting+jitter",
                                           dict(blur_px=1.0, noise=0.05, lighting=0.3, jitter=True))):
        camera = Camera.for_scene(scene, 10.0, **defects)
        render_chunk(camera, pos[:2], plate[:2], scene.radius, np.arange(2))     # compile
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            render_chunk(camera, pos, plate, scene.radius, np.arange(n))
            times.append(time.perf_counter() - t0)
        rows, cols = camera.shape
        print(f"  {label:28s} {cols} x {rows} px  {n / float(np.median(times)):7.0f} frames/s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}; this process on cores {sorted(os.sched_getaffinity(0))}, "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}, ffmpeg -threads 1; "
          f"load average before {os.getloadavg()}")
    rng = np.random.default_rng(1)
    with tempfile.TemporaryDirectory() as tmp:
        bench_reading(acquisition_frames(args.frames, rng), args.repeats, Path(tmp))
    bench_rendering(args.repeats, 500, rng)
    print(f"load average after {os.getloadavg()}")


if __name__ == "__main__":
    main()
