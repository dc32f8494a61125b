"""``lfo eigen``: linear modes of the continuum's steady state and the predicted LFO.

    lfo eigen [SCENE] [--json] [--modes K] [--plot OUT.png] [CONTINUUM MODEL OPTIONS] [--guess F ...] [--spectrum]

The LFO of the scene's [continuum] model (lfo.app.continuum). Its default, the moving plate, gives the
Floquet LFO of the plate frame's periodic state (linear_stability.plate_frame_lfo; about 20 s on the
default scene): f_LFO (the PSD peak of the mode taken as a Langevin oscillator), its ring-down
frequency, tau, |mu| and the next modes. With ``--plate fixed``:

Prints a table of the K leading modes (by z_CM weight): ring-down frequency Im λ/2π, PSD-peak
frequency √(Ω² − σ²)/2π, decay time 1/σ, quality factor ω_LFO/η, z_CM weight (m of z_CM per
m/s of a uniform kick), marking the LFO — or, when a mode grows, marking every growing mode
"unstable" and naming no LFO (JSON: ``stable: false``, ``lfo: null``); then the slow non-oscillatory modes and the
continuum's time scales. ``--spectrum`` adds the z_CM spectrum driven by the
fluctuating-hydrodynamics noise and the predicted LFOResult (I_LFO, V_T²). ``--plot`` draws
the mode shapes δφ(z), δT(z) (real parts) and |δu(z)|, each scaled to a maximum δφ of 1.

Both print τ_osc, τ_heat and τ_diss of the classified modes (linear_stability.mode_timescales: mechanical,
thermal, dissipative from the energy shares and the split of λ by term group), beside the steady-state
estimates and the paper's scalings, and the leading classified modes; ``lfo run`` shows the same three.
``--json`` prints the common LFO record under "lfo", the modes under "eigen" (fixed plate)
or "floquet" (moving plate), and the named times under "mode_timescales".
The scaling sweep over the paper's range is the sweep file
``sweeps/eigen_paper.toml``: ``lfo sweep sweeps/eigen_paper.toml``, then ``lfo sweep --report DIR``.
"""

from __future__ import annotations

import argparse

import numpy as np

from lfo.app.commands.common import add_model_arguments, add_scene_argument, load_scene, print_json, scene_with_model_arguments
from lfo.core.errors import UserError


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "eigen", help="the LFO of the scene's continuum: Floquet (moving plate, default) or linear modes (fixed)",
        description="The LFO of the scene's continuum model. Moving plate (the default): the Floquet mode of the "
                    "plate frame's periodic state. Fixed plate: linearise the steady state, find its eigenmodes by "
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
    parser.set_defaults(func=_run)
    return parser


def _run(args: argparse.Namespace) -> int:
    from linear_stability.modes import GUESS_FREQUENCIES, continuum_modes, predicted_result, predicted_spectrum

    if args.modes < 1:
        raise UserError(f"--modes {args.modes} is not allowed; use K >= 1")
    if args.guess is not None and any(not f > 0 for f in args.guess):
        raise UserError(f"--guess {args.guess} is not allowed; frequencies must be > 0 Hz")
    from lfo.app.continuum import scene_continuum, solution_timescales

    scene, model, cells = scene_with_model_arguments(load_scene(args.scene, args.set), args)
    if scene.continuum.plate == "moving":
        return _floquet(args, scene, model)
    sol = scene_continuum(scene, model, cells=cells, lfo=False)
    cm = continuum_modes(scene, sol.model, guesses=tuple(args.guess) if args.guess else GUESS_FREQUENCIES,
                         steady=sol.steady)
    out = cm.summary(args.modes)
    sol.modes = cm
    times = solution_timescales(sol)
    predicted = None
    if args.spectrum:
        predicted = predicted_result(cm, predicted_spectrum(cm))
        out["predicted"] = predicted.to_dict()
    if args.plot:
        _plot(cm, args.modes, args.plot)
    if args.json:
        print_json({**eigen_json(cm, scene, out, predicted), "mode_timescales": times})
    else:
        _print_table(cm, args.modes, out.get("predicted"))
        _print_times(times)
    return 0


