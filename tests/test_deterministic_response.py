"""A deterministic one-window Response (lfo.analysis.step_response.average(..., deterministic=True)) and the modes
route of lfo timescales built through it.

- the response of one noise-free window is that window bit for bit, with zero standard errors (a single window of
  a noisy route has no error estimate: NaN), on the bins (j + 1/2) w;
- the modes route's responses (lfo.app.timescales._predicted_times) hold the predicted bin means bit for bit, and
  its fits and times are those of the same predictions written as a Response by hand (mean = the prediction,
  errors 0, the one window), on a stand-in prediction: the exact bin means of a relaxation and of a damped
  cosine (no continuum solved).
"""

import numpy as np
import pytest

from lfo.analysis.exp_mean import exp_mean
from lfo.analysis.step_response import Response, average
from lfo.core.scene import Scene


def test_one_deterministic_window_is_the_response_with_zero_errors():
    width = 1.0 / 55.7
    window = np.random.default_rng(5).standard_normal(40) * 1e-3
    r = average("step_up", "z_cm", [window[None, :]], width, deterministic=True)
    assert np.array_equal(r.mean, window) and r.mean.dtype == np.float64
    assert np.array_equal(r.err, np.zeros(40))
    assert np.array_equal(r.t, (np.arange(40) + 0.5) * width) and r.windows == 1
    noisy = average("step_up", "z_cm", [window[None, :]], width)
    assert np.array_equal(noisy.mean, window) and np.all(np.isnan(noisy.err))
    with pytest.raises(ValueError, match="one window, not 2"):
        average("step_up", "z_cm", [np.vstack([window, window])], width, deterministic=True)


TAU_K, TAU_Z, OMEGA = 0.05, 0.045, 1.0 / 0.0234      # s, s, rad/s


def stand_in_prediction(scene, kind, t, step, basis, bin_width):
    """Exact bin means over [t − w/2, t + w/2] of K = ΔK (1 − e^{−t/τ_K}) and z = Δz (1 − Re e^{λ t}),
    λ = −1/τ_z + iω; drive_off: a cooling time of 4.7 ms."""
    if kind == "drive_off":
        return {"t": t, "kinetic_energy": -2e-4 * t, "cooling_time_s": 4.7e-3, "unresolved_share": 0.0}
    sign = 1.0 if kind == "step_up" else -1.0
    lam_k, lam_z = -1.0 / TAU_K, complex(-1.0 / TAU_Z, OMEGA)
    mean_k = np.exp(lam_k * (t - bin_width / 2)) * exp_mean(lam_k * bin_width)
    mean_z = (np.exp(lam_z * (t - bin_width / 2)) * exp_mean(lam_z * bin_width)).real
    return {"t": t, "kinetic_energy": sign * 1e-6 * (1 - mean_k), "z_cm": sign * 2e-4 * (1 - mean_z),
            "unresolved_share": 0.0, "skipped_shifts": []}


def test_the_modes_route_builds_its_responses_through_average_bit_for_bit(monkeypatch):
    import linear_stability.mode_response as mode_response
    from lfo.app import timescales
    from lfo.app.timescales import Protocol, measure

    monkeypatch.setattr(mode_response, "predicted_response", stand_in_prediction)
    scene = Scene.default()
    out = timescales._predicted_times(scene, Protocol(), basis=None)
    by_hand = {}
    for kind in ("step_up", "step_down"):
        t = np.asarray(out.predicted[kind]["t"])
        for quantity in ("kinetic_energy", "z_cm"):
            values = np.asarray(out.predicted[kind][quantity], dtype=float)
            r = out.responses[(kind, quantity)]
            assert np.array_equal(r.t, t) and np.array_equal(r.mean, values)
            assert np.array_equal(r.err, np.zeros_like(values)) and np.array_equal(r.samples, values[None, :])
            by_hand[(kind, quantity)] = Response(kind, quantity, t, values, np.zeros_like(values), values[None, :])
    reference = measure(by_hand, "modes", deterministic=True, before=(0.0, 0.0))
    for key, fit in reference.fits.items():
        assert out.fits[key].params == fit.params and out.fits[key].errors == fit.errors
    for scale in ("tau_osc", "tau_heat", "tau_lfo"):
        assert out.times[scale] == reference.times[scale]
    assert out.first_bin["tau_heat"].tau_max == reference.first_bin["tau_heat"].tau_max
    # the stand-in's times come back (the fits on exact bin means): a check that the comparison compares fits
    assert out.times["tau_osc"] == pytest.approx(1.0 / OMEGA, rel=1e-6)
    assert out.times["tau_lfo"] == pytest.approx(TAU_Z, rel=1e-6)
    assert out.times["tau_heat"] == pytest.approx(TAU_K, rel=1e-3)
    assert out.times["tau_diss"] == 4.7e-3
