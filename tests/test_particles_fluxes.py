"""Energy and momentum exchanged with the plate, walls and lid, against conservation laws.

Between collisions every grain moves on a free-fall parabola, so the total energy
E = kinetic (translational + rotational) + N m g z_cm changes only in collisions: by the
plate's energy input minus the losses at side walls, lid and in pairs. The total vertical
momentum changes by the impulses of plate, walls and lid minus N m g t (pair collisions
conserve it). Both balances hold to round-off if every collision is accounted for.
Frictionless side walls push only horizontally: their vertical impulse is exactly 0. With
elastic frictionless contacts nothing is lost.
"""

import json

import numpy as np
import pytest

from lfo.app.cli import main
from lfo.core.errors import RunFileError
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from particles.fluxes import run_fluxes, wall_fluxes
from particles.simulate import simulate
from test_particles_scenes import ELASTIC, box_scene

DURATION = 0.3
#: a 4-layer column (N = 100) with a lid low enough to be hit: every boundary is active
SMALL = {"grains.layers": 4, "container.height": 0.03, "run.transient": 0.0}


def run_series(tmp_path, values, name="run.h5"):
    scene = Scene.default().with_values({**SMALL, **values})
    path = simulate(scene, out=tmp_path / name, duration=DURATION, checkpoint_interval=0.1,
                    progress=False)
    with RunFile(path) as rf:
        series = {n: rf.timeseries(n) for n in rf.timeseries_names}
        t = np.arange(len(series["z_cm"])) / rf.fs
    return scene, path, series, t


@pytest.fixture(scope="module")
def frictional_run(tmp_path_factory):
    """The default contact laws (power law, mu = 0.08, TC) in the small column."""
    return run_series(tmp_path_factory.mktemp("fluxes"), {})


def test_energy_balance_to_round_off(frictional_run):
    scene, _, s, _ = frictional_run
    weight = scene.n_particles * scene.mass * scene.driving.gravity
    energy = s["kinetic_energy"] + weight * s["z_cm"]
    flow = s["plate_energy_in"] - s["wall_energy_loss"] - s["lid_energy_loss"] - s["pair_energy_loss"]
    assert s["collisions_lid"][-1] > 0 and s["collisions_wall"][-1] > 0
    assert min(s[k][-1] for k in ("plate_energy_in", "wall_energy_loss", "lid_energy_loss",
                                  "pair_energy_loss")) > 0
    residual = (energy - energy[0]) - (flow - flow[0])
    assert np.abs(residual).max() < 1e-9 * s["plate_energy_in"][-1]


def test_momentum_balance_to_round_off(frictional_run):
    scene, _, s, t = frictional_run
    weight = scene.n_particles * scene.mass * scene.driving.gravity
    impulse = s["plate_impulse_z"] + s["wall_impulse_z"] + s["lid_impulse_z"]
    assert s["lid_impulse_z"][-1] < 0 < s["plate_impulse_z"][-1]
    assert s["wall_impulse_z"][-1] != 0.0          # wall friction acts vertically
    residual = (s["momentum_z"] - s["momentum_z"][0]) - (impulse - impulse[0] - weight * t)
    assert np.abs(residual).max() < 1e-9 * weight * t[-1]


def test_run_fluxes_reports_the_balances(frictional_run):
    scene, path, s, t = frictional_run
    f = run_fluxes(path)
    assert abs(f.energy_residual) < 1e-9 and abs(f.momentum_residual) < 1e-9
    assert f.plate_power == pytest.approx(s["plate_energy_in"][-1] / t[-1], rel=1e-12)
    # the momentum balance in time-averaged form: the shares add up to 1 + dP / (N m g t)
    dp = (s["momentum_z"][-1] - s["momentum_z"][0]) / (scene.n_particles * scene.mass
                                                        * scene.driving.gravity * t[-1])
    shares = f.plate_weight_share + f.wall_weight_share + f.lid_weight_share
    assert shares == pytest.approx(1 + dp, abs=1e-9)
    assert 0 < f.side_wall_share_of_dissipation < 1


def test_frictionless_side_walls_carry_no_weight(tmp_path):
    _, _, s, _ = run_series(tmp_path, {"contacts.wall.friction": 0.0})
    assert s["collisions_wall"][-1] > 0 and s["wall_energy_loss"][-1] > 0
    assert np.all(s["wall_impulse_z"] == 0.0)


def test_elastic_frictionless_contacts_lose_nothing(tmp_path):
    scene, _, s, _ = run_series(tmp_path, {"contacts.particle": ELASTIC, "contacts.wall": ELASTIC})
    collisions = s["collisions_pair"][-1] + s["collisions_wall"][-1] + s["collisions_lid"][-1]
    # round-off of one collision's (v' - v).(v' + v) / 2: a few ulp of a grain's kinetic energy
    per_grain = s["kinetic_energy"].max() / scene.n_particles
    for name in ("pair_energy_loss", "wall_energy_loss", "lid_energy_loss"):
        assert np.abs(s[name]).max() < 1e-14 * collisions * per_grain, name
    assert s["plate_energy_in"][-1] > 0                # the moving plate still heats the gas


def test_flux_normalisations_on_linear_series():
    """Series growing at known rates give those rates, per area, per perimeter, per weight."""
    scene = Scene.default().with_values({"container.width_y": 4e-3})
    fs = 100.0
    t = np.arange(501) / fs
    weight = scene.n_particles * scene.mass * scene.driving.gravity
    rates = {"plate_energy_in": 2.0, "wall_energy_loss": 0.5, "lid_energy_loss": 0.25,
             "pair_energy_loss": 1.25, "plate_impulse_z": 0.7 * weight,
             "wall_impulse_z": 0.3 * weight, "lid_impulse_z": 0.0}
    series = {k: r * t for k, r in rates.items()}
    series.update(momentum_z=np.zeros_like(t), kinetic_energy=np.zeros_like(t), z_cm=np.zeros_like(t))
    f = wall_fluxes(series, fs, scene, transient=1.0)
    assert f.duration_s == pytest.approx(4.0) and f.transient_s == pytest.approx(1.0)
    assert f.plate_power_per_area == pytest.approx(2.0 / (5e-3 * 4e-3))
    assert f.wall_power_per_perimeter == pytest.approx(0.5 / (2 * 9e-3))
    assert f.side_wall_share_of_dissipation == pytest.approx(0.25)
    assert f.wall_weight_share == pytest.approx(0.3) and f.plate_weight_share == pytest.approx(0.7)
    assert f.energy_residual == pytest.approx(0.0, abs=1e-12)
    assert f.momentum_residual == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(RunFileError, match="transient"):
        wall_fluxes(series, fs, scene, transient=5.0)


def test_profile_command_shows_the_fluxes(frictional_run, capsys, tmp_path):
    _, path, _, _ = frictional_run
    assert main(["profile", str(path)]) == 0
    out = capsys.readouterr().out
    assert "plate energy input" in out and "side walls" in out and "no snapshots" in out
    assert main(["profile", str(path), "--json"]) == 0
    fluxes = json.loads(capsys.readouterr().out)["fluxes"]
    assert abs(fluxes["energy_residual"]) < 1e-9
    assert main(["profile", str(path), "--plot", str(tmp_path / "p.png")]) == 2
    assert "no snapshots" in capsys.readouterr().err


def test_fluxes_of_a_periodic_box_are_refused(tmp_path):
    path = simulate(box_scene(n=64, phi=0.1), out=tmp_path / "box.h5", duration=0.01, progress=False)
    with pytest.raises(RunFileError, match="column"):
        run_fluxes(path)
