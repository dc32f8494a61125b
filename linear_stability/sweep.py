"""Scaling sweep of the continuum's LFO from its linear modes (paper §IV: Figs. 6, 7, 9).

Each point is a scene (the default column with some of diameter d, layers F, amplitude a0
changed, and f0 set from the shaking strength S_d = (a0 ω0)²/(g d)); for each, the steady
state, its LFO mode (:func:`linear_stability.modes.continuum_modes`), and the paper's groups
f̃ = f_LFO a0 f0/g, B = a0 f0 F/√(g L), τ/τ_d (τ_d = a0 f0/(g F)). f_LFO is the PSD-peak
frequency √(Ω² − σ²)/2π, as the paper reads it off the spectrum.

Fits (least squares in log–log): f_LFO ∝ S_d^(−α) along each (d, F, a0) series (paper:
α ≈ 0.3), f̃ ∝ B^β over all points, and the mean and spread of τ/τ_d (paper: ≈ 50 in the
particle simulations). Points whose LFO mode grows (τ < 0: the steady state is linearly
unstable, an oscillatory instability) are listed apart and left out of the fits.

Steady states: :func:`hydro.steady.steady` (its continuation in the inelasticity) on
``cells`` stretched cells; where that fails, the pseudo-arclength continuation of the same
path (:func:`steady_by_arclength`, :mod:`hydro.continuation`), which passes folds of the
path in s that the plain continuation cannot; then both again on twice the cells. A point
whose branch turns back before s = 1 (a fold: no Leidenfrost state of the model there) is
recorded with that message. Each row names the method and the cells used.

Long sweeps: one JSON line per finished point is appended to ``out`` (a .jsonl file) and
flushed, with a tqdm progress bar; running again with the same ``out`` skips the points
already there (interrupt with Ctrl-C at any time). A point without a steady state or an
LFO is recorded with its error message and left out of the fits.
"""

from __future__ import annotations

import json
import math
import signal
import time
from contextlib import contextmanager
from dataclasses import replace
from itertools import product
from pathlib import Path

import numpy as np

from hydro.grid import Grid
from hydro.model import ContinuumModel
from hydro.steady import DEFAULT_STRETCH, _build, _NewtonFailure, newton, steady
from hydro.steady_branch import ArclengthPath
from lfo.errors import SceneError, SolverError, UserError
from lfo.progress import progress_bar
from lfo.scene import Scene
from linear_stability.modes import continuum_modes

ARCLENGTH_STEP = 5.0
"""First arclength step of :func:`steady_by_arclength` (the units of hydro.steady_branch)."""
POINT_TIMEOUT = 120.0
"""s; a point whose steady state and modes take longer is recorded as an error (ARPACK can take
minutes on a column of very few grains: docs/measurements.md §4.6)."""


class PointTimeout(SolverError):
    """A sweep point over its time limit (not retried by :func:`point_steady`)."""


@contextmanager
def _time_limit(seconds: float):
    """Raise PointTimeout in the main thread after ``seconds`` (SIGALRM; Unix)."""
    def expire(signum, frame):
        raise PointTimeout(f"the point took longer than {seconds:g} s (steady state and eigenmodes)")
    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def paper_design(diameters=(0.5e-3, 1e-3, 2.5e-3), layers=(4, 8, 12, 16), amplitudes=(4e-3,),
                 shaking=(100.0, 150.0, 200.0, 300.0, 500.0)) -> list[dict]:
    """The points (d [m], F, a0 [m], S_d) of the paper's parameter range, one dict per point.

    One amplitude by default: the steady continuum (plate input averaged over the plate phase)
    sees the drive only through the plate speed V = a0 ω0, and at fixed d, S_d = V²/(g d) fixes
    V, so f_LFO, τ, f̃ = f_LFO V/(2π g), B and τ/τ_d do not depend on a0 at fixed (d, F, S_d)
    (checked in tests/test_linear_modes_sweep_cli.py; two amplitudes would duplicate every
    point and shrink the fits' standard errors by √2 without information).
    """
    return [{"d": d, "F": F, "a0": a0, "S_d": S} for d, F, a0, S in product(diameters, layers, amplitudes, shaking)]


