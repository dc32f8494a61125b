"""Is the camera round trip's f_LFO miss statistics or bias? Paired differences over seeds.

paper_figures.camera_round_trip: for each seed, a 120 s default-scene record at 500 fps
(the paper's acquisition) rendered at 10 px/mm (H.264; clean and with blur, noise, uneven
lighting and jitter) and read back by the paper's plain row average and with the
line-of-sight correction; f_LFO and the mean z_CM of the images against the grains', each
through lfo.analysis.pipeline. Per seed: d = f_image / f_grains − 1 and Δz with their
block-jackknife errors; over seeds: the mean and its standard error.

Runs, movies, camera files and each seed's numbers (JSON) stay in ``--runs`` and are reused.
Printed and written, stamped, to ``--out`` (default studies/results/camera_round_trip.md).

    OMP_NUM_THREADS=1 python studies/camera_round_trip.py [--seeds 1 2 3] [--duration 120]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lfo.core import provenance
from paper_figures.camera_round_trip import JACKKNIFE_BLOCKS, READINGS, over_seeds, seed_rows

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--duration", type=float, default=120.0, help="record after the transient (s)")
    parser.add_argument("--runs", type=Path, default=ROOT / "out" / "camera_round_trip")
    parser.add_argument("--readings", nargs="+", choices=READINGS, default=list(READINGS))
    parser.add_argument("--existing", action="store_true",
                        help="only the readings whose camera files are in --runs (nothing simulated or read)")
    parser.add_argument("--out", default=str(ROOT / "studies" / "results" / "camera_round_trip.md"),
                        help="page to write (default: %(default)s)")
    args = parser.parse_args()
    record = provenance.stamp()
    args.runs.mkdir(parents=True, exist_ok=True)
    rows = {}
    for seed in tqdm(args.seeds, desc="seeds", file=sys.stderr):
        cache = args.runs / f"seed{seed}_{args.duration:g}s.json"
        done = json.loads(cache.read_text()) if cache.exists() else {}
        wanted = [r for r in args.readings if r not in done]
        if wanted:
            done.update(seed_rows(args.runs, seed, args.duration, wanted, existing=args.existing))
            cache.write_text(json.dumps(done, indent=1))
        rows[seed] = done
    print(page := _page(rows, args.duration))
    provenance.write_markdown(args.out, "Camera round trip: f_LFO and z_CM of the images against the grains, "
                              "paired over seeds", page, record)
    print(f"wrote {args.out}")


def _page(rows: dict, duration: float) -> str:
    seeds = sorted(rows)
    readings = [r for r in READINGS if any(r in rows[s] for s in seeds)]
    short = next(iter(rows[seeds[0]].values()))["short_s"]
    lines = [f"Default scene, seeds {', '.join(map(str, seeds))}; {duration:g} s at 500 fps after the 5 s "
             "transient; H.264 at 10 px/mm; d = f_LFO(images) / f_LFO(grains) − 1, Δz = ⟨z_CM images⟩ − "
             "⟨z_CM grains⟩ (the grains' z_CM at the frame times); ± within a seed: delete-one-block jackknife "
             f"of the pair ({JACKKNIFE_BLOCKS} blocks); over seeds: mean ± standard error; d of {short:g} s: "
             f"each {short:g} s piece of the records analysed alone (pieces without an LFO left out).\n",
             "| reading | seed | f_LFO grains (Hz) | f_LFO images (Hz) | d (%) | Δz (mm) | correlation raw, "
             "below f_c |", "|---|---|---|---|---|---|---|"]
    for reading in readings:
        for seed in (s for s in seeds if reading in rows[s]):
            r = rows[seed][reading]
            lines.append(f"| {reading} | {seed} | {r['f_grains_hz']:.3f} ± {r['f_grains_err_hz']:.3f} | "
                         f"{r['f_image_hz']:.3f} ± {r['f_image_err_hz']:.3f} | {100 * r['d']:+.2f} ± "
                         f"{100 * r['d_err']:.2f} | {1e3 * r['dz_m']:+.3f} ± {1e3 * r['dz_err_m']:.3f} | "
                         f"{r['correlation']:.3f}, {r['correlation_lowpassed']:.3f} |")
    lines += ["", f"| reading | seeds | mean d (%) | sd of d over seeds (%) | mean jackknife error of d (%) | "
              f"mean Δz (mm) | mean correlation raw, below f_c | d of {short:g} s: mean, sd, max abs (%) |",
              "|---|---|---|---|---|---|---|---|"]
    for reading in readings:
        per = [rows[s][reading] for s in seeds if reading in rows[s]]
        d, d_se = over_seeds(per, "d")
        dz, dz_se = over_seeds(per, "dz_m")
        c, _ = over_seeds(per, "correlation")
        c_low, _ = over_seeds(per, "correlation_lowpassed")
        jk = float(np.mean([r["d_err"] for r in per]))
        pieces = np.concatenate([r["d_short"] for r in per])
        pieces = pieces[np.isfinite(pieces)]
        lines.append(f"| {reading} | {len(per)} | {100 * d:+.2f} ± {100 * d_se:.2f} | "
                     f"{100 * d_se * math.sqrt(len(per)):.2f} | {100 * jk:.2f} | {1e3 * dz:+.3f} ± {1e3 * dz_se:.3f} | "
                     f"{c:.3f}, {c_low:.3f} | {100 * pieces.mean():+.1f}, {100 * pieces.std(ddof=1):.1f}, "
                     f"{100 * np.abs(pieces).max():.1f} ({len(pieces)} pieces) |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
