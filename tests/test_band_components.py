"""linear_stability.mode_forces.floquet_band_components against exact relations of the Floquet mode."""

import numpy as np
import pytest

from hydro.plate_frame import periodic_state
from linear_stability.floquet import floquet_modes
from linear_stability.mode_forces import floquet_band_components
from test_floquet import mild_case


def test_band_components_obey_mass_conservation_and_are_linear():
    """Mass conservation makes the column's momentum per area Σ h G = (M/A) dz_CM/dt exactly, so the
    band components obey P̂ = λ (M/A) ẑ, to O(λ h) of the θ = 1 steps (|λ| h ≈ 0.03); and a
    quantity's affine image has the image's component (2 z + 1 → 2 ẑ)."""
    state, _, period_map = mild_case(0.01)
    periodic = periodic_state(period_map, y0=state.state, max_periods=5, ramp_periods=0, progress=False)
    mode = floquet_modes(period_map, periodic.state).lfo
    op = period_map.op
    h, mom = op.grid.spacings, op.momentum_slice

    def quantities(t, y):
        return np.array([float(np.dot(h, y[mom])), op.z_cm(y), 2.0 * op.z_cm(y) + 1.0])

    momentum, z, affine = floquet_band_components(period_map, periodic.state, mode, quantities)
    column_mass = op.scene.mass * op.mass(periodic.state)
    assert abs(momentum - mode.eigenvalue * column_mass * z) < 0.03 * abs(momentum)
    assert affine == pytest.approx(2.0 * z, rel=1e-6)
