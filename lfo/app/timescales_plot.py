"""The figure of ``lfo timescales --plot``: each route's responses, normalised by their fits, with the fits.

A measured response y(t) fitted by c + a exp(−t/τ) is drawn as (y − c)/a with its standard error
band, the fit as exp(−t/τ) over the fitted range: every route and protocol then starts at 1 and
relaxes to 0, and the time scales are compared at a glance. A predicted response of the modes (no fit)
is normalised by its first and last values. Panels: kinetic energy after a step (τ_heat), z_CM after a
step (τ_osc), fluctuation energy (kinetic less the bed's ½ M V_CM²) after the drive stops (τ_diss, logarithmic), and the temperature profile
T(z)/(m g d) in the first and the last time bin after a step up.
"""

from __future__ import annotations

import numpy as np

from lfo.analysis.plotting import pyplot, save_figure

PANELS = ((("step_up", "step_down"), "kinetic_energy", "kinetic energy after a step (tau_heat)", False),
          (("step_up", "step_down"), "z_cm", "z_CM after a step (tau_osc)", False),
          (("drive_off",), "fluctuation_energy", "fluctuation energy after the drive stops (tau_diss)", True))
COLOURS = {"particles": "C0", "continuum": "C1", "modes": "C2"}


def plot_responses(result: dict, path) -> None:
    """Write the figure of a :func:`lfo.app.timescales.timescales` result to ``path``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.2))
    _profiles(axes[3], result)
    for ax, (protocols, quantity, title, log) in zip(axes, PANELS):
        for name, route in result.items():
            if name == "paper":
                continue
            colour = COLOURS.get(name, "k")
            for protocol, style in zip(protocols, ("-", "--")):
                if name == "modes":
                    _predicted(ax, route.predicted.get(protocol), quantity, colour, style, f"{name} {protocol}")
                    continue
                response, fit = route.responses.get((protocol, quantity)), route.fits.get((protocol, quantity))
                if response is None or fit is None:
                    continue
                c, a, tau = fit.params["c"], fit.params["a"], fit.params["tau"]
                y, err = (response.mean - c) / a, np.abs(response.err / a)
                ax.fill_between(response.t, y - err, y + err, color=colour, alpha=0.2, lw=0)
                ax.plot(response.t, y, style, color=colour, lw=0.8,
                        label=f"{name} {protocol} ({response.windows} windows)")
                ax.plot(fit.t_fit, np.exp(-fit.t_fit / tau), ":", color="k", lw=1.2)
                ax.annotate(f"{1e3 * tau:.3g} ms", (tau, np.exp(-1.0)), color=colour, fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("time since the switch (s)")
        ax.set_ylabel("normalised response")
        if log:
            ax.set_yscale("log")
            ax.set_ylim(1e-2, 2.0)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle("drive steps and drive stops: responses normalised by their fits c + a exp(-t/tau) (dotted)",
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def _predicted(ax, response, quantity, colour, style, label) -> None:
    """A mode prediction {quantity: array, "t": times} normalised by its first and last values."""
    if not response or quantity not in response:
        return
    y = np.asarray(response[quantity], dtype=float)
    t = np.asarray(response.get("t", np.arange(y.size)), dtype=float)
    span = y[0] - y[-1]
    if span != 0.0:
        ax.plot(t, (y - y[-1]) / span, style, color=colour, lw=1.2, label=label + " (modes)")


def _profiles(ax, result: dict) -> None:
    """T(z)/(m g d) in the first (solid) and last (dashed) time bin after a step up, for each measured route."""
    for name, route in result.items():
        profile = getattr(route, "profiles", {}).get("step_up") if name != "paper" else None
        if profile is None:
            continue
        scale = 1.0 / result["paper"]["mgd_J"]
        colour = COLOURS.get(name, "k")
        for row, style, when in ((0, "-", "first"), (-1, "--", "last")):
            ax.plot(profile.mean[row] * scale, 1e3 * profile.z, style, color=colour, lw=1,
                    label=f"{name}, {when} {2 * profile.t[0]:.2g} s bin")
    ax.set_xscale("log")
    ax.set_xlabel("T / (m g d)")
    ax.set_ylabel("z (mm)")
    ax.set_title("temperature profile after a step up", fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
