"""The jitted event loop: predict each particle's next event, pop the earliest, apply it.

One event per particle: ``times[i]``, ``ev_type[i]``, ``ev_partner[i]``.
Positions are updated lazily: particle i's ``pos``/``vel`` hold at its own clock ``tloc[i]``,
the time of its last prediction, and move on a parabola (docs/physics.md §3.1) until its next event.
A prediction tests the grains of i's neighbour list only (:mod:`particles.neighbours`); its
candidate events are the pairs, the side walls, the plate, the lid and leaving the skin
around the list centre (``EV_LIST``, which rebuilds the list).

Lazy invalidation with event stamps: events are numbered as they are processed (``serial``);
``stamp[j]`` is the number of the event that last changed j's motion (a collision) and
``pstamp[i]`` the number of the event after which i was last predicted. A pair candidate
(i, j) of that prediction is valid while stamp[j] <= pstamp[i]. A queued pair event whose
partner has collided since is stale. A prediction keeps all its candidates: the time of
each pair that has one (``cand_s[i, :ncand[i]]``, partners ``cand_j``, s after ``tloc[i]``,
in list order; pairs that never meet are not kept) and the
earliest of i's own events (list, walls, lid, plate: time ``own_s[i]``, kind and partner ``own_ev[i]``). When a stale
event pops, i's next event is the earliest candidate that is still valid (re-selection,
:func:`reselect`), without a new prediction: i has not changed since, so neither have its
own events nor its pairs with unchanged partners, and a partner that has collided since has
predicted itself again with i among its candidates, so an earlier event with i is in that
partner's slot (and a grain that joined i's list since has predicted itself at the list
update). The plate root finder stops at the earliest event (``best``), so the plate is only
known to be clear until the grain can first come down to its highest position
(:func:`particles.predict.plate_clear_time`, from the same position and velocity as the prediction,
which a stale pop leaves unchanged); a re-selection at or after that predicts again.

Fixed capacities, safe overflow: the neighbour lists and the kept candidates have a fixed
number of slots per grain (``Engine`` sizes them from the longest it has seen). When a list
rebuild or a prediction needs more, :func:`run_chunk` returns :data:`STATUS_GROW` with the
unfinished step in ``tally.pend`` (:data:`PEND_RELIST`: rebuild ``pend[1]``'s list, then
predict it and ``pend[2]``; :data:`PEND_PREDICT`: predict ``pend[1]``, then ``pend[2]``;
``pend[3]``: the event made a grain collapse); the caller grows the arrays and calls again,
and the step is redone from the same state. So the run is bitwise that of unlimited slots.

:func:`run_chunk` processes events until the next one lies at or after ``t_stop`` or
``max_events`` have been processed, recording the samples that fall before each event on
the way, and returns to Python (progress, output, checkpoints). Returning changes nothing
in the state, so a run split into more chunks is the same run. It pops the earliest event
and hands it to its event source (as DynamO's interactions, locals and globals): a pair
(:func:`pair_collision`), a side wall, the plate or the lid (:func:`side_wall_contact`,
:func:`plate_contact`, :func:`lid_contact`: the partner's normal and velocity, then the one
:func:`wall_collision`), or a list rebuild (:func:`list_rebuild`); then it predicts the
grains the event changed. The sources are inlined into the loop. The state travels in named
tuples (:class:`Params`, :class:`Grains`, :class:`Lists`, :class:`Events`, :class:`Tally`,
:class:`Samples`), which numba takes apart at compile time.

Collision rules are those of :mod:`particles.contact_rules`. The TC model (Luding &
McNamara 1998): a collision is elastic when either partner collided less than t_c ago.
Inelastic collapse: a particle whose collisions follow each other closer than
``fp[F_COLLAPSE_DT]`` more than ``ip[I_COLLAPSE_STREAK]`` times in a row stops the loop
with status :data:`STATUS_COLLAPSE`; the pair and the time are left in ``counts``/``acc``.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from particles.contact_rules import Q_INERTIA, collide_pair, collide_wall
from particles.jit import NO_NRT
from particles.neighbours import CODE_BITS, CODE_MASK, relist
from particles.predict import (INF, linear_wall_time, lid_time, pair_time, plate_clear_time,
                               plate_time, skin_exit_time)
from particles.scheduler import update
from particles.system import (F_A0, F_COLLAPSE_DT, F_CURV, F_DIAM, F_G, F_LX, F_LY, F_LZ,
                              F_OMEGA0, F_PLATE_TOL, F_RADIUS, F_SKIN, F_TC_PP, F_TC_PW,
                              I_COLLAPSE_STREAK, I_LID, I_NCX, I_NCY, I_NCZ, I_PERIODIC_X,
                              I_PERIODIC_Y, I_PERIODIC_Z, I_PLATE, I_PLATE_MAXIT)

# ---- event types (ev_type); also the first entries of ``counts``
EV_PAIR = 0
EV_WALL = 1      # partner code 0..3: wall x = 0, x = Lx, y = 0, y = Ly
EV_PLATE = 2
EV_LID = 3
EV_LIST = 4      # neighbour-list update: the grain leaves the skin around its list centre
EV_RECHECK = 5   # plate root finder stopped at its iteration cap: predict again
EV_NONE = 6
EVENT_NAMES = ("pair", "wall", "plate", "lid", "list", "recheck")
# ---- columns of ``own_ev``: the kind and the partner of i's earliest own event (its time, s after
# the prediction, is ``own_s[i]``)
OWN_TYPE = 0
OWN_PARTNER = 1
N_OWN = 2
# ---- further counters
C_INVALID = 6        # stale pair events popped
C_TC_ELASTIC = 7     # collisions made elastic by the TC model
C_COLLAPSE_I = 8     # collapse: the particle, its last partner (-1 wall, -2 plate, -3 lid)
C_COLLAPSE_J = 9
N_COUNTS = 10
# ---- float accumulators, cumulative from the run start. The energies and impulses are per
# unit grain mass (all grains are equal; particles.simulate multiplies by m): energy e =
# |v|^2/2 + q R^2 |omega|^2/2 (m^2/s^2), vertical impulse = the change of v_z (m/s).
A_VIRIAL = 0         # sum over pair collisions of d * (dv_i . n), m^2/s (pressure virial)
A_COLLAPSE_T = 1     # local time of the collapse (s)
A_PLATE_ENERGY = 2   # energy given to the grains in plate collisions
A_WALL_LOSS = 3      # energy lost in side-wall collisions (positive = lost)
A_LID_LOSS = 4       # energy lost in lid collisions
A_PAIR_LOSS = 5      # energy lost in pair collisions
A_PLATE_IMPULSE = 6  # vertical impulse from the plate
A_WALL_IMPULSE = 7   # vertical impulse from the side walls (friction only)
A_LID_IMPULSE = 8    # vertical impulse from the lid
N_ACC = 9
#: the accumulator that each wall-like event (EV_WALL, EV_PLATE, EV_LID) adds its energy
#: change to, with the sign that makes it "given" (+1) or "lost" (-1), and its impulse slot
WALL_ENERGY_SLOT = (A_WALL_LOSS, A_PLATE_ENERGY, A_LID_LOSS)
WALL_ENERGY_SIGN = (-1.0, 1.0, -1.0)
WALL_IMPULSE_SLOT = (A_WALL_IMPULSE, A_PLATE_IMPULSE, A_LID_IMPULSE)

#: fastmath flags of the event loop: only "contract", which lets the compiler fuse a * b + c
#: into one fused multiply-add (one rounding instead of two: round-off changes, the physics
#: does not); inf and NaN keep their IEEE meaning, which the predictors rely on
#: (a few % more events per CPU-s: docs/measurements.md §1.3).
FASTMATH = {"contract"}

STATUS_DONE = 0      # the next event is at or after t_stop
STATUS_MAX_EVENTS = 1
STATUS_COLLAPSE = 2
STATUS_GROW = 3      # a list or the kept candidates need more slots (module docstring)
# ---- ``tally.pend``: the step an event left unfinished at STATUS_GROW
PEND_NONE = 0
PEND_RELIST = 1      # rebuild the list of pend[1], then predict it (list slots)
PEND_PREDICT = 2     # predict pend[1] (candidate slots), then pend[2] if it is not -1
N_PEND = 4

PARTNER_WALL, PARTNER_PLATE, PARTNER_LID = -1, -2, -3

# ---- the loop's state in groups (numba passes a named tuple of arrays as one argument and
# takes it apart at compile time: no cost per event)
#: the scene: float and int parameters (particles.system), pair and wall contact laws
#: (particles.contact_rules)
Params = namedtuple("Params", "fp ip pp pw")
#: each grain: position, velocity at its own clock tloc, angular velocity, last collision
#: time and collapse streak
Grains = namedtuple("Grains", "pos vel omega tloc tlast streak")
#: the neighbour lists and cells (particles.neighbours)
Lists = namedtuple("Lists", "cen image cell cxyz head nxt prv nbr back nnbr")
#: the event queue, the event stamps and each prediction's kept candidates (module docstring)
Events = namedtuple("Events", "times tree ev_type ev_partner stamp pstamp cand_s cand_j ncand "
                              "own_s own_ev")
#: the counters and accumulators (N_COUNTS, N_ACC), the number of the last event processed
#: and the step left unfinished at STATUS_GROW (N_PEND, module docstring)
Tally = namedtuple("Tally", "counts acc serial pend")
#: the sample times (local s) and what is recorded at each (run_chunk)
Samples = namedtuple("Samples", "t z vz v2 w2 counts acc")


@njit(cache=True, inline="always", error_model="numpy")
def advance(i, t, g, pos, vel, tloc):
    """Move particle i along its parabola to time t (s)."""
    dt = t - tloc[i]
    pos[i, 0] += vel[i, 0] * dt
    pos[i, 1] += vel[i, 1] * dt
    pos[i, 2] += (vel[i, 2] - 0.5 * g * dt) * dt
    vel[i, 2] -= g * dt
    tloc[i] = t


@njit(cache=True, inline="always", error_model="numpy")
def _side_wall_time(c, nc, x, v, length, radius):
    """(time to the side wall, 0 for the wall at 0 or 1 for the one at ``length``) along one axis,
    from cell c of nc; only edge cells can reach a wall (INF otherwise); the wall at 0 wins a tie."""
    low = linear_wall_time(x - radius, -v) if c == 0 else INF
    high = linear_wall_time(length - radius - x, v) if c == nc - 1 else INF
    return (low, 0) if low <= high else (high, 1)


@njit(cache=True, inline="always", error_model="numpy")
def _pair_candidates(i, t, best, btype, bpart, g, diam2, pos, vel, tloc, image, nbr, nnbr,
                     cand_s, cand_j, ncand):
    """Store the time (s after t) of each pair event of i with a grain of its neighbour list,
    at its periodic image, in cand_s[i] and that grain in cand_j[i], in list order, pairs that
    do not meet left out (i must be at t); return the earliest of them and (best, btype,
    bpart) (the first one on a tie). ``ncand[i]`` = the number of pairs that meet; only
    those up to the last column but one are kept (the last column is scratch)."""
    xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
    vxi, vyi, vzi = vel[i, 0], vel[i, 1], vel[i, 2]
    n = nnbr[i]
    last = cand_s.shape[1] - 1
    m = 0
    for k in range(n):
        # unsigned: the indices below then need no wraparound for negative values
        entry = np.uint32(nbr[i, k])
        j = entry >> np.uint32(CODE_BITS)
        code = entry & np.uint32(CODE_MASK)
        dt = t - tloc[j]
        vzj = vel[j, 2] - g * dt
        # horizon INF: each candidate's root is then independent of ``best``,
        # so the CPU overlaps their square roots and divisions
        s = pair_time(xi - (pos[j, 0] + vel[j, 0] * dt + image[code, 0]),
                      yi - (pos[j, 1] + vel[j, 1] * dt + image[code, 1]),
                      zi - (pos[j, 2] + (vel[j, 2] - 0.5 * g * dt) * dt + image[code, 2]),
                      vxi - vel[j, 0], vyi - vel[j, 1], vzi - vzj, diam2, INF)
        # no branch: written at slot m, kept (m moves on) only if the pair meets
        q = min(m, last)
        cand_s[i, q] = s
        cand_j[i, q] = j
        m += s < INF
        if s < best:
            best, btype, bpart = s, EV_PAIR, np.int64(j)
    ncand[i] = m
    return best, btype, bpart


@njit(cache=True, inline="always", error_model="numpy")
def _earliest(i, best, btype, bpart, stamp, pstamp, cand_s, cand_j, ncand):
    """The earliest of (best, btype, bpart) and i's valid pair candidates (the first one on
    a tie): (s, type, partner)."""
    e = pstamp[i]
    kb = -1
    for k in range(ncand[i]):
        s = cand_s[i, k]
        if (s < best) & (stamp[np.uint32(cand_j[i, k])] <= e):   # no branch: unpredictable
            best, kb = s, k
    if kb >= 0:
        return best, EV_PAIR, np.int64(cand_j[i, kb])
    return best, btype, bpart


@njit(cache=True, inline="always", error_model="numpy")
def _queue(i, t, best, btype, bpart, events):
    """Queue i's event at time t + best (s)."""
    events.times[i] = t + best
    events.ev_type[i] = btype if best < INF else EV_NONE
    events.ev_partner[i] = bpart
    update(events.times, events.tree, i)


