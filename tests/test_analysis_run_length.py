"""A record too short to resolve the LFO peak says how long it must be, and that length works."""

import math

import numpy as np
import pytest

from lfo.analysis import synthetic
from lfo.analysis.pipeline import analyze, block_layout, minimum_record
from lfo.core.scene import Scene

FS, F0 = 500.0, 55.7
# the default scene's LFO (studies/results/particles_error_vs_runtime.md): 11.8 Hz, tau = 0.265 s
TAU = 0.265
ETA = 2 / TAU                                  # FWHM eta / 2 pi = 1.20 Hz
F_PEAK = 11.8
OMEGA = math.sqrt((2 * math.pi * F_PEAK) ** 2 + ETA**2 / 2)
V_T2 = 2e-3


def signal(seed, duration):
    rng = np.random.default_rng(seed)
    return synthetic.z_cm(int(duration * FS), FS, OMEGA, ETA, V_T2, rng, f0=F0)


def test_minimum_record_by_hand():
    # bins of fs/N <= FWHM/2 = 0.60 Hz: N >= 833, the next power of two 1024 (0.49 Hz);
    # the layout keeps it with 8 blocks of two segments: 16 x 1024 samples = 32.8 s
    assert minimum_record(ETA / (2 * math.pi), FS, F0, 8.0) == (1024, 16384)
    assert block_layout([16384], FS, F0, 8.0, 20)[0] == 1024
    assert block_layout([16383], FS, F0, 8.0, 20)[0] == 512
    # a "peak" narrower than two bins of the longest (8 s) segment is a line: no length helps
    assert minimum_record(0.2, FS, F0, 8.0) is None


def test_short_signal_says_how_long_and_that_length_resolves_the_peak():
    short = analyze(signal(1, 15.0), FS, f0=F0)
    assert not short.peak_found
    assert "narrower than two frequency bins (1.95 Hz)" in short.reason
    assert "give at least 33 s of signal (32.8 s in all" in short.reason
    for seed in (2, 3, 4):
        long = analyze(signal(seed, 33.0), FS, f0=F0)
        assert long.peak_found, long.reason
        assert long.f_lfo_hz == pytest.approx(F_PEAK, abs=3 * long.f_lfo_err_hz + 0.05)


def test_a_run_counts_its_transient():
    scene = Scene.default()     # run.transient = 5 s
    short = analyze(signal(5, 15.0), FS, scene=scene, route="particles")
    assert f"run at least 38 s ({scene.run.transient:g} s transient + 32.8 s analysed" in short.reason
