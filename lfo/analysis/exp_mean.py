"""The mean of an exponential over a bin: φ(z) = (e^z − 1)/z, real or complex.

The mean of e^{λ s} over a bin [t0, t0 + w] is e^{λ t0} φ(λ w): with λ = −1/τ and t0 = 0 the share of an
exponential relaxation left in the first bin, (τ/w)(1 − e^{−w/τ}) = φ(−w/τ)
(:func:`lfo.analysis.fast_relaxation.first_bin_fraction`); with a mode's complex eigenvalue λ the bin means of
its relaxation (:func:`linear_stability.mode_response.relaxed_weights`).

φ(0) = 1. For |z| < :data:`SERIES_RADIUS` φ is summed from its Taylor series Σ_k z^k/(k + 1)! (the quotient loses
the digits of e^z − 1 that cancel against 1 as z → 0); beyond it φ = expm1(z)/z, numpy's expm1 keeping the
cancellation out for complex z too (expm1(x) cos y − 2 sin²(y/2) + i e^x sin y). Relative error a few ulp of |φ|
for every z (tests/test_exp_mean.py: against 50-digit arithmetic and quadrature); it overflows where e^z does
(Re z > 709).
"""

from __future__ import annotations

import math

import numpy as np

SERIES_RADIUS = 0.5
"""|z| below which the series is summed."""
SERIES_TERMS = 18
"""Terms of the series: the first left out, |z|^18/19! ≈ 3e-23 at |z| = 0.5 (12 would already reach 1e-16)."""
_COEFFICIENTS = tuple(1.0 / math.factorial(k + 1) for k in range(SERIES_TERMS))


def exp_mean(z):
    """φ(z) = (e^z − 1)/z = ∫_0^1 e^{z s} ds (dimensionless; 1 at z = 0) of real or complex z, elementwise.

    Returns a float (complex) for a scalar, else an array of the shape and kind of ``z``.
    """
    z = np.asarray(z)
    if not np.iscomplexobj(z):
        z = z.astype(float)
    small = np.abs(z) < SERIES_RADIUS
    series = np.zeros_like(z)
    zs = np.where(small, z, 0.0)
    for c in reversed(_COEFFICIENTS):        # Horner: Σ_k z^k/(k + 1)!
        series = series * zs + c
    with np.errstate(over="ignore", invalid="ignore"):
        direct = np.expm1(z) / np.where(small, 1.0, z)
    out = np.where(small, series, direct)
    return out[()] if out.ndim == 0 else out
