"""``particles.simulate``: run a scene's event-driven simulation into a run file.

Samples at the scene's rate fs (absolute times n / fs, n = 0, 1, ...): ``z_cm`` (exact
centre of mass height from all positions, m), ``plate_z`` = a0 sin(omega0 t) (m),
``kinetic_energy`` (translational plus rotational, J), ``momentum_z`` (total vertical
momentum, N s), cumulative event counts (``collisions_pair``, ``collisions_wall``,
``collisions_plate``, ``collisions_lid``, ``list_updates`` — the engine's neighbour-list
rebuilds, :mod:`particles.neighbours` — ``tc_elastic``) and the
cumulative energy and momentum exchanged with the boundaries and in pair collisions since
the run start, summed exactly over collisions (:data:`FLUX_SERIES`; J and N s):
``plate_energy_in`` (translational plus rotational energy given by the plate),
``wall_energy_loss``, ``lid_energy_loss``, ``pair_energy_loss`` (positive = lost),
``plate_impulse_z``, ``wall_impulse_z``, ``lid_impulse_z`` (vertical impulse on the grains).
Energy balance: kinetic_energy + N m g z_cm changes by plate_energy_in minus the losses;
momentum balance: momentum_z changes by the three impulses minus N m g t
(:mod:`particles.fluxes`). Optional snapshots of positions and velocities every K samples,
and optional camera frames (positions only, float32, at a rate that divides fs over a window
of the run: :class:`lfo.core.frame_window.FrameWindow`), written with each block.

Checkpoints: every ``checkpoint_interval`` simulated seconds (a whole number of samples,
fixed when the run starts) the engine state is written with the block of samples it ends,
at a boundary where the engine moves every particle to the boundary time and rebuilds its
queue (:meth:`particles.engine.Engine.checkpoint_boundary`). Resuming (also after
``kill -9``) restarts from the last checkpoint and reproduces the uninterrupted run bitwise.

Beside ``RUN.h5`` the text log ``RUN.log`` (:mod:`lfo.core.runlog`) gets the command, the versions,
the scene and one line per simulated second (t, kinetic energy, z_CM, collisions, events per
CPU second), flushed as the run goes and appended to on resume.

Inelastic collapse (:mod:`particles.event_loop`): the samples up to the collapse are
written, the run file is finished with ``stats/end_reason`` saying so, and
:class:`lfo.core.errors.CollapseError` names the pair, the time and a remedy. A state that is
no longer finite (NaN or inf positions or velocities, speeds beyond :data:`SPEED_LIMIT`) is
named as such (:class:`lfo.core.errors.SolverError`), never as a collapse, and its block is not
written.

Extending: ``resume`` with a longer ``duration`` continues a finished run (a copy at
``RUN.h5.part`` replaces it when done). A finished run's last checkpoint sits at its end;
when that is not on the run's checkpoint grid (every ``checkpoint_interval``) the extension
starts from the last checkpoint on the grid (or from t = 0), so that it is bitwise the run
of the longer duration made from the start. A ``duration`` shorter than what the file
already holds is refused.

Cost: before anything is simulated, the output path is checked
(:func:`lfo.core.output_files.check_output_path`) and the run's disk, memory and CPU time are
estimated (:func:`lfo.core.resources.particle_estimate`): a run that does not fit is refused, a
long one prints its estimate and goes on.
"""

from __future__ import annotations

import hashlib
import math
import time

import numpy as np

from lfo.core.frame_window import FrameWindow
from lfo.core.errors import CollapseError, RunFileError, SceneError, SolverError
from lfo.core.output_files import check_output_path
from lfo.core.progress import progress_bar
from lfo.core.resources import check_estimate, particle_estimate
from lfo.core.runfile import RunFileWriter, final_path, part_path
from lfo.core.runlog import RunLog
from lfo.core.scene import Scene
from particles import event_loop as el
from particles.contact_rules import Q_INERTIA
from particles.engine import STATE_ARRAYS, Engine
from particles.initial_state import initial_state
from particles.system import (F_A0, F_COLLAPSE_DT, F_OMEGA0, F_RADIUS, I_COLLAPSE_STREAK,
                              system_from_scene)

COUNT_SERIES = {"collisions_pair": el.EV_PAIR, "collisions_wall": el.EV_WALL,
                "collisions_plate": el.EV_PLATE, "collisions_lid": el.EV_LID,
                "list_updates": el.EV_LIST, "tc_elastic": el.C_TC_ELASTIC}
