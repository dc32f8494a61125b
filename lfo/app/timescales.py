"""The three time scales τ_osc, τ_heat, τ_diss measured by one protocol in every route.

Protocol (:mod:`lfo.core.drive_schedule`): the scene is run twice per seed, once with
``driving.schedule = "step"`` (a0 stepped by ``step`` up and back down at upward zero crossings,
each level held ``hold`` s, ``repeats`` cycles) and once with ``"off"`` (the plate stopped at its
mean position for ``off_hold`` s, then driven again for ``off_recover`` s: the energy has fallen by far
more than the fit needs within 0.15 s on the default scene, a bed left to come to rest on the stopped
plate costs the event engine collisions without end, and the bed thrown up when the drive restarts
takes seconds to settle back to its driven state — 1 s is not enough on the default scene). The responses are averaged over switches and
seeds and fitted (:mod:`lfo.analysis.step_response`):

- τ_heat: the relaxation time of the kinetic energy after a step (``"exp"`` fit; step up and step
  down fitted separately and combined with inverse-variance weights) — the time the column's
  energy takes to reach its new level;
- τ_osc and τ_lfo: z_CM after a step rings as a damped oscillation (the LFO struck by the step), fitted by
  z_inf + a e^(−t/τ_lfo) cos(t/τ_osc + φ) (``"dcos"``; up and down combined as for τ_heat): τ_osc = 1/ω is
  the oscillation's time per radian, τ_lfo its decay time — the measured counterparts of 1/Im λ and
  −1/Re λ of the LFO eigenvalue λ of the modes route;
- τ_diss: the drive-off's initial cooling time E(0)/|dE/dt(0)| of the fluctuation energy E, the kinetic
  energy less the bed's ½ M V_CM², after the plate stops: the time the initial loss rate (the dissipation and
  the plate now at rest) takes to remove the initial fluctuation energy. Measured routes: E after the stop is
  fitted by c + a e^(−t/τ) (``"exp"`` with offset, at the sample resolution, until it first rises again — the
  plug landing on the stopped plate turns its fall into fluctuations — or has fallen to :data:`COOLING_FLOOR`
  of its first bin, before the bed comes to rest) and τ_diss is the fit's E(0)/|E'(0)| = τ (c + a)/a
  (``"initial_time"``; the fit's τ, the decay time of E's excess over the offset c, is the same only when
  c = 0, and is kept in the fit). Not the kinetic energy alone: the bed in flight when the plate stops gains
  kinetic energy as it falls. Modes: K0/|dK/dt(0)| of the fixed plate's steady state, where u = 0 so that K0
  is all fluctuation energy and dK/dt(0) = dE/dt(0) (:mod:`linear_stability.mode_response`): the same
  quantity, which the linear modes predict exactly (they give only the initial rate, no decay curve to fit).

Routes: ``particles`` (the event-driven engine, one run per seed and protocol), ``continuum`` (the
time-dependent continuum of the scene's [continuum] table, with the settings of ``lfo hydro run``;
deterministic, one run per protocol; a drive-off run that loses positivity as the gas freezes is
analysed up to its last checkpoint) and ``modes`` (:func:`mode_times`: the fixed plate's predicted responses
as sums of linear modes, :mod:`linear_stability.mode_response`, as bin means on the measured routes' bins,
fitted by the same fits — deterministic, one window, so no standard errors; the fits' covariance errors,
kept in their JSON, measure only how far a sum of modes is from one exponential or one damped cosine).
Beside the modes route's protocol times, its "named modes" (:func:`lfo.app.continuum.solution_timescales`,
the times ``lfo eigen`` and ``lfo run`` report: the LFO's 1/|Im λ| and −1/Re λ, the slowest thermal and
dissipative modes' −1/Re λ) are reported as a separate block: they are other quantities (a mode's decay
time, not the response to a protocol). Beside them all the paper's
scalings τ_osc = a0 f0/g, τ_heat = F a0 f0/g, τ_diss = a0 f0/(g ε F), ε = 1 − e² with e the continuum
model's grain restitution (:mod:`linear_stability.timescales`).

Run files are kept in a work folder (default ``out/``) under names made from the protocol scene,
so a second call reuses finished runs and resumes interrupted ones (:func:`lfo.app.routes.cached_run`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo.analysis.step_response import average, fit_response, run_responses
from lfo.core.errors import AnalysisError, SceneError, SolverError
from lfo.core.scene import Scene

ROUTES = ("particles", "continuum", "modes")
SCALES = ("tau_osc", "tau_heat", "tau_diss", "tau_lfo")
#: The drive-off fit stops where the energy's excess over its minimum has fallen to this fraction of the first bin's.
COOLING_FLOOR = 0.05
#: Checkpoints of the protocol's continuum runs (s): a drive-off run that fails keeps its samples up to the last.
CONTINUUM_CHECKPOINT = 0.05
#: Time bins (s) of the temperature-profile responses, and the particle runs' snapshots per second.
PROFILE_BIN = 0.1
SNAPSHOT_RATE = 20.0
#: What each scale is measured from: (protocols, quantity, fit model, fitted parameter).
MEASURED_FROM = {"tau_heat": (("step_up", "step_down"), "kinetic_energy", "exp", "tau"),
                 "tau_osc": (("step_up", "step_down"), "z_cm", "dcos", "tau_osc"),
                 "tau_diss": (("drive_off",), "fluctuation_energy", "exp", "initial_time"),
                 "tau_lfo": (("step_up", "step_down"), "z_cm", "dcos", "tau")}
#: Step times also measured from the first bins (lfo.analysis.fast_relaxation): a relaxation within one drive period.
FIRST_BIN = ("tau_heat",)
#: A measured time is resolved when its two-sided interval at this confidence excludes zero (a mean of the step up
#: and step down: when one of them is resolved and the mean's interval excludes zero).
RESOLVED_CONFIDENCE = 0.95


@dataclass(frozen=True)
class Protocol:
    """The protocol's settings: relative step, hold per level (s), how long the plate stays stopped (s), cycles,
    first switch (s), seeds."""

    step: float = 0.1
    hold: float = 1.0
    repeats: int = 4
    start: float | None = None      # None: the scene's run.transient
    seeds: int = 1
    off_hold: float = 0.15
    off_recover: float = 3.0

    def scene(self, scene: Scene, kind: str, seed_offset: int = 0) -> Scene:
        """``scene`` with the ``kind`` ("step" or "off") schedule, run until its last hold ends, its transient
        up to the first switch, seed + offset."""
        start = scene.run.transient if self.start is None else self.start
        values = {"driving.schedule": kind, "driving.schedule_step": self.step,
                  "driving.schedule_hold": self.off_hold if kind == "off" else self.hold,
                  "driving.schedule_recover": self.off_recover if kind == "off" else self.hold,
                  "driving.schedule_repeats": self.repeats, "driving.schedule_start": start,
                  "run.seed": scene.run.seed + seed_offset, "run.transient": start,
                  "run.duration": max(scene.run.duration, start + 1.0)}
        out = scene.with_values(values)
        from lfo.core.drive_schedule import DriveSchedule

        end = DriveSchedule.from_scene(out).end_time()
        return out.with_values({"run.duration": end + 1.0 / out.run.sample_rate})

    @classmethod
    def for_duration(cls, duration: float, start: float, hold: float, **kw) -> Protocol:
        """The protocol whose runs last about ``duration`` s: as many (switch, hold, switch back, hold) cycles as fit."""
        repeats = int(math.floor((duration - start) / (2.0 * hold) + 1e-9))     # the step run's cycles
        if repeats < 1:
            raise SceneError(f"--duration {duration!r} s holds no cycle of 2 x hold = {2 * hold:g} s after the start "
                             f"at {start:g} s; allowed: >= {start + 2 * hold:g} s")
        return cls(hold=hold, repeats=repeats, start=start, **kw)


@dataclass
class RouteTimes:
    """One route's three times (s) with standard errors (None: not measured), fits and responses."""

    name: str
    times: dict[str, float | None] = field(default_factory=dict)
    errors: dict[str, float | None] = field(default_factory=dict)
    resolved: dict[str, bool] = field(default_factory=dict)     # scale -> its interval excludes 0 (measured routes)
    responses: dict = field(default_factory=dict)      # (protocol, quantity) -> Response
    profiles: dict = field(default_factory=dict)       # protocol -> ProfileResponse of T(z)
    predicted: dict = field(default_factory=dict)      # protocol -> {"t": s, quantity: values} (modes)
    fits: dict = field(default_factory=dict)           # (protocol, quantity) -> Fit
    notes: list[str] = field(default_factory=list)
    first_bin: dict = field(default_factory=dict)      # scale -> FastRelaxation: the step's first-bin time
    named: dict | None = None                          # modes: the named modes' times (solution_timescales)

    def to_dict(self) -> dict:
        extra = {} if self.named is None else {"named_modes": self.named}
        return {"times_s": self.times, "errors_s": self.errors, "resolved": self.resolved, "notes": self.notes, **extra,
                "first_bin": {scale: b.to_dict() for scale, b in self.first_bin.items()},
                "fits": {f"{p}/{q}": f.to_dict() for (p, q), f in self.fits.items()},
                "windows": {f"{p}/{q}": r.windows for (p, q), r in self.responses.items()},
                "responses": {f"{p}/{q}": r.to_dict() for (p, q), r in self.responses.items()},
                "temperature_profiles": {p: r.to_dict() for p, r in self.profiles.items()},
                "predicted": {p: {k: np.asarray(v).tolist() for k, v in r.items()} for p, r in self.predicted.items()}}


