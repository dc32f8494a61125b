"""Linear modes against exact solutions.

1. Vertical sound in an isothermal elastic atmosphere between two walls (adiabatic
   perturbations, p = nT, no transport). With u = exp(z/2H) w the linearised equations
   reduce to w_tt = c_s² (w_zz − w/4H²), H = T/(m g), c_s² = 5T/(3m), w(0) = w(L) = 0, so
       ω_k² = c_s² [(kπ/L)² + 1/(4H²)]   (acoustic cut-off c_s/2H).
   With a drag −m n γ u the same modes give λ = −γ/2 ± i √(ω_k² − γ²/4).
2. The z_CM residue of mode k after a uniform kick u(z, 0) = U: the operator is self-adjoint
   with weight n0, so u = Σ a_k u_k cos ω_k t with a_k = ∫n0 u_k / ∫n0 u_k², and
   δz_CM = Σ a_k (∫n0 u_k)/(N ω_k) sin ω_k t: residue modulus a_k ∫n0 u_k / (2 N ω_k) U.
3. The Langevin oscillator (docs/physics.md §6.1): S(ω) = 2ηV² / [(ω_L² − ω²)² + η²ω²],
   I_LFO = 2V² / [η(ω_L² − η²/4)], Var = V²/ω_L².
"""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.integrate import quad

from linear_stability.eigen import LinearSystem, lfo_mode, modes_near
from linear_stability.p2_linearised import Medium, linearise_p2
from linear_stability.spectrum import predict_spectrum, zcm_psd, zcm_variance

M_GRAIN, G, T0, L = 1.0, 1.0, 1.0, 3.0
H = T0 / (M_GRAIN * G)
CS2 = 5.0 / 3.0 * T0 / M_GRAIN


def exact_omega(k):
    return np.sqrt(CS2 * ((k * np.pi / L) ** 2 + 1 / (4 * H**2)))


def atmosphere(elements, drag_rate=0.0):
    return linearise_p2(np.linspace(0, L, elements + 1), lambda z: np.exp(-z / H),
                        lambda z: T0 + 0 * z, Medium.ideal_elastic(M_GRAIN, G, drag_rate))


def lowest_modes(lin, count=3):
    modes = modes_near(lin.system, [1j * exact_omega(1)], k=2 * count + 2)
    osc = sorted((m for m in modes if m.is_oscillatory), key=lambda m: m.eigenvalue.imag)
    return osc[:count]


def test_acoustic_modes_of_isothermal_atmosphere():
    modes = lowest_modes(atmosphere(24))
    for k, m in enumerate(modes, start=1):
        assert m.eigenvalue.imag == pytest.approx(exact_omega(k), rel=2e-5)
        assert abs(m.eigenvalue.real) < 1e-8 * exact_omega(k)


def test_acoustic_eigenvalue_converges_at_fourth_order():
    errors = [abs(lowest_modes(atmosphere(ne), 1)[0].eigenvalue.imag - exact_omega(1)) for ne in (6, 12)]
    order = np.log2(errors[0] / errors[1])
    print(f"P2 eigenvalue errors {errors}, observed order {order:.2f}")
    assert 3.6 < order < 4.5


def test_drag_gives_damped_oscillator():
    gamma = 0.4
    modes = lowest_modes(atmosphere(24, drag_rate=gamma), 2)
    for k, m in enumerate(modes, start=1):
        assert m.decay_rate == pytest.approx(gamma / 2, rel=1e-6)
        assert m.angular_frequency == pytest.approx(np.sqrt(exact_omega(k) ** 2 - gamma**2 / 4), rel=2e-5)
        assert m.quality_factor == pytest.approx(exact_omega(k) / gamma, rel=2e-5)
        assert m.decay_time == pytest.approx(2 / gamma, rel=1e-6)


def test_zcm_weight_is_the_kick_residue():
    lin = atmosphere(24)
    modes = lowest_modes(lin, 2)
    n0 = lambda z: np.exp(-z / H)
    column = quad(n0, 0, L)[0]
    for k, m in enumerate(modes, start=1):
        uk = lambda z: np.exp(z / (2 * H)) * np.sin(k * np.pi * z / L)
        proj = quad(lambda z: n0(z) * uk(z), 0, L)[0]
        norm = quad(lambda z: n0(z) * uk(z) ** 2, 0, L)[0]
        residue = (proj / norm) * proj / (2 * column * exact_omega(k))
        # the kick (u = U inside, 0 on the walls) is resolved to O(h²) by its nodal interpolant
        assert m.zcm_weight == pytest.approx(residue, rel=1e-3)
    assert lfo_mode(modes) is modes[0]


def langevin(omega_l, eta, V2):
    A = sp.csc_matrix(np.array([[0.0, 1.0], [-omega_l**2, -eta]]))
    Q = np.diag([0.0, 2 * eta * V2])
    return LinearSystem(A=A, zcm=np.array([1.0, 0.0]), kick=np.array([0.0, 1.0])), Q


def test_langevin_spectrum_peak_and_variance():
    omega_l, eta, V2 = 63.0, 21.0, 2.5e-3
    system, Q = langevin(omega_l, eta, V2)
    w = np.linspace(0, 300, 7)
    exact = 2 * eta * V2 / ((omega_l**2 - w**2) ** 2 + eta**2 * w**2)
    np.testing.assert_allclose(zcm_psd(system, Q, w), exact, rtol=1e-12)
    mode = lfo_mode(modes_near(system, [1j * omega_l], k=0 + 2))
    assert mode.omega_lfo == pytest.approx(omega_l, rel=1e-10)
    spec = predict_spectrum(system, Q, mode)
    assert spec.I_lfo == pytest.approx(2 * V2 / (eta * (omega_l**2 - eta**2 / 4)), rel=1e-9)
    assert spec.peak_omega == pytest.approx(np.sqrt(omega_l**2 - eta**2 / 2), rel=1e-5)
    assert spec.V_T2 == pytest.approx(V2, rel=1e-9)
    assert zcm_variance(system, Q) == pytest.approx(V2 / omega_l**2, rel=1e-10)
