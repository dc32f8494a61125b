"""Frictional (tangential) part ε_f(T) of the effective inelasticity, for the scene's Walton
contact rule averaged over a Maxwellian gas with rotation (docs/physics.md §3.3, §4.7).

Units: T in J, grain mass m in kg, speeds in m/s; ε_f and the rotational-to-translational
temperature ratio τ = T_r/T are dimensionless. Vectorised over ``temperature``.

The contact rule (:mod:`particles.contact_rules`, Walton; Luding, Huthmann, McNamara &
Zippelius, PRE 58, 3416 (1998)) for equal spheres, I = q m R², q = 2/5: the contact velocity
g = g_n + g_t changes to g_n' = −e(v_n) g_n, g_t' = −β g_t with the Coulomb limit
1 + β = min(1 + β₀, μ (1 + e)(1 + 1/q) |g_n|/|g_t|). Write η̃ = q (1 + β)/(2 (1 + q)).

Gas. Translational velocities Maxwellian at T, angular velocities Maxwellian at T_r = τ T
(independent). For a pair, the relative velocity V has variance 2T/m per component, the
surface part W = R (ω_i + ω_j) × n̂ (tangential) 2T_r/(q m); g_t = V_t − W is Gaussian with
variance σ² = (2T/m)(1 + τ/q) per tangential component and E[V_t | g_t] = g_t/(1 + τ/q).
Collisions are weighted by the approach speed g_n. In the variables u = g_n/s (s² = 4T/m) and
w = |g_t|/(√2 σ), both distributed as 2x e^(−x²) dx over collisions, the energy changes per
collision, averaged over V_t and W at given (g_n, g_t), are (derived here from the rule's
impulses: Δv_i = −½(1 + e) g_n − η̃ g_t, I Δω = m R η̃ n̂ × g_t)

    ΔE_tr / T = −(1 − e²) u² − 4 η̃ [1 − η̃ (1 + τ/q)] w²,
    ΔE_rot / T = (4/q) [η̃² (1 + τ/q) − η̃ τ] w².

An infinite-mass wall at rest (v_n variance T/m, s² = 2T/m, W = R ω × n̂ of one grain,
η̃_wall = 2 η̃) gives exactly the same two expressions in the same variables, with s² = 2T/m.
The Coulomb ratio is |g_n|/|g_t| = u/(b w), b = √(1 + τ/q), in both cases.

The w-average is done in closed form. With the sticking-to-sliding point
w_c = μ (1 + e)(1 + 1/q) u / (b (1 + β₀)), x = w_c², η₀ = q (1 + β₀)/(2 (1 + q)):

    I₁(u) = ⟨η̃ w²⟩_w  = η₀ [1 − e^(−x) + w_c (√π/2) erfc(w_c)],
    I₂(u) = ⟨η̃² w²⟩_w = η₀² [1 − e^(−x)],

(sticking for w < w_c, η̃ = η₀; sliding for w > w_c, η̃ = η₀ w_c/w). The u-average ⟨·⟩ is
Gauss–Legendre on [0, u_cap] and [u_cap, 8] (u_cap: the power law's cap r_min, a kink).

Rotational temperature: its own steady balance, ⟨ΔE_rot⟩ = 0, i.e. (1 + τ/q) ⟨I₂⟩ = τ ⟨I₁⟩,
solved for τ ∈ [0, 1] (bisection; the left side wins at τ = 0, the right side at τ = 1) with
the pair law — the grains' spin is set in the bulk; if the pair law is frictionless (μ = 0
or β₀ = −1) the wall law's own balance is used. At the balance the translational loss per
collision, in units of T (so that a smooth constant law gives 1 − e², the normalisation of
:mod:`hydro.physics.effective_inelasticity`), is ε_n + ε_f with

    ε_f(T) = 4 ⟨I₁ − b² I₂⟩   (= 4 (1 − τ) ⟨I₁⟩ for the law that sets τ),

the frictional part returned here. Limits: μ = 0 or β₀ = −1 give ε_f = 0 exactly; a constant
β (μ → ∞) gives the homogeneous-cooling result of Huthmann & Zippelius (PRE 56, R6275 (1997))
and Luding et al. (1998): τ = η/(1 − η/q), ε_f = 4[η(1 − η) − η³/(q − η)] =
4 (A − (1 − e²)/4 − B²/C) with A = (1 − e²)/4 + η(1 − η), B = η²/q, C = (η/q)(1 − η/q).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import erfc, roots_legendre

from hydro.physics.effective_inelasticity import SPEED_SCALE
from lfo.core.contact_law import Q_INERTIA

NODES = 96
"""Gauss–Legendre nodes on each of the two u-intervals."""
_U_MAX = 8.0
_BISECTIONS = 60


def _u_nodes(s, restitution):
    """Nodes u (len(s), 2 NODES) and collision weights 2u e^(−u²) du, split at the power law's cap."""
    u_cap = np.full_like(s, _U_MAX)
    g_cap = restitution.cap_speed
    if g_cap is not None:
        with np.errstate(divide="ignore"):
            u_cap = np.minimum(g_cap / s, _U_MAX)
    x, wq = roots_legendre(NODES)
    u_parts, w_parts = [], []
    for lo, hi in ((np.zeros_like(s), u_cap), (u_cap, np.full_like(s, _U_MAX))):
        half = (hi - lo)[:, None] / 2.0
        u = lo[:, None] + half * (x + 1.0)
        u_parts.append(u)
        w_parts.append(wq * half * 2.0 * u * np.exp(-u * u))
    return np.hstack(u_parts), np.hstack(w_parts)


