"""The drive schedule: scene keys, switch times at zero crossings, and the particle engine's switches.

Checks from first principles: every switch is at an upward zero crossing of z0 = a0 sin(omega0 t);
the plate position stays continuous across a switch (its largest change between samples is the
plate's peak speed times the sample interval); the energy balance of the grains (kinetic plus
potential energy changes by the plate's input minus the losses, summed collision by collision)
holds to round-off across switches; a resumed run is bitwise the uninterrupted one, also when a
switch falls on a checkpoint.
"""

import math

import numpy as np
import pytest

from lfo.core.drive_schedule import DriveSchedule
from lfo.core.errors import SceneError
from lfo.core.runfile import RunFile, RunFileWriter, part_path
from lfo.core.scene import Scene
from particles.simulate import simulate
from test_particles_resume import assert_bitwise_equal, contents

STEP = {"driving.schedule": "step", "driving.schedule_hold": 0.3, "driving.schedule_start": 0.5,
        "driving.schedule_repeats": 2}


def test_scene_schedule_round_trips_and_is_left_out_when_none():
    scene = Scene.default().with_values(STEP)
    assert Scene.from_toml_text(scene.to_toml()) == scene
    assert 'schedule = "step"' in scene.to_toml()
    assert "schedule" not in Scene.default().to_toml()
    assert Scene.from_toml_text(Scene.default().to_toml()) == Scene.default()


@pytest.mark.parametrize("change, words", [
    ({"driving.schedule": "stop"}, ["driving.schedule", "'stop'", "'none', 'step', 'off'"]),
    ({**STEP, "driving.schedule_hold": 1e-3}, ["driving.schedule_hold = 0.001", "one drive period"]),
    ({**STEP, "driving.schedule_step": 2.0}, ["driving.schedule_step = 2.0", "<= 1"]),
    ({**STEP, "driving.schedule_step": 0.0}, ["driving.schedule_step = 0.0", "not 0"]),
    ({**STEP, "driving.schedule_repeats": 0}, ["driving.schedule_repeats = 0", ">= 1"]),
    ({**STEP, "container.height": 0.0162}, ["schedule_step", "room under the lid"]),
])
def test_bad_schedules_name_value_and_range(change, words):
    with pytest.raises(SceneError) as err:
        Scene.default().with_values(change)
    for word in words:
        assert word in str(err.value)


def test_periodic_box_takes_only_free_cooling_from_zero():
    box = {"container.kind": "periodic-box", "container.width_x": 0.01, "container.width_y": 0.01,
           "container.height": 0.01, "grains.count": 100, "run.initial_temperature": 1e-6,
           "driving.gravity": 0.0}
    with pytest.raises(SceneError, match="periodic box"):
        Scene.default().with_values({**box, "driving.schedule": "step"})
    scene = Scene.default().with_values({**box, "driving.schedule": "off", "driving.schedule_start": 0.0,
                                         "driving.schedule_repeats": 1})
    (window, length), = DriveSchedule.from_scene(scene).responses(2.0)
    assert window.time == 0.0 and window.protocol == "drive_off" and length == 2.0


def test_switches_are_upward_zero_crossings_with_whole_period_holds():
    scene = Scene.default().with_values(STEP)
    f0, a0 = scene.driving.frequency, scene.driving.amplitude
    sched = DriveSchedule.from_scene(scene)
    times = np.array([s.time for s in sched.switches])
    assert len(times) == 4 and times[0] >= 0.5 and times[0] - 0.5 < 1 / f0
    assert np.abs(np.sin(scene.omega0 * times)).max() < 1e-12          # z0 = 0
    assert np.all(np.cos(scene.omega0 * times) > 1 - 1e-12)            # moving up
    np.testing.assert_allclose(np.diff(times), round(0.3 * f0) / f0, rtol=1e-12)
    assert [s.protocol for s in sched.switches] == ["step_up", "step_down"] * 2
    assert sched.switches[0].a0_after == pytest.approx(1.1 * a0, rel=1e-15)
    assert sched.amplitude(times[0]) == sched.switches[0].a0_after
    assert sched.amplitude_before(times[0]) == a0


