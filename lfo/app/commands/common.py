"""Pieces shared by the sub-commands: reading the scene argument, printing JSON."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from lfo.core.errors import UserError
from lfo.core.scene import DEFAULT_WALL_FRICTION, Scene


def add_scene_argument(parser) -> None:
    """A positional SCENE file (without it the built-in default scene, paper Fig. 8) and the
    repeatable ``--set KEY=VALUE`` overrides of :mod:`lfo.core.overrides`."""
    parser.add_argument("scene", nargs="?", metavar="SCENE",
                        help="scene TOML file (default: the built-in default scene, paper Fig. 8)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="set",
                        help="override a scene value by its dotted key, e.g. --set grains.layers=16 "
                             "(repeatable); driving.S_d sets f0 at the scene's a0, or a0 with "
                             "--set driving.hold=frequency")


def load_scene(path: str | None, assignments=()) -> Scene:
    """The scene of SCENE (or the default) with the ``--set`` assignments applied (SceneError if bad)."""
    from lfo.core.overrides import apply_overrides, parse_assignments

    scene = Scene.default() if path is None else Scene.from_toml(Path(path))
    return apply_overrides(scene, parse_assignments(assignments))


def add_model_arguments(parser) -> None:
    """The continuum-model options of a command: overrides of the scene's [continuum] table
    (default: moving plate, full closures, mu_w = lfo.core.scene.DEFAULT_WALL_FRICTION — lfo.core.scene.Continuum) and
    the research options."""
    group = parser.add_argument_group(
        "continuum model", "Overrides of the scene's [continuum] table; its default is the model that agrees best "
        "with the particles: the moving plate (Floquet LFO) with the full closures (e_eff(T), contact friction, TC) "
        f"and side-wall friction mu_w = {DEFAULT_WALL_FRICTION:g} (calibrated on the particles' measured gamma_walls)")
    group.add_argument("--plate", choices=("moving", "fixed"), default=None,
                       help="moving: plate frame, periodic state, Floquet LFO (default); fixed: plate at rest, "
                            "steady state, linear modes")
    group.add_argument("--closures", choices=("effective", "constant"), default=None,
                       help="effective: the scene's contact laws averaged over impact speeds (default); constant: nominal e")
    group.add_argument("--contact-friction", action=argparse.BooleanOptionalAction, default=None,
                       help="the frictional dissipation of the scene's Walton rule (default: on)")
    group.add_argument("--tc-model", action=argparse.BooleanOptionalAction, default=None,
                       help="the scene's TC model in the energy sinks (default: on)")
    group.add_argument("--gas", choices=("one-temperature", "two-temperature"), default=None,
                       help="one-temperature: the Navier-Stokes gas (default); two-temperature: T_z and T_xy, "
                            "collisions relaxing the anisotropy (docs/physics.md section 4.13)")
    group.add_argument("--wall-friction", default=None, metavar="MU",
                       help=f"side-wall Coulomb mu_w, kinetic form (default {DEFAULT_WALL_FRICTION:g}); 'measured': calibrated on the "
                            "particle run's side-wall friction rate (--calibration-run, or lfo compare's run)")
    group.add_argument("--calibration-run", default=None, metavar="RUN.h5",
                       help="particle run on which --wall-friction measured calibrates mu_w")
    group.add_argument("--plug-grid", type=int, default=None, metavar="N",
                       help="fixed plate: N equal cells up to 3 packed heights (default 3000; 0: stretched grid)")
    group.add_argument("--cells", type=int, default=None, metavar="N",
                       help="moving plate: cells on the cut column (default 100); fixed plate: N stretched cells "
                            "of the steady state instead of the plug grid")
    group.add_argument("--main-model", action="store_true",
                       help="the fixed-plate main-job model: e_eff(T), finite-speed plate input, no contact "
                            "friction, no TC, no wall friction (ContinuumModel.main_job)")
    group.add_argument("--restitution", type=float, default=None, metavar="E",
                       help="research: constant restitution E for grains and walls (implies --closures constant, "
                            "no contact friction or TC)")
    group.add_argument("--heat-flux-limit", action="store_true",
                       help="research: bound the heat flux by the free-streaming flux of the gas (docs/physics.md "
                            "section 4.14; hydro.model.ContinuumModel.heat_flux_limit)")
    group.add_argument("--knudsen-length", type=float, default=None, metavar="L",
                       help="research: Sherman's transition-regime conduction across a gas layer of L metres, "
                            "kappa, mu x 1/(1 + (75 pi/64) l/L) (docs/physics.md section 4.15; "
                            "hydro.model.ContinuumModel.knudsen_length)")
    group.add_argument("--knudsen-viscosity", action="store_true",
                       help="research, with --knudsen-length: the viscous stress too, x 1/(1 + (5 pi/8) l/L) "
                            "(hydro.model.ContinuumModel.knudsen_viscosity)")
    group.add_argument("--bottom", default=None,
                       help="research, fixed plate: plate condition flux, kinetic (default), thermal, inelastic, adiabatic")


#: --main-model as [continuum] values.
MAIN_MODEL = {"plate": "fixed", "closures": "effective", "contact_friction": False, "tc_model": False,
              "wall_friction": 0.0, "plug_grid": 0}


def continuum_overrides(args, calibration_run: str | None = None) -> dict:
    """The [continuum] values :func:`add_model_arguments`' options set (dotted scene keys).

    ``calibration_run``: the particle run a bare ``--wall-friction measured`` calibrates on (lfo compare's).
    """
    values = dict(MAIN_MODEL) if args.main_model else {}
    if args.restitution is not None:
        if args.main_model:
            raise UserError(f"--restitution {args.restitution} is not allowed with --main-model "
                            "(it uses the scene's own contact laws)")
        values.update(closures="constant", contact_friction=False, tc_model=False)
    for name in ("plate", "closures", "contact_friction", "tc_model", "gas", "plug_grid", "cells", "calibration_run"):
        if getattr(args, name, None) is not None:
            values[name] = getattr(args, name)
    mu = wall_friction_choice(args)
    if mu is not None:
        values["wall_friction"] = mu
    if mu == "measured" and "calibration_run" not in values:
        if calibration_run is None:
            raise UserError("--wall-friction measured needs a particle run to calibrate on: add --calibration-run RUN.h5")
        values["calibration_run"] = calibration_run
    if mu is not None and mu != "measured":
        values["calibration_run"] = None
    if args.cells is not None and values.get("plate", "moving") == "fixed":
        values["plug_grid"] = 0
    return {f"continuum.{k}": v for k, v in values.items()}


def scene_with_model_arguments(scene, args, calibration_run: str | None = None):
    """(scene with the [continuum] overrides, research model or None, fixed-plate steady cells or None)."""
    import dataclasses

    from hydro.model import ContinuumModel

    changes = continuum_overrides(args, calibration_run)
    if changes:
        raw = scene.to_dict()
        raw.setdefault("continuum", {}).update({k.split(".", 1)[1]: v for k, v in changes.items()})
        raw["continuum"] = {k: v for k, v in raw["continuum"].items() if v is not None}
        scene = type(scene).from_dict(raw)
    model = None
    research = {}
    if args.restitution is not None:
        research.update(restitution=args.restitution, wall_restitution=args.restitution)
    if args.bottom is not None:
        if scene.continuum.plate == "moving":
            raise UserError(f"--bottom {args.bottom} is not allowed with the moving plate (its plate is the "
                            "inelastic wall of the plate frame); add --plate fixed")
        research.update(bottom=args.bottom)
    if getattr(args, "heat_flux_limit", False):
        research.update(heat_flux_limit=True)
    length = getattr(args, "knudsen_length", None)
    if length is not None:
        if not length > 0.0:
            raise UserError(f"--knudsen-length {length} is not allowed; use a layer thickness L > 0 (m)")
        research.update(knudsen_length=length)
    if getattr(args, "knudsen_viscosity", False):
        if length is None:
            raise UserError("--knudsen-viscosity is not allowed without --knudsen-length L (the layer's thickness, m)")
        research.update(knudsen_viscosity=True)
    if research:
        if scene.continuum.wall_friction == "measured":
            raise UserError("--restitution/--bottom/--heat-flux-limit/--knudsen-length are not allowed with "
                            "--wall-friction measured")
        model = dataclasses.replace(ContinuumModel.from_scene(scene), **research)
    if args.cells is not None and args.cells < 20:
        raise UserError(f"--cells {args.cells} is too few; allowed: at least 20")
    return scene, model, args.cells if scene.continuum.plate == "fixed" else None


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
