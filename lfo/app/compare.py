"""Particles against continuum on one scene: the same figures side by side.

The particle side is measured from one event-driven run file with snapshots: the mean
height of the centre of mass above the plate's mean position (from the z_CM time series),
the time-averaged profiles φ(z), T(z) (particles.profiles), the plate's energy flux and the
side walls' share of the dissipation (particles.fluxes), and the LFO through the analysis
pipeline (lfo.analysis.pipeline). The continuum side is the steady state of a
:class:`hydro.model.ContinuumModel` (hydro.steady) and the LFO predicted by its linear modes
and the linear response to the fluctuating-hydrodynamics noise (linear_stability.modes).

Each row carries the relative difference (continuum − particles) / particles and, for the
three quantities with agreement targets, the target: z_CM within 10 %, f_LFO within
10 %, τ within 30 % (lfo run marks the same).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from lfo.core.errors import AnalysisError, RunFileError
from lfo.core.result import LFOResult
from lfo.core.runfile import RunFile

#: The agreement targets of the continuum with the particles: |continuum / particles − 1| at most this.
TARGETS = {"z_cm": 0.10, "f_lfo": 0.10, "tau": 0.30}


@dataclass(frozen=True)
class Row:
    """One quantity for both routes (SI, or the unit named), with its agreement target if any."""

    key: str
    label: str
    unit: str
    particles: float | None
    continuum: float | None
    target: float | None = None

    @property
    def relative_difference(self) -> float | None:
        """(continuum − particles) / particles, or None when either is missing."""
        if self.particles is None or self.continuum is None or self.particles == 0:
            return None
        return self.continuum / self.particles - 1.0

    @property
    def within_target(self) -> bool | None:
        rel = self.relative_difference
        return None if self.target is None or rel is None else abs(rel) <= self.target

    def to_dict(self) -> dict:
        return {"label": self.label, "unit": self.unit, "particles": self.particles,
                "continuum": self.continuum, "relative_difference": self.relative_difference,
                "target": self.target, "within_target": self.within_target}


@dataclass
class Comparison:
    """The rows, plus what the figure needs: both routes' profiles and spectra."""

    scene: object
    rows: list[Row]
    particle_lfo: LFOResult | None      # None when the run is too short for the analysis
    continuum_lfo: LFOResult
    particle_curves: object             # lfo.analysis.pipeline.Curves (the particles' PSD), or None
    particle_profiles: object           # particles.profiles.Profiles
    continuum_state: object             # hydro.steady.SteadyState
    predicted_spectrum: object          # linear_stability.spectrum.PredictedSpectrum
    run_path: Path
    plate_frame: object = None          # linear_stability.plate_frame_lfo.PlateFrameLFO, when asked for
    notes: list[str] = field(default_factory=list)

    def row(self, key: str) -> Row:
        return next(r for r in self.rows if r.key == key)

    def to_dict(self) -> dict:
        """JSON form: each route's common LFO record (lfo.core.result.lfo_record) under "particles" / "continuum"
        "lfo", the rows and notes under "compare"."""
        from lfo.core.result import lfo_record

        return {"particles": {"lfo": lfo_record(self.particle_lfo, _row_si(self.row("z_cm").particles))},
                "continuum": {"lfo": lfo_record(self.continuum_lfo, _row_si(self.row("z_cm").continuum)),
                              "moving_plate": self.predicted_spectrum is None and self.plate_frame is not None},
                "compare": {"run_file": str(self.run_path), "rows": {r.key: r.to_dict() for r in self.rows},
                            "particle_lfo": None if self.particle_lfo is None else self.particle_lfo.to_dict(),
                            "continuum_lfo": self.continuum_lfo.to_dict(), "notes": self.notes}}


def _row_si(mm: float | None) -> float | None:
    return None if mm is None else 1e-3 * mm


def describe_model(model) -> str:
    """'ContinuumModel(inelasticity='effective', bottom='kinetic')': the options that differ from the default."""
    from hydro.model import ContinuumModel

    default = ContinuumModel()
    changed = [f"{f.name}={getattr(model, f.name)!r}" for f in dataclasses.fields(model)
               if getattr(model, f.name) != getattr(default, f.name)]
    return f"ContinuumModel({', '.join(changed)})"


