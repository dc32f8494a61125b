"""Modes with a character: known limits, the split of λ, and the two discretisations.

1. A uniform dilute elastic gas in a closed box without gravity (walls: u = 0, q = 0): its modes are
   cos(kz) in δn, δT and sin(kz) in δu with k = jπ/H. The finite-volume operator's modes must be the
   roots of the linearised Navier–Stokes–Fourier dispersion relation (the 3 × 3 problem below, with the
   closures' pointwise coefficients at (n0, T0), an independent computation), and in the dilute limit
   the sound mode ω = c_s k, c_s = √(5T/(3m)), and the thermal mode decay D_T k², D_T = κ₀/((5/2) n)
   with the Chapman–Enskog κ₀ = (75/(64 d²))√(T/(π m)) of docs/physics.md §4.3 (the isobaric
   entropy mode, c_p = 5/2). The sound mode is mechanical, the thermal mode thermal, and at e = 1 the
   dissipative part of every split vanishes.
2. The same box with e = 0.9: the uniform temperature mode (k = 0) decays at (3/2) ζ, ζ = ν₀ ζ* of
   docs/physics.md §4.3 (δ(ζ T) = (3/2) ζ δT since ζ ∝ √T), and it is dissipative with λ_diss = λ.
3. The split sums to λ (FV: each group differenced separately; P2: each group assembled separately).
4. FV and P2 on the same inelastic Leidenfrost state (e = 0.97, tests/test_linear_modes_steady.py) give
   the same LFO (character, energy shares, split, τ_osc within 0.5 %), the same slow real modes that carry
   heat (within their measured wander with the cells, 8 %) and the same τ_diss (5 %), whatever vector ARPACK
   starts from (three of them). τ_heat differs: the classification of the two slowest conduction-carrying
   modes is marginal (a strict xfail that states it).
"""

import dataclasses

import numpy as np
import pytest

from hydro.fv_operator import P_G, FVOperator
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.steady import steady
from lfo.core.scene import Scene
from linear_stability.continuum_medium import continuum_medium
from linear_stability.eigen import START_SEED, modes_near
from linear_stability.fv_linearised import fv_linear_system
from linear_stability.mode_character import GROUPS, fv_characters, p2_characters
from linear_stability.mode_timescales import named_times
from p2_of_fv_steady import p2_of_fv_steady

H = 10.0              # m, tall box: k ℓ = π ℓ / H ≈ 0.04 for the lowest mode
PHI = 1e-3
CELLS = 200


def box(restitution):
    scene = Scene.default()
    scene = dataclasses.replace(scene, container=dataclasses.replace(scene.container, height=H))
    model = ContinuumModel(restitution=restitution, wall_restitution=1.0, bottom="adiabatic", side_walls=False)
    op = FVOperator(scene, model, Grid.uniform(H, CELLS))
    op.params[P_G] = 0.0                       # no gravity (the kernel reads g from its parameter vector)
    d, m = scene.grains.diameter, scene.mass
    n0 = PHI / (np.pi * d**3 / 6)
    T0 = m * 1.0**2                           # thermal speed 1 m/s
    y0 = op.state(np.full(CELLS, n0), np.full(CELLS, T0))
    return scene, model, op, y0, n0, T0


