"""Error against run time for the particle route.

How precisely do f_LFO, τ and I_LFO come out of a particle simulation of a given length?
One long run of a scene (default: the paper's Fig. 8 scene) is cut, after its transient,
into K non-overlapping pieces of duration D, for D in a ladder of lengths; each piece is
analysed on its own by ``lfo.analysis.pipeline.analyze``. For each D the table gives:

- the scatter (sample standard deviation over the K pieces) of each quantity: the
  standard error of a single D-long measurement, measured without any model;
- the mean of the pipeline's own jackknife standard errors over the pieces, to check
  that the error bars a user gets from one run are honest;
- the CPU time such a run costs, D × (CPU seconds per simulated second of this run).

A fit rel.SE = c / sqrt(D) of the scatter then says how long to simulate for a wanted
precision. The PNG shows the relative errors against D (bottom axis) and CPU time (top).

Usage (the run file, default ``out/particles_error_vs_runtime.h5`` of the repository, is reused; an
interrupted one, RUN.h5.part, is resumed; the plot and the table, stamped, go to studies/results/)::

    OMP_NUM_THREADS=1 python studies/particles_error_vs_runtime.py --duration 1205

With ``--no-simulate`` an existing (possibly interrupted) run is analysed as it is.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

import numpy as np

from lfo.core import provenance
from lfo.analysis.pipeline import analyze
from lfo.core.errors import AnalysisError
from lfo.core.runfile import RunFile, final_path, part_path
from lfo.core.scene import Scene

QUANTITIES = (  # (label, LFOResult value, LFOResult standard error, unit scale, unit)
    ("f_LFO", "f_lfo_hz", "f_lfo_err_hz", 1.0, "Hz"),
    ("tau", "tau_s", "tau_err_s", 1e3, "ms"),
    ("I_LFO", "i_lfo", "i_lfo_err", 1e9, "mm^2 s"),
)
#: Piece durations (s). Short pieces force the pipeline to short Welch segments (it keeps
#: at least 8 jackknife blocks), whose coarse bins may not resolve the LFO peak (FWHM ≈ 1 Hz
#: at the default scene): such pieces give no result and are listed as failed.
DEFAULT_LENGTHS = (17.5, 35.0, 70.0, 140.0, 280.0)
MIN_PIECES = 3
#: Rows where more pieces than this fraction gave no result are left out of the fit
#: (the pieces that do give one are a biased selection).
MAX_FAILED_FRACTION = 0.1
RESULTS = Path(__file__).resolve().parent / "results"


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", help="scene TOML (default: the paper's Fig. 8 scene)")
    parser.add_argument("--run", default=str(provenance.REPOSITORY / "out" / "particles_error_vs_runtime.h5"),
                        help="run file (reused; default: %(default)s)")
    parser.add_argument("--duration", type=float, default=1205.0,
                        help="simulated s in total, transient included")
    parser.add_argument("--lengths", default=",".join(f"{d:g}" for d in DEFAULT_LENGTHS),
                        help="piece durations D in s, comma separated")
    parser.add_argument("--png", default=str(RESULTS / "particles_error_vs_runtime.png"),
                        help="plot to write (default: %(default)s)")
    parser.add_argument("--json", default=str(RESULTS / "particles_error_vs_runtime.json"),
                        help="the table as JSON (default: %(default)s)")
    parser.add_argument("--no-simulate", action="store_true",
                        help="analyse the run file as it is (also an interrupted .part)")
    return parser.parse_args(argv)


def ensure_run(scene, path: Path, duration: float) -> Path:
    """The finished run file at ``path``: reused, resumed from RUN.h5.part, or simulated."""
    from particles.simulate import simulate

    if final_path(path).exists():
        return final_path(path)
    if part_path(path).exists():
        return Path(simulate(resume=part_path(path), duration=duration))
    return Path(simulate(scene, path, duration=duration))


def read_run(path: Path):
    """(scene, fs, z_cm after the transient, stats, simulated s) of a finished or .part run."""
    target = final_path(path) if final_path(path).exists() else part_path(path)
    with RunFile(target) as rf:
        scene, fs = rf.scene, rf.fs
        z = rf.timeseries("z_cm")
        stats = rf.stats
        if "cpu_seconds" not in stats:           # interrupted: CPU time of the last checkpoint
            stats = dict(stats, cpu_seconds=_checkpoint_cpu_seconds(rf.path))
    skip = int(round(scene.run.transient * fs))
    return scene, fs, z[skip:], stats, len(z) / fs


def _checkpoint_cpu_seconds(path) -> float:
    """CPU seconds spent up to the last checkpoint of an interrupted particle run."""
    import h5py

    with h5py.File(path, "r") as handle:
        return float(handle["checkpoint"].attrs["cpu_seconds"])


def analyse_pieces(z, fs, scene, length, failures):
    """LFOResults of the consecutive pieces of ``length`` s; pieces without a result are
    counted in ``failures`` (reason with its numbers blanked -> [count, first example])."""
    n = int(round(length * fs))
    results = []
    for k in range(len(z) // n):
        try:
            result = analyze(z[k * n:(k + 1) * n], fs, scene=scene)
        except (AnalysisError, ValueError) as exc:   # ValueError: a piece too short for the Welch segments
            reason = f"D = {length:g} s: {type(exc).__name__}: {exc}"
        else:
            if result.peak_found:
                results.append(result)
                continue
            reason = f"D = {length:g} s: no peak: {result.reason}"
        entry = failures.setdefault(re.sub(r"\d+(\.\d+)?(e[-+]?\d+)?", "#", reason), [0, reason])
        entry[0] += 1
    return results


def summarize(results, value, error):
    """Mean, scatter (SD over pieces) and mean jackknife SE of one quantity."""
    v = np.array([getattr(r, value) for r in results if getattr(r, value) is not None], float)
    e = np.array([getattr(r, error) for r in results if getattr(r, error) is not None], float)
    if v.size < 2:
        return None
    return {"mean": float(v.mean()), "scatter": float(v.std(ddof=1)),
            "jackknife": float(e.mean()) if e.size else math.nan, "n": int(v.size)}


def fit_inverse_sqrt(lengths, rel_errors):
    """c of rel.SE = c / sqrt(D), least squares in log space (slope fixed at −1/2)."""
    d, r = np.asarray(lengths), np.asarray(rel_errors)
    ok = np.isfinite(r) & (r > 0)
    return float(np.exp(np.mean(np.log(r[ok]) + 0.5 * np.log(d[ok])))) if ok.any() else math.nan


def full_record_lines(z, fs, scene, stats, simulated):
    """The report of the whole record's LFO and the engine's throughput."""
    r = analyze(z, fs, scene=scene)
    cpu = float(stats["cpu_seconds"])
    lines = [f"whole record after the transient: {len(z) / fs:.1f} s"]
    for label, value, error, scale, unit in QUANTITIES:
        v, e = getattr(r, value), getattr(r, error)
        lines.append(f"  {label:6s} = {_num(v, scale)} ± {_num(e, scale)} {unit}")
    lines.append(f"  tau/tau_d = {_num(r.tau_over_tau_d, 1)}   f_tilde = {_num(r.f_tilde, 1)}   "
                 f"tau_spectral = {_num(r.tau_spectral_s, 1e3)} ms")
    lines.append(f"  mean z_CM above the plate's mean position = {np.mean(z) * 1e3:.3f} mm "
                 f"(F d / 2 = {scene.layers * scene.grains.diameter * 1e3 / 2:.1f} mm)")
    if "events_total" in stats:
        lines.append(f"  events per CPU-second = {stats['events_total'] / cpu:.4g}; "
                     f"simulated s per CPU-second = {simulated / cpu:.4g}; "
                     f"TC-elastic fraction of collisions = {float(stats['tc_elastic_fraction']):.4f}")
    else:
        lines.append(f"  simulated s per CPU-second = {simulated / cpu:.4g} (interrupted run)")
    lines.append("")
    return lines, r


def _num(x, scale):
    return "n/a" if x is None else f"{x * scale:.4g}"


def table(z, fs, scene, lengths, cpu_per_sim_s, failures):
    rows = []
    for length in lengths:
        before = sum(count for count, _ in failures.values())
        results = analyse_pieces(z, fs, scene, length, failures)
        if len(results) < MIN_PIECES:
            continue
        row = {"D_s": length, "cpu_s": length * cpu_per_sim_s, "pieces": len(results),
               "failed": sum(count for count, _ in failures.values()) - before}
        for label, value, error, _, _ in QUANTITIES:
            row[label] = summarize(results, value, error)
        rows.append(row)
    return rows


def print_table(rows):
    head = f"{'D (s)':>7} {'CPU (s)':>8} {'K':>3} {'fail':>4} |"
    for label, *_ in QUANTITIES:
        head += f" {label + ' mean':>12} {'SE':>7} {'jack':>7} {'rel%':>6} |"
    print(head)
    for row in rows:
        line = f"{row['D_s']:7.1f} {row['cpu_s']:8.0f} {row['pieces']:3d} {row['failed']:4d} |"
        for label, _, _, scale, _ in QUANTITIES:
            s = row[label]
            if s is None:
                line += f" {'n/a':>12} {'':>7} {'':>7} {'':>6} |"
                continue
            line += (f" {s['mean'] * scale:12.4g} {s['scatter'] * scale:7.3g} "
                     f"{s['jackknife'] * scale:7.3g} {100 * s['scatter'] / s['mean']:6.2f} |")
        print(line)
    print("units: f_LFO Hz, tau ms, I_LFO mm^2 s; SE = scatter over the K pieces (SE of one "
          "D-long run); jack = mean jackknife SE reported by lfo.analysis.pipeline")


def reliable(rows):
    """Rows in which (nearly) every piece gave a result."""
    return [r for r in rows if r["failed"] <= MAX_FAILED_FRACTION * (r["pieces"] + r["failed"])]


def precision_lines(rows, cpu_per_sim_s):
    rows = reliable(rows)
    used = ", ".join(f"{r['D_s']:g}" for r in rows) or "none"
    lines = [f"fit rel.SE = c / sqrt(D s) of the scatter over the rows with <= "
             f"{100 * MAX_FAILED_FRACTION:g}% failed pieces (D = {used} s); "
             "simulated (CPU) time for a wanted precision:"]
    for label, *_ in QUANTITIES:
        pts = [(r["D_s"], r[label]["scatter"] / r[label]["mean"]) for r in rows if r[label]]
        if not pts:
            continue
        c = fit_inverse_sqrt(*zip(*pts))
        shortest = min(d for d, _ in pts)
        need = {p: (c / p) ** 2 for p in (0.10, 0.05, 0.01)}
        lines.append(f"  {label:6s} c = {c:.3g}:  " + ",  ".join(
            f"{100 * p:g}% -> {_duration(d, shortest, cpu_per_sim_s)}" for p, d in need.items()))
    return lines


def _duration(d, shortest, cpu_per_sim_s):
    """A needed duration, or the shortest usable one when the fit asks for less."""
    if d < shortest:
        return f"any usable D (>= {shortest:g} s, {shortest * cpu_per_sim_s:.3g} CPU s)"
    return f"{d:.3g} s ({d * cpu_per_sim_s:.3g} CPU s)"


def plot(rows, cpu_per_sim_s, png, title, record):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = reliable(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    lengths = np.array([r["D_s"] for r in rows])
    for (label, *_), color in zip(QUANTITIES, ("C0", "C1", "C2")):
        s = [r[label] for r in rows]
        ok = np.array([x is not None for x in s])
        if not ok.any():
            continue
        d = lengths[ok]
        rel = np.array([x["scatter"] / x["mean"] for x in s if x])
        jack = np.array([x["jackknife"] / x["mean"] for x in s if x])
        k = np.array([x["n"] for x in s if x])
        ax.errorbar(d, rel, yerr=rel / np.sqrt(2 * (k - 1)), fmt="o", color=color,
                    label=f"{label}: scatter over pieces")
        ax.plot(d, jack, "x", color=color, label=f"{label}: mean jackknife SE")
        c = fit_inverse_sqrt(d, rel)
        grid = np.geomspace(d.min() / 1.5, d.max() * 1.5, 50)
        ax.plot(grid, c / np.sqrt(grid), "-", color=color, lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("simulated duration D (s)")
    ax.set_ylabel("relative standard error")
    ax.set_title(title, fontsize=9)
    top = ax.secondary_xaxis("top", functions=(lambda x: x * cpu_per_sim_s,
                                               lambda x: x / cpu_per_sim_s))
    top.set_xlabel("CPU time (s)")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(png, dpi=130, metadata=provenance.png_metadata(record))
    plt.close(fig)


def main(argv=None) -> int:
    args = parse_args(argv)
    scene = Scene.from_toml(args.scene) if args.scene else Scene.default()
    path = Path(args.run)
    if not args.no_simulate:
        ensure_run(scene, path, args.duration)
    scene, fs, z, stats, simulated = read_run(path)
    cpu_per_sim_s = float(stats["cpu_seconds"]) / simulated
    record = provenance.stamp()
    print(provenance.markdown_stamp(record), end="")
    print(f"run file: {path} ({simulated:.1f} s simulated, transient {scene.run.transient:g} s, "
          f"fs = {fs:g} Hz, {cpu_per_sim_s:.3g} CPU s per simulated s)")
    lines, _ = full_record_lines(z, fs, scene, stats, simulated)
    print("\n".join(lines))
    lengths = [float(x) for x in args.lengths.split(",")]
    failures = {}
    rows = table(z, fs, scene, lengths, cpu_per_sim_s, failures)
    print_table(rows)
    for count, example in failures.values():
        print(f"  {count} piece(s) without a result, e.g. {example}")
    print("\n".join(precision_lines(rows, cpu_per_sim_s)))
    plot(rows, cpu_per_sim_s, args.png,
         f"particle route, {scene.n_particles} grains, S_d = {scene.S_d:.0f}: error vs run time", record)
    print(f"plot: {args.png}")
    if args.json:
        Path(args.json).write_text(json.dumps({"provenance": record, "run": str(path), "rows": rows,
                                               "cpu_per_sim_s": cpu_per_sim_s}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
