"""The time-resolved plate on the default scene (hydro.plate_frame).

Default scene (a0 = 4 mm, f0 = 55.7 Hz, Γ ≈ 50) with the main job's closures
(inelasticity = "effective") and the time-resolved plate (plate frame, inelastic wall):
the period map runs from the fixed-wall steady state without losing positivity, conserves the
grains to round-off (the mass rows telescope in every step), and reaches a periodic state —
z_CM at a fixed drive phase converges. Independent physics checks:

- the period mean of z_CM,lab = z_CM,plate + a0 sin(ω0 t) equals that of z_CM,plate (the
  plate's mean position is its rest position), checked on the lab-frame series of the run file;
- in the periodic state the walls carry the column's weight on average: the column's momentum
  (not part of the convergence test, which looks at n and E) returns to itself over a period,
  so the time-averaged momentum flux into the plate minus that into the lid (the first and last
  cells' p + m n u u_c − σ, the operator's ``momentum_flux``) equals the period mean of the discrete
  weight g_eff m Σ n_f h on the momentum faces, to O(h) of the scheme; that weight is m g N/A
  up to the half cells at the walls, whose correlation with g_eff (a0 ω0² ≈ 50 g) makes it
  differ by up to ≈ 10 % on this coarse grid;
- the run-file route (hydro.simulate with the θ-method) of the same model gives the same
  periodic state (its z_CM series sampled at 500 Hz against the phase-locked map).
"""

import numpy as np
import pytest

from hydro.fv_operator import P_G, P_PLATE_ACC
from hydro.plate_frame import PeriodMap, periodic_state, plate_frame_model, plate_frame_operator
from hydro.simulate import simulate
from lfo.core.errors import SceneError
from hydro.model import ContinuumModel
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene

BASE = Scene.default()


def coarse_periodic_state(cells=40, steps=32, column_height=0.04, periods=150):
    op = plate_frame_operator(BASE, ContinuumModel.main_job(), cells, column_height, 3.0)
    period_map = PeriodMap(op, steps)
    return op, period_map, periodic_state(period_map, tolerance=1e-8, max_periods=periods, progress=False)


def weight_balance(op, y, period_map):
    """Period means (Pa) of the momentum flux into the plate minus that into the lid, and of the
    discrete weight g_eff(t) m Σ_k h_k n_f,k on the momentum faces (g_eff at each step's midpoint)."""
    m = op.scene.mass
    carried, weight = [], []
    for j in range(period_map.steps_per_period):
        t = (j + 0.5) * period_map.h
        d = op.diagnostics(t, y)
        carried.append(d["momentum_flux"][0] - d["momentum_flux"][-1])
        g_eff = op.params[P_G] - op.params[P_PLATE_ACC] * np.sin(op.scene.omega0 * t)
        weight.append(g_eff * m * np.dot(op.grid.to_faces(y[op.n_slice]), op.grid.spacings))
        y = period_map.step(y, j)
    return float(np.mean(carried)), float(np.mean(weight))


def test_default_scene_reaches_a_periodic_state_conserving_mass():
    op, period_map, periodic = coarse_periodic_state()
    y = periodic.state
    assert periodic.converged and periodic.periods < 150
    assert np.all(np.isfinite(y)) and np.all(y[op.n_slice] > 0) and np.all(y[op.energy_slice] > 0)
    assert abs(op.mass(y) / op.mass_per_area - 1.0) < 1e-12
    strobe = periodic.strobe_z_cm
    assert abs(strobe[-1] - strobe[-2]) < 1e-7 * strobe[-1]            # z_CM at a fixed phase converged
    assert np.ptp(periodic.cycle_z_cm) > 1e-4                            # the plate moves the column (> 0.1 mm)
    # plate and lid carry the weight on average
    carried, weight = weight_balance(op, y, period_map)
    assert carried == pytest.approx(weight, rel=2e-2)
    assert weight == pytest.approx(op.mass_per_area * op.scene.mass * op.params[P_G], rel=0.2)


def test_run_file_route_reaches_the_same_periodic_state(tmp_path):
    op, period_map, periodic = coarse_periodic_state()
    model = plate_frame_model(ContinuumModel.main_job())
    f0 = BASE.driving.frequency
    path = simulate(BASE, tmp_path / "plate.h5", duration=0.4, model=model, cells=40, method="theta",
                    dt=1.0 / (32 * f0), column_height=0.04, stretch=3.0, progress=False,
                    initial=periodic.state, checkpoint_interval=0.2)
    with RunFile(path) as rf:
        z_lab, z_frame, plate = rf.timeseries("z_cm"), rf.timeseries("z_cm_plate_frame"), rf.timeseries("plate_z")
        assert abs(rf.stats["mass_drift"]) < 1e-12
    np.testing.assert_allclose(z_lab, z_frame + plate, rtol=0, atol=1e-15)
    whole = int(round(0.4 * f0)) * BASE.run.sample_rate / f0           # samples in whole periods
    mean = np.mean(z_frame[: int(whole)])
    assert mean == pytest.approx(periodic.z_cm_mean, rel=5e-3)             # 500 Hz sampling vs the map's steps


