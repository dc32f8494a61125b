"""Frames of a particle run drawn as a camera sees the column through its front wall.

An orthographic projection along y (the camera looks along +y; a grain nearer the front wall
y = 0 hides one behind it): each sphere of radius R is a disc shaded as a Lambertian sphere
lit from the front, upper left (brightness AMBIENT + (1 − AMBIENT) max(0, n·l)), with an
anti-aliased rim; the plate is a uniform grey band below its top surface a0 sin(2π f0 t);
the background is dark. Image row r covers heights z_top − (r, r + 1)/S, column c covers
x = (c − margin, c + 1 − margin)/S, with S the scale in px/m; width and height are even (what
H.264's 4:2:0 needs).

Optional camera defects, seeded and reproducible frame by frame: Gaussian blur (σ in px),
additive Gaussian noise (σ as a fraction of full scale), uneven lighting (a multiplicative
field falling linearly from 1 to 1 − a across the frame's diagonal) and a jitter of the whole
frame by −1, 0 or +1 px in each direction.

Writers: ``.mp4`` (H.264, near-lossless), ``.avi`` (FFV1, lossless), ``.tif`` / ``.tiff``
(multi-page, tifffile), or a folder of PNG files; all 8-bit greyscale, streamed in chunks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numba as nb
import numpy as np

from lfo.core.errors import UserError

AMBIENT = 0.15
PLATE_LEVEL = 0.7
LIGHT = np.array([-0.35, 0.45, 0.82])      # (x, z, towards the camera), normalised below
LIGHT = LIGHT / np.linalg.norm(LIGHT)
CHUNK = 64
VIDEO_SUFFIXES = (".mp4", ".avi")
TIFF_SUFFIXES = (".tif", ".tiff")


@dataclass(frozen=True)
class Camera:
    """Geometry and defects of the rendered frames (SI, except px and grey fractions)."""

    px_per_m: float
    width: float            # container width along x (m)
    z_bottom: float         # height at the frame's bottom edge (m, plate's mean frame)
    z_top: float            # height at the frame's top edge (m)
    margin_px: int = 2      # dark columns either side of the column
    blur_px: float = 0.0
    noise: float = 0.0
    lighting: float = 0.0
    jitter: bool = False
    seed: int = 0

    @classmethod
    def for_scene(cls, scene, px_per_mm: float = 10.0, top: float | None = None, **defects) -> Camera:
        """The column from 2 mm below the plate's lowest position up to ``top`` (m; default
        the lid at container.height)."""
        if not (px_per_mm > 0 and math.isfinite(px_per_mm)):
            raise UserError(f"--px-per-mm {px_per_mm!r}; allowed: > 0")
        for name in ("blur_px", "noise", "lighting"):
            value = defects.get(name, 0.0)
            if not (value >= 0 and math.isfinite(value)) or (name == "lighting" and value >= 1):
                raise UserError(f"--{name.split('_')[0]} {value!r}; allowed: >= 0" + (" and < 1" if name == "lighting" else ""))
        z_top = scene.container.height if top is None else top
        return cls(px_per_m=px_per_mm * 1e3, width=scene.container.width_x,
                   z_bottom=-scene.driving.amplitude - 2e-3, z_top=z_top, **defects)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns), both even."""
        rows = math.ceil((self.z_top - self.z_bottom) * self.px_per_m - 1e-6)
        cols = math.ceil(self.width * self.px_per_m - 1e-6) + 2 * self.margin_px
        return rows + rows % 2, cols + cols % 2

    @property
    def m_per_px(self) -> float:
        return 1.0 / self.px_per_m

    def plate_row(self, plate_z) -> np.ndarray:
        """The plate's top surface in edge coordinates (rows from the frame's top edge)."""
        return (self.z_top - np.asarray(plate_z)) * self.px_per_m


@nb.njit(cache=True)
def _paint(image, cx, cz, depth_order, radius, light, ambient):
    """Paint shaded discs (centres cx, cz in px, edge coordinates) far to near onto image."""
    rows, cols = image.shape
    lx, lz, ly = light[0], light[1], light[2]
    for k in depth_order:
        x0, z0 = cx[k], cz[k]
        c_lo = max(int(math.floor(x0 - radius - 1)), 0)
        c_hi = min(int(math.ceil(x0 + radius + 1)), cols)
        r_lo = max(int(math.floor(z0 - radius - 1)), 0)
        r_hi = min(int(math.ceil(z0 + radius + 1)), rows)
        for r in range(r_lo, r_hi):
            dz = (r + 0.5 - z0) / radius
            for c in range(c_lo, c_hi):
                dx = (c + 0.5 - x0) / radius
                rho2 = dx * dx + dz * dz
                cover = min(max((1.0 - math.sqrt(rho2)) * radius + 0.5, 0.0), 1.0)
                if cover <= 0.0:
                    continue
                nf = math.sqrt(max(1.0 - rho2, 0.0))
                shade = ambient + (1.0 - ambient) * max(dx * lx - dz * lz + nf * ly, 0.0)
                image[r, c] = cover * shade + (1.0 - cover) * image[r, c]


