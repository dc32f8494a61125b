"""The drive schedule of a scene: the plate amplitude a0(t) switched at zero crossings (SI).

The scene's ``[driving]`` keys ``schedule``, ``schedule_step``, ``schedule_hold``,
``schedule_recover``, ``schedule_repeats`` and ``schedule_start`` (lfo.core.scene) describe a
protocol that probes the column's relaxation times:

- ``"step"``: a0 goes from its base value a0 to a0 (1 + step), is held for ``hold`` s, goes
  back to a0, is held there for ``recover`` s (0: ``hold``); ``repeats`` such cycles. Each switch
  is a *step up* or a *step down* response;
- ``"off"``: the plate stops at its mean position (a0 = 0) for ``hold`` s, then the drive
  comes back for ``recover`` s; ``repeats`` cycles. Each stop is a *drive off* response (the
  free cooling of the column; keep ``hold`` shorter than the bed takes to come to rest on the
  stopped plate: a bed at rest costs the event engine collisions without end);
- ``"none"``: a0 constant.

Every switch is at an upward zero crossing of the plate, t = k / f0 (k an integer), where
z0(t) = a0 sin(omega0 t) = 0: the plate's position stays continuous and its velocity jumps from
a0_before omega0 to a0_after omega0. The first switch is at the first crossing at or after
``start``; hold and recover are rounded to whole numbers (>= 1) of drive periods. Switch k is counted
as applied for t >= its time: :meth:`DriveSchedule.amplitude` is right-continuous.

In a periodic box (no plate) only ``"off"`` with start 0 is allowed: the whole run is then the
free cooling of the gas from t = 0 (Haff's law), the reference case of the drive-off fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

@dataclass(frozen=True)
class Switch:
    """One change of the amplitude: at t = period_index / f0 (s) from a0_before to a0_after (m)."""

    period_index: int
    time: float
    a0_before: float
    a0_after: float

    @property
    def protocol(self) -> str:
        """"step_up", "step_down", "drive_off" (to a0 = 0) or "drive_on" (from a0 = 0)."""
        if self.a0_after == 0.0:
            return "drive_off"
        if self.a0_before == 0.0:
            return "drive_on"
        return "step_up" if self.a0_after > self.a0_before else "step_down"


@dataclass(frozen=True)
class DriveSchedule:
    """The switches of a scene's drive schedule (module docstring), in time order."""

    kind: str
    base_amplitude: float
    frequency: float
    switches: tuple[Switch, ...]
    hold: float
    recover: float = 0.0

    @classmethod
    def from_scene(cls, scene) -> DriveSchedule:
        dr = scene.driving
        kind = dr.schedule
        if kind == "none":
            return cls(kind, dr.amplitude, dr.frequency, (), 0.0)
        if not scene.is_column:          # free cooling of a periodic box from t = 0
            return cls(kind, 0.0, 0.0, (Switch(0, 0.0, 0.0, 0.0),), math.inf)
        f0, a0 = dr.frequency, dr.amplitude
        hold_periods = hold_in_periods(dr.schedule_hold, f0)
        recover_periods = hold_in_periods(dr.schedule_recover or dr.schedule_hold, f0)
        first = int(math.ceil(dr.schedule_start * f0 - 1e-9))
        other = 0.0 if kind == "off" else a0 * (1.0 + dr.schedule_step)
        switches = []
        for r in range(dr.schedule_repeats):
            k = first + r * (hold_periods + recover_periods)
            switches.append(Switch(k, k / f0, a0, other))
            switches.append(Switch(k + hold_periods, (k + hold_periods) / f0, other, a0))
        return cls(kind, a0, f0, tuple(switches), hold_periods / f0, recover_periods / f0)

    @property
    def active(self) -> bool:
        return self.kind != "none"

    def amplitude(self, t: float) -> float:
        """a0 (m) in force at time t (s): after every switch at or before t."""
        a0 = self.base_amplitude
        for s in self.switches:
            if s.time <= t:
                a0 = s.a0_after
        return a0

    def amplitudes(self, t: np.ndarray) -> np.ndarray:
        """a0 (m) in force at each of the times t (s) (right-continuous steps)."""
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, self.base_amplitude)
        for s in self.switches:
            out[t >= s.time] = s.a0_after
        return out

    def amplitude_before(self, t: float) -> float:
        """a0 (m) just before t: after every switch strictly before t (what a checkpoint at t holds)."""
        a0 = self.base_amplitude
        for s in self.switches:
            if s.time < t:
                a0 = s.a0_after
        return a0

    def switches_in(self, t_start: float, t_end: float) -> list[Switch]:
        """The switches with t_start <= time < t_end (s)."""
        return [s for s in self.switches if t_start <= s.time < t_end]

    def responses(self, duration: float, clip: bool = False) -> list[tuple[Switch, float]]:
        """(switch, length in s) of every response window within ``duration`` s: from a switch to the next
        one (or to the end of the recovery for the last); ``clip``: a window that runs past ``duration`` is cut
        there instead of left out (a run that ended early)."""
        out = []
        for i, s in enumerate(self.switches):
            end = self.switches[i + 1].time if i + 1 < len(self.switches) else s.time + (self.recover or self.hold)
            if math.isinf(end) or (clip and end > duration):
                end = min(end, duration)
            if s.time < end <= duration:
                out.append((s, end - s.time))
        return out

    def end_time(self) -> float:
        """When the last recovery ends (s): the shortest run that holds every response."""
        if not self.switches:
            return 0.0
        return self.switches[-1].time + (self.recover or self.hold)


def hold_in_periods(hold: float, frequency: float) -> int:
    """The hold (s) as a whole number >= 1 of drive periods 1/f0 (rounded to the nearest)."""
    return max(1, int(round(hold * frequency)))
