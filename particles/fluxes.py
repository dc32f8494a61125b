"""Energy and momentum exchanged with the plate, the side walls and the lid.

A particle run file holds, summed exactly over collisions by the event loop
(:mod:`particles.simulate`), the cumulative energy given to the grains by the plate and
lost at the side walls, the lid and in pair collisions (J), and the vertical impulse of the
plate, the side walls and the lid (N s). Over a window [t0, t1] after the transient:

- plate energy flux per unit plate area  J_plate = Δplate_energy_in / (Δt A), W/m^2,
  A = Lx Ly: the bottom energy input a continuum model is held against (docs/physics.md §4.10);
- side-wall dissipated power  P_wall = Δwall_energy_loss / Δt (W), and per unit length of
  the wall perimeter 2 (Lx + Ly): P_wall / perimeter = ∫ q_wall(z) dz (W/m), the height
  integral of the wall's loss per unit wall area; the continuum's Q_side per unit volume
  integrates to the same (4/L) ∫ q_wall dz A;
- pair dissipation P_pair and lid dissipation P_lid (W), and the side walls' share
  P_wall / (P_wall + P_pair + P_lid) of all dissipation;
- the share of the weight N m g carried by each boundary: (ΔJ / Δt) / (N m g); with side
  walls of friction μ_w the walls carry part of the weight (a Janssen-like effect), without
  friction exactly none;
- balance residuals, which are round-off for a correct engine:
  energy  [ΔE − (Δplate_energy_in − Δlosses)] / Δplate_energy_in, E = kinetic_energy +
  N m g z_cm (translational, rotational and potential energy);
  momentum  [ΔP_z − (ΔJ_plate + ΔJ_wall + ΔJ_lid − N m g Δt)] / (N m g Δt).
  The shares need not add up to 1 exactly: they add up to 1 + ΔP_z / (N m g Δt).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from lfo.core.errors import RunFileError
from lfo.core.runfile import RunFile
from particles.simulate import FLUX_SERIES

#: Run-file series that :func:`run_fluxes` reads (docs/interfaces.md, particles).
FLUX_NAMES = (*FLUX_SERIES, "momentum_z", "kinetic_energy", "z_cm")


@dataclass
class WallFluxes:
    """Time-averaged fluxes of a column run over ``duration_s`` after ``transient_s`` (SI)."""

    transient_s: float
    duration_s: float
    plate_power: float                 # W, energy given by the plate
    plate_power_per_area: float        # W/m^2, per unit plate area Lx Ly
    wall_power: float                  # W, dissipated at the side walls
    wall_power_per_perimeter: float    # W/m, per unit length of the perimeter 2 (Lx + Ly)
    pair_power: float                  # W, dissipated in pair collisions
    lid_power: float                   # W, dissipated at the lid
    side_wall_share_of_dissipation: float   # wall_power / (wall + pair + lid power)
    plate_weight_share: float          # time-averaged impulse rate / (N m g)
    wall_weight_share: float
    lid_weight_share: float
    energy_residual: float             # relative to the plate's energy input
    momentum_residual: float           # relative to N m g duration_s

    def summary(self) -> dict:
        return asdict(self)


def wall_fluxes(series: dict, fs: float, scene, transient: float) -> WallFluxes:
    """Fluxes from the time series ``series`` (name -> array, SI) sampled at ``fs`` Hz."""
    t = np.arange(len(series["z_cm"])) / fs
    keep = np.flatnonzero(t >= transient)
    if keep.size < 2:
        raise RunFileError(f"fewer than two samples after the transient of {transient:g} s "
                           f"(run of {len(t) / fs:g} s); pass a shorter transient")
    a, b = keep[0], keep[-1]
    dt = float(t[b] - t[a])
    change = {name: float(values[b] - values[a]) for name, values in series.items()}
    n, m, g = scene.n_particles, scene.mass, scene.driving.gravity
    weight = float(n * m * g)
    lx, ly = scene.container.width_x, scene.container.width_y
    energy_in = change["plate_energy_in"]
    losses = change["wall_energy_loss"] + change["lid_energy_loss"] + change["pair_energy_loss"]
    energy_change = change["kinetic_energy"] + weight * change["z_cm"]
    impulse = change["plate_impulse_z"] + change["wall_impulse_z"] + change["lid_impulse_z"]
    return WallFluxes(
        transient_s=float(t[a]), duration_s=float(dt),
        plate_power=energy_in / dt,
        plate_power_per_area=energy_in / dt / (lx * ly),
        wall_power=change["wall_energy_loss"] / dt,
        wall_power_per_perimeter=change["wall_energy_loss"] / dt / (2.0 * (lx + ly)),
        pair_power=change["pair_energy_loss"] / dt,
        lid_power=change["lid_energy_loss"] / dt,
        side_wall_share_of_dissipation=change["wall_energy_loss"] / losses if losses else float("nan"),
        plate_weight_share=change["plate_impulse_z"] / dt / weight,
        wall_weight_share=change["wall_impulse_z"] / dt / weight,
        lid_weight_share=change["lid_impulse_z"] / dt / weight,
        energy_residual=(energy_change - (energy_in - losses)) / energy_in if energy_in else float("nan"),
        momentum_residual=(change["momentum_z"] - (impulse - weight * dt)) / (weight * dt))


def run_fluxes(path, transient: float | None = None) -> WallFluxes:
    """Fluxes of a column run file, its first ``transient`` s (default: the scene's) left out."""
    with RunFile(path) as rf:
        scene = rf.scene
        if scene.container.kind != "column":
            raise RunFileError(f"{str(rf.path)!r} is a {scene.container.kind!r} run; plate and "
                               "wall fluxes need a column scene")
        series = rf.required_timeseries(FLUX_NAMES)
        fs = rf.fs
    cut = scene.run.transient if transient is None else transient
    return wall_fluxes(series, fs, scene, cut)
