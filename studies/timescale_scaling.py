"""Do the paper's time scales hold? Exponents of τ_osc, τ_heat, τ_diss (and the LFO's decay τ_lfo) in F and in
a0 f0/g, from the particles' drive-step/drive-off protocol and from the continuum's linear modes: their
predicted responses to the same protocol fitted as the particles' ("modes"), and the named modes' times
("named modes": the LFO's 1/|Im λ| and −1/Re λ, the slowest thermal and dissipative modes' −1/Re λ).

The sweep is ``sweeps/timescales.toml`` (F × S_d at d = 1 mm, a0 = 4 mm; routes ``timescales``, the particles'
protocol of :mod:`lfo.app.timescales`, one task per seed, and ``mode-timescales``, the modes route of
:func:`lfo.app.timescales.mode_times` with the named times of :mod:`linear_stability.mode_timescales`), run by the sweep engine as ``lfo sweep`` runs it (finished tasks are
reused, interrupted runs resumed; ``--no-run``: use the store as it is). The particles' seeds of a point are
pooled — their run files' responses averaged over all switches of all seeds and fitted once, as
``lfo timescales --seeds N`` does — and the exponents are fitted by :mod:`lfo.app.sweep.scaling`
(ln τ = c + p ln F + q ln(a0 f0/g)) against the paper's. The page (``studies/results/timescale_scaling.md``)
gives the fits and every point; the figure ``paper_figures/figures/timescales.png`` (beyond the paper) is
drawn by :mod:`paper_figures.timescales` from the same rows.

    OMP_NUM_THREADS=1 python studies/timescale_scaling.py [--store out/timescales] [--workers 2] [--no-run]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from lfo.core import provenance
from lfo.app.sweep.file import read_sweep
from lfo.app.sweep.run import final_line, run_sweep
from lfo.app.sweep.scaling import AGREEMENT_SIGMAS, PAPER_EXPONENTS, drive_time, exponents
from lfo.app.sweep.store import rebuild
from lfo.app.sweep.tasks import RUNS, scene_fields
from lfo.app.timescales import SCALES

RESULTS = Path(__file__).resolve().parent / "results"
SWEEP = provenance.REPOSITORY / "sweeps" / "timescales.toml"
STORE = provenance.REPOSITORY / "out" / "timescales"
FIGURES = provenance.REPOSITORY / "paper_figures" / "figures"
FORMULAS = {"tau_osc": "a0 f0/g", "tau_heat": "F a0 f0/g", "tau_diss": "a0 f0/(g ε F)", "tau_lfo": "∝ a0 f0/(g F)"}


def pooled_particle_rows(sweep, store: Path) -> list[dict]:
    """One row per point of the particles' times from all its seeds' run files (module docstring)."""
    from lfo.app.timescales import paper_scalings, particle_runs_times

    out = []
    by_point: dict = {}
    for task in sweep.tasks():
        if task.route == "timescales":
            by_point.setdefault(task.point, []).append(task)
    for point, tasks in sorted(by_point.items()):
        scene = tasks[0].scene()
        paths = {kind: sorted(p for t in tasks for p in (store / RUNS / t.name).glob(f"timescales-{kind}-*.h5"))
                 for kind in ("step", "off")}
        row = {"point": point, "route": "timescales", "seeds": len(tasks), **scene_fields(scene),
               "epsilon": paper_scalings(scene)["epsilon"], "runs": sum(map(len, paths.values()))}
        if not all(paths.values()):
            row["message"] = "no finished runs"
            out.append(row)
            continue
        times = particle_runs_times(paths, scene, profiles=False)
        for scale in SCALES:
            row[f"{scale}_s"], row[f"{scale}_err_s"] = times.times.get(scale), times.errors.get(scale)
            row[f"{scale}_resolved"] = times.resolved.get(scale, False)
        first = times.first_bin.get("tau_heat")
        row["tau_heat_first_bin_s"] = None if first is None else first.tau_max      # its 95 % upper bound
        row["windows"] = min((r.windows for r in times.responses.values()), default=0)
        row["message"] = "; ".join(n for n in times.notes)
        out.append(row)
    return out


def mode_rows(sweep, rows: list[dict]) -> list[dict]:
    """The mode-timescales rows that finished, with ε (neutral modes are left out by
    linear_stability.mode_timescales itself)."""
    from lfo.app.timescales import paper_scalings

    scenes = {t.name: t for t in sweep.tasks() if t.route == "mode-timescales"}
    out = []
    for r in rows:
        if r["route"] == "mode-timescales" and r["name"] in scenes:
            out.append({**r, "epsilon": paper_scalings(scenes[r["name"]].scene())["epsilon"]})
    return out


def named_rows(modes: list[dict]) -> list[dict]:
    """The mode-timescales rows with the named modes' times in the tau_X_s fields (no errors)."""
    return [{**r, **{f"{s}_s": r.get(f"named_{s}_s") for s in SCALES}, **{f"{s}_err_s": None for s in SCALES},
             **{f"{s}_resolved": r.get(f"named_{s}_s") is not None for s in SCALES}} for r in modes]


