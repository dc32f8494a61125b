"""Streaming readers of a camera's frames: chunks of greyscale frames, bounded memory.

``open_frames(path, chunk, start)`` gives a :class:`FrameSource`; iterating it yields arrays
(k, rows, cols) of at most ``chunk`` frames, uint8 or uint16, whatever the input holds, from
frame ``start`` on (what a resumed read needs):

- a video (``.mp4``, ``.avi``, ``.mov``, ``.mkv`` and whatever else ffmpeg reads): imageio-ffmpeg's
  ffmpeg decodes it on one thread straight to 8-bit grey raw frames (every decoded frame, none
  duplicated or dropped: ``-fps_mode passthrough``), read from its pipe ``chunk`` frames at a
  time into one array; frames before ``start`` are decoded and dropped inside ffmpeg;
- a multi-page TIFF (``.tif``, ``.tiff``; tifffile): one contiguous uncompressed stack is
  memory-mapped and handed out as read-only views of the file, any other TIFF page by page;
- a folder of PNG, JPG or BMP frames (imageio v3), in the order of their names.

Chunks are never reused, so a consumer may keep one.

Colour frames become grey as the mean of their channels. Anything that is not such an input,
a video codec ffmpeg has no decoder for and frames of changing size are
:class:`lfo.core.errors.UserError`\\ s naming the file and, where it applies, the frame.
"""

from __future__ import annotations

import functools
import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from lfo.core.errors import UserError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp")
TIFF_SUFFIXES = (".tif", ".tiff")
DEFAULT_CHUNK = 128


class CameraInputError(UserError):
    """A camera input that cannot be read as frames."""


