"""SHA-1 fingerprints of the solvers' states, to show that a change moved code without
changing a single bit of what it computes.

    OMP_NUM_THREADS=1 python benchmarks/state_fingerprints.py [--events 3000000]

Prints one line per case:
- the full particle state (positions, velocities, angular velocities, last-collision
  times, collapse streaks, event counters, accumulators and the clock) after a fixed
  number of events, for the periodic elastic box N = 4000 at phi = 0.5 and for the
  default column;
- the fields (z, n, T, phi, p and the solver's unknowns) of the default scene's steady
  continuum state under the main job's model and under the constant-e library model.

Run it on two commits and compare the lines: equal hashes mean bitwise equal states.
``--restitution NAME`` puts a named restitution law (lfo.core.contact_law.NAMED_RESTITUTION) on every
contact of the column and the steady scene, to compare with a commit whose default law was that one
(``power-floor-0.5`` for commits before the cited law became the default).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from benchmarks.bench_particles import box_scene, engine_for  # noqa: E402
from hydro.model import ContinuumModel  # noqa: E402
from hydro.steady import steady  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402

PARTICLE_ARRAYS = ("pos", "vel", "omega", "tlast", "streak", "counts", "acc")
STEADY_FIELDS = ("z", "n", "T", "phi", "p", "state")


def digest(arrays) -> str:
    h = hashlib.sha1()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def particle_fingerprint(scene: Scene, events: int) -> str:
    engine = engine_for(scene)
    engine.run(np.inf, max_events=events)
    engine.checkpoint_boundary(engine.next_event_time)
    return digest([getattr(engine, k) for k in PARTICLE_ARRAYS]
                  + [np.array([engine.t, float(engine.periods)])])


def steady_fingerprint(scene: Scene, model) -> str:
    state = steady(scene, model)
    return digest([getattr(state, k) for k in STEADY_FIELDS])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--events", type=int, default=3_000_000)
    parser.add_argument("--restitution", metavar="NAME", help="a named restitution law on every contact")
    args = parser.parse_args(argv)
    default = Scene.default()
    if args.restitution:
        default = default.with_values({"contacts.particle.restitution": args.restitution,
                                       "contacts.wall.restitution": args.restitution})
    print(f"particles box N=4000 phi=0.50 after {args.events} events: "
          f"{particle_fingerprint(box_scene(4000, 0.50), args.events)}", flush=True)
    print(f"particles default column after {args.events} events: "
          f"{particle_fingerprint(default, args.events)}", flush=True)
    print(f"steady default scene, main-job model: {steady_fingerprint(default, ContinuumModel.main_job())}")
    print(f"steady default scene, constant-e model: {steady_fingerprint(default, ContinuumModel())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
