"""Running a sweep's tasks on dask.distributed, into its store (the output folder).

By default a ``LocalCluster`` with one single-threaded worker process per core (``workers``
to change it); with ``scheduler`` (``tcp://host:8786``) the tasks go to an existing cluster,
whose workers must see the same folder (a shared file system) and this package. Each task is
submitted under its name (:attr:`lfo.app.sweep.file.Task.name`, a hash of its scene) with dask's
``retries``; a worker that dies (killed, out of memory) has its task rescheduled by the
scheduler on another worker (``distributed.scheduler.allowed-failures`` times), where the
particle run resumes from the run file's last checkpoint. A task writes its own row file, so a
task run twice leaves one row.

Finished tasks (a row file with status "ok") are not submitted again, nor failed ones unless
``retry_failed``. Ctrl-C closes the cluster, rebuilds the table of what has finished and
re-raises; the next run resumes the interrupted tasks from their checkpoints.
"""

from __future__ import annotations

import importlib.util
import logging
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from lfo.core.progress import progress_bar

from lfo.core.errors import UserError
from lfo.app.sweep.store import FAILED, TABLE_CSV, rebuild, stored_row
from lfo.app.sweep.tasks import failed_row, run_task, write_row

#: Retries of a task that raised an exception other than a UserError (a lost worker is handled by
#: the scheduler's allowed-failures, not by this).
RETRIES = 1


@dataclass
class SweepOutcome:
    """What a sweep did: task counts and the rebuilt rows."""

    tasks: int
    skipped: int
    ran: int
    failed: int
    rows: list
    seconds: float

    @property
    def complete(self) -> bool:
        return self.failed == 0 and len(self.rows) == self.tasks


def unique_tasks(tasks) -> list:
    """The tasks with distinct names (two points with the same scene are one task), in order."""
    seen, out = set(), []
    for task in tasks:
        if task.name not in seen:
            seen.add(task.name)
            out.append(task)
    return out


def run_sweep(tasks, out: str | Path, workers: int | None = None, scheduler: str | None = None,
              retry_failed: bool = False, progress: bool = True, say=print) -> SweepOutcome:
    """Run every task not finished in ``out`` on dask.distributed; rebuild the table; return the outcome."""
    out = Path(out).resolve()
    (out / "runs").mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    tasks = unique_tasks(tasks)
    todo = [t for t in tasks if not _finished(out, t, retry_failed)]
    say(f"sweep: {len(tasks)} tasks, {len(tasks) - len(todo)} already finished in {out}, {len(todo)} to run")
    try:
        if todo:
            _submit_all(todo, out, workers, scheduler, progress, say)
    finally:
        rows = rebuild(out, tasks)                          # also after Ctrl-C: what has finished
    return SweepOutcome(tasks=len(tasks), skipped=len(tasks) - len(todo), ran=len(todo),
                        failed=sum(r["status"] == "failed" for r in rows), rows=rows,
                        seconds=time.perf_counter() - start)


def _finished(out: Path, task, retry_failed: bool) -> bool:
    row = stored_row(out, task.name)
    return row is not None and (row["status"] == "ok" or not retry_failed)


def _client(workers: int | None, scheduler: str | None, say):
    try:
        from distributed import Client, LocalCluster
    except ModuleNotFoundError:
        raise UserError("lfo sweep needs dask.distributed; install it with pip install "
                        "'granular-lfo[sweep]' (or dask[distributed])") from None

    if scheduler is not None:
        if workers is not None:
            raise UserError(f"--workers {workers} is not allowed with --scheduler {scheduler} "
                            "(the cluster has its own workers)")
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise UserError(f"--scheduler {scheduler!r}: no dask scheduler answers there ({exc})") from None
        say(f"scheduler {scheduler}: {len(client.scheduler_info()['workers'])} workers")
        return client, None
    count = workers if workers is not None else default_workers()
    if count < 1:
        raise UserError(f"--workers {count} is not allowed; use N >= 1")
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")                     # one core per worker process
    cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=logging.ERROR)
    client = Client(cluster)
    say(f"LocalCluster: {count} single-threaded worker processes")
    return client, cluster


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def _submit_all(todo, out: Path, workers, scheduler, progress: bool, say) -> None:
    client, cluster = _client(workers, scheduler, say)
    from distributed import as_completed

    link = client.dashboard_link if importlib.util.find_spec("bokeh") is not None else None
    say(f"dashboard: {link}" if link else "dashboard: none (install bokeh>=3.1 for the dask dashboard)")
    failed = 0
    try:
        by_key = {}
        for task in todo:
            future = client.submit(run_task, task, str(out), key=task.name, retries=RETRIES, pure=False)
            by_key[future.key] = (future, task)
        bar = progress_bar(total=len(todo), unit="task", desc="sweep", disable=not progress, file=sys.stderr)
        for future in as_completed([f for f, _ in by_key.values()]):
            task = by_key[future.key][1]
            if future.status == "cancelled":                 # the cluster is shutting down
                continue
            if future.status == "finished":
                failed += future.result()["status"] == "failed"
            else:
                exc = future.exception()
                write_row(out, failed_row(task, " ".join(f"{type(exc).__name__}: {exc}".split())))
                failed += 1
            future.release()
            bar.update(1)
            bar.set_postfix(failed=failed)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def final_line(outcome: SweepOutcome, out: Path) -> str:
    """The sweep's last line: how many tasks finished, how many failed and where their messages are."""
    out = Path(out)
    ok = sum(r["status"] == "ok" for r in outcome.rows)
    line = (f"{ok} of {outcome.tasks} tasks finished ({outcome.skipped} were already), "
            f"{outcome.failed} failed; table {out / TABLE_CSV}")
    if outcome.failed:
        line += f"; the failed tasks' messages are in {out / FAILED} (and the rows with status 'failed')"
    return line