@njit(cache=True, inline="always", error_model="numpy")
def predict(i, t, serial, params, grains, lists, events):
    """Find particle i's next event from time t (i must be at t), after event number
    ``serial``; keep its candidates (module docstring) and queue the earliest. False when
    they did not fit into ``cand_s`` (``ncand[i]`` says how many there are): predict i again
    after growing it."""
    fp, ip = params.fp, params.ip
    pos, vel, tloc = grains.pos, grains.vel, grains.tloc
    cen, image, cxyz, nbr, nnbr = lists.cen, lists.image, lists.cxyz, lists.nbr, lists.nnbr
    cand_s, cand_j, ncand, own_s, own_ev = (events.cand_s, events.cand_j, events.ncand,
                                            events.own_s, events.own_ev)
    g = fp[F_G]
    radius = fp[F_RADIUS]
    xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
    vxi, vyi, vzi = vel[i, 0], vel[i, 1], vel[i, 2]
    cx, cy, cz = cxyz[i, 0], cxyz[i, 1], cxyz[i, 2]

    # ---- leaving the skin: the list must be rebuilt before i can meet a grain not in it
    best = skin_exit_time(xi - cen[i, 0], yi - cen[i, 1], zi - cen[i, 2], vxi, vyi, vzi, g,
                          0.5 * fp[F_SKIN])
    btype, bpart = EV_LIST, 0

    # ---- side walls (only reachable from an edge cell) and the lid (from the top cell)
    if ip[I_PERIODIC_X] == 0:
        s, side = _side_wall_time(cx, ip[I_NCX], xi, vxi, fp[F_LX], radius)
        if s < best:
            best, btype, bpart = s, EV_WALL, side
    if ip[I_PERIODIC_Y] == 0:
        s, side = _side_wall_time(cy, ip[I_NCY], yi, vyi, fp[F_LY], radius)
        if s < best:
            best, btype, bpart = s, EV_WALL, 2 + side
    if ip[I_LID] != 0 and cz == ip[I_NCZ] - 1:
        s = lid_time(fp[F_LZ] - radius - zi, vzi, g)
        if s < best:
            best, btype, bpart = s, EV_LID, 0
    own, otype, opart = best, btype, bpart

    # ---- pairs: the grains of i's neighbour list
    best, btype, bpart = _pair_candidates(i, t, best, btype, bpart, g, fp[F_DIAM] * fp[F_DIAM],
                                          pos, vel, tloc, image, nbr, nnbr, cand_s, cand_j,
                                          ncand)
    events.pstamp[i] = serial

    # ---- the plate, last: its root finder stops at the best time found so far
    if ip[I_PLATE] != 0:
        s, found = plate_time(zi, vzi, t, best, g, fp[F_A0], fp[F_OMEGA0], radius,
                              fp[F_CURV], fp[F_PLATE_TOL], ip[I_PLATE_MAXIT])
        if found != 0 and s <= best:
            best, btype, bpart = s, (EV_PLATE if found == 1 else EV_RECHECK), 0
            own, otype, opart = best, btype, bpart

    own_s[i] = own
    own_ev[i, OWN_TYPE] = otype
    own_ev[i, OWN_PARTNER] = opart
    _queue(i, t, best, btype, bpart, events)
    return ncand[i] < cand_s.shape[1]


