"""Event-time predictors: pair, side wall, lid, plate and leaving the skin (docs/physics.md §3.1).

Each function returns the time ``s >= 0`` (s) from "now" until the event, or ``inf`` if
there is none. "Now" is the common time at which the given positions and velocities hold.
Between events every sphere moves on the parabola r(s) = r + v s - (g s^2 / 2) z_hat.

Invalid states that round-off produces are handled as in Bannerman, Strobl, Formella &
Pöschel, Comp. Part. Mech. 1, 191 (2014): overlapping and approaching -> the event is now
(s = 0); overlapping and receding -> no event from this contact until the motion turns.

Plate: the gap f(s) = z(s) - R - a0 sin(omega0 (t + s)) is transcendental. With
|f''| <= K = g + a0 omega0^2, the parabola f(s0) + f'(s0) h - K h^2 / 2 is a lower bound of
f on [s0, s0 + h]; stepping to its first zero ("conservative advancement") can never jump
over a root, so the first root found is the earliest one. Near a simple root the step is
f / |f'| to first order, so the iteration converges like Newton's from the safe side.
"""

import math

from numba import njit

INF = math.inf


@njit(cache=True, inline="always", error_model="numpy")
def pair_time(dx, dy, dz, dvx, dvy, dvz, diam2, horizon):
    """Time until |dr + dv s| = d for relative position dr and velocity dv (m, m/s).

    Gravity cancels in relative motion. Stable root c / (-b + sqrt(b^2 - v^2 c)) of
    v^2 s^2 + 2 b s + c = 0, b = dr.dv, c = |dr|^2 - d^2; 0 for overlapping spheres that
    approach (c <= 0, b < 0); inf for receding spheres, for a miss (b^2 - v^2 c <= 0) and
    for a root at or beyond ``horizon`` (s). Written without branches (every case computed,
    one selected): the cases are unpredictable for the CPU, the arithmetic is cheap.
    """
    b = dx * dvx + dy * dvy + dz * dvz
    c = dx * dx + dy * dy + dz * dz - diam2
    v2 = dvx * dvx + dvy * dvy + dvz * dvz
    disc = b * b - v2 * c
    s = c / (math.sqrt(max(disc, 0.0)) - b)
    s = s if c > 0.0 else 0.0
    return s if (b < 0.0 and disc > 0.0 and s < horizon) else INF


@njit(cache=True, inline="always", error_model="numpy")
def linear_wall_time(gap, approach_speed):
    """Time until a gap (m) closing at ``approach_speed`` (m/s, > 0 closing) reaches zero."""
    if approach_speed <= 0.0:
        return INF
    if gap <= 0.0:
        return 0.0
    return gap / approach_speed


@njit(cache=True, inline="always", error_model="numpy")
def lid_time(gap, vz, g):
    """Time until the top of a sphere reaches a fixed lid; gap = H - R - z (m).

    Solves gap - vz s + g s^2 / 2 = 0 for the first (rising) root: :func:`rise_time`.
    """
    return rise_time(gap, vz, g)


@njit(cache=True, inline="always", error_model="numpy")
def rise_time(h, vz, g):
    """Time until a height difference h = z_b - z > 0 is climbed (rising root), else inf."""
    if vz <= 0.0:
        return INF
    if h <= 0.0:
        return 0.0
    disc = vz * vz - 2.0 * g * h
    if disc < 0.0:
        return INF
    return 2.0 * h / (vz + math.sqrt(disc))


@njit(cache=True, inline="always", error_model="numpy")
def plate_gap(z, vz, s, t, g, a0, omega0, radius):
    """Gap f(s) = z + vz s - g s^2/2 - R - a0 sin(omega0 (t + s)) (m) and f'(s) (m/s)."""
    ph = omega0 * (t + s)
    f = z + vz * s - 0.5 * g * s * s - radius - a0 * math.sin(ph)
    fp = vz - g * s - a0 * omega0 * math.cos(ph)
    return f, fp


