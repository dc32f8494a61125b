"""The package in a few calls, for scripts and notebooks (``import lfo``).

    import lfo
    scene = lfo.Scene.default().with_values({"grains.layers": 8})
    run = lfo.simulate(scene, out="f8.h5", duration=20)      # event-driven particles -> Run
    result = lfo.analyze("f8.h5")                             # or lfo.analyze(run), or a text file
    result.lfo.f_lfo_hz, result.lfo.tau_s                     # the LFOResult record (SI)
    result.plot("f8.png")
    steady = lfo.steady(scene)                                # the continuum's steady state
    modes = lfo.eigen(scene)                                  # its linear modes: the predicted LFO
    both = lfo.comparison("f8.h5")                            # particles beside the continuum

Every route returns an object whose ``.lfo`` is the common :class:`~lfo.result.LFOResult`
record and whose ``.plot(path)`` writes its figure (format from the suffix; returns the path).
The continuum calls use the main job's model (:meth:`hydro.model.ContinuumModel.main_job`, what
``lfo run`` uses) unless ``model`` is given. Each call is a thin layer over the functions
named in its docstring (docs/interfaces.md); errors are :class:`lfo.errors.UserError`
subclasses with one clear message.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo.result import LFOResult
from lfo.runfile import RunFile, final_path
from lfo.scene import Scene

__all__ = ["Analysis", "Comparison", "Eigen", "Run", "Steady", "analyze", "comparison", "eigen",
           "hydro_run", "simulate", "steady"]


def _model(model):
    """The continuum model of the API's calls: ``model``, or the main job's."""
    from hydro.model import ContinuumModel

    return ContinuumModel.main_job() if model is None else model


# ------------------------------------------------------------------ the analysis
@dataclass
class Analysis:
    """An LFO measured by the analysis pipeline (lfo.analysis): ``.lfo`` and the curves behind its plot."""

    lfo: LFOResult
    curves: object                 # lfo.analysis.Curves
    scene: Scene | None = None

    def plot(self, path) -> Path:
        """The PSD with its Langevin fit, z_CM(t) and xi(t0) (lfo.analysis_plot) written to ``path``."""
        from lfo.analysis_plot import plot_analysis

        plot_analysis(self.lfo, self.curves, path)
        return Path(path)

    def __repr__(self) -> str:
        return f"Analysis({_summary(self.lfo)})"


def analyze(source, fs: float | None = None, f0: float | None = None, scene: Scene | None = None,
            column: str | None = None, transient: float | None = None, **options) -> Analysis:
    """Measure the LFO of ``source``: a run file (its scene's transient cut), a text/CSV/NPY file of
    z_CM in m (``fs`` needed), a list of such paths (several acquisitions), or z_CM array(s) (m,
    sampled at ``fs`` Hz). ``f0`` (Hz) comes from the run file or ``scene`` when not given;
    ``options`` go to :func:`lfo.analysis.analyze_with_curves` (blocks, segment_s, ...)."""
    from lfo.analysis import analyze_with_curves
    from lfo.signal_io import read_acquisitions

    paths = _paths(source)
    if paths is None:
        if fs is None:
            from lfo.errors import AnalysisError

            raise AnalysisError("z_CM arrays need their sample rate: analyze(z, fs=HZ)")
        result, curves = analyze_with_curves(source, fs, f0, scene=scene, **options)
        return Analysis(result, curves, scene)
    data = read_acquisitions(paths, fs=fs, f0=f0, column=column, transient=transient)
    scene = scene if scene is not None else data.scene
    options.setdefault("route", data.route)
    result, curves = analyze_with_curves(data.signals, data.fs, data.f0, scene=scene,
                                         acquisitions=data.names, **options)
    return Analysis(result, curves, scene)


def _paths(source) -> list[str] | None:
    """``source`` as a list of paths, or None when it holds signals."""
    if isinstance(source, (str, os.PathLike)):
        return [os.fspath(source)]
    if isinstance(source, (list, tuple)) and source and all(isinstance(s, (str, os.PathLike)) for s in source):
        return [os.fspath(s) for s in source]
    return None


# ------------------------------------------------------------------ runs in time
class Run(os.PathLike):
    """A finished run file of a route in time (particles or continuum), usable wherever a path is.

    ``.lfo`` is its LFO measured by the analysis pipeline after the scene's transient
    (computed once, on first use; :class:`lfo.errors.AnalysisError` when the run is too short).
    """

    def __init__(self, path):
        self.path = final_path(path)
        self._analysis = None

    def __fspath__(self) -> str:
        return os.fspath(self.path)

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r})"

    @property
    def scene(self) -> Scene:
        with RunFile(self.path) as rf:
            return rf.scene

    @property
    def route(self) -> str:
        with RunFile(self.path) as rf:
            return rf.route

    @property
    def log(self) -> Path:
        """The text log beside a particle run (lfo.runlog)."""
        from lfo.runlog import log_path

        return log_path(self.path)

    def timeseries(self, name: str) -> np.ndarray:
        """A time series of the run file (``z_cm``, ``plate_z``, ...; SI), sampled at the scene's rate."""
        with RunFile(self.path) as rf:
            return rf.timeseries(name)

    def analysis(self) -> Analysis:
        if self._analysis is None:
            self._analysis = analyze(self.path)
        return self._analysis

    @property
    def lfo(self) -> LFOResult:
        return self.analysis().lfo

    def plot(self, path) -> Path:
        """The analysis figure of this run (:meth:`Analysis.plot`)."""
        return self.analysis().plot(path)

    def profiles(self):
        """Time-averaged φ(z), T(z) of a particle run with snapshots (particles.profiles.run_profiles)."""
        from particles.profiles import run_profiles

        return run_profiles(self.path)


def simulate(scene: Scene, out, duration: float | None = None, snapshots_every: int | None = None,
             progress: bool = True, **options) -> Run:
    """Event-driven particle simulation of ``scene`` for ``duration`` s (default scene.run.duration)
    into the run file ``out`` (and its log ``out.log``); ``snapshots_every`` K samples store positions
    and velocities (for :func:`comparison`, profiles, ``lfo export``). ``options``:
    :func:`particles.simulate.simulate`'s (checkpoint_interval, overwrite, resume)."""
    from particles.simulate import simulate as simulate_particles

    return Run(simulate_particles(scene, out=out, duration=duration, snapshots_every=snapshots_every,
                                  progress=progress, **options))


def hydro_run(scene: Scene, out, duration: float | None = None, noise: bool = False, model=None,
              progress: bool = True, **settings) -> Run:
    """The continuum in time (:func:`hydro.simulate.simulate`; ``settings`` are its keywords: method,
    dt, theta, cells, column_height, stretch, noise_amplitude, initial, ...) into the run file ``out``."""
    from hydro.simulate import simulate as simulate_continuum

    return Run(simulate_continuum(scene, out, duration=duration, noise=noise, model=_model(model),
                                  progress=progress, **settings))


# ------------------------------------------------------------------ the continuum's steady state and modes
@dataclass
class Eigen:
    """The continuum's linear modes (linear_stability.modes.ContinuumModes) and the LFO they predict:
    the LFO mode as a Langevin oscillator, driven by the fluctuating-hydrodynamics noise."""

    modes: object
    lfo: LFOResult

    def plot(self, path, count: int = 6) -> Path:
        """Mode shapes δφ(z), δT(z), |δu(z)| of the ``count`` leading modes (as ``lfo eigen --plot``)."""
        from lfo.commands.eigen import _plot

        _plot(self.modes, count, path)
        return Path(path)

    def __repr__(self) -> str:
        return f"Eigen({_summary(self.lfo)})"


def eigen(scene: Scene, model=None, steady=None, **options) -> Eigen:
    """Linear modes of the continuum's steady state (``steady``: a :class:`Steady` or
    hydro.steady.SteadyState to reuse) and the predicted LFO record (linear_stability.modes:
    continuum_modes, predicted_spectrum, predicted_result). ``options``: continuum_modes' (cells, guesses)."""
    from linear_stability.modes import continuum_modes, predicted_result, predicted_spectrum

    state = steady.state if isinstance(steady, Steady) else steady
    modes = continuum_modes(scene, _model(model), steady=state, **options)
    return Eigen(modes, predicted_result(modes, predicted_spectrum(modes)))


@dataclass
class Steady:
    """The continuum's steady Leidenfrost state (hydro.steady.SteadyState as ``.state``).

    ``.lfo`` is the LFO its linear modes predict (:func:`eigen` on this state, computed on first use).
    """

    state: object
    scene: Scene
    model: object
    _eigen: Eigen | None = field(default=None, repr=False)

    @property
    def z_cm(self) -> float:
        """Centre-of-mass height above the plate (m)."""
        return self.state.z_cm

    def summary(self) -> dict:
        return self.state.summary()

    def eigen(self) -> Eigen:
        if self._eigen is None:
            self._eigen = eigen(self.scene, self.model, steady=self.state)
        return self._eigen

    @property
    def lfo(self) -> LFOResult:
        return self.eigen().lfo

    def plot(self, path) -> Path:
        """φ(z) and T(z) (as ``lfo hydro steady --plot``)."""
        from lfo.commands.hydro import _plot

        _plot(self.state, path)
        return Path(path)


def steady(scene: Scene, model=None, **options) -> Steady:
    """The continuum's steady state of ``scene`` (hydro.steady.steady; ``options``: cells, grid)."""
    from hydro.steady import steady as solve

    model = _model(model)
    return Steady(solve(scene, model, **options), scene, model)


# ------------------------------------------------------------------ particles against continuum
@dataclass
class Comparison:
    """One particle run beside the continuum of its scene (lfo.compare.Comparison as ``.comparison``)."""

    comparison: object

    @property
    def particles(self) -> LFOResult | None:
        """The particles' measured LFO (None when the run is too short; ``.notes`` say why)."""
        return self.comparison.particle_lfo

    @property
    def continuum(self) -> LFOResult:
        """The continuum's predicted LFO (its linear modes)."""
        return self.comparison.continuum_lfo

    @property
    def rows(self) -> dict:
        """{key: row dict (particles, continuum, relative_difference, target, within_target)}."""
        return self.comparison.to_dict()["rows"]

    @property
    def notes(self) -> list[str]:
        return self.comparison.notes

    def to_dict(self) -> dict:
        return self.comparison.to_dict()

    def plot(self, path) -> Path:
        """Profiles and spectra of both (as ``lfo compare --plot``)."""
        from lfo.compare_plot import plot_comparison

        plot_comparison(self.comparison, path)
        return Path(path)


def comparison(run, model=None, **options) -> Comparison:
    """Compare the particle run ``run`` (a path or :class:`Run`, with snapshots) with the continuum of
    its scene (:func:`lfo.compare.compare`; ``options``: cells, grid, plate_frame, measured_walls)."""
    from lfo.compare import compare

    return Comparison(compare(os.fspath(run), model=_model(model), **options))


def _summary(r: LFOResult) -> str:
    from lfo.result import format_value

    if not r.peak_found:
        return f"no LFO: {r.reason}"
    return (f"f_LFO = {format_value(r.f_lfo_hz, r.f_lfo_err_hz, 'Hz')}, "
            f"tau = {format_value(r.tau_s, r.tau_err_s, 's')}")
