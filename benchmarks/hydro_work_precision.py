"""Work-precision of the time-dependent continuum: error of z_CM(t) against wall time.

Scene: the default scene with e = e_w = 0.98 (the continuum's steady state at e = 0.93 is not
found yet), flux wall, started from its steady state with a 5 % density perturbation, 0.5 s
of relaxation sampled at 500 Hz. Error: max |z_CM(t) − z_ref(t)| over the samples, with the
reference BDF at rtol = 1e-10 on the same grid (time-integration error), and separately the
difference between grids (space). Integrators: solve_ivp BDF and Radau with the operator's
Jacobian sparsity (one call per run, t_eval at the samples), the fixed-step linearly
implicit θ-method of hydro.dynamics (also θ = 0.6 with the Jacobian reused over 8 steps, the
setting of the main job's noise-driven run), and explicit RK45 (capped in wall time: stiffness).

    OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/hydro_work_precision.py [--repeats 3]

Prints a table (median wall time over repeats, machine, command) and writes
benchmarks/results/hydro_work_precision.png. py-pde's explicit solver was not run: it is an
explicit method like RK45 on the same stiff system (DESIGN.md), which RK45 already measures.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from hydro.dynamics import LinearlyImplicitStepper  # noqa: E402
from hydro.grid import Grid  # noqa: E402
from hydro.model import ContinuumModel  # noqa: E402
from hydro.steady import steady  # noqa: E402
from lfo.scene import Scene  # noqa: E402

DURATION, FS = 0.5, 500.0
MODEL = ContinuumModel(restitution=0.98, wall_restitution=0.98)


class _Timeout(Exception):
    pass


def start(cells):
    scene = Scene.default()
    st = steady(scene, MODEL, grid=Grid.stretched(scene.container.height, cells, 20.0))
    op = st.operator
    y = op.state(st.n * (1 + 0.05 * np.sin(np.pi * op.grid.centres / scene.container.height)), st.T)
    y[op.n_slice] *= op.mass_per_area / op.mass(y)
    return op, y


def run_ivp(op, y0, method, rtol, cap=120.0):
    times = np.arange(1, int(DURATION * FS) + 1) / FS
    deadline = time.perf_counter() + cap

    def rhs(t, y):
        if time.perf_counter() > deadline:
            raise _Timeout(t)
        return op.rhs(t, y)

    kwargs = {} if method == "RK45" else {"jac_sparsity": op.jac_sparsity()}
    sol = solve_ivp(rhs, (0, DURATION), y0, method=method, t_eval=times, rtol=rtol,
                    atol=rtol * 1e-3 * op.state_scale(y0), **kwargs)
    return np.array([op.z_cm(s) for s in sol.y.T])


def run_ivp_restarting(op, y0, rtol):
    """BDF restarted at every output sample (what a per-sample driver does): the restart cost."""
    y, z = y0.copy(), []
    atol = rtol * 1e-3 * op.state_scale(y0)
    for k in range(int(DURATION * FS)):
        sol = solve_ivp(op.rhs, (k / FS, (k + 1) / FS), y, method="BDF", jac_sparsity=op.jac_sparsity(),
                        rtol=rtol, atol=atol)
        y = sol.y[:, -1]
        z.append(op.z_cm(y))
    return np.array(z)


def run_theta(op, y0, dt, theta, refresh=1):
    stepper = LinearlyImplicitStepper(op.rhs, op.jac_sparsity(), op.state_scale(y0), theta=theta,
                                      colours=op._fd.colours, linear_rows=np.arange(op.n_cells), refresh=refresh)
    per = int(round(1.0 / (FS * dt)))
    h, y, z = 1.0 / (FS * per), y0.copy(), []
    for k in range(int(DURATION * FS)):
        for s in range(per):
            y = stepper.step((k + s / per) / FS, y, h)
        z.append(op.z_cm(y))
    return np.array(z)


def timed(func, repeats):
    walls, z = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        try:
            z = func()
        except _Timeout as stop:
            return None, time.perf_counter() - t0, f"stopped by the wall-time cap at t = {stop.args[0]:.4g} s"
        walls.append(time.perf_counter() - t0)
    return z, float(np.median(walls)), ""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cells", type=int, nargs="+", default=[100])
    args = parser.parse_args()
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"python {platform.python_version()}; load avg {os.getloadavg()[0]:.1f}")
    print("command: " + " ".join(["OMP_NUM_THREADS=1", sys.executable] + sys.argv))
    rows = []
    for cells in args.cells:
        op, y0 = start(cells)
        run_ivp(op, y0, "BDF", 1e-4)          # compile numba
        z_ref = run_ivp(op, y0, "BDF", 1e-10, cap=1e9)
        cases = [(f"BDF rtol={r:g}", lambda r=r: run_ivp(op, y0, "BDF", r)) for r in (1e-3, 1e-4, 1e-6, 1e-8)]
        cases += [("BDF rtol=1e-06 restarted/sample", lambda: run_ivp_restarting(op, y0, 1e-6))]
        cases += [(f"Radau rtol={r:g}", lambda r=r: run_ivp(op, y0, "Radau", r)) for r in (1e-4, 1e-6)]
        cases += [(f"theta=1 dt={dt:g}", lambda dt=dt: run_theta(op, y0, dt, 1.0)) for dt in (2e-3, 5e-4)]
        cases += [(f"theta=0.5 dt={dt:g}", lambda dt=dt: run_theta(op, y0, dt, 0.5)) for dt in (2e-3, 5e-4)]
        cases += [(f"theta=0.6 dt={dt:g} refresh=8", lambda dt=dt: run_theta(op, y0, dt, 0.6, 8)) for dt in (2e-3, 5e-4)]
        cases += [("RK45 rtol=1e-6", lambda: run_ivp(op, y0, "RK45", 1e-6, cap=120.0))]
        for name, func in cases:
            reps = 1 if name.startswith("RK45") or "restarted" in name else args.repeats
            z, wall, note = timed(func, reps)
            err = np.max(np.abs(z - z_ref)) if z is not None else np.nan
            rows.append((cells, name, wall, err, note))
            print(f"{cells:5d}  {name:32s}  wall {wall:8.2f} s  max|dz_cm| {err:9.2e} m  {note}", flush=True)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for cells, name, wall, err, note in rows:
        if np.isfinite(err):
            ax.loglog(wall, max(err, 1e-16), "o")
            ax.annotate(name, (wall, max(err, 1e-16)), fontsize=6)
    ax.set_xlabel("wall time (s), median")
    ax.set_ylabel("max |z_CM - z_ref| (m)")
    ax.set_title(f"continuum, {DURATION} s relaxation, {args.cells} cells")
    fig.tight_layout()
    out = os.path.join(os.path.dirname(__file__), "results", "hydro_work_precision.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