class _Averages:
    """⟨I₁⟩(τ), ⟨I₂⟩(τ) of one contact law at speed scales s (one row per temperature)."""

    def __init__(self, s, law):
        self.eta0 = Q_INERTIA * (1.0 + law.tangential_restitution) / (2.0 * (1.0 + Q_INERTIA))
        self.inert = law.friction == 0.0 or self.eta0 == 0.0
        if self.inert:
            return
        u, self.weight = _u_nodes(s, law.restitution)
        e = np.asarray(law.restitution.coefficient(s[:, None] * u), dtype=float)
        self.slope = law.friction * (1.0 + e) * (1.0 + 1.0 / Q_INERTIA) * u / (1.0 + law.tangential_restitution)

    def __call__(self, tau):
        """(⟨I₁⟩, ⟨I₂⟩) at τ (one value per row)."""
        w_c = self.slope / np.sqrt(1.0 + tau / Q_INERTIA)[:, None]
        stick = -np.expm1(-w_c * w_c)
        i1 = self.eta0 * (stick + w_c * (math.sqrt(math.pi) / 2.0) * erfc(w_c))
        i2 = self.eta0 ** 2 * stick
        return np.sum(self.weight * i1, axis=1), np.sum(self.weight * i2, axis=1)


def _balance_root(avg: _Averages, rows: int) -> np.ndarray:
    """τ ∈ [0, 1] with (1 + τ/q) ⟨I₂⟩ = τ ⟨I₁⟩ (bisection, all rows at once)."""
    lo, hi = np.zeros(rows), np.ones(rows)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        i1, i2 = avg(mid)
        gains = (1.0 + mid / Q_INERTIA) * i2 > mid * i1
        lo = np.where(gains, mid, lo)
        hi = np.where(gains, hi, mid)
    return 0.5 * (lo + hi)


def _speed(temperature, mass, partner):
    return np.sqrt(SPEED_SCALE[partner] * np.atleast_1d(np.asarray(temperature, dtype=float)) / mass)


def rotation_ratio(temperature, mass, contacts) -> np.ndarray:
    """τ = T_r/T of the steady rotational balance (``contacts``: an ``lfo.core.scene.Contacts``).

    From the pair law (``contacts.particle``); from the wall law if the pair law is frictionless;
    0 if both are.
    """
    shape = np.shape(temperature)
    for law, partner in ((contacts.particle, "particle"), (contacts.wall, "wall")):
        s = _speed(temperature, mass, partner)
        avg = _Averages(s, law)
        if not avg.inert:
            return _balance_root(avg, s.size).reshape(shape)
    return np.zeros(shape)


def frictional_inelasticity(temperature, mass, contacts, partner="particle", tau=None) -> np.ndarray:
    """ε_f(T) of ``contacts.particle`` (``partner="particle"``) or ``contacts.wall`` ("wall").

    The translational energy lost per collision through the tangential impulse, in units of
    T, at the rotational temperature ratio ``tau`` (default: :func:`rotation_ratio`; module docstring).
    """
    if partner not in SPEED_SCALE:
        raise ValueError(f"partner = {partner!r}; allowed: 'particle' or 'wall'")
    law = contacts.particle if partner == "particle" else contacts.wall
    s = _speed(temperature, mass, partner)
    avg = _Averages(s, law)
    if avg.inert:
        return np.zeros(np.shape(temperature))
    tau = np.atleast_1d(rotation_ratio(temperature, mass, contacts) if tau is None else tau)
    i1, i2 = avg(tau)
    return (4.0 * (i1 - (1.0 + tau / Q_INERTIA) * i2)).reshape(np.shape(temperature))