@njit(cache=True, inline="always", error_model="numpy")
def reselect(i, params, grains, events):
    """After i's queued pair event turned out stale, queue i's earliest valid candidate of
    its last prediction (module docstring); returns False, queueing nothing, when that is
    not before the time up to which the plate is known to be clear (the plate would win a
    tie): i must then be predicted again. The re-selected time is never before the
    prediction's earliest one, up to which the plate's root finder searched."""
    fp, ip = params.fp, params.ip
    pos, vel = grains.pos, grains.vel
    own_ev = events.own_ev
    otype = own_ev[i, OWN_TYPE]
    best, btype, bpart = _earliest(i, events.own_s[i], otype, own_ev[i, OWN_PARTNER],
                                   events.stamp, events.pstamp, events.cand_s, events.cand_j,
                                   events.ncand)
    if (ip[I_PLATE] != 0 and otype != EV_PLATE and otype != EV_RECHECK
            and best >= plate_clear_time(pos[i, 2], vel[i, 2], fp[F_G], fp[F_RADIUS], fp[F_A0],
                                         fp[F_PLATE_TOL])):
        return False
    _queue(i, grains.tloc[i], best, btype, bpart, events)
    return True


@njit(cache=True, error_model="numpy", fastmath=FASTMATH, **NO_NRT)
def predict_all(t, params, grains, lists, events):
    """Predict every particle's next event from the common time t (a fresh queue, event
    number 0, every stamp 0). Returns the most candidates a grain has: if that is not below
    ``cand_s.shape[1]``, grow it and predict all again."""
    most = 0
    for i in range(grains.pos.shape[0]):
        predict(i, t, 0, params, grains, lists, events)
        most = max(most, events.ncand[i])
    return most