#: run-file series (J or N s) from the per-unit-mass accumulators of the event loop
FLUX_SERIES = {"plate_energy_in": el.A_PLATE_ENERGY, "wall_energy_loss": el.A_WALL_LOSS,
               "lid_energy_loss": el.A_LID_LOSS, "pair_energy_loss": el.A_PAIR_LOSS,
               "plate_impulse_z": el.A_PLATE_IMPULSE, "wall_impulse_z": el.A_WALL_IMPULSE,
               "lid_impulse_z": el.A_LID_IMPULSE}
#: Events per call into the jitted loop between progress updates.
EVENTS_PER_CALL = 1_000_000
#: Speeds (m/s) beyond which the state is called overflowing: far above any drive's (the
#: scene bounds plate speeds and initial thermal speeds at 1e3 m/s), where the event times'
#: round-off exceeds a grain diameter.
SPEED_LIMIT = 1e6


def state_digest(arrays: dict) -> str:
    """SHA-1 of the checkpoint state arrays (STATE_ARRAYS order, their stored dtypes).

    Written beside each checkpoint and checked on resume: HDF5 is not crash-safe, and a
    ``kill -9`` while a checkpoint is being replaced can leave a mix of old and new arrays
    that would otherwise be resumed from silently (seen once in the kill -9 test).
    """
    digest = hashlib.sha1()
    for name in STATE_ARRAYS:
        value = np.asarray(arrays[name])
        value = value.astype("f8") if value.dtype.kind == "f" else value.astype("i8")
        digest.update(np.ascontiguousarray(value).tobytes())
    return digest.hexdigest()


def _block_series(engine: Engine, sample_t_abs: np.ndarray, samples: dict) -> dict:
    """The run-file time series (SI) of samples taken at absolute times sample_t_abs (s)."""
    s = engine.system
    n = s.n
    radius = s.fp[F_RADIUS]
    inertia = Q_INERTIA * s.mass * radius**2
    out = {"z_cm": samples["z_sum"] / n,
           "plate_z": s.fp[F_A0] * np.sin(s.fp[F_OMEGA0] * (sample_t_abs - engine.periods * s.period)),
           "kinetic_energy": 0.5 * s.mass * samples["v2_sum"] + 0.5 * inertia * samples["w2_sum"],
           "momentum_z": s.mass * samples["vz_sum"]}
    for name, index in COUNT_SERIES.items():
        out[name] = samples["counts"][:, index].astype("f8")
    for name, index in FLUX_SERIES.items():
        out[name] = s.mass * samples["acc"][:, index]
    return out


def _collapse_message(engine: Engine, scene) -> str:
    """One line: the pair, the time, what was seen and the remedy."""
    i, j = int(engine.counts[el.C_COLLAPSE_I]), int(engine.counts[el.C_COLLAPSE_J])
    partner = {el.PARTNER_WALL: "a side wall", el.PARTNER_PLATE: "the plate",
               el.PARTNER_LID: "the lid"}.get(j, f"particle {j}")
    t = engine.periods * engine.system.period + engine.acc[el.A_COLLAPSE_T]
    limit = engine.system.fp[F_COLLAPSE_DT]
    if engine.stalled:
        seen = (f"simulated time stalled ({EVENTS_PER_CALL} events within "
                f"{limit * EVENTS_PER_CALL:.3g} s) with particle {i} and {partner} next")
    else:
        seen = (f"particle {i} and {partner} collided more than "
                f"{int(engine.system.ip[I_COLLAPSE_STREAK])} times in a row less than "
                f"{limit:.3g} s apart")
    tc = scene.contacts.particle.tc
    remedy = ("switch the TC model on (contacts.particle.tc and contacts.wall.tc, e.g. 1e-5 s)"
              if tc == 0 else f"raise contacts.particle.tc (now {tc!r} s)")
    return (f"inelastic collapse: {seen} at t = {t:.9g} s; remedy: {remedy}, or use a "
            "restitution law with r -> 1 at low impact speed (law = \"power\")")


