"""Neighbour lists with a skin (Donev, Torquato & Stillinger, J. Comput. Phys. 202, 737 (2005)).

Each grain i has a list centre ``cen[i]`` (set when its list was last built, a little ahead
of the grain along its velocity: :data:`AHEAD`) and stays within rho = skin/2 of it until
its list-update event (:func:`particles.predict.skin_exit_time`). Two grains in contact then
have centres closer than d + skin, so a grain's pair collisions can only be with the grains
of its list: those whose centres lie within d + skin of its own.

Lists are symmetric (j in i's list iff i in j's list): when i's list is rebuilt, i leaves
the lists of its old neighbours and joins those of its new ones, so a grain that comes into
range of i is in i's list at i's next prediction. A rebuild moves nobody and changes no
velocity, so no predicted event becomes invalid.

The cell lists (:mod:`particles.cells`, cells >= d + skin) hold the list centres and are only
used to find the grains in range when a list is built.

A list entry is ``(j << 5) | code``: the neighbour j and the periodic image of j that is in
range, ``image[code]`` (m) = (ox Lx, oy Ly, oz Lz) to add to j's position, code =
(ox + 1) + 3 (oy + 1) + 9 (oz + 1) with ox, oy, oz in {-1, 0, 1}; i's entry in j's list has
the opposite image, code 26 - code. ``back[i, k]`` is the slot of the opposite entry in the
neighbour's list, so an entry is removed in O(1). Positions along a periodic direction are
wrapped into [0, L) only when a list is built, so the images stay valid between rebuilds.

The list arrays ``nbr`` and ``back`` have a fixed number of slots per grain (their capacity,
set by the engine from the longest list it has seen). A build or rebuild that would need
more slots than that changes nothing and returns False (the engine then grows the arrays and
repeats it): no neighbour is ever dropped, and the lists are those of unlimited capacity.
"""

import numpy as np
from numba import njit

from particles.cells import cell_coord, insert, remove
from particles.system import (F_CSX, F_CSY, F_CSZ, F_DIAM, F_LX, F_SKIN, F_Z0,
                              I_NCX, I_NCY, I_NCZ, I_PERIODIC_X, I_PERIODIC_Y, I_PERIODIC_Z)

CODE_BITS = 5
CODE_MASK = (1 << CODE_BITS) - 1
#: A new list centre lies AHEAD * skin/2 ahead of its grain along the grain's velocity: a
#: grain in free flight then crosses its ball instead of leaving it from the middle, which
#: halves the list updates of a ballistic grain (faster in dilute scenes, neutral in dense ones:
#: docs/measurements.md §1.2, benchmarks/particles_engine_log.md).
AHEAD = 0.5


def image_table(lengths) -> np.ndarray:
    """(27, 3) shifts (m) by code: (ox Lx, oy Ly, oz Lz)."""
    o = np.array([(ox, oy, oz) for oz in (-1, 0, 1) for oy in (-1, 0, 1) for ox in (-1, 0, 1)],
                 float)
    return o * np.asarray(lengths, float)


@njit(cache=True, inline="always", error_model="numpy")
def _wrap(k, nc, periodic):
    """Neighbour cell index k along one axis: (index, image offset -1/0/+1, valid)."""
    if k < 0:
        if periodic:
            return k + nc, -1, True
        return k, 0, False
    if k >= nc:
        if periodic:
            return k - nc, 1, True
        return k, 0, False
    return k, 0, True


@njit(cache=True, inline="always", error_model="numpy")
def _drop(nbr, back, nnbr, j, q):
    """Remove entry q of j's list: the last entry moves into slot q, and the entry that
    points back at it (in the moved neighbour's list) is told its new slot."""
    last = nnbr[j] - 1
    if q != last:
        nbr[j, q] = nbr[j, last]
        back[j, q] = back[j, last]
        back[nbr[j, q] >> CODE_BITS, back[j, q]] = q
    nnbr[j] = last


@njit(cache=True, inline="always", error_model="numpy")
def _link(nbr, back, nnbr, i, j, code):
    """Put j (at image ``code``) into i's list and i (opposite image) into j's."""
    a, b = nnbr[i], nnbr[j]
    nbr[i, a] = (j << CODE_BITS) | code
    nbr[j, b] = (i << CODE_BITS) | (26 - code)
    back[i, a] = b
    back[j, b] = a
    nnbr[i] = a + 1
    nnbr[j] = b + 1


