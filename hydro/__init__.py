"""The 1-D (vertical) continuum model of the vibrated column (docs/physics.md §4).

- :mod:`hydro.physics.closures`   constitutive closures (Enskog–Garzó–Dufty), numba ufuncs
- :mod:`hydro.model`      :class:`ContinuumModel`, every modelling option in one place
- :mod:`hydro.grid`       finite-volume grids on 0 ≤ z ≤ H
- :mod:`hydro.fv_operator` the shared finite-volume right-hand side and its Jacobian
- :mod:`hydro.steady`     the steady Leidenfrost state (``steady(scene) -> SteadyState``)
"""

import lfo.core.jit_cache  # noqa: F401  (first: numba's cache directory, before any kernel is compiled)
from hydro.model import ContinuumModel
from hydro.steady import SteadyState, steady

__all__ = ["ContinuumModel", "SteadyState", "steady"]