@pytest.fixture(scope="module")
def stepped_run(tmp_path_factory):
    """A 4-layer column under a low lid (every boundary active), stepped twice up and down."""
    scene = Scene.default().with_values({"grains.layers": 4, "container.height": 0.03, "run.transient": 0.0,
                                         **STEP, "driving.schedule_start": 0.1, "driving.schedule_hold": 0.1})
    path = simulate(scene, out=tmp_path_factory.mktemp("drive") / "run.h5", duration=0.6,
                    checkpoint_interval=0.1, progress=False)
    with RunFile(path) as rf:
        series = {n: rf.timeseries(n) for n in rf.timeseries_names}
        t = np.arange(len(series["z_cm"])) / rf.fs
    return scene, series, t


def test_particle_run_records_the_schedule_and_a_continuous_plate(stepped_run):
    scene, s, t = stepped_run
    sched = DriveSchedule.from_scene(scene)
    np.testing.assert_array_equal(s["plate_amplitude"], sched.amplitudes(t))
    np.testing.assert_allclose(s["plate_z"], sched.amplitudes(t) * np.sin(scene.omega0 * t), atol=1e-15)
    top = 1.1 * scene.driving.amplitude * scene.omega0
    assert np.abs(np.diff(s["plate_z"])).max() <= top / scene.run.sample_rate * (1 + 1e-9)


def test_energy_balance_holds_to_round_off_across_switches(stepped_run):
    scene, s, _ = stepped_run
    weight = scene.n_particles * scene.mass * scene.driving.gravity
    energy = s["kinetic_energy"] + weight * s["z_cm"]
    flow = s["plate_energy_in"] - s["wall_energy_loss"] - s["lid_energy_loss"] - s["pair_energy_loss"]
    residual = (energy - energy[0]) - (flow - flow[0])
    assert np.abs(residual).max() < 1e-9 * s["plate_energy_in"][-1]


def test_resume_is_bitwise_with_a_switch_on_a_checkpoint(tmp_path, monkeypatch):
    """f0 = 50 Hz, fs = 500 Hz, checkpoints every 0.1 s: the switches at 0.2, 0.3, 0.4 s are checkpoint times."""
    scene = Scene.default().with_values({"grains.layers": 4, "run.transient": 0.0, "driving.frequency": 50.0,
                                         **STEP, "driving.schedule_start": 0.2, "driving.schedule_hold": 0.1})
    assert [s.time for s in DriveSchedule.from_scene(scene).switches][:3] == [0.2, 0.3, 0.4]

    def run(path):
        return simulate(scene, out=path, duration=0.6, checkpoint_interval=0.1, progress=False)

    full = contents(run(tmp_path / "full.h5"))
    calls = {"n": 0}
    original = RunFileWriter.append_block

    def crash_on_fourth_block(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(RunFileWriter, "append_block", crash_on_fourth_block)
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path / "cut.h5")
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    with RunFile(part_path(tmp_path / "cut.h5")) as rf:
        assert len(rf.timeseries("z_cm")) == 150          # up to the checkpoint at 0.3 s, a switch time
    assert_bitwise_equal(full, contents(simulate(resume=tmp_path / "cut.h5", progress=False)))
    assert math.isclose(full[1]["plate_amplitude"][150], 0.004)   # stepped down at 0.3 s