def paper_scalings(scene: Scene) -> dict[str, float]:
    """The paper's τ_osc, τ_heat, τ_diss (s), the ε = 1 − e² they use (the continuum model's e), and m g d (J),
    the unit of the temperature profiles."""
    from hydro.model import ContinuumModel

    e = ContinuumModel.from_scene(scene).grain_restitution(scene) if scene.continuum.wall_friction != "measured" \
        else ContinuumModel().grain_restitution(scene)
    eps = 1.0 - e * e
    return {"tau_osc": scene.tau_osc, "tau_heat": scene.tau_heat,
            "tau_diss": scene.tau_d / eps if eps > 0 else math.inf, "epsilon": eps,
            "mgd_J": scene.mass * scene.driving.gravity * scene.grains.diameter}


def measure(responses: dict, name: str, deterministic: bool = False, before: tuple[float, float] | None = None
            ) -> RouteTimes:
    """The times of a route from its responses {(protocol, quantity): Response} (module docstring).

    ``deterministic`` and ``before`` go to the first-bin times (:func:`lfo.analysis.fast_relaxation.fast_relaxation`):
    a route without noise, and the levels before the up and the down step where the responses are not an
    alternating schedule's (the modes' deviations from one steady state: (0, 0))."""
    out = RouteTimes(name, responses=responses)
    for scale, (protocols, quantity, model, parameter) in MEASURED_FROM.items():
        values, resolved = [], []        # (time, error) and whether its interval excludes 0, per fit
        for protocol in protocols:
            response = responses.get((protocol, quantity))
            if response is None:
                continue
            fit = out.fits.get((protocol, quantity))
            if fit is None:
                off = protocol == "drive_off"
                try:
                    fit = fit_response(response, model, floor=COOLING_FLOOR if off else None, to_minimum=off)
                except AnalysisError as exc:
                    out.notes.append(f"{scale} from {quantity} {protocol}: {exc}")
                    continue
                out.fits[(protocol, quantity)] = fit
            values.append((fit.params[parameter], fit.errors[parameter]))
            resolved.append(bool(fit.interval(parameter, RESOLVED_CONFIDENCE)[0] > 0))
        out.times[scale], out.errors[scale] = _combine(values)
        if values:
            out.resolved[scale] = any(resolved) and (len(values) == 1 or _resolved(out.times[scale], out.errors[scale]))
        if scale in FIRST_BIN:
            _first_bin(out, scale, quantity, deterministic, before)
    return out