def simulate(scene=None, out=None, duration=None, snapshots_every=None, resume=None,
             checkpoint_interval: float = 1.0, overwrite: bool = False, progress: bool = True,
             frames: tuple | None = None):
    """Simulate ``scene`` for ``duration`` s (default: scene.run.duration) into ``out``.

    ``snapshots_every``: write positions and velocities every K samples (None: none).
    ``frames``: (rate Hz, start s or None, end s or None): camera frames (module docstring).
    ``resume``: path of an interrupted run (RUN.h5 or RUN.h5.part) to continue; scene, out,
    snapshot and checkpoint settings then come from that file (``duration`` may extend it).
    Returns the path of the finished run file.
    """
    if resume is not None:
        writer = RunFileWriter.resume(resume, extend=duration is not None)
        try:
            engine, fs, next_sample, every, snapshots_every, duration, cpu_before, scene = _resumed(writer, duration)
        except BaseException:
            writer.abandon()
            raise
        window = FrameWindow.from_attrs(writer.checkpoint[1])
    else:
        if scene is None or out is None:
            raise SceneError("simulate needs a scene and an output path (or resume=RUN.h5)")
        check_output_path(final_path(out), part_path(out))
        duration = scene.run.duration if duration is None else float(duration)
        if not (duration > 0 and math.isfinite(duration)):
            raise SceneError(f"duration = {duration!r} s; allowed: > 0")
        if not (checkpoint_interval > 0 and math.isfinite(checkpoint_interval)):
            raise SceneError(f"checkpoint interval = {checkpoint_interval!r} s; allowed: > 0")
        if duration * scene.run.sample_rate < 1:
            raise SceneError(f"duration = {duration!r} s is shorter than one sample at "
                             f"run.sample_rate = {scene.run.sample_rate!r} Hz; allowed: "
                             f">= {1 / scene.run.sample_rate!r} s")
        if snapshots_every is not None and snapshots_every < 1:
            raise SceneError(f"snapshots every {snapshots_every!r} samples; allowed: an integer >= 1")
        fs = scene.run.sample_rate
        every = max(1, int(round(checkpoint_interval * fs)))
        window = None if frames is None else FrameWindow.from_rate(frames[0], fs, duration, *frames[1:])
        n_frames = len(window.samples(0, window.stop)) if window else 0
        check_estimate(particle_estimate(scene, duration, snapshots_every, every, n_frames), final_path(out))
        system = system_from_scene(scene)
        pos, vel = initial_state(scene)
        engine = Engine(system, pos, vel)
        next_sample = 0
        cpu_before = 0.0
        writer = RunFileWriter.create(out, scene, route="particles", fs=fs, overwrite=overwrite)
    n_total = int(round(duration * fs))
    log = None
    try:
        log = RunLog(writer.path, scene, fs, resumed_at=next_sample / fs if resume is not None else None)
        return _run(scene, engine, writer, log, fs, next_sample, n_total, every, snapshots_every,
                    duration, cpu_before, progress, window)
    finally:
        if log is not None:
            log.close()
        writer.close()


def _resumed(writer, duration):
    """The engine and settings of the run ``writer`` reopened, at the checkpoint it continues from."""
    scene = Scene.from_toml_text(writer.scene_text, source=f"{writer.path}:scene")
    arrays, attrs = writer.checkpoint
    fs, every = float(attrs["fs"]), int(attrs["checkpoint_every"])
    snapshots_every = int(attrs["snapshots_every"]) or None
    done = int(attrs["next_sample"])
    duration = float(attrs["duration"]) if duration is None else float(duration)
    n_total = int(round(duration * fs))
    if not (math.isfinite(duration) and n_total >= done):
        raise RunFileError(f"duration = {duration!r} s is shorter than the {done / fs:.6g} s that "
                           f"{str(writer.path)!r} already holds; allowed: >= {done / fs:.6g} s (or no duration)")
    reason = writer.stats.get("end_reason", "duration reached")
    if reason != "duration reached":
        raise RunFileError(f"{str(final_path(writer.path))!r} ended early ({reason[:80]}...); it cannot be extended")
    if n_total > done and done % every:
        # the checkpoint at a run's end is off the checkpoint grid: go back to the grid (or to t = 0)
        on_grid = {slot: a for slot, a in writer.checkpoints.items()
                   if int(a["next_sample"]) % every == 0 and int(a["next_sample"]) < done}
        if on_grid:
            writer.use_checkpoint(max(on_grid, key=lambda slot: int(on_grid[slot]["next_sample"])))
            arrays, attrs = writer.checkpoint
        else:
            writer.clear_data()
            system = system_from_scene(scene)
            return (Engine(system, *initial_state(scene)), fs, 0, every, snapshots_every, duration, 0.0, scene)
    if arrays["acc"].shape != (el.N_ACC,):
        raise RunFileError(f"{str(writer.path)!r} was written by an older engine "
                           f"({arrays['acc'].shape[0]} accumulators, this one has "
                           f"{el.N_ACC}); start the run anew")
    if attrs.get("state_sha1") != state_digest(arrays):
        raise RunFileError(f"{str(writer.path)!r}: the checkpoint does not match its "
                           "checksum (the run was killed while writing it); start the run anew")
    check_estimate(particle_estimate(scene, max(duration - int(attrs["next_sample"]) / fs, 1 / fs),
                                     snapshots_every, every), writer.path)
    engine = Engine.from_state(system_from_scene(scene), {k: arrays[k] for k in STATE_ARRAYS},
                               t=float(attrs["t"]), periods=int(attrs["periods"]))
    return (engine, fs, int(attrs["next_sample"]), every, snapshots_every, duration,
            float(attrs["cpu_seconds"]), scene)