ROUTES = ("particles", "modes", "named modes")


def fits_section(particles: list[dict], modes: list[dict]) -> tuple[str, dict]:
    fits = {route: {scale: exponents(rows, scale) for scale in SCALES}
            for route, rows in zip(ROUTES, (particles, modes, named_rows(modes)))}
    lines = ["## Exponents", "",
             "ln τ = c + p ln F + q ln(a0 f0/g) over the grid (lfo.app.sweep.scaling: weighted by the jackknife "
             "errors with the Birge ratio where it exceeds 1 for the particles, unweighted with residual errors for "
             f"the modes). \"holds\": the paper's exponent within {AGREEMENT_SIGMAS:g} standard errors; points: "
             "used / left out (unresolved or missing).", "",
             "| scale | paper | route | p (F) | q (a0 f0/g) | χ²/dof | points | p holds | q holds |",
             "|---|---|---|---|---|---|---|---|---|"]
    for scale in SCALES:
        for route in ROUTES:
            f = fits[route][scale]
            head = f"| {scale} | {FORMULAS[scale]}: ({f['paper_p']:g}, {f['paper_q']:g}) | {route} |"
            if "p" not in f:
                lines.append(f"{head} — | — | | {f['points']} / {f['left_out']} | | |")
                continue
            chi = "" if f["chi2_dof"] is None else f"{f['chi2_dof']:.2f}"
            lines.append(f"{head} {f['p']:.2f} ± {f['p_err']:.2f} | {f['q']:.2f} ± {f['q_err']:.2f} | {chi} | "
                         f"{f['points']} / {f['left_out']} | {_holds(f, 'p')} | {_holds(f, 'q')} |")
    return "\n".join(lines), fits


def _holds(fit: dict, key: str) -> str:
    return f"{'yes' if fit[f'{key}_holds'] else 'NO'} ({fit[f'{key}_sigmas']:+.1f} σ)"


