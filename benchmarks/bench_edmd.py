"""The engine against F. Smallenburg's EDMD (C, event-driven hard spheres), interleaved A/B runs.

    OMP_NUM_THREADS=1 python benchmarks/bench_edmd.py --edmd PATH/TO/EDMD [--repeats 5]
        [--collisions 2000000] [--all] [--smoke]

EDMD (https://github.com/FSmallenburg/EDMD; F. Smallenburg, Eur. Phys. J. E 45, 22 (2022)) is
built from the checkout at PATH by this script (``gcc -O3 -march=native``, into a temporary
folder; nothing is fetched): its three microcanonical variants Cell (cell list), Multi
(neighbour list, many events per particle) and Single (neighbour list, one event per particle),
each with its thermostat switched off (``usethermostat = 0`` in the copied source; Single ships
with it on) and run by a small ``main`` of this script's own that loads the start file, runs to the
given time and prints the collisions, the events (every event popped, ``step()`` calls), the CPU
time of the event loop alone and the bytes EDMD allocates (its structs times their counts). Its
periodic output is moved past the end of the run (the 1 τ write events loop over all particles).
Without ``--edmd``, or without a C compiler, the script says why and measures ours alone.

Cases: the periodic elastic box (reduced units: diameter σ, mass m, kT = 1, τ = σ √(m/kT); ours in
SI with σ = 1 mm, kT/m = 1 m²/s²), N = 4000 at φ = 0.30 and 0.50; with ``--all`` also N = 500
and 32 000 at φ = 0.30. Both codes start from the same positions (an EDMD ``.sph`` file) with
Maxwell velocities of their own at kT = 1 (zero momentum, exact energy; positions and velocities
are independent in equilibrium). The start states are equilibrated fluids, cached in
``out/edmd_bench/`` (``--out``): φ = 0.30 melted from the jittered lattice by a run of ours; φ = 0.50
compressed from that fluid (positions scaled, overlaps removed by relaxing a harmonic overlap
energy, no lattice left) and equilibrated by a run of ours. A state is accepted only when its pair
collision rate and its pressure (collision virial, Z = PV/(NkT)) agree within 1 % with the
Enskog rate 12 φ g(σ)/√π per particle per τ and with Carnahan–Starling, Z = 1 + 4 φ g(σ),
g(σ) = (1 − φ/2)/(1 − φ)³ (both exact in terms of the contact value g(σ), which CS gives to
a few 0.1 % at φ ≤ 0.5).

Each repeat runs ours, then each EDMD variant, as separate processes on the same start file for
the same simulated time (``--collisions`` expected collisions); the script prints medians over
the repeats of collisions and events per CPU-second of the event loop, the whole-process CPU
(user + sys, start-up and set-up included), the collisions per particle per τ of both codes (the
consistency check) and Z, and the ratio ours / EDMD's best variant (by median collision rate)
for each case: the median over the repeats of the ratio within a pair (ours and that variant in
the same repeat), leaving out a pair whose 1-minute load average changed by more than 0.5 across
its two runs (before and after each side); it refuses a ratio, saying why, when no pair is left.

Memory: ours' bytes per particle are the engine's own account when it has one
(``Engine.bytes_per_particle``), else the nbytes of all its arrays over N, with the largest arrays
named; EDMD's are its allocations over N (struct sizes times counts: particles, event pool, event
lists, cell list). For both also the peak RSS (VmHWM, read by the process itself) and its growth
per particle against an N = 500 run at the same φ.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from bench_particles import box_scene  # noqa: E402
from lfo.core import provenance  # noqa: E402

#: EDMD's microcanonical variants: folder and main source file
VARIANTS = {"Cell": "mdCell.c", "Multi": "mdMulti.c", "Single": "mdSingle.c"}
#: the bytes EDMD allocates, as C expressions of its globals (initparticles, initevents, initcelllist)
EDMD_BYTES = {
    "Cell": "(double)N * sizeof(particle) + (double)totalevents * (sizeof(event) + sizeof(event*))"
            " + (numeventlists + 1.0) * sizeof(event*)",
    "Multi": "(double)N * sizeof(particle) + (double)totalevents * (sizeof(event) + sizeof(event*))"
             " + (numeventlists + 1.0) * sizeof(event*) + (double)cx * cy * cz * sizeof(particle*)",
    "Single": "(double)totalevents * sizeof(particle) + (numeventlists + 1.0) * sizeof(particle*)"
              " + (double)cx * cy * cz * sizeof(particle*)",
}
WRAPPER = r"""
#define main edmd_original_main
#include "{source}"
#undef main
#include <time.h>