def _floquet(args, scene, model) -> int:
    """The moving plate's Floquet LFO (lfo.app.continuum.scene_continuum)."""
    from lfo.app.continuum import describe, scene_continuum, solution_timescales

    if args.plot or args.spectrum or args.guess:
        raise UserError("--plot, --spectrum and --guess are for the fixed plate's linear modes; add --plate fixed")
    sol = scene_continuum(scene, model)
    pf = sol.plate_frame
    fl = pf.floquet
    modes = [{"frequency_hz": m.frequency, "psd_peak_frequency_hz": m.psd_peak_frequency, "decay_time_s": m.decay_time,
              "zcm_weight": m.zcm_weight, "multiplier_abs": float(abs(mu))}
             for m, mu in zip(fl.modes[:args.modes], _multipliers(fl)[:args.modes])]
    times = solution_timescales(sol)
    if args.json:
        print_json({"lfo": sol.lfo.record(sol.z_cm_mean_m),
                    "floquet": {"model": describe(scene), "lfo_multiplier_abs": float(abs(fl.lfo_multiplier)),
                                "modes": modes, "periods": pf.state.periods, "converged": pf.state.converged,
                                "notes": sol.notes},
                    "mode_timescales": times})
        return 0
    lfo = sol.lfo
    print(f"periodic state ({describe(scene)}; {'; '.join(sol.notes)}): z_CM = {1e3 * sol.z_cm_mean_m:.2f} mm (period mean)")
    print(f"Floquet LFO: f_LFO = {lfo.f_lfo_hz:.4g} Hz (PSD peak; ring-down {pf.lfo.frequency:.4g} Hz), tau = "
          f"{lfo.tau_s:.4g} s, |mu| = {abs(fl.lfo_multiplier):.4f}, tau/tau_d = {lfo.tau_over_tau_d:.4g}, "
          f"f~ = {lfo.f_tilde:.4g}")
    print(f"{'':3}{'f (Hz)':>9}{'f_peak (Hz)':>12}{'tau (s)':>10}{'|mu|':>8}{'z_CM weight (m per m/s)':>26}")
    for m, row in zip(fl.modes[:args.modes], modes):
        mark = "LFO" if m is fl.lfo else ""
        print(f"{mark:3}{row['frequency_hz']:9.4g}{row['psd_peak_frequency_hz']:12.4g}{row['decay_time_s']:10.4g}"
              f"{row['multiplier_abs']:8.4f}{row['zcm_weight']:26.3e}")
    _print_times(times)
    return 0


def _print_times(times: dict, count: int = 8) -> None:
    """The named modes' times beside the scalings, and the leading classified modes."""
    from lfo.app.routes import TIMESCALE_NOTE

    def show(value):
        return "none" if value is None else f"{value:.4g}"

    sc = times["scalings"]
    print(f"time scales of the named modes ({times['source']}; {TIMESCALE_NOTE}), s:")
    for kind in ("osc", "heat", "diss"):
        print(f"  tau_{kind:<5}{show(times[f'tau_{kind}_s']):>10}   steady-state estimate {show(sc[f'tau_{kind}_continuum']):>9}"
              f"   paper scaling {show(sc[f'tau_{kind}_paper']):>9}")
    print("  leading modes: energy shares (kinetic, compression, thermal) and Re lambda split by term group (1/s)")
    print(f"{'':3}{'Re lam':>10}{'Im lam':>10} {'character':12}{'kin':>6}{'comp':>6}{'therm':>6}"
          f"{'transport':>11}{'conduction':>11}{'plate':>11}{'dissip.':>11}")
    for m in times["modes"][:count]:
        e, r = m["energy"], m["split_real"]
        print(f"{'':3}{m['eigenvalue_real']:10.4g}{m['eigenvalue_imag']:10.4g} {m['character']:12}{e['kinetic']:6.2f}"
              f"{e['compression']:6.2f}{e['thermal']:6.2f}" + "".join(f" {r[g]:10.3g}" for g in
                                                                    ("transport", "conduction", "plate", "dissipation")))


def eigen_json(cm, scene, summary: dict, predicted=None) -> dict:
    """The JSON of the fixed plate's modes: ``stable``, the common LFO record under "lfo" (None when a
    mode grows: a growing mode is never the LFO) and the modes under "eigen"."""
    if not cm.stable:
        return {"stable": False, "lfo": None, "eigen": summary}
    if predicted is None:          # the LFO record without the noise spectrum
        from lfo.core.result import LFOResult

        predicted = LFOResult.from_langevin(cm.lfo.omega_lfo, 2 * cm.lfo.decay_rate, 0.0, scene=scene, route="linear")
        predicted.i_lfo = predicted.v_t2 = None
    return {"stable": True, "lfo": predicted.record(cm.steady.z_cm), "eigen": summary}


def _multipliers(fl):
    """|mu| of each Floquet mode: exp(Re(lambda) T), T the drive period (the modes' own exponents)."""
    return [np.exp(m.eigenvalue.real / fl.frequency) for m in fl.modes]


def _print_table(cm, count: int, predicted) -> None:
    st = cm.steady
    from lfo.analysis.density_maximum import density_maximum

    z_max = density_maximum(st.z, st.phi, st.operator.grid.widths).z
    print(f"steady state: z_CM = {1e3 * st.z_cm:.2f} mm, density maximum at {1e3 * z_max:.2f} mm, "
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
    from lfo.analysis.plotting import pyplot, save_figure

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
