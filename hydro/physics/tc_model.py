"""The TC model of the particle engine in the continuum: the share of collisions that stay
inelastic (Luding & McNamara, Granular Matter 1, 113 (1998); docs/physics.md §3.5, §4.8).

Units: n in m⁻³, T in J, m in kg, d in m, p in Pa, perimeter_over_area in m⁻¹, t_c in s;
rates in s⁻¹; fractions dimensionless.

The rule (particles/event_loop.py): a pair collision is elastic (and frictionless) when
either partner collided — with a grain, a side wall or the plate — less than t_c ago; a wall
or plate impact is elastic when the grain did.

Derivation. Let each grain collide as a Poisson process of rate ν (every kind of collision
counts, since each resets the grain's clock). At one of its collisions, the time since the
grain's previous collision is the preceding interval of a Poisson process, exponential
with mean 1/ν, so P(older than t_c) = exp(−ν t_c). The two partners of a pair collision
are taken as independent (their histories meet only at this collision), so

    pair collisions:  P(inelastic) = exp(−2 ν t_c),      wall impacts: P(inelastic) = exp(−ν t_c).

An elastic collision loses no energy, so the mean energy lost per collision — the cooling
rate ζ with every part of ε_eff (normal and frictional), the side-wall loss Q_side and the
plate's loss term — is multiplied by this probability; at the plate the elastic share of
impacts gains energy as a wall with e_w = 1 (:mod:`hydro.fv_operator`). t_c = 0 gives
exactly 1.

The rate ν per grain is the Enskog pair rate plus the side-wall impact rate:

    ω = 4 √π n d² χ √(T/m)                        (Enskog, docs/physics.md §3.6; checked by the
                                                    particle tests),
    ν_side = (P/A) (p/(n T)) √(T/(2π m))           (the wall flux n_w √(T/(2πm)) with the contact
                                                    density n_w = p/T, over the wall area P dz
                                                    shared by the n A dz grains of a slab).

Neglected: correlated recollisions in the dense plug (which the engine's rule catches more
often than a Poisson process would) — so the elastic share predicted here is a lower bound
of the engine's; compare ``inelastic_pair_fraction`` with the run file's tc_elastic_fraction.
"""

from __future__ import annotations

import math

from numba import njit

_SQRT_PI = math.sqrt(math.pi)


@njit(cache=True, error_model="numpy")
def collision_rate_scalar(n, T, m, d, chi_, p, perimeter_over_area):
    """ν = 4√π n d² χ √(T/m) + (P/A) (p/(nT)) √(T/(2πm)): collisions per grain per second (s⁻¹)."""
    speed = math.sqrt(T / m)
    pair = 4.0 * _SQRT_PI * n * d * d * chi_ * speed
    side = perimeter_over_area * p / (n * T) * speed / math.sqrt(2.0 * math.pi)
    return pair + side


@njit(cache=True, error_model="numpy")
def inelastic_pair_fraction_scalar(rate, tc):
    """exp(−2 ν t_c): the share of pair collisions the TC model leaves inelastic."""
    return math.exp(-2.0 * rate * tc)


@njit(cache=True, error_model="numpy")
def inelastic_wall_fraction_scalar(rate, tc):
    """exp(−ν t_c): the share of wall (and plate) impacts the TC model leaves inelastic."""
    return math.exp(-rate * tc)