static double cpu_seconds(void)
{{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}}

static long peak_rss_kb(void)      /* this process's VmHWM (Linux), -1 if unknown */
{{
    char line[256];
    long kb = -1;
    FILE* f = fopen("/proc/self/status", "r");
    if (!f) return -1;
    while (fgets(line, sizeof(line), f)) if (sscanf(line, "VmHWM: %ld", &kb) == 1) break;
    fclose(f);
    return kb;
}}

int main(int argc, char** argv)
{{
    if (argc != 3) {{ fprintf(stderr, "usage: %s START.sph TIME\n", argv[0]); return 2; }}
    if (strlen(argv[1]) >= sizeof(inputfilename)) {{ fprintf(stderr, "path too long\n"); return 2; }}
    strcpy(inputfilename, argv[1]);
    double t_run = atof(argv[2]);
    writeinterval = t_run + 1.0;
    init();
    unsigned int col0 = colcounter;
    long long events = 0;
    maxtime = t_run;
    double c0 = cpu_seconds();
    while (simtime <= maxtime) {{ step(); events++; }}
    double c1 = cpu_seconds();
    simtime = maxtime;
    printstuff();
    printf("BENCH collisions %u events %lld cpu %.9f time %.9f n %d bytes %.0f rss_kb %ld\n",
           colcounter - col0, events, c1 - c0, maxtime, N, {bytes}, peak_rss_kb());
    return 0;
}}
"""
D = 1e-3            # ours: diameter (m); kT/m = 1 m^2/s^2, so tau = D / (1 m/s)
TAU = D
LOAD_STEP = 0.5     # largest change of the load average within a pair
TOLERANCE = 0.01    # start state: collision rate and Z against Enskog / Carnahan-Starling


# ----------------------------------------------------------------------- hard-sphere fluid
def g_contact(phi: float) -> float:
    """Carnahan-Starling contact value of the pair correlation, (1 - phi/2) / (1 - phi)^3."""
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


def enskog_rate(phi: float) -> float:
    """Pair collisions per particle per tau, 12 phi g(sigma) / sqrt(pi) (half the collision
    frequency 4 n sigma^2 g(sigma) sqrt(pi kT/m))."""
    return 12.0 * phi * g_contact(phi) / math.sqrt(math.pi)


def z_cs(phi: float) -> float:
    """Carnahan-Starling compressibility factor PV/(NkT) = 1 + 4 phi g(sigma)."""
    return 1.0 + 4.0 * phi * g_contact(phi)


def side_of(n: int, phi: float) -> float:
    """Box side in sigma of n spheres at packing fraction phi."""
    return (n * math.pi / 6.0 / phi) ** (1.0 / 3.0)


# ----------------------------------------------------------------------- start files
def write_sph(path: Path, pos_sigma: np.ndarray, side: float) -> None:
    """EDMD's snapshot format: N, the box lengths, one line ``a x y z radius`` per particle."""
    lines = [f"{len(pos_sigma)}", f"{side:.17g} {side:.17g} {side:.17g}"]
    lines += [f"a {x:.17g} {y:.17g} {z:.17g} 0.5" for x, y, z in pos_sigma]
    tmp = path.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def read_sph(path: Path) -> tuple[np.ndarray, float]:
    lines = path.read_text().splitlines()
    n = int(lines[0])
    side = float(lines[1].split()[0])
    pos = np.array([[float(v) for v in line.split()[1:4]] for line in lines[2:2 + n]])
    return pos, side


