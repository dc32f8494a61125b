"""Pieces shared by the sub-commands: reading the scene argument, printing JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lfo.errors import UserError
from lfo.scene import Scene


def add_scene_argument(parser) -> None:
    """A positional SCENE file; without it the built-in default scene (paper Fig. 8)."""
    parser.add_argument("scene", nargs="?", metavar="SCENE",
                        help="scene TOML file (default: the built-in default scene, paper Fig. 8)")


def load_scene(path: str | None) -> Scene:
    return Scene.default() if path is None else Scene.from_toml(Path(path))


def add_model_arguments(parser) -> None:
    """The continuum-model options of a command: --cells, --restitution, --bottom, --main-model."""
    parser.add_argument("--cells", type=int, default=None,
                        help="grid cells of the steady state (default: hydro.steady.DEFAULT_CELLS)")
    parser.add_argument("--restitution", type=float, default=None, metavar="E",
                        help="effective constant restitution for grains and walls (default: the scene's nominal)")
    parser.add_argument("--bottom", default=None,
                        help="plate condition: flux (default), kinetic, thermal, inelastic, adiabatic")
    parser.add_argument("--main-model", action="store_true",
                        help="the main job's continuum model (eps_eff(T) of the scene's contact laws, kinetic plate)")


def model_from_arguments(args):
    """The ContinuumModel that :func:`add_model_arguments`' options describe (SceneError for a bad one)."""
    import dataclasses

    from hydro.model import ContinuumModel
    from lfo.routes import main_job_model

    if args.main_model and args.restitution is not None:
        raise UserError(f"--restitution {args.restitution} is not allowed with --main-model "
                        "(it uses the scene's own contact laws)")
    changes = {}
    if args.restitution is not None:
        changes.update(restitution=args.restitution, wall_restitution=args.restitution)
    if args.bottom is not None:
        changes.update(bottom=args.bottom)
    return dataclasses.replace(main_job_model() if args.main_model else ContinuumModel(), **changes)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(obj) -> None:
    """Print an object as JSON (numpy values converted, non-finite floats as null)."""
    print(json.dumps(_jsonable(obj), indent=2))
