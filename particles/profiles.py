"""Time-averaged height profiles of a particle run, from its snapshots.

In the plate's mean frame (z = 0 at the plate's mean position), with bins of height dz:

- packing fraction  phi(z) = <N_bin> (pi d^3 / 6) / (A dz)   (grain centres counted per bin);
- granular temperature  T(z) = m <|v - u_k(z)|^2> / 3   (J), u_k(z) the bin's mean velocity
  in the same snapshot k, with the n_k − 1 of each snapshot's bin in the denominator (unbiased
  for Maxwellian grains about a mean that is uniform across the bin): the kinetic temperature
  that the continuum's T is. Coherent motion (the plug's LFO, its response at f0) is the
  continuum's u, not its T; ``temperature_total`` = m <|v − <v>(z)|^2> / 3, about the bin's
  time-averaged velocity, keeps it. ``temperature_z`` and ``temperature_xy`` split the local
  T into its vertical and (mean) horizontal components, T = (T_z + 2 T_xy) / 3; their ratio
  shows how far the gas is from the isotropy the continuum assumes;
- the density maximum's height (:mod:`lfo.analysis.density_maximum`: the centroid of the top decile, with
  its standard error from BLOCKS contiguous blocks of snapshots) and value, and z_CM of the
  averaged profile.

A profile with its maximum well above the plate over a dilute region is the granular
Leidenfrost state (paper, section III; docs/physics.md §2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo.analysis.density_maximum import block_error, density_maximum
from lfo.core.errors import RunFileError
from lfo.core.runfile import RunFile

#: Bin height in grain diameters.
DEFAULT_BIN_DIAMETERS = 0.25
#: phi_max / phi_gas above which the profile counts as a density inversion.
INVERSION_RATIO = 2.0
#: Contiguous blocks of snapshots for the density maximum's standard error.
BLOCKS = 10


@dataclass
class Profiles:
    """Time-averaged profiles (SI): bin centres z, phi(z), T(z), and their summary."""

    z: np.ndarray
    phi: np.ndarray
    temperature: np.ndarray          # local kinetic T (module docstring), J
    temperature_z: np.ndarray        # its vertical component m <(v_z − u_z)^2>, J
    temperature_xy: np.ndarray       # its horizontal component m <(v_x − u_x)^2 + (v_y − u_y)^2> / 2, J
    temperature_total: np.ndarray    # m <|v − <v>(z)|^2> / 3 about the time average, J
    snapshots: int
    transient_s: float
    plate_top: float      # a0, the plate's highest position (m)
    diameter: float       # d (m)
    mgd: float            # m g d (J), the unit of T in the summary
    z_density_max_err: float | None = None   # m, standard error from blocks of snapshots

    @property
    def z_density_max(self) -> float:
        """Height (m) of the density maximum: the top decile's centroid (lfo.analysis.density_maximum)."""
        return density_maximum(self.z, self.phi).z

    @property
    def phi_max(self) -> float:
        return float(self.phi.max())

    @property
    def z_cm(self) -> float:
        return float(np.sum(self.z * self.phi) / np.sum(self.phi))

    @property
    def phi_gas(self) -> float:
        """The lowest phi between the plate's highest position (z = a0) and the density maximum."""
        between = (self.z >= self.plate_top) & (self.z <= self.z_density_max)
        return float(self.phi[between].min()) if between.any() else self.phi_max

    @property
    def is_leidenfrost(self) -> bool:
        """A density inversion: the maximum stands at least one diameter above the plate's
        highest position, over a region at least INVERSION_RATIO times less dense."""
        return (self.z_density_max > self.plate_top + self.diameter
                and self.phi_max > INVERSION_RATIO * self.phi_gas)

    def summary(self) -> dict:
        i = int(np.argmax(self.phi))
        return {"z_density_max": self.z_density_max, "z_density_max_err": self.z_density_max_err, "phi_max": self.phi_max, "z_cm": self.z_cm,
                "phi_gas": self.phi_gas, "is_leidenfrost": self.is_leidenfrost,
                "T_at_max_over_mgd": float(self.temperature[i] / self.mgd),
                "anisotropy_at_max": float(self.temperature_z[i] / self.temperature_xy[i]),
                "snapshots": self.snapshots, "transient_s": self.transient_s}