def ours_engine(pos_sigma: np.ndarray, side: float, seed: int):
    """Our engine on the periodic elastic box with these positions (sigma units), Maxwell
    velocities at kT = m."""
    from particles.engine import Engine
    from particles.initial_state import maxwellian
    from particles.system import system_from_scene
    n = len(pos_sigma)
    scene = box_scene(n, n * math.pi / 6.0 / side**3)
    vel = maxwellian(np.random.default_rng(seed), n, scene.mass, scene.mass, zero_momentum=True)
    return Engine(system_from_scene(scene), wrap(pos_sigma, side) * D, vel)


def fluid_figures(engine, t0: float, t_window: float) -> dict:
    """Pair collisions per particle per tau and Z from the collision virial over a run from
    local time t0 (s; the engine has run to it) for t_window (s)."""
    from particles import event_loop as el
    n = engine.system.n
    c0, v0 = engine.counts[el.EV_PAIR], engine.acc[el.A_VIRIAL]
    engine.run(t0 + t_window)
    collisions = int(engine.counts[el.EV_PAIR] - c0)
    return {"collisions": collisions, "rate": collisions / n / (t_window / TAU),
            "Z": z_virial(engine, engine.acc[el.A_VIRIAL] - v0, t_window)}


def z_virial(engine, virial: float, t_window: float) -> float:
    """Z = PV/(NkT) from the collision virial over t_window (s): P V = N kT + (m / 3 t) times the
    sum over pair collisions of sigma |dv_i . n| (``virial``, m^2/s), kT from the velocities."""
    n = engine.system.n
    kT_over_m = float(np.sum(engine.vel * engine.vel)) / (3.0 * n)
    return 1.0 + abs(float(virial)) / (3.0 * n * kT_over_m * t_window)


def wrap(pos: np.ndarray, side: float) -> np.ndarray:
    """Positions into [0, side) (np.mod gives side itself for tiny negative values)."""
    pos = np.mod(pos, side)
    pos[pos >= side] = 0.0
    return pos


def remove_overlaps(pos: np.ndarray, side: float, target: float, margin: float = 0.01,
                    max_sweeps: int = 5000) -> np.ndarray:
    """Positions (sigma) with no two centres closer than ``target`` in the periodic box:
    gradient descent on the harmonic overlap energy of spheres ``1 + margin`` times larger
    (each pair closer than that pushed apart to it), which has zero-energy states far below
    jamming (phi ~ 0.64); the margin makes the real overlaps vanish in finitely many sweeps."""
    from scipy.spatial import cKDTree
    reach = target * (1.0 + margin)
    pos = wrap(pos, side)
    for _ in range(max_sweeps):
        pairs = cKDTree(pos, boxsize=side).query_pairs(reach, output_type="ndarray")
        if len(pairs) == 0:
            return pos
        i, j = pairs[:, 0], pairs[:, 1]
        r = pos[i] - pos[j]
        r -= side * np.round(r / side)
        dist = np.linalg.norm(r, axis=1)
        if dist.min() >= target:
            return pos
        push = (0.5 * (reach - dist) / dist)[:, None] * r
        step = np.zeros_like(pos)
        np.add.at(step, i, push)
        np.add.at(step, j, -push)
        pos = wrap(pos + step, side)
    raise RuntimeError(f"overlaps left after {max_sweeps} sweeps")


