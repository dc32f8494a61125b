"""The scene's drive schedule in the time-dependent continuum: the plate's stroke switched at zero crossings.

The switches are those of :class:`lfo.core.drive_schedule.DriveSchedule` (upward zero crossings
t = k / f0, where z0 = 0 and the plate's velocity jumps from a0_before omega0 to a0_after omega0).
In the operator (:mod:`hydro.fv_operator`) the stroke enters through the plate's acceleration
a0 omega0² (moving plate: g_eff = g − a0 omega0² sin(omega0 t)) and its speed a0 omega0 (the side
walls' slip, and the fixed plate's energy input); :class:`ScheduledPlate` multiplies both by
ramp(t) × a0(t) / a0, the start-up ramp of :class:`hydro.plate_frame.PlateRamp` times the
schedule (right-continuous: the new amplitude from the switch on).

At a switch sin(omega0 t) = 0, so g_eff is continuous; the plate's velocity is not. In the plate
frame (``model.plate_motion``) the gas's velocity is u = u_lab − v_plate(t), and the lab velocity
of the gas does not change when the plate's does: at the switch every interior face's momentum
density G = m n u drops by m n_face Δv, Δv = (a0_after − a0_before) omega0 (:meth:`ScheduledPlate.kick`);
the fluctuation energy E = (3/2) n T is unchanged. The integrators stop at every switch, kick, and
restart there (:mod:`hydro.simulate`).
"""

from __future__ import annotations

import math

import numpy as np

from hydro.plate_frame import PlateRamp
from lfo.core.drive_schedule import DriveSchedule


class ScheduledPlate(PlateRamp):
    """The plate's acceleration and speed at ramp(t) × a0(t)/a0 of their full values (module docstring)."""

    def __init__(self, op, periods: float):
        super().__init__(op, periods)
        self.schedule = DriveSchedule.from_scene(op.scene)
        self.base = op.scene.driving.amplitude

    def factor(self, t: float) -> float:
        ramp = super().factor(t)
        if not self.schedule.active or self.base == 0.0:
            return ramp
        return ramp * self.schedule.amplitude(t) / self.base

    def switches_in(self, t_start: float, t_end: float):
        """The switches with t_start < time <= t_end (s) that change the amplitude."""
        return [s for s in self.schedule.switches
                if t_start < s.time <= t_end and s.a0_after != s.a0_before]

    def kick(self, y: np.ndarray, switch) -> np.ndarray:
        """The plate-frame state just after ``switch`` from the state y just before it (a new array)."""
        op = self.op
        if not op.model.plate_motion:
            return y
        dv = (switch.a0_after - switch.a0_before) * op.scene.omega0 * math.cos(op.scene.omega0 * switch.time)
        out = np.array(y, dtype=float)
        n_faces = op.grid.to_faces(out[op.n_slice])
        out[op.momentum_slice] -= op.scene.mass * n_faces * dv
        return out


def lab_kinetic_energy(op, y: np.ndarray, v_plate: float) -> float:
    """The column's kinetic energy in the lab (J): A ∫ [E + ½ m n u_lab²] dz, E = (3/2) n T, with
    u_lab = u + v_plate (m/s; 0 for a fixed plate) on the faces (u = 0 on the walls), its square averaged
    onto the cells — the grains' translational energy (the continuum has no rotational part)."""
    m = op.scene.mass
    n = y[op.n_slice]
    u = np.zeros(n.size + 1)
    u[1:-1] = y[op.momentum_slice] / (m * op.grid.to_faces(n))
    u_lab2 = (u + v_plate) ** 2
    density = y[op.energy_slice] + 0.25 * m * n * (u_lab2[:-1] + u_lab2[1:])
    return float(op.scene.area * op.grid.integrate(density))


def temperature_snapshots(path, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(snapshot times in s, T of shape (snapshots, heights) in J) of a continuum run file, at the lab-frame
    heights z (m above the plate's mean position): the plate-frame cells shifted by the plate's position at
    each snapshot (``timeseries/plate_z``; 0 for a fixed plate), NaN outside the column."""
    from lfo.analysis.step_response import first_sample_time
    from lfo.core.runfile import RunFile

    with RunFile(path) as rf:
        t = rf.snapshot_times
        T = rf.snapshot("T")
        cells = np.asarray(rf.stats["z_cells"], dtype=float)
        plate = rf.timeseries("plate_z") if "plate_z" in rf.timeseries_names else np.zeros(0)
        index = np.rint((t - first_sample_time(rf.route, rf.fs)) * rf.fs).astype(np.int64)
        moving = ("z_cm_plate_frame" in rf.timeseries_names       # the plate frame: z_CM,lab differs from it
                  and not np.array_equal(rf.timeseries("z_cm"), rf.timeseries("z_cm_plate_frame")))
    shift = plate[np.clip(index, 0, max(plate.size - 1, 0))] if moving else np.zeros(t.size)
    values = np.array([np.interp(z, cells + s, row, left=np.nan, right=np.nan) for s, row in zip(shift, T)])
    return t, values.reshape(t.size, z.size)
