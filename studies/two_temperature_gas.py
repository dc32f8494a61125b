"""The two-temperature gas against the particles: T_z/T_xy next to the plate, and what each continuum route gives.

For one particle run of the default scene (``--run RUN.h5``, with snapshots) the page lists

1. the particles' measured T_z/T_xy(z) near the plate (particles.profiles, plate's mean frame);
2. the moving plate (docs/continuum_vs_particles.md's best route): the one-temperature full model's periodic
   state (μ_w fixed), then the two-temperature model iterated from it (T_z = T to start), with and without the
   density-gradient heat flux μ; its periodic state, Floquet LFO and T_z/T_xy(z), or the failure;
3. the fixed plate: the two-temperature steady state of the main job's model (800 stretched cells), or the
   failure.

No constant of the new model is calibrated; μ_w is held at the one-temperature model's value (``--mu-w``).
Writes studies/results/two_temperature_gas.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from hydro.model import ContinuumModel
from hydro.plate_frame import PeriodMap, periodic_state, plate_frame_operator, transfer_state
from hydro.steady import steady
from lfo.core import provenance
from lfo.core.errors import SolverError
from lfo.core.runfile import RunFile
from particles.profiles import run_profiles

HEIGHTS_MM = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)


def _ratio_at(z, Tz, Txy, heights_mm):
    return [float(np.interp(1e-3 * h, z, Tz / Txy)) for h in heights_mm]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", required=True, help="particle run file of the scene (with snapshots)")
    parser.add_argument("--mu-w", type=float, default=0.0487, help="kinetic-form side-wall friction, held fixed")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "two_temperature_gas.md"))
    args = parser.parse_args(argv)
    record = provenance.stamp()
    with RunFile(args.run) as run:
        scene = run.scene
    lines = [f"Run {args.run}; the continuum: full closures, μ_w = {args.mu_w:g} (kinetic form), 100 cells on a "
             "40 mm column, θ = 1, 64 steps per period.\n"]

    pr = run_profiles(args.run)
    ratio_p = _ratio_at(pr.z, pr.temperature_z, pr.temperature_xy, HEIGHTS_MM)
    lines += ["## T_z/T_xy above the plate's mean position\n",
              "| | " + " | ".join(f"{h:g} mm" for h in HEIGHTS_MM) + " |",
              "|---|" + "---|" * len(HEIGHTS_MM),
              f"| particles ({pr.snapshots} snapshots) | " + " | ".join(f"{r:.2f}" for r in ratio_p) + " |"]

    base = dataclasses.replace(ContinuumModel.full(), wall_friction=args.mu_w, friction_form="kinetic")
    op1 = plate_frame_operator(scene, base, 100, 0.04, 3.0)
    began = time.perf_counter()
    one = periodic_state(PeriodMap(op1, 64), progress=False)
    routes = [f"- one temperature: periodic state after {one.periods} periods (converged {one.converged}), "
              f"z_CM {1e3 * one.z_cm_mean:.2f} mm, {time.perf_counter() - began:.0f} s"]
    for label, model in (("two temperatures", dataclasses.replace(base, two_temperature=True)),
                         ("two temperatures, no μ term", dataclasses.replace(base, two_temperature=True, mu_term=False))):
        op2 = plate_frame_operator(scene, model, 100, 0.04, 3.0)
        began = time.perf_counter()
        try:
            two = periodic_state(PeriodMap(op2, 64), y0=transfer_state(one.state, op1, op2), ramp_periods=0,
                                 progress=False)
        except SolverError as exc:
            routes.append(f"- {label}, from the one-temperature state: **fails**: {exc}")
            continue
        Tz = op2.vertical_temperature(two.state)
        T = op2.fields(two.state)[2]
        ratio = _ratio_at(op2.grid.centres, Tz, 0.5 * (3.0 * T - Tz), HEIGHTS_MM)
        routes.append(f"- {label}: periodic state after {two.periods} periods (converged {two.converged}), z_CM "
                      f"{1e3 * two.z_cm_mean:.2f} mm, T_z/T_xy at phase 0: " + ", ".join(f"{r:.2f}" for r in ratio)
                      + f"; {time.perf_counter() - began:.0f} s")
    began = time.perf_counter()
    try:
        st = steady(scene, dataclasses.replace(ContinuumModel.main_job(), two_temperature=True), cells=800)
        Tz = st.operator.vertical_temperature(st.state)
        ratio = _ratio_at(st.z, Tz, 0.5 * (3.0 * st.T - Tz), HEIGHTS_MM)
        routes.append(f"- fixed plate, main-job model, two temperatures: z_CM {1e3 * st.z_cm:.2f} mm, T_z/T_xy: "
                      + ", ".join(f"{r:.2f}" for r in ratio) + f"; {time.perf_counter() - began:.0f} s")
    except SolverError as exc:
        routes.append(f"- fixed plate, main-job model, two temperatures (800 cells): **fails**: {exc}")
    lines += ["\n## The continuum's routes\n"] + routes
    for line in lines:
        print(line, flush=True)
    provenance.write_markdown(args.out, "The two-temperature gas: T_z/T_xy next to the plate and the continuum's routes",
                              "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
