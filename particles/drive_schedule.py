"""The scene's drive schedule in the event engine: the plate amplitude switched at zero crossings.

:class:`lfo.core.drive_schedule.DriveSchedule` gives the switches, each at an upward zero
crossing t = k / f0 of the plate. The engine's clock is local (absolute time = periods / f0 + t,
:mod:`particles.engine`), so a switch is at the exact local time (k − periods) / f0, where the
plate phase omega0 t is a whole number of turns and z0 = a0 sin(omega0 t) vanishes for any a0.

A switch (:func:`switch_amplitude`) runs the engine to that time, moves every grain there, sets
a0 and the bound g + a0 omega0² on the plate gap's curvature in the system's parameters, and
rebuilds the lists and the event queue from the state (:meth:`particles.engine.Engine.rebuild`):
no prediction made with the old amplitude survives. The grains' state is untouched, the plate's
position stays continuous and its velocity jumps from a0_before omega0 to a0_after omega0.

Resume: a checkpoint at time t holds the state after every switch strictly before t
(:meth:`~lfo.core.drive_schedule.DriveSchedule.amplitude_before`), and :func:`system_at` builds
that system; a switch at t itself is made by the block that starts there, in the uninterrupted
and in the resumed run alike, so both stay bitwise identical.
"""

from __future__ import annotations

from lfo.core.drive_schedule import DriveSchedule
from particles import event_loop as el
from particles.system import F_A0, F_CURV, F_G, F_OMEGA0, System, system_from_scene


def set_amplitude(system: System, a0: float) -> None:
    """Set the plate amplitude a0 (m) and the curvature bound g + a0 omega0² (m/s²) in ``system.fp``."""
    fp = system.fp
    fp[F_A0] = a0
    fp[F_CURV] = fp[F_G] + a0 * fp[F_OMEGA0] ** 2


def system_at(scene, t: float) -> System:
    """The engine system of ``scene`` with the amplitude in force just before time t (s)."""
    system = system_from_scene(scene)
    schedule = DriveSchedule.from_scene(scene)
    if schedule.active and scene.is_column:
        set_amplitude(system, schedule.amplitude_before(t))
    return system


def switch_local_time(engine, switch) -> float:
    """The switch's time on the engine's local clock (s): a whole number of plate periods."""
    return (switch.period_index - engine.periods) * engine.system.period


def switch_amplitude(engine, t_local: float, a0: float) -> None:
    """Move every grain to local time t_local (s), set the amplitude a0 (m), rebuild the predictions.

    The engine must have processed every event before t_local (a run to t_local ended).
    """
    el.synchronize(t_local, engine.system.fp[F_G], engine.pos, engine.vel, engine.tloc)
    engine.t = t_local
    set_amplitude(engine.system, a0)
    engine.rebuild()