def dispersion_roots(scene, model, n0, T0, k):
    """Eigenvalues of the linearised NSF equations for the (cos, sin, cos) mode of wavenumber k (1/s)."""
    medium = continuum_medium(scene, model)
    m = scene.mass
    n, T = np.array([n0]), np.array([T0])

    def slope(law, wrt):
        h = 1e-6
        if wrt == "n":
            return float((law(n * (1 + h), T) - law(n * (1 - h), T))[0] / (2 * h * n0))
        return float((law(n, T * (1 + h)) - law(n, T * (1 - h)))[0] / (2 * h * T0))

    p0 = float(medium.pressure(n, T)[0])
    pn, pT = slope(medium.pressure, "n"), slope(medium.pressure, "T")
    mv, kap, mu = (float(f(n, T)[0]) for f in (medium.viscosity, medium.conductivity, medium.density_heat_flux))
    # x = (N, U, Θ):  λ N = −n0 k U;  m n0 λ U = k (p_n N + p_T Θ) − μ_v k² U;
    #                 (3/2) n0 λ Θ = −p0 k U − k² (κ Θ + μ N)
    A = np.array([[0.0, -n0 * k, 0.0],
                  [k * pn / (m * n0), -mv * k**2 / (m * n0), k * pT / (m * n0)],
                  [-k**2 * mu / (1.5 * n0), -p0 * k / (1.5 * n0), -kap * k**2 / (1.5 * n0)]])
    return np.linalg.eigvals(A)


def nearest(modes, target):
    return min(modes, key=lambda md: abs(md.eigenvalue - target))


def test_dilute_elastic_gas_sound_and_heat_modes():
    scene, model, op, y0, n0, T0 = box(1.0)
    m, d = scene.mass, scene.grains.diameter
    k = np.pi / H
    c_s = np.sqrt(5 * T0 / (3 * m))
    kappa0 = 75 / (64 * d**2) * np.sqrt(T0 / (np.pi * m))
    D_T = kappa0 / (2.5 * n0)
    lin = fv_linear_system(op, y0, vacuum_cutoff=0.0)
    modes = modes_near(lin.system, [1j * c_s * k, -D_T * k**2], k=6)
    sound, heat = nearest(modes, 1j * c_s * k), nearest(modes, -D_T * k**2)
    roots = dispersion_roots(scene, model, n0, T0, k)
    exact_sound = roots[np.argmax(roots.imag)]
    exact_heat = roots[np.argmin(abs(roots.imag) + 1e3 * (roots.imag != 0))]
    print(f"FV sound {sound.eigenvalue}, NSF {exact_sound}, c_s k = {c_s * k}; "
          f"FV heat {heat.eigenvalue}, NSF {exact_heat}, -D_T k^2 = {-D_T * k**2}")
    # the discretisation against the exact linear equations (second order in k Δz)
    assert sound.eigenvalue.imag == pytest.approx(exact_sound.imag, rel=1e-4)
    assert sound.eigenvalue.real == pytest.approx(exact_sound.real, rel=1e-3)
    assert heat.eigenvalue.real == pytest.approx(exact_heat.real, rel=1e-3)
    # the dilute-limit formulas (corrections O(φ) ≈ 0.5 % and O((k ℓ)²))
    assert sound.eigenvalue.imag == pytest.approx(c_s * k, rel=1e-2)
    assert heat.eigenvalue.real == pytest.approx(-D_T * k**2, rel=2e-2)
    s_char, h_char = fv_characters(lin, [sound, heat])
    assert s_char.character == "mechanical"
    assert h_char.character == "thermal"
    for c in (s_char, h_char):
        assert c.split_residual < 1e-6
        assert c.split["dissipation"] == 0.0 and c.split["plate"] == 0.0       # e = 1, adiabatic walls
    # the heat mode decays by conduction; the sound mode's damping is viscous and conductive
    assert h_char.split["conduction"].real == pytest.approx(heat.eigenvalue.real, rel=0.1)