@njit(cache=True, error_model="numpy")
def plate_time(z, vz, t, horizon, g, a0, omega0, radius, curv, tol, maxit):
    """First time s in [0, horizon] at which the sphere meets the plate while approaching.

    z, vz: the sphere's height (m) and vertical velocity (m/s) at local clock time t (s);
    curv = g + a0 omega0^2 bounds |f''|; tol (m) is the gap accepted as contact.
    Returns (s, found): found = 1 for a collision at s, 0 for no collision up to the
    horizon (s = inf), -1 when the iteration cap was reached at s without a root — the
    caller then re-predicts from s, which is safe because no root lies before s.
    """
    # a concave z(s) has its minimum over [0, horizon] at an end point: skip when the
    # sphere stays above the plate's highest position
    if horizon < INF:
        z_end = z + vz * horizon - 0.5 * g * horizon * horizon
        if min(z, z_end) - radius > a0 + tol:
            return INF, 0
    s = 0.0
    for _ in range(maxit):
        f, fp = plate_gap(z, vz, s, t, g, a0, omega0, radius)
        touching = f <= tol
        if touching:
            if fp < 0.0:
                return s, 1
            f = max(f, 0.0)
        root = math.sqrt(fp * fp + 2.0 * curv * f)
        if fp >= 0.0:
            step = (fp + root) / curv
        else:
            step = 2.0 * f / (root - fp)
        if touching:
            # receding while touching (f' >= 0 tiny): move on by at least a round-off step
            step = max(step, 1e-13 * (abs(s) + abs(t)) + 1e-300)
        s += step
        if s > horizon:
            return INF, 0
    return s, -1


@njit(cache=True, inline="always", error_model="numpy")
def plate_clear_time(z, vz, g, radius, a0, tol):
    """A time s (s) before which the sphere cannot meet the plate: until its bottom comes
    down to the plate's highest position a0 + tol (m), the descending root of
    h + vz s - g s^2/2 = 0 with h = z - R - a0 - tol (0 if h <= 0; inf if it never comes down),
    in the form without cancellation for either sign of vz.
    """
    h = z - radius - a0 - tol
    if h <= 0.0:
        return 0.0
    q = math.sqrt(vz * vz + 2.0 * g * h)
    return 2.0 * h / (q - vz) if vz < 0.0 else (vz + q) / g


@njit(cache=True, inline="always", error_model="numpy")
def _line_exit_time(dx, dy, dz, vx, vy, vz, radius):
    """Time until dr + v s leaves the ball |.| < radius around 0 (s; 0 if outside, inf if v = 0).

    The positive root of v^2 s^2 + 2 b s + c = 0, b = dr.v, c = |dr|^2 - radius^2 < 0, in the
    form without cancellation for either sign of b.
    """
    c = dx * dx + dy * dy + dz * dz - radius * radius
    if c >= 0.0:
        return 0.0
    v2 = vx * vx + vy * vy + vz * vz
    if v2 == 0.0:
        return INF
    b = dx * vx + dy * vy + dz * vz
    q = math.sqrt(b * b - v2 * c)
    return (q - b) / v2 if b < 0.0 else -c / (b + q)


@njit(cache=True, inline="always", error_model="numpy")
def skin_exit_time(dx, dy, dz, vx, vy, vz, g, rho):
    """A time s (s) before which the parabola dr + v s - (g s^2/2) z_hat stays in |.| < rho.

    dr (m): position relative to the list centre; v (m/s); g (m/s^2); rho = skin/2 (m).
    Exact for g = 0 (a straight line). Under gravity a lower bound of the first exit time
    (conservative: the neighbour-list update then comes early, never late), from
    |dr + v s - (g s^2/2) z_hat| <= |dr + v s| + g s^2/2 and the larger of two safe times:
    the straight line's exit from the ball of radius rho - g s0^2/2, where s0 is its exit
    from the ball of radius rho (valid while g s0^2/2 < rho - |dr|), and the smaller of the
    line's exit from radius (rho + |dr|)/2 and the time g s^2/2 takes to reach (rho - |dr|)/2.
    """
    s0 = _line_exit_time(dx, dy, dz, vx, vy, vz, rho)
    if g == 0.0 or s0 == 0.0:
        return s0
    room = rho - math.sqrt(dx * dx + dy * dy + dz * dz)
    drop = 0.5 * g * s0 * s0
    refined = _line_exit_time(dx, dy, dz, vx, vy, vz, rho - drop) if drop < room else 0.0
    split = min(_line_exit_time(dx, dy, dz, vx, vy, vz, rho - 0.5 * room), math.sqrt(room / g))
    return max(refined, split)
