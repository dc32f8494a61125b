"""Write examples/acq1.txt and acq2.txt: two acquisitions of z_CM(t) with a known LFO.

Each file is one column of z_CM (m) sampled at 500 Hz for 60 s, as an experiment's camera
exports it: the exact Langevin oscillator (lfo.core.langevin.sample, through lfo.analysis.synthetic.z_cm)
plus the 55.7 Hz drive with two harmonics and white measurement noise. The header comment
gives the true parameters, so ``lfo analyze examples/acq1.txt examples/acq2.txt --fs 500
--f0 55.7`` can be checked against them (tests/test_examples.py does). Run from the
repository root to regenerate them bit for bit:

    python examples/make_acquisitions.py [--out examples]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from lfo.core import langevin
from lfo.analysis import synthetic

FS, F0, DURATION = 500.0, 55.7, 60.0
F_OSC, TAU, V_T2 = 10.0, 0.1, 4e-3       # oscillator frequency omega_lfo / 2 pi (Hz), tau = 2 / eta (s), m^2/s^2
SEEDS = (1, 2)


def header(seed: int) -> str:
    omega, eta = 2 * math.pi * F_OSC, 2 / TAU
    f_peak = langevin.peak_angular_frequency(omega, eta) / (2 * math.pi)
    i_lfo = langevin.intensity(omega, eta, V_T2)
    return "\n".join([
        f"# z_CM (m), one sample per line, fs = {FS:g} Hz, {DURATION:g} s; drive f0 = {F0:g} Hz",
        f"# synthetic: exact Langevin oscillator (lfo.analysis.synthetic.z_cm, seed {seed}) + drive harmonics + noise",
        f"# true omega_lfo = {omega!r} rad/s, eta = {eta!r} 1/s, V_T^2 = {V_T2!r} m^2/s^2",
        f"# true f_LFO = {f_peak!r} Hz (PSD maximum), tau = {TAU!r} s (= 2/eta), I_LFO = {i_lfo!r} m^2 s",
    ])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(Path(__file__).parent), help="folder to write acq1.txt, acq2.txt")
    args = parser.parse_args(argv)
    for k, seed in enumerate(SEEDS, start=1):
        z = synthetic.z_cm(int(DURATION * FS), FS, 2 * math.pi * F_OSC, 2 / TAU, V_T2,
                           np.random.default_rng(seed), f0=F0)
        path = Path(args.out) / f"acq{k}.txt"
        path.write_text(header(seed) + "\n" + "\n".join(f"{v:.7f}" for v in z) + "\n", encoding="utf-8")
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
