"""Event queue: a tournament tree over one event time per particle (DESIGN.md, scheduling).

``n_leaves`` = the next power of two >= N. Node c of the tree (1 <= c < 2 n_leaves; leaf
of particle i: c = n_leaves + i) holds in ``tree[c]`` the particle with the earliest time
in its subtree, so ``tree[1]`` is the next event, and that time in ``times[c ^ n_leaves]``.
The xor maps the leaves to ``times[0:n_leaves]`` (``times[i]`` is particle i's event time;
slots beyond N hold +inf) and the internal nodes to ``times[n_leaves + 1:]``. Keeping each
node's time next to its sibling's makes a match one load of two adjacent times instead of
two dependent loads (winner index, then its time). Changing one particle's time costs at
most log2(n_leaves) matches. Ties go to the lower index, which keeps runs deterministic.
Stale events are not removed: the event loop checks them against collision counters
(lazy invalidation) when they reach the top.
"""

import numpy as np
from numba import njit


def leaves_for(n: int) -> int:
    """Number of leaves: the next power of two >= max(n, 2)."""
    return 1 << max(1, int(n - 1).bit_length())


def new_queue(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Empty queue for n particles: (times, tree), all times +inf."""
    n_leaves = leaves_for(n)
    times = np.full(2 * n_leaves, np.inf)
    tree = np.zeros(2 * n_leaves, dtype=np.int64)
    build(times, tree)
    return times, tree


@njit(cache=True, inline="always", error_model="numpy")
def _match(times, tree, k, n_leaves):
    """Winner of node k's two children: (particle, time); the left one on a tie."""
    a = 2 * k
    ta = times[a ^ n_leaves]
    tb = times[(a + 1) ^ n_leaves]
    if ta <= tb:
        return tree[a], ta
    return tree[a + 1], tb


@njit(cache=True, error_model="numpy")
def build(times, tree):
    """Fill every internal node from the leaf times times[0:n_leaves] (O(n))."""
    n_leaves = times.shape[0] >> 1
    for i in range(n_leaves):
        tree[n_leaves + i] = i
    for k in range(n_leaves - 1, 0, -1):
        w, tw = _match(times, tree, k, n_leaves)
        tree[k] = w
        times[k ^ n_leaves] = tw


@njit(cache=True, inline="always", error_model="numpy")
def update(times, tree, i):
    """Re-run the matches on the path from leaf i to the root after times[i] changed.

    Stops early where the winner of a node is unchanged and is not i: that subtree's
    earliest time is then the same as before, and so is everything above it.
    """
    n_leaves = times.shape[0] >> 1
    k = (n_leaves + i) >> 1
    while k >= 1:
        w, tw = _match(times, tree, k, n_leaves)
        if w == tree[k] and w != i:
            return
        tree[k] = w
        times[k ^ n_leaves] = tw
        k >>= 1
