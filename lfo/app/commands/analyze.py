"""``lfo analyze FILE... [--json] [--plot OUT.png] [--fs HZ] [--f0 HZ] [--column C] [--scene TOML]
[--transient S]``.

The LFO analysis of the paper's section III (lfo.analysis.pipeline) on z_CM(t) from run files or
from an experiment's text/CSV/NPY export (heights in m); several files are several
acquisitions of one experiment; the first run.transient seconds of a run file are cut.
Prints f_LFO, tau, I_LFO, V_T^2 with standard errors and,
with a scene (from the run files or --scene), the paper's dimensionless groups.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfo.app.commands.common import print_json
from lfo.core.scene import Scene

if TYPE_CHECKING:
    from lfo.core.result import LFOResult


def register(subparsers) -> None:
    parser = subparsers.add_parser("analyze", help="measure the LFO of z_CM(t) (paper section III)",
                                   description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("files", nargs="+", metavar="FILE",
                        help="run files (.h5) or text/CSV/NPY columns of z_CM in m; one per acquisition")
    parser.add_argument("--json", action="store_true", help="print the full LFOResult record as JSON")
    parser.add_argument("--plot", metavar="OUT.png", help="write the PSD / z_CM / xi(t0) figure")
    parser.add_argument("--fs", type=float, metavar="HZ", help="sample rate of text/CSV/NPY files (Hz)")
    parser.add_argument("--f0", type=float, metavar="HZ", help="drive frequency (Hz), if no scene gives it")
    parser.add_argument("--column", metavar="C", help="column of z_CM: index from 0 or header name")
    parser.add_argument("--scene", metavar="TOML", help="scene of text files, for the dimensionless groups")
    parser.add_argument("--transient", type=float, metavar="S",
                        help="seconds cut from the start of run files (default: the scene's run.transient)")
    parser.set_defaults(func=run)


def run(args) -> int:
    from lfo.analysis.pipeline import analyze_with_curves  # scipy loads only when a job runs
    from lfo.analysis.signal_io import read_acquisitions

    data = read_acquisitions(args.files, fs=args.fs, f0=args.f0, column=args.column, transient=args.transient)
    scene = Scene.from_toml(args.scene) if args.scene else data.scene
    result, curves = analyze_with_curves(data.signals, data.fs, data.f0, scene=scene,
                                         acquisitions=data.names, route=data.route)
    if args.plot:
        from lfo.analysis.plot import plot_analysis  # matplotlib only when asked for

        plot_analysis(result, curves, args.plot)
    if args.json:   # the full record, and the common LFO record of every route's --json under "lfo"
        import numpy as np

        z_mean = float(np.mean(np.concatenate(data.signals)))
        print_json({**result.to_dict(), "lfo": result.record(z_mean)})
    else:
        print(format_result(result))
    return 0


def format_result(r: LFOResult) -> str:
    """The result as a few aligned lines of text."""
    from lfo.core.result import format_value

    head = (f"LFO analysis of {r.n_acquisitions} acquisition(s): {r.duration_s:.4g} s at {r.fs_hz:g} Hz, "
            f"f0 = {r.f0_hz:g} Hz, {r.n_blocks} blocks for the standard errors")
    if not r.peak_found:
        lines = [head, f"  {r.reason}"]
        if r.f_lfo_argmax_hz is not None:
            lines.append(f"  (the raw maximum of the masked PSD is at {r.f_lfo_argmax_hz:.4g} Hz)")
        return "\n".join(lines + [f"  note: {n}" for n in r.notes])
    rows = [
        ("f_LFO", format_value(r.f_lfo_hz, r.f_lfo_err_hz, "Hz"), f"PSD maximum (raw arg-max {r.f_lfo_argmax_hz:.4g} Hz)"),
        ("omega_LFO", format_value(r.omega_lfo, r.omega_lfo_err, "rad/s"), "Langevin oscillator frequency"),
        ("eta", format_value(r.eta, r.eta_err, "1/s"), "Langevin damping"),
        ("tau", format_value(r.tau_s, r.tau_err_s, "s"), f"envelope of xi(t0), low-pass at {r.f_c_hz:.4g} Hz"),
        ("2/eta", format_value(r.tau_spectral_s, r.tau_spectral_err_s, "s"), "from the spectrum fit"),
        ("I_LFO", format_value(r.i_lfo, r.i_lfo_err, "m^2 s"), "max of the paper's S(omega), two-sided per rad/s"),
        ("V_T^2", format_value(r.v_t2, r.v_t2_err, "m^2/s^2"), "exact Langevin relation"),
    ]
    if r.B is not None:
        rows += [("B", format_value(r.B), "a0 f0 F / sqrt(g L)"),
                 ("f~", format_value(r.f_tilde, r.f_tilde_err, ""), "f_LFO a0 f0 / g"),
                 ("tau/tau_d", format_value(r.tau_over_tau_d, r.tau_over_tau_d_err, ""), "tau_d = a0 f0 / (g F)"),
                 ("I~", format_value(r.i_lfo_tilde, r.i_lfo_tilde_err, ""), "I_LFO g^3 F^2 L^2 / ((a0 f0)^5 d^2)"),
                 ("V_T^2 N/(a0f0)^2", format_value(r.v_t2_tilde, r.v_t2_tilde_err, ""), "")]
    lines = [head] + [f"  {name:<17} = {value:<30} {text}" for name, value, text in rows]
    fit = r.fit
    lines.append(f"  fit: {fit['n_bins']} bins in {fit['window_hz'][0]:.3g}–{fit['window_hz'][1]:.3g} Hz, "
                 f"chi2_red = {fit['chi2_reduced']:.3g}; masked: "
                 f"{sum(m['kind'] == 'line' for m in r.masked)} drive lines, "
                 f"{sum(m['kind'] == 'sideband' for m in r.masked)} sidebands")
    return "\n".join(lines + [f"  note: {n}" for n in r.notes])