@njit(cache=True, inline="always", error_model="numpy")
def _minimum_image(dx, periodic, length):
    if periodic:
        return dx - length * math.floor(dx / length + 0.5)
    return dx


@njit(cache=True, inline="always", error_model="numpy")
def _collapsing(i, t, tlast, streak, limit_dt):
    """Count collisions of i that follow its previous one closer than limit_dt."""
    if t - tlast[i] < limit_dt:
        streak[i] += 1
    else:
        streak[i] = 0
    return streak[i]


@njit(cache=True, inline="always", error_model="numpy")
def _energy_change(i, vel, omega, v0x, v0y, v0z, w0x, w0y, w0z, rot, friction):
    """Change of e_i = |v_i|^2/2 + rot |omega_i|^2/2 since it was (v0, w0), m^2/s^2.

    rot = q R^2 (m^2). Written as (a - b)(a + b) so that the change is not lost in the
    round-off of the squares.
    """
    de = 0.5 * ((vel[i, 0] - v0x) * (vel[i, 0] + v0x) + (vel[i, 1] - v0y) * (vel[i, 1] + v0y)
                + (vel[i, 2] - v0z) * (vel[i, 2] + v0z))
    if friction:
        de += 0.5 * rot * ((omega[i, 0] - w0x) * (omega[i, 0] + w0x)
                           + (omega[i, 1] - w0y) * (omega[i, 1] + w0y)
                           + (omega[i, 2] - w0z) * (omega[i, 2] + w0z))
    return de