def render_chunk(camera: Camera, positions: np.ndarray, plate_z: np.ndarray, radius: float,
                 frame_index: np.ndarray) -> np.ndarray:
    """8-bit frames (k, rows, cols) of positions (k, N, 3) (m) with the plate at plate_z (k,) (m)."""
    rows, cols = camera.shape
    pad = 1 if camera.jitter else 0
    s = camera.px_per_m
    out = np.empty((len(positions), rows, cols), dtype=np.uint8)
    edge_rows = np.arange(rows + 2 * pad)[:, None] - pad
    light_field = _lighting(camera, rows, cols)
    for i, (pos, zp, n) in enumerate(zip(positions, plate_z, frame_index)):
        rng = np.random.default_rng([camera.seed, int(n)])
        image = np.zeros((rows + 2 * pad, cols + 2 * pad))
        plate_top = camera.plate_row(zp)
        plate_cover = np.clip(edge_rows + 1.0 - plate_top, 0.0, 1.0)          # rows below the plate's top
        image[:, pad + camera.margin_px: pad + cols - camera.margin_px - cols % 2] = PLATE_LEVEL * plate_cover
        cx = pad + camera.margin_px + pos[:, 0].astype(np.float64) * s
        cz = pad + (camera.z_top - pos[:, 2].astype(np.float64)) * s
        _paint(image, cx, cz, np.argsort(-pos[:, 1]), radius * s, LIGHT, AMBIENT)
        if pad:
            dr, dc = rng.integers(-1, 2, size=2)
            image = image[pad + dr: pad + dr + rows, pad + dc: pad + dc + cols]
        if camera.blur_px > 0:
            from scipy.ndimage import gaussian_filter

            image = gaussian_filter(image, camera.blur_px, mode="nearest")
        if light_field is not None:
            image = image * light_field
        if camera.noise > 0:
            image = image + rng.normal(0.0, camera.noise, image.shape)
        out[i] = np.clip(np.rint(image * 255.0), 0, 255)
    return out


def grain_fill(camera: Camera, radius: float, level: float, positions: int = 16) -> float:
    """κ of ``lfo camera --unstack`` for frames of ``camera``: the fraction of a lone grain's disc,
    π (R S)², whose pixels are brighter than ``level`` (the reader's threshold, 8-bit grey), in
    clean frames, averaged over ``positions`` sub-pixel placements. Below 1 because the shading
    leaves the grain's dark limb under the threshold."""
    import dataclasses

    clean = dataclasses.replace(camera, blur_px=0.0, noise=0.0, lighting=0.0, jitter=False)
    rng = np.random.default_rng(0)
    pos = np.zeros((positions, 1, 3), dtype=np.float32)
    pos[:, 0, 0] = 0.5 * camera.width + rng.uniform(0, 1, positions) / camera.px_per_m
    pos[:, 0, 2] = 0.5 * (camera.z_top + max(camera.z_bottom, 0.0)) + rng.uniform(0, 1, positions) / camera.px_per_m
    frames = render_chunk(clean, pos, np.full(positions, camera.z_bottom - 1.0), radius, np.arange(positions))
    return float(np.count_nonzero(frames > level) / (positions * math.pi * (radius * camera.px_per_m) ** 2))


def _lighting(camera: Camera, rows: int, cols: int):
    if camera.lighting <= 0:
        return None
    u = (np.arange(cols) + 0.5) / cols
    v = (np.arange(rows) + 0.5) / rows
    return 1.0 - camera.lighting * 0.5 * (u[None, :] + v[:, None])


