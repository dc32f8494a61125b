"""Does the plate feed the LFO by heating in phase with the compression (Rayleigh's criterion)?

Measured with one definition in the particles and in the moving-plate continuum, F = 12 at
a0 = 1, 2, 4 mm and fixed a0 f0 (f0 = 222.8, 111.4, 55.7 Hz).

Regression. In the LFO band (zero-phase 4th-order Butterworth 2–30 Hz, as
:mod:`particles.force_response`) the plate's power input P_in (W, lab frame: the energy the plate
gives the grains per unit time) is fitted on the column's displacement ζ = z_CM − ⟨z_CM⟩ (m) and
momentum P (kg m/s):

    P_in' = −a ζ − b P,      a in W/m, b in W s/(kg m).

a > 0: the input rises when the plug comes down (heat in phase with the compression −ζ);
b > 0: it rises when the plug moves down fastest (a quarter period before the compression).
Particles: P_in' = d(``plate_energy_in``)/dt band-passed, least squares after the scene's transient,
standard errors the scatter over 8 blocks / √8. Continuum: the zeroth harmonics X̂ of the Floquet LFO
mode about the periodic state (:func:`linear_stability.mode_forces.floquet_band_components`), with
P_in = A (q(0) + V(t) Π_0): q(0) the plate-frame energy flux at the plate (W/m², the inelastic plate's
loss), V(t) = a0 ω0 cos ω0t the plate's lab velocity and Π_0 its force per area — a grain's lab
energy changes at an impact by its plate-frame change plus V × its impulse. Then P̂_in = −a ẑ − b P̂
is two real equations for a and b.

Phase. At the LFO's angular frequency Ω (P = i Ω M ζ for a harmonic oscillation) P_in' = (a + i Ω M b)(−ζ):
the phase φ = arg(a + i Ω M b) of the input against the compression −ζ. |φ| < 90°: input in phase
with the compression (Rayleigh: feeding); φ > 0: it leads the compression. Ω: particles σ_P / (M σ_ζ)
of the band-passed series, continuum Im λ.

Rayleigh rate. An input in phase with momentum or displacement is a heat rate, not a force: what it
does to the LFO's energy goes through the pressure it raises. Rayleigh's acoustic energy balance of
an ideal gas (adiabatic index γ_a) gives the LFO's energy gain per unit time from heat released where
the pressure oscillates by p' about p̄ as (γ_a − 1)/(γ_a p̄) ⟨p' Q̇'⟩. The plate's pressure on the
column is the plate force F_plate / A, so with F̄ its mean and E_LFO = M ⟨V'²⟩ = ⟨P'²⟩/M the LFO's energy
(twice the mean kinetic energy; it decays at 2/τ · E_LFO):

    r = (γ_a − 1)/γ_a · ⟨F_plate' P_in'⟩ / (F̄ E_LFO)      (1/s; > 0 feeds the LFO),

with γ_a = 5/3 (an ideal monatomic gas: an estimate, the granular layer is neither ideal nor
elastic). r compares directly with the LFO's energy loss rate 2/τ and with the plate-and-gas term
2/τ − γ_walls. It splits along the fit: with F_plate' = −γ_plate P − k_plate ζ
(:mod:`particles.force_response`), ⟨F' (−a ζ)⟩ = a k_plate ⟨ζ²⟩ and ⟨F' (−b P)⟩ = b γ_plate ⟨P²⟩, so

    r_a = (γ_a − 1)/γ_a · a k_plate ⟨ζ²⟩ M / (F̄ ⟨P²⟩),    r_b = (γ_a − 1)/γ_a · b γ_plate M / F̄:

the part in phase with the compression acts through the gas spring k_plate (the Rayleigh term proper),
the part in phase with the momentum only through the plate's own damping γ_plate — b itself is no
share of the LFO's energy loss (a heat rate in phase with P adds a pressure in phase with ζ, a
stiffness). Particles: r, r_a, r_b from the band-passed series (r directly from ⟨F' P_in'⟩, the parts
with the fitted a, b); continuum: ⟨X' Y'⟩ = ½ Re(X̂ Ŷ*) over the mode (its growth factor cancels).

The particles' b is net of the plate's noise, like their γ_plate (:mod:`particles.force_response`):
each impact gives the grains an impulse J and an energy ΔE at once, so the band-passed input carries
the plate's force noise times u = ΔE/J, and the force noise is correlated with P at equal times
(it is what makes Σ_b γ_b = 0). With u the regression of P_in on F_plate in :data:`NOISE_BAND`
(W/N = m/s) and the plate's noise all of the column's (γ_noise = −2/τ: the side walls' friction noise
is weak), the noise adds u γ_noise to b, and the response is estimated as b_resp = b + u · 2/τ, with
its phase φ_resp = arg(a + i Ω M b_resp); the noise is uncorrelated with ζ at equal times, so a is
the response as measured. b_resp is an estimate (its error: b's block error only); the continuum has
no noise, its b is the response.

Inputs: the particle runs ``--runs`` at F = 12, a0 = 1, 2, 4 mm, 60 s each (the runs of
docs/continuum_vs_particles.md's stroke series, about 3 CPU-min in all):

    lfo particles --set driving.amplitude=0.001 --set driving.frequency=222.8 --set run.sample_rate=1000 \
        --snapshots 50 --out a1.h5
    lfo particles --set driving.amplitude=0.002 --set driving.frequency=111.4 --snapshots 25 --out a2.h5
    lfo particles --snapshots 25 --out a4.h5

The continuum is the scene's default model (moving plate) at the same scene with the side-wall
friction μ_w 0.0290, 0.0349, 0.0487 (docs/continuum_vs_particles.md, calibrated on each run's
γ_walls). Continuum rows are cached in ``--cache`` (JSON, resumed).

    OMP_NUM_THREADS=1 python studies/plate_heating_phase.py --runs a1.h5 a2.h5 a4.h5
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from lfo.core import provenance

ADIABATIC_INDEX = 5.0 / 3.0
"""γ_a of Rayleigh's estimate (ideal monatomic gas)."""
CASES = ((1e-3, 0.0290), (2e-3, 0.0349), (4e-3, 0.0487))
"""(a0 in m, the continuum's μ_w) of the three strokes."""
RAYLEIGH = (ADIABATIC_INDEX - 1.0) / ADIABATIC_INDEX
NOISE_BAND = (32.0, 45.0)
"""Hz; above the LFO band, below every drive here: where the plate's power and force are its shot noise."""


