"""The continuum's LFO eigenmode over the paper's parameter range: scaling fits, and their grid error.

The sweep of ``lfo eigen --main-model --sweep`` (:mod:`linear_stability.sweep`: the points of
:func:`~linear_stability.sweep.paper_design`, d × F × S_d at a0 = 4 mm, under
``lfo.routes.main_job_model()`` on ``--cells`` stretched cells), its fits (α of f_LFO ∝ S_d^−α per
series, β of f̃ ∝ B^β, γ of τ/τ_d ∝ B^γ) and every point's row, then the grid error: five points
recomputed on each of ``--grid-cells`` (400, 800, 1600), f_LFO and τ side by side with the relative
error of the coarsest against the finest grid.

Every point is stored as it finishes (JSON lines in ``--store``, default ``out/eigen_sweep.jsonl`` of the
repository, and one file per grid of the check beside it), so an interrupted run resumes.

    OMP_NUM_THREADS=1 python studies/eigen_sweep.py [--cells 400] [--grid-cells 400 800 1600]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfo import provenance
from lfo.compare import describe_model
from lfo.routes import main_job_model
from linear_stability.sweep import fit_scalings, markdown_report, paper_design, run_sweep

RESULTS = Path(__file__).resolve().parent / "results"
STORE = provenance.REPOSITORY / "out" / "eigen_sweep.jsonl"
GRID_POINTS = tuple({"d": d, "F": F, "a0": 4e-3, "S_d": S_d}
                    for d, F, S_d in ((0.5e-3, 4, 500), (0.5e-3, 12, 100), (1e-3, 12, 200), (2.5e-3, 8, 200),
                                      (1e-3, 16, 300)))
"""(d [m], F, a0 [m], S_d) of the grid check: small and large d, F and S_d."""


def grid_section(model, cells: list[int], store: Path, main_cells: int) -> str:
    """The grid-error table of GRID_POINTS on each of ``cells`` (the sweep's own rows where cells agree)."""
    by_cells = {}
    for n in cells:
        path = store if n == main_cells else store.with_name(f"{store.stem}_grid{n}{store.suffix}")
        by_cells[n] = run_sweep(list(GRID_POINTS), path, model=model, cells=n)
    lines = ["## Grid error", "",
             f"The {cells[0]}-cell points against {' and '.join(map(str, cells[1:]))} stretched cells "
             "(`linear_stability.sweep.evaluate_point` on each grid, same model; a point whose steady solve fails "
             "is solved on twice the cells, shown in brackets):", "",
             f"| d (mm) | F | S_d | f_LFO {' / '.join(map(str, cells))} cells (Hz) | τ {' / '.join(map(str, cells))} (ms) "
             f"| error of {cells[0]} vs {cells[-1]}: f, τ |", "|---|---|---|---|---|---|"]
    for point in GRID_POINTS:
        rows = [next(r for r in by_cells[n] if all(r[k] == point[k] for k in point)) for n in cells]
        head = f"| {1e3 * point['d']:g} | {point['F']} | {point['S_d']:g} |"
        if any("error" in r for r in rows):
            lines.append(head + " " + "; ".join(r["error"] for r in rows if "error" in r)[:300] + " | | |")
            continue
        moved = f"({rows[0]['cells']}) " if rows[0]["cells"] != cells[0] else ""
        f = " / ".join(f"{r['f_lfo_hz']:.5f}" for r in rows)
        tau = " / ".join(f"{1e3 * r['tau_s']:.2f}" for r in rows)
        ef = abs(rows[0]["f_lfo_hz"] / rows[-1]["f_lfo_hz"] - 1)
        et = abs(rows[0]["tau_s"] / rows[-1]["tau_s"] - 1)
        lines.append(head + f" {moved}{f} | {tau} | {100 * ef:.2g} %, {100 * et:.2g} % |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cells", type=int, default=400, help="stretched cells of the sweep")
    parser.add_argument("--grid-cells", type=int, nargs="+", default=[400, 800, 1600],
                        help="grids of the grid check, coarsest first (none: no check)")
    parser.add_argument("--store", default=str(STORE), help="JSON-lines store of the points (default: %(default)s)")
    parser.add_argument("--out", default=str(RESULTS / "eigen_sweep.md"), help="page to write (default: %(default)s)")
    args = parser.parse_args(argv)
    record = provenance.stamp()
    model, store = main_job_model(), Path(args.store)
    store.parent.mkdir(parents=True, exist_ok=True)
    rows = run_sweep(paper_design(), store, model=model, cells=args.cells)
    fit = fit_scalings(rows)
    header = (f"Model: {describe_model(model)}; {args.cells} stretched cells (twice that where the steady solve "
              f"fails); compute time of the points {sum(r.get('seconds', 0.0) for r in rows):.0f} s (wall, summed).")
    text = markdown_report(rows, fit, header)
    if args.grid_cells:
        text += "\n" + grid_section(model, sorted(args.grid_cells), store, args.cells) + "\n"
    print(text)
    provenance.write_markdown(args.out, "Eigen-mode scaling sweep", text, record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