def start_state(n: int, phi: float, folder: Path, seed: int, quick: bool) -> tuple[Path, dict]:
    """The cached start file of (n, phi) and its check figures; made and checked if absent."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"start_n{n}_phi{phi:.2f}_seed{seed}.sph"
    meta_path = path.with_suffix(".json")
    if path.exists() and meta_path.exists():
        return path, json.loads(meta_path.read_text())
    side = side_of(n, phi)
    # collisions over which the rate and Z are measured (fewer in --smoke)
    window_collisions = 3e5 if quick else 4e6
    if phi <= 0.3:
        from particles.initial_state import initial_state
        lattice, _ = initial_state(box_scene(n, phi))
        pos0 = lattice / D
        melt = 10.0 if quick else 30.0
        how = f"jittered lattice melted by {melt:g} tau of ours"
    else:
        fluid_path, _ = start_state(n, 0.3, folder, seed, quick)
        fluid, side_fluid = read_sph(fluid_path)
        pos0 = remove_overlaps(fluid * (side / side_fluid), side, 1.0 + 1e-6)
        melt = 20.0 if quick else 100.0
        how = (f"the phi = 0.30 fluid compressed (scaled, overlaps relaxed away), then {melt:g} tau of "
               "ours")
    engine = ours_engine(pos0, side, seed)
    engine.run(melt * TAU)
    window = window_collisions / (n * enskog_rate(phi)) * TAU
    figures = fluid_figures(engine, melt * TAU, window)
    figures.update(n=n, phi=phi, how=how, window_tau=window / TAU,
                   rate_enskog=enskog_rate(phi), Z_cs=z_cs(phi))
    rate_dev = figures["rate"] / figures["rate_enskog"] - 1.0
    z_dev = figures["Z"] / figures["Z_cs"] - 1.0
    print(f"start state N={n} phi={phi:.2f}: {how}; over {window / TAU:.1f} tau: "
          f"{figures['rate']:.3f} collisions per particle per tau (Enskog-CS {figures['rate_enskog']:.3f}, "
          f"{100 * rate_dev:+.2f} %), Z = {figures['Z']:.3f} (CS {figures['Z_cs']:.3f}, {100 * z_dev:+.2f} %)",
          flush=True)
    if abs(rate_dev) > TOLERANCE or abs(z_dev) > TOLERANCE:
        raise SystemExit(f"start state N={n} phi={phi}: not an equilibrated fluid within "
                         f"{100 * TOLERANCE:g} % (rate {100 * rate_dev:+.2f} %, Z {100 * z_dev:+.2f} %); "
                         "nothing cached")
    engine.checkpoint_boundary(engine.next_event_time)
    write_sph(path, engine.pos / D, side)
    meta_path.write_text(json.dumps(figures, indent=1))
    return path, figures


# ----------------------------------------------------------------------- the two sides
def ours_bytes(engine) -> tuple[float, list[tuple[str, float]]]:
    """Bytes per particle of the engine's arrays (the engine's own account if it has one)."""
    n = engine.system.n
    own = getattr(engine, "bytes_per_particle", None)
    arrays = {k: v.nbytes for k, v in vars(engine).items() if isinstance(v, np.ndarray)}
    largest = sorted(((k, b / n) for k, b in arrays.items()), key=lambda kv: -kv[1])[:4]
    total = (own() if callable(own) else own) if own is not None else sum(arrays.values()) / n
    return float(total), largest


def child_ours(start: Path, t_run: float, seed: int) -> None:
    """One run of ours (a child process): prints one JSON line."""
    from particles import event_loop as el
    pos, side = read_sph(start)
    engine = ours_engine(pos, side, seed)
    engine.run(0.0)          # no event: the event loop loaded from numba's cache
    c0, e0, v0 = engine.counts[el.EV_PAIR], engine.events, engine.acc[el.A_VIRIAL]
    cpu0 = time.process_time()
    engine.run(t_run * TAU)
    cpu = time.process_time() - cpu0
    n = engine.system.n
    z = z_virial(engine, engine.acc[el.A_VIRIAL] - v0, t_run * TAU)
    per_particle, largest = ours_bytes(engine)
    print(json.dumps({"collisions": int(engine.counts[el.EV_PAIR] - c0), "events": engine.events - e0,
                      "cpu": cpu, "time": t_run, "n": n, "Z": z, "bytes": per_particle * n, "peak_rss": peak_rss(),
                      "largest": largest}))


def build_edmd(checkout: Path, into: Path) -> tuple[dict[str, Path], str]:
    """The EDMD variants compiled from ``checkout`` into ``into``; ({} , why) when they cannot be."""
    compiler = shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")
    if compiler is None:
        return {}, "no C compiler (gcc or cc) on PATH"
    built, problems = {}, []
    for variant, source in VARIANTS.items():
        src = checkout / variant / source
        if not src.is_file():
            problems.append(f"{src} missing")
            continue
        work = into / variant
        shutil.copytree(checkout / variant, work, dirs_exist_ok=True)
        code = (work / source).read_text()
        code, count = re.subn(r"(int\s+usethermostat\s*=\s*)1\s*;", r"\g<1>0;", code)
        if count == 0 and not re.search(r"int\s+usethermostat\s*=\s*0\s*;", code):
            problems.append(f"{variant}: no `usethermostat` switch found")
            continue
        (work / source).write_text(code)
        (work / "bench_main.c").write_text(WRAPPER.format(source=source, bytes=EDMD_BYTES[variant]))
        exe = work / "md_bench"
        cmd = [compiler, "-O3", "-march=native", "-o", str(exe), "bench_main.c", "-lm"]
        out = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
        if out.returncode != 0:
            problems.append(f"{variant}: {' '.join(cmd)} failed: {out.stderr.strip()[:300]}")
            continue
        built[variant] = exe
    why = "; ".join(problems)
    return built, why


def parse_edmd(stdout: str) -> dict:
    match = re.search(r"BENCH collisions (\d+) events (\d+) cpu (\S+) time (\S+) n (\d+) bytes (\S+) "
                      r"rss_kb (\S+)", stdout)
    if not match:
        raise RuntimeError(f"EDMD printed no BENCH line:\n{stdout[-2000:]}")
    coll, events, cpu, t, n, nbytes, rss_kb = match.groups()
    pressure = re.search(r"Measured pressure\s*:\s*\S+ \+ (\S+) = (\S+)", stdout)
    z = float(pressure.group(2)) / float(pressure.group(1)) if pressure else float("nan")
    return {"collisions": int(coll), "events": int(events), "cpu": float(cpu), "time": float(t),
            "n": int(n), "bytes": float(nbytes), "Z": z,
            "peak_rss": float(rss_kb) * 1024.0 if float(rss_kb) > 0 else float("nan")}


def peak_rss() -> float:
    """This process's peak resident set (bytes): VmHWM of /proc/self/status (Linux), else NaN.
    Not wait4's ru_maxrss: a child started by fork or vfork inherits its parent's high-water mark."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return float("nan")