def particle_row(path, band=None, blocks=None) -> dict:
    """The regression, phase and Rayleigh rates of one particle run (module docstring), SI."""
    from scipy.signal import butter, sosfiltfilt

    from lfo.analysis.pipeline import analyze
    from lfo.analysis.signal_io import read_acquisitions
    from lfo.core.errors import AnalysisError
    from lfo.core.runfile import RunFile
    from lfo.core.sampling import first_sample_after
    from particles.force_response import DEFAULT_BAND, DEFAULT_BLOCKS, force_response

    band = DEFAULT_BAND if band is None else band
    blocks = DEFAULT_BLOCKS if blocks is None else blocks
    with RunFile(path) as rf:
        scene = rf.scene
        fs = rf.fs
        series = rf.required_timeseries(("plate_energy_in", "plate_impulse_z", "wall_impulse_z", "momentum_z", "z_cm"))
    if not NOISE_BAND[1] < min(scene.driving.frequency, 0.5 * fs):
        raise AnalysisError(f"{str(path)!r}: the noise band {NOISE_BAND[0]:g}–{NOISE_BAND[1]:g} Hz must lie below the drive "
                            f"f0 = {scene.driving.frequency:g} Hz and fs/2 = {0.5 * fs:g} Hz; allowed: runs with f0 > {NOISE_BAND[1]:g} Hz")
    mass = scene.mass * scene.n_particles
    transient = scene.run.transient
    forces = force_response(series, fs, mass, transient, band, blocks)
    data = read_acquisitions([path])
    lfo = analyze(data.signals, data.fs, data.f0, scene=scene, acquisitions=data.names, route="particles")
    start = first_sample_after(transient, fs)
    sos = butter(4, list(band), btype="band", fs=fs, output="sos")
    power = np.gradient(series["plate_energy_in"], 1.0 / fs)
    force = np.gradient(series["plate_impulse_z"], 1.0 / fs)
    mean_force = float(force[start:].mean())
    mean_power = float(power[start:].mean())
    p_in, f_p, mom, zeta = (sosfiltfilt(sos, x)[start:] for x in (power, force, series["momentum_z"], series["z_cm"]))

    def fit(k):
        design = np.column_stack([-zeta[k], -mom[k]])
        coef, *_ = np.linalg.lstsq(design, p_in[k], rcond=None)
        a, b = coef
        energy = np.mean(mom[k] ** 2) / mass
        omega = math.sqrt(np.mean(mom[k] ** 2) / np.mean(zeta[k] ** 2)) / mass
        r = RAYLEIGH * np.mean(f_p[k] * p_in[k]) / (mean_force * energy)
        r_a = RAYLEIGH * np.mean(f_p[k] * -a * zeta[k]) / (mean_force * energy)
        r_b = RAYLEIGH * np.mean(f_p[k] * -b * mom[k]) / (mean_force * energy)
        r2 = 1.0 - np.var(p_in[k] - design @ coef) / np.var(p_in[k])
        return np.array([a, b, math.degrees(math.atan2(omega * mass * b, a)), r, r_a, r_b, r2, omega,
                         a * np.std(zeta[k]), b * np.std(mom[k])])

    whole = fit(slice(None))
    err = np.array([fit(k) for k in np.array_split(np.arange(len(zeta)), blocks)]).std(axis=0, ddof=1) / np.sqrt(blocks)
    keys = ("a", "b", "phase_deg", "r", "r_a", "r_b", "r2", "omega", "a_sigma", "b_sigma")
    row = {k: float(v) for k, v in zip(keys, whole)} | {k + "_err": float(v) for k, v in zip(keys, err)}
    tau = lfo.tau_s
    noise = butter(4, list(NOISE_BAND), btype="band", fs=fs, output="sos")
    p_hf, f_hf = (sosfiltfilt(noise, x)[start:] for x in (power, force))
    per_impulse = float(np.dot(p_hf, f_hf) / np.dot(f_hf, f_hf))
    b_response = row["b"] + per_impulse * 2.0 / tau
    row |= {"per_impulse": per_impulse, "b_response": b_response, "b_response_err": row["b_err"],
            "phase_response_deg": math.degrees(math.atan2(row["omega"] * mass * b_response, row["a"]))}
    return row | {"a0": scene.driving.amplitude, "tau": tau, "f_lfo": lfo.f_lfo_hz, "gamma_walls": forces.walls.rate,
                  "gamma_plate": forces.plate.rate, "k_plate": forces.plate.stiffness, "plate_gas": 2.0 / tau - forces.walls.rate,
                  "mean_power": mean_power, "mean_force": mean_force, "mass": mass}


