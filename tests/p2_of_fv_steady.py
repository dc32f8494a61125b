"""The P2 (scikit-fem) linearisation of a finite-volume steady state, for tests that compare the two
discretisations: log n and log T interpolated by cubic splines below the plug's top cell, the quasi-static
vacuum above it as the viscous resistance of its slab (linear_stability.p2_linearised)."""

import numpy as np
from scipy.interpolate import CubicSpline

from linear_stability.p2_linearised import linearise_p2


def p2_of_fv_steady(st, lin, medium):
    """``linearise_p2`` on the FV steady state ``st`` (hydro.steady) with the top cell of its FV
    linearisation ``lin`` and the transport coefficients of ``medium``."""
    top, grid = lin.top_cell, st.operator.grid
    log_n = CubicSpline(st.z[: top + 3], np.log(st.n[: top + 3]))
    log_T = CubicSpline(st.z[: top + 3], np.log(st.T[: top + 3]))
    slab = np.sum(grid.widths[top + 1:] / medium.viscosity(st.n[top + 1:], st.T[top + 1:]))
    return linearise_p2(grid.faces[: top + 2], lambda z: np.exp(log_n(z)), lambda z: np.exp(log_T(z)),
                        medium, bottom="flux", top_resistance=slab)
