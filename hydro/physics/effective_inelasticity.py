"""Effective inelasticity ε_eff(T) of a velocity-dependent restitution law, averaged over
the impact speeds of a Maxwellian gas, for the continuum's cooling (docs/physics.md §4.6).

Units: temperature T in J (energy units, T = m⟨c²⟩/3), grain mass m in kg, speeds in m/s;
ε_eff is dimensionless. All functions are vectorised over ``temperature``.

Derivation. In a Maxwellian gas at temperature T:

- particle–particle: the relative velocity of two grains is Gaussian with variance 2T/m
  per component (reduced mass m/2). Collisions with normal n̂ happen at a rate ∝ the
  normal approach speed g, so the normal impact speed of colliding pairs is distributed as
  g e^(−m g²/(4T)); the energy lost per collision is (m/4)(1 − e(g)²) g²;
- wall at rest: a grain's velocity normal to the wall is Gaussian with variance T/m and
  grains hit the wall at a rate ∝ their normal speed v, so impact speeds are distributed
  as v e^(−m v²/(2T)); the energy lost per impact is (m/2)(1 − e(v)²) v².

In both cases the rate of energy loss is that of a constant law with ε = 1 − e² = 1 times

    ε_eff(T) = ∫₀^∞ (1 − e(g)²) g³ e^(−g²/s²) dg / ∫₀^∞ g³ e^(−g²/s²) dg,
    s² = 4T/m (particle–particle),  s² = 2T/m (wall),

and for a constant law ε_eff = 1 − r₀² exactly.

Closed form for the power law e(g) = max(r_min, 1 − c g^p), c = (1 − r̄)/v̄^p. The cap
applies above g* = ((1 − r_min)/c)^(1/p); with x* = (g*/s)² and the regularised
incomplete gamma functions P(a, x) (lower) and Q(a, x) = 1 − P(a, x), using
∫₀^{g*} g^(3+k) e^(−g²/s²) dg = ½ s^(4+k) Γ(2 + k/2) P(2 + k/2, x*),

    ε_eff = 2 c s^p Γ(2 + p/2) P(2 + p/2, x*) − c² s^(2p) Γ(2 + p) P(2 + p, x*)
            + (1 − r_min²) Q(2, x*),                      Q(2, x) = (1 + x) e^(−x).

Without the cap (x* → ∞) this is 2 c Γ(2 + p/2) s^p − c² Γ(2 + p) s^(2p): ε_eff → 0 as
T → 0, and with the cap ε_eff → 1 − r_min² as T → ∞.
"""

import numpy as np
from scipy.special import gamma, gammainc, gammaincc, roots_legendre

#: s² = SPEED_SCALE[partner] · T / m
SPEED_SCALE = {"particle": 4.0, "wall": 2.0}

#: Quadrature cut-off in g/s: the neglected tail ∝ (1 + x) e^(−x) at x = 64 is < 1e-26.
_S_MAX = 8.0


def _speed_scale(temperature, mass, partner):
    """s = sqrt(κ T / m), m/s, with κ = 4 (pairs) or 2 (wall)."""
    if partner not in SPEED_SCALE:
        raise ValueError(f"partner = {partner!r}; allowed: 'particle' or 'wall'")
    return np.sqrt(SPEED_SCALE[partner] * np.asarray(temperature, dtype=float) / mass)


def effective_inelasticity(temperature, mass, restitution, partner="particle"):
    """ε_eff(T) of an ``lfo.core.scene.Restitution`` law, exact (closed form, module docstring).

    ``restitution.r_min = None`` means the power law without its cap.
    """
    s = _speed_scale(temperature, mass, partner)
    if restitution.law == "constant":
        return np.full_like(s, 1.0 - restitution.r0 ** 2)
    p = restitution.exponent
    c = (1.0 - restitution.r_bar) / restitution.v_bar ** p
    r_min = restitution.r_min
    if r_min is None:
        x_cap = np.full_like(s, np.inf)
        cap_term = 0.0
    else:
        g_cap = (max(1.0 - r_min, 0.0) / c) ** (1.0 / p)
        with np.errstate(divide="ignore"):
            x_cap = (g_cap / s) ** 2
        cap_term = (1.0 - r_min ** 2) * gammaincc(2.0, x_cap)
    linear = 2.0 * c * s ** p * gamma(2.0 + p / 2) * gammainc(2.0 + p / 2, x_cap)
    quadratic = c ** 2 * s ** (2 * p) * gamma(2.0 + p) * gammainc(2.0 + p, x_cap)
    return linear - quadratic + cap_term


def effective_restitution(temperature, mass, restitution, partner="particle"):
    """The constant restitution with the same cooling, sqrt(1 − ε_eff(T))."""
    return np.sqrt(1.0 - effective_inelasticity(temperature, mass, restitution, partner))


def effective_inelasticity_quadrature(temperature, mass, coefficient, partner="particle",
                                      kink_speed=None, nodes=64):
    """ε_eff(T) of any vectorised law ``coefficient(v_n)`` by Gauss–Legendre quadrature.

    In the variable u = g/s, ε_eff = 2 ∫₀^∞ (1 − e(s u)²) u³ e^(−u²) du, integrated on
    [0, u_k] and [u_k, 8] with u_k = kink_speed/s (a speed, m/s, where the law has a kink,
    e.g. the power law's cap; None if smooth). For laws with no closed form, and as an
    independent check of :func:`effective_inelasticity`.
    """
    s = np.atleast_1d(_speed_scale(temperature, mass, partner))[:, None]
    u_kink = np.full_like(s, _S_MAX)
    if kink_speed is not None:
        with np.errstate(divide="ignore"):
            u_kink = np.minimum(kink_speed / s, _S_MAX)
    x, w = roots_legendre(nodes)
    total = np.zeros(s.shape[0])
    for lo, hi in ((np.zeros_like(s), u_kink), (u_kink, np.full_like(s, _S_MAX))):
        u = lo + (hi - lo) * (x + 1.0) / 2.0
        weight = w * (hi - lo) / 2.0
        integrand = (1.0 - np.asarray(coefficient(s * u)) ** 2) * u ** 3 * np.exp(-u ** 2)
        total += 2.0 * np.sum(weight * integrand, axis=1)
    return total.reshape(np.shape(temperature))