@njit(cache=True, error_model="numpy")
def sample_state(ts, g, pos, vel, omega, tloc, friction):
    """Sums at local time ts without changing the state.

    Returns (sum z (m), sum v_z (m/s), sum |v|^2 (m^2/s^2), sum |omega|^2 (1/s^2)).
    """
    sz = 0.0
    svz = 0.0
    sv2 = 0.0
    sw2 = 0.0
    for k in range(pos.shape[0]):
        dt = ts - tloc[k]
        vz = vel[k, 2] - g * dt
        sz += pos[k, 2] + (vel[k, 2] - 0.5 * g * dt) * dt
        svz += vz
        sv2 += vel[k, 0] * vel[k, 0] + vel[k, 1] * vel[k, 1] + vz * vz
        if friction:
            sw2 += omega[k, 0] * omega[k, 0] + omega[k, 1] * omega[k, 1] + omega[k, 2] * omega[k, 2]
    return sz, svz, sv2, sw2


@njit(cache=True, inline="always", error_model="numpy")
def _record_samples(ks, t, samples, grains, tally, g, friction):
    """Record the samples whose times lie at or before t (the next event), from number ks
    on; returns the number of samples recorded."""
    while ks < samples.t.shape[0] and samples.t[ks] <= t:
        sz, svz, sv2, sw2 = sample_state(samples.t[ks], g, grains.pos, grains.vel, grains.omega,
                                         grains.tloc, friction)
        samples.z[ks] = sz
        samples.vz[ks] = svz
        samples.v2[ks] = sv2
        samples.w2[ks] = sw2
        for q in range(N_COUNTS):     # element by element: a slice copy needs the NRT
            samples.counts[ks, q] = tally.counts[q]
        for q in range(N_ACC):
            samples.acc[ks, q] = tally.acc[q]
        ks += 1
    return ks


