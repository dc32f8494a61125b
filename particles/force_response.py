"""The forces of the plate and the side walls against the column's motion in the LFO band.

Newton's law for the column's total vertical momentum P(t) (``momentum_z``, kg m/s) is exact:
dP/dt = F_plate + F_walls + F_lid − M g, each force the time derivative of its cumulative
impulse series (``plate_impulse_z``, ``wall_impulse_z``, N s). Band-passed to the LFO band
(zero-phase 4th-order Butterworth, default 2–30 Hz: above the plug's slow drift, below the
drive), each boundary's force is fitted by least squares as

    F_b = −γ_b P − k_b (z_CM − ⟨z_CM⟩),

γ_b in 1/s, k_b in N/m. What the two numbers mean:

- k_b: the force in phase with the displacement. The plate's k_plate is the gas spring as the
  plate feels it (k/M = ω² of a plug on that spring); the walls' k_walls < 0 softens it. The
  noise forces are uncorrelated with z_CM at equal times, so k_b is the response.
- γ_b: the force in phase with the momentum — the boundary's NET rate of removing LFO
  momentum: its damping minus the share of its own random forcing that is correlated with
  P. In a stationary run Σ_b γ_b = 0 exactly (d⟨P²⟩/dt = 0); γ_walls > 0 says the walls take
  the LFO's energy out, γ_plate < 0 that the plate (with the gas) puts it in. For friction
  whose own noise is weak, γ_walls is the friction's damping rate.

R² is the share of each force's band variance the fit explains; standard errors are the
scatter of the fit over ``blocks`` consecutive blocks, divided by √blocks. The continuum's
counterparts: :func:`hydro.wall_friction.friction_rate_per_mu` (γ_walls per unit μ_w).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt

from lfo.core.errors import AnalysisError, RunFileError
from lfo.core.runfile import RunFile
from lfo.core.sampling import first_sample_after

DEFAULT_BAND = (2.0, 30.0)
"""Hz; the LFO band of the fit."""
DEFAULT_BLOCKS = 8
BOUNDARIES = {"plate": "plate_impulse_z", "walls": "wall_impulse_z"}
"""Boundary name → its cumulative impulse series."""
SERIES = (*BOUNDARIES.values(), "momentum_z", "z_cm")


@dataclass(frozen=True)
class BoundaryResponse:
    """The fit F_b = −γ_b P − k_b (z − ⟨z⟩) of one boundary (SI)."""

    rate: float                    # γ_b, 1/s
    rate_err: float
    stiffness: float               # k_b, N/m
    stiffness_err: float
    r2: float                      # explained share of F_b's band variance


@dataclass(frozen=True)
class ForceResponse:
    """Plate and side-wall responses in the band ``band_hz``; ``mass`` = N m (kg)."""

    plate: BoundaryResponse
    walls: BoundaryResponse
    mass: float
    band_hz: tuple[float, float]
    duration_s: float

    def summary(self) -> dict:
        return asdict(self)


def force_response(series: dict, fs: float, mass: float, transient: float, band=DEFAULT_BAND,
                   blocks: int = DEFAULT_BLOCKS) -> ForceResponse:
    """The fits on ``series`` (the :data:`SERIES` arrays, SI, at ``fs`` Hz) after ``transient`` s;
    ``mass``: the column's mass N m (kg)."""
    lo, hi = band
    if not 0.0 < lo < hi < 0.5 * fs:
        raise AnalysisError(f"force response band {lo:g}–{hi:g} Hz is not allowed; need 0 < low < high < fs/2 = {fs / 2:g} Hz")
    start = first_sample_after(transient, fs)
    n = len(series["z_cm"]) - start
    if n < blocks * fs / lo:
        raise AnalysisError(f"{n / fs:.3g} s after the transient are too short for the force response: "
                            f"need {blocks} blocks of at least 1/{lo:g} Hz")
    sos = butter(4, [lo, hi], btype="band", fs=fs, output="sos")

    def band_passed(x):
        return sosfiltfilt(sos, x)[start:]

    design = np.column_stack([-band_passed(series["momentum_z"]), -band_passed(series["z_cm"])])
    pieces = np.array_split(np.arange(n), blocks)
    fits = {}
    for name, impulse in BOUNDARIES.items():
        force = band_passed(np.gradient(series[impulse], 1.0 / fs))
        coef, r2 = _fit(design, force)
        err = np.array([_fit(design[k], force[k])[0] for k in pieces]).std(axis=0, ddof=1) / np.sqrt(blocks)
        fits[name] = BoundaryResponse(rate=float(coef[0]), rate_err=float(err[0]), stiffness=float(coef[1]),
                                      stiffness_err=float(err[1]), r2=r2)
    return ForceResponse(plate=fits["plate"], walls=fits["walls"], mass=float(mass),
                         band_hz=(float(lo), float(hi)), duration_s=n / fs)


def _fit(design: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, float]:
    coef, *_ = np.linalg.lstsq(design, target, rcond=None)
    return coef, float(1.0 - np.var(target - design @ coef) / np.var(target))


def run_force_response(path, transient: float | None = None, band=DEFAULT_BAND) -> ForceResponse:
    """:func:`force_response` of a column run with side walls (the scene's transient unless given)."""
    with RunFile(path) as rf:
        scene = rf.scene
        if scene.container.kind != "column" or scene.container.lateral != "walls":
            raise RunFileError(f"{str(rf.path)!r} has no side walls (a {scene.container.kind!r} run with "
                               f"lateral = {scene.container.lateral!r}); the force response needs them")
        series = rf.required_timeseries(SERIES)
        fs = rf.fs
    return force_response(series, fs, scene.mass * scene.n_particles,
                          scene.run.transient if transient is None else transient, band)
