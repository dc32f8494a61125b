"""Folds of the steady branch against the inelasticity (hydro.steady_branch), on several grids:
a fold that moves with the grid is a resolution artefact, one that stays is the continuum's
statement that the Leidenfrost state ceases to exist there.

Prints, for the default scene's F = 12 and F = 16 (same a0, f0) and the model of each row,
every fold and where the branch ends (e or s, φ_max, z_CM), with the run time; writes
benchmarks/results/steady_branch_folds.md.

    cd /work/main && OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/steady_branch_folds.py
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

from tqdm import tqdm

from hydro.model import ContinuumModel
from hydro.steady_branch import steady_branch
from lfo.scene import Scene

RESULTS = Path(__file__).resolve().parent / "results"
CASES = [(12, "constant e = 0.93", ContinuumModel(), 1.5, cells) for cells in (400, 800, 1600)] + \
        [(16, "constant e = 0.93", ContinuumModel(), 1.5, cells) for cells in (800, 1600)] + \
        [(F, "eps_eff + kinetic plate", ContinuumModel(inelasticity="effective", bottom="kinetic"), 3.0, 800)
         for F in (12, 16)]


def main() -> int:
    RESULTS.mkdir(exist_ok=True)
    base = Scene.default()
    lines = [f"# Steady branch folds (issue 9)\n\nmachine: {platform.node()}, {os.cpu_count()} cores; command: "
             "`OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/steady_branch_folds.py`; parameter s "
             "multiplies every inelasticity (s = 1: the model).\n",
             "| F | model | cells | s reached | result | seconds |", "|---|---|---|---|---|---|"]
    for F, label, model, s_max, cells in tqdm(CASES, desc="branches", file=sys.stderr):
        scene = base if F == base.layers else base.with_values({"grains.layers": F})
        start = time.perf_counter()
        branch = steady_branch(scene, model, cells=cells, s_max=s_max, progress=False)
        text = branch.describe().replace("\n", "<br>")
        lines.append(f"| {F} | {label} | {cells} | {branch.s.max():.4g} | {text} | {time.perf_counter() - start:.1f} |")
    out = "\n".join(lines) + "\n"
    print(out)
    (RESULTS / "steady_branch_folds.md").write_text(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