def _state_problem(engine, block) -> str | None:
    """What is wrong with a state that is no longer finite, or None."""
    for name in ("pos", "vel", "omega"):
        values = getattr(engine, name)
        if not np.all(np.isfinite(values)):
            i = int(np.argmax(~np.all(np.isfinite(values.reshape(len(values), -1)), axis=1)))
            return f"particle {i} has a non-finite {'position' if name == 'pos' else name} ({values[i].tolist()})"
    speed = float(np.max(np.abs(engine.vel), initial=0.0))
    if speed > SPEED_LIMIT:
        return f"speeds overflow: a particle moves at {speed:.3g} m/s (allowed: <= {SPEED_LIMIT:g} m/s)"
    for name, values in block.items():
        if not np.all(np.isfinite(values)):
            return f"the sampled {name} is {values[~np.isfinite(values)][0]}"
    return None


def _check_state(engine, block, fs, first):
    problem = _state_problem(engine, block)
    if problem:
        raise SolverError(f"the particle state is no longer finite after t = {first / fs:.6g} s: {problem}; "
                          "nothing after the last checkpoint is written (NaN/inf/overflow, not a collapse: "
                          "check the scene's speeds and temperatures)")


def _run(scene, engine, writer, log, fs, next_sample, n_total, every, snapshots_every, duration,
         cpu_before, progress, window=None):
    engine.run(-np.inf)    # processes nothing: compiles the event loop before the run's CPU clock starts
    cpu_start = time.process_time()
    events_start = engine.events
    bar = progress_bar(total=round(n_total / fs, 6), initial=round(next_sample / fs, 6), unit="s sim",
               disable=not progress, bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s "
               "[{elapsed}<{remaining}{postfix}]")
    try:
        while next_sample < n_total:
            end = min(next_sample + every, n_total)
            status, block = _run_block(engine, writer, fs, next_sample, end, snapshots_every,
                                       bar, cpu_start, events_start, window)
            _check_state(engine, block, fs, next_sample)
            if status == el.STATUS_COLLAPSE:
                if block:
                    writer.append_block(block)
                    log.block(next_sample, block, _event_rate(engine, cpu_start, events_start))
                log.note(_collapse_message(engine, scene))
                writer.set_stats({"end_reason": _collapse_message(engine, scene)})
                _write_stats(writer, engine, cpu_before + time.process_time() - cpu_start)
                path = writer.finish()
                raise CollapseError(_collapse_message(engine, scene) + f" (run file {str(path)!r} "
                                    "holds the samples up to the collapse)")
            t_boundary = end / fs - engine.periods * engine.system.period
            engine.checkpoint_boundary(t_boundary)
            writer.append_block(block, checkpoint=engine.state(),
                                checkpoint_attrs={
                                    "t": engine.t, "periods": engine.periods, "fs": fs,
                                    "next_sample": end, "checkpoint_every": every,
                                    "snapshots_every": snapshots_every or 0,
                                    **(window.to_attrs() if window else {}),
                                    "duration": duration,
                                    "cpu_seconds": cpu_before + time.process_time() - cpu_start,
                                    "state_sha1": state_digest(engine.state())})
            log.block(next_sample, block, _event_rate(engine, cpu_start, events_start))
            next_sample = end
    finally:
        bar.close()
    writer.set_stats({"end_reason": "duration reached"})
    _write_stats(writer, engine, cpu_before + time.process_time() - cpu_start)
    path = writer.finish()
    log.note(f"finished: {n_total / fs:g} s simulated, run file {path}")
    return path


