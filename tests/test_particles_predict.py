"""Event-time predictors against direct solutions and a brute-force scan (docs/physics.md §3.1)."""

import math

import numpy as np
import pytest
from numba import njit

from particles import predict as pr
from particles.system import PLATE_MAXIT

G, A0, F0, R = 9.81, 4e-3, 55.7, 0.5e-3
OMEGA0 = 2 * math.pi * F0
CURV = G + A0 * OMEGA0**2
TOL = 1e-11 * 2 * R


@njit(cache=True)
def _scan_and_find(z, vz, t, horizon, steps):
    """For each state: (root found by plate_time, flag, first scan point with f <= 0)."""
    n = z.shape[0]
    found = np.empty(n)
    flag = np.empty(n, np.int64)
    scan = np.empty(n)
    for k in range(n):
        # as the engine does: a stop at the iteration cap (flag -1) is predicted again from s
        start = 0.0
        while True:
            zs = z[k] + vz[k] * start - 0.5 * G * start * start
            vs = vz[k] - G * start
            s, f_ = pr.plate_time(zs, vs, t[k] + start, horizon[k] - start, G, A0, OMEGA0, R,
                                  CURV, TOL, PLATE_MAXIT)
            if f_ != -1:
                break
            start += s
        found[k] = start + s
        flag[k] = f_
        scan[k] = np.inf
        h = horizon[k] / steps
        for m in range(steps + 1):
            g, _ = pr.plate_gap(z[k], vz[k], m * h, t[k], G, A0, OMEGA0, R)
            if g <= 0.0:
                scan[k] = m * h
                break
    return found, flag, scan


def _random_plate_states(n, seed):
    rng = np.random.default_rng(seed)
    z = R + rng.uniform(-A0, A0 + 6e-3, n)          # from below the plate's top to 6 mm above
    vz = rng.uniform(-2.0, 2.0, n)
    t = rng.uniform(0, 1 / F0, n)
    horizon = rng.uniform(1e-4, 0.05, n)
    # start outside the plate (the overlapping starts are tested separately)
    f0 = z - R - A0 * np.sin(OMEGA0 * t)
    keep = f0 > 0
    return z[keep], vz[keep], t[keep], horizon[keep]


@pytest.mark.parametrize("n_states, steps", [
    (20_000, 2000), pytest.param(100_000, 5000, marks=pytest.mark.slow)])
def test_plate_root_never_later_than_brute_force_scan(n_states, steps):
    z, vz, t, horizon = _random_plate_states(n_states, seed=3)
    found, flag, scan = _scan_and_find(z, vz, t, horizon, steps)
    hit = flag == 1
    # never later than the first scan point inside the plate
    assert (found[np.isfinite(scan)] <= scan[np.isfinite(scan)] + 1e-15).all()
    # every scan hit is found (the finder never reports "no collision" when there is one)
    assert hit[np.isfinite(scan)].all()
    # a found root is a root: gap within the tolerance, approaching
    ph = OMEGA0 * (t[hit] + found[hit])
    gap = z[hit] + vz[hit] * found[hit] - 0.5 * G * found[hit] ** 2 - R - A0 * np.sin(ph)
    rel_v = vz[hit] - G * found[hit] - A0 * OMEGA0 * np.cos(ph)
    assert np.abs(gap).max() <= 2 * TOL
    assert (rel_v < 0).all()
    assert hit.sum() > 0.2 * len(z) and (~hit).sum() > 0.05 * len(z)   # both cases are tested


def test_plate_overlapping_states_follow_bannerman():
    # overlapping by round-off and approaching: collide now; receding: no collision now
    t = 0.3 / F0
    z_plate = A0 * math.sin(OMEGA0 * t)
    w = A0 * OMEGA0 * math.cos(OMEGA0 * t)
    s, flag = pr.plate_time(z_plate + R - 1e-12, w - 0.1, t, 1.0, G, A0, OMEGA0, R, CURV, TOL, 200)
    assert (s, flag) == (0.0, 1)
    s, flag = pr.plate_time(z_plate + R - 1e-12, w + 0.5, t, 1.0, G, A0, OMEGA0, R, CURV, TOL, 200)
    assert s > 0.0


def test_fixed_plate_root_is_the_parabola_root():
    # a0 = 0: the gap is z - R + vz s - g s^2/2 exactly; first step of the bound lands on it
    z, vz = 0.02, 0.7
    s, flag = pr.plate_time(z, vz, 0.0, 10.0, G, 0.0, 0.0, R, G, TOL, 200)
    exact = (vz + math.sqrt(vz**2 + 2 * G * (z - R))) / G
    assert flag == 1 and s == pytest.approx(exact, rel=1e-12)


