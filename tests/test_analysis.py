"""The LFO analysis pipeline against signals whose LFO is known exactly.

The test signal: the Langevin oscillator sampled exactly (lfo.core.langevin), with
omega_lfo = 2 pi 10 Hz and tau = 2/eta = 0.1 s, plus a drive at f0 = 55.7 Hz with two
harmonics and white measurement noise; 5 acquisitions of 120 s at 500 Hz. The true values
of what the pipeline reports follow from the exact Langevin relations, written out here:
the PSD maximum sqrt(omega^2 - eta^2/2) / 2 pi and I_LFO = 2 V_T^2 / [eta (omega^2 - eta^2/4)].
"""

import json
import math

import numpy as np
import pytest
from scipy.signal import welch

from lfo.core import langevin
from lfo.analysis import spectrum, synthetic
from lfo.analysis.pipeline import analyze, block_layout, jackknife_se
from lfo.core.errors import AnalysisError
from lfo.core.result import LFOResult
from lfo.core.scene import Scene

FS, F0 = 500.0, 55.7
OMEGA, TAU, V_T2 = 2 * math.pi * 10.0, 0.1, 4e-3
ETA = 2 / TAU
TRUE = {
    "f_lfo_hz": math.sqrt(OMEGA**2 - ETA**2 / 2) / (2 * math.pi),
    "tau_s": TAU,
    "v_t2": V_T2,
    "i_lfo": 2 * V_T2 / (ETA * (OMEGA**2 - ETA**2 / 4)),
}
ERR = {"f_lfo_hz": "f_lfo_err_hz", "tau_s": "tau_err_s", "v_t2": "v_t2_err", "i_lfo": "i_lfo_err"}
TOLERANCE = {"f_lfo_hz": 0.02, "tau_s": 0.10, "v_t2": 0.15, "i_lfo": 0.15}


def acquisitions(seed, n_acq=5, duration=120.0, **kw):
    rng = np.random.default_rng(seed)
    return [synthetic.z_cm(int(duration * FS), FS, OMEGA, ETA, V_T2, rng, f0=F0, **kw) for _ in range(n_acq)]


@pytest.fixture(scope="module")
def standard():
    return analyze(acquisitions(2024), FS, f0=F0)


def test_recovers_the_known_lfo(standard):
    r = standard
    assert r.peak_found and r.reason is None
    for key, tol in TOLERANCE.items():
        assert getattr(r, key) == pytest.approx(TRUE[key], rel=tol), key
    # the oscillator frequency and damping, and tau from the spectrum
    assert r.omega_lfo == pytest.approx(OMEGA, rel=0.02)
    assert r.eta == pytest.approx(ETA, rel=0.10)
    assert r.tau_spectral_s == pytest.approx(TAU, rel=0.10)
    # the paper's convention: I_LFO is half the one-sided per-Hz PSD at the peak
    assert r.psd_peak_m2_per_hz == pytest.approx(2 * r.i_lfo, rel=1e-12)
    assert r.v_t2 == pytest.approx(langevin.v_t2_from_intensity(r.i_lfo, r.omega_lfo, r.eta), rel=1e-9)
    assert r.f_c_hz == pytest.approx(r.f_lfo_hz + (F0 - r.f_lfo_hz) / 2)
    assert r.n_acquisitions == 5 and r.n_blocks == 20 and r.duration_s == pytest.approx(600.0)
    # the drive lines and the sidebands of the unaliased harmonics are masked and reported
    lines = sorted(m["center_hz"] for m in r.masked if m["kind"] == "line")
    assert lines[:3] == pytest.approx([F0, 2 * F0, 3 * F0])
    assert any(m["kind"] == "sideband" and m["center_hz"] == pytest.approx(F0 - r.f_lfo_hz, abs=0.2) for m in r.masked)
    # the fit residuals are at the level of Welch estimation noise
    assert 0.7 < r.fit["chi2_reduced"] < 1.5


