"""Speed of the event-driven engine: events per CPU-second, medians of repeats.

    OMP_NUM_THREADS=1 python benchmarks/bench_particles.py [--repeats 5] [--events 2000000]
        [--sizes 4000,32000,256000] [--only box|column]

Cases:
- periodic elastic box, N = 4000 (or each of ``--sizes``), phi = 0.30 and 0.50 (constant
  r = 1, no friction), started from a jittered lattice and warmed up by 50 events per grain
  (at least 1e6);
- the default column (paper Fig. 8 scene: power-law restitution, mu = 0.08, TC 1e-5 s),
  after a 2 s transient; also simulated seconds per CPU-second;
- the default column without friction (mu = 0: no rotation work) and with a constant
  restitution (no power law), to show what a scene saves by computing only what it needs.

For the boxes also the CPU time of one event prediction (``Engine.predict_all`` over the
state synchronised at the end of the run, which is what a checkpoint rebuild does). For every
case the engine's memory: all its arrays divided by N (``Engine.bytes_per_particle``).

Events are collisions, neighbour-list updates, plate re-checks and stale pair events
popped; how many list updates a collision costs depends on the engine's skin, and a stale
event mostly costs a re-selection among the kept candidates instead of a prediction
(particles.event_loop), so compare engines by collisions or simulated seconds per CPU-second.

CPU time is time.process_time() of this process around the jitted loop only (compilation
and setup excluded). Other processes on the machine share its cores: the script prints
the load average before and after.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from lfo.core import provenance  # noqa: E402
from lfo.core.scene import Scene  # noqa: E402
from particles import event_loop as el  # noqa: E402
from particles.engine import Engine  # noqa: E402
from particles.initial_state import initial_state  # noqa: E402
from particles.system import system_from_scene  # noqa: E402

ELASTIC = {"restitution": {"law": "constant", "r0": 1.0}, "friction": 0.0, "tc": 0.0}


def box_scene(n: int, phi: float) -> Scene:
    d = 1e-3
    side = (n * math.pi * d**3 / 6.0 / phi) ** (1.0 / 3.0)
    scene = Scene.from_dict({"container": {"kind": "periodic-box", "width_x": side,
                                           "width_y": side, "height": side},
                             "grains": {"count": n, "diameter": d},
                             "contacts": {"particle": ELASTIC},
                             "run": {"initial_temperature": 1.0}})
    return scene.with_values({"run.initial_temperature": scene.mass})


def engine_for(scene: Scene, warm_events: int = 0, warm_time: float = 0.0) -> Engine:
    engine = Engine(system_from_scene(scene), *initial_state(scene))
    if warm_time > 0:
        engine.run(warm_time)
    if warm_events > 0:
        engine.run(np.inf, max_events=warm_events)
    return engine


def measure(engine: Engine, events: int, repeats: int):
    """Medians over repeats of (events/CPU-s, collisions/CPU-s, simulated s per CPU-s), and
    the event mix of all repeats (fraction of the events by type, stale pair events too)."""
    rates, coll_rates, sim_rates = [], [], []
    collisions = lambda: int(engine.counts[[el.EV_PAIR, el.EV_WALL, el.EV_PLATE, el.EV_LID]].sum())
    counts0 = engine.counts.copy()
    for _ in range(repeats):
        t_sim0, c0 = engine.next_event_time, collisions()
        cpu0 = time.process_time()
        engine.run(np.inf, max_events=events)
        cpu = time.process_time() - cpu0
        rates.append(engine.last_events / cpu)
        coll_rates.append((collisions() - c0) / cpu)
        sim_rates.append((engine.next_event_time - t_sim0) / cpu)
    done = engine.counts - counts0
    total = done[:len(el.EVENT_NAMES)].sum() + done[el.C_INVALID]
    mix = {name: done[k] / total for k, name in enumerate(el.EVENT_NAMES) if done[k]}
    mix["stale"] = done[el.C_INVALID] / total
    return np.median(rates), np.median(coll_rates), np.median(sim_rates), mix


def prediction_cost(engine: Engine, repeats: int, sweeps: int = 20) -> float:
    """Median CPU seconds per prediction of ``predict_all`` on the engine's current state."""
    engine.checkpoint_boundary(engine.next_event_time)   # all at one time, queue rebuilt
    costs = []
    for _ in range(repeats):
        cpu0 = time.process_time()
        for _ in range(sweeps):
            engine.predict_all()
        costs.append((time.process_time() - cpu0) / (sweeps * engine.system.n))
    return float(np.median(costs))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--events", type=int, default=2_000_000, help="events per repeat")
    parser.add_argument("--sizes", default="4000", help="comma-separated particle numbers of the boxes")
    parser.add_argument("--only", choices=("box", "column"), help="run only the boxes or only the columns")
    parser.add_argument("--restitution", metavar="NAME",
                        help="a named restitution law (lfo.core.contact_law.NAMED_RESTITUTION) on the column's "
                             "contacts, to compare with a commit whose default law was that one")
    args = parser.parse_args(argv)
    print(provenance.markdown_stamp(), end="")
    print(f"load average before: {provenance.load_text()}")
    default = Scene.default()
    if args.restitution:
        default = default.with_values({"contacts.particle.restitution": args.restitution,
                                       "contacts.wall.restitution": args.restitution})
    no_friction = default.with_values({"contacts.particle.friction": 0.0, "contacts.wall.friction": 0.0})
    constant = no_friction.with_values({
        "contacts.particle.restitution": {"law": "constant", "r0": 0.93},
        "contacts.wall.restitution": {"law": "constant", "r0": 0.93}})
    boxes = [(f"box N={n} phi={phi:.2f} elastic", box_scene(n, phi),
              dict(warm_events=max(1_000_000, 50 * n)))
             for n in (int(v) for v in args.sizes.split(",")) for phi in (0.30, 0.50)]
    columns = [
        ("column default (power, mu=0.08, TC)", default, dict(warm_time=2.0)),
        ("column mu=0 (no rotation)", no_friction, dict(warm_time=2.0)),
        ("column mu=0, constant r=0.93", constant, dict(warm_time=2.0)),
    ]
    cases = (boxes if args.only != "column" else []) + (columns if args.only != "box" else [])
    print(f"{'case':40s} {'Mevents/CPU-s':>14s} {'Mcollisions/CPU-s':>18s} {'sim-s/CPU-s':>12s}"
          "  event mix")
    for name, scene, warm in cases:
        engine = engine_for(scene, **warm)
        measure(engine, 1000, 1)   # compiled and warm
        ev, coll, sim, mix = measure(engine, args.events, args.repeats)
        shares = " ".join(f"{k} {v:.2f}" for k, v in mix.items())
        print(f"{name:40s} {ev / 1e6:14.3f} {coll / 1e6:18.3f} {sim:12.4f}  {shares}", flush=True)
        print(f"{'':40s} {engine.bytes_per_particle():.0f} B per particle", flush=True)
        if scene.container.kind == "periodic-box":
            print(f"{'':40s} {prediction_cost(engine, args.repeats) * 1e6:.3f} µs CPU per "
                  "prediction (predict_all)", flush=True)
    print(f"medians of {args.repeats} repeats of {args.events} events; load average after: {provenance.load_text()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
