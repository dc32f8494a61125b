"""Work-precision of the time-dependent continuum: error of z_CM(t) and of f_LFO against wall time.

Two scenes, each started from its steady state with a 5 % density perturbation and sampled at
500 Hz:

- "default": the default scene under the main job's model (ε_eff(T), kinetic plate) on the
  column of the main job's noise run (cut at 2.7 z_CM ≈ 30 mm, lfo.app.routes.noise_run_grid) with
  ``--refine`` uniform grids (its 100 cells, then 2× and 4× finer), ``--duration`` s (default 1)
  of the LFO's ring-down. Errors: max |z_CM(t) − z_ref(t)| against BDF at rtol = 1e-10 on the same
  grid (the integrator's error) and on the finest grid (integrator + grid), and |f − f_ref| of
  the ring-down frequency fitted to z_CM(t) (c + B e^{−rt} + A e^{−σt} cos(ωt + ψ) on
  t ≥ 0.1 s), f_ref the same fit on the finest grid's reference. Integrators: solve_ivp BDF and
  Radau with the operator's Jacobian sparsity, the fixed-step linearly implicit θ-method of
  hydro.numerics.theta_stepper (θ = 0.6 with the Jacobian reused over 8 steps is the main job's noise run),
  explicit RK45 on the coarsest grid (capped: the dense plug's sound speed makes it stiff).
- "mild": what an explicit method can do — F = 2 layers (a dilute gas, no plug) in a 30 mm
  column, e = e_w = 0.98, a thermal wall, 30 equal cells, 0.5 s; here also py-pde's adaptive
  Runge–Kutta solver on the same semi-discrete equations (the FV right-hand side wrapped as a
  py-pde PDE on the state vector). Error against BDF at rtol = 1e-10.
- "jacobian": hydro.simulate's BDF route with the operator's Jacobian (``jacobian="operator"``,
  FVOperator.jacobian, the default) and with solve_ivp's own differences on the sparsity pattern
  (``"differences"``), CPU time (median of ``--repeats``; the run as a user starts it, set-up included)
  against the error of z_CM(t) (the operator path at rtol = 1e-9 the reference): the default scene as
  ``simulate(Scene.default())`` runs it and ``lfo hydro run --plate fixed --method BDF``
  (lfo.app.commands.hydro_run.run_settings), for :data:`SIMULATE_DURATIONS` (0.4 s and 0.15 s: they lose
  positivity in the near vacuum, "Factor is exactly singular" with T ≤ 0, at t = 0.475 s and 0.169 s with either
  Jacobian and at rtol = 1e-6 or 1e-9; the θ route repairs the near vacuum, BDF does not); and the fixed
  plate's steady state on a plug grid (200 fine cells, 400 in all; the CI scene of
  tests/test_mode_response_vs_stepping.py: a near vacuum of 1e-28 of the plug's density above it) stepped
  up by 1 %, 0.2 s at rtol = 1e-6 (solve_ivp as _SolveIvp calls it; capped at RK45_CAP s).

    OMP_NUM_THREADS=1 python benchmarks/hydro_work_precision.py [--repeats 3] [--sections default mild jacobian]

Prints a table (median wall time over repeats) and writes it, stamped, to ``--out`` with the plot beside it
(.png; the default and mild sections). Without ``--out`` a run of all sections writes the recorded page
benchmarks/results/hydro_work_precision.md; a run of some sections only prints (the page keeps the others).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402
from scipy.optimize import curve_fit  # noqa: E402

from hydro.fv_operator import FVOperator  # noqa: E402
from hydro.grid import Grid  # noqa: E402
from hydro.model import ContinuumModel  # noqa: E402
from hydro.numerics.positive_steps import PositiveSteps  # noqa: E402
from hydro.steady import steady  # noqa: E402
from hydro.run_column import continuum_scene  # noqa: E402
from lfo.core import provenance  # noqa: E402
from lfo.app.routes import NOISE_RUN, noise_run_grid  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402
from linear_stability.modes import continuum_modes  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"
FS = 500.0
FIT_FROM = 0.1
"""s; the ring-down fit starts here (the fast modes have decayed)."""
MILD_SCENE = {"grains.layers": 2.0, "container.height": 0.03}
MILD_MODEL = ContinuumModel(restitution=0.98, wall_restitution=0.98, bottom="thermal")
MILD_CELLS, MILD_DURATION = 30, 0.5
RK45_CAP = 120.0
"""s of wall time before an explicit run is stopped."""


class _Timeout(Exception):
    pass


def perturbed(st):
    """(operator, state): ``st`` with its density perturbed by 5 % sin(π z / H), mass kept."""
    op = st.operator
    height = op.grid.height
    y = op.state(st.n * (1 + 0.05 * np.sin(np.pi * op.grid.centres / height)), st.T)
    y[op.n_slice] *= op.mass_per_area / op.mass(y)
    return op, y


def sample_times(duration):
    return np.arange(1, int(round(duration * FS)) + 1) / FS


def run_ivp(op, y0, duration, method, rtol, cap=RK45_CAP, jacobian="differences"):
    """z_CM at the samples; implicit methods with solve_ivp's own differences on the operator's sparsity
    (``jacobian="differences"``) or the operator's Jacobian (``"operator"``, as hydro.simulate)."""
    deadline = time.perf_counter() + cap

    def rhs(t, y):
        if time.perf_counter() > deadline:
            raise _Timeout(t)
        return op.rhs(t, y)

    kwargs = ({} if method == "RK45" else {"jac_sparsity": op.jac_sparsity()} if jacobian == "differences"
              else {"jac": lambda t, y: op.jacobian(t, y, terms=rhs)})
    sol = solve_ivp(rhs, (0, duration), y0, method=method, t_eval=sample_times(duration), rtol=rtol,
                    atol=rtol * 1e-3 * op.state_scale(y0), **kwargs)
    return np.array([op.z_cm(s) for s in sol.y.T])