def _coverage(seeds):
    inside = {k: 0 for k in TRUE}
    for seed in seeds:
        r = analyze(acquisitions(seed), FS, f0=F0)
        assert r.peak_found, seed
        for key, tol in TOLERANCE.items():
            value, err = getattr(r, key), getattr(r, ERR[key])
            assert abs(value / TRUE[key] - 1) < tol, (seed, key, value)
            inside[key] += abs(value - TRUE[key]) <= 2 * err
    return {k: v / len(seeds) for k, v in inside.items()}


def test_error_bars_cover_the_truth_10_seeds():
    coverage = _coverage(range(10))
    assert all(c >= 0.9 for c in coverage.values()), coverage


@pytest.mark.slow
def test_error_bars_cover_the_truth_50_seeds():
    coverage = _coverage(range(100, 150))
    assert all(c >= 0.9 for c in coverage.values()), coverage


def test_welch_normalisation_matches_scipy_and_the_langevin_density():
    rng = np.random.default_rng(3)
    x, _ = langevin.sample(200_000, 1 / FS, OMEGA, ETA, V_T2, rng)
    nperseg = 2048
    sums, count = spectrum.segment_sums(x, FS, nperseg)
    f_ref, p_ref = welch(x, FS, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant")
    np.testing.assert_allclose(sums / count, p_ref, rtol=1e-10)
    np.testing.assert_allclose(spectrum.frequencies(FS, nperseg), f_ref)
    # against the exact one-sided density, away from DC, within Welch estimation noise
    sel = (f_ref > 2) & (f_ref < 40)
    ratio = p_ref[sel] / langevin.psd_one_sided_per_hz(f_ref[sel], OMEGA, ETA, V_T2)
    assert np.mean(np.log(ratio)) == pytest.approx(spectrum.log_bias(spectrum.welch_dof(count, nperseg)), abs=0.03)
    # Parseval: the PSD integrates to the variance
    assert np.sum(p_ref) * f_ref[1] == pytest.approx(np.var(x), rel=0.01)


def test_welch_dof_for_independent_segments_is_two_per_segment():
    # with no overlap the Percival–Walden formula must give 2K; at 50% Hann overlap a bit less
    assert spectrum.welch_dof(1, 256) == 2.0
    nu = spectrum.welch_dof(100, 256)
    assert 1.85 * 100 < nu < 1.95 * 100   # 2K / (1 + 2 c1^2 (1 - 1/K)), c1 = 1/6 for Hann


def test_aliased_harmonic_is_masked_only_when_visible():
    f = spectrum.frequencies(FS, 4096)
    flat = np.ones_like(f)
    folded = spectrum.fold(9 * F0, FS)           # 501.3 Hz appears at 1.3 Hz
    assert folded == pytest.approx(1.3)
    spiky = flat.copy()
    spiky[np.argmin(np.abs(f - folded))] = 100.0

    def centres(p):
        return [m.center_hz for m in spectrum.drive_line_masks(F0, FS, 0.5, f, p)]

    assert folded not in centres(flat) and F0 in centres(flat) and 4 * F0 in centres(flat)
    assert any(c == pytest.approx(folded) for c in centres(spiky))


def test_sidebands_inside_the_fit_window_are_masked():
    # a low drive (30 Hz) puts f0 - f_LFO near 20 Hz, inside the fitted band; the drive is
    # amplitude-modulated by the LFO, which creates real sidebands at f0 +- f_LFO
    f0, rng = 30.0, np.random.default_rng(5)
    signals = []
    for _ in range(5):
        n = int(120 * FS)
        zeta, _ = langevin.sample(n, 1 / FS, OMEGA, ETA, V_T2, rng)
        t = np.arange(n) / FS
        modulation = 1 + zeta / (10 * np.std(zeta))
        signals.append(zeta + 3e-3 * modulation * np.sin(2 * np.pi * f0 * t) + 3e-4 * rng.standard_normal(n))
    r = analyze(signals, FS, f0=f0)
    lower = [m for m in r.masked if m["kind"] == "sideband" and m["harmonic"] == 1 and m["sign"] == -1]
    assert lower and lower[0]["lo_hz"] < r.fit["window_hz"][1]
    assert r.f_lfo_hz == pytest.approx(TRUE["f_lfo_hz"], rel=0.02)
    assert r.v_t2 == pytest.approx(V_T2, rel=0.15)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_white_noise_and_drive_have_no_lfo_peak(seed):
    rng = np.random.default_rng(seed)
    n, t = int(120 * FS), np.arange(int(120 * FS)) / FS
    signals = [1e-3 * np.sin(2 * np.pi * F0 * t) + 3e-4 * np.sin(4 * np.pi * F0 * t) + 5e-4 * rng.standard_normal(n)
               for _ in range(5)]
    r = analyze(signals, FS, f0=F0)
    assert not r.peak_found
    assert r.reason.startswith("no LFO peak found")
    assert r.f_lfo_hz is None and r.tau_s is None and r.i_lfo is None and r.v_t2 is None
    json.dumps(r.to_dict())  # still a valid record


def test_overdamped_signal_has_no_lfo_peak():
    rng = np.random.default_rng(9)
    n, t = int(120 * FS), np.arange(int(120 * FS)) / FS
    signals = [langevin.sample(n, 1 / FS, 30.0, 150.0, V_T2, rng)[0] + 1e-3 * np.sin(2 * np.pi * F0 * t)
               + 3e-4 * rng.standard_normal(n) for _ in range(3)]
    r = analyze(signals, FS, f0=F0)
    assert not r.peak_found and r.reason.startswith("no LFO peak found")


def test_dimensionless_groups_follow_the_paper():
    scene = Scene.default()          # a0 = 4 mm, f0 = 55.7 Hz, d = 1 mm, L = 5 mm, F = 12, N = 300
    a0f0, g, d, layers, area, n = 4e-3 * 55.7, 9.81, 1e-3, 12.0, 25e-6, 300
    r = LFOResult(f_lfo_hz=9.7, f_lfo_err_hz=0.03, tau_s=0.1, tau_err_s=0.002, i_lfo=1e-7, i_lfo_err=3e-9,
                  v_t2=4e-3, v_t2_err=6e-5)
    r.set_scene(scene)
    assert r.B == pytest.approx(a0f0 * layers / math.sqrt(g * 5e-3), rel=1e-9)
    assert r.B == pytest.approx(12.07, abs=0.01)                     # docs/physics.md §1.4
    assert r.f_tilde == pytest.approx(9.7 * a0f0 / g, rel=1e-9)
    assert r.f_tilde_err == pytest.approx(0.03 * a0f0 / g, rel=1e-9)
    assert r.tau_over_tau_d == pytest.approx(0.1 / (a0f0 / (g * layers)), rel=1e-9)
    assert r.tau_over_tau_d == pytest.approx(0.1 / 1.89e-3, rel=0.01)  # tau_d = 1.89 ms
    assert r.i_lfo_tilde == pytest.approx(1e-7 / (a0f0**5 * d**2 / (g**3 * layers**2 * area)), rel=1e-9)
    assert r.v_t2_tilde == pytest.approx(4e-3 * n / a0f0**2, rel=1e-9)


def test_record_round_trips_through_json(standard):
    text = json.dumps(standard.to_dict())
    back = LFOResult.from_dict(json.loads(text))
    assert back.to_dict() == standard.to_dict()
    with pytest.raises(ValueError, match="unknown LFOResult keys"):
        LFOResult.from_dict({"f_lfo": 1.0})


def test_record_of_a_known_oscillator():
    r = LFOResult.from_langevin(OMEGA, ETA, V_T2, scene=Scene.default(), route="model")
    assert r.peak_found and r.f_lfo_hz == pytest.approx(TRUE["f_lfo_hz"], rel=1e-12)
    assert r.i_lfo == pytest.approx(TRUE["i_lfo"], rel=1e-12) and r.tau_s == pytest.approx(TAU)
    assert r.f_tilde == pytest.approx(TRUE["f_lfo_hz"] * 4e-3 * 55.7 / 9.81, rel=1e-9)
    over = LFOResult.from_langevin(30.0, 150.0, V_T2)
    assert not over.peak_found and over.f_lfo_hz is None and "over-damped" in over.reason


def test_jackknife_of_a_mean_is_the_standard_error_of_the_mean():
    x = np.random.default_rng(1).normal(size=17)
    replicates = [(x.sum() - xi) / (x.size - 1) for xi in x]
    assert jackknife_se(replicates) == pytest.approx(np.std(x, ddof=1) / math.sqrt(x.size), rel=1e-12)
    assert jackknife_se([1.0]) is None


def test_blocks_never_straddle_acquisitions():
    nperseg, bounds = block_layout([60000] * 5, FS, F0, 8.0, 20)
    assert nperseg == 4096 and len(bounds) == 20
    for i in range(5):
        mine = [(a, b) for j, a, b in bounds if j == i]
        assert mine[0][0] == 0 and mine[-1][1] == 60000
        assert all(b - a >= 2 * nperseg for a, b in mine)
    # one signal of 60 s: shorter segments for 8 or more blocks, at a resolution finer than f0/40
    nperseg, bounds = block_layout([30000], FS, F0, 8.0, 20)
    assert 1024 <= nperseg < 4096 and len(bounds) >= 8 and FS / nperseg < F0 / 40
    # a short one: the resolution is kept, the blocks go
    nperseg, bounds = block_layout([3000], FS, F0, 8.0, 20)
    assert nperseg == 512 and len(bounds) == 2


# ------------------------------------------------------------------ rejections
def test_nan_names_the_first_bad_sample():
    signals = acquisitions(1, n_acq=2, duration=20.0)
    signals[1][1234] = np.nan
    signals[1][2000] = np.inf
    with pytest.raises(AnalysisError, match=r"acquisition 2: sample 1234 \(t = 2.468 s\) is nan"):
        analyze(signals, FS, f0=F0)


def test_constant_signal_is_rejected():
    with pytest.raises(AnalysisError, match="constant signal"):
        analyze(np.full(60000, 0.03), FS, f0=F0)


@pytest.mark.parametrize("fs, message", [(100.0, "does not resolve the drive"), (111.4, "need fs > 2 f0"),
                                         (0.0, "positive"), (-500.0, "positive"), (float("nan"), "positive"),
                                         ("fast", "not a number")])
def test_bad_sample_rate(fs, message):
    with pytest.raises(AnalysisError, match=message):
        analyze(acquisitions(1, n_acq=1, duration=20.0), fs, f0=F0)


def test_missing_or_bad_drive_frequency():
    z = acquisitions(1, n_acq=1, duration=20.0)
    with pytest.raises(AnalysisError, match="f0 unknown"):
        analyze(z, FS)
    with pytest.raises(AnalysisError, match="f0 = -1"):
        analyze(z, FS, f0=-1.0)


def test_too_short_for_any_lfo():
    # 1.5 s cannot hold two Welch segments that resolve f0/40 = 1.4 Hz (2 x 512 samples)
    with pytest.raises(AnalysisError, match=r"acquisition 1 lasts 1.5 s \(750 samples\): too short"):
        analyze(acquisitions(4, n_acq=1, duration=1.5), FS, f0=F0)


def test_too_short_for_the_lfo_found():
    # 5 s hold 49 periods of the 9.7 Hz LFO, fewer than the 60 asked for
    with pytest.raises(AnalysisError, match=r"periods of the LFO at 9.\d+ Hz: too short"):
        analyze(acquisitions(4, n_acq=2, duration=5.0, noise=1e-5), FS, f0=F0, min_lfo_periods=60)


@pytest.mark.parametrize("bad, message", [(np.zeros((3, 100)), "shape"), ([], "empty"),
                                          ([np.zeros(10000), np.zeros((2, 2))], "acquisition 2 has shape"),
                                          ([["a", "b"]], "not numeric")])
def test_malformed_input(bad, message):
    with pytest.raises(AnalysisError, match=message):
        analyze(bad, FS, f0=F0)
