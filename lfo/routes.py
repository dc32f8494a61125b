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

from lfo.analysis import analyze
from lfo.errors import AnalysisError, RunFileError, SceneError, SolverError
from lfo.output_files import ensure_folder
from lfo.result import LFOResult
from lfo.runfile import RunFile, part_path
from lfo.scene import Scene
from lfo.signal_io import first_sample_after, mean_height_above_plate, read_acquisitions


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


def run_file_name(scene: Scene, route: str, duration: float) -> str:
    """A file name that changes whenever the scene or the duration does."""
    digest = hashlib.sha256(f"{scene.to_toml()}\nduration={duration!r}".encode()).hexdigest()[:10]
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


def main_job_model():
    """The continuum model of the main job: the scene's own contact laws, averaged over impact
    speeds (ε_eff(T)), and the plate's energy input at finite plate speed.

    Of the models in benchmarks/results/continuum_ingredients.md this one is closest to the
    particles (z_CM within 10 % for F = 8, 12, 16); the constant-e ``ContinuumModel()`` stays
    the library default for comparison.
    """
    from hydro.model import ContinuumModel

    return ContinuumModel(inelasticity="effective", bottom="kinetic")


def full_model():
    """:func:`main_job_model` with the scene's tangential friction and TC model in the sinks (issue 9's
    "full" continuum); its steady state needs the plug grid (``hydro.grid.plug_grid(scene, PLUG_FINE_CELLS)``)."""
    import dataclasses

    return dataclasses.replace(main_job_model(), contact_friction=True, tc_model=True)


def continuum_route(scene: Scene):
    """The continuum's steady Leidenfrost state (hydro.steady, :func:`main_job_model`): (summary, state)."""
    from hydro.steady import steady

    state = steady(scene, main_job_model())
    s = state.summary()
    summary = RouteSummary("continuum (steady state)")
    summary.values.update({"z_cm_mean_m": s["z_cm"], "z_density_max_m": s["z_density_max"],
                           "phi_max": s["phi_max"], "T_plate_over_mgd": s["T_plate_over_mgd"],
                           "heat_flux_plate_w_m2": s["heat_flux_plate"]})
    summary.notes.append(f"{s['cells']} cells, model eps_eff(T) + kinetic plate; density inversion (Leidenfrost): "
                         f"{'yes' if s['is_leidenfrost'] else 'no'}")
    return summary, state


def eigen_route(scene: Scene, steady_state=None) -> RouteSummary:
    """The LFO predicted by the linear modes of the continuum's steady state."""
    from linear_stability.modes import continuum_modes, predicted_result, predicted_spectrum

    modes = continuum_modes(scene, main_job_model(), steady=steady_state)
    summary = RouteSummary("eigenmodes (linear)")
    summary.lfo = predicted_result(modes, predicted_spectrum(modes))
    summary.values["z_cm_mean_m"] = modes.steady.z_cm
    summary.notes += summary.lfo.notes
    return summary


def noise_run_grid(scene: Scene, z_cm: float):
    """(column height in m, cells) of the noise-driven run: the column cut at COLUMN_CUT_OVER_Z_CM × z_CM
    (never above the container), uniform cells of CELL_OVER_D grain diameters."""
    height = min(scene.container.height, COLUMN_CUT_OVER_Z_CM * z_cm)
    return height, max(16, math.ceil(height / (CELL_OVER_D * scene.grains.diameter) - 1e-9))