def run_theta(op, y0, duration, dt, theta, refresh=1):
    """The θ-method as hydro.simulate runs it: steps that would leave n or E ≤ 0 (or the linear
    solve singular) are redone in halves (hydro.numerics.positive_steps)."""
    steps = PositiveSteps(op, op.theta_stepper(op.state_scale(y0), theta, refresh), vacuum_grains=NOISE_RUN["vacuum_grains"])
    per = int(round(1.0 / (FS * dt)))
    h, y, z = 1.0 / (FS * per), y0.copy(), []
    for k in range(sample_times(duration).size):
        for s in range(per):
            y = steps.advance((k + s / per) / FS, y, h)
        z.append(op.z_cm(y))
    return np.array(z)


def run_pypde(op, y0, duration, tolerance, cap=RK45_CAP):
    """py-pde's adaptive Runge–Kutta on dy/dt = f(t, y) (the state vector as a field on a 1-D grid)."""
    import pde
    from pde.solvers import RungeKuttaSolver
    from pde.trackers import CallbackTracker
    from pde.trackers.interrupts import FixedInterrupts

    deadline = time.perf_counter() + cap
    z = []

    class SemiDiscrete(pde.PDEBase):
        def evolution_rate(self, state, t=0.0):
            if time.perf_counter() > deadline:
                raise _Timeout(t)
            rate = state.copy()
            rate.data[:] = op.rhs(t, state.data)
            return rate

    field = pde.ScalarField(pde.CartesianGrid([[0.0, 1.0]], y0.size), y0.copy())
    tracker = CallbackTracker(lambda state, t: z.append(op.z_cm(state.data)),
                              interrupts=FixedInterrupts(sample_times(duration)))
    solver = RungeKuttaSolver(SemiDiscrete(), adaptive=True, tolerance=tolerance, backend="numpy")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pde.Controller(solver, t_range=duration, tracker=tracker).run(field, dt=1e-7)
    return np.array(z[-sample_times(duration).size:])


