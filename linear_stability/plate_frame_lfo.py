"""The LFO of a scene's plate-frame continuum: periodic state, Floquet LFO and its band forces.

The time-resolved plate (:mod:`hydro.plate_frame`: plate frame, oscillating gravity, an inelastic
plate) is iterated to its periodic state from the fixed-wall steady state with the plate ramped up;
its LFO is the Floquet mode of :mod:`linear_stability.floquet` and the LFO's band forces are split
as the particles' are (:func:`linear_stability.mode_forces.floquet_response`). Given the particles'
measured γ_walls, the side-wall friction μ_w is calibrated on it
(:func:`hydro.wall_friction.calibrated_wall_friction`; each solve starts from the previous one's
periodic state).

Defaults (:data:`DEFAULTS`): 100 cells stretched 3× towards the plate on a column cut at 40 mm, and
the L-stable θ = 1 map at 64 steps per period — the configuration of
``studies/results/plate_frame_lfo_full.md``; how far the LFO moves at twice the steps, and why the
finer map is not the default, is in docs/measurements.md §3.4.

Start-up. From the fixed-wall state with the plate ramped up, a light column (F = 8 at Γ ≤ 50 on the
paper grid) can lose positivity in the first strokes: the gas thrown up forms a front in the 40 mm
column whose cells hold 0.01–0.1 grains (mean free path ≫ Δz), next to near-vacuum cells whose
conduction rates reach 1e9–1e12 1/s, and no sub-step (down to 2e-8 s) keeps their energy positive. The
periodic state itself exists: reached along another path it is found with no bisection and no repair.
So when the ramped start fails, :func:`plate_frame_lfo` reaches the periodic state of the same model
with the gas's conduction × :data:`START_CONDUCTION` first (a start-up homotopy: its faster conduction
spreads the front's energy) and iterates the model's own map from there; the state and the LFO are
those of the model's map (its own convergence test), only the first guess differs.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from hydro.plate_frame import (DEFAULT_RAMP_PERIODS, DEFAULT_STEPS_PER_PERIOD, PeriodMap, periodic_state,
                               plate_frame_operator)
from hydro.run_column import DEFAULT_CELLS
from hydro.wall_friction import calibrated_wall_friction
from lfo.core.errors import SceneError, SolverError
from linear_stability.floquet import floquet_modes
from linear_stability.mode_forces import floquet_response

START_CONDUCTION = 3.0
"""Conduction scale of the fallback start-up (module docstring)."""
DEFAULTS = {"cells": DEFAULT_CELLS, "steps": DEFAULT_STEPS_PER_PERIOD, "theta": 1.0, "column_height": 0.04,
            "stretch": 3.0}


def scene_config(scene) -> dict:
    """The moving plate's discretisation from ``scene.continuum`` (:data:`DEFAULTS` keys)."""
    c = scene.continuum
    return {**DEFAULTS, "cells": c.cells, "steps": c.steps_per_period,
            "column_height": min(c.column_height, scene.container.height)}


@dataclass(frozen=True)
class PlateFrameLFO:
    """The plate-frame continuum's periodic state and its LFO (SI)."""

    period_map: PeriodMap
    state: object                # hydro.plate_frame.PeriodicState
    floquet: object              # linear_stability.floquet.FloquetModes
    forces: object               # linear_stability.mode_forces.FloquetForces

    @property
    def model(self):
        """The model solved, with the μ_w used."""
        return self.period_map.op.model

    @property
    def lfo(self):
        return self.floquet.lfo


def plate_frame_lfo(scene, model, gamma_walls: float | None = None, start=None, progress: bool = False,
                    **config) -> PlateFrameLFO:
    """The plate-frame LFO of ``scene`` under the closures of ``model`` (its ``plate_frame_model`` is taken).

    ``gamma_walls`` (1/s): calibrate the kinetic-form side-wall friction on it; otherwise ``model``'s own
    wall friction. ``start``: a state at drive phase 0 on the same grid to iterate from (e.g. another
    model's periodic state), instead of the fixed-wall steady state with the plate ramped up.
    ``config``: any of :data:`DEFAULTS`. When the ramped fixed-wall start loses positivity the fallback
    start-up of the module docstring is taken. Raises SceneError for a bad configuration and SolverError when
    the periodic state still loses positivity.
    """
    unknown = set(config) - set(DEFAULTS)
    if unknown:
        raise SceneError(f"plate-frame option(s) {sorted(unknown)} are not allowed; use {sorted(DEFAULTS)}")
    c = {**DEFAULTS, **config}
    last = None                                  # the latest solve's periodic state

    def solve(mu):
        nonlocal last
        frictional = model if mu is None else dataclasses.replace(model, wall_friction=mu, friction_form="kinetic")
        op = plate_frame_operator(scene, frictional, c["cells"], c["column_height"], c["stretch"])
        period_map = PeriodMap(op, c["steps"], theta=c["theta"])
        y0 = last.state if last is not None else start
        try:
            last = periodic_state(period_map, y0=y0, ramp_periods=0 if y0 is not None else DEFAULT_RAMP_PERIODS,
                                  progress=progress)
        except SolverError:
            if y0 is not None:
                raise
            faster = dataclasses.replace(frictional, conduction_scale=START_CONDUCTION * frictional.conduction_scale)
            fast_op = plate_frame_operator(scene, faster, c["cells"], c["column_height"], c["stretch"])
            y0 = periodic_state(PeriodMap(fast_op, c["steps"], theta=c["theta"]), progress=progress).state
            period_map = PeriodMap(op, c["steps"], theta=c["theta"])
            last = periodic_state(period_map, y0=y0, ramp_periods=0, progress=progress)
        return period_map, last.state

    if gamma_walls is None:
        period_map, _ = solve(None)
    else:
        _, (period_map, _) = calibrated_wall_friction(solve, gamma_walls)
    floquet = floquet_modes(period_map, last.state)
    forces = floquet_response(period_map, last.state, floquet.lfo)
    return PlateFrameLFO(period_map=period_map, state=last, floquet=floquet, forces=forces)
