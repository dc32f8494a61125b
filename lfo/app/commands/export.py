"""``lfo export RUN.h5 --xyz OUT.xyz [--unit m|mm] [--every K] [--species X]``.

A particle run's snapshots as an extended-XYZ trajectory for OVITO, VMD or ase
(:mod:`lfo.app.extxyz`: Lattice, Origin, pbc, species, positions, velocities, radius, Time).
"""

from __future__ import annotations

from lfo.core.errors import UserError


def register(subparsers) -> None:
    parser = subparsers.add_parser("export", help="a particle run's snapshots as extended XYZ (OVITO, VMD, ase)",
                                   description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("run", metavar="RUN.h5", help="particle run file with snapshots (lfo particles --snapshots K)")
    parser.add_argument("--xyz", metavar="OUT.xyz", help="extended-XYZ file to write")
    parser.add_argument("--unit", default="m", choices=("m", "mm"),
                        help="length unit of positions, radii and velocities (default m)")
    parser.add_argument("--every", type=int, default=1, metavar="K", help="every K-th snapshot (default 1: all)")
    parser.add_argument("--species", default="X", help="species name of the grains (default X: no element)")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.app.extxyz import export_xyz

    if args.xyz is None:
        raise UserError("say what to export: --xyz OUT.xyz")
    path, count = export_xyz(args.run, args.xyz, unit=args.unit, species=args.species, every=args.every)
    print(f"wrote {path}: {count} frames")
    return 0