def point_scene(point: dict, base: Scene | None = None) -> Scene:
    """The scene of a sweep point: f0 = √(S_d g d)/(2π a0)."""
    base = base if base is not None else Scene.default()
    g = base.driving.gravity
    f0 = math.sqrt(point["S_d"] * g * point["d"]) / (2 * math.pi * point["a0"])
    return base.with_values({"grains.diameter": point["d"], "grains.layers": point["F"],
                             "driving.amplitude": point["a0"], "driving.frequency": f0})


def _key(point: dict) -> str:
    return json.dumps({k: point[k] for k in ("d", "F", "a0", "S_d")}, sort_keys=True)


def steady_by_arclength(scene, model: ContinuumModel, cells: int, max_points: int = 400):
    """The steady state at s = 1 by pseudo-arclength continuation in λ = ln s from the nearly
    elastic start (the path of :func:`hydro.steady.steady`; :mod:`hydro.steady_branch` follows
    the same branch). Raises SolverError at a fold before s = 1 or when the corrector stalls."""
    problem = ArclengthPath(scene, model, Grid.stretched(scene.container.height, cells, DEFAULT_STRETCH))
    branch = problem.follow(0.0, ARCLENGTH_STEP, max_points)
    x, lam = branch.points[-1]
    if lam < 0.0:
        why = branch.stalled or (f"the branch folds at s = {math.exp(branch.folds[0].parameter):.4g}"
                                 if branch.folds else "the branch did not reach s = 1")
        raise SolverError(f"no steady state by arclength on {cells} cells: {why}")
    path = problem.path
    path.op_at(1.0)
    try:
        x, it, norm = newton(problem.res, x)
    except _NewtonFailure as fail:
        raise SolverError(f"no steady state by arclength on {cells} cells: Newton at s = 1 failed ({fail})") from None
    return _build(path.op, x, {"newton_iterations": it, "continuation_steps": len(branch.points),
                               "residual": norm, "s_start": path.s_start, "arclength": 1})


def point_steady(scene, model: ContinuumModel, cells: int, previous=None):
    """(steady state, method, cells): Newton from ``previous`` (the steady state of a neighbouring
    point, on its grid), then the plain continuation, then arclength, on cells and 2 × cells."""
    errors = []
    if previous is not None:
        try:
            state = steady(scene, model, initial=previous)
            return state, "warm start" if state.diagnostics.get("warm_start") else "continuation", state.z.size
        except PointTimeout:
            raise
        except SolverError as exc:
            errors.append(f"warm start: {exc}")
    for n_cells in (cells, 2 * cells):
        for method, solve in (("continuation", lambda: steady(scene, model, cells=n_cells)),
                              ("arclength", lambda: steady_by_arclength(scene, model, n_cells))):
            try:
                return solve(), method, n_cells
            except PointTimeout:
                raise
            except SolverError as exc:
                errors.append(f"{method} on {n_cells} cells: {exc}")
    raise SolverError(" | ".join(errors))


def evaluate_point(point: dict, model: ContinuumModel, cells: int, base: Scene | None = None,
                   previous=None) -> tuple[dict, object]:
    """(row, steady state or None): the point, its scene groups and the LFO mode's predictions
    (or the error). ``previous``: a neighbouring point's steady state to start Newton from."""
    row = dict(point)
    start = time.perf_counter()
    try:
        with _time_limit(POINT_TIMEOUT):
            scene = point_scene(point, base)
            state, method, used = point_steady(scene, model, cells, previous)
            row.update(steady_method=method, cells=used)
            cm = continuum_modes(scene, model, steady=state)
    except UserError as exc:
        row.update(error=str(exc), seconds=time.perf_counter() - start)
        return row, None
    mode = cm.lfo
    a0f0 = scene.driving.amplitude * scene.driving.frequency
    f_peak = mode.psd_peak_frequency
    row.update(f0=scene.driving.frequency, B=scene.B, f_lfo_hz=f_peak, f_ring_hz=mode.frequency,
               tau_s=mode.decay_time, quality_factor=mode.quality_factor,
               f_tilde=f_peak * a0f0 / scene.driving.gravity, tau_over_tau_d=mode.decay_time / scene.tau_d,
               z_cm=cm.steady.z_cm, seconds=time.perf_counter() - start)
    return row, state


