"""The sweep's store is its folder: the summary table rebuilt from the tasks' row files.

``DIR/rows/NAME.json`` holds one task's row (:mod:`lfo.app.sweep.tasks`); ``DIR/summary.jsonl`` and
``DIR/summary.csv`` are the rows of a sweep's tasks in task order (point, route, seed), rebuilt
from those files after every sweep, so the same files give the same table byte for byte;
``DIR/failed.txt`` lists the failed tasks with their one-line messages. Tables are written to
``.part`` and renamed.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

from lfo.app.sweep.tasks import COST_FIELDS, LFO_FIELDS, SCENE_FIELDS, TASK_FIELDS, row_path

TABLE_JSONL = "summary.jsonl"
TABLE_CSV = "summary.csv"
FAILED = "failed.txt"


def stored_row(out: Path, name: str) -> dict | None:
    """The row of task ``name`` in the store, or None when it has none yet."""
    path = row_path(out, name)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None


def columns(rows: list[dict]) -> list[str]:
    """Task fields, then the points' keys (sorted), the scene's groups, the LFO fields, the cost."""
    fixed = TASK_FIELDS + SCENE_FIELDS + LFO_FIELDS + COST_FIELDS
    keys = sorted({k for r in rows for k in r} - set(fixed))
    return list(TASK_FIELDS) + keys + list(SCENE_FIELDS) + list(LFO_FIELDS) + list(COST_FIELDS)


def rebuild(out: str | Path, tasks) -> list[dict]:
    """Rebuild summary.jsonl, summary.csv and failed.txt of ``tasks`` from their row files;
    returns the rows (tasks without a row file yet are left out)."""
    out = Path(out)
    rows = [row for row in (stored_row(out, t.name) for t in tasks) if row is not None]
    names = columns(rows)
    _write(out / TABLE_JSONL, "".join(json.dumps({k: r.get(k) for k in names}) + "\n" for r in rows))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=names, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: "" if r.get(k) is None else r[k] for k in names})
    _write(out / TABLE_CSV, text.getvalue())
    _write(out / FAILED, "".join(f"{r['name']}: {r['message']}\n" for r in rows if r["status"] == "failed"))
    return rows


def read_table(out: str | Path) -> list[dict]:
    """The rows of DIR/summary.jsonl (SweepStoreError-free: a missing table is an empty list)."""
    path = Path(out) / TABLE_JSONL
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _write(path: Path, text: str) -> None:
    part = path.with_name(path.name + ".part")
    part.write_text(text)
    os.replace(part, path)
