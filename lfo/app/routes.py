"""The routes of the main job, each on one scene, each ending in the same record.

``particle_route`` simulates the scene with the event-driven engine and measures its run
file with the analysis pipeline; ``continuum_route`` solves the continuum's steady state;
``eigen_route`` predicts the LFO from the continuum's linear modes; ``continuum_noise_route``
integrates the noise-driven continuum in time and measures its z_CM with the same pipeline,
beside the linear mode of the same model on the same grid. ``lfo run`` prints them side by side.

Run files of the main job are kept in a work folder (default ``out/``) under a name made
from the scene and the duration, so a second ``lfo run`` on the same scene reuses a
finished run, and an interrupted one (Ctrl-C, ``kill``) is resumed where its last
checkpoint stands.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo.analysis.pipeline import analyze
from lfo.core.errors import AnalysisError, RunFileError, SceneError, SolverError
from lfo.core.output_files import ensure_folder
from lfo.core.result import LFOResult
from lfo.core.runfile import RunFile, part_path
from lfo.core.scene import Scene
from lfo.core.sampling import first_sample_after
from lfo.analysis.signal_io import mean_height_above_plate, read_acquisitions


#: Snapshots per simulated second of the main job's particle run (for the height profiles).
SNAPSHOT_RATE = 20.0

#: How the main job integrates the noise-driven continuum (hydro.simulate settings; the reasons
#: are in :func:`continuum_noise_route`).
NOISE_RUN = {"dt": 2e-3, "theta": 0.6, "refresh": 8, "noise_amplitude": 0.005, "heat_noise": False, "vacuum_grains": 1e-2,
             "stretch": 1.0, "snapshot_interval": 0.1}
#: The continuum's column is cut at this multiple of the steady z_CM (the near vacuum above holds
#: < 1e-20 grains on the default scene) and divided into cells of this fraction of d.
COLUMN_CUT_OVER_Z_CM = 2.7
CELL_OVER_D = 0.3


@dataclass
class RouteSummary:
    """What one route gives for a scene: plain numbers (SI) plus the LFO record, if any."""

    name: str
    values: dict[str, float] = field(default_factory=dict)
    lfo: LFOResult | None = None
    notes: list[str] = field(default_factory=list)
    unphysical: dict[str, str] = field(default_factory=dict)   # value key -> why it is not a physical value

    def record(self) -> dict:
        """The common LFO record (lfo.core.result.lfo_record) with the unphysical values left out (None)."""
        from lfo.core.result import lfo_record

        out = lfo_record(self.lfo, self.values.get("z_cm_mean_m"))
        for key in self.unphysical:
            if key in out:
                out[key] = None
                out[key.replace("i_lfo", "i_lfo_err").replace("v_t2", "v_t2_err")] = None
        return out

    def to_dict(self) -> dict:
        """JSON form: the common LFO record under "lfo", the route's own figures under "values"."""
        return {"lfo": self.record(), "values": {k: v for k, v in self.values.items() if k not in self.unphysical},
                "unphysical": dict(self.unphysical), "notes": list(self.notes)}


def run_file_name(scene: Scene, route: str, duration: float) -> str:
    """A file name that changes whenever the scene or the duration does (not with the scene's [continuum]
    table, which the particles do not see; a continuum route names its model in ``route``)."""
    digest = hashlib.sha256(f"{scene.to_toml(continuum=False)}\nduration={duration!r}".encode()).hexdigest()[:10]
    return f"{route}-{digest}.h5"


def particle_run(scene: Scene, workdir: Path, duration: float, progress: bool = True) -> tuple[Path, str]:
    """The main job's event-driven run of ``scene`` for ``duration`` s (with snapshots at
    SNAPSHOT_RATE): (path of the finished run file, what was done: "simulated", "reused" or
    "resumed"). Reuses a finished run of the same scene and duration in ``workdir``; resumes
    an interrupted one.
    """
    from particles.simulate import simulate

    check_duration(scene, duration)
    ensure_folder(workdir)
    path = workdir / run_file_name(scene, "particles", duration)
    snapshots_every = max(1, round(scene.run.sample_rate / SNAPSHOT_RATE))
    done = cached_run(path, make=lambda: simulate(scene, out=path, duration=duration,
                                                  snapshots_every=snapshots_every, progress=progress),
                      resume=lambda: simulate(resume=path, progress=progress))
    return path, done