@njit(cache=True, inline="always", error_model="numpy")
def pair_collision(i, j, t, number, params, grains, events, tally, friction):
    """Event source "pair": i (at t) collides with j at time t (docs/physics.md §3.3): the
    contact normal at the minimum image, the collision rule (TC model: elastic if either
    collided less than t_c ago), the virial and the energy lost, the collapse streaks and
    stamps. Returns True when either grain has collapsed (module docstring)."""
    fp, ip = params.fp, params.ip
    pos, vel, omega, tlast = grains.pos, grains.vel, grains.omega, grains.tlast
    counts, acc = tally.counts, tally.acc
    radius = fp[F_RADIUS]
    tc_pp = fp[F_TC_PP]
    advance(j, t, fp[F_G], pos, vel, grains.tloc)
    dx = _minimum_image(pos[i, 0] - pos[j, 0], ip[I_PERIODIC_X] != 0, fp[F_LX])
    dy = _minimum_image(pos[i, 1] - pos[j, 1], ip[I_PERIODIC_Y] != 0, fp[F_LY])
    dz = _minimum_image(pos[i, 2] - pos[j, 2], ip[I_PERIODIC_Z] != 0, fp[F_LZ])
    inv = 1.0 / math.sqrt(dx * dx + dy * dy + dz * dz)
    nx, ny, nz = dx * inv, dy * inv, dz * inv
    elastic = tc_pp > 0.0 and (t - tlast[i] < tc_pp or t - tlast[j] < tc_pp)
    v0x, v0y, v0z = vel[i, 0], vel[i, 1], vel[i, 2]
    v1x, v1y, v1z = vel[j, 0], vel[j, 1], vel[j, 2]
    w0x = w0y = w0z = w1x = w1y = w1z = 0.0
    if friction:
        w0x, w0y, w0z = omega[i, 0], omega[i, 1], omega[i, 2]
        w1x, w1y, w1z = omega[j, 0], omega[j, 1], omega[j, 2]
    collide_pair(vel, omega, i, j, nx, ny, nz, radius, params.pp, elastic)
    acc[A_VIRIAL] += fp[F_DIAM] * ((vel[i, 0] - v0x) * nx + (vel[i, 1] - v0y) * ny
                                   + (vel[i, 2] - v0z) * nz)
    rot = Q_INERTIA * radius * radius
    acc[A_PAIR_LOSS] -= (
        _energy_change(i, vel, omega, v0x, v0y, v0z, w0x, w0y, w0z, rot, friction)
        + _energy_change(j, vel, omega, v1x, v1y, v1z, w1x, w1y, w1z, rot, friction))
    if elastic:
        counts[C_TC_ELASTIC] += 1
    counts[EV_PAIR] += 1
    limit_dt, max_streak = fp[F_COLLAPSE_DT], ip[I_COLLAPSE_STREAK]
    si = _collapsing(i, t, tlast, grains.streak, limit_dt)
    sj = _collapsing(j, t, tlast, grains.streak, limit_dt)
    tlast[i] = t
    tlast[j] = t
    events.stamp[i] = number
    events.stamp[j] = number
    if si > max_streak or sj > max_streak:
        counts[C_COLLAPSE_I] = i
        counts[C_COLLAPSE_J] = j
        return True
    return False