def ring_down_frequency(z, guess_hz):
    """f (Hz) of c + B e^{−rt} + A e^{−σt} cos(2π f t + ψ) fitted to z(t) on t ≥ FIT_FROM."""
    t = sample_times(z.size / FS)
    keep = t >= FIT_FROM
    t, z = t[keep], z[keep]

    def model(t, c, b, r, a, sigma, f, psi):
        return c + b * np.exp(-r * t) + a * np.exp(-sigma * t) * np.cos(2 * np.pi * f * t + psi)

    span = np.ptp(z)
    p0 = (z[-1], 0.1 * span, 3.0, 0.5 * span, 4.0, guess_hz, 0.0)
    params, _ = curve_fit(model, t, z, p0=p0, maxfev=20000)
    return abs(params[5])


def timed(func, repeats, clock=time.perf_counter):
    """(result, median s of ``clock`` (wall by default; time.process_time: CPU), note) of ``func()`` over
    ``repeats`` calls; a call stopped by the wall-time cap ends it."""
    spans, out = [], None
    for _ in range(repeats):
        t0 = clock()
        try:
            out = func()
        except _Timeout as stop:
            return None, clock() - t0, f"stopped by the wall-time cap at t = {stop.args[0]:.4g} s"
        spans.append(clock() - t0)
    return out, float(np.median(spans)), ""


def default_cases(op, y0, duration, explicit):
    cases = [(f"BDF rtol={r:g}", lambda r=r: run_ivp(op, y0, duration, "BDF", r)) for r in (1e-3, 1e-4, 1e-6, 1e-8)]
    cases += [(f"Radau rtol={r:g}", lambda r=r: run_ivp(op, y0, duration, "Radau", r)) for r in (1e-4, 1e-6)]
    cases += [(f"theta=1 dt={dt:g}", lambda dt=dt: run_theta(op, y0, duration, dt, 1.0)) for dt in (2e-3, 5e-4)]
    cases += [(f"theta=0.5 dt={dt:g}", lambda dt=dt: run_theta(op, y0, duration, dt, 0.5)) for dt in (2e-3, 5e-4)]
    cases += [(f"theta=0.6 dt={dt:g} refresh=8", lambda dt=dt: run_theta(op, y0, duration, dt, 0.6, 8))
              for dt in (2e-3, 5e-4)]
    if explicit:
        cases += [("RK45 rtol=1e-6", lambda: run_ivp(op, y0, duration, "RK45", 1e-6))]
    return cases


def mild_cases(op, y0):
    d = MILD_DURATION
    cases = [(f"BDF rtol={r:g}", lambda r=r: run_ivp(op, y0, d, "BDF", r)) for r in (1e-4, 1e-6)]
    cases += [(f"theta=0.5 dt={dt:g}", lambda dt=dt: run_theta(op, y0, d, dt, 0.5)) for dt in (2e-3, 5e-4)]
    cases += [(f"RK45 rtol={r:g}", lambda r=r: run_ivp(op, y0, d, "RK45", r)) for r in (1e-4, 1e-6)]
    cases += [(f"py-pde RK adaptive tol={r:g}", lambda r=r: run_pypde(op, y0, d, r)) for r in (1e-4, 1e-6)]
    return cases


JACOBIANS = ("differences", "operator")
SIMULATE_DURATIONS = (0.4, 0.15)
"""s; the jacobian section's hydro.simulate runs (the default scene, lfo hydro run's fixed plate)."""
PLUG_DURATION, PLUG_STEP = 0.2, 0.01


