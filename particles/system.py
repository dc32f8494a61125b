"""The engine's view of a scene: geometry, cell grid, flags and contact rows as flat arrays.

A :class:`System` is what the jitted event loop needs from a :class:`lfo.core.scene.Scene`, in
SI units: two small arrays (``fp`` floats, ``ip`` integers, addressed by the constants
below), the particle–particle and particle–wall contact rows of
:mod:`particles.contact_rules`, and the particle count. Flags in ``ip`` decide which event
sources and collision rules the loop runs, so that a scene compiles in only the sources and rules
it needs: without friction no angular velocity is read or written, without a lid
no lid event is predicted, a periodic direction has no walls.

Geometry (docs/interfaces.md, lfo/core/scene.py): a column has side walls at x = 0, width_x and
y = 0, width_y (or is periodic there), the plate at z0(t) = a0 sin(omega0 t) and an optional
lid at z = height; a periodic box is periodic in x, y, z with periods width_x, width_y,
height and has no gravity.

Neighbour lists (Donev, Torquato & Stillinger, J. Comput. Phys. 202, 737 (2005)): each
grain stays within skin / 2 of its list centre, so two grains in contact have centres closer
than d + skin (:mod:`particles.neighbours`). Cell grid: ``nc`` cells per direction, each at
least d + skin wide, so that two list centres in range are always in the same or in
adjacent cells. In a column the z cells start at the plate's lowest position
z = -a0; the lowest cell reaches down and the highest cell up without bound, so a grain
thrown above the column top stays in the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo.core.errors import SceneError
from particles import contact_rules as cr

# ---- indices into fp (float64)
F_LX, F_LY, F_LZ = 0, 1, 2          # box periods / column widths and lid height (m)
F_G = 3                            # gravity g (m/s^2), acting along -z
F_A0 = 4                           # plate amplitude a0 (m)
F_OMEGA0 = 5                       # plate angular frequency omega0 (rad/s)
F_DIAM = 6                         # grain diameter d (m)
F_RADIUS = 7                       # R = d/2 (m)
F_CURV = 8                         # bound g + a0 omega0^2 on |f''| of the plate gap f(t) (m/s^2)
F_Z0 = 9                           # z of the lower edge of cell row 0 (m)
F_CSX, F_CSY, F_CSZ = 10, 11, 12   # cell sizes (m)
F_TC_PP = 13                       # TC time of particle-particle contacts (s)
F_TC_PW = 14                       # TC time of particle-wall/plate contacts (s)
F_PLATE_TOL = 15                   # plate gap accepted as contact (m)
F_COLLAPSE_DT = 16                 # inter-collision time counted as "collapsing" (s)
F_SKIN = 17                        # neighbour-list skin (m): lists reach d + skin
N_FP = 18

# ---- indices into ip (int64)
I_N = 0
I_PERIODIC_X, I_PERIODIC_Y, I_PERIODIC_Z = 1, 2, 3
I_NCX, I_NCY, I_NCZ = 4, 5, 6
I_PLATE = 7                        # 1: bottom plate (column)
I_LID = 8                          # 1: lid at z = F_LZ
I_FRICTION = 9                     # 1: some contact law has mu > 0 (rotation tracked)
I_COLLAPSE_STREAK = 10             # consecutive collapsing collisions that stop the run
I_PLATE_MAXIT = 11                 # iteration cap of the plate root finder
N_IP = 12

#: Plate contact accepted when the gap is below this fraction of d.
PLATE_TOL_REL = 1e-11
#: A collision closer than this fraction of d / v_ref after the previous one "collapses".
COLLAPSE_DT_REL = 1e-9
COLLAPSE_STREAK = 2000
PLATE_MAXIT = 64
#: Neighbour-list skin in diameters (docs/measurements.md §1.2; benchmarks/particles_engine_log.md).
SKIN_REL = 0.6


def cells_along(length: float, width: float) -> int:
    """Number of cells of at least ``width`` (1 - 1e-12) across ``length`` (m).

    The relative slack of 1e-12 lets a length of exactly k widths hold k cells instead of
    k - 1; two list centres in range can then lie two cells apart only if their line is
    within ~1e-6 rad of an axis while they straddle a cell boundary to ~1e-12 of a width,
    which does not happen in practice.
    """
    return max(1, int(math.floor(length / width * (1.0 + 1e-12))))


def skin_for(d: float, periodic_lengths, skin_rel: float) -> float:
    """The neighbour-list skin (m): skin_rel d, less where a periodic length L (m) needs it
    so that L holds three cells of d + skin (the minimum image of a list entry is unique)."""
    return min([skin_rel * d] + [length / 3.0 - d for length in periodic_lengths])


def list_capacity(d: float, skin: float) -> int:
    """Most entries a neighbour list can hold. A grain j in i's list is within d + 1.5 skin of
    i's list centre (centres closer than d + skin, j within skin/2 of its own); grains do not
    overlap, so balls of diameter d around i and its neighbours fit into the ball of radius
    1.5 (d + skin) around that centre: at most 27 (1 + skin/d)^3 of them, i included."""
    return int(27.0 * (1.0 + skin / d) ** 3) - 1


@dataclass(frozen=True)
class System:
    """Flat parameter arrays of a scene for the jitted engine (see the module docstring)."""

    fp: np.ndarray
    ip: np.ndarray
    contact_pp: np.ndarray
    contact_pw: np.ndarray
    n: int
    mass: float
    #: The clock is rebased by whole multiples of this period (s): one plate period in a
    #: column (the plate phase stays exact), 1 s in a box.
    period: float

    @property
    def periodic(self) -> tuple[bool, bool, bool]:
        return tuple(bool(self.ip[k]) for k in (I_PERIODIC_X, I_PERIODIC_Y, I_PERIODIC_Z))

    @property
    def lengths(self) -> tuple[float, float, float]:
        return float(self.fp[F_LX]), float(self.fp[F_LY]), float(self.fp[F_LZ])

    @property
    def n_cells(self) -> tuple[int, int, int]:
        return int(self.ip[I_NCX]), int(self.ip[I_NCY]), int(self.ip[I_NCZ])

    @property
    def list_capacity(self) -> int:
        return list_capacity(float(self.fp[F_DIAM]), float(self.fp[F_SKIN]))

    @property
    def volume(self) -> float:
        lx, ly, lz = self.lengths
        return lx * ly * lz


def system_from_scene(scene, skin_rel: float = SKIN_REL) -> System:
    """Compile a :class:`lfo.core.scene.Scene` into a :class:`System` (neighbour-list skin
    ``skin_rel`` d, 0 < skin_rel <= 1; the default is the measured optimum)."""
    if not 0.0 < skin_rel <= 1.0:
        raise SceneError(f"neighbour-list skin = {skin_rel!r} diameters; allowed: 0 < skin <= 1")
    c, dr = scene.container, scene.driving
    d = scene.grains.diameter
    box = c.kind == "periodic-box"
    periodic_xy = box or c.lateral == "periodic"
    # the Scene keeps periodic lengths >= lfo.core.scene.PERIODIC_CELLS d, so the skin stays >= 0.01 d
    periodic_lengths = [c.width_x, c.width_y] * periodic_xy + [c.height] * box
    skin = skin_for(d, periodic_lengths, skin_rel)
    a0 = 0.0 if box else dr.amplitude
    omega0 = 0.0 if box else scene.omega0
    g = 0.0 if box else dr.gravity

    fp = np.zeros(N_FP)
    ip = np.zeros(N_IP, dtype=np.int64)
    fp[F_LX], fp[F_LY], fp[F_LZ] = c.width_x, c.width_y, c.height
    fp[F_G], fp[F_A0], fp[F_OMEGA0] = g, a0, omega0
    fp[F_DIAM], fp[F_RADIUS] = d, 0.5 * d
    fp[F_CURV] = g + a0 * omega0**2
    ip[I_N] = scene.n_particles
    ip[I_PERIODIC_X] = ip[I_PERIODIC_Y] = int(periodic_xy)
    ip[I_PERIODIC_Z] = int(box)
    fp[F_SKIN] = skin
    ip[I_NCX] = cells_along(c.width_x, d + skin)
    ip[I_NCY] = cells_along(c.width_y, d + skin)
    if box:
        fp[F_Z0] = 0.0
        ip[I_NCZ] = cells_along(c.height, d + skin)
        fp[F_CSZ] = c.height / ip[I_NCZ]
    else:
        fp[F_Z0] = -a0
        ip[I_NCZ] = cells_along(c.height + a0, d + skin)
        fp[F_CSZ] = (c.height + a0) / ip[I_NCZ]
    fp[F_CSX] = c.width_x / ip[I_NCX]
    fp[F_CSY] = c.width_y / ip[I_NCY]
    ip[I_PLATE] = int(not box)
    ip[I_LID] = int((not box) and c.lid)

    pp = cr.contact_params(scene.contacts.particle)
    pw = cr.contact_params(scene.contacts.wall)
    ip[I_FRICTION] = int(pp[cr.MU] > 0.0 or (not box and pw[cr.MU] > 0.0))
    fp[F_TC_PP] = pp[cr.TC]
    fp[F_TC_PW] = pw[cr.TC]
    fp[F_PLATE_TOL] = PLATE_TOL_REL * d
    t0 = math.sqrt(scene.run.initial_temperature / scene.mass) if scene.run.initial_temperature > 0 else 0.0
    v_ref = max(math.sqrt(g * d), a0 * omega0, t0, 1e-12)
    fp[F_COLLAPSE_DT] = COLLAPSE_DT_REL * d / v_ref
    ip[I_COLLAPSE_STREAK] = COLLAPSE_STREAK
    ip[I_PLATE_MAXIT] = PLATE_MAXIT
    period = 1.0 / dr.frequency if (not box and dr.frequency > 0) else 1.0
    return System(fp=fp, ip=ip, contact_pp=pp, contact_pw=pw, n=int(ip[I_N]),
                  mass=scene.mass, period=period)
