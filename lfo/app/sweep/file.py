"""SWEEP.toml: a sweep over scenes, read, validated and expanded into tasks.

Format (every key optional except at least one route)::

    scene = "base.toml"                  # the base scene (relative to this file); default: built-in
    [set]                                # dotted-key overrides of the base (lfo.core.overrides)
    "driving.amplitude" = 4e-3

    [grid]                               # the Cartesian product of these lists
    "grains.layers" = [8, 12, 16]
    "driving.S_d" = [100, 200, 300, 500]

    [[point]]                            # explicit points; each is combined with every grid point
    "grains.diameter" = 1e-3
    [[point]]
    "grains.diameter" = 2.5e-3
    "container.width_x" = 5e-3
    "container.width_y" = 5e-3

    [[exclude]]                          # leave out the points that have all these values
    "grains.diameter" = 2.5e-3
    "driving.S_d" = 500

    [routes.particles]                   # event-driven particles (lfo.app.routes.particle_run)
    duration = 20.0                      # s (default: the scene's run.duration)
    seeds = [1, 2]                       # one task per seed (default: the scene's run.seed)
    [routes.continuum-noise]             # noise-driven continuum in time (lfo.app.routes.continuum_noise_route)
    duration = 60.0
    seeds = [1]
    [routes.eigen]                       # linear modes of the steady continuum
    cells = 400                          # stretched cells (twice that where the steady solve fails)
    model = "main"                       # "main" (ContinuumModel.main_job) or "constant" (ContinuumModel())
    spectrum = true                      # also I_LFO and V_T^2 from the fluctuating-hydrodynamics noise
    [routes.timescales]                  # tau_osc, tau_heat, tau_diss, tau_lfo of the particles' drive-step and
    seeds = [1, 2]                       # drive-off protocol (lfo.app.timescales; one task per seed, both runs)
    hold = 1.0                           # s per level; repeats: cycles; step: relative; start, off_hold,
                                         # off_recover: s (lfo.app.timescales.Protocol)
    [routes.mode-timescales]             # the same times of the continuum's linear modes (their predicted
                                         # responses to the sweep's protocol, fitted alike; the named modes too)
                                         # (lfo.app.timescales.mode_times: the scene's [continuum] model)
    [routes.floquet]                     # the moving-plate Floquet LFO (linear_stability.plate_frame_lfo)
    model = "main"                       # also "scene": the point's [continuum] model (contact friction, TC,
                                         # side-wall friction as the scene says; hydro.model.ContinuumModel.from_scene)

Keys may be written quoted (``"grains.layers" = [...]``) or as TOML dotted keys
(``grains.layers = [...]``); both mean the same. The points are every ``[[point]]`` (one empty
point without any) times every combination of ``[grid]``, less those that match every key of an
``[[exclude]]`` table; a key in both a point and the grid is an error. ``driving.S_d``
and ``driving.hold`` are allowed as in ``--set``. One task per (point, route, seed); the
deterministic routes (eigen, floquet, mode-timescales) take no seeds.

A sweep has one drive-step protocol (:data:`PROTOCOL`): its options may be given in ``[routes.timescales]``,
in ``[routes.mode-timescales]`` or in both with the same values (different values are an error), and every
task of both routes runs it. A mode-timescales task carries the options its predictions depend on
(:data:`lfo.app.timescales.MODES_PROTOCOL`) and is named by those that differ from the defaults.

A value that makes a point's scene invalid is not an error of the file: that point's tasks fail
with the scene's one-line message, the others run.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lfo.core.errors import SceneError, UserError
from lfo.core.overrides import apply_overrides
from lfo.core.scene import Scene


class SweepFileError(UserError):
    """A sweep file that cannot be read or has a key or value that is not allowed."""


#: The drive-step protocol's options with their defaults (lfo.app.timescales.Protocol; s, relative step, cycles).
PROTOCOL: dict[str, Any] = {"hold": 1.0, "repeats": 4, "start": None, "step": 0.1, "off_hold": 0.15, "off_recover": 3.0}
#: The routes that run the protocol (one per sweep).
PROTOCOL_ROUTES = ("timescales", "mode-timescales")

#: route -> (allowed options, defaults); None default = take it from the scene
ROUTES: dict[str, dict[str, Any]] = {
    "particles": {"duration": None, "seeds": None},
    "continuum-noise": {"duration": None, "seeds": None},
    "eigen": {"cells": 400, "model": "main", "spectrum": True},
    "floquet": {"model": "main"},
    "timescales": {"seeds": None, **PROTOCOL},
    "mode-timescales": dict(PROTOCOL),
}
STOCHASTIC = ("particles", "continuum-noise", "timescales")
MODELS = ("main", "constant")
TOP_KEYS = ("scene", "set", "grid", "point", "exclude", "routes")


@dataclass(frozen=True)
class Task:
    """One (point, route, seed): everything a worker needs to run it (picklable, plain values)."""

    point: int                         # index of the point in the sweep
    changes: dict                      # the point's dotted keys -> values (before the seed)
    route: str
    seed: int | None
    options: dict                      # the route's options (duration, cells, model, ...)
    base_toml: str = field(repr=False)  # the base scene as TOML text

    def scene(self) -> Scene:
        """The task's scene (SceneError naming the key of a bad value)."""
        changes = dict(self.changes)
        if self.seed is not None:
            changes["run.seed"] = self.seed
        return apply_overrides(Scene.from_toml_text(self.base_toml, "sweep base scene"), changes)

    @property
    def duration(self) -> float | None:
        return self.options.get("duration")

    @functools.cached_property
    def name(self) -> str:
        """``ROUTE-<hash>``: for the particle route the stem of its run file (lfo.app.routes.run_file_name,
        a hash of the scene and the duration); for the others a hash of the scene and the route's
        options (mode-timescales: those of its protocol options that differ from the defaults, so that a task
        of the default protocol is named by its scene alone); for a point whose scene is invalid, a hash of
        its keys."""
        options = self.options
        if self.route == "mode-timescales":
            options = {k: float(v) for k, v in options.items() if v != PROTOCOL[k]}     # 2 and 2.0: one task
        try:
            scene = self.scene()
        except SceneError:
            text = json.dumps({"invalid": self.changes, "seed": self.seed, **options}, sort_keys=True,
                              default=repr)
            return f"{self.route}-invalid-{hashlib.sha256(text.encode()).hexdigest()[:10]}"
        if self.route == "particles":
            from lfo.app.routes import run_file_name

            return run_file_name(scene, self.route, self.duration)[: -len(".h5")]
        extra = json.dumps(options, sort_keys=True)
        return f"{self.route}-{hashlib.sha256(f'{scene.to_toml()}{extra}'.encode()).hexdigest()[:10]}"


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file: base scene, points (dicts of dotted keys), routes with their options."""

    base: Scene
    points: list[dict]
    routes: dict[str, dict]
    source: str = "<sweep>"

    def tasks(self) -> list[Task]:
        """One task per (point, route, seed), in the order point, route, seed."""
        from lfo.app.timescales import MODES_PROTOCOL

        base_toml = self.base.to_toml()
        out = []
        for index, changes in enumerate(self.points):
            for route, options in self.routes.items():
                opts = dict(options)
                if route == "mode-timescales":
                    opts = {k: opts[k] for k in MODES_PROTOCOL}
                seeds = opts.pop("seeds", None)
                if route in STOCHASTIC:
                    scene_run = _point_run_settings(self.base, changes)
                    if "duration" in ROUTES[route] and opts.get("duration") is None:
                        opts["duration"] = scene_run["duration"]
                    seeds = seeds if seeds is not None else [scene_run["seed"]]
                else:
                    seeds = [None]
                out += [Task(index, dict(changes), route, seed, opts, base_toml) for seed in seeds]
        return out


def _point_run_settings(base: Scene, changes: dict) -> dict:
    """The run.duration and run.seed a point's scene has (the base's where the point is invalid)."""
    try:
        run = apply_overrides(base, changes).run
    except SceneError:
        run = base.run
    return {"duration": run.duration, "seed": run.seed}


def read_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file (SweepFileError / SceneError with one line for a bad one)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepFileError(f"sweep file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepFileError(f"sweep file {str(path)!r} cannot be read: {exc}") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepFileError(f"{path}: not valid TOML: {exc}") from None
    return sweep_from_dict(raw, base_dir=path.parent, source=str(path))


def sweep_from_dict(raw: dict, base_dir: Path = Path("."), source: str = "<sweep>") -> Sweep:
    """The Sweep of a sweep file's nested dict (module docstring)."""
    for key in raw:
        if key not in TOP_KEYS:
            raise SweepFileError(f"{source}: unknown key {key!r}; allowed: {', '.join(TOP_KEYS)}")
    base = _base_scene(raw.get("scene"), base_dir, source)
    base = apply_overrides(base, _flat(_table(raw.get("set", {}), "set", source), "set", source))
    grid = _flat(_table(raw.get("grid", {}), "grid", source), "grid", source)
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise SweepFileError(f"{source}: grid.{key} = {values!r}; allowed: a non-empty list of values")
    explicit = raw.get("point", [{}])
    if not isinstance(explicit, list) or not all(isinstance(p, dict) for p in explicit):
        raise SweepFileError(f"{source}: point must be an array of tables ([[point]])")
    explicit = [_flat(p, f"point[{i}]", source) for i, p in enumerate(explicit)] or [{}]
    points = []
    for i, point in enumerate(explicit):
        shared = sorted(set(point) & set(grid))
        if shared:
            raise SweepFileError(f"{source}: point[{i}] and grid both give {', '.join(shared)}; allowed in one of them")
        for combination in itertools.product(*grid.values()):
            points.append({**point, **dict(zip(grid, combination))})
    excluded = raw.get("exclude", [])
    if not isinstance(excluded, list) or not all(isinstance(p, dict) for p in excluded):
        raise SweepFileError(f"{source}: exclude must be an array of tables ([[exclude]])")
    excluded = [_flat(p, f"exclude[{i}]", source) for i, p in enumerate(excluded)]
    points = [p for p in points if not any(all(k in p and p[k] == v for k, v in e.items()) for e in excluded)]
    return Sweep(base=base, points=points, routes=_routes(raw.get("routes"), source), source=source)


