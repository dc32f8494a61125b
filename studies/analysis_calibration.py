"""Bias, scatter and error-bar coverage of the LFO analysis over many seeds.

The test signal of tests/test_analysis.py (exact Langevin oscillator with omega_lfo = 2 pi 10 Hz, tau = 0.1 s,
V_T^2 = 4e-3 m^2/s^2, drive at 55.7 Hz with two harmonics, white noise; 5 x 120 s at
500 Hz). For each reported quantity: mean and sd of the relative error, the mean and sd of
z = (value - truth) / err, and the share of seeds with the truth inside +-2 err.

Printed and written, stamped, to ``--out`` (default studies/results/analysis_calibration.md).

    OMP_NUM_THREADS=1 python studies/analysis_calibration.py [--seeds 50]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lfo.core import langevin, provenance
from lfo.analysis import synthetic
from lfo.analysis.pipeline import analyze


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "analysis_calibration.md"),
                        help="table to write (default: %(default)s)")
    args = parser.parse_args()
    record = provenance.stamp()
    fs, f0, omega, eta, v_t2 = 500.0, 55.7, 2 * math.pi * 10, 20.0, 4e-3
    truth = {"f_lfo_hz": langevin.peak_angular_frequency(omega, eta) / (2 * math.pi), "omega_lfo": omega,
             "eta": eta, "tau_s": 2 / eta, "tau_spectral_s": 2 / eta, "v_t2": v_t2,
             "i_lfo": langevin.intensity(omega, eta, v_t2)}
    err_key = {"f_lfo_hz": "f_lfo_err_hz", "tau_s": "tau_err_s", "tau_spectral_s": "tau_spectral_err_s"}
    rel, z = {k: [] for k in truth}, {k: [] for k in truth}
    for seed in tqdm(range(args.first_seed, args.first_seed + args.seeds), desc="seeds", file=sys.stderr):
        rng = np.random.default_rng(seed)
        r = analyze([synthetic.z_cm(60000, fs, omega, eta, v_t2, rng, f0=f0) for _ in range(5)], fs, f0=f0)
        for key, true in truth.items():
            value, err = getattr(r, key), getattr(r, err_key.get(key, key + "_err"))
            rel[key].append(value / true - 1)
            z[key].append((value - true) / err)
    lines = [f"Seeds {args.first_seed} to {args.first_seed + args.seeds - 1}: rel. = value / truth − 1, "
             "z = (value − truth) / err.\n",
             "| quantity | rel. bias | rel. sd | max abs rel. | mean z | sd z | share abs z ≤ 2 |",
             "|---|---|---|---|---|---|---|"]
    for key in truth:
        r_, z_ = np.array(rel[key]), np.array(z[key])
        lines.append(f"| {key} | {r_.mean():+.4f} | {r_.std():.4f} | {np.abs(r_).max():.4f} | {z_.mean():+.2f} | "
                     f"{z_.std():.2f} | {np.mean(np.abs(z_) <= 2):.2f} |")
    print("\n".join(lines))
    provenance.write_markdown(args.out, "Bias, scatter and error-bar coverage of the LFO analysis", "\n".join(lines),
                              record)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