def continuum_row(scene, mu_w: float, progress: bool = False, epsilon: float = 1e-4) -> dict:
    """The same numbers for the scene's moving-plate continuum's Floquet LFO (module docstring), SI.

    The grid and the steps per period are the scene's (``continuum.cells``, ``continuum.steps_per_period``);
    ``epsilon``: the finite-difference step of :func:`linear_stability.mode_forces.floquet_band_components`.
    """
    from hydro.fv_operator import P_MOTION, P_OMEGA, P_VPLATE
    from hydro.model import ContinuumModel
    from linear_stability.mode_forces import floquet_band_components
    from linear_stability.plate_frame_lfo import plate_frame_lfo, scene_config

    model = ContinuumModel.from_scene(scene, wall_friction=mu_w)
    pf = plate_frame_lfo(scene, model, progress=progress, **scene_config(scene))
    pm, y_star, mode = pf.period_map, pf.state.state, pf.lfo
    op = pm.op
    h, mom, area = op.grid.spacings, op.momentum_slice, scene.area
    par = op.params

    def quantities(t, y):
        d = op.diagnostics(t, y)
        v_plate = par[P_MOTION] * par[P_VPLATE] * math.cos(par[P_OMEGA] * t)
        return np.array([area * (d["q"][0] + v_plate * d["momentum_flux"][0]), area * d["momentum_flux"][0],
                         area * float(np.dot(h, y[mom])), op.z_cm(y)])

    means, y = np.zeros(4), y_star.copy()
    for j in range(pm.steps_per_period):
        means += quantities(j * pm.h, y) / pm.steps_per_period
        y = pm.step(y, j)
    p_in, f_p, p_hat, z_hat = floquet_band_components(pm, y_star, mode, quantities, epsilon)
    lam = mode.eigenvalue
    mass = scene.mass * op.mass(y_star) * area
    a, b = np.linalg.solve(np.array([[-z_hat.real, -p_hat.real], [-z_hat.imag, -p_hat.imag]]), [p_in.real, p_in.imag])
    omega = lam.imag

    def mean_product(x, y):
        return 0.5 * float(np.real(x * np.conj(y)))

    energy = mean_product(p_hat, p_hat) / mass
    scale = RAYLEIGH / (means[1] * energy)
    k_plate = pf.forces.plate[0] * mass
    return {"a0": scene.driving.amplitude, "mu_w": mu_w, "a": float(a), "b": float(b),
            "phase_deg": math.degrees(math.atan2(omega * mass * b, a)),
            "phase_mode_deg": math.degrees(float(np.angle(p_in / -z_hat))),
            "r": scale * mean_product(f_p, p_in), "r_a": scale * mean_product(f_p, -a * z_hat),
            "r_b": scale * mean_product(f_p, -b * p_hat), "omega": float(omega), "tau": 1.0 / mode.decay_rate,
            "f_lfo": mode.frequency, "gamma_walls": pf.forces.walls[1], "gamma_plate": pf.forces.plate[1],
            "gamma_lid": pf.forces.lid[1], "k_plate": k_plate, "plate_gas": pf.forces.plate[1] + pf.forces.lid[1],
            "mean_power": float(means[0]), "mean_force": float(means[1]), "mass": float(mass),
            "periods": pf.state.periods, "converged": bool(pf.state.converged)}