def test_period_map_refuses_a_fixed_plate():
    from hydro.fv_operator import FVOperator

    with pytest.raises(SceneError, match="plate_motion"):
        PeriodMap(FVOperator(BASE, ContinuumModel.main_job(), cells=20), 32)


def test_cli_hydro_run_plate_frame(tmp_path):
    import json

    from lfo.app.cli import main

    out = tmp_path / "plate.h5"
    assert main(["hydro", "run", "--duration", "0.1", "--out", str(out), "--quiet"]) == 0   # the scene's model
    with RunFile(out) as rf:
        model = json.loads(rf.provenance["model"])
        assert model["plate_motion"] and model["bottom"] == "inelastic" and model["inelasticity"] == "effective"
        assert model["contact_friction"] and model["tc_model"] and model["wall_friction"] == BASE.continuum.wall_friction
        settings = json.loads(rf.provenance["settings"])
        assert settings["ramp_periods"] == 10.0 and settings["cells"] == BASE.continuum.cells
        assert settings["dt"] == pytest.approx(1.0 / (BASE.continuum.steps_per_period * BASE.driving.frequency))
        assert rf.provenance["transient_s"] == pytest.approx(30.0 / BASE.driving.frequency)   # ramp + 20 periods
        plate, t = rf.timeseries("plate_z"), np.arange(1, 51) / BASE.run.sample_rate
        a0, f0 = BASE.driving.amplitude, BASE.driving.frequency
        np.testing.assert_allclose(plate, a0 * np.minimum(1.0, t * f0 / 10.0) * np.sin(BASE.omega0 * t), atol=1e-15)
        assert np.all(np.isfinite(rf.timeseries("z_cm"))) and abs(rf.stats["mass_drift"]) < 1e-12


def test_transfer_state_keeps_the_mass_and_the_profile():
    """Grid sequencing: an isothermal hydrostatic column (exact on each grid) moved from 60 to 100 cells
    keeps the column's mass exactly, its temperature, and z_CM to the coarse grid's interpolation error."""
    from hydro.dynamics_initial import isothermal_column
    from hydro.plate_frame import transfer_state

    coarse = plate_frame_operator(BASE, ContinuumModel.main_job(), 60, 0.04, 3.0)
    fine = plate_frame_operator(BASE, ContinuumModel.main_job(), 100, 0.04, 3.0)
    T = 20.0 * BASE.mass * BASE.driving.gravity * BASE.grains.diameter
    y = transfer_state(isothermal_column(coarse, T), coarse, fine)
    assert fine.mass(y) == pytest.approx(fine.mass_per_area, rel=1e-14)
    np.testing.assert_allclose(fine.fields(y)[2], T, rtol=1e-12)
    assert fine.z_cm(y) == pytest.approx(fine.z_cm(isothermal_column(fine, T)), rel=1e-2)
    with pytest.raises(SceneError, match="height"):
        transfer_state(y, fine, plate_frame_operator(BASE, ContinuumModel.main_job(), 100, 0.05, 3.0))


@pytest.mark.parametrize("form", ["kinetic", "regularised"])
def test_side_walls_rub_against_the_lab_velocity_in_the_plate_frame(form):
    """The side walls stand still in the lab (as in the particle engine), so a gas at rest in the
    lab — in the plate frame u = −dz0/dt = −a0 ω0 cos(ω0 t) — feels no wall friction, whatever
    μ_w; a gas at rest in the plate frame is dragged along by the walls, which move at −dz0/dt there."""
    import dataclasses

    frictional = dataclasses.replace(ContinuumModel.main_job(), wall_friction=0.05, friction_form=form)
    ops = [plate_frame_operator(BASE, model, 30, 0.04, 3.0) for model in (ContinuumModel.main_job(), frictional)]
    z = ops[0].grid.centres
    n = 1e8 * np.exp(-z / 0.005) + 1e3                                # m^-3, a barometric column
    T = np.full_like(z, 10 * BASE.mass * 9.81 * BASE.grains.diameter)  # J
    a0, omega = BASE.driving.amplitude, 2 * np.pi * BASE.driving.frequency
    t = 0.3 / BASE.driving.frequency                                   # cos(ω0 t) = cos(0.6π) < 0
    plate_velocity = a0 * omega * np.cos(omega * t)                    # dz0/dt (m/s): the walls move at −dz0/dt
    faces = ops[0].grid.faces[1:-1]
    at_rest_in_lab = [op.rhs(t, op.state(n, T, np.full(faces.size, -plate_velocity))) for op in ops]
    at_rest_in_plate = [op.rhs(t, op.state(n, T, np.zeros(faces.size))) for op in ops]
    mom = ops[0].momentum_slice
    np.testing.assert_allclose(at_rest_in_lab[1][mom], at_rest_in_lab[0][mom], rtol=1e-12, atol=0)
    rubbed = at_rest_in_plate[1][mom] - at_rest_in_plate[0][mom]
    assert np.all(np.sign(rubbed) == np.sign(-plate_velocity))         # dragged along with the walls' motion
    assert np.all(rubbed != 0.0)