def _first_bin(out: RouteTimes, scale: str, quantity: str, deterministic: bool, before) -> None:
    """A step time from the first bins (:mod:`lfo.analysis.fast_relaxation`; an upper bound for noisy responses, the
    exponential's time with the same first-bin fraction for deterministic ones), the late levels from the second
    half of the hold."""
    from lfo.analysis.fast_relaxation import fast_relaxation

    pair = [out.responses.get((protocol, quantity)) for protocol in ("step_up", "step_down")]
    if any(r is None for r in pair):
        return
    try:
        out.first_bin[scale] = fast_relaxation(pair, late_from=0.5 * float(pair[0].t[-1]),
                                            confidence=RESOLVED_CONFIDENCE, deterministic=deterministic,
                                            before=before)
    except AnalysisError as exc:
        out.notes.append(f"{scale}: no first-bin time ({exc})")


def _resolved(value: float, error: float | None) -> bool:
    """Whether an inverse-variance mean's 95 % interval (normal) excludes 0."""
    if error is None or not math.isfinite(error):
        return False
    from scipy import stats

    return bool(value - stats.norm.ppf(0.5 + RESOLVED_CONFIDENCE / 2) * error > 0)


def _combine(values) -> tuple[float | None, float | None]:
    """Inverse-variance mean of (value, error) pairs (the plain mean where an error is missing)."""
    if not values:
        return None, None
    if len(values) == 1:
        return values[0]
    errors = np.array([e for _, e in values])
    x = np.array([v for v, _ in values])
    if not np.all(np.isfinite(errors) & (errors > 0)):
        return float(x.mean()), None
    w = 1.0 / errors**2
    return float((w * x).sum() / w.sum()), float(1.0 / math.sqrt(w.sum()))


