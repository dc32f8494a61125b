"""Linear modes of an inelastic Leidenfrost state: convergence, P2 cross-check, ring-down.

Scene: the default column (paper Fig. 8) with an effective constant restitution e = e_w =
0.97 and the vibrating-wall flux at the plate (hydro.model defaults otherwise): the
continuum has a Leidenfrost state there (plug at z ≈ 31–37 mm). Checks:

1. the FV LFO eigenvalue converges under grid refinement at second order (observed order);
2. it agrees with the independent P2 discretisation of the hand-linearised equations on the
   same steady profile within 0.5%;
3. it is independent of where the near vacuum starts to be treated as quasi-static;
4. it agrees with the NONLINEAR ring-down of the whole column (the FV operator integrated
   by BDF after a small uniform kick, no linearisation, no vacuum treatment) within 1%.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import curve_fit

from hydro.model import ContinuumModel
from hydro.steady import steady
from lfo.core.scene import Scene
from linear_stability.continuum_medium import continuum_medium
from linear_stability.eigen import lfo_mode, modes_near
from linear_stability.fv_linearised import fv_linear_system
from p2_of_fv_steady import p2_of_fv_steady

SCENE = Scene.default()
MODEL = ContinuumModel(restitution=0.97, wall_restitution=0.97)
SHIFT = 2 * np.pi * 4.0 * (1j - 0.1)
_STEADY = {}


def steady_at(cells):
    if cells not in _STEADY:
        _STEADY[cells] = steady(SCENE, MODEL, cells=cells)
    return _STEADY[cells]


def fv_lfo(cells, cutoff=1e-6):
    st = steady_at(cells)
    return lfo_mode(modes_near(fv_linear_system(st.operator, st.state, cutoff).system, [SHIFT], k=8))


def test_fv_lfo_frequency_converges_at_second_order():
    lam = [fv_lfo(c).eigenvalue for c in (200, 400, 800)]
    order = np.log2(abs(lam[0].imag - lam[1].imag) / abs(lam[1].imag - lam[2].imag))
    print(f"FV LFO eigenvalues {lam}, observed order of Im λ {order:.2f}")
    assert 1.7 < order < 2.5
    assert abs(lam[1] - lam[2]) < 1e-3 * abs(lam[2])


def test_fv_and_p2_agree_on_the_leidenfrost_state():
    cells = 400
    st = steady_at(cells)
    lin = fv_linear_system(st.operator, st.state)
    fv = lfo_mode(modes_near(lin.system, [SHIFT], k=8)).eigenvalue
    medium = continuum_medium(SCENE, MODEL)
    p2 = p2_of_fv_steady(st, lin, medium)
    pe = lfo_mode(modes_near(p2.system, [SHIFT], k=8)).eigenvalue
    print(f"FV {fv}, P2 {pe}")
    assert fv.imag == pytest.approx(pe.imag, rel=5e-3)
    assert fv.real == pytest.approx(pe.real, rel=5e-3)


def test_quasi_static_vacuum_does_not_depend_on_the_cutoff():
    a, b = fv_lfo(200, 1e-5).eigenvalue, fv_lfo(200, 1e-9).eigenvalue
    assert abs(a - b) < 1e-5 * abs(a)


def test_nonlinear_ring_down_matches_the_eigenvalue():
    cells = 200
    st = steady_at(cells)
    op = st.operator
    mode = fv_lfo(cells)
    n, _, T = op.fields(st.state)
    kicked = op.state(n, T, 1e-3 * np.ones(cells - 1))          # 1 mm/s upward, whole column
    t = np.linspace(0.0, 2.5, 1001)
    sol = solve_ivp(op.rhs, (0, t[-1]), kicked, method="BDF", jac_sparsity=op.jac_sparsity(),
                    rtol=1e-8, atol=1e-12 * op.state_scale(st.state), t_eval=t)
    assert sol.status == 0, sol.message
    z = np.array([op.z_cm(y) for y in sol.y.T]) - st.z_cm
    late = t > 0.3                                            # faster modes have died out

    def damped(t, A, sigma, omega, phase, c0, c1):
        return A * np.exp(-sigma * t) * np.cos(omega * t + phase) + c0 + c1 * t

    p0 = [np.abs(z[late]).max(), mode.decay_rate, mode.angular_frequency, 0.0, 0.0, 0.0]
    (A, sigma, omega, *_), _ = curve_fit(damped, t[late], z[late], p0=p0)
    print(f"ring-down sigma {sigma:.6f} omega {omega:.6f}; eigenvalue {mode.eigenvalue}")
    assert sigma == pytest.approx(mode.decay_rate, rel=1e-2)
    assert omega == pytest.approx(mode.angular_frequency, rel=1e-2)
