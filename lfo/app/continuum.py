"""The scene's continuum: its model, its state and its LFO, for every command (SI units).

A scene's ``[continuum]`` table (:class:`lfo.core.scene.Continuum`) describes one model;
:func:`scene_continuum` solves it the one way every command does:

- fixed plate: the steady state (:func:`hydro.steady.steady`, on the table's plug grid or the
  solver's stretched grid) and the LFO of its linear modes with the noise-driven spectrum
  (:mod:`linear_stability.modes`; f_LFO is the PSD peak, I_LFO and V_T² from the noise);
- moving plate: the periodic state of the plate-frame continuum and its Floquet LFO
  (:func:`linear_stability.plate_frame_lfo.plate_frame_lfo`, on the table's cut column); z_CM is
  the period mean above the plate's mean position, the profiles are those at drive phase 0 (the
  plate at its mean position). Its f_LFO is the PSD peak √(Ω² − σ²)/2π of the Floquet mode taken
  as a Langevin oscillator, like the fixed plate's; it has no noise spectrum (I_LFO, V_T² None).

``continuum.wall_friction = "measured"`` calibrates μ_w on the named particle run's side-wall
friction rate γ_walls (:mod:`particles.force_response`): on the steady state for a fixed plate
(:func:`lfo.app.compare.measured_wall_friction`), on the period mean of the plate frame's rate for a
moving one. Research overrides (another bottom, a constant e, a grid) come as ``model`` and
``grid``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from lfo.core.result import LFOResult


@dataclass
class ContinuumSolution:
    """The scene's continuum solved: the model used (with its μ_w), the state's figures, the LFO."""

    scene: object
    model: object                      # hydro.model.ContinuumModel, with the wall friction used
    z_cm_mean_m: float
    z: np.ndarray                      # m, cell centres above the plate
    phi: np.ndarray                    # packing fraction in the cells
    T: np.ndarray                      # J, granular temperature in the cells
    widths: np.ndarray                 # m, the cells' heights
    lfo: LFOResult | None = None
    steady: object = None              # hydro.steady.SteadyState (fixed plate)
    modes: object = None               # linear_stability.modes.ContinuumModes (fixed plate, with LFO)
    spectrum: object = None            # linear_stability.spectrum.PredictedSpectrum (fixed plate, with LFO)
    plate_frame: object = None         # linear_stability.plate_frame_lfo.PlateFrameLFO (moving plate)
    notes: list[str] = field(default_factory=list)

    @property
    def moving_plate(self) -> bool:
        return bool(self.model.plate_motion)

    @property
    def density_maximum(self):
        """lfo.analysis.density_maximum.DensityMaximum of the profile φ(z)."""
        from lfo.analysis.density_maximum import density_maximum

        return density_maximum(self.z, self.phi, self.widths)

    @property
    def z_density_max_m(self) -> float:
        return self.density_maximum.z

    @property
    def phi_max(self) -> float:
        return float(self.phi.max())

    @property
    def is_leidenfrost(self) -> bool:
        """A density inversion: the densest cell lies above the plate's cell by a margin (as hydro.steady)."""
        i = int(np.argmax(self.phi))
        return bool(i > 0 and self.phi[i] > 1.01 * self.phi[0])

    def summary(self) -> dict:
        """The state's figures (SI), as ``lfo hydro steady --json`` prints them under "steady" (without the
        model's name and the profiles); a fixed plate adds hydro.steady.SteadyState.summary()'s."""
        out = {"z_density_max_m": self.z_density_max_m, "phi_max": self.phi_max,
               "is_leidenfrost": self.is_leidenfrost, "moving_plate": self.moving_plate, "notes": self.notes}
        if self.steady is not None:
            out.update({k: v for k, v in self.steady.summary().items() if k not in ("z_cm", "z_density_max")})
        return out


def plate_frame_config(scene) -> dict:
    """The moving plate's discretisation from ``scene.continuum`` (linear_stability.plate_frame_lfo.DEFAULTS keys)."""
    from linear_stability.plate_frame_lfo import scene_config

    return scene_config(scene)


