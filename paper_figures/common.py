"""What every figure module shares: the store's rows by route and series, the paper's symbols,
one run's spectrum and ξ(t0) curves, and writing a figure as PNG + PDF with its CSV.

A *series* is a fixed (F, d, L), as in :func:`lfo.app.sweep.report.route_fits` (its points may differ
in a0 and S_d); symbols follow the paper's Fig. 6 caption: ○ a0 = 1 mm, □ 2 mm, ◇ 3 mm, ▽ 4 mm.
Particle rows are the symbols, the continuum's Floquet rows (route ``floquet``) the lines (style by a0).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from lfo.analysis.plotting import pyplot, save_figure
from lfo.app.sweep.report import SERIES_DIGITS

PARTICLES = "particles"
CONTINUUM = "floquet"
#: a0 in mm -> the paper's symbol (Fig. 6 caption)
A0_MARKERS = {1.0: "o", 2.0: "s", 3.0: "D", 4.0: "v"}
#: a0 in mm -> the line style of the continuum's curves
A0_LINES = {1.0: (0, (3, 1, 1, 1, 1, 1)), 2.0: "--", 3.0: "-.", 4.0: "-"}
COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:gray")
#: the paper's example scene (Figs. 5, 8): d = 1 mm, F = 12, a0 = 4 mm, S_d = 200
EXAMPLE = {"d": 1e-3, "F": 12.0, "a0": 4e-3, "S_d": 200.0}


@dataclass(frozen=True)
class FigureInput:
    """What a figure module draws from: the store's rows with status "ok" and where things are."""

    rows: list          # the summary rows (lfo.app.sweep.store) with status "ok"
    store: Path         # the sweep's folder (run files are named relative to it)
    out: Path           # where the figure's PNG, PDF and CSV go
    label: str = ""     # e.g. "quick grid", shown in the figure's title
    quick: bool = False  # the quick grid: figures that make their own runs make short ones

    def route(self, route: str) -> list:
        return [r for r in self.rows if r["route"] == route]


def series_key(row) -> tuple:
    """(F, d, L) of a row, F rounded as in the sweep's fits."""
    return (round(row["F"], SERIES_DIGITS), row["d"], row["L"])


def series_label(key) -> str:
    F, d, L = key
    return f"F = {F:g}, d = {1e3 * d:g} mm, L = {L / d:g}d"


def by_series(rows) -> dict:
    """rows grouped by series, each group sorted by S_d, the groups by (d, F)."""
    out: dict = {}
    for r in rows:
        out.setdefault(series_key(r), []).append(r)
    ordered = sorted(out.items(), key=lambda kv: (kv[0][1], kv[0][0]))
    return {k: sorted(v, key=lambda r: (r["S_d"], r["a0"])) for k, v in ordered}


def series_colors(rows) -> dict:
    """One colour per series of ``rows`` (the same series gets the same colour in every figure)."""
    return {key: COLORS[i % len(COLORS)] for i, key in enumerate(by_series(rows))}


def marker(row) -> str:
    """The paper's symbol for the row's a0 (nearest of 1, 2, 3, 4 mm)."""
    return A0_MARKERS[nearest_a0_mm(row)]


ERR_KEYS = {"f_lfo_hz": "f_lfo_err_hz", "tau_s": "tau_err_s"}


def has(rows, key: str) -> list:
    """The rows with a finite positive ``key``."""
    return [r for r in rows if isinstance(r.get(key), (int, float)) and math.isfinite(r[key]) and r[key] > 0]


def nearest(rows, **targets):
    """The row nearest to ``targets`` (relative distance in each key), or None without rows."""
    if not rows:
        return None
    return min(rows, key=lambda r: sum(abs(math.log(r[k] / v)) for k, v in targets.items()))


def draw_points(ax, rows, x_key: str, y_key: str, colors: dict, label_series: bool = True) -> None:
    """Open symbols by a0 with error bars, coloured by series; one legend entry per series."""
    labelled = set()
    for r in has(rows, y_key):
        key = series_key(r)
        err = r.get(ERR_KEYS.get(y_key, y_key + "_err"))
        label = series_label(key) if label_series and key not in labelled else None
        labelled.add(key)
        ax.errorbar(r[x_key], r[y_key], yerr=err, fmt=marker(r), mfc="none", color=colors[key], ms=6,
                    capsize=2, label=label)