def render_run(run_path, out, camera_options: dict, fps: float | None = None, progress: bool = True) -> dict:
    """Render every stored frame of a particle run to ``out`` (video, TIFF or folder).

    Returns {"frames", "seconds" (wall clock of rendering alone), "fps_render", "shape", "out"}.
    """
    from lfo.core.progress import progress_bar

    from lfo.core.runfile import RunFile

    with RunFile(run_path) as rf:
        times = rf.frame_times
        if times.size == 0:
            raise UserError(f"{str(run_path)!r} holds no frames; run `lfo particles` with --frames RATE")
        scene = rf.scene
        camera = Camera.for_scene(scene, **camera_options)
        rate = 1.0 / np.median(np.diff(times)) if times.size > 1 else scene.run.sample_rate
        fps = rate if fps is None else fps
        if not (fps > 0 and math.isfinite(fps)):
            raise UserError(f"--fps {fps!r}; allowed: > 0")
        plate = scene.driving.amplitude * np.sin(scene.omega0 * times)
        writer = FrameWriter(out, camera.shape, fps)
        busy = 0.0
        try:
            with progress_bar(total=times.size, unit="frame", disable=not progress) as bar:
                for start in range(0, times.size, CHUNK):
                    stop = min(start + CHUNK, times.size)
                    positions = rf.frame_positions(start, stop)
                    tic = time.perf_counter()
                    frames = render_chunk(camera, positions, plate[start:stop], scene.radius,
                                          np.arange(start, stop))
                    busy += time.perf_counter() - tic
                    writer.write(frames)
                    bar.update(stop - start)
        except BaseException:
            writer.abort()
            raise
        writer.close()
    return {"frames": int(times.size), "seconds": busy, "fps_render": times.size / max(busy, 1e-12),
            "shape": camera.shape, "out": str(out), "camera": camera, "frame_rate": rate}


class FrameWriter:
    """Streams 8-bit greyscale frames to a video, a multi-page TIFF or a folder of PNGs."""

    def __init__(self, out, shape: tuple[int, int], fps: float):
        self.out = Path(out)
        self.shape = shape
        self.count = 0
        suffix = self.out.suffix.lower()
        if not self.out.parent.is_dir():
            raise UserError(f"cannot write {str(self.out)!r}: directory {str(self.out.parent)!r} does not exist")
        if suffix in VIDEO_SUFFIXES:
            self.kind = "video"
            try:
                import imageio_ffmpeg
            except ImportError:
                raise UserError("writing a video needs imageio-ffmpeg: pip install 'granular-lfo[video]'") from None
            codec, params = (("libx264", ["-crf", "8", "-preset", "veryfast"]) if suffix == ".mp4"
                             else ("ffv1", []))
            _require_encoder(imageio_ffmpeg.get_ffmpeg_exe(), codec, self.out)
            self.codec = codec
            self._gen = imageio_ffmpeg.write_frames(str(self.out), (shape[1], shape[0]), fps=fps,
                                                    pix_fmt_in="gray", codec=codec, macro_block_size=1,
                                                    pix_fmt_out="yuv420p" if suffix == ".mp4" else "gray",
                                                    output_params=params, ffmpeg_log_level="error")
            self._gen.send(None)
        elif suffix in TIFF_SUFFIXES:
            self.kind = "tiff"
            import tifffile

            self._tif = tifffile.TiffWriter(self.out, bigtiff=True)
        elif suffix == "":
            self.kind = "folder"
            self.out.mkdir(exist_ok=True)
        else:
            raise UserError(f"--out {str(self.out)!r}: allowed a video (.mp4, .avi), a TIFF (.tif) or a folder")

    def write(self, frames: np.ndarray) -> None:
        if self.kind == "video":
            for frame in frames:
                self._gen.send(np.ascontiguousarray(frame))
        elif self.kind == "tiff":
            for frame in frames:
                self._tif.write(frame, contiguous=True)
        else:
            import imageio.v3 as iio

            for i, frame in enumerate(frames, start=self.count):
                iio.imwrite(self.out / f"frame_{i:06d}.png", frame)
        self.count += len(frames)

    def close(self) -> None:
        if self.kind == "video":
            self._gen.close()
            if self.count and not (self.out.exists() and self.out.stat().st_size > 0):
                raise UserError(f"ffmpeg wrote nothing to {str(self.out)!r} with codec {self.codec}; "
                                "write .avi (FFV1), .tif or a folder instead")
        elif self.kind == "tiff":
            self._tif.close()

    def abort(self) -> None:
        """Close and remove a video or TIFF left unfinished."""
        try:
            self.close()
        finally:
            if self.kind != "folder" and self.out.exists():
                self.out.unlink()


def _require_encoder(ffmpeg: str, codec: str, out: Path) -> None:
    """A UserError when imageio-ffmpeg's ffmpeg cannot encode ``codec`` (ffmpeg would fail silently)."""
    import subprocess

    listing = subprocess.run([ffmpeg, "-hide_banner", "-encoders"], capture_output=True, text=True).stdout
    if not any(line.split()[1:2] == [codec] for line in listing.splitlines() if line.strip()):
        raise UserError(f"cannot write {str(out)!r}: the ffmpeg of imageio-ffmpeg has no {codec} encoder; "
                        "write .avi (FFV1), .tif or a folder of PNGs instead")
