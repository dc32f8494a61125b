"""lfo sweep on a LocalCluster: speed-up of 2 workers over 1, and dask's overhead per task.

    OMP_NUM_THREADS=1 python benchmarks/bench_sweep.py [--tasks 8] [--duration 10] [--repeat 1]

The tasks: the default column (N = 300) with seeds 1..TASKS, DURATION simulated seconds each, the
particle route of ``lfo sweep`` (simulation, then the LFO analysis and the profiles). Each sweep runs
into a fresh store with ``lfo.app.sweep.run.run_sweep`` (cluster start-up included). Printed:

- wall time with 1 and 2 workers (median of the repeats) and the speed-up;
- the tasks' own CPU seconds (the engine's, from the run files);
- overhead per task: in wall time, (wall − Σ engine CPU / workers) / tasks, which a loaded machine
  inflates; in CPU time, (CPU of the driver and the worker processes − Σ engine CPU) / tasks, which
  it does not — the cluster's start, the workers' imports and numba cache loads, the analysis of
  each run and dask's scheduling;
- dask's scheduling round trip per task: 200 no-op tasks through the same submit / as_completed
  path on a running 1-worker cluster.

The machine is shared: the load average is printed before and after; compare figures at equal load.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path

from lfo.app.sweep.file import sweep_from_dict
from lfo.app.sweep.run import run_sweep


def _noop(i):
    return i


def scheduling_round_trip(count: int = 200) -> float:
    """Seconds per no-op task submitted and collected on a running single-worker LocalCluster."""
    from distributed import Client, LocalCluster, as_completed

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        client.submit(_noop, -1).result()
        start = time.perf_counter()
        futures = [client.submit(_noop, i, pure=False) for i in range(count)]
        for future in as_completed(futures):
            future.result()
        return (time.perf_counter() - start) / count


def _cpu_total() -> float:
    """CPU seconds of this process and of its reaped children (the LocalCluster's worker processes)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def one_sweep(tasks, workers: int) -> tuple[float, float, float]:
    """(wall s, Σ task CPU s, CPU s of driver and workers together) of the tasks on a fresh store."""
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as folder:
        start, cpu = time.perf_counter(), _cpu_total()
        outcome = run_sweep(tasks, Path(folder), workers=workers, progress=False, say=lambda *_: None)
        wall, cpu = time.perf_counter() - start, _cpu_total() - cpu
        if not outcome.complete:
            raise SystemExit(f"sweep incomplete: {outcome.failed} failed")
        return wall, sum(r["cpu_seconds"] for r in outcome.rows), cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=8)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated s per task")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    tasks = sweep_from_dict({"routes": {"particles": {"duration": args.duration,
                                                      "seeds": list(range(1, args.tasks + 1))}}}).tasks()
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores; load average before "
          f"{os.getloadavg()[0]:.2f} (1 min) {os.getloadavg()[1]:.2f} (5 min)")
    print(f"command: OMP_NUM_THREADS=1 python benchmarks/bench_sweep.py --tasks {args.tasks} "
          f"--duration {args.duration:g} --repeat {args.repeat}")
    results = {}
    for workers in (1, 2):
        runs = [one_sweep(tasks, workers) for _ in range(args.repeat)]
        results[workers] = tuple(statistics.median(r[k] for r in runs) for k in range(3))
        wall, engine, cpu = results[workers]
        print(f"{workers} worker(s): wall {wall:.1f} s, the engine's CPU {engine:.1f} s, CPU of driver and "
              f"workers {cpu:.1f} s (load now {os.getloadavg()[0]:.2f})")
        print(f"  overhead per task: wall {(wall - engine / workers) / args.tasks:.2f} s, "
              f"CPU {(cpu - engine) / args.tasks:.2f} s (cluster start, imports, numba cache loads, analysis, "
              "scheduling)")
    print(f"speed-up 2 workers / 1 worker: {results[1][0] / results[2][0]:.2f}")
    print(f"dask scheduling round trip per task: {1e3 * scheduling_round_trip():.2f} ms")
    print(f"load average after {os.getloadavg()[0]:.2f} (1 min)")


if __name__ == "__main__":
    main()
