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
