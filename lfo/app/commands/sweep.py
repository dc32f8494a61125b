"""``lfo sweep``: a sweep file's tasks on dask.distributed, resumable; its table and the paper's fits.

    lfo sweep SWEEP.toml --dry-run                 # the points, their groups and estimated CPU time
    lfo sweep SWEEP.toml [--out DIR] [--workers N | --scheduler tcp://HOST:8786] [--retry-failed]
    lfo sweep --report DIR                         # the paper's fits of DIR's table (report.md, report.json)

The sweep file's format is in :mod:`lfo.app.sweep.file`, the tasks in :mod:`lfo.app.sweep.tasks`, the
store in :mod:`lfo.app.sweep.store`, the execution in :mod:`lfo.app.sweep.run`, the fits in
:mod:`lfo.app.sweep.report`. Exit code 0 only when every task finished; 1 when some failed (the
last line says where their messages are); 2 for a bad sweep file or option.
"""

from __future__ import annotations

import sys
from pathlib import Path

from lfo.core.errors import UserError


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help="run a sweep file's (point, route, seed) tasks on dask.distributed; fit the paper's scalings",
        description="Expand SWEEP.toml into tasks, run those not finished in --out on a dask.distributed "
                    "cluster (default: a LocalCluster, one single-threaded worker per core) and rebuild "
                    "DIR/summary.csv and DIR/summary.jsonl; or fit the paper's scalings to DIR's table.")
    parser.add_argument("sweep", nargs="?", metavar="SWEEP.toml", help="the sweep file (lfo/app/sweep/file.py)")
    parser.add_argument("--out", metavar="DIR", help="the store: run files, rows, table (default: out/sweep-NAME)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="worker processes of the LocalCluster (default: one per core)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="join the running dask scheduler at ADDRESS (tcp://host:8786) instead")
    parser.add_argument("--dry-run", action="store_true", help="list the tasks with their groups and CPU estimate")
    parser.add_argument("--retry-failed", action="store_true", help="run the failed tasks again")
    parser.add_argument("--report", metavar="DIR", help="fit the paper's scalings to DIR's table")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    if args.report is not None:
        if args.sweep is not None:
            raise UserError("--report DIR reads DIR's table; give no SWEEP.toml with it")
        return _report(Path(args.report))
    if args.sweep is None:
        raise UserError("SWEEP.toml is required (or --report DIR)")
    from lfo.app.sweep.file import read_sweep

    sweep = read_sweep(args.sweep)
    tasks = sweep.tasks()
    if args.dry_run:
        _dry_run(tasks)
        return 0
    from lfo.app.sweep.run import final_line, run_sweep

    out = Path(args.out) if args.out else Path("out") / f"sweep-{Path(args.sweep).stem}"
    try:
        outcome = run_sweep(tasks, out, workers=args.workers, scheduler=args.scheduler,
                            retry_failed=args.retry_failed, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted; the finished tasks are in {out}; run the same command again to resume",
              file=sys.stderr)
        raise
    print(final_line(outcome, out))
    return 0 if outcome.complete else 1


def _dry_run(tasks) -> None:
    from lfo.core.errors import SceneError
    from lfo.app.sweep.estimate import BASIS, cpu_seconds
    from lfo.app.sweep.run import unique_tasks

    unique = unique_tasks(tasks)
    print(f"{len(unique)} tasks" + (f" ({len(tasks) - len(unique)} duplicates merged)" if len(unique) < len(tasks) else ""))
    print(f"{'point':>5}  {'route':<15}{'seed':>5}{'Gamma':>8}{'S_d':>8}{'B':>7}{'N':>7}{'F':>7}"
          f"{'CPU s':>9}  keys")
    total = 0.0
    for task in unique:
        keys = " ".join(f"{k}={v}" for k, v in task.changes.items())
        seed = "" if task.seed is None else task.seed
        try:
            scene = task.scene()
        except SceneError as exc:
            print(f"{task.point:5d}  {task.route:<15}{seed!s:>5}  invalid: {exc}  [{keys}]")
            continue
        cost = cpu_seconds(task, scene)
        total += cost
        print(f"{task.point:5d}  {task.route:<15}{seed!s:>5}{scene.Gamma:8.2f}{scene.S_d:8.1f}{scene.B:7.2f}"
              f"{scene.n_particles:7d}{scene.layers:7.2f}{cost:9.1f}  {keys}")
    print(f"estimated CPU time {total:.0f} s ({total / 3600:.2f} CPU-h); {BASIS}")


def _report(out: Path) -> int:
    from lfo.app.sweep.report import fit_report, markdown, write_report

    report = fit_report(out)
    md, js = write_report(out, report)
    print(markdown(report))
    print(f"wrote {md} and {js}")
    return 0
