"""Haff's law: a homogeneous granular gas with constant restitution cooling in a periodic
box (docs/physics.md §3.6), run through the particle engine.

Against collisions per particle s = 2 N_coll / N, T = T0 exp(−(1 − e²) s / 3) holds
whatever the pair correlation χ is (each collision removes (1 − e²) T on average in a
Maxwellian gas). The homogeneous cooling state is not quite Maxwellian: with its Sonine
coefficient a2 (van Noije & Ernst, Granular Matter 1, 57 (1998); Brilliantov & Pöschel,
Kinetic Theory of Granular Gases (2004), ch. 7) the cooling rate is ζ_M (1 + 3 a2/16) and the
collision frequency ω_M (1 − a2/16), so a collision removes (1 − e²)(1 + a2/4) T to first
order in a2 (a2 = −0.0122 at e = 0.93: cooling 0.3 % slower per collision); against
time, T = T0 / (1 + t/t0)² with t0 = 3 / [2 √π (1 − e²) χ n d² √(T0/m)] and the
Carnahan–Starling χ. Boxes stay small (L ≈ 17 d) so that the homogeneous state does not
cluster within a decade of cooling.

Every run starts from an equilibrium fluid: the engine's lattice start is first run
elastically for EQUILIBRATION collisions per particle. (From the lattice, the first
collisions are biased towards fast pairs, which close the lattice gaps first, and remove
more than the equilibrium share of energy.)
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydro.physics.effective_inelasticity import effective_inelasticity
from lfo.core.scene import Scene
from particles.engine import Engine
from particles.event_loop import EV_PAIR, STATUS_DONE
from particles.initial_state import initial_state
from particles.system import system_from_scene

PHI = 0.1
E = 0.93
DIAMETER = 1e-3                   # m
THERMAL_SPEED = 1.0               # sqrt(T0/m), m/s
EQUILIBRATION = 10                # elastic collisions per particle before cooling starts


def chi_carnahan_starling(phi):
    return (1 - phi / 2) / (1 - phi) ** 3


def haff_time(phi, e, diameter, thermal_speed):
    """Haff's t0 (s) for packing fraction phi, restitution e, d (m), sqrt(T0/m) (m/s)."""
    n = 6 * phi / (math.pi * diameter ** 3)
    chi = chi_carnahan_starling(phi)
    return 3 / (2 * math.sqrt(math.pi) * (1 - e ** 2) * chi * n * diameter ** 2 * thermal_speed)


def test_haff_time_matches_reference_values():
    """docs/physics.md §3.6: n = 0.19099, chi = 1.3032, t0 = 25.17 for d = m = T0 = 1."""
    assert 6 * PHI / math.pi == pytest.approx(0.19099, abs=1e-5)
    assert chi_carnahan_starling(PHI) == pytest.approx(1.3032, abs=1e-4)
    assert haff_time(PHI, E, 1.0, 1.0) == pytest.approx(25.17, abs=0.01)


def cooling_box(n, seed, restitution, thermal_speed):
    """A periodic cube of n grains at packing fraction PHI, no friction, no TC."""
    mass = Scene.default().mass
    side = (n * math.pi * DIAMETER ** 3 / (6 * PHI)) ** (1 / 3)
    return Scene.from_dict({
        "container": {"kind": "periodic-box", "width_x": side, "width_y": side, "height": side},
        "grains": {"count": n, "diameter": DIAMETER},
        "contacts": {"particle": {"restitution": restitution, "friction": 0.0, "tc": 0.0}},
        "run": {"seed": seed, "initial_temperature": mass * thermal_speed ** 2},
    })


def equilibrium_fluid(n, seed, thermal_speed):
    """(pos, vel) after EQUILIBRATION elastic collisions per particle from the lattice start."""
    scene = cooling_box(n, seed, {"law": "constant", "r0": 1.0}, thermal_speed)
    engine = Engine(system_from_scene(scene), *initial_state(scene))
    target = EQUILIBRATION * n // 2
    while engine.counts[EV_PAIR] < target:
        engine.run(np.inf, max_events=n)
    return engine.positions_at(engine.tloc.max())      # the last event's time: no overlap


def cool(n, seed, t_end, n_samples=101, restitution=None, thermal_speed=THERMAL_SPEED):
    """Run one box to t_end (s); returns (t, T/T0, collisions per particle s).

    Default: the constant law e = E.
    """
    restitution = restitution or {"law": "constant", "r0": E}
    scene = cooling_box(n, seed, restitution, thermal_speed)
    engine = Engine(system_from_scene(scene), *equilibrium_fluid(n, seed, thermal_speed))
    t = np.linspace(0.0, t_end, n_samples)
    status, samples = engine.run(t_end * (1 + 1e-9), t)
    assert status == STATUS_DONE and len(samples["v2_sum"]) == n_samples
    temperature = scene.mass * samples["v2_sum"] / (3 * n)
    per_particle = 2.0 * samples["counts"][:, EV_PAIR] / n
    return t, temperature / temperature[0], per_particle