@njit(cache=True, inline="always", error_model="numpy")
def side_wall_contact(code):
    """Event source "side wall" (partner code 0..3: x = 0, x = Lx, y = 0, y = Ly): the
    wall's inward unit normal, its vertical velocity (at rest, m/s) and its partner label."""
    sign = 1.0 if (code & 1) == 0 else -1.0
    if code < 2:
        return sign, 0.0, 0.0, 0.0, PARTNER_WALL
    return 0.0, sign, 0.0, 0.0, PARTNER_WALL


@njit(cache=True, inline="always", error_model="numpy")
def plate_contact(t, fp):
    """Event source "plate" at time t: normal +z, the plate's velocity a0 omega0 cos(omega0 t)
    (m/s), its partner label."""
    return 0.0, 0.0, 1.0, fp[F_A0] * fp[F_OMEGA0] * math.cos(fp[F_OMEGA0] * t), PARTNER_PLATE


@njit(cache=True, inline="always", error_model="numpy")
def lid_contact():
    """Event source "lid": normal -z, at rest, its partner label."""
    return 0.0, 0.0, -1.0, 0.0, PARTNER_LID


@njit(cache=True, inline="always", error_model="numpy")
def wall_collision(i, etype, t, number, nx, ny, nz, wz, partner, params, grains, events, tally,
                   friction):
    """The collision of i (at t) with an infinite-mass partner of inward normal n moving at
    (0, 0, wz) (a side wall, the plate or the lid: ``etype``, its ``*_contact``): the wall
    rule (TC model: elastic if i collided less than t_c ago), the energy and impulse
    accumulators of that partner, the collapse streak and stamp. Returns True when i has
    collapsed."""
    fp, ip = params.fp, params.ip
    vel, omega, tlast = grains.vel, grains.omega, grains.tlast
    counts, acc = tally.counts, tally.acc
    radius = fp[F_RADIUS]
    tc_pw = fp[F_TC_PW]
    elastic = tc_pw > 0.0 and t - tlast[i] < tc_pw
    v0x, v0y, v0z = vel[i, 0], vel[i, 1], vel[i, 2]
    w0x = w0y = w0z = 0.0
    if friction:
        w0x, w0y, w0z = omega[i, 0], omega[i, 1], omega[i, 2]
    collide_wall(vel, omega, i, nx, ny, nz, 0.0, 0.0, wz, radius, params.pw, elastic)
    rot = Q_INERTIA * radius * radius
    acc[WALL_ENERGY_SLOT[etype - 1]] += WALL_ENERGY_SIGN[etype - 1] * _energy_change(
        i, vel, omega, v0x, v0y, v0z, w0x, w0y, w0z, rot, friction)
    acc[WALL_IMPULSE_SLOT[etype - 1]] += vel[i, 2] - v0z
    if elastic:
        counts[C_TC_ELASTIC] += 1
    counts[etype] += 1
    si = _collapsing(i, t, tlast, grains.streak, fp[F_COLLAPSE_DT])
    tlast[i] = t
    events.stamp[i] = number
    if si > ip[I_COLLAPSE_STREAK]:
        counts[C_COLLAPSE_I] = i
        counts[C_COLLAPSE_J] = partner
        return True
    return False


@njit(cache=True, inline="always", error_model="numpy")
def list_rebuild(i, params, grains, lists, tally):
    """Event source "list rebuild": i (at t) has left the skin around its list centre; its
    neighbour list is rebuilt around it (particles.neighbours). False when the lists need
    more slots (particles.neighbours.relist: grow them and call again)."""
    if not relist(i, params.fp, params.ip, grains.pos, grains.vel, lists.cen, lists.image,
                  lists.cell, lists.cxyz, lists.head, lists.nxt, lists.prv, lists.nbr,
                  lists.back, lists.nnbr):
        return False
    tally.counts[EV_LIST] += 1
    return True


