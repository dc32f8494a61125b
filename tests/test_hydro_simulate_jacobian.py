"""hydro.simulate's BDF route with the operator's Jacobian (FVOperator.jacobian, the default) against solve_ivp's own
differences on the operator's sparsity pattern (``jacobian="differences"``): the same solution to the solver's
tolerance, on the default scene and on a drive-step run (two switches, each a restart with the gas's kick).

The Jacobian enters only the Newton iterations of the implicit steps, so both runs solve the same equations with
the same error control; their difference is the integration error, of the order of rtol in the relative size of
each field (n, T; u against the local thermal speed √(T/m); z_CM). Measured: at most 5 rtol (n, T, u) and 0.2
rtol (z_CM). The cost of both is in benchmarks/hydro_work_precision.py.
"""

import numpy as np
import pytest

from hydro.simulate import simulate
from lfo.core.errors import SceneError
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene

RTOL = 1e-6          # hydro.simulate's default
STEP = {"driving.schedule": "step", "driving.schedule_hold": 0.05, "driving.schedule_start": 0.05,
        "driving.schedule_repeats": 1, "run.transient": 0.0}


def _run(scene, path, jacobian):
    simulate(scene, path, duration=0.2, jacobian=jacobian, rtol=RTOL, snapshot_interval=0.01, progress=False)
    with RunFile(path) as rf:
        return {k: rf.snapshot(k) for k in ("n", "u", "T")}, rf.timeseries("z_cm"), rf.stats


def _thermal_speed_at_faces(T, mass):
    faces = np.concatenate([T[:, :1], 0.5 * (T[:, 1:] + T[:, :-1]), T[:, -1:]], axis=1)
    return np.sqrt(faces / mass)


@pytest.mark.parametrize("changes", [{}, STEP], ids=["default scene", "drive steps"])
def test_the_operator_jacobian_gives_the_solution_of_scipys_differences(changes, tmp_path):
    scene = Scene.default().with_values(changes) if changes else Scene.default()
    (a, za, stats_a), (b, zb, stats_b) = (_run(scene, tmp_path / f"{j}.h5", j) for j in ("operator", "differences"))
    assert a["n"].shape[0] == 20 and stats_a["njev"] > 0 and stats_b["njev"] > 0
    worst = {"n": np.max(np.abs(a["n"] - b["n"]) / a["n"]),
             "T": np.max(np.abs(a["T"] - b["T"]) / a["T"]),
             "u": np.max(np.abs(a["u"] - b["u"]) / _thermal_speed_at_faces(a["T"], scene.mass)),
             "z_cm": np.max(np.abs(za - zb) / np.abs(za))}
    assert all(value < 20 * RTOL for value in worst.values()), {k: v / RTOL for k, v in worst.items()}
    # not the same computation twice: the two paths differ (in the last digits the tolerance leaves free)
    assert worst["n"] > 1e-3 * RTOL


def test_an_unknown_jacobian_is_one_line(tmp_path):
    with pytest.raises(SceneError, match=r"jacobian = 'analytic' is not allowed; use one of operator, differences"):
        simulate(Scene.default(), tmp_path / "x.h5", duration=0.1, jacobian="analytic", progress=False)
    assert not list(tmp_path.iterdir())
