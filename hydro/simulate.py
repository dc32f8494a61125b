"""The time-dependent continuum: integrate the shared operator and write a run file.

``simulate(scene, out=RUN.h5, duration=..., noise=False, model=None, cells=100, method="BDF")``
integrates :class:`hydro.fv_operator.FVOperator` (docs/physics.md §4.1) from
:func:`hydro.dynamics_initial.initial_state` and writes, through
:class:`lfo.core.runfile.RunFileWriter` (route ``"hydro"``), in the particles' layout:

- ``timeseries/z_cm`` (m) at the scene's sample rate: the centre of mass in the lab frame,
  i.e. ∫ z n dz/∫ n dz of the plate-frame profile plus the plate position when the model
  resolves the plate (``plate_motion``); ``timeseries/plate_z`` = a0 sin(ω0 t) (m);
  ``timeseries/z_cm_plate_frame`` (m);
- ``snapshots/`` ``n`` (m⁻³, cells), ``u`` (m/s, faces incl. walls), ``T`` (J, cells) every
  ``snapshot_interval`` s, and ``stats/`` ``z_cells``, ``z_faces`` (m), mass drift, cost;
- ``checkpoint/``: the state vector, time, the random generator's state — every
  ``checkpoint_interval`` s of simulated time, so that ``simulate(None, out, resume=True)``
  continues (bit-identically for the fixed-step routes) after an interruption.

Integrators
-----------
- ``method="BDF"`` or ``"Radau"`` (deterministic): ``scipy.integrate.solve_ivp`` with the
  operator's sparse Jacobian (``jacobian="operator"``: :meth:`hydro.fv_operator.FVOperator.jacobian`, coloured
  forward differences with steps from the state's scale, as the θ route's; ``"differences"``: solve_ivp's own
  differences on the operator's sparsity pattern, steps from |y| and atol — the same solution, about as fast
  on the default runs and crawling on a fixed plate's plug grid with its near vacuum, see
  ``benchmarks/hydro_work_precision.py``), ONE call per checkpoint interval with ``t_eval`` at the
  samples inside it (no restart per sample: a restart costs a fresh Jacobian, LU and the
  order ramp-up). Tolerances ``rtol`` and
  ``atol = atol_scale × op.state_scale(y0)`` (per component: the near-vacuum under the lid
  needs relative accuracy, or T there turns negative).
- ``method="theta"`` or ``noise=True``: the fixed-step linearly implicit θ-method of
  :mod:`hydro.numerics.theta_stepper` with step ``dt`` (an integer fraction of the sample interval), with
  the Landau–Lifshitz increments of :mod:`hydro.noise` when ``noise``. Default θ = 1
  (L-stable, weak order 1): with θ = 1/2 (weak order 2, equilibrium fluctuations exact for
  any dt in the linear limit) the undamped stiff modes of the near-vacuum cells — very
  large conductivity and viscosity per grain — blow up once the heat noise is on
  (docs/measurements.md §2.4). θ = 1 damps the variance of a mode with rate |λ| by
  ≈ 1/(1 + |λ| dt/2): choose dt ≪ 1/(2π f_LFO); a linear mode λ is propagated as
  exp(λ_eff t), λ_eff = :func:`hydro.numerics.theta_stepper.effective_eigenvalue`. Positivity
  (:mod:`hydro.numerics.positive_steps`): a failure confined to cells holding < ``vacuum_grains``
  grains is repaired (old n, T back, the column's mass restored exactly); any other step
  leaving n ≤ 0 or E ≤ 0 is bisected up to ``max_halvings`` times (the noise split by a
  Brownian bridge), then SolverError. ``refresh`` reuses the Jacobian (and its band LU) over
  that many steps; ``heat_noise=False`` keeps only the stochastic stresses (and the plate's
  shot noise) of :mod:`hydro.noise`.

Start-up of the time-resolved plate: ``ramp_periods`` > 0 (with ``model.plate_motion``) lets the
plate's acceleration grow linearly from 0 to a0 ω0² over that many drive periods (a function of
the absolute time, so a resumed run ramps alike); ``plate_z`` and z_CM,lab then use the ramped
amplitude. Started from the fixed-wall steady state at full stroke, the default scene throws its
gas against the top wall in the first strokes and loses positivity there (hydro.plate_frame).

Drive schedule (``driving.schedule``, :mod:`lfo.core.drive_schedule`): the plate's stroke follows a0(t)
(:class:`hydro.drive_schedule.ScheduledPlate`, on top of the ramp); both integrators stop at every switch,
give the plate-frame gas the velocity jump of the plate there and restart. Such a run also writes
``timeseries/plate_amplitude`` (m) and ``timeseries/kinetic_energy`` (J, in the lab frame,
:func:`hydro.drive_schedule.lab_kinetic_energy`).

Grid: ``cells`` stretched cells (ratio ``stretch``) on the container, or on the column cut at
``column_height`` (:func:`continuum_scene`: a reflecting top in the near vacuum, for speed).
``stats/`` holds the integrator's cost: nfev (right-hand sides, the Jacobians' included), njev, nlu
(solve_ivp) or steps, rejected steps, smallest step, Jacobians, vacuum repairs and the grains they
restored (θ route), and the wall
time — all counted from the run's start: every checkpoint stores them (attribute ``cost``) and a
resumed run adds to them (:func:`_total_cost`).

Before anything is integrated the output path is checked (:mod:`lfo.core.output_files`) and the
run's disk, memory and (θ route) CPU time are estimated (:func:`lfo.core.resources.continuum_estimate`):
a run that does not fit is refused, a long one prints its estimate. A resumed run's
``duration`` may not be shorter than what the file holds.

Failures (a state that loses positivity, a step-size collapse, a wall-time budget exceeded)
raise :class:`lfo.core.errors.SolverError` naming the time, the cell and the field; the run file
then stays ``RUN.h5.part`` holding every block up to the last checkpoint.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from hydro.dynamics_initial import initial_state
from hydro.fv_operator import FVOperator
from hydro.model import ContinuumModel
from hydro.noise import LandauLifshitzNoise
from hydro.drive_schedule import ScheduledPlate, lab_kinetic_energy
from hydro.run_column import DEFAULT_CELLS, GRID_STRETCH, continuum_scene, run_grid
from hydro.numerics.positive_steps import DEFAULT_MAX_HALVINGS, DEFAULT_VACUUM_GRAINS, PositiveSteps
from lfo.core.errors import RunFileError, SceneError, SolverError
from lfo.core.output_files import check_output_path
from lfo.core.progress import progress_bar
from lfo.core.resources import check_estimate, continuum_estimate
from lfo.core.runfile import RunFileWriter, final_path, part_path
from lfo.core.scene import Scene

METHODS = ("BDF", "Radau", "theta")
JACOBIANS = ("operator", "differences")


@dataclasses.dataclass(frozen=True)
class Settings:
    """How a run integrates (stored in the checkpoint, so that a resumed run continues alike)."""

    cells: int = DEFAULT_CELLS
    stretch: float = GRID_STRETCH      # top/bottom cell size ratio of the stretched grid
    column_height: float = 0.0         # m: the continuum's top wall; 0: the container's height
    method: str = "BDF"
    noise: bool = False
    dt: float = 0.0               # fixed step (s) of the theta route; 0: from the sample rate
    theta: float = 1.0
    rtol: float = 1e-6
    atol_scale: float = 1e-9
    noise_amplitude: float = 1.0
    noise_min_grains: float = 1.0
    heat_noise: bool = True
    checkpoint_interval: float = 1.0   # s of simulated time
    snapshot_interval: float = 0.02    # s
    seed: int = 1
    refresh: int = 1              # theta route: Jacobian every `refresh` steps (hydro.numerics.theta_stepper)
    max_halvings: int = DEFAULT_MAX_HALVINGS   # theta route: bisection of rejected steps
    vacuum_grains: float = DEFAULT_VACUUM_GRAINS   # theta route: near-vacuum repair (hydro.numerics.positive_steps)
    ramp_periods: float = 0.0     # plate_motion: the plate's acceleration ramped up over this many drive periods
    jacobian: str = "operator"    # BDF/Radau: the operator's Jacobian, or solve_ivp's own "differences"

    def check(self) -> None:
        if self.method not in METHODS:
            raise SceneError(f"method = {self.method!r} is not allowed; use one of {', '.join(METHODS)}")
        if self.noise and self.method != "theta":
            raise SceneError(f"noise needs the fixed-step method 'theta', not {self.method!r}")
        if self.jacobian not in JACOBIANS:
            raise SceneError(f"jacobian = {self.jacobian!r} is not allowed; use one of {', '.join(JACOBIANS)}")
        for name in ("checkpoint_interval", "snapshot_interval", "rtol", "atol_scale"):
            if not getattr(self, name) > 0.0:
                raise SceneError(f"{name} = {getattr(self, name)!r} is not allowed; use > 0")
        if self.dt < 0.0:
            raise SceneError(f"dt = {self.dt!r} s is not allowed; use > 0 (or 0 for the default)")
        if int(self.refresh) != self.refresh or self.refresh < 1:
            raise SceneError(f"refresh = {self.refresh!r} is not allowed; use an integer >= 1")
        if self.column_height < 0.0:
            raise SceneError(f"column_height = {self.column_height!r} m is not allowed; use > 0 (or 0: the container's)")
        if not self.stretch >= 1.0:
            raise SceneError(f"stretch = {self.stretch!r} is not allowed; use >= 1")
        if not self.ramp_periods >= 0.0:
            raise SceneError(f"ramp_periods = {self.ramp_periods!r} is not allowed; use >= 0")
        if int(self.max_halvings) != self.max_halvings or self.max_halvings < 0:
            raise SceneError(f"max_halvings = {self.max_halvings!r} is not allowed; use an integer >= 0")


def simulate(scene, out, duration: float | None = None, noise: bool = False,
             model: ContinuumModel | None = None, cells: int | None = None, method: str = "BDF",
             *, dt: float | None = None, theta: float = 1.0, rtol: float = 1e-6,
             atol_scale: float = 1e-9, noise_amplitude: float = 1.0, noise_min_grains: float = 1.0,
             checkpoint_interval: float = 1.0, snapshot_interval: float = 0.02,
             refresh: int = 1, max_halvings: int = DEFAULT_MAX_HALVINGS,
             vacuum_grains: float = DEFAULT_VACUUM_GRAINS, heat_noise: bool = True,
             column_height: float = 0.0, stretch: float = GRID_STRETCH, ramp_periods: float = 0.0,
             jacobian: str = "operator", resume: bool = False, overwrite: bool = False, progress: bool = True,
             max_wall_time: float | None = None, initial: np.ndarray | None = None,
             transient: float | None = None) -> Path:
    """Integrate the continuum of ``scene`` to ``duration`` s (default scene.run.duration); write ``out``.

    The solver's own defaults: ``model=None`` is ``hydro.model.ContinuumModel()`` (fixed plate, constant e, flux
    plate; not the scene's ``[continuum]`` table) and ``method`` BDF. The scene's own model with the settings
    ``lfo hydro run`` uses (the moving plate's θ steps) is :func:`lfo.hydro_run`.
    ``noise=True`` selects fluctuating hydrodynamics (and the fixed-step method). ``jacobian`` (BDF, Radau):
    "operator" or "differences" (module docstring).
    ``resume=True`` continues the interrupted run ``out`` (scene, model and settings from the
    file; ``duration`` may extend it). ``initial``: a state vector to start from instead of
    :func:`~hydro.dynamics_initial.initial_state`. ``transient`` (s): the run's start-up transient, stored
    as the provenance attribute ``transient_s`` that the analysis cuts instead of the scene's
    run.transient (lfo.analysis.signal_io). Returns the finished run file's path.
    """
    started = time.perf_counter()
    if resume:
        writer, scene, model, settings, y, t, scale = _reopen(out)
        try:
            prior_cost = json.loads(writer.checkpoint[1].get("cost", "{}"))
            duration = duration if duration is not None else float(writer.checkpoint[1]["duration"])
            if not (duration * scene.run.sample_rate + 1e-9 >= writer.n_samples):
                raise RunFileError(f"duration = {duration!r} s is shorter than the {t:.6g} s that "
                                   f"{str(writer.path)!r} already holds; allowed: >= {t:.6g} s (or no duration)")
            check_estimate(_estimate(scene, settings, max(duration - t, 0.0)), writer.path)
        except BaseException:
            writer.close()
            raise
        op = _operator(scene, model, settings)
        rng = np.random.default_rng(settings.seed)
        if settings.noise:
            rng.bit_generator.state = json.loads(writer.checkpoint[1]["rng_state"])
        description = f"resumed at t = {t:.6g} s"
    else:
        model = model if model is not None else ContinuumModel()
        settings = Settings(cells=cells or DEFAULT_CELLS, method="theta" if noise else method, noise=noise,
                            dt=dt or 0.0, theta=theta, rtol=rtol, atol_scale=atol_scale,
                            noise_amplitude=noise_amplitude, noise_min_grains=noise_min_grains,
                            checkpoint_interval=checkpoint_interval, snapshot_interval=snapshot_interval,
                            seed=scene.run.seed, refresh=refresh, max_halvings=max_halvings,
                            vacuum_grains=vacuum_grains, heat_noise=heat_noise, column_height=column_height,
                            stretch=stretch, ramp_periods=ramp_periods, jacobian=jacobian)
        settings.check()
        check_output_path(final_path(out), part_path(out))
        duration = duration if duration is not None else scene.run.duration
        if not (duration > 0.0 and math.isfinite(duration)):
            raise SceneError(f"duration = {duration!r} s is not allowed; use > 0")
        check_estimate(_estimate(scene, settings, duration), final_path(out))
        prior_cost = {}
        op = _operator(scene, model, settings)
        if initial is not None:
            y, description = np.array(initial, dtype=float), "given initial state"
        else:
            y, description = initial_state(op)
        t = 0.0
        scale = op.state_scale(y)
        rng = np.random.default_rng(settings.seed)
        writer = RunFileWriter.create(out, scene, route="hydro", fs=scene.run.sample_rate, overwrite=overwrite,
                                      attrs={"model": json.dumps(dataclasses.asdict(model)),
                                             "settings": json.dumps(dataclasses.asdict(settings)),
                                             "initial_state": description,
                                             **({} if transient is None else {"transient_s": float(transient)})})
        writer.set_stats({"z_cells": op.grid.centres, "z_faces": op.grid.faces,
                          "initial_mass_drift": op.mass(y) / op.mass_per_area - 1.0})
    if not duration > 0.0:
        raise SceneError(f"duration = {duration!r} s is not allowed; use > 0")
    try:
        integrator = _integrator(op, settings, rng, y, scale)
        integrator.prior_cost, integrator.started = prior_cost, started
        integrator.deadline = None if max_wall_time is None else started + max_wall_time
        run = _Run(op, writer, settings, integrator, scene, model, duration, max_wall_time, started)
        run.advance(t, y, progress)
    except BaseException:
        writer.close()
        raise
    _, attrs = writer.checkpoint
    writer.set_stats({"mass_drift": attrs["mass_drift"], **_total_cost(integrator)})
    return writer.finish()


def _estimate(scene, settings: Settings, duration: float):
    """The run's cost (lfo.core.resources.continuum_estimate) on its grid with its step."""
    step = None
    if settings.method == "theta":
        fs = scene.run.sample_rate
        dt = settings.dt if settings.dt > 0.0 else 0.5 / fs
        step = 1.0 / (fs * max(1, math.ceil((1.0 / fs) / dt - 1e-9)))
    return continuum_estimate(scene, duration, settings.cells, settings.checkpoint_interval,
                              settings.snapshot_interval, step)


def _total_cost(integrator) -> dict:
    """The integrator's counters and the wall time since the run's start: this process's added to
    those of the processes before it (the checkpoint's ``cost``); smallest step: the minimum."""
    now = {**integrator.cost(), "wall_time_s": time.perf_counter() - integrator.started}
    total = dict(now)
    for key, before in integrator.prior_cost.items():
        if key == "smallest_step_s":
            total[key] = min(before, now.get(key, math.inf))
        elif key != "step_s" and key in now:
            total[key] = before + now[key]
    return total


def _operator(scene, model: ContinuumModel, settings: Settings) -> FVOperator:
    """The operator on the run's grid; with ``column_height`` the continuum's column ends there."""
    return FVOperator(continuum_scene(scene, settings.column_height), model,
                      run_grid(scene, settings.cells, settings.stretch, settings.column_height))


def _reopen(out):
    """Writer, scene, model, settings, state and time of an interrupted run."""
    writer = RunFileWriter.resume(out)
    try:
        scene = Scene.from_toml_text(writer.scene_text, source=f"{writer.path}:scene")
        provenance = writer.provenance
        arrays, attrs = writer.checkpoint
        model = ContinuumModel(**json.loads(provenance["model"]))
        settings = Settings(**{"jacobian": "differences", **json.loads(provenance["settings"])})  # files before it
    except BaseException:
        writer.close()
        raise
    return writer, scene, model, settings, np.asarray(arrays["y"], dtype=float), float(attrs["t"]), arrays["scale"]


class _Run:
    """The loop over checkpoint intervals: integrate, sample, write."""

    def __init__(self, op, writer, settings, integrator, scene, model, duration, max_wall_time, started):
        self.op, self.writer, self.settings, self.integrator = op, writer, settings, integrator
        self.duration, self.max_wall_time, self.started = duration, max_wall_time, started
        self.fs = scene.run.sample_rate
        self.a0, self.omega = scene.driving.amplitude, scene.omega0
        self.plate_in_frame = model.plate_motion
        self.ramp = integrator.ramp
        self.snapshot_every = max(1, int(round(settings.snapshot_interval * self.fs)))

    def advance(self, t: float, y: np.ndarray, progress: bool) -> None:
        n_done = self.writer.n_samples
        n_total = int(math.floor(self.duration * self.fs + 1e-9))
        per_chunk = max(1, int(round(self.settings.checkpoint_interval * self.fs)))
        with progress_bar(total=round(self.duration, 6), initial=round(t, 6), unit="s", disable=not progress,
                          desc="hydro", bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]") as bar:
            while n_done < n_total:
                k = np.arange(n_done + 1, min(n_done + per_chunk, n_total) + 1)
                times = k / self.fs
                states, y = self.integrator.run(t, y, times)
                self._write(k, times, states, y)
                bar.update(times[-1] - t)
                t, n_done = float(times[-1]), int(k[-1])
                if self.max_wall_time is not None and time.perf_counter() - self.started > self.max_wall_time:
                    raise SolverError(f"wall-time budget of {self.max_wall_time:g} s exceeded at t = {t:.4g} s "
                                      f"of {self.duration:g} s (the run is checkpointed; resume to continue)")

    def _write(self, k, times, states, y_end):
        op = self.op
        z_frame = np.array([op.z_cm(s) for s in states])
        factor = np.array([self.ramp.factor(t) for t in times])
        plate = self.a0 * factor * np.sin(self.omega * times)
        z_lab = z_frame + plate if self.plate_in_frame else z_frame
        block = {"z_cm": z_lab, "plate_z": plate, "z_cm_plate_frame": z_frame}
        if self.ramp.schedule.active:
            v_plate = self.a0 * factor * self.omega * np.cos(self.omega * times) * self.plate_in_frame
            block.update(plate_amplitude=self.a0 * factor,
                         kinetic_energy=np.array([lab_kinetic_energy(op, s, v) for s, v in zip(states, v_plate)]))
        snap = np.flatnonzero(k % self.snapshot_every == 0)
        if snap.size:
            fields = [op.fields(states[j]) for j in snap]
            self.writer.append_snapshots(times[snap], {"n": np.array([f[0] for f in fields]),
                                                       "u": np.array([f[1] for f in fields]),
                                                       "T": np.array([f[2] for f in fields])})
        drift = op.mass(y_end) / op.mass_per_area - 1.0
        self.writer.append_block(block, checkpoint={"y": y_end, "scale": self.integrator.scale},
                                 checkpoint_attrs={"t": float(times[-1]), "duration": self.duration,
                                                   "rng_state": self.integrator.rng_state(),
                                                   "mass_drift": drift,
                                                   "cost": json.dumps(_total_cost(self.integrator))})


def _integrator(op, settings: Settings, rng, y0, scale):
    """The integrator; ``scale`` (typical size of each component, from the run's initial state and
    kept in the checkpoint) sets tolerances and difference steps, so a resumed run continues alike."""
    if settings.method == "theta":
        return _FixedStep(op, settings, rng, y0, scale)
    return _SolveIvp(op, settings, y0, scale)


class _Positivity:
    """Checks a state and names where it fails (cell, height, field)."""

    def __init__(self, op):
        self.op = op

    def problem(self, y: np.ndarray) -> str | None:
        op = self.op
        n, E = y[op.n_slice], y[op.energy_slice]
        if not np.all(np.isfinite(y)):
            i = int(np.argmax(~np.isfinite(y)))
            return f"a non-finite state component (index {i} of {y.size})"
        for name, values in (("n", n), ("T", E)):
            if np.any(values <= 0.0):
                i = int(np.argmin(values))
                return (f"{name} <= 0 in cell {i} at z = {1e3 * op.grid.centres[i]:.2f} mm "
                        f"(n there = {n[i]:.3g} m^-3)")
        return None


class _SolveIvp:
    """solve_ivp (BDF/Radau) over one checkpoint interval per call, with the operator's Jacobian or its own
    differences on the operator's sparsity pattern (``settings.jacobian``)."""

    def __init__(self, op, settings: Settings, y0, scale):
        self.op, self.settings, self.scale = op, settings, scale
        self.ramp = _ramp(op, settings)
        self.atol = settings.atol_scale * scale
        self.jac = ({"jac": self._jacobian} if settings.jacobian == "operator"
                    else {"jac_sparsity": op.jac_sparsity()})
        self.check = _Positivity(op)
        self.nfev = self.njev = self.nlu = 0
        self.first_invalid = None

    def _jacobian(self, t, y):
        """∂f/∂y at (t, y), sparse: the operator's coloured differences of :meth:`_rhs` (the ramp's plate at t)."""
        return self.op.jacobian(t, y, terms=self._rhs)

    def _rhs(self, t, y):
        """op.rhs (counted), remembering the first trial state at which it is not finite (for the message)."""
        _check_deadline(self.deadline, t)
        self.nfev += 1
        self.ramp.apply(t)
        f = self.op.rhs(t, y)
        if self.first_invalid is None and not np.all(np.isfinite(f)):
            self.first_invalid = f"at t = {t:.6g} s the integrator tried a state with {self.check.problem(y)}"
        return f

    def run(self, t0: float, y0: np.ndarray, times: np.ndarray):
        """The states at ``times`` (s) from y0 at t0, integrated piecewise between the drive's switches
        (a state at a switch's time is the one after its kick)."""
        states, y = [], y0
        for switch in self.ramp.switches_in(t0, float(times[-1])) + [None]:
            t_end = float(times[-1]) if switch is None else switch.time
            inside = times[(times > t0) & (times <= t_end)]
            if t_end > t0:
                at_end = inside.size > 0 and inside[-1] == t_end
                part = self._solve(t0, y, inside if at_end else np.append(inside, t_end))
                y = part[-1].copy()
                states.append(part[:inside.size])
            if switch is not None:
                y, t0 = self.ramp.kick(y, switch), switch.time
                if states and states[-1].shape[0] and inside.size and inside[-1] == t0:
                    states[-1][-1] = y
        states = np.concatenate(states)
        return states, y.copy()

    def _solve(self, t0: float, y0: np.ndarray, times: np.ndarray) -> np.ndarray:
        """The states at ``times`` (s, the last the end) of one solve_ivp call from (t0, y0)."""
        self.first_invalid = None
        try:
            sol = solve_ivp(self._rhs, (t0, float(times[-1])), y0, method=self.settings.method,
                            t_eval=times, rtol=self.settings.rtol, atol=self.atol, **self.jac)
        except (RuntimeError, ValueError, ZeroDivisionError) as exc:   # singular LU from a NaN Jacobian
            raise SolverError(f"{self.settings.method} failed between t = {t0:.6g} and {times[-1]:.6g} s "
                              f"({exc}): {self.first_invalid or 'no invalid state seen'}") from None
        self.njev += sol.njev
        self.nlu += sol.nlu
        if sol.status != 0:
            last = sol.y[:, -1] if sol.y.size else y0
            raise SolverError(f"{self.settings.method} stopped at t = {sol.t[-1] if sol.t.size else t0:.6g} s: "
                              f"{sol.message} ({self.first_invalid or self.check.problem(last) or 'last state valid'})")
        states = sol.y.T
        for state, t in zip(states, sol.t):
            problem = self.check.problem(state)
            if problem:
                raise SolverError(f"the continuum lost positivity at t = {t:.6g} s: {problem}")
        return states

    def rng_state(self) -> str:
        return "{}"

    def cost(self) -> dict:
        return {"nfev": self.nfev, "njev": self.njev, "nlu": self.nlu}


class _FixedStep:
    """The θ-method with an integer number of steps per sample, with or without noise.

    Every step goes through :class:`hydro.numerics.positive_steps.PositiveSteps`: a step that leaves
    n ≤ 0 or E ≤ 0 is redone in halves (the noise split by a Brownian bridge), and a step
    that still fails at h/2^max_halvings raises SolverError naming field, cell, height, time.
    """

    def __init__(self, op, settings: Settings, rng, y0, scale):
        self.op, self.settings, self.rng, self.scale = op, settings, rng, scale
        self.ramp = _ramp(op, settings)
        fs = op.scene.run.sample_rate
        dt = settings.dt if settings.dt > 0.0 else _default_step(op)
        self.substeps = max(1, int(math.ceil((1.0 / fs) / dt - 1e-9)))
        self.h = 1.0 / (fs * self.substeps)
        self.stepper = op.theta_stepper(scale, settings.theta, settings.refresh)
        noise = (LandauLifshitzNoise(op, rng, amplitude=settings.noise_amplitude, min_grains=settings.noise_min_grains,
                                     heat_noise=settings.heat_noise) if settings.noise else None)
        self.steps = PositiveSteps(op, self.stepper, noise, rng, max_halvings=settings.max_halvings,
                                   vacuum_grains=settings.vacuum_grains)

    def run(self, t0: float, y0: np.ndarray, times: np.ndarray):
        fs = self.op.scene.run.sample_rate
        y = y0
        states = np.empty((times.size, y0.size))
        k0 = int(round(t0 * fs))
        for j in range(times.size):
            for s in range(self.substeps):
                t = (k0 + j + s / self.substeps) / fs
                t_next = (k0 + j + (s + 1) / self.substeps) / fs
                _check_deadline(self.deadline, t)
                for switch in self.ramp.switches_in(t, t_next):     # a drive switch inside the step: split it
                    self.ramp.apply(t)
                    y = self.steps.advance(t, y, switch.time - t)
                    y, t = self.ramp.kick(y, switch), switch.time
                if t_next > t:
                    self.ramp.apply(t)
                    y = self.steps.advance(t, y, t_next - t)
            states[j] = y
        return states, y.copy()

    def rng_state(self) -> str:
        return json.dumps(self.rng.bit_generator.state)

    def cost(self) -> dict:
        return {"steps": self.steps.substeps, "step_s": self.h, "rejected_steps": self.steps.rejected,
                "smallest_step_s": self.steps.smallest, "jacobians": self.stepper.evaluations,
                "vacuum_repairs": self.steps.repairs, "vacuum_repaired_grains": self.steps.repaired_grains}


def _ramp(op, settings: Settings) -> ScheduledPlate:
    """The plate's stroke over time: the start-up ramp of its acceleration (none without plate motion or with
    ramp_periods = 0) times the scene's drive schedule (hydro.drive_schedule)."""
    return ScheduledPlate(op, settings.ramp_periods if op.model.plate_motion and op.scene.driving.frequency > 0 else 0.0)


def _check_deadline(deadline, t):
    if deadline is not None and time.perf_counter() > deadline:
        raise SolverError(f"wall-time budget exceeded at t = {t:.6g} s, inside an integration interval "
                          "(the integrator is not progressing fast enough; nothing after the last checkpoint is kept)")


def _default_step(op) -> float:
    """Half the sample interval, and at most 1/40 of the drive period when the plate is resolved."""
    dt = 0.5 / op.scene.run.sample_rate
    if op.model.plate_motion and op.scene.driving.frequency > 0.0:
        dt = min(dt, 1.0 / (40.0 * op.scene.driving.frequency))
    return dt

