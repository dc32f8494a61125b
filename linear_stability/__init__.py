"""Linear modes of the continuum's steady Leidenfrost state and the predicted LFO.

``continuum_modes(scene)`` (steady state → linearised FV operator → eigenmodes, LFO picked by
its z_CM weight) and ``predict_lfo(scene)`` (the route's LFOResult, with the z_CM spectrum
driven by fluctuating-hydrodynamics noise) are the entry points; see
:mod:`linear_stability.modes`. The modules: ``eigen`` (shift-invert eigenmodes of
M dx/dt = A x), ``fv_linearised`` (the
shared FV operator's Jacobian, with the near vacuum eliminated quasi-statically),
``p2_linearised`` + ``continuum_medium`` (the independent P2 cross-check), ``spectrum`` and
``noise_covariance`` (predicted S(ω), I_LFO, V_T²), ``timescales``, ``sweep``; ``mode_character``
(energy shares, the split of λ by term group, mechanical / thermal / dissipative), ``mode_timescales``
(τ_osc, τ_heat, τ_diss as the named modes' times) and ``mode_response`` (drive-step responses as sums of modes).
"""

import lfo.core.jit_cache  # noqa: F401  (first: numba's cache directory, before any kernel is compiled)
from linear_stability.modes import continuum_modes, predict_lfo

__all__ = ["continuum_modes", "predict_lfo"]