def test_homogeneous_cooling_mode_is_dissipative():
    e = 0.9
    scene, model, op, y0, n0, T0 = box(e)
    m, d = scene.mass, scene.grains.diameter
    chi = (1 - PHI / 2) / (1 - PHI) ** 3
    c_star = 32 * (1 - e) * (1 - 2 * e**2) / (81 - 17 * e + 30 * e**2 * (1 - e))
    zeta_star = 5 / 12 * chi * (1 - e**2) * (1 + 3 * c_star / 32)
    eta0 = 5 / (16 * d**2) * np.sqrt(m * T0 / np.pi)
    zeta = n0 * T0 / eta0 * zeta_star
    lin = fv_linear_system(op, y0, vacuum_cutoff=0.0)
    mode = nearest(modes_near(lin.system, [-1.5 * zeta], k=4), -1.5 * zeta)
    print(f"cooling mode {mode.eigenvalue}, -(3/2) zeta = {-1.5 * zeta}")
    assert mode.eigenvalue.real == pytest.approx(-1.5 * zeta, rel=1e-6)
    (char,) = fv_characters(lin, [mode])
    assert char.character == "dissipative"
    assert char.split["dissipation"].real == pytest.approx(mode.eigenvalue.real, rel=1e-6)
    assert char.split_residual < 1e-6


SCENE = Scene.default()
MODEL = ContinuumModel(restitution=0.97, wall_restitution=0.97)
SHIFTS = [2 * np.pi * 4.0 * (1j - 0.1), -10.0, -30.0, -60.0]


@pytest.fixture(scope="module")
def leidenfrost():
    st = steady(SCENE, MODEL, cells=400)
    lin = fv_linear_system(st.operator, st.state)
    medium = continuum_medium(SCENE, MODEL)
    p2 = p2_of_fv_steady(st, lin, medium)
    return lin, p2


@pytest.fixture(scope="module", params=[START_SEED, 1, 2], ids=lambda seed: f"arpack_seed_{seed}")
def spectra(leidenfrost, request):
    """{"FV": (modes, characters), "P2": (modes, characters)}: the resolved modes near SHIFTS, classified; with
    the fixed start vector (START_SEED) and two others (the modes and the comparisons must not depend on it)."""
    lin, p2 = leidenfrost
    out = {}
    for name, target, characters_of in (("FV", lin, fv_characters), ("P2", p2, p2_characters)):
        modes = [m for m in modes_near(target.system, SHIFTS, k=8, seed=request.param) if m.residual < 1e-6]
        out[name] = modes, characters_of(target, modes)
    return out


def test_split_sums_to_the_eigenvalue(spectra):
    for modes, chars in spectra.values():
        for mode, c in zip(modes, chars):
            total = sum(c.split.values())
            assert abs(total - mode.eigenvalue) < 1e-6 * abs(mode.eigenvalue), (mode.eigenvalue, c.split)
            assert set(c.split) == set(GROUPS)


def _named(spectra):
    from linear_stability.eigen import lfo_mode

    (fv_modes, fv), (p2_modes, pc) = spectra["FV"], spectra["P2"]
    return (named_times(fv, lfo_mode(fv_modes).eigenvalue), named_times(pc, lfo_mode(p2_modes).eigenvalue),
            [c for c, m in zip(fv, fv_modes) if m is lfo_mode(fv_modes)][0],
            [c for c, m in zip(pc, p2_modes) if m is lfo_mode(p2_modes)][0])


def test_fv_and_p2_give_the_same_lfo_character_and_tau_osc(spectra):
    fv_times, p2_times, fv_lfo, p2_lfo = _named(spectra)
    assert fv_lfo.character == p2_lfo.character == "mechanical"
    assert fv_times["tau_osc_s"] == pytest.approx(p2_times["tau_osc_s"], rel=5e-3)
    for share in ("kinetic", "compression", "thermal"):
        assert fv_lfo.energy[share] == pytest.approx(p2_lfo.energy[share], abs=0.02)
    for group in GROUPS:
        assert fv_lfo.split[group].real == pytest.approx(p2_lfo.split[group].real, abs=0.05 * abs(fv_lfo.eigenvalue.real))


