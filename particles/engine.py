"""The engine object: state arrays, the event queue, and chunked runs between checkpoints.

An :class:`Engine` owns the flat arrays that the jitted loop (:mod:`particles.event_loop`)
works on. Its clock is local: absolute time = ``periods * system.period + t``; at every
checkpoint boundary (:meth:`checkpoint_boundary`) all particles are moved to the common
boundary time, the clock is shifted by whole periods (one plate period in a column, so the
plate phase omega0 t stays exact) and the neighbour lists (every list centred at its grain,
:mod:`particles.neighbours`), the cells and the event queue are rebuilt from the state. A
resumed run rebuilds them from the saved state in the same way, so resumed and
uninterrupted runs are bitwise identical.

Checkpoint state (:meth:`state`): positions, velocities, angular velocities, last collision
times (TC model), collapse streaks, counters and accumulators, at the common time ``t``.

Memory: the neighbour lists and the kept pair candidates have as many slots per grain as the
longest list (the most candidates) found at the last rebuild, plus a margin; when the loop
needs more it stops before the step (:data:`particles.event_loop.STATUS_GROW`), the arrays
grow, and the step is redone, so the slots change no result. Indices are 32-bit where they
cannot overflow. :meth:`bytes_per_particle` reports the footprint.
"""

from __future__ import annotations

import numpy as np

from particles import event_loop as el
from particles.neighbours import build_lists, image_table
from particles.scheduler import build, new_queue
from particles.system import F_G, I_FRICTION, System

STATE_ARRAYS = ("pos", "vel", "omega", "tlast", "streak", "counts", "acc")
#: spare slots above the longest list and the most candidates found at a rebuild (a list
#: grows by a few entries over a run: 18 -> 20 in the box at phi = 0.5)
LIST_SPARE = 4
CAND_SPARE = 4
#: list slots of a new engine before its first build (the box at phi = 0.5 needs about 20)
FIRST_LIST_SLOTS = 24


