"""Time of the continuum's steady state (hydro.steady) after compilation.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_hydro_steady.py [--repeat 3]
        [--model default|main-job|both] [--layers 8 12 16] [--cells 800]

For the default scene (paper Fig. 8) at each F = ``--layers`` and each model — the library
default ``ContinuumModel()`` (constant e = 0.93, flux wall) and/or ``lfo.app.routes.ContinuumModel.main_job()``
(ε_eff(T), kinetic plate) — prints the median, min and max over ``--repeat`` runs of the wall
time and of the process CPU time of ``steady(scene)`` from scratch, and the Newton iterations
and continuation steps it took; then, for the first F, a warm start from a neighbouring scene's
state (a parameter sweep's case: a0 changed by 1 %), one operator evaluation (and one of the
two-temperature gas at that state with T_z = 1.2 T) and one Jacobian.
The first call of each model (numba compilation / cache load) is excluded. The machine's load
(``os.getloadavg``) is printed before and after: on a shared machine the wall time grows with
the load, the CPU time much less. Target: < 0.5 s for the default scene.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from hydro.fv_operator import FVOperator  # noqa: E402
from hydro.model import ContinuumModel  # noqa: E402
from hydro.steady import DEFAULT_CELLS, steady  # noqa: E402
from lfo.core import provenance  # noqa: E402
from lfo.core.errors import SolverError  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402

MODELS = {"default": ("ContinuumModel()", ContinuumModel),
          "main-job": ("ContinuumModel.main_job() = ContinuumModel(inelasticity='effective', bottom='kinetic')",
                       ContinuumModel.main_job)}


def _timed(fn, repeat):
    """(wall times, CPU times, last result or the SolverError it raised)."""
    wall, cpu, result = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            result = fn()
        except SolverError as error:
            result = error
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return wall, cpu, result


def _line(label, times):
    print(f"  {label:<44s} median {statistics.median(times):8.4f} s   min {min(times):8.4f}   "
          f"max {max(times):8.4f}   (n = {len(times)})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--model", choices=[*MODELS, "both"], default="both")
    parser.add_argument("--layers", type=float, nargs="+", default=[12.0])
    parser.add_argument("--cells", type=int, default=DEFAULT_CELLS)
    args = parser.parse_args(argv)
    print(provenance.markdown_stamp(), end="")
    base = Scene.default()
    for name in (MODELS if args.model == "both" else [args.model]):
        label, make = MODELS[name]
        model = make()
        steady(base.with_values({"grains.layers": 6}), model, cells=200)      # compile / load the caches
        print(f"model {name}: {label}, {args.cells} cells")
        first = None
        for F in args.layers:
            scene = base.with_values({"grains.layers": F})
            wall, cpu, state = _timed(lambda: steady(scene, model, cells=args.cells), args.repeat)
            print(f" F = {F:g}")
            _line("steady(scene) from scratch, wall", wall)
            _line("steady(scene) from scratch, CPU", cpu)
            if isinstance(state, SolverError):
                print(f"    SolverError: {state}")
                continue
            d = state.diagnostics
            print(f"    z_cm = {1e3 * state.z_cm:.6f} mm, density max at {1e3 * state.z_density_max:.3f} mm, "
                  f"T_plate = {state.summary()['T_plate_over_mgd']:.1f} m g d; Newton iterations "
                  f"{d['newton_iterations']} (on the requested grid: "
                  f"{d.get('target_newton_iterations', d['newton_iterations'])}), continuation steps "
                  f"{d['continuation_steps']}")
            first = first or (scene, state)
        if first is None:
            continue
        scene, state = first
        neighbour = scene.with_values({"driving.amplitude": 1.01 * scene.driving.amplitude})
        wall, _, warm = _timed(lambda: steady(neighbour, model, cells=args.cells, initial=state), args.repeat)
        _line(f"F = {scene.layers:g}: steady(a0 + 1 %, initial=state)", wall)
        if not isinstance(warm, SolverError):
            print(f"    warm start: Newton iterations {warm.diagnostics['newton_iterations']}, "
                  f"z_cm = {1e3 * warm.z_cm:.3f} mm")
        op, y = state.operator, state.state
        wall, _, _ = _timed(lambda: [op.rhs(0.0, y) for _ in range(100)], args.repeat)
        _line("100 x op.rhs", wall)
        two_t = FVOperator(scene, dataclasses.replace(model, two_temperature=True), op.grid)
        n, T = y[op.n_slice], y[op.energy_slice] / (1.5 * y[op.n_slice])
        y_2t = two_t.state(n, T, T_z=1.2 * T)
        wall, _, _ = _timed(lambda: [two_t.rhs(0.0, y_2t) for _ in range(100)], args.repeat)
        _line("100 x op.rhs, two-temperature gas", wall)
        wall, _, _ = _timed(lambda: op.jacobian(0.0, y), args.repeat)
        _line("op.jacobian (coloured FD, 15 evaluations)", wall)
    print(f"load average after: {provenance.load_text()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
