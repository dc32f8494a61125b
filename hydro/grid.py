"""The 1-D finite-volume grid on 0 ≤ z ≤ H (m): cells, faces, spacings.

Cells i = 0 … N−1 lie between faces i and i+1; face 0 is the plate (z = 0) and face N the
top wall (z = H). A grid is the image of a uniform grid in ξ ∈ [0, 1] under a smooth
map z(ξ), so refining it (more cells, same map) converges at the order of the scheme:

- :meth:`Grid.uniform` — z = H ξ;
- :meth:`Grid.stretched` — z = H (e^{βξ} − 1)/(e^β − 1): cells grow geometrically upward,
  the top cell is ≈ ``ratio`` times the bottom one (β = ln ratio). Fine cells at the plate,
  where the hot gas has its steep gradients, coarse ones in the near-vacuum under the lid.

:meth:`Grid.equidistributed` places the faces so that every cell holds the same share of
∫ ρ dz for a given cell density ρ(z) > 0 (a solution-adapted grid, de Boor's equidistribution).

Arrays (all float64, SI):
``faces`` (N+1), ``centres`` (N, midpoints of the faces), ``widths`` (N, Δz_i),
``spacings`` (N−1, z_c[k] − z_c[k−1] for interior face k = 1 … N−1) and
``weights`` (N−1, linear-interpolation weight w_k of cell k−1 at interior face k:
f_face = w_k f[k−1] + (1 − w_k) f[k]).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfo.errors import SceneError

MIN_CELLS = 8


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

    def integrate(self, f_cells: np.ndarray) -> float:
        """∫₀^H f dz of a cell-centred field (midpoint rule, exact for the FV cell averages)."""
        return float(np.dot(f_cells, self.widths))


def _cell_count(cells) -> int:
    if int(cells) != cells or cells < MIN_CELLS:
        raise SceneError(f"cells = {cells!r} is not allowed; use an integer >= {MIN_CELLS}")
    return int(cells)