def sonine_a2(e):
    """The homogeneous cooling state's a2 in 3-D (van Noije & Ernst 1998, first Sonine order)."""
    return 16 * (1 - e) * (1 - 2 * e ** 2) / (81 - 17 * e + 30 * e ** 2 * (1 - e))


def check_haff(n, seeds, decades):
    """Mean of ln T over seeds against Haff in s with the Sonine correction (2 %) and in t (5 %)
    over `decades`. A single seed of 1000 grains scatters by ≈ 1.2 % (std) at the end of a decade."""
    t0 = haff_time(PHI, E, DIAMETER, THERMAL_SPEED)
    t_end = t0 * (10 ** (decades / 2) - 1)          # T(t_end) = T0 10^(−decades)
    runs = [cool(n, seed, t_end) for seed in seeds]
    t = runs[0][0]
    log_ratio = np.mean([np.log(r[1]) for r in runs], axis=0)
    s = np.mean([r[2] for r in runs], axis=0)
    assert log_ratio[-1] < math.log(10 ** -(decades - 0.1))     # it did cool that far
    vs_collisions = np.exp(log_ratio + (1 - E ** 2) * (1 + sonine_a2(E) / 4) * s / 3)
    vs_time = np.exp(log_ratio) * (1 + t / t0) ** 2
    np.testing.assert_allclose(vs_collisions, 1.0, atol=0.02)
    np.testing.assert_allclose(vs_time, 1.0, atol=0.05)


def test_sonine_coefficient_formula():
    """The formula's zeros, a2 = 0 at e = 1/√2 and e = 1 (the factors (1 − e)(1 − 2e²) of van Noije &
    Ernst's numerator), and its value at e = 0.93 that the module docstring quotes, −0.0122."""
    assert sonine_a2(0.93) == pytest.approx(-0.0122, abs=1e-4)
    assert sonine_a2(1 / math.sqrt(2)) == pytest.approx(0.0, abs=1e-15)
    assert sonine_a2(1.0) == 0.0


def test_haff_law_one_decade():
    """Four seeds: their mean scatters by ≈ 0.6 % (std), a third of the 2 % tolerance."""
    check_haff(n=1000, seeds=[1, 2, 3, 4], decades=1.0)


@pytest.mark.slow
def test_haff_law_many_seeds_one_and_a_half_decades():
    """16 seeds over 1.5 decades (without the Sonine correction T(s) ends ≈ 1.5 % above
    exp(−ε s/3): cooling ≈ 0.4 % slower per collision, where a2/4 gives 0.3 %)."""
    check_haff(n=1000, seeds=range(1, 17), decades=1.5)


def test_cooling_with_power_law_follows_effective_inelasticity():
    """Velocity-dependent e: d ln T / ds = −ε_eff(T) / 3 (each collision removes ε_eff(T) T
    on average in a Maxwellian gas), with ε_eff of hydro.physics.effective_inelasticity. Checks the
    engine's power law and the closed form of ε_eff against each other.

    ln T is compared to 3 %: the gas cools about 1 % slower than the Maxwellian estimate
    (docs/measurements.md §6.2), as expected when
    the fast grains, which lose most per collision, are depleted. Using the wall's speed
    scale (2T/m) or another exponent in ε_eff would be off by > 20 %.
    """
    law = {"law": "power", "r_bar": 0.93, "v_bar": 0.3, "exponent": 0.75, "r_min": 0.5}
    speed = 0.5                                          # sqrt(T0/m), m/s
    scene = cooling_box(1000, 1, law, speed)
    t0 = haff_time(PHI, 0.85, DIAMETER, speed)           # time scale at a typical e_eff
    runs = [cool(1000, seed, 3 * t0, restitution=law, thermal_speed=speed) for seed in (1, 2)]
    log_ratio = np.mean([np.log(r[1]) for r in runs], axis=0)
    s = np.mean([r[2] for r in runs], axis=0)
    mass, temp0 = scene.mass, scene.mass * speed ** 2
    restitution = scene.contacts.particle.restitution

    def rate(_, log_t):
        return -effective_inelasticity(temp0 * np.exp(log_t), mass, restitution) / 3

    predicted = solve_ivp(rate, (0.0, s[-1]), [0.0], t_eval=s, rtol=1e-10, atol=1e-12).y[0]
    assert log_ratio[-1] < math.log(0.1)                 # more than a decade of cooling
    assert effective_inelasticity(temp0, mass, restitution) > 2 * effective_inelasticity(
        temp0 * np.exp(log_ratio[-1]), mass, restitution)   # ε_eff changed substantially
    later = predicted < -0.5
    np.testing.assert_allclose(log_ratio[later], predicted[later], rtol=0.03)
