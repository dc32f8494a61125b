"""One sweep task — a (point, route, seed) of :mod:`lfo.app.sweep.file` — run on a worker, to its row.

A task runs its route (the functions of :mod:`lfo.app.routes`, :mod:`linear_stability`), keeps its
run file in ``DIR/runs/`` (particles and the noise-driven continuum: ``RUN.h5.part`` while it
runs, renamed when complete; an interrupted one is resumed from its last checkpoint, a finished one
reused) and writes its summary row to ``DIR/rows/NAME.json`` (``.part`` first, renamed when
written). A row is a function of the run file and the task alone (no wall-clock time, no record of
whether the run was reused), so a rerun rebuilds the same row.

Row fields (SI): the task (``name``, ``point``, ``route``, ``seed``, ``run_duration_s``: the simulated time asked for), the point's
dotted keys as given, the scene's drive and groups (``d``, ``L``, ``a0``, ``f0``, ``N``, ``F``,
``Gamma``, ``S_d``, ``B``), every scalar field of :class:`lfo.core.result.LFOResult` (with its ``*_err``),
``z_cm_mean_m`` (above the plate), ``cpu_seconds``, ``events`` (particles), ``run_file`` (relative
to DIR), ``status`` ("ok" or "failed") and ``message`` (why a value is missing, or the error).
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path

from lfo.core.errors import UserError
from lfo.core.result import LFOResult

RUNS = "runs"
ROWS = "rows"

#: The LFOResult fields a row carries: its scalars (lists and dicts such as notes and the fit stay in
#: the route's own records; B is the scene's, among SCENE_FIELDS).
LFO_FIELDS = tuple(f.name for f in dataclasses.fields(LFOResult)
                   if f.type in ("float | None", "int | None", "bool", "str | None") and f.name != "B")
SCENE_FIELDS = ("d", "L", "a0", "f0", "N", "F", "Gamma", "S_d", "B")
TASK_FIELDS = ("name", "status", "message", "point", "route", "seed", "run_duration_s")
COST_FIELDS = ("z_cm_mean_m", "cpu_seconds", "events", "run_file")


def row_path(out: Path, name: str) -> Path:
    return Path(out) / ROWS / f"{name}.json"


def run_task(task, out: str | Path) -> dict:
    """Run ``task`` into the store ``out`` and return its row (also written to ``rows/NAME.json``).

    A user or solver error (:class:`lfo.core.errors.UserError`: a bad value of the point, no steady
    state, an inelastic collapse) gives a row with status "failed" and the one-line message; any
    other exception propagates (the scheduler retries the task, then the driver records it).
    """
    out = Path(out)
    row = task_row(task)
    try:
        scene = task.scene()
        row.update(scene_fields(scene))
        row.update(_ROUTES[task.route](task, scene, out))
    except UserError as exc:
        row.update(status="failed", message=str(exc))
    write_row(out, row)
    return row


def task_row(task) -> dict:
    """The row's task fields and the point's keys (every other field None)."""
    row = {"name": task.name, "status": "ok", "message": "", "point": task.point, "route": task.route,
           "seed": task.seed, "run_duration_s": task.duration}
    row.update({key: value for key, value in task.changes.items()})
    row.update({key: None for key in SCENE_FIELDS + LFO_FIELDS + COST_FIELDS})
    return row


def failed_row(task, message: str) -> dict:
    """The row of a task that did not return (an exception after its retries, a lost worker)."""
    row = task_row(task)
    row.update(status="failed", message=message)
    return row


def write_row(out: Path, row: dict) -> Path:
    """Write ``rows/NAME.json`` via ``.part`` and rename (a row file is complete or absent)."""
    path = row_path(out, row["name"])
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    part.write_text(json.dumps(row, sort_keys=True) + "\n")
    os.replace(part, path)
    return path


def scene_fields(scene) -> dict:
    return {"d": scene.grains.diameter, "L": scene.width, "a0": scene.driving.amplitude,
            "f0": scene.driving.frequency, "N": scene.n_particles, "F": scene.layers,
            "Gamma": scene.Gamma, "S_d": scene.S_d, "B": scene.B}


def lfo_fields(result: LFOResult | None) -> dict:
    if result is None:
        return {}
    data = result.to_dict()
    return {key: data[key] for key in LFO_FIELDS}


def _relative(path: Path, out: Path) -> str:
    return os.path.relpath(path, out)


def _particles(task, scene, out: Path) -> dict:
    from lfo.app.routes import particle_route
    from lfo.core.runfile import RunFile

    path = out / RUNS / f"{task.name}.h5"
    drop_unresumable_part(path)
    summary = particle_route(scene, out / RUNS, task.duration, progress=False)
    with RunFile(path) as rf:
        stats = rf.stats
    fields = lfo_fields(summary.lfo)
    fields.update(z_cm_mean_m=summary.values["z_cm_mean_m"], cpu_seconds=float(stats["cpu_seconds"]),
                  events=int(stats["events_total"]), run_file=_relative(path, out),
                  message="" if summary.lfo is not None else _why_no_lfo(summary))
    return fields


def drop_unresumable_part(path: Path) -> None:
    """Remove ``RUN.h5.part`` when it holds no checkpoint to resume from (the worker died before the
    first one, or while the file's header was written): it holds no work, and the task starts anew."""
    import h5py

    from lfo.core.runfile import part_path

    part = part_path(path)
    if not part.exists():
        return
    try:
        with h5py.File(part, "r", locking=False) as handle:
            resumable = handle.attrs.get("checkpoint") is not None
    except OSError:
        resumable = False
    if not resumable:
        part.unlink()


def _continuum_noise(task, scene, out: Path) -> dict:
    from lfo.app.routes import continuum_noise_route

    start = time.process_time()
    summary = continuum_noise_route(scene, out / RUNS, task.duration, progress=False)
    if "z_cm_mean_m" not in summary.values:
        raise _RouteFailed(_why_no_lfo(summary))
    run = next(n.split("run file ")[-1] for n in summary.notes if "run file " in n)
    fields = lfo_fields(summary.lfo)
    fields.update(z_cm_mean_m=summary.values["z_cm_mean_m"], cpu_seconds=time.process_time() - start,
                  run_file=_relative(Path(run), out), message="" if summary.lfo is not None else _why_no_lfo(summary))
    return fields


def _model(name: str, scene=None):
    """The route's continuum model: "main", "constant" or (floquet) "scene", the scene's [continuum] model."""
    from hydro.model import ContinuumModel

    if name == "scene":
        return ContinuumModel.from_scene(scene)
    return ContinuumModel.main_job() if name == "main" else ContinuumModel()


def _eigen(task, scene, out: Path) -> dict:
    """The LFO mode of the steady continuum (the steady solve with the fallbacks of
    :func:`linear_stability.sweep.point_steady`), as a Langevin oscillator; with ``spectrum`` also
    I_LFO and V_T² of the fluctuating-hydrodynamics noise (:func:`linear_stability.modes.predicted_result`)."""
    from linear_stability.modes import continuum_modes, predicted_result, predicted_spectrum
    from linear_stability.sweep import point_steady

    start = time.process_time()
    model = _model(task.options["model"])
    state, method, cells = point_steady(scene, model, task.options["cells"])
    cm = continuum_modes(scene, model, steady=state)
    result = predicted_result(cm, predicted_spectrum(cm)) if task.options["spectrum"] else mode_result(cm.lfo, scene)
    fields = lfo_fields(result)
    fields.update(z_cm_mean_m=cm.steady.z_cm, cpu_seconds=time.process_time() - start,
                  message=f"steady state by {method} on {cells} cells")
    return fields


def _floquet(task, scene, out: Path) -> dict:
    """The Floquet LFO of the moving-plate continuum's periodic state (linear_stability.plate_frame_lfo)."""
    from linear_stability.plate_frame_lfo import plate_frame_lfo

    start = time.process_time()
    pf = plate_frame_lfo(scene, _model(task.options["model"], scene))
    fields = lfo_fields(mode_result(pf.lfo, scene))
    fields.update(z_cm_mean_m=pf.state.z_cm_mean, cpu_seconds=time.process_time() - start,
                  message=f"periodic after {pf.state.periods} periods" + ("" if pf.state.converged else
                                                                          " (NOT converged)"))
    return fields


def mode_result(mode, scene) -> LFOResult:
    """A linear mode as a Langevin oscillator (f_LFO at the PSD peak, τ = 1/σ); its noise amplitude is
    not known, so I_LFO and V_T² stay None."""
    result = LFOResult.from_langevin(mode.omega_lfo, 2.0 * mode.decay_rate, 0.0, scene=scene, route="linear")
    result.i_lfo = result.v_t2 = result.psd_peak_m2_per_hz = None
    result.set_scene(scene)
    return result


def _why_no_lfo(summary) -> str:
    return "; ".join(n for n in summary.notes if n.startswith("no ")) or "no LFO"


def protocol_of(options: dict):
    """The :class:`lfo.app.timescales.Protocol` of a timescales or mode-timescales task's options (the sweep's
    protocol, :data:`lfo.app.sweep.file.PROTOCOL`; one seed: the task's). A mode-timescales task carries only
    the options of :data:`lfo.app.timescales.MODES_PROTOCOL`; the others keep Protocol's defaults, which its
    predictions do not read."""
    from lfo.app.sweep.file import PROTOCOL
    from lfo.app.timescales import Protocol

    return Protocol(**{k: options[k] for k in PROTOCOL if k in options})


def _timescales(task, scene, out: Path) -> dict:
    """The particles' τ_osc, τ_heat, τ_diss, τ_lfo (s) with their jackknife errors and whether each is resolved
    (its 95 % interval excludes 0), from the drive-step and drive-off runs of this seed (lfo.app.timescales)."""
    from lfo.app.timescales import particle_times

    start = time.process_time()
    for part in (out / RUNS / task.name).glob("*.h5.part"):
        drop_unresumable_part(part.with_suffix(""))
    times = particle_times(scene, protocol_of(task.options), out / RUNS / task.name, progress=False)
    return {**_time_fields(times), "cpu_seconds": time.process_time() - start,
            "message": "; ".join(n for n in times.notes if not n.startswith(("simulated", "reused", "resumed")))}


def _mode_timescales(task, scene, out: Path) -> dict:
    """The linear modes' τ_osc, τ_heat, τ_diss, τ_lfo (s) from their predicted responses to the sweep's protocol
    (the task's options), fitted as the particles' (lfo.app.timescales.mode_times), and the named modes' times as
    named_tau_X_s (linear_stability.mode_timescales: the LFO's 1/|Im λ| and −1/Re λ, the slowest thermal and
    dissipative modes' −1/Re λ)."""
    from lfo.app.timescales import SCALES, mode_times

    start = time.process_time()
    times = mode_times(scene, protocol_of(task.options))
    named = {f"named_{scale}_s": times.named.get(f"{scale}_s") for scale in SCALES}
    return {**_time_fields(times), **named, "cpu_seconds": time.process_time() - start,
            "message": "; ".join(n for n in times.notes if not n.startswith("named modes:"))}


def _time_fields(times) -> dict:
    """A RouteTimes as row fields: tau_X_s, tau_X_err_s and tau_X_resolved for X in lfo.app.timescales.SCALES."""
    from lfo.app.timescales import SCALES

    fields = {}
    for scale in SCALES:
        fields[f"{scale}_s"] = times.times.get(scale)
        fields[f"{scale}_err_s"] = times.errors.get(scale)
        fields[f"{scale}_resolved"] = times.resolved.get(scale, times.times.get(scale) is not None)
    return fields


class _RouteFailed(UserError):
    """A route that ended without a measurement (its notes say why)."""


_ROUTES = {"particles": _particles, "continuum-noise": _continuum_noise, "eigen": _eigen, "floquet": _floquet,
           "timescales": _timescales, "mode-timescales": _mode_timescales}
