"""The 1-D finite-volume grid on 0 ≤ z ≤ H (m): cells, faces, spacings.

Cells i = 0 … N−1 lie between faces i and i+1; face 0 is the plate (z = 0) and face N the
top wall (z = H). A grid is the image of a uniform grid in ξ ∈ [0, 1] under a smooth
map z(ξ), so refining it (more cells, same map) converges at the order of the scheme:

- :meth:`Grid.uniform` — z = H ξ;
- :meth:`Grid.stretched` — z = H (e^{βξ} − 1)/(e^β − 1): cells grow geometrically upward,
  the top cell is ≈ ``ratio`` times the bottom one (β = ln ratio). Fine cells at the plate,
  where the hot gas has its steep gradients, coarse ones in the near-vacuum under the lid.

:meth:`Grid.plug` is fine and uniform up to a given height and grows geometrically above it
(the plug's sharp upper edge of the frictional models needs uniform cells of ≈ d/80 there).

:meth:`Grid.equidistributed` places the faces so that every cell holds the same share of
∫ ρ dz for a given cell density ρ(z) > 0 (a solution-adapted grid, de Boor's equidistribution).

Arrays (all float64, SI):
``faces`` (N+1), ``centres`` (N, midpoints of the faces), ``widths`` (N, Δz_i),
``spacings`` (N−1, z_c[k] − z_c[k−1] for interior face k = 1 … N−1) and
``weights`` (N−1, linear-interpolation weight w_k of cell k−1 at interior face k:
f_face = w_k f[k−1] + (1 − w_k) f[k]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from lfo.core.errors import SceneError

MIN_CELLS = 8
PLUG_TOP_CELLS = 200
"""Cells of :meth:`Grid.plug` above its fine part."""
PLUG_FINE_CELLS = 3000
"""Fine cells of :func:`plug_grid` that the frictional models' plug edge needs (≈ d/80 on the default scene)."""
PLUG_PACKED_HEIGHTS = 3.0
""":func:`plug_grid`'s fine part reaches this many packed heights (the grains at φ = 1/2)."""


