"""Event queue: a 4-ary tournament tree over one event time per particle.

``n_leaves`` = the next power of four >= N. The leaf of particle i is node n_leaves + i; the
children of node c are 4c, ..., 4c + 3, so the nodes of level k are 4^k, ..., 2 4^k - 1 (the
numbers in between are unused), the root is node 1 and the leaves are level log4(n_leaves).
Node c holds in ``tree[c]`` the particle with the earliest time in its subtree, so
``tree[1]`` is the next event, and that time in ``times[c ^ n_leaves]``. The xor maps the
leaves to ``times[0:n_leaves]`` (``times[i]`` is particle i's event time; slots beyond N hold
+inf) and the internal nodes to ``times[n_leaves + 1:]``; it keeps four siblings' times next
to each other, so a match is one load of four adjacent times. Changing one particle's time
costs at most log4(n_leaves) matches, half the levels of a binary tree (and faster per update:
docs/measurements.md §1.1). Ties go to the
lower index, which keeps runs deterministic (the same winner as a binary tree's). Stale
events are not removed: the event loop checks them when they reach the top (lazy
invalidation).
"""

import numpy as np
from numba import njit

ARITY = 4            # children per node; _match and update are written for four


def leaves_for(n: int) -> int:
    """Number of leaves: the next power of four >= max(n, ARITY)."""
    leaves = ARITY
    while leaves < n:
        leaves *= ARITY
    return leaves


def new_queue(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Empty queue for n particles: (times, tree), all times +inf."""
    n_leaves = leaves_for(n)
    times = np.full(2 * n_leaves, np.inf)
    tree = np.zeros(2 * n_leaves, dtype=np.int32)     # particle numbers < 2**31
    build(times, tree)
    return times, tree


@njit(cache=True, inline="always", error_model="numpy")
def _match(times, tree, c, n_leaves):
    """Winner of node c's four children: (particle, time); the leftmost one on a tie.

    Two matches of two, then one of their winners; the times by min and the winning child
    as a small offset, so that the compiled code has no branch (which child wins is
    unpredictable) and loads one winner (selecting among the four loaded winners instead
    compiled to branches and was slower than the binary tree: docs/measurements.md §1.1).
    """
    a = 4 * c
    s = a ^ n_leaves                  # the children's times are times[s:s + 4]
    t0, t1, t2, t3 = times[s], times[s + 1], times[s + 2], times[s + 3]
    k01 = 0 if t0 <= t1 else 1
    t01 = min(t0, t1)
    k23 = 2 if t2 <= t3 else 3
    t23 = min(t2, t3)
    k = k01 if t01 <= t23 else k23
    return tree[a + k], min(t01, t23)


@njit(cache=True, error_model="numpy")
def build(times, tree):
    """Fill every internal node from the leaf times times[0:n_leaves] (O(n))."""
    n_leaves = times.shape[0] >> 1
    for i in range(n_leaves):
        tree[n_leaves + i] = i
    level = n_leaves // ARITY          # first node of the lowest internal level
    while level >= 1:
        for c in range(level, 2 * level):
            w, tw = _match(times, tree, c, n_leaves)
            tree[c] = w
            times[c ^ n_leaves] = tw
        level //= ARITY


@njit(cache=True, inline="always", error_model="numpy")
def update(times, tree, i):
    """Re-run the matches on the path from leaf i to the root after times[i] changed.

    Stops early where the winner of a node is unchanged and is not i: that subtree's
    earliest time is then the same as before, and so is everything above it.
    """
    n_leaves = times.shape[0] >> 1
    c = (n_leaves + i) >> 2
    while c >= 1:
        w, tw = _match(times, tree, c, n_leaves)
        if w == tree[c] and w != i:
            return
        tree[c] = w
        times[c ^ n_leaves] = tw
        c >>= 2