def steady_grid(scene):
    """The fixed plate's steady grid: the table's plug grid, or None (hydro.steady's stretched default)."""
    from hydro.grid import plug_grid

    return plug_grid(scene, scene.continuum.plug_grid) if scene.continuum.plug_grid > 0 else None


def describe(scene) -> str:
    """One line naming the scene's continuum model, for the tables' headers."""
    c = scene.continuum
    closures = ("e_eff(T)" if c.closures == "effective" else "constant e") + (
        " + contact friction" if c.contact_friction else "") + (" + TC" if c.tc_model else "")
    mu = f"mu_w calibrated on {c.calibration_run}" if c.wall_friction == "measured" else f"mu_w = {c.wall_friction:g}"
    gas = ", two-temperature gas" if c.gas == "two-temperature" else ""
    return f"{c.plate} plate, {closures}{gas}, side walls {mu}"


def scene_continuum(scene, model=None, cells: int | None = None, lfo: bool = True,
                    progress: bool = False) -> ContinuumSolution:
    """Solve the continuum of ``scene`` (module docstring); ``lfo=False`` skips the fixed plate's modes.

    ``model``: a :class:`hydro.model.ContinuumModel` replacing the table's (research overrides; its
    wall friction is then its own unless the table says "measured"); ``cells``: the fixed plate's steady
    state on that many stretched cells instead of the table's plug grid.
    Raises SolverError when the state cannot be solved, SceneError/RunFileError for a bad calibration run.
    """
    from hydro.model import ContinuumModel

    c = scene.continuum
    gamma_walls = _calibration_gamma_walls(scene) if c.wall_friction == "measured" else None
    if model is None:
        model = ContinuumModel.from_scene(scene, wall_friction=0.0 if gamma_walls is not None else None)
    if model.plate_motion:
        return _moving_plate(scene, model, gamma_walls, progress)
    return _fixed_plate(scene, model, gamma_walls, cells, lfo)


def _calibration_gamma_walls(scene) -> float:
    from lfo.core.errors import AnalysisError, SceneError
    from particles.force_response import run_force_response

    path = scene.continuum.calibration_run
    try:
        rate = run_force_response(path).walls.rate
    except AnalysisError as exc:
        raise SceneError(f"continuum.calibration_run = {path!r} gives no side-wall response ({exc}); "
                         "allowed: a particle run of at least the scene's transient plus 10 s") from None
    if not rate > 0.0:
        raise SceneError(f"continuum.calibration_run = {path!r}: its side walls do not damp the column "
                         f"(gamma_walls = {rate:.3g} 1/s); give continuum.wall_friction a number instead")
    return rate


def _fixed_plate(scene, model, gamma_walls, cells, lfo: bool) -> ContinuumSolution:
    from hydro.fv_operator import FVOperator
    from hydro.steady import DEFAULT_CELLS, steady

    grid = steady_grid(scene) if cells is None else None
    state = steady(scene, model, cells=DEFAULT_CELLS if cells is None else cells, grid=grid)
    notes = [f"{state.z.size} cells" + (" (plug grid)" if grid is not None else " (stretched)")]
    if gamma_walls is not None:        # μ_w acts on motion only: the steady state is that of every μ_w
        from hydro.wall_friction import friction_rate_per_mu

        kinetic = dataclasses.replace(model, friction_form="kinetic")
        mu = gamma_walls / friction_rate_per_mu(FVOperator(scene, kinetic, state.operator.grid), state.state)
        model = dataclasses.replace(kinetic, wall_friction=mu)
        state = dataclasses.replace(state, operator=FVOperator(scene, model, state.operator.grid))
        notes.append(f"mu_w = {mu:.4g} calibrated on gamma_walls = {gamma_walls:.4g} 1/s of {scene.continuum.calibration_run}")
    out = ContinuumSolution(scene=scene, model=model, z_cm_mean_m=state.z_cm, z=state.z, phi=state.phi, T=state.T,
                            widths=state.operator.grid.widths, steady=state, notes=notes)
    return linear_lfo(out) if lfo else out


