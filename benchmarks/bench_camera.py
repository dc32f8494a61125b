"""Speed of the camera route: reading + profiling frames per second, and rendering frames per second.

    OMP_NUM_THREADS=1 python benchmarks/bench_camera.py [--frames 2000] [--repeats 3]

Reading + profiling: a 100 x 1500 px 8-bit greyscale acquisition (a 5 mm column at 20 px/mm,
75 mm tall: 300 shaded grains over a plate at random heights per frame), written once as H.264
(mp4), FFV1 and uncompressed (avi, what high-speed cameras export) and a multi-page TIFF, then
``lfo.camera.profile.measure`` end to end (decode, threshold, row counts, plate edge, plate fit,
z_CM, the run file written). ffmpeg decodes in its own process with one thread; the wall clock
is reported, and the CPU seconds of this process and of ffmpeg. The target: >= 2000 frames/s
(the paper's 2 min at 500 fps read in under 30 s).

Rendering: ``lfo.camera.render.render_chunk`` of the default scene's camera (10 px/mm,
54 x 1560 px) on N = 300 grains, clean and with every defect (blur, noise, lighting, jitter);
frames per second of rendering alone (encoding excluded).

Other processes on the machine share its cores: the load average is printed before and after.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from lfo.camera.profile import measure  # noqa: E402
from lfo.camera.render import Camera, render_chunk  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402


def acquisition_frames(n: int, rng) -> np.ndarray:
    """n frames of 1500 x 100 px: 300 grains (d = 1 mm) in the lowest 40 mm, the plate moving at 55.7 Hz."""
    camera = Camera(px_per_m=2e4, width=0.005, z_bottom=-0.006, z_top=0.069, margin_px=0)
    assert camera.shape == (1500, 100), camera.shape
    pos = np.empty((n, 300, 3), dtype=np.float32)
    pos[..., 0] = rng.uniform(5e-4, 4.5e-3, (n, 300))
    pos[..., 1] = rng.uniform(5e-4, 4.5e-3, (n, 300))
    pos[..., 2] = rng.uniform(0.01, 0.04, (n, 300))
    plate = 4e-3 * np.sin(2 * np.pi * 55.7 * np.arange(n) / 500.0)
    return render_chunk(camera, pos, plate, 5e-4, np.arange(n))


def cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def bench_reading(frames: np.ndarray, repeats: int, folder: Path) -> None:
    import imageio_ffmpeg
    import tifffile

    inputs = {}
    for name, codec, fmt in (("H.264 mp4", "libx264", "yuv420p"), ("FFV1 avi", "ffv1", "gray"),
                             ("raw avi", "rawvideo", "gray")):
        path = folder / f"acq_{codec}.{'mp4' if codec == 'libx264' else 'avi'}"
        gen = imageio_ffmpeg.write_frames(str(path), (100, 1500), pix_fmt_in="gray", pix_fmt_out=fmt, codec=codec,
                                          fps=500, macro_block_size=1, ffmpeg_log_level="error",
                                          output_params=["-crf", "8"] if codec == "libx264" else [])
        gen.send(None)
        for f in frames:
            gen.send(np.ascontiguousarray(f))
        gen.close()
        inputs[name] = path
    tifffile.imwrite(folder / "acq.tif", frames, bigtiff=True)
    inputs["TIFF"] = folder / "acq.tif"
    measure(inputs["TIFF"], folder / "warm.h5", fps=500, mm_per_px=0.05, overwrite=True, progress=False)  # compile
    print(f"reading + profiling {len(frames)} frames of 100 x 1500 px (median of {repeats}):")
    for name, path in inputs.items():
        walls, cpus, kids = [], [], []
        for _ in range(repeats):
            c0, k0, w0 = time.process_time(), cpu_children(), time.perf_counter()
            measure(path, folder / "cam.h5", fps=500, mm_per_px=0.05, overwrite=True, progress=False)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
            kids.append(cpu_children() - k0)
        wall, cpu, kid = (float(np.median(x)) for x in (walls, cpus, kids))
        size = path.stat().st_size / 1e6
        print(f"  {name:10s} {size:8.1f} MB  {len(frames) / wall:7.0f} frames/s wall  "
              f"(CPU {cpu:.2f} s here + {kid:.2f} s ffmpeg; {len(frames) / (cpu + kid):7.0f} frames per CPU-s)")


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
          f"python {platform.python_version()}; load average before {os.getloadavg()}")
    rng = np.random.default_rng(1)
    with tempfile.TemporaryDirectory() as tmp:
        bench_reading(acquisition_frames(args.frames, rng), args.repeats, Path(tmp))
    bench_rendering(args.repeats, 500, rng)
    print(f"load average after {os.getloadavg()}")


if __name__ == "__main__":
    main()