def compare(run_path: str | Path, model=None, cells: int | None = None, grid=None,
            plate_frame: str | None = None, measured_walls: bool = False, scene=None) -> Comparison:
    """Compare the particle run ``run_path`` (with snapshots) with the continuum of its scene.

    ``scene``: the run's scene with the [continuum] table to use (default: the run's own). Without a
    ``model``, a moving plate in that table gives the moving plate's comparison
    (:func:`moving_plate_comparison`: its rows are the Floquet LFO's and the periodic state's).

    ``model`` (fixed plate) defaults to :meth:`hydro.model.ContinuumModel.main_job`; ``cells`` to hydro.steady's default,
    ``grid`` (a :class:`hydro.grid.Grid`, e.g. ``Grid.plug`` for the frictional models) overrides it.
    ``measured_walls``: ``model`` with the kinetic-form side-wall friction μ_w of
    :func:`measured_wall_friction`, calibrated on this run's walls and the continuum's own steady state.
    ``plate_frame``: also the same closures with the time-resolved plate
    (:mod:`linear_stability.plate_frame_lfo`; rows "plate frame: …"), with ``model``'s wall friction
    ("model") or with μ_w calibrated on the run's measured γ_walls ("measured").
    A run too short for the LFO analysis leaves the particles' LFO rows empty and says why in
    the notes. Raises RunFileError (unreadable run, no snapshots) or SolverError (no continuum
    steady state, an unstable one) with one clear message.
    """
    from hydro.fv_operator import FVOperator
    from hydro.steady import DEFAULT_CELLS, steady
    from lfo.analysis.pipeline import analyze_with_curves
    from hydro.model import ContinuumModel
    from lfo.analysis.signal_io import mean_height_above_plate, read_acquisitions
    from linear_stability.mode_forces import plate_response
    from linear_stability.modes import continuum_modes, predicted_result, predicted_spectrum
    from hydro.wall_friction import friction_rate_per_mu
    from particles.fluxes import run_fluxes
    from particles.profiles import run_profiles

    run_path = Path(run_path)
    scene = run_scene(run_path) if scene is None else scene
    if model is None and plate_frame is None and scene.continuum.plate == "moving":
        return moving_plate_comparison(run_path, scene)
    model = ContinuumModel.main_job() if model is None else model
    cells = DEFAULT_CELLS if cells is None else cells
    with RunFile(run_path) as run:
        z_cm = mean_height_above_plate(run, scene.run.transient)
    profiles = run_profiles(run_path)
    fluxes = run_fluxes(run_path)
    forces, forces_failure = _force_response(run_path)
    data = read_acquisitions([run_path])
    try:
        particle_lfo, curves = analyze_with_curves(data.signals, data.fs, data.f0, scene=scene,
                                                   acquisitions=data.names, route="particles")
    except AnalysisError as exc:
        particle_lfo, curves = None, None
        analysis_failure = str(exc)

    state = steady(scene, model, cells=cells, grid=grid)
    if measured_walls:          # μ_w acts on motion only: the steady state is that of every μ_w
        model = dataclasses.replace(model, friction_form="kinetic",
                                    wall_friction=measured_wall_friction(run_path, model, state=state, forces=forces))
        state = dataclasses.replace(state, operator=FVOperator(scene, model, state.operator.grid))
    modes = continuum_modes(scene, model, cells=cells, steady=state)
    spectrum = predicted_spectrum(modes)
    continuum_lfo = predicted_result(modes, spectrum)

    rows = [
        Row("z_cm", "<z_CM> above the plate", "mm", 1e3 * z_cm, 1e3 * state.z_cm, TARGETS["z_cm"]),
        Row("z_density_max", "density maximum at", "mm", 1e3 * profiles.z_density_max,
            1e3 * state.z_density_max),
        Row("phi_max", "phi at the maximum", "", profiles.phi_max, float(state.phi.max())),
        Row("T_at_max", "T at the maximum", "m g d", profiles.summary()["T_at_max_over_mgd"],
            float(state.T[int(state.n.argmax())]) / (scene.mass * scene.driving.gravity * scene.grains.diameter)),
        Row("plate_flux", "plate energy flux", "W/m^2", fluxes.plate_power_per_area, state.heat_flux_plate),
        Row("side_wall_share", "side walls' share of the dissipation", "",
            fluxes.side_wall_share_of_dissipation, state.diagnostics.get("side_wall_share")),
        Row("wall_weight_share", "share of N m g carried by the side walls", "", fluxes.wall_weight_share,
            None),
        Row("plate_stiffness", "gas spring at the plate, k_plate/M", "1/s^2",
            None if forces is None else forces.plate.stiffness / forces.mass, plate_response(modes)[0]),
        Row("wall_stiffness", "side walls' stiffness, k_walls/M", "1/s^2",
            None if forces is None else forces.walls.stiffness / forces.mass, 0.0),
        Row("wall_friction_rate", "side walls' friction rate on the momentum", "1/s",
            None if forces is None else forces.walls.rate,
            model.wall_friction * friction_rate_per_mu(state.operator, state.state)),
        Row("f_lfo", "f_LFO", "Hz", _lfo_value(particle_lfo, "f_lfo_hz"), continuum_lfo.f_lfo_hz,
            TARGETS["f_lfo"]),
        Row("tau", "tau", "s", _lfo_value(particle_lfo, "tau_s"), continuum_lfo.tau_s, TARGETS["tau"]),
        Row("tau_spectral", "2/eta (spectrum fit)", "s", _lfo_value(particle_lfo, "tau_spectral_s"),
            continuum_lfo.tau_spectral_s),
        Row("i_lfo", "I_LFO", "m^2 s", _lfo_value(particle_lfo, "i_lfo"), continuum_lfo.i_lfo),
        Row("v_t2", "V_T^2", "m^2/s^2", _lfo_value(particle_lfo, "v_t2"), continuum_lfo.v_t2),
    ]
    pf = None
    if plate_frame is not None:
        pf, pf_rows, pf_notes = _plate_frame_rows(scene, model, plate_frame, forces, particle_lfo, z_cm)
        rows += pf_rows
    notes = [f"continuum: {state.operator.grid.cells} cells, {describe_model(model)}",
             f"particles: {profiles.snapshots} snapshots and {data.signals[0].size / data.fs:.4g} s of z_CM "
             f"after the {scene.run.transient:g} s transient",
             "continuum: its side walls exert no vertical force in the steady state (u = 0: wall friction "
             "acts only on motion); a negative particle share means the walls' friction pulls the grains down"]
    if forces_failure:
        notes.append(f"particles: no force response: {forces_failure}")
    else:
        p, w = forces.plate, forces.walls
        notes.append(f"particles: F = -gamma P - k dz fitted in {forces.band_hz[0]:g}-{forces.band_hz[1]:g} Hz "
                     f"(particles.force_response): plate k/M {p.stiffness / forces.mass:.4g} ± "
                     f"{p.stiffness_err / forces.mass:.2g} 1/s^2, gamma {p.rate:.4g} ± {p.rate_err:.2g} 1/s (net of its "
                     f"noise), R^2 {p.r2:.2f}; walls k/M {w.stiffness / forces.mass:.4g} ± {w.stiffness_err / forces.mass:.2g}"
                     f" 1/s^2, gamma {w.rate:.4g} ± {w.rate_err:.2g} 1/s, R^2 {w.r2:.2f}")
    if particle_lfo is None:
        notes.append(f"particles: no LFO analysis: {analysis_failure}")
    elif not particle_lfo.peak_found:
        notes.append(f"particles: no LFO peak: {particle_lfo.reason}")
    else:
        notes += [f"particles: {n}" for n in particle_lfo.notes]
    notes += [f"continuum: {n}" for n in continuum_lfo.notes]
    if plate_frame is not None:
        notes += pf_notes
    return Comparison(scene=scene, rows=rows, particle_lfo=particle_lfo, continuum_lfo=continuum_lfo,
                      particle_curves=curves, particle_profiles=profiles, continuum_state=state, predicted_spectrum=spectrum,
                      run_path=run_path, plate_frame=pf, notes=notes)


