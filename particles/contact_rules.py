"""Collision rules of the event-driven engine: restitution laws and the Walton-type
frictional collision of equal hard spheres, with each other and with infinite-mass walls.

Everything here is plain float math compiled with numba (``@njit(cache=True)``); the hot
functions allocate nothing. A contact law is passed to them as one float64 row ``p`` of
length :data:`N_CONTACT_PARAMS`, built once per scene by :func:`contact_params`; its
entries are addressed by the module constants :data:`LAW`, :data:`R0`, ... .

Units: SI. Velocities in m/s, angular velocities in rad/s, the radius in m; grain masses
cancel (equal spheres, walls of infinite mass), so none is passed.

Sources and derivations (docs/physics.md §3.3–3.4; Walton, in *Particulate two-phase flow*, 1993;
Luding, Huthmann, McNamara & Zippelius, PRE 58, 3416 (1998), eq. 2-7):

Pair (equal spheres i, j, mass m, moment of inertia I = q m R², q = 2/5),
n̂ = (r_i − r_j)/|r_i − r_j|. The contact point of i is r_i − R n̂, that of j is r_j + R n̂,
so the relative velocity of the two surfaces at the contact is

    g = v_i − v_j − R (ω_i + ω_j) × n̂,   g_n = (g·n̂) n̂,   g_t = g − g_n.

An impulse J on i (−J on j) at the contact changes v_i by J/m, v_j by −J/m and both
angular velocities by the same −(n̂ × J)/(q m R); hence Δg_n = 2 J_n/m and
Δg_t = 2 (1 + 1/q) J_t/m. Imposing g_n' = −e g_n and g_t' = −β g_t gives

    v_i' = v_i − ½ (1 + e) g_n − q (1 + β) / (2 (1 + q)) g_t,   v_j' = v_j − (same),
    ω_{i,j}' = ω_{i,j} + (1 + β) / (2 R (1 + q)) n̂ × g_t,

and the Coulomb bound |J_t| ≤ μ |J_n| gives

    β = min(β₀, −1 + μ (1 + e)(1 + 1/q) |g_n| / |g_t|).

Wall (derived here, same steps): an infinite-mass wall moving with velocity W, n̂ pointing
from the wall into the particle, contact point r_i − R n̂. The wall's velocity is not
changed by J, so Δg_n = J_n/m, Δg_t = (1 + 1/q) J_t/m (reduced mass m instead of m/2):

    g = v_i − W − R ω_i × n̂,
    v_i' = v_i − (1 + e) g_n − q (1 + β) / (1 + q) g_t,
    ω_i' = ω_i + (1 + β) / (R (1 + q)) n̂ × g_t,

with the same β (the factor 2 cancels in |J_t| ≤ μ |J_n|). In the wall's frame the
kinetic plus rotational energy does not increase for 0 ≤ e ≤ 1, −1 ≤ β ≤ 1.

Normal restitution: the law of :mod:`lfo.core.contact_law` (its one written form,
:func:`~lfo.core.contact_law.power_restitution`, compiled here), evaluated at the normal impact
speed v_n = −g·n̂ > 0 (m/s).

TC model (Luding & McNamara, Granular Matter 1, 113 (1998)): when the engine decides that
either partner collided less than t_c ago it passes ``elastic=True``, which makes the
collision perfectly elastic and frictionless (e = 1, no tangential impulse; docs/physics.md §3.5).
"""

import math

import numpy as np
from numba import njit

from lfo.core.contact_law import Q_INERTIA, power_restitution
from lfo.core.errors import SceneError

# Indices into a contact parameter row.
LAW = 0          # 0.0 constant, 1.0 power
R0 = 1           # constant law: r0
R_BAR = 2        # power law: r̄ at v̄
V_BAR = 3        # power law: v̄, m/s
EXPONENT = 4     # power law: p
R_MIN = 5        # power law: lower cap
MU = 6           # Coulomb friction coefficient μ
BETA0 = 7        # tangential restitution β₀ (sticking limit), −1 ≤ β₀ ≤ 1
TC = 8           # TC-model time t_c, s (0 = off); used by the engine, not here
N_CONTACT_PARAMS = 9

LAW_CONSTANT = 0.0
LAW_POWER = 1.0

_LAW_CODES = {"constant": LAW_CONSTANT, "power": LAW_POWER}


def contact_params(contact_law):
    """The float64 parameter row of an ``lfo.core.scene.ContactLaw`` (docs/interfaces.md).

    Power-law entries are NaN for a constant law and vice versa, so that using the wrong
    one shows up as NaN rather than as a plausible number.
    """
    rest = contact_law.restitution
    if rest.law not in _LAW_CODES:
        raise SceneError(
            f"restitution law {rest.law!r} is not allowed; use 'constant' or 'power'"
        )
    p = np.full(N_CONTACT_PARAMS, np.nan, dtype=np.float64)
    p[LAW] = _LAW_CODES[rest.law]
    if rest.law == "constant":
        p[R0] = rest.r0
    else:
        p[R_BAR] = rest.r_bar
        p[V_BAR] = rest.v_bar
        p[EXPONENT] = rest.exponent
        p[R_MIN] = rest.r_min
    p[MU] = contact_law.friction
    p[BETA0] = contact_law.tangential_restitution
    p[TC] = contact_law.tc
    return p