@dataclass(frozen=True)
class Grid:
    """A 1-D grid given by its face positions (m), strictly increasing from 0 to H."""

    faces: np.ndarray
    centres: np.ndarray = field(init=False, repr=False)
    widths: np.ndarray = field(init=False, repr=False)
    spacings: np.ndarray = field(init=False, repr=False)
    weights: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        faces = np.ascontiguousarray(self.faces, dtype=np.float64)
        if faces.ndim != 1 or faces.size < MIN_CELLS + 1:
            raise SceneError(f"grid with {faces.size - 1} cells is not allowed; use at least {MIN_CELLS} cells")
        if faces[0] != 0.0 or np.any(np.diff(faces) <= 0.0):
            raise SceneError("grid faces must start at z = 0 and increase strictly")
        centres = 0.5 * (faces[1:] + faces[:-1])
        spacings = np.diff(centres)
        weights = (centres[1:] - faces[1:-1]) / spacings
        for name, value in (("faces", faces), ("centres", centres), ("widths", np.diff(faces)),
                            ("spacings", spacings), ("weights", weights)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @classmethod
    def uniform(cls, height: float, cells: int) -> Grid:
        """N = ``cells`` equal cells on [0, ``height``] (m)."""
        return cls(np.linspace(0.0, height, _cell_count(cells) + 1))

    @classmethod
    def stretched(cls, height: float, cells: int, ratio: float) -> Grid:
        """Geometrically growing cells, z = H (e^{βξ} − 1)/(e^β − 1), β = ln ``ratio`` (top/bottom size)."""
        if not ratio >= 1.0:
            raise SceneError(f"grid stretching ratio = {ratio!r} is not allowed; use >= 1")
        if ratio == 1.0:
            return cls.uniform(height, cells)
        xi = np.linspace(0.0, 1.0, _cell_count(cells) + 1)
        beta = np.log(ratio)
        faces = height * np.expm1(beta * xi) / np.expm1(beta)
        faces[0], faces[-1] = 0.0, height
        return cls(faces)

    @classmethod
    def plug(cls, height: float, fine_top: float, fine_cells: int, top_cells: int = PLUG_TOP_CELLS) -> Grid:
        """``fine_cells`` equal cells on [0, ``fine_top``] (m), then ``top_cells`` cells growing
        geometrically from the fine width up to ``height``."""
        if not 0.0 < fine_top < height:
            raise SceneError(f"plug grid: fine_top = {fine_top!r} m is not allowed; use 0 < fine_top < height = {height!r} m")
        h = fine_top / _cell_count(fine_cells)
        if h * top_cells >= height - fine_top:
            raise SceneError(f"plug grid: {top_cells} cells of at least {h:.3g} m do not fit above fine_top = "
                             f"{fine_top!r} m; use fewer fine cells or a lower fine_top")
        ratio = brentq(lambda q: h * (q ** top_cells - 1.0) / (q - 1.0) - (height - fine_top), 1.0 + 1e-12, 2.0)
        top = fine_top + h * np.cumsum(ratio ** np.arange(_cell_count(top_cells)))
        top[-1] = height
        return cls(np.concatenate([np.linspace(0.0, fine_top, fine_cells + 1), top]))

    @classmethod
    def equidistributed(cls, cells: int, reference: Grid, density: np.ndarray) -> Grid:
        """``cells`` cells on ``reference``'s interval, each holding an equal share of ∫ ρ dz.

        ``density``: ρ > 0 (cells per m, any normalisation) on ``reference``'s cells, piecewise
        constant; faces are found by linear interpolation of the cumulative ∫ ρ dz.
        """
        density = np.asarray(density, dtype=np.float64)
        if density.shape != reference.widths.shape or not np.all(density > 0.0) or not np.all(np.isfinite(density)):
            raise SceneError("grid density must be finite and > 0 on every cell of the reference grid")
        cumulative = np.concatenate([[0.0], np.cumsum(density * reference.widths)])
        faces = np.interp(np.linspace(0.0, cumulative[-1], _cell_count(cells) + 1), cumulative, reference.faces)
        faces[0], faces[-1] = 0.0, reference.height
        return cls(faces)

    @property
    def cells(self) -> int:
        """Number of cells N."""
        return self.centres.size

    @property
    def height(self) -> float:
        """H, the position of the top face (m)."""
        return float(self.faces[-1])

    def to_faces(self, f_cells: np.ndarray) -> np.ndarray:
        """Cell values at the interior faces 1 … N−1: w_k f[k−1] + (1 − w_k) f[k] (the operator's interpolation)."""
        return self.weights * f_cells[:-1] + (1.0 - self.weights) * f_cells[1:]

    def integrate(self, f_cells: np.ndarray) -> float:
        """∫₀^H f dz of a cell-centred field (midpoint rule, exact for the FV cell averages)."""
        return float(np.dot(f_cells, self.widths))


def _cell_count(cells) -> int:
    if int(cells) != cells or cells < MIN_CELLS:
        raise SceneError(f"cells = {cells!r} is not allowed; use an integer >= {MIN_CELLS}")
    return int(cells)


def plug_grid(scene, fine_cells: int) -> Grid:
    """:meth:`Grid.plug` for ``scene``: ``fine_cells`` equal cells up to ``PLUG_PACKED_HEIGHTS`` times
    the height of the grains packed at φ = 1/2 (N π d³/6 / (A/2) = π F d / 3; 37.7 mm for the
    default scene), or half the container if that is lower."""
    packed = math.pi * scene.layers * scene.grains.diameter / 3.0
    return Grid.plug(scene.container.height, min(PLUG_PACKED_HEIGHTS * packed, 0.5 * scene.container.height),
                     fine_cells)