@dataclass
class Run:
    side: str
    figures: dict
    process_cpu: float     # user + sys of the child (s)
    load: tuple[float, float]

    @property
    def maxrss(self) -> float:
        """Peak resident set of the child (bytes), as it measured it."""
        return self.figures["peak_rss"]

    @property
    def coll_rate(self) -> float:
        return self.figures["collisions"] / self.figures["cpu"]

    @property
    def event_rate(self) -> float:
        return self.figures["events"] / self.figures["cpu"]

    @property
    def per_particle_tau(self) -> float:
        return self.figures["collisions"] / self.figures["n"] / self.figures["time"]


def run_child(side: str, cmd: list[str]) -> Run:
    """Run one side as its own process in the current folder; its CPU and peak RSS from wait4,
    the load around it."""
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(cmd, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    load1 = os.getloadavg()[0]
    if proc.returncode != 0:
        raise RuntimeError(f"{side}: {' '.join(cmd)} exited with {proc.returncode}:\n{stderr[-2000:]}")
    figures = json.loads(stdout.strip().splitlines()[-1]) if side == "ours" else parse_edmd(stdout)
    return Run(side, figures, usage.ru_utime + usage.ru_stime, (load0, load1))


def ours_cmd(start: Path, t_run: float, seed: int) -> list[str]:
    return [sys.executable, str(Path(__file__).resolve()), "--child-ours", str(start),
            "--time", repr(t_run), "--seed", str(seed)]


# ----------------------------------------------------------------------- report
def median(values) -> float:
    return float(statistics.median(values))


def pair_ratios(ours: list[Run], theirs: list[Run]) -> tuple[list[float], list[str]]:
    """Ratios of collision rates within each repeat's pair, and why pairs were left out."""
    kept, refused = [], []
    for k, (a, b) in enumerate(zip(ours, theirs)):
        loads = (*a.load, *b.load)
        change = max(loads) - min(loads)
        if change > LOAD_STEP:
            refused.append(f"repeat {k + 1}: load {a.load[0]:.2f}/{a.load[1]:.2f} (ours) "
                           f"{b.load[0]:.2f}/{b.load[1]:.2f} (EDMD), change {change:.2f} > {LOAD_STEP}")
        else:
            kept.append(a.coll_rate / b.coll_rate)
    return kept, refused


def print_case(name: str, runs: dict[str, list[Run]], start_meta: dict) -> None:
    print(f"\n## {name}  (start: {start_meta['how']}; its rate {start_meta['rate']:.3f} per particle per tau, "
          f"Z {start_meta['Z']:.3f}; Enskog-CS {start_meta['rate_enskog']:.3f}, CS {start_meta['Z_cs']:.3f})")
    print(f"{'side':8s} {'Mcoll/CPU-s':>12s} {'Mevents/CPU-s':>14s} {'coll/particle/tau':>18s} {'Z':>7s} "
          f"{'process CPU-s':>14s} {'loop CPU-s':>11s} {'loads before/after':>24s}")
    for side, rs in runs.items():
        loads = " ".join(f"{r.load[0]:.1f}/{r.load[1]:.1f}" for r in rs)
        print(f"{side:8s} {median(r.coll_rate for r in rs) / 1e6:12.3f} {median(r.event_rate for r in rs) / 1e6:14.3f} "
              f"{median(r.per_particle_tau for r in rs):18.3f} {median(r.figures['Z'] for r in rs):7.3f} "
              f"{median(r.process_cpu for r in rs):14.2f} {median(r.figures['cpu'] for r in rs):11.2f} {loads:>24s}")
    edmd = {side: rs for side, rs in runs.items() if side != "ours"}
    if not edmd:
        return
    best = max(edmd, key=lambda side: median(r.coll_rate for r in edmd[side]))
    kept, refused = pair_ratios(runs["ours"], edmd[best])
    for line in refused:
        print(f"  pair left out, {line}")
    if kept:
        print(f"ours / EDMD {best} (its best variant here): {median(kept):.2f} collisions per CPU-s "
              f"(median of {len(kept)} pairs: {' '.join(f'{r:.2f}' for r in kept)})")
    else:
        print(f"ours / EDMD {best}: no ratio: the load average changed by more than {LOAD_STEP} within "
              "every pair (see above)")


def print_memory(name: str, runs: dict[str, list[Run]], baseline: dict[str, Run] | None) -> None:
    n = runs["ours"][-1].figures["n"]
    print(f"memory, {name}:")
    for side, rs in runs.items():
        r = rs[-1]          # the first run of ours may have compiled the kernels (LLVM memory)
        growth = ""
        if baseline and side in baseline:
            b = baseline[side]
            growth = (f", peak RSS growth {(r.maxrss - b.maxrss) / (n - b.figures['n']):.0f} B per particle "
                      f"(against N = {b.figures['n']})")
        detail = ""
        if side == "ours":
            detail = " (largest: " + ", ".join(f"{k} {v:.0f}" for k, v in r.figures["largest"]) + ")"
        print(f"  {side:8s} {r.figures['bytes'] / n:.0f} B per particle allocated{detail}; "
              f"peak RSS {r.maxrss / 2**20:.1f} MiB{growth}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--edmd", type=Path, metavar="PATH", help="an EDMD checkout (folders Cell, Multi, Single)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--collisions", type=float, default=2e6, help="expected collisions per run")
    parser.add_argument("--all", action="store_true", help="also N = 500 and 32 000 at phi = 0.30")
    parser.add_argument("--smoke", action="store_true",
                        help="tiny: N = 500 at phi = 0.30, one repeat of 1e5 collisions, short start-state checks")
    parser.add_argument("--out", type=Path, default=HERE.parent / "out" / "edmd_bench",
                        help="folder of the cached start states (default out/edmd_bench)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--child-ours", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--time", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child_ours:
        child_ours(args.child_ours, args.time, args.seed)
        return 0
    args.out = args.out.resolve()
    args.edmd = args.edmd.resolve() if args.edmd else None
    print(provenance.markdown_stamp(), end="")
    cases = [(4000, 0.30), (4000, 0.50)] + ([(500, 0.30), (32000, 0.30)] if args.all else [])
    repeats, collisions = args.repeats, args.collisions
    if args.smoke:
        cases, repeats, collisions = [(500, 0.30)], 1, 1e5
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="edmd_bench_") as tmp:
        os.chdir(tmp)              # the children run here (EDMD writes a pressure file into its folder)
        try:
            report(args, Path(tmp), cases, repeats, collisions)
        finally:
            os.chdir(here)
    print(f"\nmedians of {repeats} interleaved repeats (ours, then each EDMD variant) of {collisions:.3g} expected "
          f"collisions; loop CPU from the event loop alone, process CPU = user + sys of the child; "
          f"load average now: {provenance.load_text()}")
    return 0


def edmd_binaries(checkout: Path | None, tmp: Path) -> dict[str, Path]:
    """The built EDMD variants (printing what was built, or why none)."""
    if checkout is None:
        binaries, why = {}, "no --edmd PATH given"
    elif not checkout.is_dir():
        binaries, why = {}, f"--edmd {checkout}: not a folder"
    else:
        binaries, why = build_edmd(checkout, tmp)
    if binaries:
        print(f"EDMD from {checkout} ({provenance_of(checkout)}), built with -O3 -march=native: "
              f"{', '.join(binaries)}" + (f" (not built: {why})" if why else ""))
    else:
        print(f"EDMD: not run ({why}); measuring ours alone")
    return binaries


def report(args, tmp: Path, cases, repeats: int, collisions: float) -> None:
    """Build EDMD, make the start states, run the interleaved repeats and print the figures."""
    binaries = edmd_binaries(args.edmd, tmp)

    def sides(start: Path, t_run: float) -> dict[str, list[str]]:
        local = tmp / start.name
        shutil.copy(start, local)
        return {"ours": ours_cmd(local, t_run, args.seed),
                **{variant: [str(exe), local.name, repr(t_run)] for variant, exe in binaries.items()}}

    results = []
    for n, phi in cases:
        start, meta = start_state(n, phi, args.out, args.seed, args.smoke)
        t_run = collisions / (n * enskog_rate(phi))
        commands = sides(start, t_run)
        runs: dict[str, list[Run]] = {side: [] for side in commands}
        for _ in range(repeats):
            for side, cmd in commands.items():
                runs[side].append(run_child(side, cmd))
        name = f"box N={n} phi={phi:.2f} elastic, {t_run:.2f} tau per run"
        print_case(name, runs, meta)
        results.append((name, n, phi, runs))
    print()
    for name, n, phi, runs in results:
        baseline = None
        if n > 500:
            small, _ = start_state(500, phi, args.out, args.seed, args.smoke)
            baseline = {side: run_child(side, cmd) for side, cmd in sides(small, 0.1).items()}
        print_memory(name, runs, baseline)


def provenance_of(checkout: Path) -> str:
    """The checkout's commit, when it is a git work tree."""
    out = subprocess.run(["git", "-C", str(checkout), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return f"commit {out.stdout.strip()}" if out.returncode == 0 else "not a git work tree"


if __name__ == "__main__":
    sys.exit(main())