def simulated(scene, duration, jacobian, rtol, **settings):
    """(z_CM samples, stats) of hydro.simulate's run of ``scene`` (a run file in a scratch folder)."""
    import tempfile

    from hydro.simulate import simulate
    from lfo.core.runfile import RunFile

    with tempfile.TemporaryDirectory() as folder:
        path = simulate(scene, Path(folder) / "run.h5", duration=duration, jacobian=jacobian, rtol=rtol,
                        progress=False, **settings)
        with RunFile(path) as rf:
            return rf.timeseries("z_cm"), {k: int(rf.stats[k]) for k in ("nfev", "njev")}


def jacobian_rows(repeats):
    """Rows ("jacobian", run, Jacobian, CPU s, z_CM error, nfev, njev, note) of the "jacobian" section."""
    from lfo.app.commands.hydro_run import run_settings
    from linear_stability.mode_response import drive_scene, fixed_plate_scene
    from linear_stability.mode_timescales import fixed_plate_steady

    default = Scene.default()
    fixed = default.with_values({"continuum.plate": "fixed"})
    settings, fixed_model = run_settings(fixed, None, {"method": "BDF"})
    settings.pop("transient")
    first, second = SIMULATE_DURATIONS
    runs = [(f"simulate(Scene.default()), {first:g} s", lambda j, r: simulated(default, first, j, r)),
            (f"lfo hydro run --plate fixed --method BDF, {second:g} s",
             lambda j, r: simulated(fixed, second, j, r, model=fixed_model, **settings))]
    plug = dataclasses.replace(fixed_plate_scene(default), continuum=dataclasses.replace(
        fixed_plate_scene(default).continuum, plug_grid=200, contact_friction=False, tc_model=False))
    plug_model = ContinuumModel.from_scene(plug)
    state = fixed_plate_steady(plug, plug_model)
    stepped = FVOperator(drive_scene(plug, 1.0 + PLUG_STEP), plug_model, state.operator.grid)
    runs.append((f"plug grid ({state.operator.n_cells} cells), a0 stepped up {100 * PLUG_STEP:g} %, {PLUG_DURATION:g} s",
                 lambda j, r: (run_ivp(stepped, state.state, PLUG_DURATION, "BDF", r, jacobian=j,
                                       cap=1e9 if r < 1e-6 else RK45_CAP), {})))
    rows = []
    for name, run in runs:
        reference, _ = run("operator", 1e-9)
        for jacobian in JACOBIANS:
            result, cpu, note = timed(lambda: run(jacobian, 1e-6), repeats, clock=time.process_time)
            if result is None:
                row = ("jacobian", name, jacobian, cpu, np.nan, None, None, note)
            else:
                z, stats = result
                row = ("jacobian", name, jacobian, cpu, float(np.max(np.abs(z - reference))), stats.get("nfev"),
                       stats.get("njev"), note)
            rows.append(row)
            print(f"jacobian  {name:60s} {jacobian:12s} CPU {cpu:8.2f} s  z_CM err {row[4]:9.2e} m  "
                  f"nfev {row[5]}  njev {row[6]}  {note}", flush=True)
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--refine", type=int, nargs="+", default=[1, 2, 4],
                        help="grid refinements of the noise run's grid")
    parser.add_argument("--duration", type=float, default=1.0, help="s of the default scene's ring-down")
    parser.add_argument("--sections", nargs="+", choices=SECTIONS, default=list(SECTIONS),
                        help="which tables to measure (default: all)")
    parser.add_argument("--out", default=None,
                        help="table to write; the plot goes beside it as .png (default: the recorded page "
                             "benchmarks/results/hydro_work_precision.md when every section runs, else none)")
    args = parser.parse_args()
    if args.out is None and set(args.sections) == set(SECTIONS):
        args.out = str(RESULTS / "hydro_work_precision.md")
    record = provenance.stamp()
    print(provenance.markdown_stamp(record), end="")
    rows, cells, f_ref, guess = [], [], None, None
    if "default" in args.sections:
        cells, f_ref, guess = default_rows(args, rows)
    if "mild" in args.sections:
        mild_rows(args, rows)
    if "jacobian" in args.sections:
        rows += jacobian_rows(args.repeats)
    if args.out is None:
        print("some sections only: the recorded page is left as it is (give --out to write these)")
        return
    png = Path(args.out).with_suffix(".png")
    if "default" in args.sections or "mild" in args.sections:
        plot(rows, png, record)
    provenance.write_markdown(args.out, "Work-precision of the time-dependent continuum",
                              report(rows, cells, args, f_ref, guess, png.name), record)
    print(f"wrote {args.out}")


