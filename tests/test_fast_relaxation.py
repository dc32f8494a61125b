"""The first-bin bound on a relaxation faster than the bins (lfo.analysis.fast_relaxation)."""

import math

import numpy as np
import pytest
from scipy import integrate

from lfo.analysis.fast_relaxation import bin_width_over_time, fast_relaxation, first_bin_fraction
from lfo.analysis.step_response import average
from lfo.core.errors import AnalysisError

WIDTH = 1.0 / 55.7      # s, one drive period of the default scene
BINS = 55               # a 1 s hold
WINDOWS = 16


@pytest.mark.parametrize("x", [1e-9, 1e-3, 0.3, 1.0, 4.0, 30.0])
def test_the_fraction_is_the_mean_of_the_exponential_over_the_first_bin(x):
    tau = WIDTH / x
    mean = integrate.quad(lambda t: math.exp(-t / tau), 0.0, WIDTH, epsabs=0, epsrel=1e-12)[0] / WIDTH
    assert first_bin_fraction(x) == pytest.approx(mean, rel=1e-9)
    if x > 1e-6:
        assert bin_width_over_time(first_bin_fraction(x)) == pytest.approx(x, rel=1e-8)


def _responses(tau, noise, rng, low=50.0, high=57.0):
    """Alternating steps up (low → high) and down, each window's bins the exact bin means of the relaxation
    plus Gaussian noise of sd ``noise`` per bin."""
    j = np.arange(BINS)
    shape = np.exp(-j * WIDTH / tau) * first_bin_fraction(WIDTH / tau)     # mean of e^(-t/tau) over bin j
    up = high - (high - low) * shape + noise * rng.standard_normal((WINDOWS, BINS))
    down = low + (high - low) * shape + noise * rng.standard_normal((WINDOWS, BINS))
    return average("step_up", "kinetic_energy", [up], WIDTH), average("step_down", "kinetic_energy", [down], WIDTH)


@pytest.mark.parametrize("tau", [0.002, 0.005, 0.04])
def test_the_bound_covers_the_true_time_at_its_confidence(tau):
    """Over 400 synthetic experiments the 95 % upper bound is at or above the true τ in ≥ 92.5 % of them
    (binomial sd 1.1 %), for a relaxation within the first bin and for one slower than a bin."""
    rng = np.random.default_rng(7)
    covered, bounds = 0, []
    for _ in range(400):
        fr = fast_relaxation(_responses(tau, 1.5, rng), late_from=0.3)
        covered += fr.tau_max is None or fr.tau_max >= tau
        bounds.append(np.inf if fr.tau_max is None else fr.tau_max)
    assert covered / 400 >= 0.925
    if tau < WIDTH:
        assert np.median(bounds) < WIDTH      # informative: tighter than "within one bin"


def test_without_noise_the_fraction_is_exact():
    rng = np.random.default_rng(1)
    up, down = _responses(0.005, 1e-9, rng)
    fr = fast_relaxation((up, down), late_from=0.3)
    assert fr.fraction == pytest.approx(first_bin_fraction(WIDTH / 0.005), rel=1e-6)
    assert fr.tau_max == pytest.approx(0.005, rel=1e-3)


def test_a_step_that_changes_nothing_is_refused():
    rng = np.random.default_rng(2)
    up, down = _responses(0.005, 1.0, rng, low=50.0, high=50.0)
    up.samples[:] = down.samples[:] = 50.0
    with pytest.raises(AnalysisError, match="changes nothing"):
        fast_relaxation((up, down), late_from=0.3)


def test_the_timescales_route_bounds_an_unresolved_tau_heat():
    """measure(): a kinetic-energy step relaxing within the first drive period leaves the exp fit unresolved;
    the route's first-bin bound is at or above the true τ and below one bin."""
    from lfo.app.timescales import measure

    up, down = _responses(0.002, 1.5, np.random.default_rng(3))
    out = measure({("step_up", "kinetic_energy"): up, ("step_down", "kinetic_energy"): down}, "particles")
    assert not out.resolved.get("tau_heat", False)
    bound = out.first_bin["tau_heat"].tau_max
    assert 0.002 <= bound < WIDTH
    assert out.to_dict()["first_bin"]["tau_heat"]["tau_max_s"] == bound


@pytest.mark.parametrize("tau", [0.001, 0.005, 0.03])
def test_a_deterministic_response_gets_the_time_of_its_first_bin(tau):
    """One window per protocol and no noise (a continuum or the modes): τ₁ = w / g⁻¹(ĝ) is the true τ."""
    up, down = _responses(tau, 0.0, np.random.default_rng(0))
    one = [average(r.protocol, r.quantity, [r.samples[:1]], WIDTH) for r in (up, down)]
    fr = fast_relaxation(one, late_from=0.3, deterministic=True)
    assert fr.dof == 0 and fr.error == 0.0
    assert fr.tau_max == pytest.approx(tau, rel=1e-4)       # the late level still holds e^(-0.3 s/τ) <= 5e-5
    with pytest.raises(AnalysisError, match=">= 2 per protocol"):
        fast_relaxation(one, late_from=0.3)                 # one noisy window has no error to bound by


def test_steps_from_one_initial_state_take_their_own_levels_before():
    """The modes' step up and step down are both deviations from one steady state (a0 → a0(1 ± s)), not an
    alternating schedule: with before = (0, 0) the time comes back; taking the opposite protocol's late level as
    the level before would double the change and halve ĝ."""
    tau, change = 0.002, 27.7
    j = np.arange(BINS)
    relaxed = 1.0 - np.exp(-j * WIDTH / tau) * first_bin_fraction(WIDTH / tau)
    up, down = (average(p, "kinetic_energy", [sign * change * relaxed[None, :]], WIDTH)
                for p, sign in (("step_up", 1.0), ("step_down", -1.0)))
    fr = fast_relaxation((up, down), late_from=0.3, deterministic=True, before=(0.0, 0.0))
    assert fr.tau_max == pytest.approx(tau, rel=1e-9)
    halved = fast_relaxation((up, down), late_from=0.3, deterministic=True)
    assert halved.fraction == pytest.approx(fr.fraction / 2, rel=1e-9)