def draw_continuum(ax, rows, x_key: str, y_key: str, colors: dict) -> None:
    """The continuum's rows as lines, one per (series, a0), in the series' colour, styled by a0
    (:data:`A0_LINES`); one legend entry per a0."""
    groups: dict = {}
    for r in has(rows, y_key):
        groups.setdefault((series_key(r), nearest_a0_mm(r)), []).append(r)
    labelled = set()
    for (key, a0_mm), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0][1], kv[0][0][0])):
        rs = sorted(rs, key=lambda r: r[x_key])
        label = None if a0_mm in labelled else f"continuum (Floquet), a0 = {a0_mm:g} mm"
        labelled.add(a0_mm)
        ax.plot([r[x_key] for r in rs], [r[y_key] for r in rs], color=colors.get(key, "k"), ls=A0_LINES[a0_mm],
                lw=1.2, alpha=0.8, label=label)


def nearest_a0_mm(row) -> float:
    """The row's a0 as the nearest of the paper's 1, 2, 3, 4 mm."""
    return min(A0_MARKERS, key=lambda a: abs(a - 1e3 * row["a0"]))


def a0_legend(ax, rows, loc="lower left") -> None:
    """A second legend beside the axes' own: the symbols of the a0 present in ``rows``."""
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D

    present = sorted({nearest_a0_mm(r) for r in rows})
    handles = [Line2D([], [], ls="none", marker=A0_MARKERS[a], mfc="none", color="k") for a in present]
    if handles:
        ax.add_artist(Legend(ax, handles, [f"a0 = {a:g} mm" for a in present], loc=loc, fontsize=7,
                             title="particles", title_fontsize=7))


def plain_log_ticks(ax, axis: str = "both") -> None:
    """Log axes labelled with plain numbers (8, 9, 10 rather than 8×10⁰); minor ticks labelled only
    where the axis spans little more than a decade (matplotlib's LogFormatter rule)."""
    from matplotlib.ticker import LogFormatter

    class Plain(LogFormatter):
        def _num_to_string(self, x, vmin, vmax):
            return f"{x:g}"

    for name in ("x", "y") if axis == "both" else (axis,):
        a = getattr(ax, f"{name}axis")
        a.set_major_formatter(Plain())
        a.set_minor_formatter(Plain(labelOnlyBase=False, minor_thresholds=(1, 0.4)))


def figure(ncols: int, title: str, width: float = 5.2, height: float = 4.2):
    plt = pyplot()
    fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height), squeeze=False)
    fig.suptitle(title, fontsize=10)
    return fig, list(axes[0])


def save(fig, out: Path, stem: str, tight: bool = True) -> list[Path]:
    """``out/stem.png`` and ``out/stem.pdf``; the figure is closed afterwards (``tight``: tight_layout first;
    False for a figure that sets its own layout)."""
    out.mkdir(parents=True, exist_ok=True)
    if tight:
        fig.tight_layout()
    paths = [out / f"{stem}.png", out / f"{stem}.pdf"]
    save_figure(fig, paths[0], close=False)
    save_figure(fig, paths[1])
    return paths


def write_csv(path: Path, records: list[dict]) -> Path:
    """The data behind a figure: one record per drawn point or curve sample (columns: the union)."""
    names: list = []
    for rec in records:
        names += [k for k in rec if k not in names]
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        for rec in records:
            writer.writerow({k: "" if rec.get(k) is None else rec[k] for k in names})
    return path


def point_record(row, *keys) -> dict:
    """A CSV record of a row: its task, series, a0, S_d, B and the given keys with their errors."""
    rec = {"route": row["route"], "name": row["name"], "F": row["F"], "d_m": row["d"], "L_m": row["L"],
           "a0_m": row["a0"], "f0_hz": row["f0"], "S_d": row["S_d"], "B": row["B"]}
    for key in keys:
        rec[key] = row.get(key)
        err = ERR_KEYS.get(key, key + "_err")
        if err in row:
            rec[err] = row.get(err)
    return rec


def run_curves(store: Path, row):
    """The analysis pipeline's (LFOResult, Curves) of a particle row's run file: the same call as the
    route's (lfo.app.routes), so the curves belong to the row's numbers."""
    from lfo.analysis.pipeline import analyze_with_curves
    from lfo.analysis.signal_io import read_acquisitions

    data = read_acquisitions([Path(store) / row["run_file"]])
    return analyze_with_curves(data.signals, data.fs, data.f0, scene=data.scene, acquisitions=data.names,
                               route=row["route"])