# ------------------------------------------------------------------ routes
def particle_times(scene: Scene, protocol: Protocol, workdir: Path, progress: bool = True) -> RouteTimes:
    """The particle route: one run per seed and protocol ("step", "off"), the responses pooled over seeds."""
    from lfo.app.routes import cached_run, run_file_name
    from lfo.core.output_files import ensure_folder
    from particles.simulate import simulate

    ensure_folder(workdir)
    notes, paths = [], {}
    for kind in ("step", "off"):
        for k in range(protocol.seeds):
            run_scene = protocol.scene(scene, kind, k)
            path = workdir / run_file_name(run_scene, f"timescales-{kind}", run_scene.run.duration)
            every = max(1, round(run_scene.run.sample_rate / SNAPSHOT_RATE))
            done = cached_run(path, make=lambda: simulate(run_scene, out=path, progress=progress, snapshots_every=every),
                              resume=lambda: simulate(resume=path, progress=progress))
            notes.append(f"{done} {path}")
            paths.setdefault(kind, []).append(path)
    out = particle_runs_times(paths, scene)
    out.notes = notes + out.notes
    return out


def particle_runs_times(paths: dict, scene: Scene, profiles: bool = True) -> RouteTimes:
    """The particle route's times from finished run files {"step": [paths], "off": [paths]} (runs of ``scene``'s
    protocol, any number of seeds, pooled), with the temperature-profile responses unless ``profiles`` is False."""
    responses, notes, profile_responses = {}, [], {}
    for kind, files in paths.items():
        responses.update(run_responses(files))
        if profiles:
            profile_responses.update(_profile_responses(files, "particles", scene, notes))
    out = measure(responses, "particles")
    out.profiles = profile_responses
    out.notes = notes + out.notes
    return out


def continuum_times(scene: Scene, protocol: Protocol, workdir: Path, progress: bool = True) -> RouteTimes:
    """The continuum route: the time-dependent continuum of the scene's table, one run per protocol."""
    import hashlib

    from hydro.simulate import simulate
    from lfo.app.commands.hydro_run import run_settings
    from lfo.app.routes import cached_run, run_file_name
    from lfo.core.output_files import ensure_folder
    from lfo.core.runfile import part_path

    ensure_folder(workdir)
    responses, notes, profiles = {}, [], {}
    for kind in ("step", "off"):
        run_scene = protocol.scene(scene, kind)
        settings, model = run_settings(run_scene, None, {})
        settings.pop("transient", None)
        route = "timescales-hydro-" + kind + "-" + hashlib.sha256(
            repr((sorted(settings.items()), model, run_scene.continuum)).encode()).hexdigest()[:6]
        path = workdir / run_file_name(run_scene, route, run_scene.run.duration)
        try:
            done = cached_run(path, make=lambda: simulate(run_scene, path, model=model, progress=progress,
                                                          checkpoint_interval=CONTINUUM_CHECKPOINT, **settings),
                              resume=lambda: simulate(None, path, resume=True, progress=progress))
            notes.append(f"{done} {path}")
        except SolverError as exc:
            if not part_path(path).exists():
                raise
            notes.append(f"{kind}: the run stopped ({str(exc)[:120]}...); its samples up to the last checkpoint "
                         f"are used ({part_path(path)})")
            path = part_path(path)
        try:
            responses.update(run_responses([path]))
        except AnalysisError as exc:
            notes.append(f"{kind}: {exc}")
        profiles.update(_profile_responses([path], "continuum", scene, notes))
    out = measure(responses, "continuum", deterministic=True)
    out.profiles = profiles
    out.notes = notes + out.notes
    return out


