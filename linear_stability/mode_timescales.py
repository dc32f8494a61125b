"""τ_osc, τ_heat and τ_diss as the times of the continuum's named linear modes (docs/physics.md §5.6).

Every leading mode is classified (:mod:`linear_stability.mode_character`: mechanical, thermal or dissipative,
from its energy decomposition and the split of its eigenvalue by term group), for the steady state of a
fixed plate (its eigenmodes) or the periodic state of the moving plate (its Floquet modes). Then

    τ_osc  = 1/|Im λ_LFO|          the LFO: the mechanical oscillatory mode of largest z_CM weight
                                    (its period is 2π τ_osc, reported as ``period_osc_s``);
    τ_heat = −1/Re λ               of the slowest thermal mode (the slowest conduction-dominated relaxation);
    τ_diss = −1/Re λ               of the slowest dissipative mode (the slowest cooling-dominated relaxation).

Why these: all three are inverse rates (s per radian for the oscillation, s per e-fold for the relaxations),
as are the paper's scalings and the steady-state estimates λ/c0, λ²/(ℓ c0), ℓ/(ε c0) of
:mod:`linear_stability.timescales`, which stay beside them under "scalings"; and the slowest mode of each kind
is the one a step of the drive leaves last, i.e. what a fit of the late response measures. "Leading" modes
are those found by shift-invert near the LFO guesses and the real shifts :data:`REAL_SHIFTS` (fixed plate),
or the converged Ritz values of the monodromy map (moving plate; the slowest multipliers come first in
Arnoldi), that are resolved (residual below :data:`RESOLVED`) and decay. A kind with no such mode has the
time None.

Which of the two a scene takes, and its state, model and wall friction, is decided by the one dispatch of
the commands, :func:`lfo.app.continuum.scene_continuum`, and :func:`lfo.app.continuum.solution_timescales`
calls :func:`steady_timescales` or :func:`periodic_timescales` on what it solved (this package may not
import the application layer).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

from lfo.core.errors import SceneError
from linear_stability.mode_character import floquet_characters, fv_characters
from linear_stability.timescales import continuum_timescales

REAL_SHIFTS = (-3.0, -10.0, -30.0, -100.0, -300.0, -1000.0)
"""1/s; real shifts of the fixed plate's search for the slow relaxation modes."""
MODES_PER_REAL_SHIFT = 10
RESOLVED = {"fixed": 1e-6, "floquet": 1e-3}
"""Largest residual of a mode that is classified (eigenpair residual; Floquet: the Ritz estimate)."""
NEUTRAL = 1e-4
"""|λ| / |λ_LFO| below which a mode is the neutral mode of the conserved total mass (λ = 0 up to round-off,
multiplier 1 of the period map), not a relaxation: at the default scene |λ| < 6e-3 1/s, a decay time of
thousands of LFO periods. Its round-off sign would otherwise make it the slowest mode of its kind."""


def fixed_plate_modes(scene, model, steady, cm=None):
    """The fixed plate's modes for the classification: the LFO search (``cm``, a
    :class:`linear_stability.modes.ContinuumModes` of this steady state, if already found) plus the real shifts."""
    from linear_stability.eigen import merged, modes_near
    from linear_stability.modes import continuum_modes

    cm = continuum_modes(scene, model, steady=steady) if cm is None else cm
    return cm, merged(cm.modes, modes_near(cm.linearisation.system, list(REAL_SHIFTS), k=MODES_PER_REAL_SHIFT))


def named_times(characters, lfo_eigenvalue: complex) -> dict:
    """τ_osc = 1/|Im λ| and τ_lfo = −1/Re λ from the LFO, τ_heat and τ_diss from the slowest thermal and
    dissipative modes (s; None if absent),
    the neutral mass mode left out (:data:`NEUTRAL`)."""
    def slowest(kind):
        found = [c for c in characters if c.character == kind and c.eigenvalue.real < 0
                 and abs(c.eigenvalue) >= NEUTRAL * abs(lfo_eigenvalue)]
        return max(found, key=lambda c: c.eigenvalue.real) if found else None

    heat, diss = slowest("thermal"), slowest("dissipative")
    omega = abs(lfo_eigenvalue.imag)
    return {"tau_osc_s": 1.0 / omega if omega > 0 else None,
            "tau_lfo_s": -1.0 / lfo_eigenvalue.real if lfo_eigenvalue.real < 0 else None,
            "period_osc_s": 2 * math.pi / omega if omega > 0 else None,
            "tau_heat_s": heat.decay_time if heat else None,
            "tau_diss_s": diss.decay_time if diss else None,
            "lfo_eigenvalue": [float(lfo_eigenvalue.real), float(lfo_eigenvalue.imag)],
            "thermal_eigenvalue": [float(heat.eigenvalue.real), float(heat.eigenvalue.imag)] if heat else None,
            "dissipative_eigenvalue": [float(diss.eigenvalue.real), float(diss.eigenvalue.imag)] if diss else None}


def steady_timescales(scene, model, steady, cm=None, modes=None) -> dict:
    """The named times of a fixed plate's steady state (``hydro.steady.SteadyState``), its modes and scalings
    (``cm``: its ContinuumModes, if already found; ``modes``: what :func:`fixed_plate_modes` gives for it, if
    already found)."""
    if modes is None:
        cm, modes = fixed_plate_modes(scene, model, steady, cm)
    modes = [m for m in modes if m.residual < RESOLVED["fixed"] and m.decays]
    characters = fv_characters(cm.linearisation, modes)
    return _result(characters, cm.lfo.eigenvalue, continuum_timescales(steady, model, scene), "eigenmodes (fixed plate)")


def periodic_timescales(scene, plate_frame) -> dict:
    """The named times of a moving plate's periodic state (``linear_stability.plate_frame_lfo.PlateFrameLFO``)."""
    fl = plate_frame.floquet
    modes = [m for m in fl.modes if m.residual < RESOLVED["floquet"] and m.decays]
    if fl.lfo not in modes:
        modes.append(fl.lfo)
    y = plate_frame.state.state
    characters = floquet_characters(plate_frame.period_map, y, modes)
    op = plate_frame.period_map.op
    n, _, T = op.fields(y)
    scalings = continuum_timescales(SimpleNamespace(n=n, T=T), plate_frame.model, scene)
    return _result(characters, fl.lfo.eigenvalue, scalings, "Floquet modes (moving plate, drive phase 0)")


def _result(characters, lfo_eigenvalue, scalings, source: str) -> dict:
    out = named_times(characters, lfo_eigenvalue)
    out.update({"source": source, "scalings": scalings,
                "modes": [c.summary() for c in sorted(characters, key=lambda c: -c.eigenvalue.real)]})
    return out


def fixed_plate_steady(scene, model):
    """The fixed plate's steady state of ``scene`` under ``model`` on the scene's plug grid (as the commands)."""
    from hydro.grid import plug_grid
    from hydro.steady import steady

    if model.plate_motion:
        raise SceneError("the fixed plate's modes need a fixed-plate model (model.plate_motion = False); "
                         "the moving plate's are its Floquet modes (periodic_timescales)")
    cells = scene.continuum.plug_grid
    return steady(scene, model, grid=plug_grid(scene, cells) if cells > 0 else None)

