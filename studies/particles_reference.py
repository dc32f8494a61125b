"""The particles' reference values for the continuum comparison: the LFO, the profiles and the plate and wall fluxes.

The default scene (paper Fig. 8: a0 = 4 mm, f0 = 55.7 Hz, d = 1 mm, power-law restitution, μ = 0.08,
TC model) with ``grains.layers`` = F, one event-driven run each, made as ``lfo compare`` and
``lfo run`` make theirs (:func:`lfo.app.routes.particle_run`: ``--duration`` s with snapshots at 20 Hz,
cached and resumed in ``--runs``). The scene's transient is cut. Per F:

- the LFO of z_CM(t) (:func:`lfo.analysis.pipeline.analyze`: f_LFO, τ from the ξ(t0) envelope, 2/η from the
  spectrum fit, I_LFO, with their jackknife standard errors), the mean height of the centre of mass
  above the plate's mean position, the height and value of the density maximum
  (:mod:`particles.profiles`, grain centres in bins of d/4), the engine's events per CPU-second and its
  share of TC-elastic collisions (the run's stats);
- the time-averaged energy and momentum fluxes at the plate, the side walls and in pair collisions and
  the residuals of both balances (:mod:`particles.fluxes`, exact sums over every collision).

``--restitution NAME ...`` puts each named restitution law (:data:`lfo.core.contact_law.NAMED_RESTITUTION`) on the
particle and wall contacts in turn; the page then gives every F under every law, side by side. The default: the
package's earlier default ``power-floor-0.5`` beside the paper's cited law ``mcnamara-falcon`` (the Scene's default).

    OMP_NUM_THREADS=1 python studies/particles_reference.py [--layers 8 12 16] [--duration 60] [--restitution NAME ...]

``studies/compare_reference.py`` reads the same runs (same ``--runs``): run this one first, or either.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfo.core import provenance
from lfo.analysis.pipeline import analyze
from lfo.core.contact_law import NAMED_RESTITUTION
from lfo.core.errors import AnalysisError
from lfo.core.result import format_value
from lfo.app.routes import particle_run
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from lfo.analysis.signal_io import mean_height_above_plate, read_acquisitions
from particles.fluxes import run_fluxes
from particles.profiles import run_profiles

RESULTS = Path(__file__).resolve().parent / "results"
RUNS = provenance.REPOSITORY / "out" / "reference_runs"
"""Default folder of the particle runs (git-ignored ``out/`` of the repository), shared with compare_reference.py."""


LAWS = ("power-floor-0.5", "mcnamara-falcon")
"""The restitution laws of the page by default: the package's earlier default, then the cited law (the default)."""


def layer_scene(layers: int, restitution: str | None = None) -> Scene:
    """The default scene with ``layers`` layers of grains and, if given, the named restitution law
    ``restitution`` on the particle and the wall contacts."""
    base = Scene.default()
    changes = {} if layers == base.layers else {"grains.layers": layers}
    if restitution is not None:
        changes.update({"contacts.particle.restitution": restitution, "contacts.wall.restitution": restitution})
    return base.with_values(changes) if changes else base


def lfo_row(law: str, layers: int, path: Path) -> str:
    with RunFile(path) as run:
        scene, stats = run.scene, run.stats
        z_cm = mean_height_above_plate(run, scene.run.transient)
    profiles = run_profiles(path)
    data = read_acquisitions([path])
    head = (f"| `{law}` | {layers} | {1e3 * z_cm:.2f} | {1e3 * profiles.z_density_max:.2f} | {profiles.phi_max:.3f} | ")
    tail = (f"{float(stats['events_per_cpu_second']) / 1e6:.2f} M | {100 * float(stats['tc_elastic_fraction']):.1f} % |")
    try:
        r = analyze(data.signals, data.fs, data.f0, scene=scene, acquisitions=data.names)
    except AnalysisError as exc:
        return head + f"no LFO: {exc} | | | | " + tail
    tau = format_value(r.tau_s, r.tau_err_s) if r.tau_s is not None else "— (envelope fit failed)"
    return head + (f"{format_value(r.f_lfo_hz, r.f_lfo_err_hz)} | {tau} | "
                   f"{format_value(r.tau_spectral_s, r.tau_spectral_err_s)} | {format_value(r.i_lfo, r.i_lfo_err)} | ") + tail


def flux_row(law: str, layers: int, path: Path) -> str:
    f = run_fluxes(path)
    return (f"| `{law}` | {layers} | {1e3 * f.plate_power:.2f} | {f.plate_power_per_area:.0f} | {1e3 * f.wall_power:.3f} | "
            f"{f.wall_power_per_perimeter:.4f} | {1e3 * f.pair_power:.2f} | {1e3 * f.lid_power:.3f} | "
            f"{f.side_wall_share_of_dissipation:.3f} | {f.plate_weight_share:.3f} | {f.wall_weight_share:.3f} | "
            f"{f.energy_residual:.1e} | {f.momentum_residual:.1e} |")


def page(scene: Scene, duration: float, runs: dict[tuple[str, int], Path]) -> str:
    """The page of the runs ``runs[(law name, F)]``, in that order."""
    laws = "; ".join(f"`{name}`: {NAMED_RESTITUTION[name]}" for name in dict.fromkeys(law for law, _ in runs))
    lines = [f"{duration:g} s simulated per F (the scene's {scene.run.transient:g} s transient cut), snapshots at "
             "20 Hz; the default scene with `grains.layers` = F and the named restitution law on the particle and "
             f"wall contacts (lfo.core.contact_law.NAMED_RESTITUTION; {laws}). Run files: "
             + ", ".join(f"`{p.name}`" for p in runs.values()) + ".\n",
             "| restitution | F | ⟨z_CM⟩ above plate (mm) | density max at (mm) | φ_max | f_LFO (Hz) | τ, ξ envelope (s) | "
             "2/η (s) | I_LFO (m² s) | events/CPU-s | TC-elastic |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [lfo_row(law, F, p) for (law, F), p in runs.items()]
    lines += ["", "φ is counted from grain centres in bins of d/4 (particles.profiles).", "",
              "## Plate and wall fluxes", "",
              "Time averages after the transient (`particles.fluxes`: cumulative sums over every collision in the run "
              "file, so the averages are exact sums, not samples). Residuals: energy relative to the plate's input, "
              "momentum relative to N m g × the duration.", "",
              "| restitution | F | plate input (mW) | per plate area (W/m²) | side walls (mW) | per m of perimeter (W/m) | pairs (mW) | "
              "lid (mW) | side walls' share of dissipation | weight share: plate | weight share: side walls | "
              "energy residual | momentum residual |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [flux_row(law, F, p) for (law, F), p in runs.items()]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--layers", type=int, nargs="+", default=[8, 12, 16], help="F values")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated s per run, transient included")
    parser.add_argument("--restitution", nargs="+", default=list(LAWS), choices=sorted(NAMED_RESTITUTION),
                        metavar="NAME", help="named restitution laws, each on the particle and wall contacts "
                        "(default: %(default)s)")
    parser.add_argument("--runs", default=str(RUNS), help="folder of the cached, resumable runs (default: %(default)s)")
    parser.add_argument("--out", default=str(RESULTS / "particles_reference.md"), help="page to write (default: %(default)s)")
    args = parser.parse_args(argv)
    record = provenance.stamp()
    runs = {(law, F): particle_run(layer_scene(F, law), Path(args.runs), args.duration)[0]
            for law in args.restitution for F in args.layers}
    text = page(Scene.default(), args.duration, runs)
    print(text)
    provenance.write_markdown(args.out, "Particle reference values for the continuum comparison", text, record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