def check_duration(scene: Scene, duration: float) -> None:
    """SceneError unless a run of ``duration`` s outlasts the scene's transient (what is analysed)."""
    if not duration > scene.run.transient:
        raise SceneError(f"--duration = {duration!r} s must exceed the scene's run.transient = "
                         f"{scene.run.transient!r} s")


def cached_run(path: Path, make, resume) -> str:
    """Make the run file ``path`` unless it is finished ("reused"); resume its ``.part`` if an
    earlier call was interrupted ("resumed"); else call ``make`` ("simulated")."""
    if path.exists():
        return "reused"
    if part_path(path).exists():
        resume()
        return "resumed"
    make()
    return "simulated"


def particle_route(scene: Scene, workdir: Path, duration: float, progress: bool = True) -> RouteSummary:
    """Event-driven simulation of ``scene`` for ``duration`` s (:func:`particle_run`), then the
    LFO analysis, the profiles and the run's cost."""
    from particles.profiles import run_profiles

    path, done = particle_run(scene, workdir, duration, progress)
    summary = RouteSummary("particles (event-driven)")
    if done != "simulated":
        summary.notes.append(f"{done} {path}")
    try:
        prof = run_profiles(path)
        summary.values.update({"z_density_max_m": prof.z_density_max, "phi_max": prof.phi_max})
        summary.notes.append("density inversion (Leidenfrost): " + ("yes" if prof.is_leidenfrost else "no"))
    except RunFileError as exc:
        summary.notes.append(f"no profiles: {exc}")
    stats = _measure_run(summary, path, scene, "particles", mean_height_above_plate)
    summary.values.update({
        "events_per_cpu_s": float(stats["events_per_cpu_second"]),
        "simulated_s_per_cpu_s": summary.values["simulated_s"] / max(float(stats["cpu_seconds"]), 1e-9),
        "tc_elastic_fraction": float(stats["tc_elastic_fraction"]),
    })
    summary.notes.append(f"run file {path}")
    return summary


def _measure_run(summary: RouteSummary, path: Path, scene: Scene, route: str, mean_height) -> dict:
    """The run file's z_CM(t) into ``summary``: its mean height above the plate after the scene's
    transient (``mean_height(run, transient)``, m), its standard deviation there (m), the simulated
    time (s), and the LFO of the analysis pipeline (``summary.lfo``, or a note saying why not).
    Returns the run's stats (its cost)."""
    with RunFile(path) as rf:
        z = rf.timeseries("z_cm")
        stats = rf.stats
        z_cm = mean_height(rf, scene.run.transient)
    keep = slice(first_sample_after(scene.run.transient, scene.run.sample_rate), None)
    summary.values.update({"z_cm_mean_m": z_cm, "z_cm_std_m": float(np.std(z[keep])),
                           "simulated_s": len(z) / scene.run.sample_rate})
    data = read_acquisitions([path])
    try:
        summary.lfo = analyze(data.signals, data.fs, data.f0, scene=scene, acquisitions=data.names, route=route)
    except AnalysisError as exc:
        summary.notes.append(f"no LFO analysis: {exc}")
    return stats


def _mean_height_in_plate_frame(run, transient: float) -> float:
    """⟨z_CM⟩ (m) of a continuum run's plate-frame series after ``transient`` s: the height above the plate
    (z = 0 in that frame; the run's ``z_cm`` itself when the model does not resolve the plate's motion)."""
    return float(np.mean(run.timeseries("z_cm_plate_frame")[first_sample_after(transient, run.fs):]))


def continuum_route(scene: Scene, progress: bool = False):
    """The scene's continuum (:func:`lfo.app.continuum.scene_continuum`): its steady or periodic state and its
    LFO; (summary of the state, the solution)."""
    from lfo.app.continuum import describe, scene_continuum

    solution = scene_continuum(scene, progress=progress)
    summary = RouteSummary("continuum (" + ("periodic state" if solution.moving_plate else "steady state") + ")")
    summary.values.update({"z_cm_mean_m": solution.z_cm_mean_m, "z_density_max_m": solution.z_density_max_m,
                           "phi_max": solution.phi_max})
    if solution.steady is not None:
        s = solution.steady.summary()
        summary.values.update({"T_plate_over_mgd": s["T_plate_over_mgd"], "heat_flux_plate_w_m2": s["heat_flux_plate"]})
    summary.notes.append(f"{describe(scene)}; {'; '.join(solution.notes)}; density inversion (Leidenfrost): "
                         f"{'yes' if solution.is_leidenfrost else 'no'}")
    return summary, solution