def linear_lfo(sol: ContinuumSolution, guesses=None) -> ContinuumSolution:
    """The fixed plate's linear modes, noise-driven spectrum and LFO on the solved steady state of ``sol``
    (set in place; linear_stability.modes), searched near the ``guesses`` (Hz; default GUESS_FREQUENCIES)."""
    from linear_stability.modes import GUESS_FREQUENCIES, continuum_modes, predicted_result, predicted_spectrum

    sol.modes = continuum_modes(sol.scene, sol.model, steady=sol.steady,
                                guesses=GUESS_FREQUENCIES if guesses is None else tuple(guesses))
    sol.spectrum = predicted_spectrum(sol.modes)
    sol.lfo = predicted_result(sol.modes, sol.spectrum)
    return sol


def _moving_plate(scene, model, gamma_walls, progress: bool) -> ContinuumSolution:
    from linear_stability.plate_frame_lfo import plate_frame_lfo

    from lfo.core.errors import SolverError

    config = plate_frame_config(scene)
    try:
        pf = plate_frame_lfo(scene, model, gamma_walls=gamma_walls, progress=progress, **config)
    except SolverError as exc:
        raise SolverError(f"the moving plate's periodic state: {exc}; settings to change: continuum.plate = "
                          "\"fixed\" (lfo ... --plate fixed), more continuum.cells or steps_per_period") from None
    op = pf.period_map.op
    n, _, T = op.fields(pf.state.state)
    mode = pf.lfo
    lfo = LFOResult.from_langevin(mode.omega_lfo, 2.0 * mode.decay_rate, 0.0, route="floquet",
                                  sources=["hydro.plate_frame", "linear_stability.floquet"])
    lfo.i_lfo = lfo.v_t2 = lfo.psd_peak_m2_per_hz = None
    lfo.notes.append(f"Floquet multiplier |mu| {abs(pf.floquet.lfo_multiplier):.4f}; ring-down frequency "
                     f"{mode.frequency:.5g} Hz, f_lfo_hz is the PSD peak sqrt(Omega^2 - sigma^2)/2pi; no noise "
                     "spectrum of the time-resolved plate (i_lfo, v_t2 not predicted)")
    lfo.set_scene(scene)
    notes = [f"{config['cells']} cells on a column cut at {1e3 * config['column_height']:g} mm, theta = "
             f"{config['theta']:g}, {config['steps']} steps per drive period; periodic after {pf.state.periods} periods"
             + ("" if pf.state.converged else " (NOT converged)")]
    if gamma_walls is not None:
        notes.append(f"mu_w = {pf.model.wall_friction:.4g} calibrated on gamma_walls = {gamma_walls:.4g} 1/s of "
                     f"{scene.continuum.calibration_run} (period mean of the plate frame's rate)")
    volume = np.pi * scene.grains.diameter**3 / 6.0
    return ContinuumSolution(scene=scene, model=pf.model, z_cm_mean_m=pf.state.z_cm_mean, z=op.grid.centres.copy(),
                             phi=volume * n, T=T, widths=op.grid.widths, lfo=lfo, plate_frame=pf, notes=notes)


def solution_timescales(sol: ContinuumSolution) -> dict:
    """τ_osc, τ_heat, τ_diss (s) of the solved continuum from its classified linear modes
    (:mod:`linear_stability.mode_timescales`): the fixed plate's eigenmodes, the moving plate's Floquet modes.
    The one function ``lfo eigen`` and ``lfo run`` take them from."""
    from linear_stability.mode_timescales import periodic_timescales, steady_timescales

    if sol.plate_frame is not None:
        return periodic_timescales(sol.scene, sol.plate_frame)
    return steady_timescales(sol.scene, sol.model, sol.steady, cm=sol.modes)