def _particle_side(run_path: Path, scene):
    """The particles' figures: (z_CM above the plate, profiles, fluxes, force response or None, why not,
    LFOResult or None, its curves, why not)."""
    from lfo.analysis.pipeline import analyze_with_curves
    from lfo.analysis.signal_io import mean_height_above_plate, read_acquisitions
    from particles.fluxes import run_fluxes
    from particles.profiles import run_profiles

    with RunFile(run_path) as run:
        z_cm = mean_height_above_plate(run, scene.run.transient)
    forces, forces_failure = _force_response(run_path)
    data = read_acquisitions([run_path])
    try:
        lfo, curves = analyze_with_curves(data.signals, data.fs, data.f0, scene=scene, acquisitions=data.names,
                                          route="particles")
        failure = None
    except AnalysisError as exc:
        lfo, curves, failure = None, None, str(exc)
    return z_cm, run_profiles(run_path), run_fluxes(run_path), forces, forces_failure, lfo, curves, failure


def moving_plate_comparison(run_path: str | Path, scene, model=None) -> Comparison:
    """The particle run against the scene's moving-plate continuum (lfo.app.continuum.scene_continuum; ``model``:
    a research model with plate motion replacing the table's): the periodic state's z_CM and profiles, the
    Floquet LFO, the LFO's band forces (the continuum's plate, walls and lid against the particles' force
    response). ``continuum.wall_friction = "measured"`` calibrates on ``calibration_run`` (lfo compare names
    the compared run)."""
    from lfo.app.continuum import describe, scene_continuum

    run_path = Path(run_path)
    z_cm, profiles, fluxes, forces, forces_failure, particle_lfo, curves, failure = _particle_side(run_path, scene)
    sol = scene_continuum(scene, model)
    pf, lfo = sol.plate_frame, sol.lfo
    mgd = scene.mass * scene.driving.gravity * scene.grains.diameter
    tau_p = _lfo_value(particle_lfo, "tau_s")
    walls_p = None if forces is None else forces.walls.rate
    rows = [
        Row("z_cm", "<z_CM> above the plate (period mean)", "mm", 1e3 * z_cm, 1e3 * sol.z_cm_mean_m, TARGETS["z_cm"]),
        Row("z_density_max", "density maximum at (phase 0)", "mm", 1e3 * profiles.z_density_max, 1e3 * sol.z_density_max_m),
        Row("phi_max", "phi at the maximum", "", profiles.phi_max, sol.phi_max),
        Row("T_at_max", "T at the maximum", "m g d", profiles.summary()["T_at_max_over_mgd"],
            float(sol.T[int(sol.phi.argmax())]) / mgd),
        Row("side_wall_share", "side walls' share of the dissipation", "", fluxes.side_wall_share_of_dissipation, None),
        Row("plate_stiffness", "gas spring at the plate, k_plate/M", "1/s^2",
            None if forces is None else forces.plate.stiffness / forces.mass, pf.forces.plate[0]),
        Row("wall_friction_rate", "side walls' friction rate on the momentum", "1/s", walls_p, pf.forces.walls[1]),
        Row("plate_gas_rate", "plate + gas remove (2/tau - walls)", "1/s",
            None if tau_p is None or walls_p is None else 2.0 / tau_p - walls_p, pf.forces.plate[1] + pf.forces.lid[1]),
        Row("f_lfo", "f_LFO (PSD peak; Floquet)", "Hz", _lfo_value(particle_lfo, "f_lfo_hz"), lfo.f_lfo_hz, TARGETS["f_lfo"]),
        Row("tau", "tau (Floquet 1/sigma)", "s", tau_p, lfo.tau_s, TARGETS["tau"]),
        Row("i_lfo", "I_LFO", "m^2 s", _lfo_value(particle_lfo, "i_lfo"), None),
        Row("v_t2", "V_T^2", "m^2/s^2", _lfo_value(particle_lfo, "v_t2"), None),
    ]
    research = "" if model is None else f" (research model: {describe_model(model)})"
    notes = [f"continuum: {describe(scene)}{research}; {'; '.join(sol.notes)}",
             f"particles: {profiles.snapshots} snapshots after the {scene.run.transient:g} s transient",
             "continuum: the time-resolved plate has no noise spectrum (I_LFO, V_T^2 not predicted)"]
    if forces_failure:
        notes.append(f"particles: no force response: {forces_failure}")
    if particle_lfo is None:
        notes.append(f"particles: no LFO analysis: {failure}")
    elif not particle_lfo.peak_found:
        notes.append(f"particles: no LFO peak: {particle_lfo.reason}")
    notes += [f"continuum: {n}" for n in lfo.notes]
    return Comparison(scene=scene, rows=rows, particle_lfo=particle_lfo, continuum_lfo=lfo, particle_curves=curves,
                      particle_profiles=profiles, continuum_state=sol, predicted_spectrum=None, run_path=run_path,
                      plate_frame=pf, notes=notes)