_power_restitution = njit(cache=True, inline="always")(power_restitution)


@njit(cache=True, inline="always")
def restitution(v_n, p):
    """Normal restitution e(v_n) (dimensionless) at normal impact speed v_n ≥ 0 (m/s)."""
    if p[LAW] == LAW_CONSTANT:
        return p[R0]
    return _power_restitution(v_n, p[R_BAR], p[V_BAR], p[EXPONENT], p[R_MIN])


@njit(cache=True, inline="always")
def _tangential_factor(gn_speed, gt_speed, e, p):
    """(1 + β) with β = min(β₀, −1 + μ (1 + e)(1 + 1/q) |g_n| / |g_t|) (Coulomb limit)."""
    coulomb = p[MU] * (1.0 + e) * (1.0 + 1.0 / Q_INERTIA) * gn_speed / gt_speed
    return min(1.0 + p[BETA0], coulomb)


@njit(cache=True, inline="always")
def _collide(vel, omega, i, j, nx, ny, nz, wvx, wvy, wvz, radius, p, elastic, share):
    """Common body of the pair (share = ½, j ≥ 0) and wall (share = 1, j < 0) rules.

    ``share`` is the fraction of the change of relative velocity carried by particle i:
    ½ for equal spheres, 1 against an infinite mass. For a pair, (wvx, wvy, wvz) are
    ignored and v_j is used; for a wall, j < 0 and the wall velocity is used.
    """
    if j >= 0:
        ux = vel[j, 0]
        uy = vel[j, 1]
        uz = vel[j, 2]
    else:
        ux = wvx
        uy = wvy
        uz = wvz
    dvx = vel[i, 0] - ux
    dvy = vel[i, 1] - uy
    dvz = vel[i, 2] - uz
    gn = dvx * nx + dvy * ny + dvz * nz   # rotation adds nothing along n̂
    v_n = -gn
    if v_n <= 0.0:
        return v_n
    e = 1.0 if elastic else restitution(v_n, p)
    # normal part: Δv_i = −share (1 + e) g_n n̂
    cn = -share * (1.0 + e) * gn
    vel[i, 0] += cn * nx
    vel[i, 1] += cn * ny
    vel[i, 2] += cn * nz
    if j >= 0:
        vel[j, 0] -= cn * nx
        vel[j, 1] -= cn * ny
        vel[j, 2] -= cn * nz
    if elastic or p[MU] == 0.0:
        return v_n
    # tangential part: g = Δv − R (ω_i + ω_j) × n̂ (ω_j = 0 for a wall)
    wx = omega[i, 0]
    wy = omega[i, 1]
    wz = omega[i, 2]
    if j >= 0:
        wx += omega[j, 0]
        wy += omega[j, 1]
        wz += omega[j, 2]
    gx = dvx - radius * (wy * nz - wz * ny)
    gy = dvy - radius * (wz * nx - wx * nz)
    gz = dvz - radius * (wx * ny - wy * nx)
    gtx = gx - gn * nx
    gty = gy - gn * ny
    gtz = gz - gn * nz
    gt_speed = math.sqrt(gtx * gtx + gty * gty + gtz * gtz)
    if gt_speed == 0.0:
        return v_n
    one_plus_beta = _tangential_factor(v_n, gt_speed, e, p)
    ct = -share * Q_INERTIA * one_plus_beta / (1.0 + Q_INERTIA)
    vel[i, 0] += ct * gtx
    vel[i, 1] += ct * gty
    vel[i, 2] += ct * gtz
    cw = share * one_plus_beta / (radius * (1.0 + Q_INERTIA))
    tx = cw * (ny * gtz - nz * gty)
    ty = cw * (nz * gtx - nx * gtz)
    tz = cw * (nx * gty - ny * gtx)
    omega[i, 0] += tx
    omega[i, 1] += ty
    omega[i, 2] += tz
    if j >= 0:
        vel[j, 0] -= ct * gtx
        vel[j, 1] -= ct * gty
        vel[j, 2] -= ct * gtz
        omega[j, 0] += tx
        omega[j, 1] += ty
        omega[j, 2] += tz
    return v_n


@njit(cache=True, inline="always")
def collide_pair(vel, omega, i, j, nx, ny, nz, radius, p, elastic):
    """Collide equal spheres i and j in place; n̂ = (r_i − r_j)/|r_i − r_j|.

    Returns the normal impact speed v_n = −g·n̂ (m/s). If v_n ≤ 0 (not approaching)
    nothing is changed. ``elastic`` (TC model) makes the collision elastic and
    frictionless. With μ = 0 the angular velocities are neither read nor written.
    """
    return _collide(vel, omega, i, j, nx, ny, nz, 0.0, 0.0, 0.0, radius, p, elastic, 0.5)


@njit(cache=True, inline="always")
def collide_wall(vel, omega, i, nx, ny, nz, wvx, wvy, wvz, radius, p, elastic):
    """Collide sphere i in place with an infinite-mass wall moving at (wvx, wvy, wvz) m/s.

    n̂ points from the wall into the particle. Returns the normal impact speed
    v_n = −(v_i − W)·n̂ (m/s); if v_n ≤ 0 nothing is changed.
    """
    return _collide(vel, omega, i, -1, nx, ny, nz, wvx, wvy, wvz, radius, p, elastic, 1.0)
