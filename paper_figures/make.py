"""Run the sweep the paper's figures need and draw them (``lfo figures``).

The grid is :data:`GRID` (paper_grid.toml, the paper's simulations) or :data:`QUICK_GRID`
(quick_grid.toml: a few short runs). Its tasks go through the sweep engine exactly as with
``lfo sweep`` (:func:`lfo.app.sweep.run.run_sweep` into ``OUT/store``: finished points are reused,
interrupted ones resumed), then every requested figure module draws from the store's rows and
run files into ``OUT``, and RESULTS.md is written (:mod:`paper_figures.results`). The camera
figures 3 and 4 make their own particle run (paper_figures.fig3_camera), kept in ``OUT/store/camera``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from lfo.core.errors import UserError
from lfo.app.sweep.file import read_sweep
from lfo.app.sweep.run import SweepOutcome, run_sweep
from paper_figures import fig3_camera, fig4_camera_check, fig5, fig6, fig7, fig8, fig9, fig10
from paper_figures.common import FigureInput
from paper_figures.results import write_results

HERE = Path(__file__).resolve().parent
GRID = HERE / "paper_grid.toml"
QUICK_GRID = HERE / "quick_grid.toml"
FIGURES = {m.NUMBER: m for m in (fig3_camera, fig4_camera_check, fig5, fig6, fig7, fig8, fig9, fig10)}
STORE = "store"


@dataclass
class Made:
    """What :func:`make_figures` did: the sweep's outcome, the files written, the store."""

    outcome: SweepOutcome
    files: list
    store: Path
    results: Path | None


def parse_only(text: str | None) -> list[int]:
    """``"5,6"`` -> [5, 6]; None -> every figure (UserError naming a number that is not one)."""
    if text is None:
        return sorted(FIGURES)
    numbers = []
    for part in text.split(","):
        part = part.strip()
        if not part.isdigit() or int(part) not in FIGURES:
            raise UserError(f"--only {text!r}: {part!r} is not a figure of paper_figures; allowed: "
                            f"comma-separated numbers from {', '.join(map(str, sorted(FIGURES)))}")
        numbers.append(int(part))
    return sorted(set(numbers))


def contact_law(sweep) -> str:
    """The base scene's restitution laws, as text for RESULTS.md."""
    c = sweep.base.contacts
    return f"particle–particle {c.particle.restitution}, particle–wall/plate {c.wall.restitution}"


def paper_grid_estimate() -> str:
    """One sentence: the paper grid's task count and estimated CPU time (lfo.app.sweep.estimate, as
    ``lfo sweep paper_figures/paper_grid.toml --dry-run``)."""
    from lfo.app.sweep.estimate import cpu_seconds
    from lfo.app.sweep.run import unique_tasks

    tasks = unique_tasks(read_sweep(GRID).tasks())
    by_route: dict = {}
    for task in tasks:
        by_route[task.route] = by_route.get(task.route, 0.0) + (cpu_seconds(task, task.scene()) or 0.0)
    parts = ", ".join(f"{route} {seconds / 3600:.2f} CPU-h" for route, seconds in by_route.items())
    return (f"The paper grid ({GRID.name}) is not in this table: {len(tasks)} tasks, estimated "
            f"{sum(by_route.values()) / 3600:.2f} CPU-h ({parts}; lfo.app.sweep.estimate), "
            f"run it with `lfo figures --results paper_figures/RESULTS.md`.")


def make_figures(out: str | Path, quick: bool = False, only: list[int] | None = None, workers: int | None = None,
                 scheduler: str | None = None, results: str | Path | None = None, progress: bool = True,
                 say=print) -> Made:
    """Run the grid's sweep into ``out/store`` (reusing finished tasks), draw the figures into ``out``,
    write RESULTS.md (default ``out/RESULTS.md``). Figures that make their own runs (``USES_GRID =
    False``: the camera figures) need no sweep: with only them requested, none is run and no
    RESULTS.md written (``results`` is then None)."""
    out = Path(out)
    grid = QUICK_GRID if quick else GRID
    sweep = read_sweep(grid)
    store = out / STORE
    numbers = only or sorted(FIGURES)
    needs_grid = any(getattr(FIGURES[n], "USES_GRID", True) for n in numbers)
    outcome = run_sweep(sweep.tasks() if needs_grid else [], store, workers=workers, scheduler=scheduler,
                        progress=progress, say=say)
    label = "(QUICK grid: short runs, low resolution)" if quick else "(paper grid)"
    data = FigureInput([r for r in outcome.rows if r["status"] == "ok"], store.resolve(), out, label, quick)
    files = []
    for number in numbers:
        drawn = FIGURES[number].draw(data)
        files += drawn
        say(f"figure {number}: " + ", ".join(str(p) for p in drawn))
    if not needs_grid:
        return Made(outcome, files, store, None)
    command = "lfo figures" + (" --quick" if quick else "") + (f" --results {results}" if results else "")
    results = Path(results) if results else out / "RESULTS.md"
    note = paper_grid_estimate() if quick else ""
    write_results(results, data.rows, ("QUICK grid (" + grid.name + "), not the paper's grid") if quick
                  else f"the paper grid ({grid.name})", command, contact_law(sweep), note)
    say(f"results: {results}")
    return Made(outcome, files, store, results)