SECTIONS = ("default", "mild", "jacobian")


def default_rows(args, rows):
    """The default scene's rows (appended to ``rows``); returns (cells, f_ref, eigenmode frequency)."""
    base, model = Scene.default(), ContinuumModel.main_job()
    height, coarse = noise_run_grid(base, steady(base, model).z_cm)
    scene = continuum_scene(base, height)
    cells = sorted(coarse * r for r in args.refine)
    states = {n: steady(scene, model, grid=Grid.uniform(height, n)) for n in cells}
    finest = perturbed(states[cells[-1]])
    guess = continuum_modes(scene, model, steady=states[cells[-1]]).lfo.frequency
    z_fine = run_ivp(*finest, args.duration, "BDF", 1e-10, cap=1e9)
    f_ref = ring_down_frequency(z_fine, guess)
    print(f"default scene: finest-grid reference f = {f_ref:.5f} Hz (eigenmode {guess:.5f} Hz)")
    rows = []
    for n in cells:
        op, y0 = perturbed(states[n])
        run_ivp(op, y0, 0.01, "BDF", 1e-4)                      # compile numba
        z_ref = z_fine if n == cells[-1] else run_ivp(op, y0, args.duration, "BDF", 1e-10, cap=1e9)
        for name, func in default_cases(op, y0, args.duration, explicit=n == cells[0]):
            z, wall, note = timed(func, 1 if name.startswith("RK45") else args.repeats)
            if z is None:
                row = ("default", n, name, wall, np.nan, np.nan, np.nan, note)
            else:
                f = ring_down_frequency(z, guess)
                row = ("default", n, name, wall, np.max(np.abs(z - z_ref)), np.max(np.abs(z - z_fine)),
                       abs(f - f_ref), note)
            rows.append(row)
            print(f"default {n:5d}  {name:28s}  wall {wall:8.2f} s  time err {row[4]:9.2e} m  total err {row[5]:9.2e} m"
                  f"  |df| {row[6]:9.2e} Hz  {note}", flush=True)
    return cells, f_ref, guess


def mild_rows(args, rows):
    """The mild scene's rows (appended to ``rows``)."""
    base = Scene.default()
    mild = steady(base.with_values(MILD_SCENE), MILD_MODEL, grid=Grid.uniform(MILD_SCENE["container.height"], MILD_CELLS))
    op, y0 = perturbed(mild)
    z_ref = run_ivp(op, y0, MILD_DURATION, "BDF", 1e-10, cap=1e9)
    for name, func in mild_cases(op, y0):
        z, wall, note = timed(func, 1 if ("RK45" in name or "py-pde" in name) else args.repeats)
        err = np.max(np.abs(z - z_ref)) if z is not None else np.nan
        rows.append(("mild", MILD_CELLS, name, wall, err, np.nan, np.nan, note))
        print(f"mild    {MILD_CELLS:5d}  {name:28s}  wall {wall:8.2f} s  time err {err:9.2e} m  {note}", flush=True)


