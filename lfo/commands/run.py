"""``lfo run [SCENE]``: the main job — the scene, then every route's LFO side by side.

Routes: ``particles`` (event-driven simulation for ``--duration`` s, then the analysis
pipeline), ``continuum`` (steady Leidenfrost state of the 1-D hydrodynamics), ``eigen``
(LFO predicted by the continuum's linear modes) and ``continuum-noise`` (the noise-driven
continuum integrated for ``--duration`` s, then the analysis pipeline, beside the linear
mode of the same grid). Run files go to ``--out`` (default ``out/``); a finished run of the
same scene is reused, an interrupted one resumed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfo.commands.common import add_scene_argument, load_scene
from lfo.commands.scene import format_derived
from lfo.errors import SceneError

ROUTES = ("particles", "continuum", "eigen", "continuum-noise")
#: Simulated seconds of the main job's particle run (the scene's transient is cut from it).
DEFAULT_PARTICLE_DURATION = 45.0


def register(subparsers) -> None:
    parser = subparsers.add_parser("run", help="the main job: the scene and every route's LFO",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_argument(parser)
    parser.add_argument("--routes", default=",".join(ROUTES),
                        help=f"comma-separated routes to compute (default: {','.join(ROUTES)})")
    parser.add_argument("--duration", type=float, default=DEFAULT_PARTICLE_DURATION, metavar="S",
                        help="simulated seconds of the particle and continuum-noise runs "
                             f"(default {DEFAULT_PARTICLE_DURATION:g})")
    parser.add_argument("--out", default="out", metavar="DIR", help="folder for run files (default out/)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.set_defaults(func=run)


def _parse_routes(text: str) -> list[str]:
    chosen = [r.strip() for r in text.split(",") if r.strip()]
    for name in chosen:
        if name not in ROUTES:
            raise SceneError(f"--routes: unknown route {name!r}; allowed: {', '.join(ROUTES)}")
    return chosen


def run(args) -> int:
    from lfo import routes  # the simulation packages load only when a job runs

    scene = load_scene(args.scene, args.set)
    chosen = _parse_routes(args.routes)
    routes.check_duration(scene, args.duration)
    print(f"scene: {args.scene or 'built-in default scene (paper Fig. 8)'}")
    print(format_derived(scene))
    summaries = []
    if "particles" in chosen:
        print(f"\nparticles: simulating {args.duration:g} s (transient {scene.run.transient:g} s cut) ...",
              flush=True)
        summaries.append(routes.particle_route(scene, Path(args.out), args.duration,
                                               progress=not args.quiet))
    if {"continuum", "eigen", "continuum-noise"} & set(chosen):
        print("continuum: solving the steady state ...", flush=True)
        continuum, steady_state = routes.continuum_route(scene)
        if "continuum" in chosen:
            summaries.append(continuum)
        if "eigen" in chosen:
            print("eigenmodes: linearising the steady state ...", flush=True)
            summaries.append(routes.eigen_route(scene, steady_state))
        if "continuum-noise" in chosen:
            print(f"continuum with noise: integrating {args.duration:g} s ...", flush=True)
            summaries.append(routes.continuum_noise_route(scene, Path(args.out), args.duration, steady_state,
                                                          progress=not args.quiet))
    print()
    print(format_summaries(summaries))
    return 0


#: Rows of the side-by-side table: (label, unit, getter on a RouteSummary).
ROWS = (
    ("<z_CM> above plate", "mm", lambda s: _scaled(s.values.get("z_cm_mean_m"), 1e3)),
    ("density maximum at", "mm", lambda s: _scaled(s.values.get("z_density_max_m"), 1e3)),
    ("phi at the maximum", "", lambda s: (s.values.get("phi_max"), None)),
    ("T at the plate", "m g d", lambda s: (s.values.get("T_plate_over_mgd"), None)),
    ("std z_CM", "mm", lambda s: _scaled(s.values.get("z_cm_std_m"), 1e3)),
    ("f_LFO", "Hz", lambda s: _lfo(s, "f_lfo_hz")),
    ("tau", "s", lambda s: _lfo(s, "tau_s")),
    ("I_LFO", "m^2 s", lambda s: _lfo(s, "i_lfo")),
    ("V_T^2", "m^2/s^2", lambda s: _lfo(s, "v_t2")),
    ("f~ = f a0 f0/g", "", lambda s: _lfo(s, "f_tilde")),
    ("tau/tau_d", "", lambda s: _lfo(s, "tau_over_tau_d")),
    ("events / CPU s", "", lambda s: (s.values.get("events_per_cpu_s"), None)),
    ("simulated s / CPU s", "", lambda s: (s.values.get("simulated_s_per_cpu_s"), None)),
    ("simulated s / wall s", "", lambda s: (s.values.get("simulated_s_per_wall_s"), None)),
    ("TC-elastic collisions", "", lambda s: (s.values.get("tc_elastic_fraction"), None)),
)


def _scaled(value, factor):
    return (None if value is None else value * factor), None


def _lfo(summary, name):
    r = summary.lfo
    if r is None or not r.peak_found:
        return None, None
    err = {"f_lfo_hz": "f_lfo_err_hz", "tau_s": "tau_err_s", "i_lfo": "i_lfo_err", "v_t2": "v_t2_err",
           "f_tilde": "f_tilde_err", "tau_over_tau_d": "tau_over_tau_d_err"}[name]
    return getattr(r, name), getattr(r, err)


def format_summaries(summaries) -> str:
    """The routes' values side by side; '—' where a route does not give a value."""
    from lfo.result import format_value

    if not summaries:
        return "no route computed"
    width = 26
    lines = ["".ljust(30) + "".join(s.name[:width].ljust(width) for s in summaries)]
    for label, unit, get in ROWS:
        cells = []
        for s in summaries:
            value, err = get(s)
            cells.append(("—" if value is None else format_value(value, err, "")).ljust(width))
        if any(c.strip() != "—" for c in cells):
            lines.append(f"{label} ({unit})".ljust(30) if unit else label.ljust(30))
            lines[-1] += "".join(cells)
    for s in summaries:
        if s.lfo is not None and not s.lfo.peak_found:
            lines.append(f"{s.name}: {s.lfo.reason}")
        lines += [f"{s.name}: {note}" for note in s.notes]
    return "\n".join(lines)
