"""The figure of ``lfo timescales --plot``: each route's raw responses with their error bands and fits.

Panels, in the quantities' own units (no normalisation by a fitted amplitude, which turns a response
that is mostly noise into noise of order one):

- the kinetic energy after a step less its fitted final level c (µJ), τ_heat;
- z_CM after a step less its fitted final level z_inf (mm), with the damped-cosine fit, τ_osc and τ_lfo;
- the fluctuation energy (kinetic less the bed's ½ M V_CM², µJ, logarithmic) after the drive stops, τ_diss;
- the temperature profile T(z)/(m g d) in the first and the last time bin after a step up.

A step down is drawn with its sign reversed (dashed), so that up and down relax from the same side. The
measured responses are bands of ± one standard error over the windows; the fits (black, over their fitted
range) are labelled with their times in the legend below each panel (the drive off's with its initial cooling
time E(0)/|E'(0)|, τ_diss), and an unresolved one (its 95 % interval includes 0, or the fit failed) says so.
The modes' step responses (sums of modes of :mod:`linear_stability.mode_response`, bin means, no band: they
are deterministic) are drawn and fitted as the measured ones; their drive off is the steady kinetic energy
plus the early-time slope (up to half the cooling time K0/|dK/dt|, its τ_diss). A step panel's time axis ends
where the slowest resolved relaxation has decayed (:data:`DECAY_TIMES` times its time), the drive-off panel at
1.5 times the end of the longest fit, within the data.
"""

from __future__ import annotations

import numpy as np

from lfo.analysis.plotting import pyplot, save_figure

PANELS = ((("step_up", "step_down"), "kinetic_energy", "kinetic energy after a step (tau_heat)", 1e6, "µJ"),
          (("step_up", "step_down"), "z_cm", "z_CM after a step (tau_osc, tau_lfo)", 1e3, "mm"),
          (("drive_off",), "fluctuation_energy", "fluctuation energy after the drive stops (tau_diss)", 1e6, "µJ"))
COLOURS = {"particles": "C0", "continuum": "C1", "modes": "C2"}
STYLES = {"step_up": "-", "step_down": "--", "drive_off": "-"}
DECAY_TIMES = 5.0
"""A panel's time axis runs to this many of its slowest fitted time (decay time, τ_lfo for z_CM)."""


def plot_responses(result: dict, path) -> None:
    """Write the figure of a :func:`lfo.app.timescales.timescales` result to ``path``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(19, 5.6))
    for ax, (protocols, quantity, title, unit, label) in zip(axes, PANELS):
        log = quantity == "fluctuation_energy"
        t_end = []
        for name, route in result.items():
            if name == "paper":
                continue
            for protocol in protocols:
                if name == "modes" and protocol == "drive_off":
                    _predicted(ax, route.predicted.get(protocol), protocol, unit)
                else:
                    t_end.append(_measured(ax, name, route, protocol, quantity, unit, log))
        ends = [t for t in t_end if t is not None]
        if ends:
            ax.set_xlim(0.0, max(ends))
        if log:
            _log_limits(ax)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("time since the switch (s)")
        ax.set_ylabel(f"{'' if log else 'deviation from the fitted final level, '}{label}")
        if log:
            ax.set_yscale("log")
        else:
            ax.axhline(0.0, color="0.6", lw=0.6)
        _legend_below(ax)
    _profiles(axes[3], result)
    fig.suptitle("drive steps (a0 x (1 +- step); step down sign-reversed, dashed) and drive stops: responses "
                 "+- one standard error, fits in black", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def _measured(ax, name, route, protocol, quantity, unit, log) -> float | None:
    """Draw a measured response and its fit; returns the time the panel should show for it (s; None: no resolved
    fit, the panel shows all the data unless another route's fit sets its axis)."""
    response = route.responses.get((protocol, quantity))
    if response is None:
        return None
    fit = route.fits.get((protocol, quantity))
    sign = -1.0 if protocol == "step_down" else 1.0
    base = 0.0 if log or fit is None else fit.params["c"]
    y, err = sign * (response.mean - base) * unit, response.err * unit
    colour = COLOURS.get(name, "k")
    what = f"{name} {protocol.replace('_', ' ')}{' (sign reversed)' if sign < 0 else ''}, " + (
        "sum of modes" if name == "modes" else f"{response.windows} windows")
    ax.fill_between(response.t, y - err, y + err, color=colour, alpha=0.25, lw=0)
    ax.plot(response.t, y, STYLES[protocol], color=colour, lw=0.9, label=what)
    if fit is None:
        ax.plot([], [], " ", label="   fit: none, unresolved (see the notes)")
        return None
    curve = sign * (fit.curve - base) * unit
    ax.plot(fit.t_fit, curve, STYLES[protocol], color="k", lw=1.3,
            label="   fit: " + _fit_label(fit, log) + (" (± the fit's misfit, no noise)" if name == "modes" else ""))
    if fit.interval("tau", 0.95)[0] <= 0:           # an unresolved time does not set the axis
        return None
    shown = 1.5 * float(fit.t_fit[-1]) if log else DECAY_TIMES * fit.params["tau"]   # drive off: the fit stops early
    return min(float(response.t[-1]), shown)


def _fit_label(fit, cooling: bool = False) -> str:
    """The fitted times (ms) ± standard errors, "unresolved" where the 95 % interval includes 0; a cooling fit
    (drive off) with its initial cooling time E(0)/|E'(0)| (tau_diss)."""
    names = {"exp": ("tau", "initial_time") if cooling else ("tau",), "dcos": ("tau_osc", "tau")}[fit.model]
    text = {"tau": "tau", "tau_osc": "tau_osc = 1/omega", "initial_time": "tau_diss = E(0)/|E'(0)|"}
    if fit.model == "dcos":
        text["tau"] = "tau_lfo"
    parts = []
    for key in names:
        value, err = 1e3 * fit.params[key], 1e3 * fit.errors[key]
        flag = "" if fit.interval(key, 0.95)[0] > 0 else " UNRESOLVED"
        parts.append(f"{text[key]} = {value:.3g} ± {err:.2g} ms{flag}")
    return ", ".join(parts)


def _predicted(ax, response, protocol, unit) -> None:
    """The modes' drive off (their predicted response): the steady energy K0 plus the early-time slope dK/dt, up to
    half the cooling time K0/|dK/dt| (tau_diss)."""
    if not response or "kinetic_energy_steady_j" not in response:
        return
    t = np.linspace(0.0, 0.5 * response["cooling_time_s"], 50)      # a line: drawn at any resolution
    y = response["kinetic_energy_steady_j"] + response["kinetic_energy_rate_w"] * t
    ax.plot(t, y * unit, STYLES[protocol], color=COLOURS["modes"], lw=2.0, zorder=5,
            label=f"modes {protocol.replace('_', ' ')} (early-time slope; tau_diss = K0/|dK/dt| = "
                  f"{1e3 * response['cooling_time_s']:.3g} ms)")


def _log_limits(ax) -> None:
    """y limits of a logarithmic panel from the positive values of its lines within the time axis."""
    lo, hi = ax.get_xlim()
    values = np.concatenate([line.get_ydata()[(line.get_xdata() >= lo) & (line.get_xdata() <= hi)]
                             for line in ax.get_lines() if len(line.get_xdata())] or [np.array([])])
    values = values[np.isfinite(values) & (values > 0)]
    if values.size:
        ax.set_ylim(0.5 * values.min(), 2.0 * values.max())


def _legend_below(ax) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=1, frameon=False)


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
    _legend_below(ax)
