"""I_LFO and V_T² of the moving-plate continuum, predicted from its noise, against the particles (F = 8, 12, 16).

For each F the scene's default continuum (moving plate, ε_eff(T), contact friction, TC, side walls at
rest in the lab with μ_w calibrated on the particles' γ_walls under the cited contact law,
``studies/results/compare_reference.md``) is solved to its periodic state and Floquet LFO
(:func:`linear_stability.plate_frame_lfo.plate_frame_lfo`), and the z_CM spectrum of its linearised
period map under the fluctuating-hydrodynamics noise with the plate's collision shot noise is
predicted (:func:`linear_stability.floquet_spectrum.floquet_spectrum`; with and without the stochastic
heat flux). The page gives I_LFO and V_T² (eq. 12 with the mode's η and ω) beside the particles' 60 s
runs, their ratios, and the check of the linearised map: its LFO multiplier against the Arnoldi one of
the nonlinear map.

    OMP_NUM_THREADS=1 python studies/floquet_spectrum.py [--layers 8 12 16] [--out studies/results/floquet_spectrum.md]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from hydro.model import ContinuumModel
from lfo.core import provenance
from lfo.core.scene import Scene
from linear_stability.floquet_spectrum import floquet_spectrum
from linear_stability.plate_frame_lfo import plate_frame_lfo

RESULTS = Path(__file__).resolve().parent / "results"
WALL_FRICTION = {8: 0.04537, 12: 0.04866, 16: 0.05474}
"""μ_w calibrated on the particles' γ_walls (cited law; compare_reference.md)."""
PARTICLES = {8: (6.9216, 0.10338, 4.5485e-08, 7.6351e-4), 12: (8.9806, 0.11496, 1.6456e-08, 4.1259e-4),
             16: (10.611, 0.13261, 1.099e-08, 3.2166e-4)}
"""F -> the particles' f_LFO (Hz), τ (s), I_LFO (m² s), V_T² (m²/s²): the 60 s runs of compare_reference.md."""


def measure(layers: int) -> dict:
    scene = Scene.default().with_values({"grains.layers": layers})
    model = dataclasses.replace(ContinuumModel.from_scene(scene), wall_friction=WALL_FRICTION[layers],
                                friction_form="kinetic")
    pf = plate_frame_lfo(scene, model)
    out = {"F": layers, "f_lfo": pf.lfo.psd_peak_frequency, "tau": pf.lfo.decay_time,
           "mu_arnoldi": pf.floquet.lfo_multiplier}
    for heat in (True, False):
        sp = floquet_spectrum(pf.period_map, pf.state.state, pf.lfo, heat_noise=heat)
        out[heat] = {"I": sp.I_lfo, "V": sp.V_T2, "f_peak": sp.f_lfo, "mu_M": sp.lfo_multiplier}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layers", type=int, nargs="+", default=[8, 12, 16], choices=sorted(WALL_FRICTION))
    parser.add_argument("--out", default=str(RESULTS / "floquet_spectrum.md"))
    args = parser.parse_args(argv)
    record = provenance.stamp()
    f0 = Scene.default().driving.frequency
    lines = ["| F | f_LFO (Hz) particles / continuum | τ (s) particles / continuum | I_LFO (m² s) particles / "
             "continuum (ratio) | V_T² (m²/s²) particles / continuum (ratio) | the same without the heat-flux noise: "
             "I_LFO / V_T² (ratios) | PSD peak of the prediction (Hz) | LFO multiplier: Arnoldi (nonlinear map) / "
             "linearised map M (f Hz, σ 1/s) |", "|" + " --- |" * 8]
    for layers in args.layers:
        r = measure(layers)
        fp, tp, Ip, Vp = PARTICLES[layers]
        a, b = r[True], r[False]

        def fs(mu):
            return f"{np.angle(mu) * f0 / (2 * np.pi):.3f}, {-np.log(abs(mu)) * f0:.2f}"

        lines.append(f"| {layers} | {fp:.2f} / {r['f_lfo']:.2f} | {tp:.3f} / {r['tau']:.3f} | {Ip:.3g} / {a['I']:.3g} "
                     f"({a['I'] / Ip:.2f}) | {Vp:.3g} / {a['V']:.3g} ({a['V'] / Vp:.2f}) | {b['I']:.3g} / {b['V']:.3g} "
                     f"({b['I'] / Ip:.2f} / {b['V'] / Vp:.2f}) | {a['f_peak']:.2f} | ({fs(r['mu_arnoldi'])}) / "
                     f"({fs(a['mu_M'])}) |")
        print(lines[-1], flush=True)
    provenance.write_markdown(args.out, "I_LFO and V_T² of the moving plate, predicted from its noise", "\n".join(lines),
                              record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
