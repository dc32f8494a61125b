"""Time the LFO analysis (lfo.analysis.pipeline.analyze) on a synthetic test signal.

5 acquisitions x 120 s at 500 Hz (the paper's acquisitions), exact Langevin LFO plus drive
and noise. Prints the machine, the command and the median over repeated runs.

    OMP_NUM_THREADS=1 python benchmarks/analysis_speed.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from lfo.core import provenance
from lfo.analysis import synthetic
from lfo.analysis.pipeline import analyze


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    record = provenance.stamp()                          # the load before the runs
    fs, f0 = 500.0, 55.7
    rng = np.random.default_rng(0)
    signals = [synthetic.z_cm(60000, fs, 2 * math.pi * 10, 20.0, 4e-3, rng, f0=f0) for _ in range(5)]
    analyze(signals, fs, f0=f0)  # imports and caches warm
    times = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        analyze(signals, fs, f0=f0)
        times.append(time.perf_counter() - t)
    print(provenance.markdown_stamp(record), end="")
    print(f"analyze(5 x 60000 samples): median {statistics.median(times):.3f} s over {len(times)} runs "
          f"(min {min(times):.3f}, max {max(times):.3f}); load average after: {provenance.load_text()}")


if __name__ == "__main__":
    main()
