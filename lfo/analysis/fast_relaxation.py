"""An upper bound on a relaxation time shorter than the response's first bin.

A step response binned at one drive period w (:mod:`lfo.analysis.step_response`) cannot resolve a relaxation
that is over within the first bin: the exp fit then ends at its lower time bound. The first bin still says
how fast the relaxation was. For y(t) = y∞ − Δ e^(−t/τ) after the step, Δ = y∞ − y_before the step's whole
change, the first bin's mean lies below the new level y∞ by the fraction

    g(w/τ) = (τ/w) (1 − e^(−w/τ))            (the mean of e^(−t/τ) over [0, w))

of Δ, and g falls monotonically from 1 (τ ≫ w) to 0 (τ ≪ w). With the measured fraction
ĝ = −(ȳ₀ − y∞)/Δ and its standard error, the one-sided upper confidence limit g_hi (Student's t over the
windows) gives τ < w / g⁻¹(g_hi). A deterministic response (the continuum's, the linear modes') has no
noise: it gets the exponential's time with the same fraction, τ₁ = w / g⁻¹(ĝ), the same quantity as the
bound's without its confidence margin.

Levels: y∞ is each window's mean over its late bins (t ≥ ``late_from``), y_before the late level of the
opposite protocol's windows (a drive-step schedule alternates step up and step down, so the level before
an up step is the late level after a down step), or given (responses written as deviations from one initial
state). The windows of both protocols are pooled: ĝ is the mean of their fractions (one τ for both steps: a
difference between them widens the error), its standard error the jackknife over the windows (leave one out,
recompute the levels, the changes and ĝ). The bound assumes the step response is the relaxation plus noise in the first bin: an oscillation
rung by the step (the LFO) that is not averaged out within the first bin biases ĝ either way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

from lfo.analysis.exp_mean import exp_mean
from lfo.analysis.pipeline import jackknife_se
from lfo.core.errors import AnalysisError


def first_bin_fraction(x: np.ndarray | float) -> np.ndarray | float:
    """g(x) = (1 − e^(−x))/x, x = w/τ: the mean of e^(−t/τ) over the first bin [0, w) (g(0) = 1), i.e.
    φ(−x) of :func:`lfo.analysis.exp_mean.exp_mean`."""
    out = exp_mean(-np.asarray(x, dtype=float))
    return float(out) if np.ndim(out) == 0 else out


def bin_width_over_time(fraction: float) -> float:
    """x = w/τ with g(x) = ``fraction`` (0 < fraction < 1): the inverse of :func:`first_bin_fraction`."""
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction {fraction!r} must lie in (0, 1)")
    hi = 2.0 / fraction + 1.0          # g(x) < 1/x, so g(hi) < fraction
    return float(optimize.brentq(lambda x: first_bin_fraction(x) - fraction, 1e-12, hi, xtol=1e-14, rtol=1e-12))


@dataclass(frozen=True)
class FastRelaxation:
    """The first bin's remaining fraction ĝ ± its standard error, the degrees of freedom, the bin width w (s),
    and the upper bound on τ (s) at ``confidence`` (None when the data allow any τ: g_hi ≥ 1); for a
    deterministic response (``dof`` 0, no error) ``tau_max`` is the time τ₁ with g(w/τ₁) = ĝ itself."""

    fraction: float
    error: float
    dof: int
    bin_width: float
    confidence: float
    tau_max: float | None

    def to_dict(self) -> dict:
        return {"first_bin_fraction": self.fraction, "error": self.error, "dof": self.dof,
                "bin_width_s": self.bin_width, "confidence": self.confidence, "tau_max_s": self.tau_max,
                "tau_max_is": "the time with this fraction" if self.dof == 0 else "a one-sided upper bound"}


def _fraction(up: np.ndarray, down: np.ndarray, late_up: np.ndarray, late_down: np.ndarray, before) -> float:
    """ĝ of the pooled windows (rows of ``up`` and ``down``, bins in columns; module docstring)."""
    level_up, level_down = up[:, late_up].mean(axis=1), down[:, late_down].mean(axis=1)      # y∞ per window
    before_up, before_down = (level_down.mean(), level_up.mean()) if before is None else before
    parts = []
    for samples, level, previous in ((up, level_up, before_up), (down, level_down, before_down)):
        change = level.mean() - previous
        if change == 0.0:
            raise AnalysisError("the step changes nothing to bound a fast relaxation by")
        parts.append(-(samples[:, 0] - level) / change)
    return float(np.concatenate(parts).mean())


def fast_relaxation(responses, late_from: float, confidence: float = 0.95, deterministic: bool = False,
                    before: tuple[float, float] | None = None) -> FastRelaxation:
    """The first-bin time of two opposite step responses ``responses`` = (up, down), each a
    :class:`lfo.analysis.step_response.Response` binned at the same width (module docstring).

    ``deterministic``: the responses have no noise (a continuum's, the linear modes'): τ₁ from ĝ itself.
    Otherwise the one-sided bound from ĝ's jackknife error over the pooled windows (>= 2 per protocol).
    ``before``: the levels before the up and the down step (default: the opposite protocol's late levels, as in
    an alternating schedule; (0, 0) for responses that are deviations from one initial state)."""
    up, down = responses
    if up.t.size < 2 or not np.allclose(up.t[:2], down.t[:2]):
        raise AnalysisError("the two step responses must share their bins")
    width = float(up.t[1] - up.t[0])
    late_up, late_down = up.t >= late_from, down.t >= late_from
    if not late_up.any() or not late_down.any():
        raise AnalysisError(f"{up.quantity}: no late bins (t >= {late_from:g} s) to bound a fast relaxation by")
    g = _fraction(up.samples, down.samples, late_up, late_down, before)
    if deterministic:
        if not 0.0 < g < 1.0:
            raise AnalysisError(f"the first bins' remaining fraction {g:.3g} lies outside (0, 1): no relaxation "
                                "from the old level fits them")
        return FastRelaxation(g, 0.0, 0, width, confidence, width / bin_width_over_time(g))
    if up.windows < 2 or down.windows < 2:
        raise AnalysisError(f"{up.quantity}: {up.windows} and {down.windows} windows; a bound on a fast relaxation "
                            "needs >= 2 per protocol")
    replicates = [_fraction(np.delete(up.samples, i, axis=0), down.samples, late_up, late_down, before)
                  for i in range(up.windows)]
    replicates += [_fraction(up.samples, np.delete(down.samples, i, axis=0), late_up, late_down, before)
                   for i in range(down.windows)]
    se = jackknife_se(replicates)
    if not se:
        raise AnalysisError("the first bins have no scatter to bound a fast relaxation by")
    dof = len(replicates) - 1
    g_hi = g + stats.t.ppf(confidence, dof) * se
    if g_hi >= 1.0:
        tau_max = None
    elif g_hi <= 0.0:
        raise AnalysisError(f"the first bins lie beyond the new levels (remaining fraction {g:.3g} ± {se:.2g}): "
                            "no relaxation from the old level fits them")
    else:
        tau_max = width / bin_width_over_time(g_hi)
    return FastRelaxation(g, se, dof, width, confidence, tau_max)
