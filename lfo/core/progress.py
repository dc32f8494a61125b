"""Progress bars that suit a terminal and a log file alike.

``progress_bar(...)`` takes tqdm's arguments. On a terminal it is tqdm's bar. When its
stream is not a terminal (``lfo particles ... 2> run.err``, a batch job, CI) it writes a
few plain lines instead of a carriage-return animation: one when it starts, one at each
tenth of the total, one at least every ``LOG_INTERVAL_S`` seconds of wall time (also
without a known total) and one when it ends.
"""

from __future__ import annotations

import math
import sys
import time

from tqdm import tqdm

#: Wall seconds between two plain progress lines at most (a sign of life in a log).
LOG_INTERVAL_S = 60.0
#: Plain lines at each 1/LOG_STEPS of the total.
LOG_STEPS = 10


def is_terminal(stream) -> bool:
    """True when ``stream`` is an interactive terminal."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):   # no isatty, or a closed stream
        return False


def progress_bar(iterable=None, **kwargs) -> tqdm:
    """tqdm on a terminal, :class:`LogProgress` elsewhere; same arguments as ``tqdm``."""
    stream = kwargs.get("file") or sys.stderr
    cls = tqdm if is_terminal(stream) else LogProgress
    return cls(iterable, **kwargs)


class LogProgress(tqdm):
    """tqdm writing whole lines at milestones (see the module docstring), no ``\\r``."""

    def __init__(self, iterable=None, *args, **kwargs):
        self._next_fraction = 0.0
        self._last_line_t = -math.inf
        self._last_line_n = None
        kwargs["leave"] = False        # close() then calls display(msg="") once: the last line
        kwargs.setdefault("ascii", True)
        super().__init__(iterable, *args, **kwargs)

    def display(self, msg=None, pos=None):
        now = time.monotonic()
        if msg == "":                  # close()
            if self.n != self._last_line_n:
                self._line(now)
            return False               # nothing to clear with "\r"
        fraction = self.n / self.total if self.total else None
        if ((fraction is not None and fraction >= self._next_fraction)
                or now - self._last_line_t >= LOG_INTERVAL_S):
            self._line(now)
        return True

    def _line(self, now: float) -> None:
        self.fp.write(self.__str__().strip() + "\n")
        self.fp.flush()
        self._last_line_t, self._last_line_n = now, self.n
        if self.total:
            self._next_fraction = (math.floor(LOG_STEPS * self.n / self.total + 1e-9) + 1) / LOG_STEPS