def eigen_route(scene: Scene, solution=None) -> RouteSummary:
    """The LFO of the scene's continuum: the linear modes of its steady state (fixed plate) or the Floquet
    mode of its periodic state (moving plate)."""
    from lfo.app.continuum import scene_continuum, solution_timescales

    solution = scene_continuum(scene) if solution is None else solution
    summary = RouteSummary("Floquet (moving plate)" if solution.moving_plate else "eigenmodes (linear)")
    summary.lfo = solution.lfo
    summary.values["z_cm_mean_m"] = solution.z_cm_mean_m
    summary.notes += summary.lfo.notes
    times = solution_timescales(solution)
    for key in ("tau_osc_s", "tau_heat_s", "tau_diss_s"):
        if times[key] is not None:
            summary.values[key] = times[key]
    summary.notes.append(TIMESCALE_NOTE + "; " + ", ".join(
        f"{k} {'none' if times[k] is None else format(times[k], '.4g')} s" for k in ("tau_osc_s", "tau_heat_s", "tau_diss_s")))
    return summary


#: How the eigen route's τ_osc, τ_heat, τ_diss are defined (linear_stability.mode_timescales).
TIMESCALE_NOTE = ("tau_osc = 1/|Im lambda| of the LFO, tau_heat and tau_diss = -1/Re lambda of the slowest thermal "
                  "and dissipative modes (linear_stability.mode_timescales)")


def noise_run_grid(scene: Scene, z_cm: float):
    """(column height in m, cells) of the noise-driven run: the column cut at COLUMN_CUT_OVER_Z_CM × z_CM
    (never above the container), uniform cells of CELL_OVER_D grain diameters."""
    height = min(scene.container.height, COLUMN_CUT_OVER_Z_CM * z_cm)
    return height, max(16, math.ceil(height / (CELL_OVER_D * scene.grains.diameter) - 1e-9))


