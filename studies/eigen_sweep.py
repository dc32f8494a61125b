"""The continuum's LFO eigenmode over the paper's parameter range: scaling fits, and their grid error.

The paper sweep is the sweep file ``sweeps/eigen_paper.toml`` (d × F × S_d at a0 = 4 mm, the eigen
route under ``hydro.model.ContinuumModel.main_job()`` on its ``cells`` stretched cells), run by the sweep
engine as ``lfo sweep`` runs it (:func:`lfo.app.sweep.run.run_sweep` on dask.distributed, into the
store ``--store``, default ``out/eigen_paper`` of the repository: the folder of
``lfo sweep sweeps/eigen_paper.toml --out out/eigen_paper``). The page gives its fits as
``lfo sweep --report`` does (:mod:`lfo.app.sweep.report`: α of f_LFO ∝ S_d^−α per series, β of
f̃ ∝ B^β, τ/τ_d; the decays of Ĩ_LFO, Ṽ_T² in B) and every point's row, then the grid error: the
five GRID_POINTS as the ``[[point]]`` tables of an in-memory sweep with the same route on each of
``--grid-cells`` (400, 800, 1600), one store per grid beside the sweep's (``STORE_gridN``; on the sweep
file's own ``cells`` the points are its tasks, read from its store, not solved again), f_LFO and τ side
by side with the relative error of the coarsest against the finest grid.

Every task's row is stored as it finishes, so an interrupted run resumes (lfo.app.sweep.store).

    OMP_NUM_THREADS=1 python studies/eigen_sweep.py [--grid-cells 400 800 1600] [--workers N]
    python studies/eigen_sweep.py --sweep small.toml --store /tmp/s --grid-points 1 --grid-cells 60 120
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from lfo.core import provenance
from lfo.app.sweep.file import read_sweep, sweep_from_dict
from lfo.app.sweep.report import fit_report, markdown
from lfo.app.sweep.run import final_line, run_sweep
from lfo.app.sweep.store import stored_row

RESULTS = Path(__file__).resolve().parent / "results"
SWEEP = provenance.REPOSITORY / "sweeps" / "eigen_paper.toml"
STORE = provenance.REPOSITORY / "out" / "eigen_paper"
GRID_POINTS = tuple({"grains.diameter": d, "grains.layers": F, "driving.S_d": S_d}
                    for d, F, S_d in ((0.5e-3, 4, 500.0), (0.5e-3, 12, 100.0), (1e-3, 12, 200.0),
                                      (2.5e-3, 8, 200.0), (1e-3, 16, 300.0)))
"""The grid check's points (d [m], F, S_d; a0 from the sweep file's [set]): small and large d, F and S_d."""


def model_description(route: dict) -> str:
    """The eigen route's model (its ``model`` option, lfo.app.sweep.file.MODELS) in words."""
    from hydro.model import ContinuumModel
    from lfo.app.compare import describe_model

    return describe_model(ContinuumModel.main_job() if route["model"] == "main" else ContinuumModel())


def points_table(rows: list[dict]) -> str:
    """Every point's row of the sweep (SI values in the units of the header)."""
    lines = ["## Points", "",
             "| d (mm) | F | S_d | B | f_LFO (Hz) | τ (ms) | f̃ | τ/τ_d | I_LFO (m² s) | V_T² (m²/s²) | note |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| {_g(r.get('d'), 1e3)} | {_g(r.get('F'))} | {_g(r.get('S_d'))} | | | | | | | | "
                         f"failed: {r['message'][:200]} |")
            continue
        lines.append(f"| {_g(r['d'], 1e3)} | {_g(r['F'])} | {_g(r['S_d'])} | {_g(r['B'])} | {r['f_lfo_hz']:.4f} | "
                     f"{1e3 * r['tau_s']:.2f} | {r['f_tilde']:.4g} | {r['tau_over_tau_d']:.4g} | {_e(r.get('i_lfo'))} | "
                     f"{_e(r.get('v_t2'))} | {r['message']} |")
    return "\n".join(lines)


def _g(value, scale: float = 1.0) -> str:
    return "" if value is None else f"{scale * value:.4g}"


def _e(value) -> str:
    return "—" if value is None else f"{value:.3e}"


def grid_sweep(paper, cells: int, points=GRID_POINTS):
    """The in-memory sweep of the grid check on ``cells``: ``points`` as [[point]] tables on the paper
    sweep's base scene, with its eigen route on that many cells (task names as the paper sweep's when
    the cells agree)."""
    route = {**paper.routes["eigen"], "cells": cells}
    return sweep_from_dict({"scene": paper.base.to_dict(), "point": [dict(p) for p in points],
                            "routes": {"eigen": route}}, source=f"grid check on {cells} cells")