def _base_scene(value, base_dir: Path, source: str) -> Scene:
    if value is None:
        return Scene.default()
    if isinstance(value, str):
        return Scene.from_toml(base_dir / value)
    if isinstance(value, dict):
        return Scene.from_dict(value)
    raise SweepFileError(f"{source}: scene = {value!r}; allowed: a scene file's path or a [scene] table")


def _table(value, where: str, source: str) -> dict:
    if not isinstance(value, dict):
        raise SweepFileError(f"{source}: {where} = {value!r}; allowed: a table")
    return value


def _flat(table: dict, where: str, source: str, prefix: str = "") -> dict:
    """Nested TOML tables → dotted keys (``{"grains": {"layers": 8}}`` → ``{"grains.layers": 8}``)."""
    out = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flat(value, where, source, dotted + "."))
        else:
            if dotted.count(".") < 1:
                raise SweepFileError(f"{source}: {where}.{dotted} is not a dotted scene key "
                                     "(e.g. grains.layers, driving.S_d)")
            out[dotted] = value
    return out


def _routes(raw, source: str) -> dict[str, dict]:
    if not isinstance(raw, dict) or not raw:
        raise SweepFileError(f"{source}: no [routes.NAME] table; allowed routes: {', '.join(ROUTES)}")
    out = {}
    for name, options in raw.items():
        if name not in ROUTES:
            raise SweepFileError(f"{source}: unknown route {name!r}; allowed: {', '.join(ROUTES)}")
        options = _table(options, f"routes.{name}", source)
        unknown = sorted(set(options) - set(ROUTES[name]))
        if unknown:
            raise SweepFileError(f"{source}: routes.{name}.{unknown[0]} is not an option of this route; "
                                 f"allowed: {', '.join(ROUTES[name])}")
        opts = {**ROUTES[name], **options}
        _check_route_options(name, opts, source)
        out[name] = opts
    protocol = _one_protocol({name: raw[name] for name in PROTOCOL_ROUTES if name in raw}, out, source)
    for name in PROTOCOL_ROUTES:
        if name in out:
            out[name].update(protocol)
    return out


