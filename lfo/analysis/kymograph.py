"""Kymographs of a continuum run: n(z, t), u(z, t), T(z, t) as py-pde draws them.

A continuum run file (:mod:`hydro.simulate`) holds snapshots of the number density ``n``
(m⁻³, cell centres ``stats/z_cells``), the velocity ``u`` (m/s, faces ``stats/z_faces``, walls
included) and the granular temperature ``T`` (J, cell centres), on a grid that is usually
stretched (fine at the plate). py-pde's fields live on uniform Cartesian grids, so each
snapshot is interpolated linearly onto a uniform grid of as many cells over the same column
(:func:`uniform_fields`; the figure's title says so when the run's grid is not uniform), put
into a :class:`pde.MemoryStorage` (``from_fields``) of :class:`pde.FieldCollection` and drawn by
:func:`pde.plot_kymographs`. Heights are those of the run's frame: above the plate for a
time-resolved (plate-frame) run, above the plate's mean position otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo.core.errors import RunFileError
from lfo.core.runfile import RunFile

#: (snapshot field, label) of the three kymographs.
FIELDS = (("n", "n (1/m³)"), ("u", "u (m/s)"), ("T", "T (J)"))


@dataclass
class UniformFields:
    """Snapshots on a uniform grid: ``t`` (s, k), ``z`` (m, cells), ``fields[name]`` (k, cells)."""

    t: np.ndarray
    z: np.ndarray
    bounds: tuple[float, float]
    fields: dict[str, np.ndarray]
    interpolated: bool        # the run's grid was not uniform
    cells: int


def uniform_fields(run_path) -> UniformFields:
    """The run's n, u, T snapshots linearly interpolated onto a uniform grid of as many cells."""
    with RunFile(run_path) as rf:
        if rf.route != "hydro":
            raise RunFileError(f"{str(run_path)!r} is a {rf.route!r} run; kymographs need a continuum run "
                               "(lfo hydro run)")
        t = rf.snapshot_times
        if len(t) < 2:
            raise RunFileError(f"{str(run_path)!r} holds {len(t)} snapshot(s); a kymograph needs at least two")
        z_cells, z_faces = np.asarray(rf.stats["z_cells"]), np.asarray(rf.stats["z_faces"])
        raw = {name: rf.snapshot(name) for name, _ in FIELDS}
    cells = len(z_cells)
    lo, hi = float(z_faces[0]), float(z_faces[-1])
    z = lo + (np.arange(cells) + 0.5) * (hi - lo) / cells
    widths = np.diff(z_faces)
    interpolated = not np.allclose(widths, widths.mean(), rtol=1e-9)
    where = {"n": z_cells, "u": z_faces, "T": z_cells}
    fields = {name: np.array([np.interp(z, where[name], snap) for snap in raw[name]]) for name, _ in FIELDS}
    return UniformFields(np.asarray(t), z, (lo, hi), fields, interpolated, cells)


def plot_kymographs(run_path, out) -> None:
    """Draw the kymographs of n, u and T of the continuum run ``run_path`` into ``out`` (png, pdf, ...)."""
    import pde

    from lfo.analysis.plotting import pyplot, save_figure

    plt = pyplot()
    data = uniform_fields(run_path)
    grid = pde.CartesianGrid([data.bounds], data.cells)
    snapshots = [pde.FieldCollection([pde.ScalarField(grid, data.fields[name][k], label=label)
                                      for name, label in FIELDS]) for k in range(len(data.t))]
    storage = pde.MemoryStorage.from_fields(times=data.t.tolist(), fields=snapshots)
    fig = plt.figure(figsize=(13, 4.5), layout="constrained")
    title = f"{run_path}: height z (m) against time t (s)"
    if data.interpolated:
        title += f" (its stretched grid interpolated to {data.cells} uniform cells)"
    for ref in pde.plot_kymographs(storage, fig=fig, transpose=True, title=title, action="none"):
        ref.ax.set_xlabel("t (s)")
        ref.ax.set_ylabel("z (m)")
    save_figure(fig, out)