def grid_rows(paper, cells: int, store: Path, points, workers, progress: bool) -> list[dict | None]:
    """The rows of ``points`` on ``cells``: the paper sweep's own (its store, already run) when they are its
    tasks, else those of the grid's store ``STORE_gridN`` beside it, run there."""
    tasks = grid_sweep(paper, cells, points).tasks()
    if {t.name for t in tasks} <= {t.name for t in paper.tasks()}:
        out = store
    else:
        out = store.with_name(f"{store.name}_grid{cells}")
        print(final_line(run_sweep(tasks, out, workers=workers, progress=progress), out))
    return [stored_row(out.resolve(), t.name) for t in tasks]


def grid_section(paper, cells: list[int], store: Path, points, workers, progress: bool) -> str:
    """The grid-error table of ``points`` on each of ``cells``, coarsest first."""
    rows = {n: grid_rows(paper, n, store, points, workers, progress) for n in cells}
    grids = " / ".join(map(str, cells))
    lines = ["## Grid error", "",
             f"The {cells[0]}-cell points against {' and '.join(map(str, cells[1:]))} stretched cells (the eigen "
             "route of the sweep file on each grid, same model; a point whose steady solve fails is solved on "
             "twice the cells, shown in brackets):", "",
             f"| d (mm) | F | S_d | f_LFO {grids} cells (Hz) | τ {grids} (ms) | error of {cells[0]} vs {cells[-1]}: f, τ |",
             "|---|---|---|---|---|---|"]
    for k, point in enumerate(points):
        got = [rows[n][k] for n in cells]
        head = f"| {1e3 * point['grains.diameter']:g} | {point['grains.layers']} | {point['driving.S_d']:g} |"
        if any(r is None or r["status"] != "ok" for r in got):
            why = "; ".join("not run" if r is None else r["message"] for r in got if r is None or r["status"] != "ok")
            lines.append(f"{head} {why[:300]} | | |")
            continue
        used = [_cells_used(r, n) for r, n in zip(got, cells)]
        f = " / ".join(f"{r['f_lfo_hz']:.5f}" + ("" if u == n else f" ({u})") for r, u, n in zip(got, used, cells))
        tau = " / ".join(f"{1e3 * r['tau_s']:.2f}" for r in got)
        ef = abs(got[0]["f_lfo_hz"] / got[-1]["f_lfo_hz"] - 1)
        et = abs(got[0]["tau_s"] / got[-1]["tau_s"] - 1)
        lines.append(f"{head} {f} | {tau} | {100 * ef:.2g} %, {100 * et:.2g} % |")
    return "\n".join(lines)


def _cells_used(row: dict, asked: int) -> int:
    """The cells of a row's steady state (its message: "steady state by METHOD on N cells")."""
    match = re.search(r"on (\d+) cells", row["message"])
    return int(match.group(1)) if match else asked


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sweep", default=str(SWEEP), help="the sweep file with an eigen route (default: %(default)s)")
    parser.add_argument("--store", default=str(STORE), help="the sweep's store folder (default: %(default)s)")
    parser.add_argument("--grid-cells", type=int, nargs="*", default=[400, 800, 1600],
                        help="grids of the grid check (none: no check)")
    parser.add_argument("--grid-points", type=int, default=len(GRID_POINTS), metavar="K",
                        help=f"the first K of the {len(GRID_POINTS)} grid-check points (default: all)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="worker processes of the LocalCluster (default: one per core)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument("--out", default=str(RESULTS / "eigen_sweep.md"), help="page to write (default: %(default)s)")
    args = parser.parse_args(argv)
    if not 0 <= args.grid_points <= len(GRID_POINTS):
        parser.error(f"--grid-points {args.grid_points} is not allowed; use 0 ... {len(GRID_POINTS)}")
    record = provenance.stamp()
    paper = read_sweep(args.sweep)
    if "eigen" not in paper.routes:
        parser.error(f"--sweep {args.sweep}: no [routes.eigen] table; this study fits the eigen route")
    store = Path(args.store)
    outcome = run_sweep(paper.tasks(), store, workers=args.workers, progress=not args.quiet)
    print(final_line(outcome, store))
    route = paper.routes["eigen"]
    rows = [r for r in outcome.rows if r["route"] == "eigen"]
    report = fit_report(store)
    report["routes"] = {"eigen": report["routes"]["eigen"]} if "eigen" in report["routes"] else {}
    text = (f"Sweep file `{Path(args.sweep).name}`, store `{store}`. Model: {model_description(route)}; "
            f"{route['cells']} stretched cells (twice that where the steady solve fails); noise spectrum "
            f"{'on' if route['spectrum'] else 'off'}; compute time of the points "
            f"{sum(r.get('cpu_seconds') or 0.0 for r in rows):.0f} s (CPU, summed).\n\n"
            + markdown(report).split("\n", 2)[2] + "\n" + points_table(rows) + "\n")
    if args.grid_cells and args.grid_points:
        text += "\n" + grid_section(paper, sorted(args.grid_cells), store, GRID_POINTS[:args.grid_points],
                                    args.workers, not args.quiet) + "\n"
    print(text)
    provenance.write_markdown(args.out, "Eigen-mode scaling sweep", text, record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
