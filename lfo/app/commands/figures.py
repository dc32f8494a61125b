"""``lfo figures``: the paper's Figs. 3–10 from our own simulations (paper_figures/).

    lfo figures [--quick] [--only 5,6] [--out DIR] [--workers N | --scheduler ADDRESS] [--results PATH]

Runs the sweep of paper_figures/paper_grid.toml (``--quick``: quick_grid.toml) into DIR/store
through the sweep engine (finished points reused, interrupted ones resumed), draws each figure
as DIR/figN_*.png, .pdf and .csv and writes RESULTS.md. Exit code 0 when every task finished,
1 when some failed (the figures are drawn from the others), 2 for a bad option.
"""

from __future__ import annotations

import sys
from pathlib import Path


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "figures", help="run the paper's simulation grid (reusing finished points) and draw its Figs. 3-10",
        description="Run paper_figures/paper_grid.toml (or --quick: quick_grid.toml) on the sweep engine "
                    "and draw the paper's Figs. 3-10 (PNG, PDF, CSV) and RESULTS.md into --out.")
    parser.add_argument("--quick", action="store_true", help="the quick grid: a few short runs (minutes)")
    parser.add_argument("--only", metavar="5,6", help="comma-separated figure numbers (default: 3-10)")
    parser.add_argument("--out", metavar="DIR", help="figures and store (default: out/paper_figures[_quick])")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="worker processes of the LocalCluster (default: one per core)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="join the running dask scheduler at ADDRESS instead")
    parser.add_argument("--results", metavar="PATH", help="where RESULTS.md goes (default: DIR/RESULTS.md)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.core.errors import UserError
    from paper_figures.make import make_figures, parse_only

    if args.workers is not None and args.scheduler is not None:
        raise UserError(f"--workers {args.workers} is not allowed with --scheduler {args.scheduler} "
                        "(the cluster has its own workers); give one of them")
    only = parse_only(args.only)
    out = Path(args.out) if args.out else Path("out") / ("paper_figures_quick" if args.quick else "paper_figures")
    try:
        made = make_figures(out, quick=args.quick, only=only, workers=args.workers, scheduler=args.scheduler,
                            results=args.results, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted; the finished tasks are in {out / 'store'}; run the same command again to resume",
              file=sys.stderr)
        raise
    from lfo.app.sweep.run import final_line

    print(final_line(made.outcome, made.store))
    return 0 if made.outcome.complete else 1
