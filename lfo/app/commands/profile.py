"""``lfo profile RUN.h5 [--json] [--plot OUT.png]``: what a particle run measured, time-averaged.

The plate's energy flux, the dissipation at the side walls, the lid and in pair collisions,
the shares of the weight carried by the plate, the side walls and the lid, and the energy
and momentum balance residuals (particles.fluxes); with snapshots (``lfo particles
--snapshots K``) also the height profiles phi(z), T(z) (particles.profiles). The scene's
run.transient is left out unless ``--transient`` says otherwise. A run file that carries a
time-averaged image density profile (``stats/profile_z``, ``stats/profile_density``: the
camera route, lfo.camera.profile) gives that profile's maximum, z_CM and density inversion.
"""

from __future__ import annotations

from lfo.app.commands.common import print_json
from lfo.core.errors import RunFileError


def register(subparsers) -> None:
    parser = subparsers.add_parser("profile", help="time-averaged profiles and wall fluxes of a particle run",
                                   description=__doc__)
    parser.add_argument("run", metavar="RUN.h5", help="particle run file (snapshots for the profiles)")
    parser.add_argument("--json", action="store_true", help="print the profiles, fluxes and summary as JSON")
    parser.add_argument("--plot", metavar="OUT.png", help="draw phi(z) and T(z) (needs snapshots)")
    parser.add_argument("--transient", type=float, metavar="S", help="seconds left out (default: the scene's)")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.core.runfile import RunFile
    from particles.fluxes import run_fluxes
    from particles.profiles import run_profiles

    with RunFile(args.run) as rf:
        has_snapshots = rf.snapshot_times.size > 0
        image = _image_profile(rf)
    if image is not None:
        return _report_image_profile(image, args)
    if args.plot and not has_snapshots:
        raise RunFileError(f"{args.run!r} holds no snapshots to plot; run `lfo particles` with --snapshots K")
    prof = run_profiles(args.run, transient=args.transient) if has_snapshots else None
    try:
        fluxes = run_fluxes(args.run, transient=args.transient)
    except RunFileError:
        if prof is None:
            raise
        fluxes = None     # an older run file: the profiles alone
    if args.json:
        out = {"fluxes": None if fluxes is None else fluxes.summary()}
        if prof is not None:
            out.update(summary=prof.summary(), z=prof.z, phi=prof.phi, T=prof.temperature,
                       T_z=prof.temperature_z, T_xy=prof.temperature_xy, T_total=prof.temperature_total)
        print_json(out)
    else:
        if fluxes is None:
            print("no plate and wall fluxes: the run file predates them (rerun `lfo particles` for them)")
        else:
            _print_fluxes(fluxes.summary())
        if prof is None:
            print("no snapshots: run `lfo particles` with --snapshots K for the profiles phi(z), T(z)")
        else:
            _print_profiles(prof.summary())
    if args.plot:
        _plot(prof, args.plot)
    return 0


def _image_profile(rf):
    """The run's time-averaged image density profile as particles.profiles.Profiles (no T), or None."""
    import numpy as np

    from particles.profiles import Profiles

    stats = rf.stats
    if "profile_density" not in stats:
        return None
    z, density = stats["profile_z"], stats["profile_density"]
    order = np.argsort(z)
    z, density = z[order], np.nan_to_num(density[order])
    nan = np.full_like(z, np.nan)
    scene = rf.scene
    top = float(stats["plate_amplitude"]) if "plate_amplitude" in stats else scene.driving.amplitude
    return Profiles(z=z, phi=density, temperature=nan, temperature_z=nan, temperature_xy=nan,
                    temperature_total=nan, snapshots=rf.snapshot_times.size, transient_s=0.0,
                    plate_top=top, diameter=scene.grains.diameter,
                    mgd=scene.mass * scene.driving.gravity * scene.grains.diameter)