def report(rows, cells, args, f_ref, guess, png_name) -> str:
    """The tables of ``rows`` (default scene, mild scene, Jacobians: the sections measured) as markdown."""
    lines = []
    if "default" in args.sections:
        lines += [f"Wall times: medians of {args.repeats} runs (RK45 and py-pde: 1 run).\n",
                  f"**Default scene**, the main job's model (ε_eff(T), kinetic plate) on the noise run's column "
                  f"with {', '.join(map(str, cells))} uniform cells, {args.duration:g} s of the LFO's ring-down after a "
                  "5 % density perturbation of the steady state, sampled at 500 Hz. Time error: max |z_CM − z_ref| "
                  f"against BDF at rtol = 1e-10 on the same grid; total error: against that reference on {cells[-1]} "
                  f"cells; |Δf|: the ring-down frequency fitted to z_CM(t) (t ≥ 0.1 s) against the same fit of the "
                  f"{cells[-1]}-cell reference, finest-grid reference f = {f_ref:.5f} Hz (eigenmode {guess:.5f} Hz).\n",
                  "| cells | integrator | wall (s) | time error (m) | total error (m) | abs(Δf_LFO) (Hz) |",
                  "| ---: | --- | ---: | ---: | ---: | ---: |"]
        for scene, n, name, wall, err, total, df, note in rows:
            if scene == "default":
                lines.append(f"| {n} | {name} | {wall:.2f} | " + (f"{note} | | |" if not np.isfinite(err) else
                                                                   f"{err:.1e} | {total:.1e} | {df:.1e} |"))
        lines.append("")
    if "mild" in args.sections:
        lines += [f"**Mild scene** (what an explicit method can do): F = 2 layers in a 30 mm column, e = e_w = 0.98, "
                  f"thermal wall, {MILD_CELLS} equal cells, {MILD_DURATION:g} s. Error against BDF at rtol = 1e-10 "
                  f"(wall times: medians of {args.repeats} runs; RK45 and py-pde: 1 run).\n",
                  "| integrator | wall (s) | max abs z_CM error (m) |", "| --- | ---: | ---: |"]
        lines += [f"| {name} | {wall:.2f} | {err:.1e}{' ' + note if note else ''} |"
                  for scene, n, name, wall, err, *_, note in rows if scene == "mild"]
        lines += ["", f"Plot: `{png_name}` (total error, f_LFO error, mild-scene error against wall time).", ""]
    if "jacobian" in args.sections:
        lines += [f"**Jacobians of the BDF route** (hydro.simulate, rtol = 1e-6): the operator's (FVOperator.jacobian, "
                  "the default) and solve_ivp's own differences on the sparsity pattern; CPU time of the whole run "
                  f"(set-up included), median of {args.repeats} (a capped run: 1); z_CM error against the operator "
                  "path at rtol = 1e-9; right-hand sides (the Jacobians' included) and Jacobians of one run.\n",
                  "| run | Jacobian | CPU (s) | max abs z_CM error (m) | rhs evaluations | Jacobians |",
                  "| --- | --- | ---: | ---: | ---: | ---: |"]
        for scene, name, jacobian, cpu, err, nfev, njev, note in rows:
            if scene == "jacobian":
                lines.append(f"| {name} | {jacobian} | {cpu:.2f} | " + (f"{note} | | |" if not np.isfinite(err) else
                             f"{err:.1e} | {'' if nfev is None else nfev} | {'' if njev is None else njev} |"))
    return "\n".join(lines)


def plot(rows, out, record):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, (scene, column, label) in zip(axes, (("default", 5, "max |z_CM − z_ref,finest| (m)"),
                                                 ("default", 6, "|f_LFO − f_ref| (Hz)"),
                                                 ("mild", 4, "max |z_CM − z_ref| (m)"))):
        for row in rows:
            if row[0] == scene and np.isfinite(row[column]):
                ax.loglog(row[3], max(row[column], 1e-16), "o")
                ax.annotate(f"{row[2]} ({row[1]})", (row[3], max(row[column], 1e-16)), fontsize=5)
        ax.set_xlabel("wall time (s), median")
        ax.set_ylabel(label)
        ax.set_title(f"{scene} scene")
    fig.tight_layout()
    fig.savefig(out, dpi=120, metadata=provenance.png_metadata(record))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