def profile_grid(scene: Scene) -> np.ndarray:
    """Heights (m) of the temperature profiles: bins of particles.profiles' height from the plate's lowest
    position up to the continuum's column."""
    from particles.profiles import DEFAULT_BIN_DIAMETERS

    dz = DEFAULT_BIN_DIAMETERS * scene.grains.diameter
    top = min(scene.container.height, scene.continuum.column_height)
    return -scene.driving.amplitude + (np.arange(int(math.ceil((top + scene.driving.amplitude) / dz))) + 0.5) * dz


def _profile_responses(paths, route: str, scene: Scene, notes: list) -> dict:
    """{protocol: ProfileResponse of T(z)} of a route's run files, averaged over switches and runs."""
    from lfo.analysis.step_response import average_profiles, profile_windows
    from lfo.core.drive_schedule import DriveSchedule
    from lfo.core.runfile import RunFile

    z = profile_grid(scene)
    blocks: dict = {}
    for path in paths:
        with RunFile(path) as rf:
            if rf.snapshot_times.size == 0:
                notes.append(f"no temperature profiles: {path} holds no snapshots")
                return {}
            run_scene, duration = rf.scene, rf.snapshot_times[-1]
        if route == "particles":
            from particles.profile_series import temperature_snapshots

            t, _, values = temperature_snapshots(path)
            padded = np.full((t.size, z.size), np.nan)
            padded[:, :min(z.size, values.shape[1])] = values[:, :z.size]
            values = padded
        else:
            from hydro.drive_schedule import temperature_snapshots

            t, values = temperature_snapshots(path, z)
        by_protocol: dict = {}
        for switch, length in DriveSchedule.from_scene(run_scene).responses(duration, clip=True):
            by_protocol.setdefault(switch.protocol, []).append((switch.time, length))
        for protocol, items in by_protocol.items():
            length = min(length for _, length in items)
            if length >= PROFILE_BIN:
                blocks.setdefault(protocol, []).append(profile_windows(t, values, [s for s, _ in items], length,
                                                                       PROFILE_BIN))
    return {p: average_profiles(p, "temperature", b, z, PROFILE_BIN) for p, b in blocks.items()}


#: The Protocol fields the modes route's predictions depend on (:func:`_predicted_times`: the step, the hold of a
#: level and of the stopped plate; the start, cycles, recovery and seeds shape only the measured routes' runs).
MODES_PROTOCOL = ("step", "hold", "off_hold")
#: What the modes route's predictions carry into the result (and its JSON), besides the responses.
PREDICTED_KEYS = ("t", "kinetic_energy", "fluctuation_energy", "z_cm", "kinetic_energy_steady_j",
                  "kinetic_energy_rate_w", "cooling_time_s", "unresolved_share", "skipped_shifts")


