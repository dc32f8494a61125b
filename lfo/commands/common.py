"""Pieces shared by the sub-commands: reading the scene argument, printing JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lfo.errors import UserError
from lfo.scene import Scene


def add_scene_argument(parser) -> None:
    """A positional SCENE file (without it the built-in default scene, paper Fig. 8) and the
    repeatable ``--set KEY=VALUE`` overrides of :mod:`lfo.overrides`."""
    parser.add_argument("scene", nargs="?", metavar="SCENE",
                        help="scene TOML file (default: the built-in default scene, paper Fig. 8)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="set",
                        help="override a scene value by its dotted key, e.g. --set grains.layers=16 "
                             "(repeatable); driving.S_d sets f0 at the scene's a0, or a0 with "
                             "--set driving.hold=frequency")


def load_scene(path: str | None, assignments=()) -> Scene:
    """The scene of SCENE (or the default) with the ``--set`` assignments applied (SceneError if bad)."""
    from lfo.overrides import apply_overrides, parse_assignments

    scene = Scene.default() if path is None else Scene.from_toml(Path(path))
    return apply_overrides(scene, parse_assignments(assignments))


def add_model_arguments(parser) -> None:
    """The continuum-model options of a command: --cells, --restitution, --bottom, --main-model and the ingredients."""
    parser.add_argument("--cells", type=int, default=None,
                        help="grid cells of the steady state (default: hydro.steady.DEFAULT_CELLS)")
    parser.add_argument("--restitution", type=float, default=None, metavar="E",
                        help="effective constant restitution for grains and walls (default: the scene's nominal)")
    parser.add_argument("--bottom", default=None,
                        help="plate condition: flux (default), kinetic, thermal, inelastic, adiabatic")
    parser.add_argument("--main-model", action="store_true",
                        help="the main job's continuum model (eps_eff(T) of the scene's contact laws, kinetic plate)")
    add_ingredient_arguments(parser)


def add_ingredient_arguments(parser) -> None:
    """Issue 9's further continuum ingredients: --contact-friction, --tc-model, --wall-friction, --plug-grid."""
    parser.add_argument("--contact-friction", action="store_true",
                        help="add the frictional dissipation of the scene's Walton rule (needs the scene's laws)")
    parser.add_argument("--tc-model", action="store_true",
                        help="the scene's TC model in the energy sinks (needs the scene's laws)")
    parser.add_argument("--wall-friction", default=None, metavar="MU",
                        help="side-wall Coulomb friction mu_w in its kinetic form (a momentum sink of motion); "
                             "'measured' (lfo compare): the mu_w that gives the particle run's measured wall "
                             "friction rate (particles.force_response)")
    parser.add_argument("--plug-grid", type=int, default=None, metavar="N",
                        help="N equal cells up to 3 packed heights, growing above (hydro.grid.plug_grid; "
                             "the frictional models' sharp plug edge needs about 3000)")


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
    model = dataclasses.replace(main_job_model() if args.main_model else ContinuumModel(), **changes)
    return with_ingredients(model, args)


def with_ingredients(model, args, calibrates_walls: bool = False):
    """``model`` with :func:`add_ingredient_arguments`' options switched on.

    ``--wall-friction measured`` leaves the wall friction to the caller when it ``calibrates_walls`` on a
    particle run (lfo compare); elsewhere it is a UserError.
    """
    import dataclasses

    changes = {}
    for option in ("contact_friction", "tc_model"):
        if getattr(args, option):
            if model.inelasticity != "effective":
                raise UserError(f"--{option.replace('_', '-')} needs the scene's own contact laws; add --main-model")
            changes[option] = True
    model = dataclasses.replace(model, **changes)
    mu = wall_friction_choice(args)
    if mu == "measured":
        if not calibrates_walls:
            raise UserError("--wall-friction measured needs a particle run to measure; use it with lfo compare")
        return model
    return model if mu is None else dataclasses.replace(model, wall_friction=mu, friction_form="kinetic")


def wall_friction_choice(args):
    """--wall-friction as None, "measured" or a float μ_w >= 0 (UserError for anything else)."""
    mu = args.wall_friction
    if mu is None or mu == "measured":
        return mu
    try:
        value = float(mu)
    except ValueError:
        raise UserError(f"--wall-friction {mu!r} is not allowed; use a number mu_w >= 0 or 'measured'") from None
    if not value >= 0.0:
        raise UserError(f"--wall-friction {mu} is not allowed; use mu_w >= 0 or 'measured'")
    return value


def grid_from_arguments(scene, args):
    """The grid :func:`add_ingredient_arguments`' --plug-grid asks for, or None (the solver's default)."""
    if args.plug_grid is None:
        return None
    from hydro.grid import plug_grid

    return plug_grid(scene, args.plug_grid)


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