def continuum_noise_route(scene: Scene, workdir: Path, duration: float, steady_state=None,
                          progress: bool = True) -> RouteSummary:
    """The noise-driven continuum LFO in the time domain, measured by the analysis pipeline.

    The main-job model (:func:`main_job_model`) with fluctuating hydrodynamics
    (:mod:`hydro.noise`) is integrated by the fixed-step θ-method of :mod:`hydro.dynamics`
    (:data:`NOISE_RUN`) on a column cut in its near vacuum (:func:`noise_run_grid`) and its
    z_CM(t) goes through :func:`lfo.analysis.analyze` like the particles'. Beside it the LFO
    mode of the SAME model on the SAME grid (:func:`linear_stability.modes.continuum_modes`),
    as it is and as the θ-method with step dt propagates it
    (:func:`hydro.dynamics.effective_eigenvalue`: θ = 0.6 adds ≈ 0.1 Ω² dt of damping): the
    time-domain f_LFO and τ must agree with the latter within their error bars.

    Why these settings (measured on the default scene, 100 cells on 30 mm): at the
    fluctuation–dissipation amplitude the noise drives n or E negative within a few steps at
    any step size — the gas cells at the plate hold 1–3 grains and the plate's collision shot
    noise delivers ±70 % of cell 0's energy per 2 ms — and the Landau–Lifshitz heat flux alone
    changes E by ≈ 11 % per step there at 1 % of its amplitude. At 1 % without the heat-flux
    noise a 60 s run passed and a 45 s one failed after 4.2 s (the plug's upper edge, cells of
    ~4e-3 grains); at 0.5 % (:data:`NOISE_RUN`) 45 s pass without a rejected step. So the run is
    the linear response to a weak noise: its f_LFO and τ do not depend on the amplitude (I_LFO
    and V_T² scale with its square, std z_CM with it; they are reported as measured).
    θ = 0.6: θ = 1/2 leaves the near vacuum's stiff modes undamped (a run failed after 1 s),
    θ = 1 damps the LFO by Ω² dt/2 ≈ 2.3 1/s (60 % of its rate).

    Run files are kept in ``workdir`` like the particle route's (reused when finished,
    resumed when interrupted).
    """
    from hydro.dynamics import effective_eigenvalue
    from hydro.grid import Grid
    from hydro.run_column import continuum_scene
    from hydro.simulate import simulate
    from hydro.steady import steady
    from linear_stability.modes import continuum_modes

    summary = RouteSummary("continuum (noise, time)")
    model = main_job_model()
    try:
        z_cm = steady_state.z_cm if steady_state is not None else steady(scene, model).z_cm
        height, cells = noise_run_grid(scene, z_cm)
        cut = continuum_scene(scene, height)
        state = steady(cut, model, grid=Grid.stretched(height, cells, NOISE_RUN["stretch"]))
        mode = continuum_modes(cut, model, steady=state).lfo
    except SolverError as exc:
        summary.notes.append(f"no noise-driven run: no linear mode on its grid ({exc})")
        return summary
    settings = {**NOISE_RUN, "cells": cells, "column_height": height}
    ensure_folder(workdir)
    route = "hydro-noise-" + hashlib.sha256(repr(sorted(settings.items())).encode()).hexdigest()[:6]
    path = workdir / run_file_name(scene, route, duration)
    done = cached_run(path, make=lambda: simulate(scene, path, duration=duration, noise=True, model=model,
                                                  initial=state.state, progress=progress, **settings),
                      resume=lambda: simulate(None, path, duration=duration, resume=True, progress=progress))
    if done != "simulated":
        summary.notes.append(f"{done} {path}")
    stats = _measure_run(summary, path, scene, "hydro-noise", _mean_height_in_plate_frame)
    summary.values["simulated_s_per_wall_s"] = summary.values["simulated_s"] / float(stats["wall_time_s"])
    h, theta = NOISE_RUN["dt"], NOISE_RUN["theta"]
    stepped = effective_eigenvalue(mode.eigenvalue, h, theta)
    expected = LFOResult.from_langevin(abs(stepped), -2.0 * stepped.real, 0.0, scene=scene, route="linear")
    summary.values.update({"mode_f_lfo_hz": expected.f_lfo_hz, "mode_tau_s": expected.tau_spectral_s})
    exact = LFOResult.from_langevin(mode.omega_lfo, 2.0 * mode.decay_rate, 0.0, scene=scene, route="linear")
    summary.notes.append(
        f"{cells} cells on a column cut at {1e3 * height:.1f} mm, dt = {h:g} s, theta = {theta:g}, noise at "
        f"{NOISE_RUN['noise_amplitude']:g} of its amplitude, no heat-flux noise; its linear LFO mode: "
        f"f_LFO {exact.f_lfo_hz:.3f} Hz, tau {exact.tau_spectral_s:.3f} s "
        f"(as the theta-method with dt propagates it: {expected.f_lfo_hz:.3f} Hz, {expected.tau_spectral_s:.3f} s); "
        "std z_CM scales with the noise amplitude, I_LFO and V_T^2 with its square")
    summary.notes.append(f"rejected steps {int(stats['rejected_steps'])}, vacuum repairs {int(stats['vacuum_repairs'])}, "
                         f"mass drift {float(stats['mass_drift']):.1e}; run file {path}")
    return summary