def scene_comparison(run_path: str | Path, scene, model=None, cells: int | None = None,
                     plate_frame: bool = False) -> Comparison:
    """The particle run against the continuum of ``scene``'s [continuum] table, as ``lfo compare`` makes it.

    Moving plate (or a ``model`` with plate motion): :func:`moving_plate_comparison`. Fixed plate: :func:`compare`
    with the table's model (``model`` replaces it), its plug grid (``cells``: that many stretched cells
    instead), μ_w calibrated on this run when the table says "measured", and with ``plate_frame`` the
    moving plate's rows beside the fixed plate's. ``continuum.calibration_run`` must then name the run.
    """
    from hydro.model import ContinuumModel
    from lfo.app.continuum import steady_grid
    from lfo.core.errors import SceneError

    moving = model.plate_motion if model is not None else scene.continuum.plate == "moving"
    if moving:
        if plate_frame:
            raise SceneError("plate_frame (--plate-frame) adds the moving plate to a fixed plate's comparison; the "
                             "scene's continuum already has the moving plate (set continuum.plate = \"fixed\")")
        return moving_plate_comparison(run_path, scene, model)
    measured = scene.continuum.wall_friction == "measured"
    if model is None:
        model = ContinuumModel.from_scene(dataclasses.replace(
            scene, continuum=dataclasses.replace(scene.continuum, wall_friction=0.0, calibration_run=None)))
    grid = steady_grid(scene) if cells is None else None
    choice = None if not plate_frame else "measured" if measured else "model"
    return compare(run_path, model=model, cells=cells, grid=grid, plate_frame=choice, measured_walls=measured,
                   scene=scene)


