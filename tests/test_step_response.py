"""The step-response fits: coverage of their intervals on synthetic responses of known times, and Haff's
cooling time of a homogeneous gas in a periodic box (the particle engine, no plate) recovered by the
drive-off fit.

Synthetic responses: y(t) = c + a exp(−t/τ) (or a damped cosine c + a e^(−t/τ) cos(ωt + φ)) plus noise correlated from bin to bin (an AR(1)
process, as the column's slow fluctuations are), independent between windows. Over 100 seeds the
95 % intervals must cover τ in about 95 of them (binomial: ≥ 90 is 2.3 standard deviations below),
the 99 % intervals in ≥ 95, and the 68 % intervals in no more than 82 (errors not overstated).
"""

import math

import numpy as np
import pytest

from lfo.analysis.step_response import average, fit_response, windows
from lfo.core.errors import AnalysisError

F0 = 55.7


def synthetic_windows(rng, n_windows, model, noise=0.05, rho=0.8, bins=60):
    """(windows, bins) of the response ``model`` (a function of t, s) plus AR(1) noise of std ``noise``."""
    t = (np.arange(bins) + 0.5) / F0
    out = np.empty((n_windows, bins))
    for w in range(n_windows):
        e = np.empty(bins)
        x = rng.standard_normal()
        for j in range(bins):
            x = rho * x + math.sqrt(1 - rho**2) * rng.standard_normal()
            e[j] = x
        out[w] = model(t) + noise * e
    return out


def coverage(model_name, truths, make, n_windows=8, seeds=100):
    """{parameter: {confidence: number of seeds whose interval covers its true value}} for truths {parameter: value}."""
    hits = {key: {0.6827: 0, 0.95: 0, 0.99: 0} for key in truths}
    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        fit = fit_response(average("step_up", "y", [make(rng, n_windows)], 1 / F0), model_name)
        for key, truth in truths.items():
            for level in hits[key]:
                lo, hi = fit.interval(key, level)
                hits[key][level] += lo <= truth <= hi
    return hits


def test_exponential_fit_intervals_cover_the_true_time():
    tau = 0.25
    hits = coverage("exp", {"tau": tau}, lambda rng, n: synthetic_windows(rng, n, lambda t: 1.0 - 0.3 * np.exp(-t / tau)))["tau"]
    assert hits[0.99] >= 95 and hits[0.95] >= 90 and hits[0.6827] <= 82, hits


def test_two_exponential_fit_recovers_both_times():
    """A fast and a slow time (τ₁ = 0.03 s, τ₂ = 0.3 s), windows with little noise: both within 3 errors."""
    rng = np.random.default_rng(7)
    model = lambda t: 2.0 + 1.0 * np.exp(-t / 0.03) - 0.5 * np.exp(-t / 0.3)     # noqa: E731
    fit = fit_response(average("step_up", "y", [synthetic_windows(rng, 12, model, noise=0.005, bins=90)], 1 / F0),
                       "exp2")
    assert abs(fit.params["tau1"] - 0.03) < 3 * fit.errors["tau1"] + 1e-12
    assert abs(fit.params["tau2"] - 0.3) < 3 * fit.errors["tau2"]
    assert fit.errors["tau2"] < 0.1 * 0.3


def test_damped_cosine_fit_intervals_cover_the_true_decay_time_and_tau_osc():
    """The centre of mass after a step: z_inf − a e^(−t/τ) cos(ωt + φ) with the default scene's LFO eigenvalue
    −1/τ + iω = −17.4 + 60.1i 1/s (docs/physics.md §5.6), in bins of one drive period (3.3 bins per radian of
    decay, 5.8 per period). Both τ and τ_osc = 1/ω are covered at the levels of the exponential's test."""
    tau, omega = 1 / 17.4, 60.1
    hits = coverage("dcos", {"tau": tau, "tau_osc": 1 / omega}, lambda rng, n: synthetic_windows(
        rng, n, lambda t: 1.0 - 0.3 * np.exp(-t / tau) * np.cos(omega * t + 0.4)))
    for key in hits:
        assert hits[key][0.99] >= 95 and hits[key][0.95] >= 90 and hits[key][0.6827] <= 82, hits


