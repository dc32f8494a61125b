"""The package in a few calls, for scripts and notebooks (``import lfo``).

    import lfo
    scene = lfo.Scene.default().with_values({"grains.layers": 8})
    run = lfo.simulate(scene, out="f8.h5", duration=20)      # event-driven particles -> Run
    result = lfo.analyze("f8.h5")                             # or lfo.analyze(run), or a text file
    result.lfo.f_lfo_hz, result.lfo.tau_s                     # the LFOResult record (SI)
    result.plot("f8.png")
    state = lfo.steady(scene)                                 # the continuum's state: z_CM
    modes = lfo.eigen(scene)                                  # its LFO (Floquet; linear modes if fixed)
    both = lfo.comparison("f8.h5")                            # particles beside the continuum

Every route returns an object whose ``.lfo`` is the common :class:`~lfo.core.result.LFOResult`
record and whose ``.plot(path)`` writes its figure (format from the suffix; returns the path).
The continuum calls solve the scene's ``[continuum]`` table (:class:`lfo.core.scene.Continuum`; default the
moving plate with the full closures) through the functions the commands use
(:func:`lfo.app.continuum.scene_continuum`), so that a scene gives the same numbers here as in ``lfo hydro
steady``, ``lfo eigen``, ``lfo hydro run`` and ``lfo compare``; ``model`` replaces the table's model
(research overrides). A moving plate has no steady state and no linear modes: ``lfo.steady`` gives its
periodic state (z_CM the period mean) and ``.lfo`` its Floquet LFO; what only a fixed plate has
(``Steady.state``, ``Eigen.modes`` and their mode-shape plot) raises :class:`lfo.core.errors.UserError`
naming ``continuum.plate = "fixed"``. Each call is a thin layer over the functions
named in its docstring (docs/interfaces.md); errors are :class:`lfo.core.errors.UserError`
subclasses with one clear message.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo.core.result import LFOResult
from lfo.core.runfile import RunFile, final_path
from lfo.core.scene import Scene

__all__ = ["Analysis", "Comparison", "Eigen", "Run", "Steady", "analyze", "comparison", "eigen",
           "hydro_run", "simulate", "steady"]


# ------------------------------------------------------------------ the analysis
@dataclass
class Analysis:
    """An LFO measured by the analysis pipeline (lfo.analysis.pipeline): ``.lfo`` and the curves behind its plot."""

    lfo: LFOResult
    curves: object                 # lfo.analysis.pipeline.Curves
    scene: Scene | None = None

    def plot(self, path) -> Path:
        """The PSD with its Langevin fit, z_CM(t) and xi(t0) (lfo.analysis.plot) written to ``path``."""
        from lfo.analysis.plot import plot_analysis

        plot_analysis(self.lfo, self.curves, path)
        return Path(path)

    def __repr__(self) -> str:
        return f"Analysis({_summary(self.lfo)})"


def analyze(source, fs: float | None = None, f0: float | None = None, scene: Scene | None = None,
            column: str | None = None, transient: float | None = None, **options) -> Analysis:
    """Measure the LFO of ``source``: a run file (its scene's transient cut), a text/CSV/NPY file of
    z_CM in m (``fs`` needed), a list of such paths (several acquisitions), or z_CM array(s) (m,
    sampled at ``fs`` Hz). ``f0`` (Hz) comes from the run file or ``scene`` when not given;
    ``options`` go to :func:`lfo.analysis.pipeline.analyze_with_curves` (blocks, segment_s, ...)."""
    from lfo.analysis.pipeline import analyze_with_curves
    from lfo.analysis.signal_io import read_acquisitions

    paths = _paths(source)
    if paths is None:
        if fs is None:
            from lfo.core.errors import AnalysisError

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
    (computed once, on first use; :class:`lfo.core.errors.AnalysisError` when the run is too short).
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
        """The text log beside a particle run (lfo.core.runlog)."""
        from lfo.core.runlog import log_path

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
    """The continuum of the scene's [continuum] table in time (``model``: a hydro.model.ContinuumModel
    replacing it), integrated as ``lfo hydro run`` does (lfo.app.commands.hydro_run.run_settings: the moving
    plate on the Floquet LFO's discretisation, the fixed plate on the noise route's) by
    :func:`hydro.simulate.simulate` into the run file ``out``. ``settings`` override those defaults and take
    simulate's other keywords: method, dt, theta, refresh, cells, column_height, stretch, ramp_periods,
    noise_amplitude, heat_noise, noise_min_grains, initial, overwrite, ... A solve that cannot go on raises
    SolverError; a fresh run's unfinished ``.part`` is then removed."""
    from hydro.simulate import simulate as simulate_continuum
    from lfo.app.commands.hydro_run import RUN_OPTIONS, run_settings

    from lfo.core.errors import SolverError
    from lfo.core.runfile import part_path

    defaults, model = run_settings(scene, model, settings)
    rest = {k: v for k, v in settings.items() if k not in RUN_OPTIONS}
    try:
        return Run(simulate_continuum(scene, out, duration=duration, noise=noise, model=model, progress=progress,
                                      **{**defaults, **rest}))
    except SolverError:
        if not rest.get("resume"):             # a fresh run that cannot go on leaves nothing behind
            part_path(out).unlink(missing_ok=True)
        raise


