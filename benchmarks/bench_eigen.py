"""Eigen-solve time of the continuum's linear modes (after compilation), median of several runs.

    OMP_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python benchmarks/bench_eigen.py [--repeats R]
        [--restitution E | --main-model] [--cells N]

Times, separately: the FV Jacobian + scaling + vacuum truncation (``fv_linear_system``), the
shift-invert searches at the default guesses (``modes_near``: one sparse LU and one ARPACK
run per shift, plus one LU per mode for its left eigenvector and one step of inverse iteration
on its right one), and the noise-driven spectrum. The steady state is computed once beforehand
(timed by benchmarks/bench_hydro_steady.py). By default it is the one ``lfo eigen --plate fixed``
linearises: the default scene's own continuum model with the plate held fixed, on the scene's
plug grid (``lfo.app.continuum.scene_continuum``). ``--restitution E`` (constant e, flux plate)
or ``--main-model`` (hydro.model's effective e and kinetic plate) replace it by a research
model on ``--cells`` stretched cells (default 400); the constant-e model with e = 0.93 has no
steady state, e = 0.97 has.

``--intensity-cells 400 800 1600`` adds the grid convergence of the predicted I_LFO and V_T²
(noise of hydro.noise: Landau–Lifshitz in the gas, plate shot noise; and the old stress at the
plate for comparison) with the observed order and the Richardson limit.
"""

import argparse
import statistics
import time

import numpy as np

from hydro.model import ContinuumModel
from hydro.steady import steady
from lfo.app.continuum import scene_continuum
from lfo.core import provenance
from lfo.core.scene import Scene
from linear_stability.eigen import lfo_mode, modes_near
from linear_stability.fv_linearised import fv_linear_system
from linear_stability.modes import GUESS_FREQUENCIES, MODES_PER_SHIFT
from linear_stability.noise_covariance import fv_noise_covariance
from linear_stability.spectrum import predict_spectrum


def median_time(fn, repeats):
    """(median wall s, min wall, max wall, median CPU s of this process, last result)."""
    wall, cpu = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), min(wall), max(wall), statistics.median(cpu), out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--restitution", type=float, default=None)
    parser.add_argument("--cells", type=int, default=400)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--main-model", action="store_true")
    parser.add_argument("--intensity-cells", type=int, nargs="*", default=[])
    args = parser.parse_args()
    scene = Scene.default().with_values({"continuum.plate": "fixed"})
    opts = {} if args.restitution is None else dict(restitution=args.restitution, wall_restitution=args.restitution)
    if args.main_model:
        opts = dict(inelasticity="effective", bottom="kinetic")
    if opts:
        model, st = ContinuumModel(**opts), steady(scene, ContinuumModel(**opts), cells=args.cells)
        label = f"model {opts}, {args.cells} stretched cells"
    else:
        sol = scene_continuum(scene, lfo=False)
        model, st = sol.model, sol.steady
        label = f"the scene's own model with the plate fixed ({'; '.join(sol.notes)})"
    shifts = [2 * np.pi * f * (1j - 0.3) for f in GUESS_FREQUENCIES] + [-1.0 / scene.tau_heat]
    lin = fv_linear_system(st.operator, st.state)                  # compiles everything once
    modes_near(lin.system, shifts, k=MODES_PER_SHIFT)
    print(provenance.markdown_stamp(), end="")
    print(f"scene: default (paper Fig. 8), {label}, "
          f"{lin.system.size} unknowns kept below z = {1e3 * lin.z_top:.1f} mm")
    t_lin = median_time(lambda: fv_linear_system(st.operator, st.state), args.repeats)
    t_eig = median_time(lambda: modes_near(lin.system, shifts, k=MODES_PER_SHIFT), args.repeats)
    lfo = lfo_mode(t_eig[4])
    t_one = median_time(lambda: modes_near(lin.system, [shifts[1]], k=MODES_PER_SHIFT), args.repeats)
    Q = fv_noise_covariance(lin)
    t_spec = median_time(lambda: predict_spectrum(lin.system, Q, lfo), max(3, args.repeats // 2))
    print(f"load average {provenance.load_text()} at the end (other jobs inflate wall time; "
          "CPU time is this process's)")
    for name, (med, lo, hi, cpu, _) in (("linearise (Jacobian, scale, truncate)", t_lin),
                                   (f"eigen-solve, {len(shifts)} shifts x {MODES_PER_SHIFT} modes", t_eig),
                                   ("eigen-solve, one shift (3 Hz)", t_one),
                                   ("noise-driven spectrum (241 freq. + peak)", t_spec)):
        print(f"{name:45s} median {med * 1e3:8.1f} ms wall (min {lo * 1e3:.1f}, max {hi * 1e3:.1f}), "
              f"{cpu * 1e3:8.1f} ms CPU, {args.repeats} runs")
    print(f"LFO: {lfo.frequency:.4f} Hz, tau = {lfo.decay_time:.4f} s")
    if args.intensity_cells:
        intensity_convergence(scene, model, args.intensity_cells)


def intensity_convergence(scene, model, cells_list):
    """I_LFO, V_T² (plate shot noise; and the old stress at the plate) on each grid, observed order."""
    from linear_stability.modes import continuum_modes

    print(f"{'cells':>6}{'I_LFO (m^2 s)':>16}{'V_T^2 (m^2/s^2)':>18}{'f_peak (Hz)':>13}"
          f"{'I_LFO, stress at plate':>24}{'Q + S(w) (s)':>14}")
    values = []
    for cells in cells_list:
        cm = continuum_modes(scene, model, cells=cells)
        t = time.perf_counter()
        spec = predict_spectrum(cm.linearisation.system, fv_noise_covariance(cm.linearisation), cm.lfo)
        elapsed = time.perf_counter() - t
        old = predict_spectrum(cm.linearisation.system, fv_noise_covariance(cm.linearisation, plate_noise="stress"), cm.lfo)
        values.append(spec.I_lfo)
        print(f"{cells:6d}{spec.I_lfo:16.5e}{spec.V_T2:18.5e}{spec.f_lfo:13.5f}{old.I_lfo:24.4e}{elapsed:14.1f}")
    if len(values) >= 3:
        d = np.abs(np.diff(values))
        ratio = d[-2] / d[-1]
        print(f"observed order (last three grids) {np.log2(ratio):.2f}; Richardson limit "
              f"{values[-1] + (values[-1] - values[-2]) / (ratio - 1):.5e} m^2 s")


if __name__ == "__main__":
    main()
