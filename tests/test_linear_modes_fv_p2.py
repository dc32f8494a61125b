"""Finite-volume eigenvalues against the independent P2 discretisation, and their convergence.

Case: the elastic Enskog gas (e = e_w = 1, no side walls, adiabatic plate and lid) of the
default column with F = 12, held at a uniform temperature T0 = m g λ with λ = H. Its exact
equilibrium is isothermal (q = 0 needs T' = 0 since μ = 0 at e = 1; no cooling) and
hydrostatic, dp/dz = −m g n with the Enskog p(n, T0); it is integrated here as an ODE,
independently of both discretisations. The lowest acoustic mode of this gas is a damped
z_CM oscillation (≈ 6.2 Hz, viscous and thermal damping), found by both discretisations
from the same pointwise closures (hydro.physics.closures) but no shared discretisation.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from hydro.fv_operator import FVOperator
from hydro.grid import Grid
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from linear_stability.continuum_medium import continuum_medium
from linear_stability.eigen import lfo_mode, modes_near
from linear_stability.fv_linearised import fv_linear_system
from linear_stability.p2_linearised import linearise_p2

SCENE = Scene.default()
MODEL = ContinuumModel(restitution=1.0, wall_restitution=1.0, bottom="adiabatic", side_walls=False)
H = SCENE.container.height
T0 = SCENE.mass * SCENE.driving.gravity * H
SHIFT = 2j * np.pi * 5.0


@pytest.fixture(scope="module")
def equilibrium():
    """Isothermal hydrostatic profile: cumulative number per area Φ(z) and n(z) (dense output)."""
    medium = continuum_medium(SCENE, MODEL)
    m, g = SCENE.mass, SCENE.driving.gravity
    per_area = SCENE.n_particles / SCENE.area

    def dp_dn(n):
        h = 1e-6 * n
        return (medium.pressure(np.array([n + h]), np.array([T0])) - medium.pressure(np.array([n - h]), np.array([T0])))[0] / (2 * h)

    def integrate(n_bottom):
        return solve_ivp(lambda z, y: [-m * g * y[0] / dp_dn(y[0]), y[0]], (0, H), [n_bottom, 0.0],
                         rtol=1e-12, atol=[1.0, 1e-6], dense_output=True)

    n_bottom = brentq(lambda nb: integrate(nb).y[1, -1] - per_area, 0.2 * per_area / H, 5 * per_area / H,
                      rtol=1e-14)
    return integrate(n_bottom).sol, medium


def fv_lfo(equilibrium, cells):
    sol, _ = equilibrium
    op = FVOperator(SCENE, MODEL, Grid.uniform(H, cells))
    f = op.grid.faces
    n_cells = (sol(f[1:])[1] - sol(f[:-1])[1]) / op.grid.widths      # exact cell averages
    system = fv_linear_system(op, op.state(n_cells, np.full(cells, T0))).system
    return lfo_mode(modes_near(system, [SHIFT], k=6)).eigenvalue


def p2_lfo(equilibrium, elements):
    sol, medium = equilibrium
    lin = linearise_p2(np.linspace(0, H, elements + 1), lambda z: sol(z)[0], lambda z: T0 + 0 * z, medium)
    return lfo_mode(modes_near(lin.system, [SHIFT], k=6)).eigenvalue


def test_fv_eigenvalue_converges_at_second_order(equilibrium):
    lam = [fv_lfo(equilibrium, cells) for cells in (50, 100, 200)]
    order = np.log2(abs(lam[0] - lam[1]) / abs(lam[1] - lam[2]))
    print(f"FV LFO eigenvalues {lam}; observed order {order:.2f}")
    assert 1.8 < order < 2.3


def test_p2_eigenvalue_converges(equilibrium):
    lam = [p2_lfo(equilibrium, ne) for ne in (8, 16, 32)]
    order = np.log2(abs(lam[0] - lam[1]) / abs(lam[1] - lam[2]))
    print(f"P2 LFO eigenvalues {lam}; observed order {order:.2f}")
    assert order > 3.0


def test_fv_and_p2_eigenvalues_agree(equilibrium):
    fv, p2 = fv_lfo(equilibrium, 400), p2_lfo(equilibrium, 50)
    print(f"FV {fv}, P2 {p2}")
    assert fv.imag == pytest.approx(p2.imag, rel=5e-3)
    assert fv.real == pytest.approx(p2.real, rel=5e-3)
    # the mode is a damped oscillation (not a trivially undamped one) with a z_CM weight
    assert 10 < fv.imag / -fv.real < 50
