"""The modes' responses (sums of modes, no time stepping) against the time-dependent continuum.

:func:`linear_stability.mode_response.predicted_response` writes the fixed plate's response to a drive step
a0 → a0 (1 ± s) as a sum of linear modes (plus the remainder ρ, taken as relaxed at once) and the
drive-off's early response to first order in t. The reference here is the same finite-volume operator,
model, grid and steady state integrated in time (BDF, no linearisation, no modes) through the scene's own
drive schedule: ``driving.schedule = "step"`` (or ``"off"``) switched at t = 0 and applied by
:class:`hydro.drive_schedule.ScheduledPlate`, as in ``lfo hydro run``; K(t) is that route's lab-frame
kinetic energy (:func:`hydro.drive_schedule.lab_kinetic_energy`, with the ½ m n u² term), z_CM(t) its
centre of mass.

Both routes share the discretisation, so they must agree on any grid up to the step's nonlinearity, O(s²)
in the responses and hence O(s) relative to the step's change. The discrepancy d_s(t) = (predicted −
stepped)/s is therefore written d_s = a(t) + b(t) s: from s = 1 % and 2 % its step-independent part
a = 2 d_1 − d_2 (which a bug in the modes, their left vectors or the kept-part scaling would make O(1))
must be small — below 1e-3 of the response per unit step (measured on the CI grid: ≤ 3.6e-4, the O(s²)
rest of the combination; the stepper's own error is 1e-8) — and the relative discrepancy (1.2 s in K,
0.5 s in z_CM there) must double with s.

Times: from 0.5 ms to 2 s (≈ 7 τ_heat = 7 F a0 f0/g). The remainder ρ, the part of the change the
computed modes do not carry, relaxes on the Ritz modes of its own Krylov space
(:func:`linear_stability.mode_response.remainder_modes`): taken as relaxed at once instead, as before, the
step-independent gap was ≈ 10 % of K's change at 0.5 ms and 1e-3 at 20 ms on the CI grid, where a dense
eigendecomposition of the same linear system has 154 modes of rates 100–1000 1/s carrying 22 % of K's
change and the shift-invert search finds 14; on the default grid (``unresolved_share`` = 0.69) the gap was
97 % of K's change at 0.5 ms, 23 % at 10 ms, 6 % at 20 ms.

CI scene: the default column, plate fixed, on a plug grid of 200 fine cells (400 cells; a Leidenfrost
plug with its near vacuum above, n_top/n_max ≈ 1e-28) with the effective-inelasticity closures and without
the contact friction and TC model (whose steady state needs the default 3000-cell plug grid: the slow test).
"""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydro.drive_schedule import ScheduledPlate, lab_kinetic_energy
from hydro.fv_operator import FVOperator
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from linear_stability.mode_response import fixed_plate_scene, predicted_response
from linear_stability.mode_timescales import fixed_plate_steady

STEPS = (0.01, 0.02)
RTOL = 1e-8
"""The stepper's relative tolerance: at 1e-9 instead the responses move by 1e-8 of the step's change, five
decades below the discrepancies checked."""


TIMES = np.concatenate([[5e-4, 1e-3, 2e-3, 5e-3], np.arange(0.01, 0.2 - 1e-9, 0.01),
                        np.linspace(0.2, 2.0, 37)])
"""Comparison times (s)."""


def ci_scene() -> Scene:
    sc = fixed_plate_scene(Scene.default())
    return dataclasses.replace(sc, continuum=dataclasses.replace(sc.continuum, plug_grid=200,
                                                                 contact_friction=False, tc_model=False))


def stepped_response(scene, model, state, schedule: str, step: float, t: np.ndarray, rtol: float = RTOL):
    """(K − K0 in J, z_CM − z_CM0 in m) at times t (s) of the continuum integrated from ``state`` through
    the drive schedule ``schedule`` ("step" by ``step``, or "off") switched at t = 0 on the state's grid."""
    scheduled = scene.with_values({"driving.schedule": schedule, "driving.schedule_step": step or 0.1,
                                   "driving.schedule_start": 0.0, "driving.schedule_repeats": 1,
                                   "driving.schedule_hold": 10.0 * (t[-1] + 1.0)})
    op = FVOperator(scheduled, model, state.operator.grid)
    plate = ScheduledPlate(op, 0.0)
    assert plate.factor(0.0) == pytest.approx(0.0 if schedule == "off" else 1.0 + step, rel=1e-12)

    def rhs(time, y):
        plate.apply(time)
        return op.rhs(time, y)

    def jac(time, y):
        plate.apply(time)
        return op.jacobian(time, y)

    y0 = state.state
    sol = solve_ivp(rhs, (0.0, float(t[-1])), y0, method="BDF", jac=jac, t_eval=t,
                    rtol=rtol, atol=1e-3 * rtol * op.state_scale(y0))
    assert sol.status == 0, sol.message
    K = np.array([lab_kinetic_energy(op, y, 0.0) for y in sol.y.T]) - lab_kinetic_energy(op, y0, 0.0)
    z = np.array([op.z_cm(y) for y in sol.y.T]) - op.z_cm(y0)
    return K, z


