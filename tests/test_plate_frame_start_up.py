"""The moving plate's fallback start-up (linear_stability.plate_frame_lfo).

A light column (F = 8, d = 1 mm, a0 = 4 mm, S_d = 100, Γ = 25; a failed row of the paper grid) loses
positivity in the ramped fixed-wall start. The fallback must give a periodic state of the model's own
map: one more period of that map moves it by the order of the convergence tolerance, with no bisected
step and no vacuum repair (the start-up homotopy supplies only the first guess).
"""

import numpy as np
import pytest

from hydro.dynamics_initial import initial_state
from hydro.model import ContinuumModel
from hydro.plate_frame import (DEFAULT_RAMP_PERIODS, DEFAULT_TOLERANCE, PeriodMap, period_change, periodic_state,
                               plate_frame_operator)
from lfo.core.errors import SolverError
from lfo.core.scene import Scene
from linear_stability.plate_frame_lfo import DEFAULTS, plate_frame_lfo


@pytest.mark.slow
def test_fallback_start_up_reaches_the_models_own_periodic_state():
    d, a0, S_d = 0.001, 0.004, 100.0
    scene = Scene.default().with_values({"grains.layers": 8, "grains.diameter": d, "driving.amplitude": a0,
                                         "driving.frequency": np.sqrt(S_d * 9.81 * d) / (2 * np.pi * a0)})
    model = ContinuumModel.main_job()
    op = plate_frame_operator(scene, model, DEFAULTS["cells"], DEFAULTS["column_height"], DEFAULTS["stretch"])
    with pytest.raises(SolverError, match="lost positivity"):
        periodic_state(PeriodMap(op, DEFAULTS["steps"]), y0=initial_state(op)[0], max_periods=DEFAULT_RAMP_PERIODS,
                       ramp_periods=DEFAULT_RAMP_PERIODS, progress=False)
    pf = plate_frame_lfo(scene, model)
    assert pf.state.converged
    own = pf.period_map                            # the model's map that iterated to the state (the fallback's is another)
    assert own.op.model == pf.model and own.op.model.conduction_scale == model.conduction_scale
    # the change per period decays with the leading multipliers, the LFO's complex: not monotonically
    assert period_change(own.op, pf.state.state, own(pf.state.state)) < 3.0 * DEFAULT_TOLERANCE
    assert own.cost()["rejected_steps"] == 0 and own.cost()["vacuum_repairs"] == 0
    assert abs(pf.floquet.lfo_multiplier) < 1.0
