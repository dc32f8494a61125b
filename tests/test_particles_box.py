"""Elastic periodic box against exact hard-sphere results (docs/physics.md §3.6).

Energy conservation, no overlap, the collision-virial pressure against Carnahan–Starling
Z = (1 + φ + φ² − φ³)/(1 − φ)³, and the collision rate per particle against Enskog's
Γ_c = 4 √π n d² χ √(T/m) with χ = (1 − φ/2)/(1 − φ)³.
"""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from particles.engine import Engine
from particles.initial_state import initial_state
from particles.system import system_from_scene
from particles import event_loop as el
from test_particles_scenes import box_scene

CS_Z = {0.1: 1.521, 0.3: 3.974, 0.45: 9.385}   # docs/physics.md §3.6


def carnahan_starling(phi):
    return (1 + phi + phi**2 - phi**3) / (1 - phi) ** 3


def chi_cs(phi):
    return (1 - phi / 2) / (1 - phi) ** 3


def make_engine(scene):
    system = system_from_scene(scene)
    pos, vel = initial_state(scene)
    return Engine(system, pos, vel)


def measure(scene, equilibrate_per_particle, collisions_per_particle):
    """(Z from the virial, collisions per particle per second, T, n) after equilibration."""
    engine = make_engine(scene)
    n = engine.system.n
    engine.run(np.inf, max_events=int(equilibrate_per_particle * n))
    t0 = engine.next_event_time
    engine.checkpoint_boundary(t0)
    virial0, coll0 = engine.acc[el.A_VIRIAL], engine.counts[el.EV_PAIR]
    target = int(collisions_per_particle * n / 2)
    while engine.counts[el.EV_PAIR] - coll0 < target:
        engine.run(np.inf, max_events=target)
    t1 = engine.next_event_time
    _, vel = engine.positions_at(t1)
    m = engine.system.mass
    temperature = m * np.sum(vel**2) / (3 * n)
    elapsed = t1 - engine.t
    z = 1 + m * (engine.acc[el.A_VIRIAL] - virial0) / (3 * n * temperature * elapsed)
    rate = 2 * (engine.counts[el.EV_PAIR] - coll0) / (n * elapsed)
    return z, rate, temperature, n / engine.system.volume


def test_carnahan_starling_reference_values():
    for phi, z in CS_Z.items():
        assert carnahan_starling(phi) == pytest.approx(z, abs=1e-3)


def test_energy_conserved_and_no_overlap_over_a_million_events():
    scene = box_scene(n=500, phi=0.45)
    engine = make_engine(scene)
    d = scene.grains.diameter
    side = np.array(engine.system.lengths)
    e0 = np.sum(engine.vel**2)
    worst_overlap = 0.0
    for _ in range(20):
        engine.run(np.inf, max_events=50_000)
        pos, vel = engine.positions_at(engine.next_event_time)
        dist, _ = cKDTree(np.mod(pos, side), boxsize=side).query(np.mod(pos, side), k=2)
        worst_overlap = max(worst_overlap, d - dist[:, 1].min())
    assert engine.events >= 1_000_000
    assert abs(np.sum(vel**2) / e0 - 1) < 1e-12
    assert worst_overlap < 1e-10 * d


@pytest.mark.parametrize("phi", [0.1, 0.3, 0.45])
def test_pressure_and_collision_rate_fast(phi):
    z, rate, temperature, n = measure(box_scene(n=500, phi=phi), 20, 120)
    d, m = 1e-3, box_scene(n=500, phi=phi).mass
    enskog = 4 * math.sqrt(math.pi) * n * d**2 * chi_cs(phi) * math.sqrt(temperature / m)
    assert z == pytest.approx(CS_Z[phi], rel=0.03)
    assert rate == pytest.approx(enskog, rel=0.02)
    # the identity Z - 1 = (sqrt(pi)/6) d Γ_c sqrt(m/T) holds for the measured pair
    assert z - 1 == pytest.approx(math.sqrt(math.pi) / 6 * d * rate * math.sqrt(m / temperature), rel=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("phi", [0.1, 0.3, 0.45])
def test_pressure_and_collision_rate_precise(phi):
    z, rate, temperature, n = measure(box_scene(n=2000, phi=phi, seed=7), 50, 2000)
    d, m = 1e-3, box_scene(n=2000, phi=phi).mass
    enskog = 4 * math.sqrt(math.pi) * n * d**2 * chi_cs(phi) * math.sqrt(temperature / m)
    assert z == pytest.approx(CS_Z[phi], rel=0.01)
    assert rate == pytest.approx(enskog, rel=0.01)