def discrepancies(scene, model, protocol: str, t: np.ndarray):
    """{s: (d_K, d_z, stepped K, stepped z)} for s in STEPS at times t (s): the predicted minus the stepped
    responses."""
    state = fixed_plate_steady(scene, model)
    sign = 1.0 if protocol == "step_up" else -1.0
    out = {}
    for s in STEPS:
        pred = predicted_response(scene, protocol, t, step=s, model=model)
        K, z = stepped_response(scene, model, state, "step", sign * s, t)
        out[s] = (pred["kinetic_energy"] - K, pred["z_cm"] - z, K, z)
    return out


def check_linear_agreement(out, name: str, intercept_tolerance: float):
    """The relative discrepancy |d| / max|response| doubles with s, and its step-independent part is below
    ``intercept_tolerance`` (relative to the response per unit step)."""
    s1, s2 = STEPS
    rows = []
    for i, label in ((0, "K"), (1, "z_CM")):
        scale1 = np.max(np.abs(out[s1][i + 2]))
        scale2 = np.max(np.abs(out[s2][i + 2]))
        rel1 = np.max(np.abs(out[s1][i])) / scale1
        rel2 = np.max(np.abs(out[s2][i])) / scale2
        per_step = scale1 / s1
        intercept = np.max(np.abs(2.0 * out[s1][i] / s1 - out[s2][i] / s2)) / per_step
        print(f"{name} {label}: relative discrepancy {rel1:.4g} at s = {s1}, {rel2:.4g} at s = {s2} "
              f"(ratio {rel2 / rel1:.3f}); step-independent part {intercept:.3g}")
        rows.append((label, rel1, rel2, intercept))
    for label, rel1, rel2, intercept in rows:
        assert rel1 < 2.0 * s1, (label, rel1)
        assert 1.6 < rel2 / rel1 < 2.4, (label, rel1, rel2)
        assert intercept < intercept_tolerance, (label, intercept)


@pytest.mark.parametrize("protocol", ["step_up", "step_down"])
def test_sum_of_modes_follows_the_stepped_continuum(protocol):
    sc = ci_scene()
    model = ContinuumModel.from_scene(sc)
    out = discrepancies(sc, model, protocol, TIMES)
    check_linear_agreement(out, protocol, intercept_tolerance=1e-3)


def test_drive_off_initial_slope_is_the_stepped_one():
    """dK/dt(0) of the modes route (the plate as an inelastic wall at rest) against the stepped continuum's
    first microseconds with the schedule's a0 = 0 (the finite-speed plate input at zero speed), Richardson
    extrapolated from h and 2h: the two descriptions of the stopped plate must give one slope."""
    sc = ci_scene()
    model = ContinuumModel.from_scene(sc)
    state = fixed_plate_steady(sc, model)
    pred = predicted_response(sc, "drive_off", np.array([0.0]), model=model)
    h = 1e-6
    K, _ = stepped_response(sc, model, state, "off", 0.0, np.array([h, 2 * h]), rtol=1e-10)
    slope = 2.0 * K[0] / h - K[1] / (2 * h)
    print(f"drive off: dK/dt(0) = {pred['kinetic_energy_rate_w']:.6g} W (modes), {slope:.6g} W (stepped)")
    assert slope == pytest.approx(pred["kinetic_energy_rate_w"], rel=1e-3)


@pytest.mark.slow
@pytest.mark.xfail(reason="default grid: the step down's BDF factor turns singular in the near vacuum; the "
                          "step up's z_CM discrepancy grows 3.1x, not 2x, from s = 1 % to 2 %", strict=True)
@pytest.mark.parametrize("protocol", ["step_up", "step_down"])
def test_sum_of_modes_follows_the_stepped_continuum_default_scene(protocol):
    """The same check on the default scene's fixed plate, its model and 3000-cell plug grid (the remainder ρ
    carries 69 % of Σ|c_k K_k| there, relaxing at ≈ 140 1/s; real shifts added between −100 and −1000 1/s to
    the mode search do not reduce it). Measured (≈ 270 s per protocol): the step up's K 0.97 % at s = 1 %,
    1.91 % at 2 %, step-independent part 1.6e-3 (hence the tolerance of 2e-3 here); its z_CM 0.43 % and 1.33 %
    (ratio 3.1, step-independent part 7e-3: not the linear scaling). At s = 2 % z_CM keeps a late offset (t ≥
    0.4 s) of −0.57 % of the change between the sum of modes, which goes to the new steady state (Newton at a0
    (1 + s)), and the stepped column, flat at 2 s; −0.02 % at s = 1 % (not explained). The step down: BDF
    stops with "Factor is exactly singular" (rtol 1e-8 and 1e-7, s = 1 % and 2 %), the near vacuum's rates (≈
    1e30 1/s, linear_stability.fv_linearised) swamping I − cJ."""
    sc = fixed_plate_scene(Scene.default())
    model = ContinuumModel.from_scene(sc)
    out = discrepancies(sc, model, protocol, TIMES)
    check_linear_agreement(out, protocol, intercept_tolerance=2e-3)