def test_continuum_kick_keeps_the_lab_velocity_of_the_gas():
    """At a switch the plate's velocity jumps by Δv = (a_after − a_before) ω0; the gas's lab velocity u + v_plate
    must not: the plate-frame momentum of every interior face drops by m n_face Δv, and the lab kinetic energy
    changes only through the two wall faces (u = 0 there), far less than without the kick."""
    from hydro.drive_schedule import ScheduledPlate, lab_kinetic_energy
    from hydro.fv_operator import FVOperator
    from hydro.grid import Grid
    from hydro.model import ContinuumModel
    from hydro.plate_frame import plate_frame_model

    scene = Scene.default().with_values({**STEP, "container.height": 0.04})
    op = FVOperator(scene, plate_frame_model(ContinuumModel()), Grid.stretched(0.04, 60, 3.0))
    z = op.grid.centres
    n = 3e8 * np.exp(-z / 0.005) + 1e4
    rng = np.random.default_rng(1)
    y = op.state(n, np.full(z.size, 1e-8), 0.3 * rng.standard_normal(z.size - 1))
    plate = ScheduledPlate(op, 0.0)
    switch = plate.schedule.switches[0]
    v_before = switch.a0_before * scene.omega0
    v_after = switch.a0_after * scene.omega0
    kicked = plate.kick(y, switch)
    m = scene.mass
    faces = op.grid.to_faces(n)
    np.testing.assert_allclose(kicked[op.momentum_slice] / (m * faces) + v_after,
                               y[op.momentum_slice] / (m * faces) + v_before, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(kicked[op.energy_slice], y[op.energy_slice])
    np.testing.assert_array_equal(kicked[op.n_slice], y[op.n_slice])
    before = lab_kinetic_energy(op, y, v_before)
    change = abs(lab_kinetic_energy(op, kicked, v_after) - before)
    unkicked = abs(lab_kinetic_energy(op, y, v_after) - before)
    assert change < 0.05 * unkicked
    assert plate.factor(switch.time) == pytest.approx(1.1) and plate.factor(switch.time - 1e-9) == 1.0


def test_off_schedule_holds_the_stop_and_the_recovery_separately():
    scene = Scene.default().with_values({"driving.schedule": "off", "driving.schedule_hold": 0.15,
                                         "driving.schedule_recover": 1.0, "driving.schedule_start": 5.0,
                                         "driving.schedule_repeats": 2})
    f0 = scene.driving.frequency
    sched = DriveSchedule.from_scene(scene)
    k = [s.period_index for s in sched.switches]
    assert [s.protocol for s in sched.switches] == ["drive_off", "drive_on"] * 2
    assert np.diff(k).tolist() == [round(0.15 * f0), round(1.0 * f0), round(0.15 * f0)]
    assert sched.end_time() == pytest.approx((k[-1] + round(f0)) / f0, rel=1e-15)
    assert [length for _, length in sched.responses(sched.end_time())] == pytest.approx(
        [round(0.15 * f0) / f0, round(f0) / f0] * 2, rel=1e-12)


def test_continuum_run_follows_the_schedule_and_kicks_at_the_switch(tmp_path, monkeypatch):
    """The moving-plate continuum (lfo hydro run's settings) stepped at the first crossing after 0.3 s:
    plate_amplitude is the ramp times the schedule, z0 stays continuous, and the fixed-step integrator stops
    exactly at the switch to give the gas its kick (checked above) once."""
    from hydro.drive_schedule import ScheduledPlate
    from hydro.simulate import simulate
    from lfo.app.commands.hydro_run import run_settings

    scene = Scene.default().with_values({**STEP, "driving.schedule_start": 0.3, "driving.schedule_hold": 0.1,
                                         "driving.schedule_repeats": 1, "run.transient": 0.0})
    settings, model = run_settings(scene, None, {})
    settings.pop("transient")
    kicks = []
    original = ScheduledPlate.kick

    def recording_kick(self, y, switch):
        kicks.append(switch.time)
        return original(self, y, switch)

    monkeypatch.setattr(ScheduledPlate, "kick", recording_kick)
    path = simulate(scene, tmp_path / "h.h5", duration=0.4, model=model, progress=False, **settings)
    with RunFile(path) as rf:
        s = {n: rf.timeseries(n) for n in rf.timeseries_names}
    fs, f0, w = scene.run.sample_rate, scene.driving.frequency, scene.omega0
    t = (np.arange(s["z_cm"].size) + 1) / fs
    ramp = np.minimum(1.0, t * f0 / settings["ramp_periods"])
    sched = DriveSchedule.from_scene(scene)
    assert kicks == [sched.switches[0].time]
    np.testing.assert_allclose(s["plate_amplitude"], ramp * sched.amplitudes(t), rtol=1e-12)
    assert np.abs(np.diff(s["plate_z"])).max() <= 1.1 * scene.driving.amplitude * w / fs * (1 + 1e-9)
    assert np.all(np.isfinite(s["kinetic_energy"])) and s["kinetic_energy"].min() > 0
