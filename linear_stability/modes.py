"""The continuum's prediction of the LFO: steady state → linear modes → predicted LFOResult.

``continuum_modes(scene)`` runs :func:`hydro.steady.steady`, linearises the shared FV
operator there (:mod:`linear_stability.fv_linearised`), finds the modes near a few guess
frequencies by shift-invert (:mod:`linear_stability.eigen`) and picks the LFO by its z_CM
weight. ``predicted_result`` adds the z_CM spectrum driven by the fluctuating-hydrodynamics
noise (:mod:`linear_stability.spectrum`, :mod:`linear_stability.noise_covariance`) and
returns the route's :class:`lfo.core.result.LFOResult` (route "linear").

Stability: the steady state is linearly stable when every computed mode decays
(:attr:`ContinuumModes.stable`). A growing mode is never the LFO: the summary of an unstable
state has ``stable: false``, ``lfo: null`` and its ``growing_modes``; the LFO's spectrum and
LFOResult exist only for a stable one (:func:`predicted_spectrum` raises SolverError).

Shifts: for each guess frequency f (Hz) the complex shift 2π f (i − 0.3) (a damped
oscillation with quality factor ≈ 1.7 — the paper's LFO has Q ≈ 3), plus the real shift
−1/τ_heat for the slow non-oscillatory modes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydro.model import ContinuumModel
from hydro.steady import DEFAULT_CELLS, steady as steady_state
from lfo.core.errors import SolverError
from lfo.core.result import LFOResult
from linear_stability.eigen import Mode, lfo_mode, modes_near, slow_modes
from linear_stability.fv_linearised import DEFAULT_VACUUM_CUTOFF, FVLinearisation, fv_linear_system
from linear_stability.noise_covariance import fv_noise_covariance
from linear_stability.spectrum import PredictedSpectrum, predict_spectrum
from linear_stability.timescales import continuum_timescales

GUESS_FREQUENCIES = (1.0, 3.0, 10.0, 30.0)
"""Hz; centres of the shift-invert searches."""
MODES_PER_SHIFT = 8
SLOW_WEIGHT_FRACTION = 1e-3
"""Slow modes are listed when their z_CM weight is at least this fraction of the LFO's: the
near vacuum above the plug carries a cascade of very slow barometric modes of tiny z_CM
weight that do not move the column (docs/measurements.md §4.3)."""


@dataclass(frozen=True)
class ContinuumModes:
    """The linear modes of one scene's steady state (SI)."""

    scene: object
    model: ContinuumModel
    steady: object                 # hydro.steady.SteadyState
    linearisation: FVLinearisation
    modes: list[Mode]              # oscillatory (Im λ > 0) and real, by decreasing z_CM weight
    lfo: Mode
    timescales: dict = field(default_factory=dict)

    @property
    def slow(self) -> list[Mode]:
        """Non-oscillatory modes that move z_CM (weight ≥ SLOW_WEIGHT_FRACTION × LFO's), slowest first."""
        return [m for m in slow_modes(self.modes) if m.zcm_weight >= SLOW_WEIGHT_FRACTION * self.lfo.zcm_weight]

    @property
    def growing(self) -> list[Mode]:
        """The computed modes that do not decay (σ <= 0), fastest growing first."""
        return sorted([m for m in self.modes if not m.decays], key=lambda m: m.decay_rate)

    @property
    def stable(self) -> bool:
        """True when every computed mode decays (a linearly stable steady state, with an LFO)."""
        return not self.growing

    def summary(self, count: int = 6) -> dict:
        """JSON-ready: stability, the LFO (None when unstable), the leading, growing and slow modes,
        time scales, the steady state."""
        return {"stable": self.stable, "lfo": self.lfo.summary() if self.stable else None,
                "growing_modes": [m.summary() for m in self.growing],
                "modes": [m.summary() for m in self.modes[:count]],
                "slow_modes": [m.summary() for m in self.slow[:count]],
                "vacuum_top_m": self.linearisation.z_top, "timescales": self.timescales,
                "steady": {k: v for k, v in self.steady.summary().items() if k != "model"}}


def continuum_modes(scene, model: ContinuumModel | None = None, cells: int = DEFAULT_CELLS,
                    guesses=GUESS_FREQUENCIES, vacuum_cutoff: float = DEFAULT_VACUUM_CUTOFF,
                    steady=None, extra_shifts=()) -> ContinuumModes:
    """Steady state (or the given ``steady``), its linear modes and the LFO mode.

    ``extra_shifts``: more shifts (1/s) for the search, e.g. real ones for the slow relaxation modes
    (:mod:`linear_stability.mode_timescales`)."""
    model = model if model is not None else ContinuumModel()
    steady = steady if steady is not None else steady_state(scene, model, cells=cells)
    lin = fv_linear_system(steady.operator, steady.state, vacuum_cutoff)
    shifts = [2 * np.pi * f * (1j - 0.3) for f in guesses] + [-1.0 / scene.tau_heat] + list(extra_shifts)
    modes = modes_near(lin.system, shifts, k=MODES_PER_SHIFT)
    return ContinuumModes(scene=scene, model=model, steady=steady, linearisation=lin, modes=modes,
                          lfo=lfo_mode(modes), timescales=continuum_timescales(steady, model, scene))


def predicted_spectrum(cm: ContinuumModes, noise_amplitude: float = 1.0) -> PredictedSpectrum:
    """The z_CM spectrum of the noise-driven linear system around the LFO mode.

    Raises SolverError when a computed mode grows (no stationary spectrum exists).
    """
    growing = [m for m in cm.modes if m.decay_rate <= 0]
    if growing:
        m = growing[0]
        raise SolverError(f"the steady state is linearly unstable: a mode at {m.frequency:.4g} Hz grows at "
                          f"{-m.decay_rate:.4g} 1/s, so there is no stationary z_CM spectrum")
    Q = fv_noise_covariance(cm.linearisation, amplitude=noise_amplitude)
    return predict_spectrum(cm.linearisation.system, Q, cm.lfo)


def predicted_result(cm: ContinuumModes, spectrum: PredictedSpectrum) -> LFOResult:
    """The linear route's LFOResult: the LFO mode as a Langevin oscillator with V_T² from I_LFO."""
    mode = cm.lfo
    out = LFOResult.from_langevin(mode.omega_lfo, 2 * mode.decay_rate, spectrum.V_T2, scene=cm.scene,
                                  route="linear", sources=["hydro.steady", "linear_stability"])
    out.f_lfo_argmax_hz = spectrum.f_lfo
    out.notes.append(f"eigenvalue {mode.eigenvalue.real:.6g} + {mode.eigenvalue.imag:.6g}i 1/s; "
                     f"ring-down frequency Im(lambda)/2pi = {mode.frequency:.6g} Hz; "
                     f"f_lfo_argmax_hz is the LFO peak of the full linear-response S(omega)")
    out.notes.append("i_lfo and v_t2: Landau-Lifshitz noise in the gas, the shot noise of the plate "
                     "collisions at the plate (hydro.noise); grid-converged at first order, about 1 % "
                     "short of the limit on 400 cells (linear_stability.noise_covariance)")
    out.set_scene(cm.scene)
    return out


def predict_lfo(scene, model: ContinuumModel | None = None, cells: int = DEFAULT_CELLS) -> LFOResult:
    """The linear route in one call: steady state, LFO mode, noise-driven spectrum → LFOResult."""
    cm = continuum_modes(scene, model, cells=cells)
    return predicted_result(cm, predicted_spectrum(cm))
