"""Stiff and extreme scenes: each run converges or stops with one clear SolverError.

Contract checked for every scene, within a bounded wall time: the run either finishes with a
finite z_CM and the mass conserved to round-off, or raises :class:`lfo.core.errors.SolverError`
whose message is one line naming what failed (a field, a cell, a time). Nothing hangs: the
wall-time budget is enforced inside the integration (``max_wall_time``).
Both integrators: BDF (solve_ivp) and the fixed-step θ-method with the positivity control of
hydro.numerics.positive_steps (bisection of failed steps, repair of the near vacuum).
The slow version runs 2 s of each scene with 100 cells; the fast one 0.1 s with 40 cells.
"""

import time

import numpy as np
import pytest

from hydro.model import ContinuumModel
from hydro.simulate import simulate
from lfo.core.errors import SolverError
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene

BASE = Scene.default()
OMEGA = BASE.omega0


def amplitude_for(S_d):
    """a0 with (a0 ω0)² / (g d) = S_d at the default f0 and d."""
    return np.sqrt(S_d * 9.81 * BASE.grains.diameter) / OMEGA


SCENES = {
    "F=40": ({"grains.layers": 40.0}, {}),
    "S_d=5": ({"driving.amplitude": amplitude_for(5.0)}, {}),
    "S_d=2000": ({"driving.amplitude": amplitude_for(2000.0)}, {}),
    "e=0.5": ({}, {"restitution": 0.5, "wall_restitution": 0.5}),
    "e=0.999": ({}, {"restitution": 0.999, "wall_restitution": 0.999}),
    "width=2d": ({"container.width_x": 2e-3, "container.width_y": 2e-3}, {}),
}


def run_extreme(name, tmp_path, duration, cells, budget, method):
    scene_values, model_values = SCENES[name]
    scene = BASE.with_values(scene_values) if scene_values else BASE
    model = ContinuumModel(**model_values)
    start = time.perf_counter()
    try:
        path = simulate(scene, tmp_path / "x.h5", duration=duration, model=model, cells=cells, method=method,
                        progress=False, max_wall_time=budget, checkpoint_interval=duration / 2)
    except SolverError as exc:
        message = str(exc)
        assert message and "\n" not in message
        outcome = f"SolverError: {message}"
    else:
        with RunFile(path) as rf:
            z = rf.timeseries("z_cm")
            assert np.all(np.isfinite(z))
            assert abs(rf.stats["mass_drift"]) < 1e-11
        outcome = f"finished, z_cm {1e3 * z[0]:.2f} -> {1e3 * z[-1]:.2f} mm"
    elapsed = time.perf_counter() - start
    print(f"{name} [{method}]: {outcome} ({elapsed:.1f} s)")
    return elapsed


@pytest.mark.parametrize("method", ["BDF", "theta"])
@pytest.mark.parametrize("name", list(SCENES))
def test_extreme_scene_converges_or_fails_clearly_fast(name, method, tmp_path):
    # the budget covers the integration; the start (a steady-state attempt) comes on top
    assert run_extreme(name, tmp_path, duration=0.1, cells=40, budget=10.0, method=method) < 60.0


@pytest.mark.slow
@pytest.mark.parametrize("method", ["BDF", "theta"])
@pytest.mark.parametrize("name", list(SCENES))
def test_extreme_scene_converges_or_fails_clearly(name, method, tmp_path):
    assert run_extreme(name, tmp_path, duration=2.0, cells=100, budget=300.0, method=method) < 400.0