# ------------------------------------------------------------------ the continuum's state and LFO
def _fixed_plate_only(what: str):
    """The UserError for what only the fixed plate's steady state and linear modes have."""
    from lfo.core.errors import UserError

    return UserError(f"{what} belongs to the fixed plate's steady state and linear modes; this scene's continuum "
                     "has the moving plate (periodic state, Floquet LFO): use scene.with_values("
                     "{'continuum.plate': 'fixed'})")


@dataclass
class Eigen:
    """The LFO of the scene's continuum (lfo.app.continuum.ContinuumSolution as ``.solution``): for a moving plate
    the Floquet mode of the plate frame's periodic state, for a fixed plate the linear modes of the steady
    state with the noise-driven spectrum (as ``lfo eigen`` prints them)."""

    solution: object

    @property
    def lfo(self) -> LFOResult:
        return self.solution.lfo

    @property
    def z_cm(self) -> float:
        """Mean centre-of-mass height above the plate (m; the moving plate's period mean)."""
        return self.solution.z_cm_mean_m

    @property
    def modes(self):
        """The fixed plate's linear_stability.modes.ContinuumModes (UserError for a moving plate)."""
        if self.solution.modes is None:
            raise _fixed_plate_only("Eigen.modes")
        return self.solution.modes

    @property
    def floquet(self):
        """The moving plate's linear_stability.plate_frame_lfo.PlateFrameLFO (None for a fixed plate)."""
        return self.solution.plate_frame

    def plot(self, path, count: int = 6) -> Path:
        """Mode shapes δφ(z), δT(z), |δu(z)| of the ``count`` leading modes (as ``lfo eigen --plot``;
        fixed plate only, like the command)."""
        from lfo.app.commands.eigen import _plot

        if self.solution.modes is None:
            raise _fixed_plate_only("the mode-shape plot (lfo eigen --plot)")
        _plot(self.modes, count, path)
        return Path(path)

    def __repr__(self) -> str:
        return f"Eigen({_summary(self.lfo)})"


def eigen(scene: Scene, model=None, steady=None, cells: int | None = None, guesses=None) -> Eigen:
    """The LFO of the scene's continuum, solved as every command solves it
    (:func:`lfo.app.continuum.scene_continuum`; ``lfo eigen`` prints the same record). ``model``: a
    hydro.model.ContinuumModel replacing the table's; ``steady``: a :class:`Steady` of this scene to reuse;
    ``cells``: the fixed plate's steady state on that many stretched cells instead of the plug grid;
    ``guesses``: the fixed plate's shift-invert frequencies (Hz; default 1, 3, 10, 30)."""
    from lfo.app.continuum import linear_lfo, scene_continuum

    sol = steady.solution if steady is not None else scene_continuum(scene, model, cells=cells, lfo=guesses is None)
    if sol.moving_plate:
        if guesses is not None:
            raise _fixed_plate_only(f"guesses={guesses}")
        return Eigen(sol)
    if sol.lfo is None or guesses is not None:
        sol = linear_lfo(dataclasses.replace(sol) if steady is not None else sol, guesses)
    return Eigen(sol)


