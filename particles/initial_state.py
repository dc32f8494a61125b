"""Initial states, deterministic from the scene's seed, never overlapping.

- :func:`packed_bed`: a column's grains at rest in a loose crystal on the plate: square
  layers (as many grains per row as fit at a spacing >= d) alternating with layers in their
  hollows, each grain jittered by a seed-dependent amount smaller than half the smallest
  gap, so no two grains touch.
- :func:`gas`: grains on jittered lattice sites filling the container (an FCC lattice in a
  periodic box, the layered lattice stretched over the column's height), Maxwellian
  velocities at temperature T (J), T = m <c^2> / 3, with zero total momentum in a box.

Positions in m, velocities in m/s (z = 0 is the plate's mean position).
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core.errors import SceneError
from particles.min_distance import min_pair_distance

#: Smallest allowed gap between grains and to the walls, as a fraction of d.
GAP_REL = 1e-9


def _row(length: float, d: float) -> tuple[np.ndarray, float]:
    """Centres of a wall-to-wall row of as many grains as fit at spacing >= d(1 + 1e-6)."""
    free = length - d
    k = int(math.floor(free / (d * (1.0 + 1e-6)))) + 1
    if k == 1:
        return np.array([0.5 * length]), math.inf
    spacing = free / (k - 1)
    return 0.5 * d + spacing * np.arange(k), spacing


def _layered_sites(lx: float, ly: float, d: float, n: int, z_bottom: float, stretch: float):
    """n sites in alternating square (A) and hollow (B) layers from z_bottom upwards."""
    xa, sx = _row(lx, d)
    ya, sy = _row(ly, d)
    layer_a = np.array([(x, y) for y in ya for x in xa])
    hollow = len(xa) > 1 and len(ya) > 1
    if hollow:
        layer_b = np.array([(x, y) for y in ya[:-1] + 0.5 * sy for x in xa[:-1] + 0.5 * sx])
        # A-B distance >= d and A-A (two steps up) >= d
        dz = max(math.sqrt(max(d * d - 0.25 * (sx * sx + sy * sy), 0.0)), 0.5 * d)
    else:
        layer_b = layer_a
        dz = d
    dz *= (1.0 + 1e-6) * stretch
    sites, z, k = [], z_bottom, 0
    while sum(len(s) for s in sites) < n:
        layer = layer_a if k % 2 == 0 else layer_b
        sites.append(np.column_stack([layer, np.full(len(layer), z)]))
        z += dz
        k += 1
    return np.concatenate(sites)[:n], dz


def _jitter(rng, sites, d, periodic_box=None):
    """Displace sites randomly by less than half the smallest gap (no overlap can appear)."""
    if len(sites) < 2:
        return sites.copy()
    gap = min_pair_distance(sites, periodic_box) - d
    if gap <= 2 * GAP_REL * d:
        raise SceneError(f"grains: cannot place {len(sites)} grains of diameter {d!r} m without "
                         "overlap in this container; allowed: fewer grains or a larger container")
    amp = 0.49 * (gap - GAP_REL * d) / (2.0 * math.sqrt(3.0))
    return sites + rng.uniform(-amp, amp, size=sites.shape)


def _clip_to_walls(pos, scene, floor=0.0):
    """Keep centres at least R (1 + GAP_REL) from the side walls and above ``floor`` (m)."""
    c, r = scene.container, scene.radius
    lo = r * (1.0 + GAP_REL)
    if c.lateral == "walls":
        pos[:, 0] = np.clip(pos[:, 0], lo, c.width_x - lo)
        pos[:, 1] = np.clip(pos[:, 1], lo, c.width_y - lo)
    pos[:, 2] = np.clip(pos[:, 2], floor + lo, scene.container.height - lo)
    return pos


def packed_bed(scene) -> tuple[np.ndarray, np.ndarray]:
    """A column's grains at rest on the plate (z0 = 0 at t = 0); returns (pos, vel)."""
    rng = np.random.default_rng(scene.run.seed)
    c, d, n = scene.container, scene.grains.diameter, scene.n_particles
    sites, _ = _layered_sites(c.width_x, c.width_y, d, n, 0.5 * d * (1.0 + 1e-6), 1.0)
    if sites[:, 2].max() + 0.5 * d > c.height:
        raise SceneError(f"grains: a packed bed of {n} grains reaches {sites[:, 2].max() * 1e3:.4g} mm, "
                         f"above container.height = {c.height * 1e3:.4g} mm; allowed: fewer grains "
                         "or a taller container")
    pos = _clip_to_walls(_jitter(rng, sites, d), scene)
    return pos, np.zeros_like(pos)


def maxwellian(rng, n: int, temperature: float, mass: float, zero_momentum: bool) -> np.ndarray:
    """Velocities (m/s) with m <c^2> / 3 = temperature exactly (J)."""
    vel = rng.normal(size=(n, 3))
    if zero_momentum and n > 1:
        vel -= vel.mean(axis=0)
    scale = math.sqrt(3.0 * n * temperature / mass / np.sum(vel * vel)) if temperature > 0 else 0.0
    return vel * scale


def gas(scene) -> tuple[np.ndarray, np.ndarray]:
    """A random gas at scene.run.initial_temperature (J); returns (pos, vel)."""
    rng = np.random.default_rng(scene.run.seed)
    c, d, n = scene.container, scene.grains.diameter, scene.n_particles
    if c.kind == "periodic-box":
        lengths = np.array([c.width_x, c.width_y, c.height])
        a = (4.0 * np.prod(lengths) / n) ** (1.0 / 3.0)
        cells = np.maximum(1, np.round(lengths / a)).astype(int)
        while 4 * np.prod(cells) < n:
            cells[np.argmax(lengths / cells)] += 1
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
        grid = np.stack(np.meshgrid(*[np.arange(k) for k in cells], indexing="ij"), -1).reshape(-1, 3)
        sites = ((grid[:, None, :] + basis[None]) .reshape(-1, 3) + 0.25) * (lengths / cells)
        sites = sites[np.sort(rng.choice(len(sites), size=n, replace=False))]
        pos = np.mod(_jitter(rng, sites, d, periodic_box=lengths), lengths)
        vel = maxwellian(rng, n, scene.run.initial_temperature, scene.mass, zero_momentum=True)
        return pos, vel
    # the layered lattice, stretched vertically to fill the column above the plate's top
    z_bottom = scene.driving.amplitude + 0.5 * d * (1.0 + 1e-6)
    sites, dz = _layered_sites(c.width_x, c.width_y, d, n, z_bottom, 1.0)
    height = sites[:, 2].max() - z_bottom
    if height > 0:
        stretch = max(1.0, (c.height - d - z_bottom) / height)
        sites, _ = _layered_sites(c.width_x, c.width_y, d, n, z_bottom, stretch)
    pos = _clip_to_walls(_jitter(rng, sites, d), scene, floor=scene.driving.amplitude)
    vel = maxwellian(rng, n, scene.run.initial_temperature, scene.mass, zero_momentum=False)
    return pos, vel


def initial_state(scene) -> tuple[np.ndarray, np.ndarray]:
    """The scene's initial (pos, vel): a gas if run.initial_temperature > 0 or in a box,
    else a packed bed."""
    if scene.container.kind == "periodic-box" or scene.run.initial_temperature > 0:
        if scene.run.initial_temperature <= 0:
            raise SceneError("run.initial_temperature = 0 J in a periodic box; allowed: > 0 "
                             "(a box starts from a gas)")
        return gas(scene)
    return packed_bed(scene)