def mode_times(scene: Scene, protocol: Protocol) -> RouteTimes:
    """The modes route (module docstring): the linear modes' predicted responses to the protocol measured by the
    measured routes' fits, and the named modes' times (``named``).

    The scene's continuum is solved once by :func:`lfo.app.continuum.scene_continuum` (the named modes: its
    Floquet modes for a moving plate, its eigenmodes for a fixed one) and so is the fixed plate's steady state
    with its modes (the same solution when the plate is fixed), shared by the three protocols' predictions.
    """
    from lfo.app.continuum import scene_continuum, solution_timescales
    from linear_stability.mode_response import ResponseBasis, fixed_plate_scene
    from linear_stability.mode_timescales import REAL_SHIFTS, fixed_plate_modes, steady_timescales
    from linear_stability.modes import GUESS_FREQUENCIES, continuum_modes

    solution = scene_continuum(scene, lfo=False)
    if solution.moving_plate:          # named: the Floquet modes; responses: the fixed plate's modes
        named = solution_timescales(solution)
        try:
            fixed = scene_continuum(fixed_plate_scene(scene), lfo=False)
            out = _predicted_times(scene, protocol, ResponseBasis(fixed.scene, fixed.model, fixed.steady))
        except SolverError as exc:     # the named modes stand without the fixed plate's responses
            out = RouteTimes("modes", notes=[f"responses: no sums of the fixed plate's modes ({exc})"])
    else:                              # one steady state and one search for both (solution_timescales' modes)
        solution.modes = continuum_modes(solution.scene, solution.model, steady=solution.steady,
                                         guesses=GUESS_FREQUENCIES)
        cm, known = fixed_plate_modes(solution.scene, solution.model, solution.steady, solution.modes)
        named = steady_timescales(solution.scene, solution.model, solution.steady, cm, modes=known)
        out = _predicted_times(scene, protocol, ResponseBasis(solution.scene, solution.model, solution.steady, cm=cm,
                                                              known=tuple(known), searched=REAL_SHIFTS))
    out.named = {k: v for k, v in named.items() if k != "modes"}
    out.notes.insert(0, f"named modes: {named['source']}")
    return out


def _predicted_times(scene: Scene, protocol: Protocol, basis) -> RouteTimes:
    """The fixed plate's predicted responses (sums of the modes of ``basis``) measured by the protocol's fits."""
    from lfo.core.drive_schedule import hold_in_periods
    from linear_stability.mode_response import predicted_response

    responses, predicted = {}, {}
    for kind in ("step_up", "step_down", "drive_off"):
        f0 = scene.driving.frequency
        width = 1.0 / scene.run.sample_rate if kind == "drive_off" else 1.0 / f0
        length = hold_in_periods(protocol.off_hold if kind == "drive_off" else protocol.hold, f0) / f0
        t = (np.arange(int(math.floor(length / width + 1e-9))) + 0.5) * width     # the measured routes' bins
        p = predicted_response(scene, kind, t, step=protocol.step, basis=basis, bin_width=width)
        predicted[kind] = {k: p[k] for k in PREDICTED_KEYS if k in p}
        if kind != "drive_off":
            for quantity in ("kinetic_energy", "z_cm"):
                responses[(kind, quantity)] = average(kind, quantity, [np.asarray(p[quantity], dtype=float)[None, :]],
                                                      width, deterministic=True)
    out = measure(responses, "modes", deterministic=True, before=(0.0, 0.0))
    out.times["tau_diss"] = float(predicted["drive_off"]["cooling_time_s"])
    out.errors = {scale: None for scale in out.times}          # deterministic: no statistical error
    out.resolved["tau_diss"] = True     # the others as measure() found them: a fit whose misfit interval holds 0
    #                                     does not describe the sum of modes, and is marked unresolved
    out.predicted = predicted
    skipped = predicted["step_up"].get("skipped_shifts", ())
    out.notes.append(f"responses: sums of the fixed plate's modes (unresolved share of K: step up "
                     f"{predicted['step_up']['unresolved_share']:.2g}, step down "
                     f"{predicted['step_down']['unresolved_share']:.2g}"
                     + (f"; no mode converged near {', '.join(f'{x:g}' for x in skipped)} 1/s, left to the remainder"
                        if skipped else "") + ")")
    return out


def timescales(scene: Scene, routes=ROUTES, protocol: Protocol = Protocol(), workdir: Path = Path("out"),
               progress: bool = True) -> dict:
    """{"paper": scalings, route: RouteTimes} for the routes asked for (module docstring)."""
    if not scene.is_column:
        raise SceneError("lfo timescales needs a column (container.kind = \"column\"); a periodic box has no drive "
                         "to step (its free cooling is the Haff check of lfo.analysis.step_response)")
    unknown = [r for r in routes if r not in ROUTES]
    if unknown:
        raise SceneError(f"--routes {','.join(unknown)} is not allowed; allowed: a comma-separated subset of "
                         f"{','.join(ROUTES)}")
    out: dict = {"paper": paper_scalings(scene)}
    if "particles" in routes:
        out["particles"] = particle_times(scene, protocol, workdir, progress)
    if "continuum" in routes:
        out["continuum"] = continuum_times(scene, protocol, workdir, progress)
    if "modes" in routes:
        out["modes"] = mode_times(scene, protocol)
    return out