@dataclass
class Steady:
    """The state of the scene's continuum (lfo.app.continuum.ContinuumSolution as ``.solution``): the steady
    Leidenfrost state of a fixed plate, the periodic state of a moving plate (its z_CM the period mean,
    its profiles those at drive phase 0), with the figures ``lfo hydro steady`` prints.

    ``.lfo`` is the continuum's LFO (:func:`eigen` on this state: the moving plate's Floquet LFO is
    solved with its state, the fixed plate's linear modes on first use).
    """

    solution: object
    _eigen: Eigen | None = field(default=None, repr=False)

    @property
    def scene(self) -> Scene:
        return self.solution.scene

    @property
    def model(self):
        """The hydro.model.ContinuumModel solved (with the side-wall friction used)."""
        return self.solution.model

    @property
    def state(self):
        """The fixed plate's hydro.steady.SteadyState (UserError for a moving plate: it has no steady state)."""
        if self.solution.steady is None:
            raise _fixed_plate_only("Steady.state")
        return self.solution.steady

    @property
    def z_cm(self) -> float:
        """Mean centre-of-mass height above the plate (m; the moving plate's period mean)."""
        return self.solution.z_cm_mean_m

    def summary(self) -> dict:
        """z_cm_mean_m and the figures of ``lfo hydro steady --json`` (lfo.app.continuum.ContinuumSolution.summary)."""
        return {"z_cm_mean_m": self.z_cm, **self.solution.summary()}

    def eigen(self) -> Eigen:
        if self._eigen is None:
            self._eigen = eigen(self.scene, steady=self)
        return self._eigen

    @property
    def lfo(self) -> LFOResult:
        return self.eigen().lfo

    def plot(self, path) -> Path:
        """φ(z) and T(z) (as ``lfo hydro steady --plot``)."""
        from lfo.app.commands.hydro import _plot

        _plot(self.solution, path)
        return Path(path)

    def __repr__(self) -> str:
        kind = "periodic" if self.solution.moving_plate else "steady"
        return f"Steady({kind}, z_CM = {1e3 * self.z_cm:.3f} mm)"


def steady(scene: Scene, model=None, cells: int | None = None) -> Steady:
    """The state of the scene's continuum, solved as ``lfo hydro steady`` solves it
    (:func:`lfo.app.continuum.scene_continuum`: a fixed plate's steady state on the table's plug grid, a moving
    plate's periodic state with its Floquet LFO). ``model``: a hydro.model.ContinuumModel replacing the
    table's; ``cells``: the fixed plate's steady state on that many stretched cells."""
    from lfo.app.continuum import scene_continuum

    return Steady(scene_continuum(scene, model, cells=cells, lfo=False))


# ------------------------------------------------------------------ particles against continuum
@dataclass
class Comparison:
    """One particle run beside the continuum of its scene (lfo.app.compare.Comparison as ``.comparison``)."""

    comparison: object

    @property
    def particles(self) -> LFOResult | None:
        """The particles' measured LFO (None when the run is too short; ``.notes`` say why)."""
        return self.comparison.particle_lfo

    @property
    def continuum(self) -> LFOResult:
        """The continuum's LFO (Floquet for a moving plate, linear modes for a fixed one)."""
        return self.comparison.continuum_lfo

    @property
    def rows(self) -> dict:
        """{key: row dict (particles, continuum, relative_difference, target, within_target)}."""
        return {r.key: r.to_dict() for r in self.comparison.rows}

    @property
    def notes(self) -> list[str]:
        return self.comparison.notes

    def to_dict(self) -> dict:
        return self.comparison.to_dict()

    def plot(self, path) -> Path:
        """Profiles and spectra of both (as ``lfo compare --plot``)."""
        from lfo.app.compare_plot import plot_comparison

        plot_comparison(self.comparison, path)
        return Path(path)


def comparison(run, scene: Scene | None = None, model=None, cells: int | None = None,
               plate_frame: bool = False, measured_walls: bool = False) -> Comparison:
    """Compare the particle run ``run`` (a path or :class:`Run`, with snapshots) with the continuum of the
    [continuum] table of ``scene`` (default: the run's own scene), as ``lfo compare --run`` does
    (:func:`lfo.app.compare.scene_comparison`). ``model``: a hydro.model.ContinuumModel replacing the table's;
    ``cells``: the fixed plate's steady state on that many stretched cells; ``plate_frame``: a fixed plate's
    comparison with the moving plate's rows beside; ``measured_walls``: μ_w calibrated on this run's side
    walls (``continuum.wall_friction = "measured"`` with the run as calibration_run)."""
    from lfo.app.compare import run_scene, scene_comparison

    path = os.fspath(run)
    scene = run_scene(path) if scene is None else scene
    if measured_walls:
        scene = scene.with_values({"continuum.wall_friction": "measured", "continuum.calibration_run": path})
    return Comparison(scene_comparison(path, scene, model, cells, plate_frame=plate_frame))


def _summary(r: LFOResult) -> str:
    from lfo.core.result import format_value

    if not r.peak_found:
        return f"no LFO: {r.reason}"
    return (f"f_LFO = {format_value(r.f_lfo_hz, r.f_lfo_err_hz, 'Hz')}, "
            f"tau = {format_value(r.tau_s, r.tau_err_s, 's')}")