class Engine:
    """Event-driven hard spheres of a :class:`~particles.system.System` (SI units)."""

    def __init__(self, system: System, pos, vel, omega=None, tlast=None, streak=None,
                 counts=None, acc=None, t: float = 0.0, periods: int = 0):
        n = system.n
        self.system = system
        self.pos = np.array(pos, dtype=np.float64, order="C").reshape(n, 3)
        self.vel = np.array(vel, dtype=np.float64, order="C").reshape(n, 3)
        self.omega = np.zeros((n, 3)) if omega is None else np.array(omega, dtype=np.float64).reshape(n, 3)
        self.tlast = np.full(n, -np.inf) if tlast is None else np.array(tlast, dtype=np.float64)
        self.streak = np.zeros(n, np.int64) if streak is None else np.array(streak, dtype=np.int64)
        self.counts = np.zeros(el.N_COUNTS, np.int64) if counts is None else np.array(counts, dtype=np.int64)
        self.acc = np.zeros(el.N_ACC) if acc is None else np.array(acc, dtype=np.float64)
        self.t = float(t)
        self.periods = int(periods)
        self.friction = bool(system.ip[I_FRICTION])
        #: set by the caller when simulated time stopped advancing (see particles.simulate)
        self.stalled = False
        self.tloc = np.full(n, self.t)
        # event stamps and kept candidates of the lazy invalidation (particles.event_loop)
        self.stamp = np.zeros(n, np.int64)
        self.pstamp = np.zeros(n, np.int64)
        self.serial = np.zeros(1, np.int64)
        self.pend = np.zeros(el.N_PEND, np.int64)
        self.cen = np.zeros((n, 3))
        self.image = image_table(system.lengths)
        self.cell = np.zeros(n, np.int32)
        self.cxyz = np.zeros((n, 3), np.int32)
        ncx, ncy, ncz = system.n_cells
        self.head = np.full(ncx * ncy * ncz, -1, np.int32)
        self.nxt = np.full(n, -1, np.int32)
        self.prv = np.full(n, -1, np.int32)
        # list entries j << 5 | code in int32 (N < 2**26); back slots < 256 (the list capacity
        # is at most 27 (1 + skin/d)^3 <= 215)
        self.nbr = np.zeros((n, 0), np.int32)
        self.back = np.zeros((n, 0), np.uint8)
        self._resize_lists(FIRST_LIST_SLOTS)
        self.nnbr = np.zeros(n, np.int32)
        # kept candidates: the last column is scratch (event_loop._pair_candidates)
        self.cand_s = np.zeros((n, 1))
        self.cand_j = np.zeros((n, 1), np.int32)
        self.ncand = np.zeros(n, np.int32)
        self.own_s = np.zeros(n)
        self.own_ev = np.zeros((n, el.N_OWN), np.int32)
        self.times, self.tree = new_queue(n)
        self.ev_type = np.full(n, el.EV_NONE, np.int8)
        self.ev_partner = np.zeros(n, np.int32)
        self.rebuild()

    # ------------------------------------------------------------------ state
    @property
    def time(self) -> float:
        """Absolute simulated time of the common clock origin plus local t (s)."""
        return self.periods * self.system.period + self.t

    def rebuild(self) -> None:
        """Lists, cells and event queue from the state, all particles at the common time self.t."""
        lengths = np.array(self.system.lengths)
        for axis, periodic in enumerate(self.system.periodic):
            if periodic:
                self.pos[:, axis] = np.mod(self.pos[:, axis], lengths[axis])
        self.tloc[:] = self.t
        self.stamp[:] = 0
        self.serial[0] = 0
        self.pend[:] = el.PEND_NONE
        pos = self.pos.copy()
        while not build_lists(self.system.fp, self.system.ip, self.pos, self.vel, self.cen, self.image,
                              self.cell, self.cxyz, self.head, self.nxt, self.prv, self.nbr,
                              self.back, self.nnbr):
            self.pos[:] = pos
            self._grow_lists()
        self._resize_lists(int(self.nnbr.max(initial=0)) + LIST_SPARE)
        self.times[:] = np.inf
        build(self.times, self.tree)
        self.predict_all()
        self._resize_candidates(int(self.ncand.max(initial=0)) + CAND_SPARE)

    def predict_all(self) -> None:
        """Predict every particle's next event from the common time self.t (after rebuild)."""
        while True:
            most = el.predict_all(self.t, *self._groups())
            if most < self.cand_s.shape[1]:
                return
            self._resize_candidates(int(most) + CAND_SPARE)

    # ------------------------------------------------------------------ slots
    def _resize_lists(self, slots: int) -> None:
        """Neighbour lists with ``slots`` entries per grain (at most the geometric bound
        System.list_capacity), the entries in use kept."""
        slots = min(slots, self.system.list_capacity)
        keep = min(slots, self.nbr.shape[1])
        nbr = np.zeros((self.system.n, slots), np.int32)
        back = np.zeros((self.system.n, slots), np.uint8)
        nbr[:, :keep] = self.nbr[:, :keep]
        back[:, :keep] = self.back[:, :keep]
        self.nbr, self.back = nbr, back

    def _grow_lists(self) -> None:
        slots = self.nbr.shape[1]
        if slots >= self.system.list_capacity:
            raise RuntimeError(f"a neighbour list needs more than {slots} slots, the most "
                               "that non-overlapping grains allow: the grains overlap")
        self._resize_lists(slots + max(4, slots // 4))

    def _resize_candidates(self, slots: int) -> None:
        """Room for ``slots`` kept candidates per grain (one more column: scratch)."""
        keep = min(slots, self.cand_s.shape[1] - 1)
        cand_s = np.zeros((self.system.n, slots + 1))
        cand_j = np.zeros((self.system.n, slots + 1), np.int32)
        cand_s[:, :keep] = self.cand_s[:, :keep]
        cand_j[:, :keep] = self.cand_j[:, :keep]
        self.cand_s, self.cand_j = cand_s, cand_j

    def bytes_per_particle(self) -> float:
        """Memory of every array the engine owns (state, lists, cells, queue, kept
        candidates; B), divided by the number of particles."""
        total = sum(a.nbytes for a in vars(self).values() if isinstance(a, np.ndarray))
        return total / self.system.n

    def _groups(self):
        """The state arrays grouped as the jitted loop takes them (particles.event_loop)."""
        s = self.system
        return (el.Params(s.fp, s.ip, s.contact_pp, s.contact_pw),
                el.Grains(self.pos, self.vel, self.omega, self.tloc, self.tlast, self.streak),
                el.Lists(self.cen, self.image, self.cell, self.cxyz, self.head, self.nxt, self.prv,
                         self.nbr, self.back, self.nnbr),
                el.Events(self.times, self.tree, self.ev_type, self.ev_partner, self.stamp,
                          self.pstamp, self.cand_s, self.cand_j, self.ncand, self.own_s, self.own_ev))

    def checkpoint_boundary(self, t: float) -> None:
        """Move all particles to local time t, shift the clock by whole periods, rebuild."""
        el.synchronize(t, self.system.fp[F_G], self.pos, self.vel, self.tloc)
        whole = int(np.floor(t / self.system.period))
        shift = whole * self.system.period
        self.t = t - shift
        self.tlast -= shift
        self.periods += whole
        self.rebuild()

    def state(self) -> dict[str, np.ndarray]:
        """The arrays a resumed engine needs (valid right after checkpoint_boundary)."""
        return {name: getattr(self, name).copy() for name in STATE_ARRAYS}

    @classmethod
    def from_state(cls, system: System, state: dict, t: float, periods: int) -> Engine:
        return cls(system, state["pos"], state["vel"], state["omega"], state["tlast"],
                   state["streak"], state["counts"], state["acc"], t=t, periods=periods)

    # ------------------------------------------------------------------ running
    def run(self, t_stop: float, sample_t=None, max_events: int = 2**62):
        """Run events until local time t_stop or max_events; sample at local times sample_t.

        Returns (status, samples) where samples is a dict of arrays for the samples reached:
        ``z_sum`` (m), ``vz_sum`` (m/s), ``v2_sum``, ``w2_sum``, ``counts`` (k, N_COUNTS) and
        ``acc`` (k, N_ACC); and sets ``self.last_events`` to the number of events processed.
        """
        sample_t = np.ascontiguousarray(np.empty(0) if sample_t is None else sample_t, dtype=np.float64)
        k = sample_t.shape[0]
        z, vz, v2, w2 = np.empty(k), np.empty(k), np.empty(k), np.empty(k)
        cnt = np.empty((k, el.N_COUNTS), np.int64)
        acc = np.empty((k, el.N_ACC))
        tally = el.Tally(self.counts, self.acc, self.serial, self.pend)
        done = events = 0
        while True:
            samples = el.Samples(sample_t[done:], z[done:], vz[done:], v2[done:], w2[done:],
                                 cnt[done:], acc[done:])
            status, ks, n_events = el.run_chunk(*self._groups(), tally, samples, float(t_stop),
                                                int(max_events) - events, self.friction)
            done += ks
            events += n_events
            if status != el.STATUS_GROW:
                break
            if self.pend[0] == el.PEND_RELIST:
                self._grow_lists()
            else:
                self._resize_candidates(int(self.ncand[self.pend[1]]) + CAND_SPARE)
        self.last_events = int(events)
        return int(status), {"z_sum": z[:done], "vz_sum": vz[:done], "v2_sum": v2[:done],
                             "w2_sum": w2[:done], "counts": cnt[:done], "acc": acc[:done]}

    def positions_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of all particles at local time t (state unchanged)."""
        dt = (t - self.tloc)[:, None]
        g = self.system.fp[F_G]
        pos = self.pos + self.vel * dt
        vel = self.vel.copy()
        pos[:, 2] -= 0.5 * g * dt[:, 0] ** 2
        vel[:, 2] -= g * dt[:, 0]
        return pos, vel

    @property
    def events(self) -> int:
        """Events processed so far: collisions, list updates, re-checks and stale pops."""
        return int(self.counts[:len(el.EVENT_NAMES)].sum() + self.counts[el.C_INVALID])

    @property
    def next_event_time(self) -> float:
        return float(self.times[self.tree[1]])