def run_sweep(points: list[dict], out: str | Path, model: ContinuumModel | None = None, cells: int = 300,
              base: Scene | None = None, progress: bool = True) -> list[dict]:
    """Evaluate every point not yet in ``out`` (JSON lines), appending as it goes; return the rows
    of ``points`` (rows of other points in ``out`` are kept in the file but not returned)."""
    model = model if model is not None else ContinuumModel()
    out = Path(out)
    rows = read_rows(out) if out.exists() else []
    done = {_key(r) for r in rows}
    todo = [p for p in points if _key(p) not in done]
    try:
        with open(out, "a") as fh:
            previous, series = None, None
            for point in progress_bar(todo, desc="eigen sweep", unit="point", disable=not progress):
                if (point["d"], point["F"]) != series:      # warm starts only along one (d, F) series
                    previous, series = None, (point["d"], point["F"])
                row, state = evaluate_point(point, model, cells, base, previous)
                previous = state if state is not None else previous
                fh.write(json.dumps(row) + "\n")
                fh.flush()
                rows.append(row)
    except OSError as exc:
        raise UserError(f"sweep output {str(out)!r} cannot be written ({exc.strerror})") from None
    wanted = {_key(p) for p in points}
    return [r for r in rows if _key(r) in wanted]


def read_rows(path: str | Path) -> list[dict]:
    """The rows of a sweep file (a truncated last line, from an interruption, is dropped)."""
    rows = []
    for line in Path(path).read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


def _power_law(x, y) -> tuple[float, float]:
    """Exponent and its standard error of y ∝ x^p (log–log least squares)."""
    lx, ly = np.log(x), np.log(y)
    A = np.vstack([lx, np.ones_like(lx)]).T
    coef, res, *_ = np.linalg.lstsq(A, ly, rcond=None)
    dof = len(x) - 2
    if dof <= 0:
        return float(coef[0]), math.nan
    s2 = float(np.sum((ly - A @ coef) ** 2)) / dof
    return float(coef[0]), float(math.sqrt(s2 / np.sum((lx - lx.mean()) ** 2)))


def fit_scalings(rows: list[dict]) -> dict:
    """α of f_LFO ∝ S_d^(−α) per (d, F, a0) series, β of f̃ ∝ B^β, γ of τ/τ_d ∝ B^γ (the paper: γ ≈ 0),
    and τ/τ_d statistics; exponents with their standard errors."""
    good = [r for r in rows if "error" not in r and r.get("f_lfo_hz", 0) > 0 and r["tau_s"] > 0]
    unstable = [r for r in rows if "error" not in r and r["tau_s"] < 0]
    series: dict[tuple, list[dict]] = {}
    for r in good:
        series.setdefault((r["d"], r["F"], r["a0"]), []).append(r)
    alphas = {}
    for key, rs in series.items():
        if len(rs) >= 2:
            p, err = _power_law([r["S_d"] for r in rs], [r["f_lfo_hz"] for r in rs])
            alphas[f"d={key[0]:g} F={key[1]:g} a0={key[2]:g}"] = {"alpha": -p, "alpha_err": err, "points": len(rs)}
    out = {"points": len(rows), "usable": len(good), "alpha_by_series": alphas,
           "unstable": [{k: r[k] for k in ("d", "F", "a0", "S_d", "f_lfo_hz", "tau_s")} for r in unstable]}
    if alphas:
        out["alpha_mean"] = float(np.mean([a["alpha"] for a in alphas.values()]))
    if len(good) >= 2:
        beta, beta_err = _power_law([r["B"] for r in good], [r["f_tilde"] for r in good])
        gamma, gamma_err = _power_law([r["B"] for r in good], [r["tau_over_tau_d"] for r in good])
        ratio = np.array([r["tau_over_tau_d"] for r in good])
        out.update(beta=beta, beta_err=beta_err, gamma=gamma, gamma_err=gamma_err,
                   tau_over_tau_d_mean=float(ratio.mean()),
                   tau_over_tau_d_median=float(np.median(ratio)), tau_over_tau_d_std=float(ratio.std(ddof=1)))
    return out


