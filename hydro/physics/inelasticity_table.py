"""ε_eff(T) tabulated once per scene for the numba operator (docs/physics.md §4.6).

:mod:`hydro.physics.effective_inelasticity` gives the exact ε_eff(T) of a restitution law averaged
over the impact speeds of a Maxwellian gas (particle–particle: speed scale s² = 4T/m; wall:
s² = 2T/m). The operator needs it in every cell at every evaluation, so it is tabulated here
as ln ε_eff against x = ln(T/m) (T in J, m in kg, so T/m in m²/s²) on a uniform grid and
interpolated linearly in (x, ln ε) by :func:`inelasticity_at` (numba):

- for the power law without its cap the leading term is ε ∝ (T/m)^(p/2), a straight line in
  these variables, so the interpolation error comes only from the curvature of the correction
  and cap terms: below 4e-7 absolute for the default law at ``STEP`` = 0.005;
- below the table (T/m < e^X_MIN, impact speeds below ≈ 10 µm/s) the end slope is
  extrapolated: exact in the limit T → 0, where the uncapped leading term dominates;
- above it (speeds above ≈ 100 m/s) the end value is held: there the cap r_min rules and
  ε_eff → 1 − r_min² (for the constant law everything is constant anyway).

A law with ε = 0 somewhere (r = 1) is stored as ln ε = ln(1e-300).

Frictional rows (``friction=True``): the tangential part ε_f(T) of the Walton rule with
Coulomb friction at the rotational temperature of its own steady balance
(:mod:`hydro.physics.frictional_inelasticity`). It is computed on every ``FRICTION_EVERY``-th grid
point (a bisection in T_r/T per point) and interpolated onto the others by a cubic spline
in (x, ε_f), then stored as ln ε_f like the normal rows: ε_f varies slowly (between its
sticking-dominated cold limit and its r_min-capped hot limit), and the spline's error is
below 1e-7 (tests/test_effective_inelasticity.py). Without ``friction`` these rows hold
ε = 1e-300 (nothing).

Table layout (float64, shape (4, K)): rows ``ROW_PARTICLE`` and ``ROW_WALL`` hold the normal
law ε_eff of grain–grain contacts (the scene's ``contacts.particle`` law) and of grain–wall and
grain–plate contacts (``contacts.wall``); rows ``ROW_PARTICLE_FRICTION`` and ``ROW_WALL_FRICTION``
the frictional ε_f of the same two laws. The grid is x_j = X_MIN + j · STEP, j = 0 … K − 1.
Tables are cached per (contact laws, friction): building the frictional rows takes ≈ 1 s.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline

from hydro.physics.effective_inelasticity import effective_inelasticity
from hydro.physics.frictional_inelasticity import frictional_inelasticity, rotation_ratio

X_MIN = math.log(2.5e-11)
"""ln(T/m) at the table's low end, m²/s² (speed scale √(4T/m) = 10 µm/s)."""
X_MAX = math.log(2.5e3)
"""ln(T/m) at the high end (speed scale 100 m/s)."""
STEP = 0.005
"""Table spacing in ln(T/m)."""
ROW_PARTICLE, ROW_WALL, ROW_PARTICLE_FRICTION, ROW_WALL_FRICTION = 0, 1, 2, 3
FRICTION_EVERY = 20
"""The frictional rows are computed every FRICTION_EVERY grid points (ΔlnT = 0.1) and splined."""
_EPS_FLOOR = 1e-300


def table_grid() -> np.ndarray:
    """x_j = ln(T/m) of the table's columns (m²/s²)."""
    return X_MIN + STEP * np.arange(int(round((X_MAX - X_MIN) / STEP)) + 1)


def inelasticity_table(scene, friction: bool = False) -> np.ndarray:
    """ln ε on the grid of ln(T/m), rows ROW_* (module docstring), for ``scene``'s contact laws.

    The returned array is a fresh copy (callers may keep it); the work is cached.
    """
    return _cached_table(scene.contacts, bool(friction)).copy()


@lru_cache(maxsize=16)
def _cached_table(contacts, friction: bool) -> np.ndarray:
    x = table_grid()
    temperature_per_mass = np.exp(x)
    rows = [effective_inelasticity(temperature_per_mass, 1.0, law.restitution, partner)
            for law, partner in ((contacts.particle, "particle"), (contacts.wall, "wall"))]
    if friction:
        coarse = np.append(x[::FRICTION_EVERY], x[-1]) if (x.size - 1) % FRICTION_EVERY else x[::FRICTION_EVERY]
        t_coarse = np.exp(coarse)
        tau = rotation_ratio(t_coarse, 1.0, contacts)
        for partner in ("particle", "wall"):
            eps = frictional_inelasticity(t_coarse, 1.0, contacts, partner, tau=tau)
            rows.append(CubicSpline(coarse, eps)(x))
    else:
        rows += [np.zeros_like(x), np.zeros_like(x)]
    return np.log(np.maximum(np.array(rows, dtype=np.float64), _EPS_FLOOR))


@njit(cache=True, error_model="numpy")
def inelasticity_at(temperature_per_mass, table, row):
    """ε_eff at T/m (m²/s²) from ``table`` row ``row`` (linear in ln ε against ln(T/m))."""
    x = (math.log(temperature_per_mass) - X_MIN) / STEP
    last = table.shape[1] - 1
    if x >= last:
        return math.exp(table[row, last])
    j = min(max(int(math.floor(x)), 0), last - 1)
    w = x - j
    return math.exp((1.0 - w) * table[row, j] + w * table[row, j + 1])


def inelasticity_lookup(temperature, mass, table, row) -> np.ndarray:
    """:func:`inelasticity_at` over an array of T (J) for grains of mass ``mass`` (kg) — for Python callers."""
    t = np.asarray(temperature, dtype=np.float64)
    return np.array([inelasticity_at(v / mass, table, row) for v in t.ravel()]).reshape(t.shape)