# NO_NRT: no reference counting of the arrays (particles.jit)
@njit(cache=True, error_model="numpy", fastmath=FASTMATH, **NO_NRT)
def run_chunk(params, grains, lists, events, tally, samples, t_stop, max_events, friction):
    """Process events up to t_stop (local clock, s) or max_events; record samples.

    Samples: for each ``samples.t[k]`` (ascending, local s) reached before the next event,
    ``samples.z[k]`` = sum of z (m), ``.vz[k]`` = sum of v_z (m/s), ``.v2[k]`` = sum
    |v|^2 (m^2/s^2), ``.w2[k]`` = sum |omega|^2 (only with friction), ``.counts[k]`` and
    ``.acc[k]`` = ``tally.counts`` and ``tally.acc`` at that time.
    ``tally.serial[0]``: the number of the last event processed (module docstring).
    ``tally.pend``: a step left unfinished at STATUS_GROW, done first (module docstring).
    Returns (status, samples recorded, events processed).
    """
    g = params.fp[F_G]
    times, tree, ev_type, ev_partner = events.times, events.tree, events.ev_type, events.ev_partner
    pend = tally.pend
    ks = 0
    n_events = 0
    number = tally.serial[0]           # of the last event processed
    while True:
        if pend[0] == PEND_NONE:
            i = tree[1]
            t = times[i]
            ks = _record_samples(ks, t, samples, grains, tally, g, friction)
            if t >= t_stop:
                tally.serial[0] = number
                return STATUS_DONE, ks, n_events
            if n_events >= max_events:
                tally.serial[0] = number
                return STATUS_MAX_EVENTS, ks, n_events
            n_events += 1
            number += 1
            etype = ev_type[i]
            if etype == EV_PAIR and events.stamp[ev_partner[i]] > events.pstamp[i]:
                # stale: the partner has collided since i's prediction
                tally.counts[C_INVALID] += 1
                if reselect(i, params, grains, events):
                    continue
                etype = EV_NONE          # nothing to apply: predict i again
            second = -1          # the partner of a pair collision, predicted after i
            collapsed = False
            advance(i, t, g, grains.pos, grains.vel, grains.tloc)

            if etype == EV_PAIR:
                second = ev_partner[i]
                collapsed = pair_collision(i, second, t, number, params, grains, events, tally,
                                           friction)
            elif etype == EV_LIST:
                if not list_rebuild(i, params, grains, lists, tally):
                    pend[0], pend[1], pend[2], pend[3] = PEND_RELIST, i, -1, 0
                    tally.serial[0] = number
                    return STATUS_GROW, ks, n_events
            elif etype == EV_RECHECK:
                tally.counts[EV_RECHECK] += 1
            elif etype != EV_NONE:
                if etype == EV_WALL:
                    nx, ny, nz, wz, partner = side_wall_contact(ev_partner[i])
                elif etype == EV_PLATE:
                    nx, ny, nz, wz, partner = plate_contact(t, params.fp)
                else:
                    nx, ny, nz, wz, partner = lid_contact()
                collapsed = wall_collision(i, etype, t, number, nx, ny, nz, wz, partner, params,
                                           grains, events, tally, friction)
        else:
            # the step an earlier call left unfinished (STATUS_GROW), from the same state
            i, second, collapsed = pend[1], pend[2], pend[3] != 0
            t = grains.tloc[i]
            if pend[0] == PEND_RELIST:
                if not list_rebuild(i, params, grains, lists, tally):
                    return STATUS_GROW, ks, n_events
            pend[0] = PEND_NONE

        # one (inlined) prediction site: i, then the partner of a pair collision
        k = i
        while k >= 0:
            if not predict(k, t, number, params, grains, lists, events):
                pend[0], pend[1], pend[2], pend[3] = PEND_PREDICT, k, (second if k != second else -1), collapsed
                tally.serial[0] = number
                return STATUS_GROW, ks, n_events
            k = second if k != second else -1
        if collapsed:
            tally.acc[A_COLLAPSE_T] = t
            tally.serial[0] = number
            return STATUS_COLLAPSE, ks, n_events


@njit(cache=True, error_model="numpy")
def synchronize(t, g, pos, vel, tloc):
    """Move every particle to the common time t (s)."""
    for i in range(pos.shape[0]):
        advance(i, t, g, pos, vel, tloc)
