"""The sampling grid of a run's time series: sample k is at t = k / fs, from t = 0 (s, Hz)."""

from __future__ import annotations

import math


def first_sample_after(transient: float, fs: float) -> int:
    """Index of the first sample at or after ``transient`` s of a series sampled at ``fs`` Hz from t = 0
    (the one cut every reader of a run applies; a product t·fs within 1e-9 of an integer counts as it)."""
    return int(math.ceil(transient * fs - 1e-9))