class FrameSource:
    """Frames ``start``, ``start`` + 1, ... of one input, read chunk by chunk; ``shape`` (rows, cols) is
    known after the first chunk."""

    def __init__(self, path, chunk: int = DEFAULT_CHUNK, start: int = 0):
        self.path = Path(path)
        self.chunk = chunk
        self.start = start
        self.shape: tuple[int, int] | None = None
        self._pages_file = None         # a TIFF read page by page: the file its layout check opened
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
            self._video_info = _probe_video(_ffmpeg(), self.path)    # not a video: fails here

    def __iter__(self):
        """Chunks (k, rows, cols): whole chunks from the video and TIFF-stack readers, single frames
        (grey or colour) from the others, gathered here."""
        if self.kind == "video":
            chunks = self._video()
        elif self.kind == "tiff" and (stack := self._tiff_stack) is not None:
            chunks = (stack[i:i + self.chunk] for i in range(self.start, len(stack), self.chunk))
        else:
            chunks = self._gather(self._folder() if self.kind == "folder" else self._tiff_pages())
        index = self.start
        for block in chunks:
            self._check_size(block.shape[1:], index)
            index += len(block)
            yield block

    def _gather(self, frames):
        """Single frames (grey or colour) as grey chunks of ``chunk`` frames."""
        batch, index = [], self.start
        for frame in frames:
            frame = _grey(frame)
            self._check_size(frame.shape, index)
            batch.append(frame)
            index += 1
            if len(batch) == self.chunk:
                yield np.stack(batch)
                batch = []
        if batch:
            yield np.stack(batch)

    def frames_hint(self) -> int | None:
        """The number of frames in the input, for a progress bar: exact for a folder and a TIFF stack,
        duration x frame rate from the container for a video, None where it is not cheap to know."""
        if self.kind == "folder":
            return len(self._files)
        if self.kind == "tiff":
            stack = self._tiff_stack
            return None if stack is None else len(stack)
        text = self._video_info[2]
        duration = re.search(r"Duration: (\d+):(\d+):(\d+(?:\.\d*)?)", text)
        rate = re.search(r"Video: .*?, (\d+(?:\.\d*)?) (?:fps|tbr)", text)
        if not (duration and rate):
            return None
        h, m, sec = (float(g) for g in duration.groups())
        return int(round((3600 * h + 60 * m + sec) * float(rate.group(1))))

    def _check_size(self, shape, index: int) -> None:
        if self.shape is None:
            self.shape = tuple(shape)
        elif tuple(shape) != self.shape:
            raise CameraInputError(f"{str(self.path)!r}: frame {index} is {_size(shape)} px, the "
                                   f"frames before it {_size(self.shape)} px; all frames must have one size")

    def _folder(self):
        import imageio.v3 as iio

        for file in self._files[self.start:]:
            try:
                yield iio.imread(file)
            except (OSError, ValueError) as exc:
                raise CameraInputError(f"{str(file)!r} is not a readable image ({_first_line(exc)})") from None

    def _open_tiff(self):
        import tifffile

        try:
            return tifffile.TiffFile(self.path)
        except (OSError, ValueError, tifffile.TiffFileError) as exc:
            raise CameraInputError(f"{str(self.path)!r} is not a readable TIFF ({_first_line(exc)})") from None

    @functools.cached_property
    def _tiff_stack(self):
        """One contiguous uncompressed stack of grey frames, memory-mapped (chunks are views of the
        file: no per-page overhead, no copy); None for any other TIFF, whose open file the first
        page-by-page read takes over. The file is opened once for the frame count and the frames."""
        tif = self._open_tiff()
        try:
            series = tif.series[0]
            if not (len(tif.series) == 1 and series.dataoffset is not None and len(series.shape) == 3
                    and series.dtype.kind == "u"):
                self._pages_file, tif = tif, None
                return None
            return np.memmap(self.path, dtype=series.dtype, mode="r", offset=series.dataoffset, shape=series.shape)
        finally:
            if tif is not None:
                tif.close()

    def _tiff_pages(self):
        tif, self._pages_file = self._pages_file or self._open_tiff(), None
        with tif:
            for page in tif.pages[self.start:]:
                yield page.asarray()

    def _video(self):
        """Chunks decoded by ffmpeg (one thread) straight to 8-bit grey, read from its pipe in blocks."""
        rows, cols, _ = self._video_info
        skip = ["-vf", f"trim=start_frame={self.start}"] if self.start else []
        cmd = [_ffmpeg(), "-nostdin", "-hide_banner", "-loglevel", "error", "-threads", "1", "-i", str(self.path),
               "-map", "0:v:0", "-threads", "1", *skip, "-fps_mode", "passthrough", "-f", "rawvideo",
               "-pix_fmt", "gray", "pipe:1"]
        with tempfile.TemporaryFile() as log:
            process = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=log,
                                       start_new_session=True)   # Ctrl-C reaches this process alone
            try:
                _widen_pipe(process.stdout)
                frame_bytes = rows * cols
                while True:
                    block = np.empty((self.chunk, rows, cols), dtype=np.uint8)
                    got = _read_into(process.stdout, memoryview(block).cast("B"))
                    if got % frame_bytes:
                        raise _video_error(self.path, _log_text(process, log) or
                                           f"the stream ends inside frame {self.start + got // frame_bytes}")
                    if got:
                        yield block[: got // frame_bytes]
                    if got < block.nbytes:
                        break
                if process.wait() != 0:
                    raise _video_error(self.path, _log_text(process, log))
            finally:
                if process.poll() is None:
                    process.kill()
                process.stdout.close()
                process.wait()


def _ffmpeg() -> str:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise CameraInputError("reading a video needs imageio-ffmpeg: pip install 'granular-lfo[video]'") from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def _probe_video(ffmpeg: str, path: Path) -> tuple[int, int, str]:
    """(rows, cols) of the first video stream and ffmpeg's description of the input."""
    text = subprocess.run([ffmpeg, "-nostdin", "-hide_banner", "-i", str(path)], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, errors="replace").stderr
    stream = re.search(r"Stream #\S+.*?: Video: (.*)", text)
    size = re.search(r"(?<!\w)([1-9]\d*)x([1-9]\d*)(?!\w)", stream.group(1)) if stream else None
    if size is None:
        raise _video_error(path, text)
    return int(size.group(2)), int(size.group(1)), text


def _widen_pipe(pipe) -> None:
    """Let the pipe hold up to 1 MiB (Linux), so that ffmpeg and this process trade big blocks."""
    try:
        import fcntl

        fcntl.fcntl(pipe.fileno(), getattr(fcntl, "F_SETPIPE_SZ", 1031), 1 << 20)
    except (ImportError, OSError):
        pass


def _read_into(pipe, buffer: memoryview) -> int:
    """Fill ``buffer`` from ``pipe`` until it is full or the pipe ends; the bytes read."""
    got = 0
    while got < len(buffer):
        n = pipe.readinto(buffer[got:])
        if not n:
            break
        got += n
    return got


def _log_text(process, log) -> str:
    process.wait()
    log.seek(0)
    return log.read().decode(errors="replace")


def open_frames(path, chunk: int = DEFAULT_CHUNK, start: int = 0) -> FrameSource:
    return FrameSource(path, chunk, start)


def _grey(frame: np.ndarray) -> np.ndarray:
    """A grey frame (rows, cols) as it is; a colour frame (rows, cols, 3|4) as its channels' mean."""
    if frame.ndim == 3 and frame.shape[-1] in (3, 4):
        frame = frame[..., :3].mean(axis=-1).astype(frame.dtype)
    if frame.ndim != 2:
        raise CameraInputError(f"a frame of shape {frame.shape}; allowed: grey (rows, cols) or colour (rows, cols, 3|4)")
    if frame.dtype.kind not in "ub":
        raise CameraInputError(f"frames of type {frame.dtype}; allowed: 8- or 16-bit unsigned integers")
    return frame


def _size(shape) -> str:
    return f"{shape[1]} x {shape[0]}"


def _first_line(exc) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no output"


def _video_error(path: Path, text: str) -> CameraInputError:
    """The one-line error for a video ffmpeg cannot decode, from its log ``text``."""
    stream = re.search(r"Video: (\w+) \(([^)]*)\)", text)
    if "unknown codec" in text or "no decoder found" in text or re.search(r"Decoder .* not found", text):
        codec = f" ({stream.group(1)}, {stream.group(2).strip()})" if stream else ""
        return CameraInputError(f"{str(path)!r}: no decoder for its video codec{codec} in imageio-ffmpeg's ffmpeg; "
                                "convert it to uncompressed AVI, FFV1, H.264 or a TIFF stack")
    return CameraInputError(f"{str(path)!r} is not a video, image folder or TIFF this reader knows "
                            f"(ffmpeg: {_last_line(text)})")