def _one_protocol(given: dict[str, dict], routes: dict[str, dict], source: str) -> dict:
    """The sweep's protocol: the PROTOCOL options given in any of its routes' tables (``given``: the tables as
    written; ``routes``: their checked options), the defaults for the others; SweepFileError where two tables
    give one option different values."""
    protocol = {}
    for key in PROTOCOL:
        values = {name: routes[name][key] for name in given if key in given[name]}
        if len(set(values.values())) > 1:
            a, b = list(values)[:2]
            raise SweepFileError(f"{source}: routes.{a}.{key} = {values[a]!r} and routes.{b}.{key} = {values[b]!r}; "
                                 f"allowed: one protocol per sweep (the option in one of the tables, or the same value)")
        protocol[key] = next(iter(values.values())) if values else PROTOCOL[key]
    return protocol


def _check_route_options(name: str, opts: dict, source: str) -> None:
    where = f"{source}: routes.{name}"
    duration = opts.get("duration")
    if duration is not None and not (isinstance(duration, (int, float)) and not isinstance(duration, bool)
                                     and duration > 0):
        raise SweepFileError(f"{where}.duration = {duration!r}; allowed: a number > 0 s")
    if duration is not None:
        opts["duration"] = float(duration)
    seeds = opts.get("seeds")
    if seeds is not None and not (isinstance(seeds, list) and seeds
                                  and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds)
                                  and len(set(seeds)) == len(seeds)):
        raise SweepFileError(f"{where}.seeds = {seeds!r}; allowed: a non-empty list of distinct integers >= 0")
    allowed = MODELS + (("scene",) if name == "floquet" else ())
    if "model" in opts and opts["model"] not in allowed:
        raise SweepFileError(f"{where}.model = {opts['model']!r}; allowed: one of {', '.join(allowed)}")
    cells = opts.get("cells")
    if cells is not None and not (isinstance(cells, int) and not isinstance(cells, bool) and cells >= 20):
        raise SweepFileError(f"{where}.cells = {cells!r}; allowed: an integer >= 20")
    for key in ("hold", "step", "off_hold", "off_recover", "start"):
        value = opts.get(key)
        if value is not None and not (isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0):
            raise SweepFileError(f"{where}.{key} = {value!r}; allowed: a number > 0")
    repeats = opts.get("repeats")
    if repeats is not None and not (isinstance(repeats, int) and not isinstance(repeats, bool) and repeats >= 1):
        raise SweepFileError(f"{where}.repeats = {repeats!r}; allowed: an integer >= 1")
    if "spectrum" in opts and not isinstance(opts["spectrum"], bool):
        raise SweepFileError(f"{where}.spectrum = {opts['spectrum']!r}; allowed: true or false")
