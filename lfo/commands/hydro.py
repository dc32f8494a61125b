"""``lfo hydro``: the 1-D continuum model.

    lfo hydro steady [SCENE] [--json] [--plot OUT.png] [--cells N] [--restitution E] [--bottom KIND]
                     [--main-model]

prints the steady state of SCENE (default: the paper's Fig. 8 scene): z_CM, the height of the
density maximum, whether the column is a density inversion (Leidenfrost state), the packing
fraction's maximum and the temperature at the plate (J and in units of m g d). ``--plot``
draws φ(z) and T(z). ``lfo hydro run`` (time-dependent) comes from
:mod:`lfo.commands.hydro_run` when that module is present.
"""

from __future__ import annotations

import argparse
import importlib

from lfo.commands.common import (add_model_arguments, add_scene_argument, grid_from_arguments, load_scene,
                                 model_from_arguments, print_json)


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("hydro", help="1-D continuum model: steady state, time-dependent runs",
                                   description="The 1-D (vertical) granular hydrodynamics of the column.")
    hydro_subparsers = parser.add_subparsers(dest="hydro_command", metavar="HYDRO_COMMAND")
    parser.set_defaults(func=lambda args: _missing_subcommand(parser))
    _register_steady(hydro_subparsers)
    try:
        run_module = importlib.import_module("lfo.commands.hydro_run")
    except ModuleNotFoundError as exc:
        if exc.name != "lfo.commands.hydro_run":
            raise
    else:
        run_module.register_run(hydro_subparsers)
    return parser


def _missing_subcommand(parser) -> int:
    parser.print_help()
    return 2


def _register_steady(hydro_subparsers) -> None:
    steady = hydro_subparsers.add_parser(
        "steady", help="steady state: profiles, z_CM, density maximum, Leidenfrost or not",
        description="Solve the steady state (u = 0) of the continuum for SCENE by Newton with "
                    "continuation in the inelasticity.")
    add_scene_argument(steady)
    steady.add_argument("--json", action="store_true", help="print the result as JSON (with the profiles)")
    steady.add_argument("--plot", metavar="OUT.png", help="plot phi(z) and T(z) to OUT.png")
    add_model_arguments(steady)
    steady.set_defaults(func=_steady)


def _steady(args) -> int:
    from hydro.fv_operator import P_E
    from hydro.steady import DEFAULT_CELLS, steady

    scene = load_scene(args.scene, args.set)
    model = model_from_arguments(args)
    state = steady(scene, model, cells=args.cells or DEFAULT_CELLS, grid=grid_from_arguments(scene, args))
    summary = state.summary()
    if args.plot:
        _plot(state, args.plot)
    if args.json:
        print_json({**summary, "profiles": {"z": state.z, "phi": state.phi, "T": state.T, "n": state.n}})
        return 0
    mgd = scene.mass * scene.driving.gravity * scene.grains.diameter
    e = (f"e = {state.operator.params[P_E]:.4f}" if model.inelasticity == "constant"
         else "e = e_eff(T) of the scene's contact laws")
    print(f"steady state ({state.z.size} cells, bottom = {model.bottom}, {e})")
    print(f"  z_CM                {1e3 * state.z_cm:10.3f} mm")
    print(f"  density maximum at  {1e3 * state.z_density_max:10.3f} mm   (max phi = {state.phi.max():.3f})")
    print(f"  Leidenfrost         {'yes' if state.is_leidenfrost else 'no':>10}   "
          f"(n_max / n_plate = {state.diagnostics['density_inversion_ratio']:.3g})")
    print(f"  T at the plate      {state.T_plate:10.4g} J   = {state.T_plate / mgd:.1f} m g d")
    print(f"  coldest T           {state.T.min() / mgd:10.3f} m g d")
    print(f"  energy in           {state.heat_flux_plate:10.4g} W/m^2 (side walls take "
          f"{100 * state.diagnostics['side_wall_share']:.0f}%)")
    if args.plot:
        print(f"  plot                {args.plot}")
    return 0


def _plot(state, path: str) -> None:
    from lfo.figures import pyplot, save_figure

    plt = pyplot()
    sc = state.operator.scene
    mgd = sc.mass * sc.driving.gravity * sc.grains.diameter
    fig, (ax1, ax2) = plt.subplots(1, 2, sharey=True, figsize=(8, 5))
    z_mm = 1e3 * state.z
    ax1.plot(state.phi, z_mm)
    ax1.axhline(1e3 * state.z_cm, ls="--", lw=0.8, color="k", label="z_CM")
    ax1.set_xlabel("packing fraction φ")
    ax1.set_ylabel("z (mm)")
    ax1.legend()
    ax2.semilogx(state.T / mgd, z_mm)
    ax2.set_xlabel("T / (m g d)")
    top = min(1e3 * sc.container.height, 4e3 * state.z_density_max + 20.0)
    ax1.set_ylim(0.0, top)
    fig.suptitle("continuum steady state" + (" (Leidenfrost)" if state.is_leidenfrost else ""))
    fig.tight_layout()
    save_figure(fig, path)