def _run_block(engine, writer, fs, first, end, snapshots_every, bar, cpu_start, events_start,
               window=None):
    """Run samples first..end-1 and the events before end / fs: (status, block of series).

    The block is cut at snapshot and frame samples, where every event before that time has
    been processed, so the snapshot or frame is the exact state at that time. The block's
    frames are written when it ends.
    """
    period = engine.system.period
    cuts = {first, end}
    if snapshots_every:
        start = -(-first // snapshots_every) * snapshots_every
        cuts |= set(range(start, end, snapshots_every))
    frame_samples = set(window.samples(first, end)) if window else set()
    cuts = sorted(cuts | frame_samples)
    pieces, frame_t, frame_pos = [], [], []
    for k, stop in zip(cuts[:-1], cuts[1:]):
        if (snapshots_every and k % snapshots_every == 0) or k in frame_samples:
            pos, vel = engine.positions_at(k / fs - engine.periods * period)
        if snapshots_every and k % snapshots_every == 0:
            writer.append_snapshots([k / fs], {"positions": pos[None], "velocities": vel[None]})
        if k in frame_samples:
            frame_t.append(k / fs)
            frame_pos.append(pos)
        t_abs = np.arange(k, stop) / fs
        t_loc = t_abs - engine.periods * period
        t_stop = stop / fs - engine.periods * period
        done = 0
        while True:
            t_before = engine.next_event_time
            status, smp = engine.run(t_stop, t_loc[done:], max_events=EVENTS_PER_CALL)
            if (status == el.STATUS_MAX_EVENTS and engine.next_event_time - t_before
                    < engine.system.fp[F_COLLAPSE_DT] * EVENTS_PER_CALL):
                status = _mark_stall(engine)
            got = smp["z_sum"].shape[0]
            if got:
                pieces.append(_block_series(engine, t_abs[done:done + got], smp))
            done += got
            _progress(bar, engine, fs, k + done, cpu_start, events_start)
            if status == el.STATUS_COLLAPSE:
                break
            if status == el.STATUS_DONE:
                break
        if status == el.STATUS_COLLAPSE:
            break
    if frame_t:
        writer.append_frames(frame_t, np.stack(frame_pos))
    return status, _concat(pieces)


def _mark_stall(engine) -> int:
    """Record a stall of simulated time as a collapse at the next event."""
    i = int(engine.tree[1])
    partner = int(engine.ev_partner[i])
    kind = int(engine.ev_type[i])
    engine.counts[el.C_COLLAPSE_I] = i
    engine.counts[el.C_COLLAPSE_J] = {el.EV_PAIR: partner, el.EV_PLATE: el.PARTNER_PLATE,
                                      el.EV_LID: el.PARTNER_LID}.get(kind, el.PARTNER_WALL)
    engine.acc[el.A_COLLAPSE_T] = engine.next_event_time
    engine.stalled = True
    return el.STATUS_COLLAPSE


def _concat(pieces):
    if not pieces:
        return {}
    return {name: np.concatenate([p[name] for p in pieces]) for name in pieces[0]}


def _event_rate(engine, cpu_start, events_start) -> float:
    """Events per CPU second of this process's part of the run."""
    return (engine.events - events_start) / max(time.process_time() - cpu_start, 1e-9)


def _progress(bar, engine, fs, sample, cpu_start, events_start):
    if bar.disable:
        return
    bar.n = round(sample / fs, 6)
    bar.set_postfix_str(f"{_event_rate(engine, cpu_start, events_start) / 1e6:.2f} M events/s", refresh=False)
    bar.update(0)      # redraws at most every mininterval (frames cut a block at every sample)


def _write_stats(writer, engine, cpu_seconds):
    counts = engine.counts
    names = dict(zip(el.EVENT_NAMES, counts[:len(el.EVENT_NAMES)]))
    events = engine.events
    collisions = int(counts[el.EV_PAIR] + counts[el.EV_WALL] + counts[el.EV_PLATE] + counts[el.EV_LID])
    stats = {f"events_{k}": v for k, v in names.items()}
    stats.update(events_invalid=counts[el.C_INVALID], events_total=events,
                 collisions_total=collisions, tc_elastic=counts[el.C_TC_ELASTIC],
                 tc_elastic_fraction=counts[el.C_TC_ELASTIC] / max(collisions, 1),
                 virial_sum=engine.acc[el.A_VIRIAL], cpu_seconds=cpu_seconds,
                 events_per_cpu_second=events / max(cpu_seconds, 1e-9))
    writer.set_stats(stats)