def points_section(particles: list[dict], modes: list[dict]) -> str:
    particles, modes = (sorted(rows, key=lambda r: (r.get("F") or 0, r.get("S_d") or 0)) for rows in (particles, modes))
    modes_at = {(round(r["F"], 6), round(r["S_d"], 6)): r for r in modes if r.get("F") is not None}
    lines = ["## Points", "",
             "Times in ms; particles: pooled seeds, ± one standard error (jackknife over the windows), ? = unresolved "
             "(95 % interval includes 0); modes: the fixed plate's predicted responses as sums of linear modes, fitted as "
             "the particles' (τ_diss: K0/|dK/dt(0)|; lfo.app.timescales.mode_times); paper: the scalings with "
             "ε = 1 − e² of the continuum model's e; particles' τ_heat 1st bin: the 95 % upper bound from the first "
             "drive period (lfo.analysis.fast_relaxation), against one drive period 1/f0.", "",
             "| F | S_d | a0 f0/g (ms) | ε | windows | particles τ_osc | τ_heat | τ_diss | τ_lfo | τ_heat 1st bin | 1/f0 | "
             "modes τ_osc | τ_heat | τ_diss | τ_lfo | paper τ_osc | τ_heat | τ_diss |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in particles:
        m = modes_at.get((round(r["F"], 6), round(r["S_d"], 6)), {})
        x = drive_time(r)
        first = r.get("tau_heat_first_bin_s")
        cells = ([_pm(r, s) for s in SCALES] + [("< " + _ms(first)) if first is not None else "—", _ms(1.0 / r["f0"])]
                 + [_pm(m, s) for s in SCALES])
        paper = [x, r["F"] * x, x / (r["epsilon"] * r["F"]) if r["epsilon"] > 0 else math.inf]
        lines.append(f"| {r['F']:g} | {r['S_d']:g} | {1e3 * x:.3g} | {r['epsilon']:.3f} | {r.get('windows', '')} | "
                     + " | ".join(cells) + " | " + " | ".join(_ms(v) for v in paper) + " |")
    notes = [f"- F = {r['F']:g}, S_d = {r['S_d']:g}, particles: {r['message']}" for r in particles
             if r.get("message")]
    notes += [f"- F = {r['F']:g}, S_d = {r['S_d']:g}, modes: {r['message']}" for r in modes
              if r.get("message") or r["status"] != "ok"]
    return "\n".join(lines + ([""] + notes if notes else []))


def _pm(row: dict, scale: str) -> str:
    value, err = row.get(f"{scale}_s"), row.get(f"{scale}_err_s")
    if value is None:
        return "—"
    mark = "" if row.get(f"{scale}_resolved") else " ?"
    return f"{1e3 * value:.3g} ± {1e3 * err:.2g}{mark}" if err is not None else f"{1e3 * value:.3g}{mark}"


def _ms(value) -> str:
    return "—" if value is None else f"{1e3 * value:.3g}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sweep", default=str(SWEEP), help="the sweep file (default: %(default)s)")
    parser.add_argument("--store", default=str(STORE), help="the sweep's store folder (default: %(default)s)")
    parser.add_argument("--workers", type=int, default=None, metavar="N", help="worker processes (default: one per core)")
    parser.add_argument("--no-run", action="store_true", help="do not run the sweep; use the store's finished tasks")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument("--out", default=str(RESULTS / "timescale_scaling.md"), help="page to write (default: %(default)s)")
    parser.add_argument("--figures", default=str(FIGURES), help="folder of the figure (default: %(default)s)")
    args = parser.parse_args(argv)
    sweep, store = read_sweep(args.sweep), Path(args.store).resolve()
    tasks = sweep.tasks()
    if not args.no_run:
        print(final_line(run_sweep(tasks, store, workers=args.workers, progress=not args.quiet), store))
    rows = rebuild(store, tasks)
    particles, modes = pooled_particle_rows(sweep, store), mode_rows(sweep, rows)
    fits_text, fits = fits_section(particles, modes)
    finished = sum(r["status"] == "ok" for r in rows)
    body = "\n\n".join([
        f"Sweep `{Path(args.sweep).name}` ({len(tasks)} tasks, {finished} finished ok, {len(rows) - finished} failed "
        f"or missing: {len(tasks) - len(rows)} not run); store `{store}`. Particles: "
        f"{sum(r.get('runs', 0) for r in particles)} run files, CPU "
        f"{sum(r.get('cpu_seconds') or 0 for r in rows if r['route'] == 'timescales') / 60:.1f} min; modes: CPU "
        f"{sum(r.get('cpu_seconds') or 0 for r in rows if r['route'] == 'mode-timescales') / 60:.1f} min.",
        fits_text, points_section(particles, modes)])
    path = provenance.write_markdown(args.out, "The paper's time scales over F and S_d: particles and modes", body)
    print(f"wrote {path}")
    from paper_figures.timescales import draw

    for written in draw(particles, modes, fits, Path(args.figures)):
        print(f"wrote {written}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
