"""A particle run's snapshots as extended XYZ, the trajectory format OVITO, VMD and ase read.

One frame per snapshot, written by ase's extended-XYZ writer (``ase.io.extxyz``). Each
frame's comment line carries ``Lattice`` (the container: width_x, width_y, and the height
from the plate's lowest position -a0 to the lid), ``Origin`` (0, 0, -a0), ``pbc`` (the
container's periodic directions), ``Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1``,
``Time`` (s), ``plate_z`` (the plate's height a0 sin(omega0 t) at that time) and
``length_unit``. Lengths are in metres (``unit="m"``, SI) or millimetres (``unit="mm"``,
which suits VMD's Ångström-sized defaults better); velocities in that unit per second.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from lfo.core.errors import RunFileError, UserError
from lfo.core.runfile import RunFile

#: Length units of the export and their size in m.
UNITS = {"m": 1.0, "mm": 1e-3}
COLUMNS = ["symbols", "positions", "velo", "radius"]


def periodic_directions(container) -> list[bool]:
    """pbc of the container: a periodic box in x, y, z; a column in x, y if its sides are periodic."""
    if container.kind == "periodic-box":
        return [True, True, True]
    side = container.lateral == "periodic"
    return [side, side, False]


def frames(run_path, unit: str = "m", species: str = "X", every: int = 1):
    """ase Atoms, one per ``every``-th snapshot of the particle run ``run_path`` (a generator)."""
    from ase import Atoms

    if unit not in UNITS:
        raise UserError(f"unit {unit!r} is not allowed; use one of {', '.join(UNITS)}")
    if every < 1:
        raise UserError(f"--every {every} is not allowed; use an integer >= 1")
    scale = 1.0 / UNITS[unit]
    with RunFile(run_path) as rf:
        if rf.route != "particles":
            raise RunFileError(f"{str(run_path)!r} is a {rf.route!r} run; only particle runs have particle snapshots")
        times = rf.snapshot_times
        if len(times) == 0:
            raise RunFileError(f"{str(run_path)!r} holds no snapshots; simulate with --snapshots K")
        scene = rf.scene
        positions, velocities = rf.snapshot("positions"), rf.snapshot("velocities")
    c, a0, omega0 = scene.container, scene.driving.amplitude, scene.omega0
    bottom = -a0 if c.kind == "column" else 0.0
    cell = scale * np.diag([c.width_x, c.width_y, c.height - bottom])
    radius = np.full(scene.n_particles, scale * scene.radius)
    pbc = periodic_directions(c)
    for k in range(0, len(times), every):
        atoms = Atoms([species] * scene.n_particles, positions=scale * positions[k], cell=cell, pbc=pbc)
        atoms.new_array("velo", scale * velocities[k])
        atoms.new_array("radius", radius)
        atoms.info.update(Time=float(times[k]), Origin=np.array([0.0, 0.0, scale * bottom]),
                          plate_z=scale * a0 * math.sin(omega0 * times[k]) if c.kind == "column" else 0.0,
                          length_unit=unit)
        yield atoms


def export_xyz(run_path, out, unit: str = "m", species: str = "X", every: int = 1) -> tuple[Path, int]:
    """Write the snapshots of ``run_path`` to ``out`` (extended XYZ); (path, frames written).

    Written to ``out.part`` and renamed when complete: an error leaves nothing behind.
    """
    from ase.data import chemical_symbols
    from ase.io.extxyz import write_extxyz

    if species not in chemical_symbols:
        raise UserError(f"--species {species!r} is not a chemical symbol (ase.data.chemical_symbols); "
                        "use e.g. X (no element) or Fe")
    out = Path(out)
    part = out.with_name(out.name + ".part")
    count = 0

    def counted(images):
        nonlocal count
        for atoms in images:
            count += 1
            yield atoms

    try:
        with open(part, "w", encoding="ascii") as handle:
            write_extxyz(handle, counted(frames(run_path, unit, species, every)), columns=COLUMNS,
                         write_results=False)
    except OSError as exc:
        part.unlink(missing_ok=True)
        raise UserError(f"cannot write {str(out)!r}: {exc.strerror or exc}") from None
    except BaseException:
        part.unlink(missing_ok=True)
        raise
    os.replace(part, out)
    return out, count