def test_haff_fit_intervals_cover_the_true_cooling_time():
    t0 = 0.05
    hits = coverage("haff", {"t0": t0}, lambda rng, n: np.exp(synthetic_windows(rng, n, lambda t: -2 * np.log1p(t / t0),
                                                                                  noise=0.02)))["t0"]
    assert hits[0.99] >= 95 and hits[0.95] >= 90 and hits[0.6827] <= 82, hits


def test_floor_stops_the_cooling_fit_before_the_bed_comes_to_rest():
    """Exponential cooling to 0, then a floor of junk (a bed at rest): the fit stops at 5 % of the first bin."""
    rng = np.random.default_rng(3)
    t = (np.arange(80) + 0.5) / F0
    clean = np.where(t < 0.4, np.exp(-t / 0.05), 0.0)
    samples = clean + 1e-3 * rng.standard_normal((6, t.size)) + np.where(t >= 0.4, 0.3, 0.0)
    fit = fit_response(average("drive_off", "kinetic_energy", [samples], 1 / F0), "exp", floor=0.05)
    assert fit.t_fit[-1] < 0.05 * math.log(1 / 0.05) + 1 / F0
    assert abs(fit.params["tau"] - 0.05) < 3 * fit.errors["tau"]


def test_windows_are_bin_means_from_each_start():
    fs = 10.0
    y = np.arange(100) / fs
    np.testing.assert_allclose(windows(y, fs, [0.0, 5.0], 5.0, 1.0), [[0.45, 1.45, 2.45, 3.45, 4.45],
                                                                     [5.45, 6.45, 7.45, 8.45, 9.45]])
    assert windows(y, fs, [0.0, 9.5], 5.0, 1.0).shape == (1, 5)       # the second runs past the samples
    with pytest.raises(AnalysisError, match="no complete"):
        average("step_up", "z_cm", [windows(y, fs, [9.5], 5.0, 1.0)], 1.0)


def test_too_few_bins_is_one_clear_error():
    r = average("step_up", "z_cm", [np.ones((3, 4))], 0.1)
    with pytest.raises(AnalysisError, match="4 bins in the fit range; the exp fit needs >= 6"):
        fit_response(r, "exp")


def test_haff_cooling_time_of_a_periodic_box_recovered_by_the_drive_off_fit():
    """The engine's homogeneous cooling (tests/test_haff.py: N = 1000, φ = 0.1, e = 0.93, one decade,
    four seeds, each a drive-off window from t = 0) fitted with Haff's law: Haff's t0 with the Enskog
    collision rate and the Sonine correction of the cooling rate, (1 + 3 a2/16), lies in the fit's 95 %
    interval (measured: the fit is ≈ 1.4 % above it with an error of ≈ 0.7 %)."""
    from test_haff import DIAMETER, E, PHI, THERMAL_SPEED, cool, haff_time, sonine_a2

    t0 = haff_time(PHI, E, DIAMETER, THERMAL_SPEED) / (1 + 3 * sonine_a2(E) / 16)
    t_end = t0 * (10 ** 0.5 - 1)
    runs = [cool(1000, seed, t_end, n_samples=101) for seed in (1, 2, 3, 4)]
    t = runs[0][0]
    samples = np.array([r[1] for r in runs])
    response = average("drive_off", "temperature", [samples], t[1] - t[0])
    response.t = t                                         # samples, not bin centres: a box has no drive period
    fit = fit_response(response, "haff")
    lo, hi = fit.interval("t0", 0.95)
    assert lo <= t0 <= hi, (fit.params, fit.errors, t0)
    assert fit.errors["t0"] < 0.02 * t0
