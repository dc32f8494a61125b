"""``lfo eigen``: linear modes of the continuum's steady state and the predicted LFO.

    lfo eigen [SCENE] [--json] [--modes K] [--plot OUT.png] [--cells N] [--restitution E]
              [--bottom KIND] [--main-model] [--guess F ...] [--spectrum]
    lfo eigen --sweep OUT.jsonl [--main-model] [--cells N] [--report OUT.md]

Prints a table of the K leading modes (by z_CM weight): ring-down frequency Im λ/2π, PSD-peak
frequency √(Ω² − σ²)/2π, decay time 1/σ, quality factor ω_LFO/η, z_CM weight (m of z_CM per
m/s of a uniform kick), marking the LFO — or, when a mode grows, marking every growing mode
"unstable" and naming no LFO (JSON: ``stable: false``, ``lfo: null``); then the slow non-oscillatory modes and the
continuum's time scales. ``--spectrum`` adds the z_CM spectrum driven by the
fluctuating-hydrodynamics noise and the predicted LFOResult (I_LFO, V_T²). ``--plot`` draws
the mode shapes δφ(z), δT(z) (real parts) and |δu(z)|, each scaled to a maximum δφ of 1.

``--sweep OUT.jsonl`` runs the scaling sweep of :mod:`linear_stability.sweep` over the paper's
range (:func:`~linear_stability.sweep.paper_design`) instead, resumable (run the same command
again after an interruption), prints the fitted scalings and, with ``--report``, writes the
markdown table. ``--main-model`` uses the main job's continuum (:func:`lfo.routes.main_job_model`:
the scene's own contact laws through ε_eff(T), the kinetic plate) for the modes or the sweep.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from lfo.commands.common import (add_model_arguments, add_scene_argument, grid_from_arguments, load_scene,
                                 model_from_arguments, print_json)
from lfo.errors import UserError


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "eigen", help="linear modes of the continuum's steady state (predicted f_LFO, tau)",
        description="Linearise the 1-D continuum at its steady state, find its eigenmodes by "
                    "shift-invert and identify the LFO by its weight on z_CM.")
    add_scene_argument(parser)
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--modes", type=int, default=6, metavar="K", help="modes to list (default 6)")
    parser.add_argument("--plot", metavar="OUT.png", help="plot the mode shapes of the leading modes")
    add_model_arguments(parser)
    parser.add_argument("--guess", type=float, nargs="+", default=None, metavar="F",
                        help="guess frequencies in Hz for the shift-invert searches (default 1 3 10 30)")
    parser.add_argument("--spectrum", action="store_true",
                        help="also predict the noise-driven z_CM spectrum and the LFOResult")
    parser.add_argument("--sweep", metavar="OUT.jsonl",
                        help="run the scaling sweep over the paper's parameter range into OUT.jsonl (resumable)")
    parser.add_argument("--report", metavar="OUT.md", help="with --sweep: write the fits and the table as markdown")
    parser.set_defaults(func=_run)
    return parser


def _run(args: argparse.Namespace) -> int:
    from hydro.steady import DEFAULT_CELLS, steady
    from linear_stability.modes import GUESS_FREQUENCIES, continuum_modes, predicted_result, predicted_spectrum

    if args.modes < 1:
        raise UserError(f"--modes {args.modes} is not allowed; use K >= 1")
    if args.guess is not None and any(not f > 0 for f in args.guess):
        raise UserError(f"--guess {args.guess} is not allowed; frequencies must be > 0 Hz")
    if args.report and not args.sweep:
        raise UserError(f"--report {args.report} is not allowed without --sweep OUT.jsonl")
    scene = load_scene(args.scene)
    model = model_from_arguments(args)
    if args.sweep:
        return _sweep(args, scene, model)
    grid = grid_from_arguments(scene, args)
    cm = continuum_modes(scene, model, guesses=tuple(args.guess) if args.guess else GUESS_FREQUENCIES,
                         steady=steady(scene, model, cells=args.cells or DEFAULT_CELLS, grid=grid))
    out = cm.summary(args.modes)
    if args.spectrum:
        spec = predicted_spectrum(cm)
        out["predicted"] = predicted_result(cm, spec).to_dict()
    if args.plot:
        _plot(cm, args.modes, args.plot)
    if args.json:
        print_json(out)
    else:
        _print_table(cm, args.modes, out.get("predicted"))
    return 0


def _sweep(args: argparse.Namespace, scene, model) -> int:
    import platform
    import time

    from lfo.compare import describe_model
    from linear_stability.sweep import fit_scalings, markdown_report, paper_design, run_sweep

    cells = args.cells or 400
    start = time.time()
    rows = run_sweep(paper_design(), args.sweep, model=model, cells=cells, base=scene)
    fit = fit_scalings(rows)
    print_json(fit) if args.json else print(
        f"{fit['usable']} of {fit['points']} points usable; beta = {fit.get('beta', float('nan')):.3f} "
        f"+- {fit.get('beta_err', float('nan')):.3f}; mean alpha = {fit.get('alpha_mean', float('nan')):.3f}; "
        f"tau/tau_d = B^gamma: gamma = {fit.get('gamma', float('nan')):.3f} +- {fit.get('gamma_err', float('nan')):.3f}; "
        f"tau/tau_d median {fit.get('tau_over_tau_d_median', float('nan')):.1f}")
    if args.report:
        header = (f"# Eigen-mode scaling sweep (issue 8 item 5)\n\nmachine: {platform.node()} {platform.machine()}, "
                  f"{os.cpu_count()} cores; command: `lfo eigen {' '.join(sys.argv[2:])}`; model: "
                  f"{describe_model(model)}; {cells} stretched cells (twice that where the steady solve fails); "
                  f"compute time of the points {sum(r.get('seconds', 0.0) for r in rows):.0f} s (wall, summed; "
                  f"load average {os.getloadavg()[0]:.1f} at the end); this invocation {time.time() - start:.0f} s.")
        try:
            with open(args.report, "w") as fh:
                fh.write(markdown_report(rows, fit, header))
        except OSError as exc:
            raise UserError(f"--report {args.report!r} cannot be written ({exc.strerror})") from None
    return 0


def _print_table(cm, count: int, predicted) -> None:
    st = cm.steady
    print(f"steady state: z_CM = {1e3 * st.z_cm:.2f} mm, density maximum at {1e3 * st.z_density_max:.2f} mm, "
          f"T(plate) = {st.T_plate / (cm.scene.mass * cm.scene.driving.gravity * cm.scene.grains.diameter):.1f} m g d; "
          f"near vacuum (n < 1e-6 n_max, quasi-static) above z = {1e3 * cm.linearisation.z_top:.1f} mm")
    if not cm.stable:
        fastest = cm.growing[0]
        print(f"warning: the steady state is linearly unstable: {len(cm.growing)} mode(s) grow, the fastest at "
              f"{fastest.frequency:.4g} Hz by {-fastest.decay_rate:.4g} 1/s; no mode is the LFO (tau < 0 below: "
              "growth times)")
    print(f"{'':9}{'f (Hz)':>9}{'f_peak (Hz)':>12}{'tau (s)':>10}{'Q':>8}{'z_CM weight (m per m/s)':>26}")
    for m in cm.modes[:count]:
        mark = "unstable" if not m.decays else "LFO" if m is cm.lfo and cm.stable else ""
        print(f"{mark:9}{m.frequency:9.4g}{m.psd_peak_frequency:12.4g}{m.decay_time:10.4g}"
              f"{m.quality_factor:8.3g}{m.zcm_weight:26.3e}")
    slow = cm.slow[:count]
    if slow:
        print("slow non-oscillatory modes, decay times (s): " + ", ".join(f"{m.decay_time:.4g}" for m in slow))
    ts = cm.timescales
    print("time scales (continuum estimate / paper scaling), s: "
          + ", ".join(f"tau_{k} {ts[f'tau_{k}_continuum']:.3g} / {ts[f'tau_{k}_paper']:.3g}" for k in ("osc", "heat", "diss")))
    if predicted:
        print(f"predicted LFO: f_LFO = {predicted['f_lfo_hz']:.4g} Hz, tau = {predicted['tau_s']:.4g} s, "
              f"I_LFO = {predicted['i_lfo']:.4g} m^2 s, V_T^2 = {predicted['v_t2']:.4g} m^2/s^2, "
              f"f~ = {predicted['f_tilde']:.4g}, tau/tau_d = {predicted['tau_over_tau_d']:.4g}\n"
              "  (I_LFO and V_T^2: Landau-Lifshitz noise in the gas, shot noise of the plate collisions; "
              "see hydro.noise)")


def _plot(cm, count: int, path: str) -> None:
    from lfo.figures import pyplot, save_figure

    plt = pyplot()
    volume = np.pi * cm.scene.grains.diameter**3 / 6
    fig, axes = plt.subplots(1, 4, figsize=(14, 4.5), sharey=True)
    lin = cm.linearisation
    z_top = 1e3 * lin.z_top
    st = cm.steady
    axes[0].plot(st.phi, 1e3 * st.z, "k")
    axes[0].set_xlabel("steady φ")
    axes[0].set_ylabel("z (mm)")
    for m in [m for m in cm.modes if m.is_oscillatory][:count]:
        dn = lin.fields(m.vector)["n"]
        f = lin.fields(m.vector / (volume * dn[np.argmax(abs(dn))]))      # max δφ = 1, real there
        label = f"{m.frequency:.3g} Hz, τ = {m.decay_time:.3g} s" + (" (LFO)" if m is cm.lfo and cm.stable else " (unstable)" if not m.decays else "")
        axes[1].plot(volume * f["n"].real, 1e3 * f["z_cells"], label=label)
        axes[2].plot(f["T"].real / (cm.scene.mass * cm.scene.driving.gravity * cm.scene.grains.diameter),
                     1e3 * f["z_cells"])
        axes[3].plot(1e3 * abs(f["u"]), 1e3 * f["z_faces"])
    axes[1].set_xlabel("δφ")
    axes[2].set_xlabel("δT (m g d)")
    axes[3].set_xlabel("|δu| (mm/s)")
    for ax in axes:
        ax.set_ylim(0, 1.1 * z_top)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"continuum modes (δφ, δT: real parts, phase and scale set by max δφ = 1; |δu|), {cm.model.bottom} plate")
    fig.tight_layout()
    save_figure(fig, path)
