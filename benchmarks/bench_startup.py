"""Whole-process CPU cost of a short particle run: `lfo particles --duration 0.1` on the default scene.

    python benchmarks/bench_startup.py [--repeats 7] [--cold-repeats 3]

Each run is a fresh process of this interpreter doing what the ``lfo`` console script does
(``lfo.app.cli.main``) with this tree (or ``--tree PATH``, e.g. an exported older commit, for an
A/B comparison) first on PYTHONPATH, writing a run file into a temporary
folder; its CPU is user + sys from wait4 (its own and that of the children it waited for, the
git lookup of the run file's provenance among them). Warm: numba's cache filled by a first run
(not counted); cold: an empty NUMBA_CACHE_DIR for every run, so every kernel compiles. Python's
bytecode is cached in a temporary PYTHONPYCACHEPREFIX in both (as in an installed package; an
inherited PYTHONDONTWRITEBYTECODE is dropped, ``--no-bytecode`` keeps it off). For scale it also
times the bare interpreter and the imports of the particle route alone. Medians (and the
range) over the repeats; the load average before and after.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lfo.core import provenance  # noqa: E402

#: the goal for the warm whole-process cost (CPU-s)
GOAL = 1.0
LFO = "import sys; from lfo.app.cli import main; sys.exit(main())"
IMPORTS = "import lfo.app.cli, lfo.app.commands.particles, particles.simulate"


def cpu_of(cmd: list[str], env: dict, cwd: str) -> float:
    """User + sys CPU seconds of one child process (and the children it waited for)."""
    with open(os.devnull, "w") as devnull, tempfile.TemporaryFile("w+") as stderr:
        proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=devnull, stderr=stderr)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        stderr.seek(0)
        err = stderr.read()
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{err[-2000:]}")
    return usage.ru_utime + usage.ru_stime


def summary(values: list[float]) -> str:
    return (f"{statistics.median(values):6.2f} CPU-s median of {len(values)} "
            f"(range {min(values):.2f}-{max(values):.2f})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7, help="warm runs (and runs of the references)")
    parser.add_argument("--cold-repeats", type=int, default=3, help="runs with an empty numba cache (0: none)")
    parser.add_argument("--duration", type=float, default=0.1, help="simulated seconds of each run")
    parser.add_argument("--no-bytecode", action="store_true",
                        help="keep PYTHONDONTWRITEBYTECODE (every module compiled from source each run)")
    parser.add_argument("--tree", type=Path, default=ROOT,
                        help="source tree to run (default: this one), e.g. `git archive COMMIT` unpacked")
    args = parser.parse_args(argv)
    tree = args.tree.resolve()
    print(provenance.markdown_stamp(), end="")
    with tempfile.TemporaryDirectory(prefix="bench_startup_") as tmp:
        env = dict(os.environ, PYTHONPATH=str(tree),
                   OMP_NUM_THREADS="1", PYTHONPYCACHEPREFIX=os.path.join(tmp, "pycache"),
                   NUMBA_CACHE_DIR=os.path.join(tmp, "numba"))
        if not args.no_bytecode:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
        run = [sys.executable, "-c", LFO, "particles", "--duration", repr(args.duration),
               "--out", os.path.join(tmp, "run.h5"), "--force"]
        print(f"tree: {tree}")
        print(f"command: lfo particles --duration {args.duration!r} --out RUN.h5 --force "
              f"(default scene; its progress lines to a file), {'no bytecode cache' if args.no_bytecode else 'bytecode cached'}")
        load0 = provenance.load_text()
        first = cpu_of(run, env, tmp)               # fills numba's cache and the bytecode cache
        bare = [cpu_of([sys.executable, "-c", "pass"], env, tmp) for _ in range(args.repeats)]
        imports = [cpu_of([sys.executable, "-c", IMPORTS], env, tmp) for _ in range(args.repeats)]
        warm = [cpu_of(run, env, tmp) for _ in range(args.repeats)]
        cold = []
        for k in range(args.cold_repeats):
            cold.append(cpu_of(run, dict(env, NUMBA_CACHE_DIR=os.path.join(tmp, f"cold{k}")), tmp))
        load1 = provenance.load_text()
    print(f"interpreter alone (python -c pass)     {summary(bare)}")
    print(f"imports of the particle route          {summary(imports)}")
    print(f"lfo particles, warm numba cache        {summary(warm)}  (goal <= {GOAL:g}: "
          f"{'met' if statistics.median(warm) <= GOAL else 'NOT met'})")
    if cold:
        print(f"lfo particles, cold numba cache        {summary(cold)}")
    print(f"first run (filled the caches)          {first:6.2f} CPU-s")
    print(f"load average before: {load0}; after: {load1}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