def sweep_model(**options) -> ContinuumModel:
    """A ContinuumModel from keyword options (SceneError names a bad one)."""
    try:
        return replace(ContinuumModel(), **options)
    except TypeError as exc:
        raise SceneError(f"unknown continuum model option in {sorted(options)}: {exc}") from None


def markdown_report(rows: list[dict], fit: dict, header: str = "") -> str:
    """The sweep as a markdown page: the fitted scalings, then one table row per point (SI, ms)."""
    lines = [header, "", "## Fits", "",
             f"- points {fit['points']}, usable {fit['usable']}, unstable {len(fit['unstable'])}, "
             f"failed {sum('error' in r for r in rows)}"]
    if "beta" in fit:
        lines.append(f"- f̃_LFO ∝ B^β: β = {fit['beta']:.3f} ± {fit['beta_err']:.3f} (standard error)")
        lines.append(f"- τ/τ_d ∝ B^γ: γ = {fit['gamma']:.3f} ± {fit['gamma_err']:.3f} (paper: τ/τ_d ≈ const, γ ≈ 0)")
        lines.append(f"- τ/τ_d: mean {fit['tau_over_tau_d_mean']:.1f}, median {fit['tau_over_tau_d_median']:.1f}, "
                     f"standard deviation {fit['tau_over_tau_d_std']:.1f} (paper: ≈ 50 in the particle simulations)")
    if "alpha_mean" in fit:
        alphas = np.array([a["alpha"] for a in fit["alpha_by_series"].values()])
        lines.append(f"- f_LFO ∝ S_d^(−α) per (d, F, a0) series: mean α = {fit['alpha_mean']:.3f}, spread (std) "
                     f"{alphas.std(ddof=1) if alphas.size > 1 else float('nan'):.3f} over {alphas.size} series "
                     "(paper: α ≈ 0.3)")
        lines += ["", "| series | α | standard error | points |", "|---|---|---|---|"]
        lines += [f"| {k} | {a['alpha']:.3f} | {a['alpha_err']:.3f} | {a['points']} |"
                  for k, a in fit["alpha_by_series"].items()]
    lines += ["", "## Points", "",
              "| d (mm) | F | a0 (mm) | S_d | f0 (Hz) | B | f_LFO (Hz) | τ (ms) | Q | f̃ | τ/τ_d | z_CM (mm) | steady | cells |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["d"], r["F"], r["a0"], r["S_d"])):
        head = f"| {1e3 * r['d']:g} | {r['F']:g} | {1e3 * r['a0']:g} | {r['S_d']:g} |"
        if "error" in r:
            last = r["error"].split(" | ")[-1]
            lines.append(head + f" no steady state / LFO: {last[:220]} |||||||||")
        else:
            lines.append(head + f" {r['f0']:.1f} | {r['B']:.2f} | {r['f_lfo_hz']:.3f} | {1e3 * r['tau_s']:.1f} | "
                         f"{r['quality_factor']:.2f} | {r['f_tilde']:.4f} | {r['tau_over_tau_d']:.1f} | "
                         f"{1e3 * r['z_cm']:.2f} | {r.get('steady_method', '')} | {r.get('cells', '')} |")
    return "\n".join(lines) + "\n"
