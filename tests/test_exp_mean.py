"""φ(z) = (e^z − 1)/z, the mean of an exponential over a bin (lfo.analysis.exp_mean), real and complex."""

import math

import mpmath
import numpy as np
import pytest
from scipy import integrate

from lfo.analysis.exp_mean import SERIES_RADIUS, exp_mean

MODULI = [1e-12, 1e-8, 1e-3, 0.1, SERIES_RADIUS * (1 - 1e-12), SERIES_RADIUS, 1.0, 7.0, 50.0]
PHASES = [0.0, math.pi, 0.5 * math.pi, -0.5 * math.pi, 0.75 * math.pi, 0.1, math.pi - 1e-3]


def _exact(z: complex) -> complex:
    """(e^z − 1)/z in 50-digit arithmetic (the closed form, its cancellation below the digits kept)."""
    with mpmath.workdps(50):
        w = mpmath.mpc(z.real, z.imag)
        return complex(mpmath.expm1(w) / w)


def _quadrature(z: complex) -> complex:
    """∫_0^1 e^{z s} ds by adaptive quadrature (absolute tolerance: 1e-14 of the integrand's largest value)."""
    tol = {"epsabs": 1e-14 * max(1.0, math.exp(z.real)), "epsrel": 1e-13, "limit": 200}
    re = integrate.quad(lambda s: math.exp(z.real * s) * math.cos(z.imag * s), 0.0, 1.0, **tol)[0]
    im = integrate.quad(lambda s: math.exp(z.real * s) * math.sin(z.imag * s), 0.0, 1.0, **tol)[0]
    return complex(re, im)


@pytest.mark.parametrize("phase", PHASES)
@pytest.mark.parametrize("modulus", MODULI)
def test_the_mean_against_the_closed_form_and_quadrature(modulus, phase):
    """Relative error (of |φ|) against the 50-digit closed form within a few ulp; quadrature agrees to its own
    tolerance (a check of the closed form itself, independent of any expm1)."""
    z = complex(modulus * math.cos(phase), modulus * math.sin(phase))
    exact = _exact(z)
    got = complex(exp_mean(z)) if phase not in (0.0, math.pi) else exp_mean(z.real)
    assert abs(got - exact) <= 8e-16 * abs(exact)
    assert abs(_quadrature(z) - exact) <= 1e-12 * abs(exact)


def test_the_real_mean_is_real_and_arrays_keep_their_shape():
    x = np.array([[-50.0, -1.0, -1e-3], [0.0, 1e-12, 3.0]])
    out = exp_mean(x)
    assert out.dtype == np.float64 and out.shape == x.shape
    assert out[1, 0] == 1.0
    expected = np.array([[float(_exact(complex(v)).real) if v else 1.0 for v in row] for row in x])
    np.testing.assert_allclose(out, expected, rtol=8e-16, atol=0)
    z = x * np.exp(0.3j)
    assert exp_mean(z).dtype == np.complex128 and exp_mean(z).shape == x.shape


def test_a_large_growing_argument_overflows_like_the_exponential():
    with np.errstate(over="ignore"):
        assert exp_mean(800.0) == math.inf
    assert exp_mean(700.0) == pytest.approx(math.expm1(700.0) / 700.0, rel=1e-15)


def test_its_users_are_the_bin_means_of_their_relaxations():
    """first_bin_fraction(x) = φ(−x), and relaxed_weights' bin means 1 − mean of e^{λ s} over [t − w/2, t + w/2]
    against quadrature, for real and complex eigenvalues from slow (|λ w| = 1e-12) to fast (|λ w| = 50)."""
    from lfo.analysis.fast_relaxation import first_bin_fraction
    from linear_stability.mode_response import relaxed_weights

    x = np.array([1e-12, 1e-3, 1.0, 50.0])
    assert np.array_equal(first_bin_fraction(x), exp_mean(-x)) and first_bin_fraction(1e-3) == exp_mean(-1e-3)
    w = 0.018
    lam = np.array([-1e-12, -1e-3, -1.0, -50.0, complex(-0.3, 1.0), complex(-10.0, 40.0), complex(2.0, -5.0)]) / w
    t = (np.arange(4) + 0.5) * w
    got = relaxed_weights(t, lam, w)
    for i, ti in enumerate(t):
        for k, lk in enumerate(lam):
            lo, hi = ti - w / 2, ti + w / 2                      # the bin mean of e^{λ s} by quadrature in s
            scale = max(1.0, math.exp(lk.real * hi))
            parts = [integrate.quad(f, lo, hi, epsabs=1e-14 * scale * w, epsrel=1e-13, limit=200)[0] / w
                     for f in (lambda s: math.exp(lk.real * s) * math.cos(lk.imag * s),
                               lambda s: math.exp(lk.real * s) * math.sin(lk.imag * s))]
            mean = complex(*parts)
            expected = 1.0 - mean
            assert abs(got[i, k] - expected) <= 1e-12 * max(abs(expected), abs(mean)), (ti, lk)
