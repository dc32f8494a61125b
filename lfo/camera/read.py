"""Streaming readers of a camera's frames: chunks of greyscale frames, bounded memory.

``open_frames(path)`` gives a :class:`FrameSource`; iterating it yields arrays (k, rows, cols)
of at most ``chunk`` frames, uint8 or uint16, whatever the input holds:

- a video (``.mp4``, ``.avi``, ``.mov``, ``.mkv`` and whatever else ffmpeg reads), decoded by
  imageio-ffmpeg's ffmpeg straight to 8-bit grey on one thread;
- a multi-page TIFF (``.tif``, ``.tiff``; tifffile), page by page;
- a folder of PNG, JPG or BMP frames (imageio v3), in the order of their names.

Colour frames become grey as the mean of their channels. Anything that is not such an input,
a video codec ffmpeg has no decoder for and frames of changing size are
:class:`lfo.core.errors.UserError`\\ s naming the file and, where it applies, the frame.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from lfo.core.errors import UserError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp")
TIFF_SUFFIXES = (".tif", ".tiff")
DEFAULT_CHUNK = 128


class CameraInputError(UserError):
    """A camera input that cannot be read as frames."""


class FrameSource:
    """Frames of one input, read chunk by chunk; ``shape`` (rows, cols) is known after the first chunk."""

    def __init__(self, path, chunk: int = DEFAULT_CHUNK):
        self.path = Path(path)
        self.chunk = chunk
        self.shape: tuple[int, int] | None = None
        if not self.path.exists():
            raise CameraInputError(f"{str(self.path)!r} does not exist")
        if self.path.is_dir():
            self.kind = "folder"
            self._files = sorted(p for p in self.path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
            if not self._files:
                raise CameraInputError(f"folder {str(self.path)!r} holds no PNG, JPG or BMP frames")
        elif self.path.suffix.lower() in TIFF_SUFFIXES:
            self.kind = "tiff"
        elif self.path.suffix.lower() in IMAGE_SUFFIXES:
            raise CameraInputError(f"{str(self.path)!r} is a single image; give the folder of frames, a "
                                   "multi-page TIFF or a video")
        else:
            self.kind = "video"

    def __iter__(self):
        """Chunks (k, rows, cols); a backend yields single frames (2-D) or whole chunks (3-D)."""
        frames = {"folder": self._folder, "tiff": self._tiff, "video": self._video}[self.kind]()
        batch, index = [], 0
        for frame in frames:
            if frame.ndim == 3 and frame.shape[-1] not in (3, 4):      # a chunk of grey frames
                self._check_size(frame.shape[1:], index)
                index += len(frame)
                yield _grey(frame)
                continue
            frame = _grey(frame)
            self._check_size(frame.shape, index)
            batch.append(frame)
            index += 1
            if len(batch) == self.chunk:
                yield np.stack(batch)
                batch = []
        if batch:
            yield np.stack(batch)

    def _check_size(self, shape, index: int) -> None:
        if self.shape is None:
            self.shape = tuple(shape)
        elif tuple(shape) != self.shape:
            raise CameraInputError(f"{str(self.path)!r}: frame {index} is {_size(shape)} px, the "
                                   f"frames before it {_size(self.shape)} px; all frames must have one size")

    def _folder(self):
        import imageio.v3 as iio

        for file in self._files:
            try:
                yield iio.imread(file)
            except (OSError, ValueError) as exc:
                raise CameraInputError(f"{str(file)!r} is not a readable image ({_first_line(exc)})") from None

    def _tiff(self):
        import tifffile

        try:
            tif = tifffile.TiffFile(self.path)
        except (OSError, ValueError, tifffile.TiffFileError) as exc:
            raise CameraInputError(f"{str(self.path)!r} is not a readable TIFF ({_first_line(exc)})") from None
        with tif:
            series = tif.series[0]
            if (len(tif.series) == 1 and series.dataoffset is not None and len(series.shape) == 3
                    and series.dtype.kind == "u"):
                # one contiguous uncompressed stack: map it and hand out chunks without per-page overhead
                stack = np.memmap(self.path, dtype=series.dtype, mode="r", offset=series.dataoffset,
                                  shape=series.shape)
                for start in range(0, len(stack), self.chunk):
                    yield np.array(stack[start:start + self.chunk])
                return
            for page in tif.pages:
                yield page.asarray()

    def _video(self):
        try:
            import imageio_ffmpeg
        except ImportError:
            raise CameraInputError("reading a video needs imageio-ffmpeg: pip install 'granular-lfo[video]'") from None
        gen = imageio_ffmpeg.read_frames(str(self.path), pix_fmt="gray", bits_per_pixel=8,
                                         input_params=["-threads", "1"])
        try:
            meta = next(gen)
        except (OSError, RuntimeError) as exc:
            raise _video_error(self.path, exc) from None
        width, height = meta["size"]
        try:
            for raw in gen:
                yield np.frombuffer(raw, dtype=np.uint8).reshape(height, width)
        except (OSError, RuntimeError) as exc:
            raise _video_error(self.path, exc) from None
        finally:
            gen.close()


def open_frames(path, chunk: int = DEFAULT_CHUNK) -> FrameSource:
    return FrameSource(path, chunk)


def _grey(frame: np.ndarray) -> np.ndarray:
    """A grey frame (rows, cols) or chunk (k, rows, cols) as it is; a colour frame as its channels' mean."""
    if frame.ndim == 3 and frame.shape[-1] in (3, 4):
        frame = frame[..., :3].mean(axis=-1).astype(frame.dtype)
    if frame.ndim not in (2, 3):
        raise CameraInputError(f"a frame of shape {frame.shape}; allowed: grey (rows, cols) or colour (rows, cols, 3|4)")
    if frame.dtype.kind not in "ub":
        raise CameraInputError(f"frames of type {frame.dtype}; allowed: 8- or 16-bit unsigned integers")
    return frame


def _size(shape) -> str:
    return f"{shape[1]} x {shape[0]}"


def _first_line(exc) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def _video_error(path: Path, exc: Exception) -> CameraInputError:
    text = str(exc)
    stream = re.search(r"Video: (\w+) \(([^)]*)\)", text)
    if "unknown codec" in text or "no decoder found" in text or re.search(r"Decoder .* not found", text):
        codec = f" ({stream.group(1)}, {stream.group(2).strip()})" if stream else ""
        return CameraInputError(f"{str(path)!r}: no decoder for its video codec{codec} in imageio-ffmpeg's ffmpeg; "
                                "convert it to uncompressed AVI, FFV1, H.264 or a TIFF stack")
    return CameraInputError(f"{str(path)!r} is not a video, image folder or TIFF this reader knows "
                            f"(ffmpeg: {_first_line(exc)})")
