"""Folds of the steady branch against the inelasticity (hydro.steady_branch), on several grids:
a fold that moves with the grid is a resolution artefact, one that stays is the continuum's
statement that the Leidenfrost state ceases to exist there.

Prints, for the default scene's F = 12 and F = 16 (same a0, f0) and the model of each row,
every fold and where the branch ends (e or s, φ_max, z_CM), with the run time; writes
studies/results/steady_branch_folds.md.

    OMP_NUM_THREADS=1 python studies/steady_branch_folds.py [--out FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from hydro.model import ContinuumModel
from hydro.steady_branch import steady_branch
from lfo.core import provenance
from lfo.core.scene import Scene

RESULTS = Path(__file__).resolve().parent / "results"
CASES = [(12, "constant e = 0.93", ContinuumModel(), 1.5, cells) for cells in (400, 800, 1600)] + \
        [(16, "constant e = 0.93", ContinuumModel(), 1.5, cells) for cells in (800, 1600)] + \
        [(F, "eps_eff + kinetic plate", ContinuumModel(inelasticity="effective", bottom="kinetic"), 3.0, 800)
         for F in (12, 16)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(RESULTS / "steady_branch_folds.md"), help="table to write (default: %(default)s)")
    args = parser.parse_args(argv)
    record = provenance.stamp()
    base = Scene.default()
    lines = ["Parameter s multiplies every inelasticity (s = 1: the model).\n",
             "| F | model | cells | s reached | result | seconds |", "|---|---|---|---|---|---|"]
    for F, label, model, s_max, cells in tqdm(CASES, desc="branches", file=sys.stderr):
        scene = base if F == base.layers else base.with_values({"grains.layers": F})
        start = time.perf_counter()
        branch = steady_branch(scene, model, cells=cells, s_max=s_max, progress=False)
        text = branch.describe().replace("\n", "<br>")
        lines.append(f"| {F} | {label} | {cells} | {branch.s.max():.4g} | {text} | {time.perf_counter() - start:.1f} |")
    print("\n".join(lines))
    print(f"wrote {provenance.write_markdown(args.out, 'Steady branch folds', chr(10).join(lines), record)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