#: The slow real modes that carry heat: thermal share of the energy norm at least this, Re λ above SLOW.
HEAT_SHARE, SLOW = 0.2, -50.0
#: FV and P2 partners agree to this. Measured on this state (FV, P2 at 200 / 400 / 800 stretched cells):
#: the dissipative mode at 12.40 / 12.10 / 12.00 and 11.90 / 12.38 / 12.28 1/s (at 400 cells a second one at
#: 20.10, against P2's 19.29 and 20.86 1/s; a search whose pairs were not refined lost it to the residual cut
#: for some start vectors: found from the shift at −30 1/s its residual was 2e-7 to 1e-6); the thermal pair at
#: 28.2 / 30.0 / 28.7 and 29.2 / 28.7 / 29.7, and 45.5 / 42.7 / 45.6 and 43.2 / 44.8 / 43.7 1/s. Each wanders
#: by up to 7 % in either discretisation: these modes lie inside the ladder of the plug edge's density modes
#: (the Navier–Stokes operator's continuous spectrum λ = −n p_n/μ_v, 177 1/s down to 3e-4 1/s at the vacuum
#: cut-off, sampled one rung per cell) and shift where they hybridise with a rung (docs/physics.md §5.5).
#: The LFO, an isolated mode, agrees to 0.5 %.
SLOW_REL = 0.08


def test_fv_and_p2_have_the_same_slow_real_spectrum(spectra):
    """Every slow real mode that carries heat in one discretisation has a partner in the other (the
    equal-order P2 density had a cluster of them at 1.3–13 1/s with no FV partner: its checkerboard modes)."""
    found = {name: [m.eigenvalue.real for m, c in zip(modes, chars)
                    if not m.is_oscillatory and c.energy["thermal"] >= HEAT_SHARE]
             for name, (modes, chars) in spectra.items()}
    print(found)
    for mine, other in (("FV", "P2"), ("P2", "FV")):
        for lam in (x for x in found[mine] if x > SLOW):
            partner = min(found[other], key=lambda x: abs(x - lam))
            assert partner == pytest.approx(lam, rel=SLOW_REL), (mine, lam, found[other])


def test_fv_and_p2_give_the_same_tau_diss(spectra):
    fv_times, p2_times, _, _ = _named(spectra)
    print(fv_times["tau_diss_s"], p2_times["tau_diss_s"])
    # the measured spread above, 4 %. On this grid neither 12 1/s mode is hybridised; where one is (P2 on
    # plug grids of 750 and 1500 cells) it is called mechanical and τ_diss jumps to the next dissipative mode
    assert fv_times["tau_diss_s"] == pytest.approx(p2_times["tau_diss_s"], rel=0.05)


@pytest.mark.xfail(strict=True, reason=(
    "the thermal pair at 29 and 44 1/s is in both discretisations (above), but both modes have transport ≈ "
    "conduction in their splits, and which of them classify() calls thermal flips with the cells in either "
    "discretisation (FV: 28.2, 42.7, 28.7 1/s; P2: 29.2, 28.7, 43.7 1/s at 200, 400, 800 cells)"))
def test_fv_and_p2_give_the_same_tau_heat(spectra):
    fv_times, p2_times, _, _ = _named(spectra)
    assert fv_times["tau_heat_s"] == pytest.approx(p2_times["tau_heat_s"], rel=SLOW_REL)


def test_a_neutral_mode_is_no_relaxation(spectra):
    """The Floquet sweep (studies/results/timescale_scaling.md) met modes with |λ| of 1e-7 to 1e-10 1/s, the
    neutral mode of the conserved mass (multiplier 1) with a round-off sign: such a mode is no thermal or
    dissipative relaxation, and adding it changes none of the named times."""
    from linear_stability.eigen import lfo_mode

    modes, characters = spectra["FV"]
    lfo = lfo_mode(modes).eigenvalue
    without = named_times(characters, lfo)
    for kind in ("thermal", "dissipative"):
        neutral = dataclasses.replace(characters[0], eigenvalue=complex(-1.0 / 6.96e9, 0.0), character=kind)
        assert named_times(characters + [neutral], lfo) == without, kind