PLATE_FRAME_CHOICES = ("model", "measured")


def _plate_frame_rows(scene, model, choice, forces, particle_lfo, z_cm):
    """The plate-frame continuum (PlateFrameLFO), its rows and notes (``compare``'s ``plate_frame``)."""
    from linear_stability.plate_frame_lfo import DEFAULTS, plate_frame_lfo

    if choice not in PLATE_FRAME_CHOICES:
        raise AnalysisError(f"plate_frame = {choice!r} is not allowed; use one of {', '.join(PLATE_FRAME_CHOICES)}")
    if choice == "measured" and forces is None:
        raise AnalysisError("the plate frame's wall friction cannot be calibrated: the run gives no side-wall "
                            "response (particles.force_response)")
    pf = plate_frame_lfo(scene, model, gamma_walls=forces.walls.rate if choice == "measured" else None)
    tau_p = _lfo_value(particle_lfo, "tau_s")
    walls_p = None if forces is None else forces.walls.rate
    rows = [
        Row("pf_z_cm", "plate frame: <z_CM> above the plate", "mm", 1e3 * z_cm, 1e3 * pf.state.z_cm_mean, TARGETS["z_cm"]),
        Row("pf_f_lfo", "plate frame: f_LFO (Floquet)", "Hz", _lfo_value(particle_lfo, "f_lfo_hz"), pf.lfo.frequency,
            TARGETS["f_lfo"]),
        Row("pf_tau", "plate frame: tau (Floquet)", "s", tau_p, pf.lfo.decay_time, TARGETS["tau"]),
        Row("pf_plate_stiffness", "plate frame: k_plate/M", "1/s^2",
            None if forces is None else forces.plate.stiffness / forces.mass, pf.forces.plate[0]),
        Row("pf_wall_friction_rate", "plate frame: side walls' friction rate", "1/s", walls_p, pf.forces.walls[1]),
        Row("pf_plate_gas_rate", "plate frame: plate + gas remove (2/tau - walls)", "1/s",
            None if tau_p is None or walls_p is None else 2.0 / tau_p - walls_p, pf.forces.plate[1] + pf.forces.lid[1]),
    ]
    config = ", ".join(f"{k} {v:g}" for k, v in DEFAULTS.items())
    notes = [f"plate frame: {describe_model(pf.model)}; {config}; periodic after {pf.state.periods} periods"
             f"{'' if pf.state.converged else ' (NOT converged)'}; LFO multiplier |mu| {abs(pf.floquet.lfo_multiplier):.4f}; "
             f"band forces' Newton residual {pf.forces.newton_residual:.1%} (linear_stability.mode_forces.floquet_response)"]
    if choice == "measured":
        notes.append(f"plate frame: mu_w = {pf.model.wall_friction:.4g} calibrated on the run's gamma_walls "
                     f"{walls_p:.4g} 1/s (period mean of the wall friction rate, hydro.wall_friction)")
    return pf, rows, notes


