"""The column a time-dependent continuum run integrates: where it is cut, and its grid (SI).

Shared by :mod:`hydro.simulate` and :mod:`hydro.plate_frame`.
"""

from __future__ import annotations

from hydro.grid import Grid
from lfo.core.errors import SceneError

DEFAULT_CELLS = 100
GRID_STRETCH = 20.0
"""Top/bottom cell size ratio of a run's stretched grid."""


def continuum_scene(scene, column_height: float = 0.0):
    """The scene the continuum integrates: ``scene`` with its container cut at ``column_height`` (m; 0: not cut).

    Cutting the column is a modelling choice for speed: over a lifted plug the density falls by
    tens of decades; a reflecting top in that near-vacuum leaves the dynamics unchanged while the
    cells above it cost time (on the default scene the LFO mode barely moves when the column is cut
    at 30 mm: docs/measurements.md §2.2).
    """
    if column_height <= 0.0 or column_height == scene.container.height:
        return scene
    if column_height > scene.container.height:
        raise SceneError(f"column_height = {column_height!r} m is not allowed; use <= container.height = "
                         f"{scene.container.height!r} m")
    return scene.with_values({"container.height": column_height})


def run_grid(scene, cells: int = DEFAULT_CELLS, stretch: float = GRID_STRETCH, column_height: float = 0.0) -> Grid:
    """The stretched grid of a run (on the cut column if ``column_height`` > 0)."""
    return Grid.stretched(continuum_scene(scene, column_height).container.height, cells, stretch)