def _report_image_profile(prof, args) -> int:
    s = {"frames": prof.snapshots, "density_max": prof.phi_max, "z_density_max": prof.z_density_max,
         "density_gas": prof.phi_gas, "z_cm": prof.z_cm, "is_leidenfrost": prof.is_leidenfrost}
    if args.json:
        print_json({"summary": s, "z": prof.z, "density": prof.phi})
    else:
        print(f"image density profile (grain fraction of each row) over {s['frames']} frames")
        print(f"  density maximum  {s['density_max']:.3f} at z = {s['z_density_max'] * 1e3:.2f} mm above the "
              "plate's mean position")
        print(f"  lowest density between the plate and the maximum = {s['density_gas']:.3f}; "
              f"z_CM of the profile = {s['z_cm'] * 1e3:.2f} mm")
        print(f"  density inversion (Leidenfrost state): {'yes' if s['is_leidenfrost'] else 'no'}")
    if args.plot:
        from lfo.analysis.plotting import pyplot, save_figure

        fig, ax = pyplot().subplots(figsize=(4, 5))
        ax.plot(prof.phi, prof.z * 1e3)
        ax.set_xlabel("grain fraction of the row")
        ax.set_ylabel("height above the plate's mean position (mm)")
        fig.tight_layout()
        save_figure(fig, args.plot)
    return 0


def _print_fluxes(f: dict) -> None:
    print(f"{f['duration_s']:g} s after {f['transient_s']:g} s")
    print(f"  plate energy input   {f['plate_power']:.4g} W = {f['plate_power_per_area']:.4g} W/m^2 of plate")
    print(f"  dissipated           side walls {f['wall_power']:.4g} W "
          f"({f['wall_power_per_perimeter']:.4g} W per m of perimeter), pairs {f['pair_power']:.4g} W, "
          f"lid {f['lid_power']:.4g} W; side walls' share {f['side_wall_share_of_dissipation']:.3f}")
    print(f"  weight N m g carried by the plate {f['plate_weight_share']:.4f}, the side walls "
          f"{f['wall_weight_share']:.4f}, the lid {f['lid_weight_share']:.4f}")
    print(f"  balance residuals    energy {f['energy_residual']:.2e}, momentum {f['momentum_residual']:.2e}")


def _print_profiles(s: dict) -> None:
    print(f"{s['snapshots']} snapshots after {s['transient_s']:g} s")
    print(f"  density maximum  phi = {s['phi_max']:.3f} at z = {s['z_density_max'] * 1e3:.2f} mm "
          "above the plate's mean position")
    print(f"  lowest phi between the plate and the maximum = {s['phi_gas']:.3f}; "
          f"z_CM of the profile = {s['z_cm'] * 1e3:.2f} mm")
    print(f"  density inversion (Leidenfrost state): {'yes' if s['is_leidenfrost'] else 'no'}")
    print(f"  at the maximum: T = {s['T_at_max_over_mgd']:.3g} m g d, anisotropy T_z / T_xy = "
          f"{s['anisotropy_at_max']:.3f}")


def _plot(prof, path) -> None:
    from lfo.analysis.plotting import pyplot, save_figure

    plt = pyplot()
    fig, (ax_phi, ax_t) = plt.subplots(1, 2, figsize=(8, 5), sharey=True)
    ax_phi.plot(prof.phi, prof.z * 1e3)
    ax_phi.set_xlabel("packing fraction φ")
    ax_phi.set_ylabel("height above the plate's mean position (mm)")
    ax_t.semilogx(prof.temperature, prof.z * 1e3, color="C0", label="T (local)")
    ax_t.semilogx(prof.temperature_z, prof.z * 1e3, color="C1", lw=0.8, ls="--", label="T_z")
    ax_t.semilogx(prof.temperature_xy, prof.z * 1e3, color="C2", lw=0.8, ls="--", label="T_xy")
    ax_t.semilogx(prof.temperature_total, prof.z * 1e3, color="0.5", lw=0.8, ls=":",
                  label="T_total (incl. coherent motion)")
    ax_t.set_xlabel("granular temperature (J)")
    ax_t.legend(fontsize=8)
    for ax in (ax_phi, ax_t):
        ax.axhline(prof.z_density_max * 1e3, color="0.6", lw=0.8, ls="--")
    fig.suptitle(f"time-averaged profiles, {prof.snapshots} snapshots")
    fig.tight_layout()
    save_figure(fig, path)
