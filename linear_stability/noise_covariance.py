"""The noise covariance Q of the linearised FV system, from fluctuating hydrodynamics.

The time-dependent route adds the stochastic fluxes of :mod:`hydro.noise`: Landau–Lifshitz
stresses at the cell centres and heat fluxes at the interior faces of the gas, and the shot
noise of the grain–plate collisions (impulse and energy, correlated) in place of the stress
of the cells the plate law reads. Its increment over a step Δt is exactly √Δt B(y) ξ with ξ
independent standard normals (``LandauLifshitzNoise.forcing_matrix``), so the linearised
system is dx/dt = A x + ξ(t) with ⟨ξ(t) ξ(t')ᵀ⟩ = Q δ(t − t'),

    Q = B̃ B̃ᵀ,   B̃ = (D⁻¹B)_a − A_af A_ff⁻¹ (D⁻¹B)_f

(D the state scale; the second term carries the forcing of the quasi-static near vacuum
onto the kept part, see :mod:`linear_stability.fv_linearised`), B taken at the steady state.

Grid convergence (main-job model, ``min_grains = 0``). With the Landau–Lifshitz stress also in
the wall cells (``plate_noise = "stress"``) the predicted I_LFO grows ∝ the
number of cells: a white stress where the z_CM response jumps at the plate (see
:mod:`hydro.noise`). With the plate's collision shot noise (the default) it converges at first
order (the figures: docs/measurements.md §4.7; command
``benchmarks/bench_eigen.py --main-model --intensity-cells 400 800 1600``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from hydro.noise import LandauLifshitzNoise
from linear_stability.fv_linearised import FVLinearisation


def fv_noise_covariance(lin: FVLinearisation, amplitude: float = 1.0, min_grains: float = 0.0,
                        heat_noise: bool = True, plate_noise: str = "auto") -> sp.csc_matrix:
    """Q (sparse, in the scaled kept variables of ``lin``; units 1/s).

    ``min_grains`` defaults to 0 (no taper): the taper of hydro.noise protects the nonlinear
    integration from negative densities, which the linear response does not need, and it
    makes the intensity depend on the grid (docs/measurements.md §4.5).
    ``plate_noise``: see :class:`hydro.noise.LandauLifshitzNoise`.
    """
    noise = LandauLifshitzNoise(lin.op, rng=None, amplitude=amplitude, min_grains=min_grains,
                                heat_noise=heat_noise, plate_noise=plate_noise)
    B = noise.forcing_matrix(lin.y0)
    B = B[:, np.any(B != 0.0, axis=0)]
    B = lin.reduce_forcing(B / lin.scale[:, None])
    B[np.abs(B) < 1e-14 * np.abs(B).max()] = 0.0
    B = sp.csc_matrix(B)
    return sp.csc_matrix(B @ B.T)