def continuum_noise_route(scene: Scene, workdir: Path, duration: float, solution=None,
                          progress: bool = True) -> RouteSummary:
    """The noise-driven continuum LFO in the time domain, measured by the analysis pipeline.

    The scene's continuum model (:func:`lfo.app.continuum.scene_continuum`) with fluctuating hydrodynamics
    (:mod:`hydro.noise`, at ``continuum.noise_amplitude`` of its amplitude, ``heat_noise``,
    ``noise_min_grains``) is integrated by the fixed-step θ-method of :mod:`hydro.numerics.theta_stepper` and its
    z_CM(t) goes through :func:`lfo.analysis.pipeline.analyze` like the particles'. Beside it the LFO of the
    SAME model on the SAME grid, as the θ-method with step dt propagates it: the time-domain f_LFO and
    τ must agree with it within their error bars.

    - fixed plate: the column cut in its near vacuum (:func:`noise_run_grid`), :data:`NOISE_RUN`'s step
      and θ, from the steady state on that grid; the expected LFO is the linear mode's
      (:func:`hydro.numerics.theta_stepper.effective_eigenvalue`: θ = 0.6 adds ≈ 0.1 Ω² dt of damping);
    - moving plate: the plate frame's grid and θ = 1 map (:func:`lfo.app.continuum.plate_frame_config`),
      dt = one drive period / ``steps_per_period``, from the periodic state at phase 0; the expected
      LFO is the Floquet mode of that same map.

    Why a fraction of the noise (measured on the default scene): at the fluctuation–dissipation amplitude
    the noise drives n or E negative within a few steps at any step size — the gas cells at the plate
    hold 1–3 grains and the plate's collision shot noise delivers ±70 % of cell 0's energy per 2 ms (the
    plate frame fails in its first step). At 0.5 % without the heat-flux noise 45 s pass without a
    rejected step. The run is then the linear response to a weak noise: its f_LFO and τ do not depend on
    the amplitude, while I_LFO and V_T² scale with its square and std z_CM with it — they are kept out of
    the table (``RouteSummary.unphysical``) unless the noise is at its physical amplitude.

    Run files are kept in ``workdir`` like the particle route's (reused when finished, resumed when
    interrupted).
    """
    from hydro.numerics.theta_stepper import effective_eigenvalue
    from hydro.grid import Grid
    from hydro.run_column import continuum_scene
    from hydro.simulate import simulate
    from hydro.steady import steady
    from lfo.app.continuum import plate_frame_config, scene_continuum
    from linear_stability.modes import continuum_modes

    c = scene.continuum
    summary = RouteSummary("continuum (noise, time)")
    noise = {"noise_amplitude": c.noise_amplitude, "heat_noise": c.heat_noise, "noise_min_grains": c.noise_min_grains}
    try:
        solution = scene_continuum(scene) if solution is None else solution
        model = solution.model
        if solution.moving_plate:
            pf = plate_frame_config(scene)
            settings = {"dt": 1.0 / (scene.driving.frequency * pf["steps"]), "theta": pf["theta"], "refresh": 1,
                        "vacuum_grains": NOISE_RUN["vacuum_grains"], "stretch": pf["stretch"],
                        "snapshot_interval": NOISE_RUN["snapshot_interval"], "cells": pf["cells"],
                        "column_height": pf["column_height"]}
            initial, stepped = solution.plate_frame.state.state, None
            expected = solution.lfo
        else:
            height, cells = noise_run_grid(scene, solution.z_cm_mean_m)
            cut = continuum_scene(scene, height)
            state = steady(cut, model, grid=Grid.stretched(height, cells, NOISE_RUN["stretch"]))
            mode = continuum_modes(cut, model, steady=state).lfo
            settings = {**{k: NOISE_RUN[k] for k in ("dt", "theta", "refresh", "vacuum_grains", "stretch",
                                                     "snapshot_interval")}, "cells": cells, "column_height": height}
            initial = state.state
            stepped = effective_eigenvalue(mode.eigenvalue, settings["dt"], settings["theta"])
            expected = LFOResult.from_langevin(abs(stepped), -2.0 * stepped.real, 0.0, scene=scene, route="linear")
    except SolverError as exc:
        summary.notes.append(f"no noise-driven run: no state or LFO on its grid ({exc})")
        return summary
    settings.update(noise)
    ensure_folder(workdir)
    route = "hydro-noise-" + hashlib.sha256(repr((sorted(settings.items()), model)).encode()).hexdigest()[:6]
    path = workdir / run_file_name(scene, route, duration)
    done = cached_run(path, make=lambda: simulate(scene, path, duration=duration, noise=True, model=model,
                                                  initial=initial, progress=progress, **settings),
                      resume=lambda: simulate(None, path, duration=duration, resume=True, progress=progress))
    if done != "simulated":
        summary.notes.append(f"{done} {path}")
    stats = _measure_run(summary, path, scene, "hydro-noise", _mean_height_in_plate_frame)
    summary.values["simulated_s_per_wall_s"] = summary.values["simulated_s"] / float(stats["wall_time_s"])
    summary.values.update({"mode_f_lfo_hz": expected.f_lfo_hz, "mode_tau_s": expected.tau_spectral_s})
    if c.noise_amplitude != 1.0 or not c.heat_noise:
        why = (f"noise at {c.noise_amplitude:g} of its fluctuation-dissipation amplitude"
               + ("" if c.heat_noise else ", no heat-flux noise") + ": scales with the amplitude, not physical")
        summary.unphysical.update({"i_lfo": why, "v_t2": why, "z_cm_std_m": why})
    summary.notes.append(
        f"{settings['cells']} cells on a column cut at {1e3 * settings['column_height']:.1f} mm, dt = {settings['dt']:.3g} s, "
        f"theta = {settings['theta']:g}, noise at {c.noise_amplitude:g} of its amplitude"
        f"{'' if c.heat_noise else ', no heat-flux noise'}; its LFO as the theta-method with dt propagates it: "
        f"f_LFO {expected.f_lfo_hz:.3f} Hz, tau {expected.tau_spectral_s:.3f} s")
    summary.notes.append(f"rejected steps {int(stats['rejected_steps'])}, vacuum repairs {int(stats['vacuum_repairs'])}, "
                         f"mass drift {float(stats['mass_drift']):.1e}; run file {path}")
    return summary
