"""``lfo hydro``: the 1-D continuum model.

    lfo hydro steady [SCENE] [--json] [--plot OUT.png] [CONTINUUM MODEL OPTIONS]

prints the state of the scene's continuum (its ``[continuum]`` table, lfo.app.continuum; default the
moving plate with the full closures, whose state is periodic: z_CM is its period mean, the profiles
those at drive phase 0): z_CM, the height of the density maximum (lfo.analysis.density_maximum), whether the
column is a density inversion (Leidenfrost state), the packing fraction's maximum and, for a fixed
plate, the temperature at the plate (J and in units of m g d). ``--plot`` draws φ(z) and T(z). ``lfo hydro run`` (time-dependent) comes from
:mod:`lfo.app.commands.hydro_run` when that module is present.
"""

from __future__ import annotations

import argparse
import importlib

from lfo.app.commands.common import add_model_arguments, add_scene_argument, load_scene, print_json, scene_with_model_arguments


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("hydro", help="1-D continuum model: steady state, time-dependent runs",
                                   description="The 1-D (vertical) granular hydrodynamics of the column.")
    hydro_subparsers = parser.add_subparsers(dest="hydro_command", metavar="HYDRO_COMMAND")
    parser.set_defaults(func=lambda args: _missing_subcommand(parser))
    _register_steady(hydro_subparsers)
    try:
        run_module = importlib.import_module("lfo.app.commands.hydro_run")
    except ModuleNotFoundError as exc:
        if exc.name != "lfo.app.commands.hydro_run":
            raise
    else:
        run_module.register_run(hydro_subparsers)
    return parser


def _missing_subcommand(parser) -> int:
    parser.print_help()
    return 2


def _register_steady(hydro_subparsers) -> None:
    steady = hydro_subparsers.add_parser(
        "steady", help="the continuum's steady (fixed plate) or periodic (moving plate, default) state",
        description="Solve the state of the scene's continuum model: the steady state (u = 0) by Newton with "
                    "continuation in the inelasticity for a fixed plate, the periodic state of the plate frame "
                    "for the moving plate (the default model).")
    add_scene_argument(steady)
    steady.add_argument("--json", action="store_true", help="print the result as JSON (with the profiles)")
    steady.add_argument("--plot", metavar="OUT.png", help="plot phi(z) and T(z) to OUT.png")
    add_model_arguments(steady)
    steady.set_defaults(func=_steady)


def _steady(args) -> int:
    from lfo.app.continuum import describe, scene_continuum

    scene, model, cells = scene_with_model_arguments(load_scene(args.scene, args.set), args)
    sol = scene_continuum(scene, model, cells=cells, lfo=False)
    steady_state = sol.steady
    if args.plot:
        _plot(sol, args.plot)
    dmax = sol.density_maximum
    if args.json:
        extras = {**sol.summary(), "model": describe(scene), "profiles": {"z": sol.z, "phi": sol.phi, "T": sol.T}}
        print_json({"lfo": {**_z_only(sol.z_cm_mean_m)}, "steady": extras})
        return 0
    mgd = scene.mass * scene.driving.gravity * scene.grains.diameter
    kind = "periodic state (period mean; profiles at phase 0)" if sol.moving_plate else "steady state"
    print(f"{kind}: {describe(scene)}; {'; '.join(sol.notes)}")
    print(f"  z_CM                {1e3 * sol.z_cm_mean_m:10.3f} mm")
    print(f"  density maximum at  {1e3 * dmax.z:10.3f} mm   (centroid of the top decile; max phi = {sol.phi_max:.3f})")
    print(f"  Leidenfrost         {'yes' if sol.is_leidenfrost else 'no':>10}")
    if steady_state is not None:
        print(f"  T at the plate      {steady_state.T_plate:10.4g} J   = {steady_state.T_plate / mgd:.1f} m g d")
        print(f"  energy in           {steady_state.heat_flux_plate:10.4g} W/m^2 (side walls take "
              f"{100 * steady_state.diagnostics['side_wall_share']:.0f}%)")
    print(f"  coldest T           {sol.T.min() / mgd:10.3f} m g d")
    if args.plot:
        print(f"  plot                {args.plot}")
    return 0


def _z_only(z_cm: float) -> dict:
    """The common LFO record of a state without its LFO (lfo.core.result.lfo_record)."""
    from lfo.core.result import lfo_record

    out = lfo_record(None, z_cm)
    out["reason"] = "a state, not an LFO: see lfo eigen"
    return out


def _plot(state, path: str) -> None:
    """φ(z), T(z) of a :class:`lfo.app.continuum.ContinuumSolution`."""
    from lfo.analysis.plotting import pyplot, save_figure

    plt = pyplot()
    sc = state.scene
    mgd = sc.mass * sc.driving.gravity * sc.grains.diameter
    fig, (ax1, ax2) = plt.subplots(1, 2, sharey=True, figsize=(8, 5))
    z_mm = 1e3 * state.z
    ax1.plot(state.phi, z_mm)
    ax1.axhline(1e3 * state.z_cm_mean_m, ls="--", lw=0.8, color="k", label="z_CM")
    ax1.set_xlabel("packing fraction φ")
    ax1.set_ylabel("z (mm)")
    ax1.legend()
    ax2.semilogx(state.T / mgd, z_mm)
    ax2.set_xlabel("T / (m g d)")
    top = min(1e3 * sc.container.height, 4e3 * state.z_density_max_m + 20.0)
    ax1.set_ylim(0.0, top)
    fig.suptitle(("continuum periodic state, phase 0" if state.moving_plate else "continuum steady state")
                 + (" (Leidenfrost)" if state.is_leidenfrost else ""))
    fig.tight_layout()
    save_figure(fig, path)