@njit(cache=True, inline="always", error_model="numpy")
def _centre(i, fp, ip, pos, vel, cen, cxyz):
    """Centre i's list AHEAD * skin/2 ahead of its position along its velocity (grain and
    centre moved by a period when the centre leaves [0, L) along a periodic direction);
    store the centre's cell coordinates in cxyz[i] and return its cell number."""
    speed = np.sqrt(vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2])
    ahead = AHEAD * 0.5 * fp[F_SKIN] / speed if speed > 0.0 else 0.0   # s to cover the offset
    for axis in range(3):
        x = pos[i, axis]
        c = x + ahead * vel[i, axis]
        if ip[I_PERIODIC_X + axis] != 0:
            length = fp[F_LX + axis]
            if c < 0.0:
                c += length
                x += length
            elif c >= length:
                c -= length
                x -= length
            pos[i, axis] = x
        cen[i, axis] = c
    ncx, ncy = ip[I_NCX], ip[I_NCY]
    cx = cell_coord(cen[i, 0], 0.0, fp[F_CSX], ncx)
    cy = cell_coord(cen[i, 1], 0.0, fp[F_CSY], ncy)
    cz = cell_coord(cen[i, 2], fp[F_Z0], fp[F_CSZ], ip[I_NCZ])
    cxyz[i, 0], cxyz[i, 1], cxyz[i, 2] = cx, cy, cz
    return (cz * ncy + cy) * ncx + cx


@njit(cache=True, inline="always", error_model="numpy")
def _unjoin(i, nnbr, nbr):
    """Undo a :func:`_join` of i into an empty list that stopped part way: i's entry is the
    last one of each of its partners' lists."""
    for k in range(nnbr[i]):
        nnbr[nbr[i, k] >> CODE_BITS] -= 1
    nnbr[i] = 0


@njit(cache=True, inline="always", error_model="numpy")
def _join(i, fp, ip, cen, image, cxyz, head, nxt, nbr, back, nnbr):
    """Add i (with an empty list) to the lists of the grains in range of its centre and them
    to its list; False, with every list as before, when a list would need more slots than
    ``nbr`` has."""
    cap = nbr.shape[1]
    reach = fp[F_DIAM] + fp[F_SKIN]
    reach2 = reach * reach * (1.0 + 1e-9)     # round-off: a few too many, never one too few
    ncx, ncy, ncz = ip[I_NCX], ip[I_NCY], ip[I_NCZ]
    px, py, pz = ip[I_PERIODIC_X] != 0, ip[I_PERIODIC_Y] != 0, ip[I_PERIODIC_Z] != 0
    cx, cy, cz = cxyz[i, 0], cxyz[i, 1], cxyz[i, 2]
    xi, yi, zi = cen[i, 0], cen[i, 1], cen[i, 2]
    for oz in range(-1, 2):
        jz, iz, ok = _wrap(cz + oz, ncz, pz)
        if not ok:
            continue
        for oy in range(-1, 2):
            jy, iy, ok = _wrap(cy + oy, ncy, py)
            if not ok:
                continue
            for ox in range(-1, 2):
                jx, ix, ok = _wrap(cx + ox, ncx, px)
                if not ok:
                    continue
                code = (ix + 1) + 3 * (iy + 1) + 9 * (iz + 1)
                j = head[(jz * ncy + jy) * ncx + jx]
                while j >= 0:
                    dx = xi - cen[j, 0] - image[code, 0]
                    dy = yi - cen[j, 1] - image[code, 1]
                    dz = zi - cen[j, 2] - image[code, 2]
                    if dx * dx + dy * dy + dz * dz < reach2 and j != i:
                        if nnbr[i] >= cap or nnbr[j] >= cap:
                            _unjoin(i, nnbr, nbr)
                            return False
                        _link(nbr, back, nnbr, i, j, code)
                    j = nxt[j]
    return True


@njit(cache=True, inline="always", error_model="numpy")
def relist(i, fp, ip, pos, vel, cen, image, cell, cxyz, head, nxt, prv, nbr, back, nnbr):
    """Rebuild i's list around its present position and velocity (i must be at the current
    time). False when a list would need more slots than ``nbr`` has: i has then left its old
    neighbours' lists and its old cell and its list is empty, its position is unchanged, and
    a repeated call (with more slots) gives the lists, cells and centre of one call."""
    for k in range(nnbr[i]):
        _drop(nbr, back, nnbr, nbr[i, k] >> CODE_BITS, back[i, k])
    nnbr[i] = 0
    x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
    c = _centre(i, fp, ip, pos, vel, cen, cxyz)
    remove(head, nxt, prv, cell, i)
    insert(head, nxt, prv, cell, i, c)
    if _join(i, fp, ip, cen, image, cxyz, head, nxt, nbr, back, nnbr):
        return True
    pos[i, 0], pos[i, 1], pos[i, 2] = x, y, z      # _centre's periodic shift undone
    return False


@njit(cache=True, error_model="numpy")
def build_lists(fp, ip, pos, vel, cen, image, cell, cxyz, head, nxt, prv, nbr, back, nnbr):
    """All lists from scratch, every centre placed as in :func:`relist` (all grains at one
    time). False when a list would need more slots than ``nbr`` has (the positions may then
    have been shifted by periods: build again from the positions before the call)."""
    head[:] = -1
    nnbr[:] = 0
    for i in range(pos.shape[0]):
        c = _centre(i, fp, ip, pos, vel, cen, cxyz)
        if not _join(i, fp, ip, cen, image, cxyz, head, nxt, nbr, back, nnbr):  # meets those already in
            return False
        insert(head, nxt, prv, cell, i, c)
    return True
