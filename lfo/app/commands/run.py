"""``lfo run [SCENE]``: the main job — the scene, then every route's LFO side by side.

Routes: ``particles`` (event-driven simulation for ``--duration`` s, default the scene's
run.duration, then the analysis pipeline: the reference), ``continuum`` (the state of the
scene's ``[continuum]`` model: steady, or periodic for a moving plate), ``eigen`` (its LFO: the
linear modes of the steady state, or the Floquet mode of the periodic state) and
``continuum-noise`` (the same model with fluctuating hydrodynamics, integrated for ``--duration``
s, then the analysis pipeline; by default only for a fixed plate — the moving plate's run costs
about 5 wall seconds per simulated second). Run files go to ``--out`` (default ``out/``); a
finished run of the same scene is reused, an interrupted one resumed.

The table gives the paper's value where it has one (PAPER), and each model row's difference
from the particles with "ok" or "MISSED" against the targets (lfo.app.compare.TARGETS: z_CM 10 %,
f_LFO 10 %, tau 30 %). A value that is not physical (the noise route's I_LFO, V_T^2 and std
z_CM below the fluctuation-dissipation amplitude) is shown as "—"; every "—" is explained
below the table. ``--json`` prints the same as JSON (each route's common LFO record under "lfo").
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfo.app.commands.common import add_scene_argument, load_scene, print_json
from lfo.app.commands.scene import format_derived
from lfo.core.errors import SceneError, SolverError

ROUTES = ("particles", "continuum", "eigen", "continuum-noise")

#: The paper's values for the default scene (a0 = 4 mm, f0 = 55.7 Hz, F = 12): (value, where).
PAPER = {"f_lfo_hz": (10.0, "paper Fig. 5: the LFO peak 'around the 10 Hz region', F = 12"),
         "tau_over_tau_d": (50.0, "paper Sec. III.C: tau/tau_d ~ 50 in the simulations")}


def register(subparsers) -> None:
    parser = subparsers.add_parser("run", help="the main job: the scene and every route's LFO",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_argument(parser)
    parser.add_argument("--routes", default=None,
                        help=f"comma-separated routes to compute, of {','.join(ROUTES)} (default: all but "
                             "continuum-noise for a moving plate)")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="simulated seconds of the particle and continuum-noise runs (default: the scene's "
                             "run.duration)")
    parser.add_argument("--out", default="out", metavar="DIR", help="folder for run files (default out/)")
    parser.add_argument("--json", action="store_true", help="print the routes' results as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.set_defaults(func=run)


def _parse_routes(text: str | None, scene) -> list[str]:
    if text is None:
        return [r for r in ROUTES if r != "continuum-noise" or scene.continuum.plate == "fixed"]
    chosen = [r.strip() for r in text.split(",") if r.strip()]
    for name in chosen:
        if name not in ROUTES:
            raise SceneError(f"--routes: unknown route {name!r}; allowed: {', '.join(ROUTES)}")
    return chosen


def run(args) -> int:
    from lfo.app import routes  # the simulation packages load only when a job runs
    from lfo.app.continuum import describe

    scene = load_scene(args.scene, args.set)
    chosen = _parse_routes(args.routes, scene)
    duration = scene.run.duration if args.duration is None else args.duration
    routes.check_duration(scene, duration)
    say = (lambda *a, **k: None) if args.json else print
    say(f"scene: {args.scene or 'built-in default scene (paper Fig. 8)'}")
    say(format_derived(scene))
    say(f"continuum model: {describe(scene)}")
    summaries, skipped = [], []
    if "continuum-noise" not in chosen:
        skipped.append("continuum-noise: not run" + (" (a moving plate's noise run costs ~5 wall s per simulated s; "
                                                     "add it with --routes)" if scene.continuum.plate == "moving" else ""))
    if "particles" in chosen:
        say(f"\nparticles: simulating {duration:g} s (transient {scene.run.transient:g} s cut) ...", flush=True)
        summaries.append(routes.particle_route(scene, Path(args.out), duration, progress=not args.quiet))
    if {"continuum", "eigen", "continuum-noise"} & set(chosen):
        say("continuum: solving the " + ("periodic state and its Floquet LFO" if scene.continuum.plate == "moving"
                                         else "steady state") + " ...", flush=True)
        try:
            continuum, solution = routes.continuum_route(scene)
        except SolverError as exc:
            continuum, solution = routes.RouteSummary("continuum", notes=[f"no continuum state: {exc}"]), None
            skipped += [f"{r}: no continuum state to start from" for r in ("eigen", "continuum-noise") if r in chosen]
        if "continuum" in chosen:
            summaries.append(continuum)
        if "eigen" in chosen and solution is not None:
            summaries.append(routes.eigen_route(scene, solution))
        if "continuum-noise" in chosen and solution is not None:
            say(f"continuum with noise: integrating {duration:g} s ...", flush=True)
            summaries.append(routes.continuum_noise_route(scene, Path(args.out), duration, solution,
                                                          progress=not args.quiet))
    if args.json:
        print_json(json_summary(summaries, duration, skipped))
    else:
        print()
        print(format_summaries(summaries, skipped))
    return 0


def json_summary(summaries, duration: float, skipped=()) -> dict:
    """The routes' results: each route's common record and values, the differences from the particles."""
    from lfo.app.compare import TARGETS

    reference = next((s for s in summaries if s.name.startswith("particles")), None)
    out = {"duration_s": duration, "targets": dict(TARGETS),
           "paper": {k: {"value": v, "source": w} for k, (v, w) in PAPER.items()}, "routes": {}, "skipped": list(skipped)}
    for s in summaries:
        entry = s.to_dict()
        if reference is not None and s is not reference:
            entry["difference_from_particles"] = {
                name: {"relative": rel, "target": TARGETS[name], "ok": ok}
                for name, (rel, ok) in ((n, _difference(s, reference, n)) for n in TARGETS) if rel is not None}
        out["routes"][s.name] = entry
    return out


#: Rows of the side-by-side table: (label, unit, record or values key, scale).
ROWS = (
    ("<z_CM> above plate", "mm", "z_cm_mean_m", 1e3),
    ("density maximum at", "mm", "z_density_max_m", 1e3),
    ("phi at the maximum", "", "phi_max", 1.0),
    ("T at the plate", "m g d", "T_plate_over_mgd", 1.0),
    ("std z_CM", "mm", "z_cm_std_m", 1e3),
    ("f_LFO", "Hz", "f_lfo_hz", 1.0),
    ("tau", "s", "tau_s", 1.0),
    ("I_LFO", "m^2 s", "i_lfo", 1.0),
    ("V_T^2", "m^2/s^2", "v_t2", 1.0),
    ("f~ = f a0 f0/g", "", "f_tilde", 1.0),
    ("tau/tau_d", "", "tau_over_tau_d", 1.0),
    ("tau_osc (1/|Im lam|)", "s", "tau_osc_s", 1.0),
    ("tau_heat", "s", "tau_heat_s", 1.0),
    ("tau_diss", "s", "tau_diss_s", 1.0),
    ("events / CPU s", "", "events_per_cpu_s", 1.0),
    ("simulated s / CPU s", "", "simulated_s_per_cpu_s", 1.0),
    ("simulated s / wall s", "", "simulated_s_per_wall_s", 1.0),
    ("TC-elastic collisions", "", "tc_elastic_fraction", 1.0),
)
LFO_KEYS = {"f_lfo_hz": "f_lfo_err_hz", "tau_s": "tau_err_s", "i_lfo": "i_lfo_err", "v_t2": "v_t2_err",
            "f_tilde": "f_tilde_err", "tau_over_tau_d": "tau_over_tau_d_err"}
#: The target rows: lfo.app.compare.TARGETS key -> the row's key.
TARGET_ROWS = {"z_cm": "z_cm_mean_m", "f_lfo": "f_lfo_hz", "tau": "tau_s"}


def _value(summary, key):
    """(value, error) of ``key`` for a route, (None, why) when it gives none."""
    if key in summary.unphysical:
        return None, summary.unphysical[key]
    if key in LFO_KEYS:
        r = summary.lfo
        if r is None:
            why = next((n for n in summary.notes if n.startswith("no LFO")), "no LFO computed by this route")
            return None, why
        if not r.peak_found:
            return None, f"no LFO peak: {r.reason}"
        value = getattr(r, key)
        return (value, getattr(r, LFO_KEYS[key])) if value is not None else (None, "not predicted by this route")
    value = summary.values.get(key)
    return (value, None) if value is not None else (None, "not a quantity of this route")


def _difference(summary, reference, target):
    """(relative difference from the particles, within the target) for a TARGETS key, or (None, None)."""
    from lfo.app.compare import TARGETS

    key = TARGET_ROWS[target]
    value, ref = _value(summary, key)[0], _value(reference, key)[0]
    if value is None or ref is None or ref == 0:
        return None, None
    rel = value / ref - 1.0
    return rel, abs(rel) <= TARGETS[target]


def format_summaries(summaries, skipped=()) -> str:
    """The routes' values side by side with the paper's; '—' where a route gives no value, and why below."""
    from lfo.app.compare import TARGETS
    from lfo.core.result import format_value

    if not summaries:
        return "no route computed"
    reference = next((s for s in summaries if s.name.startswith("particles")), None)
    width, first = 30, 24
    head = "".ljust(first) + "paper".ljust(10) + "".join(s.name[:width - 1].ljust(width) for s in summaries)
    lines, reasons = [head], {}
    target_of = {v: k for k, v in TARGET_ROWS.items()}
    for label, unit, key, scale in ROWS:
        got = [(s, *_value(s, key)) for s in summaries]
        if all(value is None for _, value, _ in got):
            continue
        cells = []
        for s, value, extra in got:
            if value is None:
                reasons.setdefault((s.name, extra), []).append(label)
                cells.append("—")
                continue
            text = format_value(value * scale, None if extra is None else extra * scale, "")
            if reference is not None and s is not reference and key in target_of:
                rel, ok = _difference(s, reference, target_of[key])
                if rel is not None:
                    text += f" ({100 * rel:+.0f}% {'ok' if ok else 'MISSED'})"
            cells.append(text)
        paper = PAPER.get(key)
        lines.append((f"{label} ({unit})" if unit else label).ljust(first)
                     + (f"~{paper[0]:g}" if paper else "").ljust(10) + "".join(c.ljust(width) for c in cells))
    lines.append("")
    lines.append("differences from the particles, targets: " + ", ".join(
        f"{k} {100 * v:.0f} %" for k, v in TARGETS.items()) + "; paper: " + "; ".join(w for _, w in PAPER.values()))
    for (name, why), labels in reasons.items():
        lines.append(f"— {name}: {', '.join(labels)}: {why}")
    lines += [f"— {s}" for s in skipped]
    for s in summaries:
        lines += [f"{s.name}: {note}" for note in s.notes]
    return "\n".join(lines)