def _fmt(row, key, scale=1.0, fmt="{:.3g}"):
    text = fmt.format(scale * row[key])
    return text + (f" ± {fmt.replace('+', '').format(scale * row[key + '_err'])}" if key + "_err" in row else "")


def table(rows) -> str:
    head = ("| a0 (mm) | route | a (W/m) | b (W s/(kg m)) | a σ_ζ, b σ_P (mW) | R² | a/⟨P_in⟩ (1/mm) | φ vs −ζ (°) | "
            "u (m/s) | b_resp | φ_resp (°) | "
            "r (1/s) | r_a | r_b | 2/τ (1/s) | plate + gas (1/s) | γ_plate (1/s) | ⟨P_in⟩ (W) | ⟨F_plate⟩/Mg |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    g = 9.81
    for route, r in rows:
        sig = (f"{1e3 * r['a_sigma']:.2f}, {1e3 * r['b_sigma']:.2f}" if "a_sigma" in r else "—")
        lines.append(f"| {1e3 * r['a0']:g} | {route} | {_fmt(r, 'a')} | {_fmt(r, 'b', fmt='{:.3g}')} | {sig} "
                     f"| {_fmt(r, 'r2', fmt='{:.2f}') if 'r2' in r else '—'} | {1e-3 * r['a'] / r['mean_power']:.3f} "
                     f"| {_fmt(r, 'phase_deg', fmt='{:.1f}')} "
                     + (f"| {r['per_impulse']:.3f} | {_fmt(r, 'b_response', fmt='{:.3g}')} | {r['phase_response_deg']:.1f} "
                        if "per_impulse" in r else "| — | (= b) | (= φ) ") +
                     f"| {_fmt(r, 'r', fmt='{:+.1f}')} | {_fmt(r, 'r_a', fmt='{:+.1f}')} | {_fmt(r, 'r_b', fmt='{:+.1f}')} "
                     f"| {2.0 / r['tau']:.1f} | {r['plate_gas']:+.1f} | {r['gamma_plate']:+.1f} "
                     f"| {r['mean_power']:.3g} | {r['mean_force'] / (r['mass'] * g):.3f} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", nargs=3, required=True, metavar="RUN.h5",
                    help="the F = 12 particle runs at a0 = 1, 2, 4 mm (module docstring: how they are made)")
    ap.add_argument("--cache", default=str(provenance.REPOSITORY / "out" / "plate_heating_phase.json"),
                    help="continuum rows, cached and resumed (default: %(default)s)")
    ap.add_argument("--report", default=str(Path(__file__).resolve().parent / "results" / "plate_heating_phase.md"),
                    help="the page to write (default: %(default)s)")
    args = ap.parse_args(argv)
    from lfo.core.scene import Scene
    from stroke_dependence import stroke_scene      # a0 at the scene's a0 f0 (the study beside this one)

    record = provenance.stamp()
    started = time.time()
    cache = Path(args.cache)
    stored = json.loads(cache.read_text()) if cache.exists() else {}
    rows = []
    base = Scene.default()
    for (a0, mu_w), run in zip(CASES, args.runs):
        rows.append(("particles", particle_row(run)))
        key = f"{a0:g} {mu_w:g}"
        if key not in stored:
            stored[key] = continuum_row(stroke_scene(base, a0), mu_w)
            cache.parent.mkdir(parents=True, exist_ok=True)
            cache.write_text(json.dumps(stored, indent=1))
        rows.append(("continuum", stored[key]))
    text = (f"F = 12, fixed a0 f0; particles: 60 s runs {', '.join(args.runs)} (transient cut); continuum: the "
            f"scene's moving plate with μ_w {', '.join(f'{c[1]:g}' for c in CASES)}; γ_a = 5/3; "
            f"{time.time() - started:.0f} s wall\n\n" + table(rows) + "\n")
    print(text)
    provenance.write_markdown(args.report, "Does the plate heat the column in phase with the compression?", text, record)
    print(f"wrote {args.report}")


if __name__ == "__main__":
    main()