def test_pair_time_is_the_first_contact():
    rng = np.random.default_rng(5)
    d = 1e-3
    for _ in range(2000):
        dr = rng.uniform(-3e-3, 3e-3, 3)
        dv = rng.normal(size=3)
        if np.dot(dr, dr) <= d * d:
            continue
        s = pr.pair_time(*dr, *dv, d * d, np.inf)
        # roots of |dr + dv s|^2 = d^2
        a, b, c = np.dot(dv, dv), 2 * np.dot(dr, dv), np.dot(dr, dr) - d * d
        disc = b * b - 4 * a * c
        exact = (-b - math.sqrt(disc)) / (2 * a) if disc > 0 and b < 0 else math.inf
        assert s == pytest.approx(exact, rel=1e-9)
        # the horizon only cuts roots beyond it
        assert pr.pair_time(*dr, *dv, d * d, 0.5 * exact) == math.inf or exact == math.inf
        assert pr.pair_time(*dr, *dv, d * d, 2 * exact) == pytest.approx(exact, rel=1e-9) or exact == math.inf


def test_pair_overlapping_states_follow_bannerman():
    d = 1e-3
    assert pr.pair_time(0.999e-3, 0, 0, -1.0, 0, 0, d * d, np.inf) == 0.0      # approaching
    assert pr.pair_time(0.999e-3, 0, 0, 1.0, 0, 0, d * d, np.inf) == math.inf  # receding


def test_lid_and_rise_times_solve_their_parabolas():
    g = G
    # lid: gap - vz s + g s^2/2 = 0, first root
    gap, vz = 0.01, 1.0
    s = pr.lid_time(gap, vz, g)
    assert gap - vz * s + 0.5 * g * s * s == pytest.approx(0.0, abs=1e-15)
    assert s < vz / g                          # on the way up
    assert pr.lid_time(0.1, 1.0, g) == math.inf   # apex 51 mm below
    s = pr.rise_time(0.002, 0.5, g)
    assert 0.002 - 0.5 * s + 0.5 * g * s * s == pytest.approx(0.0, abs=1e-15)


def _first_exit_by_scan(dr, v, g, rho, steps=4000):
    """First s with |dr + v s - g s^2/2 z| >= rho: a fine scan, then bisection."""
    def path(s):
        return np.linalg.norm(dr + np.outer(s, v) - np.outer(0.5 * g * s**2, [0, 0, 1]), axis=-1)

    horizon = 1e-6
    while path(np.array([horizon]))[0] < rho and horizon < 1e3:
        horizon *= 2
    s = np.linspace(0.0, horizon, steps)
    k = int(np.argmax(path(s) >= rho))
    lo, hi = s[k - 1], s[k]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if path(np.array([mid]))[0] < rho else (lo, mid)
    return hi


def test_skin_exit_time_is_never_after_the_first_exit():
    """The list-update time: exact without gravity; under gravity never after the grain
    first leaves the skin ball (a scan of the parabola), and close to it when the motion is
    nearly straight."""
    rng = np.random.default_rng(17)
    rho = 0.2e-3
    ratios = []
    for _ in range(300):
        u = rng.normal(size=3)
        dr = u / np.linalg.norm(u) * rho * rng.uniform(0, 0.99)
        v = rng.normal(size=3) * 10 ** rng.uniform(-3, 0.5)
        exact0 = _first_exit_by_scan(dr, v, 0.0, rho)
        assert pr.skin_exit_time(*dr, *v, 0.0, rho) == pytest.approx(exact0, rel=1e-9)
        s = pr.skin_exit_time(*dr, *v, G, rho)
        exact = _first_exit_by_scan(dr, v, G, rho)
        assert 0.0 < s <= exact * (1 + 1e-12)
        ratios.append(s / exact)
    # most states move nearly straight over the skin (v^2 >> g rho): then nearly exact
    assert np.median(ratios) > 0.9


def test_tournament_tree_always_yields_the_earliest_time():
    from particles.scheduler import new_queue, update
    rng = np.random.default_rng(11)
    n = 1000
    times, tree = new_queue(n)
    for _ in range(20_000):
        i = int(rng.integers(n))
        times[i] = rng.choice([rng.uniform(0, 1), np.inf, times[tree[1]]])  # ties too
        update(times, tree, i)
        best = tree[1]
        assert times[best] == times[:n].min()
        assert best == np.flatnonzero(times == times[:n].min())[0] or times[best] == np.inf
