"""Camera frames of a particle run: full positions at the camera rate over a window of the run.

The frames are every ``every``-th sample of the run (the camera rate divides the sample
rate fs), from sample ``first`` up to, not including, sample ``stop``; they are stored in
the run file's ``frames/`` group (float32 positions, chunked, written with each block, see
:meth:`lfo.core.runfile.RunFileWriter.append_frames`). The paper's camera: 500 frames/s for 2 min,
i.e. 60 000 frames, 0.58 GB of positions for N = 800.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfo.core.errors import SceneError


@dataclass(frozen=True)
class FrameWindow:
    """Frames at samples first, first + every, ... < stop of a run sampled at fs."""

    every: int
    first: int
    stop: int

    @classmethod
    def from_rate(cls, rate: float, fs: float, duration: float, start: float | None = None,
                  end: float | None = None) -> FrameWindow:
        """Frames at ``rate`` (Hz) from ``start`` to ``end`` (s; default the whole run of ``duration`` s)."""
        if not (rate > 0 and math.isfinite(rate)):
            raise SceneError(f"--frames {rate!r} Hz; allowed: a frame rate > 0 that divides run.sample_rate")
        every = fs / rate
        if abs(every - round(every)) > 1e-9 * every or round(every) < 1:
            raise SceneError(f"--frames {rate:g} Hz does not divide run.sample_rate = {fs:g} Hz; allowed: "
                             f"{fs:g} / K for an integer K >= 1 (or change run.sample_rate)")
        start = 0.0 if start is None else float(start)
        end = duration if end is None else float(end)
        if not (0 <= start < end <= duration + 1e-12):
            raise SceneError(f"frame window {start:g} s to {end:g} s; allowed: 0 <= --frames-from < "
                             f"--frames-to <= the duration {duration:g} s")
        every = int(round(every))
        first = every * math.ceil(start * fs / every - 1e-9)
        stop = min(int(math.ceil(end * fs - 1e-9)), int(round(duration * fs)))
        if first >= stop:
            raise SceneError(f"frame window {start:g} s to {end:g} s holds no frame at {rate:g} Hz")
        return cls(every, first, stop)

    def samples(self, begin: int, end: int) -> range:
        """The frame samples among samples begin..end-1."""
        lo = max(begin, self.first)
        lo = self.first + -(-(lo - self.first) // self.every) * self.every
        return range(lo, min(end, self.stop), self.every)

    def to_attrs(self) -> dict:
        return {"frames_every": self.every, "frames_first": self.first, "frames_stop": self.stop}

    @classmethod
    def from_attrs(cls, attrs) -> FrameWindow | None:
        every = int(attrs.get("frames_every", 0))
        return cls(every, int(attrs["frames_first"]), int(attrs["frames_stop"])) if every else None
