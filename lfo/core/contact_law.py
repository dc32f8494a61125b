"""The contact law of the grains, defined once for the particle engine, the continuum's
closures and the Scene (docs/physics.md §3.2–3.5).

A contact law is a normal restitution law e(v_n), Coulomb friction with a tangential
restitution in the sticking limit (Walton's rule, Walton 1993; Luding et al., PRE 58,
3416 (1998)) and the TC model's contact time t_c (Luding & McNamara, Granular Matter 1,
113 (1998)). Units: SI; the normal impact speed v_n in m/s, t_c in s.

Normal restitution (McNamara & Falcon, PRE 71, 031302 (2005)):

    constant: e(v_n) = r₀,
    power:    e(v_n) = max(r_min, 1 − (1 − r̄)(v_n / v̄)^p),

so that e(v̄) = r̄ and e → 1 as v_n → 0. The default is the law the paper cites
(McNamara & Falcon 2005 with r̄ = 0.93 at v̄ = 0.3 m/s, p = 3/4), which saturates: r_min = r̄,
so e = r̄ at every v_n ≥ v̄ (:data:`NAMED_RESTITUTION` names it and the package's earlier
default). :func:`power_restitution` is the one written
form of the power law. It is plain arithmetic with ``np.maximum``, so it evaluates numpy
arrays as it stands (:meth:`Restitution.coefficient`) and numba compiles the same function
into the engine's collision rule (``particles.contact_rules.restitution``).

The grains are solid spheres: moment of inertia I = q m R² with q = :data:`Q_INERTIA`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Q_INERTIA = 0.4
"""q = I / (m R²) of a solid sphere, 2/5."""


def power_restitution(v_n, r_bar, v_bar, exponent, r_min):
    """e(v_n) = max(r_min, 1 − (1 − r̄)(v_n / v̄)^p), dimensionless, at v_n ≥ 0 (m/s).

    Works on floats and numpy arrays, and compiles under numba unchanged.
    """
    return np.maximum(r_min, 1.0 - (1.0 - r_bar) * (v_n / v_bar) ** exponent)


@dataclass(frozen=True)
class Restitution:
    """Normal restitution law e(v_n): ``constant`` (r0) or ``power`` (r_bar at v_bar, exponent,
    r_min; see the module docstring). Parameters of the other law are None."""

    law: str = "power"
    r0: float | None = None
    r_bar: float | None = 0.93
    v_bar: float | None = 0.3
    exponent: float | None = 0.75
    r_min: float | None = 0.93

    def coefficient(self, v_n) -> np.ndarray:
        """Normal restitution at normal impact speed ``v_n`` (m/s, >= 0), vectorised."""
        v_n = np.asarray(v_n, dtype=float)
        if self.law == "constant":
            return np.full_like(v_n, self.r0)
        return power_restitution(v_n, self.r_bar, self.v_bar, self.exponent, self.r_min)

    @property
    def nominal(self) -> float:
        """The law's nominal coefficient: r0, or r_bar at the reference speed."""
        return self.r0 if self.law == "constant" else self.r_bar

    @property
    def cap_speed(self) -> float | None:
        """The impact speed (m/s) above which the power law is capped at r_min:
        v* = v̄ ((1 − r_min)/(1 − r̄))^(1/p); None for a constant law or no cap."""
        if self.law != "power" or self.r_min is None:
            return None
        return self.v_bar * ((1.0 - self.r_min) / (1.0 - self.r_bar)) ** (1.0 / self.exponent)


NAMED_RESTITUTION = {
    "mcnamara-falcon": Restitution(),
    "power-floor-0.5": Restitution(r_min=0.5),
}
"""Restitution laws by name. ``mcnamara-falcon``: the paper's cited law and the default
(r̄ = 0.93 at v̄ = 0.3 m/s, p = 3/4, saturating at r̄ above v̄). ``power-floor-0.5``: the same
power law floored at r_min = 0.5 instead, this package's default before the cited law; a plate
impact at 1.4 m/s then loses 40 % of its normal energy instead of 13.5 %."""


@dataclass(frozen=True)
class ContactLaw:
    """Normal restitution, Coulomb friction μ with tangential restitution β₀ (Walton's rule),
    and the TC model's time t_c (s; 0 = off)."""

    restitution: Restitution = Restitution()
    friction: float = 0.08
    tangential_restitution: float = 0.4
    tc: float = 1e-5
