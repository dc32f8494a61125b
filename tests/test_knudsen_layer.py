"""Sherman's transition-regime conduction (hydro.physics.knudsen_layer, docs/physics.md §4.15).

The free-molecular limit is checked against the heat flux between two fully accommodating walls computed
by quadrature over their half-Maxwellians (an independent kinetic computation), the continuum limit
against Fourier's κ and against the operator without the option.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy import integrate

from hydro import fv_operator as fv
from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.physics import closures as cl
from hydro.physics import knudsen_layer as kl
from lfo.core.errors import SceneError
from lfo.core.scene import Scene

M, D, T = 1.3e-6, 1e-3, 1.3e-7          # kg, m, J: a grain of the default scene at √(T/m) ≈ 0.3 m/s


def _half_maxwellian_fluxes(T_wall):
    """(mass flux, energy flux) upward per unit density of a half-Maxwellian emitted at T_wall, by quadrature."""
    s = math.sqrt(T_wall / M)
    g = lambda v: math.exp(-0.5 * (v / s) ** 2) / (math.sqrt(2.0 * math.pi) * s)   # 1-D Maxwellian
    number = integrate.quad(lambda v: v * g(v), 0.0, 12 * s)[0]
    # energy (m/2)(v_z² + v_x² + v_y²): the transverse part adds T per grain crossing
    energy = integrate.quad(lambda v: v * g(v) * (0.5 * M * v * v + T_wall), 0.0, 12 * s)[0]
    return number, energy


def test_free_molecular_limit_is_the_flux_between_two_accommodating_walls():
    T1, T2 = T * 1.001, T * 0.999
    (j1, e1), (j2, e2) = _half_maxwellian_fluxes(T1), _half_maxwellian_fluxes(T2)
    # the two emitted streams carry no net mass; the gap's density is the mean of the two half-spaces' n_i / 2
    n = 1e8
    n1 = 2.0 * n / (1.0 + j1 / j2)
    n2 = n1 * j1 / j2
    q_fm = n1 * e1 - n2 * e2
    dT = T1 - T2
    kappa0 = 3.75 / M * cl.eta0_scalar(T, M, D)
    for L in (1e-7, 1e-8):                      # Kn = ℓ/L = 2e4, 2e5
        q_sherman = kappa0 * kl.sherman_factor_scalar(n, D, 1.0, L) * dT / L
        assert q_sherman == pytest.approx(q_fm, rel=2e-3 + 2.0 * L / kl.mean_free_path_scalar(n, D, 1.0))


def test_free_molecular_limit_of_the_viscosity_is_couette_between_diffuse_walls():
    # walls at x-velocities ∓U/2 each emit a half-Maxwellian carrying their velocity: the stress is m U times the
    # one-way number flux through a plane, n ∫_0^∞ v g(v) dv
    n, U = 1e8, 0.01
    s = math.sqrt(T / M)
    one_way = n * integrate.quad(lambda v: v * math.exp(-0.5 * (v / s) ** 2) / (math.sqrt(2 * math.pi) * s),
                                 0.0, 12 * s)[0]
    tau_fm = M * U * one_way
    eta0 = cl.eta0_scalar(T, M, D)
    for L in (1e-7, 1e-8):
        tau = eta0 * kl.sherman_viscosity_factor_scalar(n, D, 1.0, L) * U / L
        assert tau == pytest.approx(tau_fm, rel=1e-6 + 2.0 * L / kl.mean_free_path_scalar(n, D, 1.0))


def test_continuum_limit_is_fourier():
    n = 1e8
    ell = kl.mean_free_path_scalar(n, D, 1.0)
    assert ell == pytest.approx(1.0 / (math.sqrt(2.0) * math.pi * n * D * D))
    assert kl.sherman_factor_scalar(n, D, 1.0, 1e6 * ell) == pytest.approx(1.0, abs=1e-5)
    # Kn = 1: Fourier and free-molecular resistances add, 1/(1 + 75π/64)
    assert kl.sherman_factor_scalar(n, D, 1.0, ell) == pytest.approx(1.0 / (1.0 + 75.0 * math.pi / 64.0))
    # the dense plug: χ shortens ℓ
    assert kl.mean_free_path_scalar(n, D, 6.0) == pytest.approx(ell / 6.0)


def _operator(model):
    scene = Scene.default()
    return fv.FVOperator(scene, model, Grid.stretched(0.15, 40, 3.0))


def _state(op):
    z = op.grid.centres
    n = 2e8 * np.exp(-z / 0.004) + 1e6
    T = 1.3e-7 * (1.0 + 0.5 * np.exp(-z / 0.003))
    return op.state(n, T)


def test_operator_continuum_limit_and_reduced_flux():
    base = ContinuumModel.main_job()
    op0 = _operator(base)
    y = _state(op0)
    far = _operator(dataclasses.replace(base, knudsen_length=1e9))
    np.testing.assert_allclose(far.rhs(0.0, y), op0.rhs(0.0, y), rtol=1e-8, atol=1e-12 * np.abs(op0.rhs(0.0, y)).max())
    L = 0.004
    op = _operator(dataclasses.replace(base, knudsen_length=L))
    d0, d1 = op0.diagnostics(0.0, y), op.diagnostics(0.0, y)
    n = y[:op.n_cells]
    chi = cl.chi_scalar(math.pi / 6.0 * D ** 3 * n[0], 0.49, 0.64)
    factor = kl.sherman_factor_scalar(n[0], D, chi, L)
    assert 0.05 < factor < 0.95                       # the test state is in the transition regime there
    assert d1["kappa"][0] == pytest.approx(factor * d0["kappa"][0], rel=1e-12)
    assert d1["mu"][0] == pytest.approx(factor * d0["mu"][0], rel=1e-12)
    assert d1["visc"][0] == d0["visc"][0]             # the viscosity is not changed
    both = _operator(dataclasses.replace(base, knudsen_length=L, knudsen_viscosity=True)).diagnostics(0.0, y)
    assert both["visc"][0] == pytest.approx(kl.sherman_viscosity_factor_scalar(n[0], D, chi, L) * d0["visc"][0],
                                            rel=1e-12)
    assert both["kappa"][0] == pytest.approx(d1["kappa"][0], rel=1e-12)


def test_negative_length_is_refused():
    with pytest.raises(SceneError, match="knudsen_length"):
        ContinuumModel(knudsen_length=-1e-3)
    with pytest.raises(SceneError, match="knudsen_viscosity"):
        ContinuumModel(knudsen_viscosity=True)


def test_cli_refuses_a_nonpositive_layer_thickness(capsys):
    from lfo.app.cli import main

    assert main(["eigen", "--knudsen-length", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--knudsen-length 0.0" in err[0] and "L > 0" in err[0]
