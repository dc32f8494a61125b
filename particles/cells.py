"""Cell lists: which list centres are in which cell (cells >= d + skin wide).

Cells are numbered c = (cz * ncy + cy) * ncx + cx. Each cell holds a doubly linked list
(``head[c]``, ``nxt[i]``, ``prv[i]``; -1 ends a list), so moving a particle to another cell
is O(1). A particle's cell is that of its neighbour-list centre and changes only when its
list is rebuilt (:mod:`particles.neighbours`).
"""

import numpy as np
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def cell_coord(x, origin, size, nc):
    """Cell index along one direction of coordinate x (clamped into 0..nc-1)."""
    k = int(np.floor((x - origin) / size))
    if k < 0:
        return 0
    if k >= nc:
        return nc - 1
    return k


@njit(cache=True, inline="always", error_model="numpy")
def insert(head, nxt, prv, cell, i, c):
    """Put particle i at the front of cell c's list."""
    h = head[c]
    nxt[i] = h
    prv[i] = -1
    if h >= 0:
        prv[h] = i
    head[c] = i
    cell[i] = c


@njit(cache=True, inline="always", error_model="numpy")
def remove(head, nxt, prv, cell, i):
    """Take particle i out of its cell's list."""
    a = prv[i]
    b = nxt[i]
    if a >= 0:
        nxt[a] = b
    else:
        head[cell[i]] = b
    if b >= 0:
        prv[b] = a