def height_profiles(positions: np.ndarray, velocities: np.ndarray, scene,
                    bin_height: float | None = None) -> Profiles:
    """Profiles from snapshots: positions and velocities of shape (k, N, 3), SI units."""
    k = positions.shape[0]
    if k == 0:
        raise RunFileError("no snapshots to average: run `lfo particles` with --snapshots K")
    d = scene.grains.diameter
    dz = DEFAULT_BIN_DIAMETERS * d if bin_height is None else bin_height
    z = positions[..., 2].ravel()
    v = velocities.reshape(-1, 3)
    top = max(float(z.max()), -scene.driving.amplitude) + dz
    edges = np.arange(-scene.driving.amplitude, top + dz, dz)
    index = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, len(edges) - 2)
    bins = len(edges) - 1
    group = np.repeat(np.arange(k), positions.shape[1]) * bins + index      # (snapshot, bin)
    n_k = np.bincount(group, minlength=k * bins).astype(float)              # grains of each bin in each snapshot
    count = n_k.reshape(k, bins).sum(axis=0)
    degrees = count - np.count_nonzero(n_k.reshape(k, bins), axis=0)        # Σ (n_k − 1) over the occupied k
    local = _fluctuation_sums(group, v, n_k).reshape(k, bins, 3).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):       # empty bins: NaN
        total = _fluctuation_sums(index, v, count) / count[:, None]
        local /= degrees[:, None]
    m = scene.mass
    grain_phi = (math.pi * d**3 / 6.0) / (scene.area * dz)
    phi = count / k * grain_phi
    blocks = np.array_split(n_k.reshape(k, bins), min(BLOCKS, k))
    block_phi = np.array([b.mean(axis=0) * grain_phi for b in blocks])
    centres = 0.5 * (edges[:-1] + edges[1:])
    return Profiles(z=centres, phi=phi, temperature=m * local.mean(axis=1),
                    temperature_z=m * local[:, 2], temperature_xy=m * local[:, :2].mean(axis=1),
                    temperature_total=m * total.mean(axis=1), snapshots=k, transient_s=0.0,
                    plate_top=scene.driving.amplitude, diameter=d, mgd=m * scene.driving.gravity * d,
                    z_density_max_err=block_error(centres, block_phi))


def _fluctuation_sums(group: np.ndarray, v: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Per group and component, the sum of (v − the group's mean velocity)^2 (m²/s²): (groups, 3).

    ``count`` holds the members of each group 0 … groups − 1 (float), i.e. ``np.bincount(group)``.
    """
    groups = count.size
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.stack([np.bincount(group, v[:, a], minlength=groups) for a in range(3)], axis=1) / count[:, None]
    return np.stack([np.bincount(group, (v[:, a] - mean[group, a]) ** 2, minlength=groups) for a in range(3)],
                    axis=1)


def run_profiles(path, transient: float | None = None, bin_height: float | None = None) -> Profiles:
    """Profiles of a particle run file, its first ``transient`` s (default: the scene's) left out."""
    with RunFile(path) as rf:
        scene = rf.scene
        t = rf.snapshot_times
        if t.size == 0:
            raise RunFileError(f"{str(rf.path)!r} holds no snapshots; run `lfo particles` with --snapshots K")
        cut = scene.run.transient if transient is None else transient
        keep = t >= cut
        if not keep.any():
            raise RunFileError(f"{str(rf.path)!r}: no snapshot after the transient of {cut:g} s "
                               f"(last at {t[-1]:g} s)")
        positions = rf.snapshot("positions")[keep]
        velocities = rf.snapshot("velocities")[keep]
    profiles = height_profiles(positions, velocities, scene, bin_height)
    profiles.transient_s = cut
    return profiles
