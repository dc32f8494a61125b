"""Height profiles from snapshots against a synthetic state of known phi(z) and T."""

import math

import numpy as np
import pytest

from lfo.core.scene import Scene
from particles.profiles import height_profiles


def test_uniform_slab_with_maxwellian_velocities_and_a_mean_flow():
    scene = Scene.default()
    d, area, m = scene.grains.diameter, scene.area, scene.mass
    rng = np.random.default_rng(4)
    k, n = 400, 300
    low, high = 10 * d, 20 * d                 # a slab 10 d thick: phi = n (pi d^3/6) / (A 10 d)
    z = rng.uniform(low, high, size=(k, n))
    pos = np.stack([rng.uniform(0, 5e-3, (k, n)), rng.uniform(0, 5e-3, (k, n)), z], axis=-1)
    T = 3e-7                                    # J
    vel = rng.normal(0.0, math.sqrt(T / m), size=(k, n, 3))
    vel[..., 2] += 0.05                         # a uniform mean flow is not temperature
    prof = height_profiles(pos, vel, scene, bin_height=d)
    inside = (prof.z > low + d) & (prof.z < high - d)
    phi_exact = n * (math.pi * d**3 / 6) / (area * (high - low))
    assert prof.phi[inside].mean() == pytest.approx(phi_exact, rel=0.01)
    assert np.nanmean(prof.temperature[inside]) == pytest.approx(T, rel=0.02)
    assert prof.phi[prof.z < low - d].max() == 0.0
    assert prof.z_cm == pytest.approx(0.5 * (low + high), rel=0.01)
    assert prof.is_leidenfrost                  # dense slab over an empty region


def test_bed_on_the_plate_is_not_an_inversion():
    scene = Scene.default()
    d = scene.grains.diameter
    rng = np.random.default_rng(5)
    z = rng.uniform(0.0, 12 * d, size=(50, 300))
    pos = np.stack([np.full_like(z, 1e-3), np.full_like(z, 1e-3), z], axis=-1)
    prof = height_profiles(pos, np.zeros_like(pos), scene)
    assert not prof.is_leidenfrost


def test_coherent_motion_is_not_temperature_and_the_components_split():
    """Each snapshot's slab moves as a whole with its own random velocity (like the plug's LFO):
    the local T is the grains' own, T_total adds the variance of that motion, and an
    anisotropic Maxwellian shows its T_z and T_xy."""
    scene = Scene.default()
    d, m = scene.grains.diameter, scene.mass
    rng = np.random.default_rng(7)
    k, n = 600, 300
    z = rng.uniform(10 * d, 20 * d, size=(k, n))
    pos = np.stack([rng.uniform(0, 5e-3, (k, n)), rng.uniform(0, 5e-3, (k, n)), z], axis=-1)
    t_xy, t_z, coherent = 2e-7, 5e-7, 0.3             # J, J, m/s (std of each snapshot's vertical drift)
    vel = rng.normal(0.0, 1.0, size=(k, n, 3)) * np.sqrt(np.array([t_xy, t_xy, t_z]) / m)
    vel[..., 2] += rng.normal(0.0, coherent, size=(k, 1))
    prof = height_profiles(pos, vel, scene, bin_height=d)
    inside = (prof.z > 11 * d) & (prof.z < 19 * d)
    assert np.mean(prof.temperature_xy[inside]) == pytest.approx(t_xy, rel=0.02)
    assert np.mean(prof.temperature_z[inside]) == pytest.approx(t_z, rel=0.02)
    assert np.mean(prof.temperature[inside]) == pytest.approx((t_z + 2 * t_xy) / 3, rel=0.02)
    expected_total = (t_z + 2 * t_xy + m * coherent**2) / 3
    assert np.mean(prof.temperature_total[inside]) == pytest.approx(expected_total, rel=0.05)
