"""The drive-step response as a sum of modes against the nonlinear continuum integrated in time.

Scene: the default column with the continuum's constant-e model (e = e_w = 0.97, the vibrating-wall flux)
on a plug grid of 300 cells (``continuum.plug_grid = 300``): a Leidenfrost state with a slowly damped LFO
(τ ≈ 0.8 s). Its plate amplitude is stepped by +2 % at t = 0. Reference: the finite-volume operator of the
stepped scene integrated by BDF from the old steady state (no linearisation, no vacuum treatment, no
modes). The modes' prediction (linear_stability.mode_response, no time stepping) must follow it in z_CM and
in the kinetic energy within 5 % of the largest change (the linearisation of a 2 % step costs ~2 %), and
drive-off's early-time slope dK/dt is the energy balance of the state with the plate at rest.
"""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydro.fv_operator import FVOperator
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from linear_stability.mode_response import drive_scene, predicted_response
from linear_stability.mode_timescales import fixed_plate_steady

MODEL = ContinuumModel(restitution=0.97, wall_restitution=0.97)
STEP = 0.02


def scene():
    sc = Scene.default()
    return dataclasses.replace(sc, continuum=dataclasses.replace(sc.continuum, plate="fixed", plug_grid=300))


@pytest.mark.slow
def test_step_response_matches_the_nonlinear_continuum():
    sc = scene()
    t = np.array([0.05, 0.2, 0.5, 1.0, 2.0])
    pred = predicted_response(sc, "step_up", t, step=STEP, model=MODEL)
    state = fixed_plate_steady(sc, MODEL)
    op = FVOperator(drive_scene(sc, 1.0 + STEP), MODEL, state.operator.grid)
    sol = solve_ivp(op.rhs, (0, t[-1]), state.state, method="BDF", jac=lambda time, y: op.jacobian(time, y),
                    rtol=1e-6, atol=1e-10 * op.state_scale(state.state), t_eval=t)
    assert sol.status == 0, sol.message
    z = np.array([op.z_cm(y) for y in sol.y.T]) - state.z_cm
    area = sc.area
    K = np.array([area * op.grid.integrate(y[op.energy_slice] + 0.5 * _kinetic(op, y)) for y in sol.y.T])
    K0 = area * op.grid.integrate(state.state[op.energy_slice])
    dK = K - K0
    print("z_CM: nonlinear", z, "modes", pred["z_cm"])
    print("K: nonlinear", dK, "modes", pred["kinetic_energy"], "unresolved share", pred["unresolved_share"])
    assert np.max(np.abs(pred["z_cm"] - z)) < 0.05 * np.max(np.abs(z))
    assert np.max(np.abs(pred["kinetic_energy"] - dK)) < 0.05 * np.max(np.abs(dK))


def _kinetic(op, y):
    """m n u² per cell (J/m³) from the face momenta (for the nonlinear K; second order about rest)."""
    n = y[op.n_slice]
    G = y[op.momentum_slice]
    nf = op.grid.to_faces(n)
    per_face = G**2 / (op.scene.mass * nf)
    out = np.zeros(n.size)
    out[:-1] += 0.5 * per_face
    out[1:] += 0.5 * per_face
    return out


def test_drive_off_slope_is_the_energy_balance_at_rest():
    sc = scene()
    out = predicted_response(sc, "drive_off", np.array([0.0, 1e-3]), model=MODEL)
    state = fixed_plate_steady(sc, MODEL)
    op = state.operator
    d = op.diagnostics(0.0, state.state)
    rest = FVOperator(sc, dataclasses.replace(MODEL, bottom="inelastic"), op.grid)
    q_rest = rest.diagnostics(0.0, state.state)["q"][0]
    expected = sc.area * (q_rest - op.grid.integrate(d["dissipation"] + d["side_loss"]))
    assert out["kinetic_energy_rate_w"] == pytest.approx(expected, rel=1e-9)
    assert out["kinetic_energy_rate_w"] < 0
    assert out["kinetic_energy"][1] == pytest.approx(1e-3 * expected, rel=1e-9)