def _force_response(run_path: Path):
    """(the run's particles.force_response fit, None) or (None, why it is missing)."""
    from particles.force_response import run_force_response

    try:
        return run_force_response(run_path), None
    except (AnalysisError, RunFileError) as exc:
        return None, str(exc)


def measured_wall_friction(run_path: str | Path, model, cells: int | None = None, grid=None, state=None,
                           forces=None) -> float:
    """The kinetic-form μ_w under which ``model``'s continuum removes momentum at the rate the
    particle run's side walls do (:mod:`particles.force_response`, :mod:`hydro.wall_friction`):
    μ_w = γ_w,particles / (γ_w / μ_w)_continuum on the steady state (which μ_w does not change).
    ``state``: that steady state if solved already (else solved on ``cells`` or ``grid``); ``forces``:
    the run's force response if fitted already. Raises AnalysisError when the run gives no wall
    response or the walls do not damp (γ_w ≤ 0).
    """
    from hydro.fv_operator import FVOperator
    from hydro.steady import DEFAULT_CELLS, steady
    from hydro.wall_friction import friction_rate_per_mu
    from particles.force_response import run_force_response

    rate = (run_force_response(run_path) if forces is None else forces).walls.rate
    if not rate > 0.0:
        raise AnalysisError(f"the particles' side walls do not damp the column (friction rate "
                            f"{rate:.3g} 1/s): there is no wall friction to calibrate")
    kinetic = dataclasses.replace(model, friction_form="kinetic")
    if state is None:
        state = steady(run_scene(run_path), kinetic, cells=DEFAULT_CELLS if cells is None else cells, grid=grid)
    op = FVOperator(state.operator.scene, kinetic, state.operator.grid)
    return rate / friction_rate_per_mu(op, state.state)


def run_scene(run_path: str | Path):
    """The scene a run file holds."""
    with RunFile(run_path) as run:
        return run.scene


def _lfo_value(result: LFOResult | None, name: str) -> float | None:
    return getattr(result, name) if result is not None and result.peak_found else None


def format_comparison(c: Comparison) -> str:
    """The rows as an aligned text table; '—' where a route gives no value."""
    from lfo.core.result import format_value

    labels = [f"{r.label} ({r.unit})" if r.unit else r.label for r in c.rows]
    width = max(len(label) for label in labels) + 2
    lines = [f"{'':{width}}{'particles':>14}{'continuum':>14}{'difference':>12}  target"]
    for r, label in zip(c.rows, labels):
        p = "—" if r.particles is None else format_value(r.particles)
        q = "—" if r.continuum is None else format_value(r.continuum)
        rel = r.relative_difference
        d = "—" if rel is None else f"{100 * rel:+.1f} %"
        verdict = {True: "met", False: "MISSED", None: "not measured"}[r.within_target]
        t = "" if r.target is None else f"±{100 * r.target:.0f} % {verdict}"
        lines.append(f"{label:{width}}{p:>14}{q:>14}{d:>12}  {t}")
    particle_err = {"f_lfo": _lfo_value(c.particle_lfo, "f_lfo_err_hz"),
                    "tau": _lfo_value(c.particle_lfo, "tau_err_s"),
                    "2/eta": _lfo_value(c.particle_lfo, "tau_spectral_err_s"),
                    "i_lfo": _lfo_value(c.particle_lfo, "i_lfo_err")}
    errs = ", ".join(f"{k} ± {format_value(v)}" for k, v in particle_err.items() if v is not None)
    if errs:
        lines.append(f"particle standard errors: {errs}")
    return "\n".join(lines + [f"note: {n}" for n in c.notes])
