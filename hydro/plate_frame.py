"""The time-resolved plate over whole drive periods: the one-period map and the periodic state.

In the plate's frame (docs/physics.md §4.10, ``ContinuumModel(plate_motion=True)``) gravity is
g_eff(t) = g − a0 ω0² sin(ω0 t) and the plate is an impermeable inelastic wall at z = 0
(``bottom = "inelastic"``): energy enters only through the plate's motion, as the oscillating
gravity throws the gas against the wall. The right-hand side is periodic in t with the drive
period P = 1/f0, so the state after a whole number of periods defines the *period map*
y ↦ Φ(y) (the state at phase ω0 t = 0 mod 2π one period later). The base state of a vibrated
column is a fixed point of Φ, y* = Φ(y*) (periodic in time, not steady), and its linear modes
are the eigenvalues of DΦ(y*), the Floquet multipliers (docs/physics.md §5.2,
:mod:`linear_stability.floquet`).

Method. Φ is integrated with the linearly implicit θ-method of :mod:`hydro.numerics.theta_stepper` at
``steps_per_period`` fixed steps phase-locked to the drive (step j of every period at
t = j P / steps), every step under the positivity control of :mod:`hydro.numerics.positive_steps`
(bisection, and the mass-conserving repair of cells holding < ``vacuum_grains`` grains). The
operator is the shared :class:`hydro.fv_operator.FVOperator`; ``advection = "upwind"``
(:func:`plate_frame_model`) keeps the gas slamming back into the plate, a shock once per cycle,
free of the central scheme's overshoots. Because the steps are phase-locked, Φ is the same
function in every period, so that its fixed point and its Jacobian are well defined at the
scheme's own accuracy. Two θ, each for its job (the measurements on the default scene are in
docs/measurements.md §3.1 and ``studies/results/plate_frame_lfo.md``):

- θ = 1 (L-stable, the default) survives the start: from the fixed-wall steady state with the
  plate ramped up over ``DEFAULT_RAMP_PERIODS`` periods (:class:`PlateRamp`) it reaches the
  periodic state with no bisection and no repair. It is first order and damps an oscillation of
  angular frequency Ω by ≈ Ω² h/2 per step h: its LFO converges slowly in the step;
- θ = 1/2 (second order, no numerical damping of oscillations), started from the θ = 1 periodic
  state, is converged at 64 steps per period. Started from the fixed-wall state at full stroke,
  θ ≤ 0.6 loses positivity in the first strokes.

The linearly implicit scheme was kept (rather than writing an explicit vacuum-capable HLL
scheme) because, once started gently, it runs the default scene in a few seconds of wall time
per simulated second on 100 cells without any positivity repair (docs/measurements.md §3.1).

The periodic state (:func:`periodic_state`) is found by iterating Φ from the fixed-wall steady
state (:func:`hydro.dynamics_initial.initial_state`) until one period moves less than
``tolerance`` of the grains and of the energy: the change per period
Σ|Δn| Δz / Σ n Δz and Σ|ΔE| Δz / Σ E Δz, mass-weighted so that the near vacuum over the plug
(whose barometric modes take minutes) does not hold it back.

Column height: the open problem. The plate-frame state has a hot, dilute atmosphere over the
plug that reaches the top of a cut column, and its results depend on the cut: z_CM rises and
f_LFO falls as the cut is raised, higher still the LFO splits into two modes or no period-1
state is reached, and the full 150 mm column loses positivity in the first strokes, where the
gas is thrown against the top wall, even with the ramp (docs/measurements.md §3.2).

z_CM: in the plate frame z_CM,plate = ∫ z n dz / ∫ n dz; above the plate's mean position (the
lab frame) z_CM,lab = z_CM,plate + a0 sin(ω0 t). Over one period of equally spaced steps
Σ_j sin(2π j / steps) = 0, so the period mean of z_CM,lab is that of z_CM,plate.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hydro.dynamics_initial import initial_state
from hydro.fv_operator import P_PLATE_ACC, P_VPLATE, FVOperator
from hydro.numerics.positive_steps import PositiveSteps
from hydro.run_column import continuum_scene, run_grid
from lfo.core.errors import SceneError, SolverError
from lfo.core.progress import progress_bar

DEFAULT_STEPS_PER_PERIOD = 64
"""Fixed steps per drive period (0.28 ms on the default scene)."""
DEFAULT_TOLERANCE = 1e-6
"""Periodic state: largest change of the grains' and the energy's distribution per period."""
DEFAULT_MAX_PERIODS = 600
DEFAULT_RAMP_PERIODS = 10
"""Periods over which :func:`periodic_state` ramps the plate's acceleration up from the fixed-wall start."""


def plate_frame_model(model):
    """``model`` with the time-resolved plate: plate frame, inelastic wall, upwind advection."""
    return dataclasses.replace(model, plate_motion=True, bottom="inelastic", advection="upwind")


class PeriodMap:
    """Φ: the state at drive phase 0 mapped over one drive period (module docstring).

    Parameters
    ----------
    op : :class:`hydro.fv_operator.FVOperator` with ``model.plate_motion`` and a driving frequency > 0.
    steps_per_period : fixed θ-steps per period P = 1/f0 (step h = P / steps_per_period, s).
    theta : of :class:`hydro.numerics.theta_stepper.LinearlyImplicitStepper`, with a fresh Jacobian every step, so
        that every call is a function of y alone (what the Floquet modes need).
    The finite-difference scale of the Jacobians is ``op.state_scale`` of the first state mapped (or
    of the state given to :meth:`fix_scale`); the steps are those of
    :class:`hydro.numerics.positive_steps.PositiveSteps` with its defaults.
    """

    def __init__(self, op: FVOperator, steps_per_period: int = DEFAULT_STEPS_PER_PERIOD, theta: float = 1.0):
        if not op.model.plate_motion:
            raise SceneError("the period map needs model.plate_motion = True (the plate frame)")
        f0 = op.scene.driving.frequency
        if not f0 > 0.0:
            raise SceneError(f"driving.frequency = {f0!r} Hz is not allowed for the period map; use > 0")
        if int(steps_per_period) != steps_per_period or steps_per_period < 4:
            raise SceneError(f"steps_per_period = {steps_per_period!r} is not allowed; use an integer >= 4")
        self.op = op
        self.period = 1.0 / f0
        self.steps_per_period = int(steps_per_period)
        self.h = self.period / self.steps_per_period
        self.theta = float(theta)
        self._scale = None
        self._steps = None
        self.periods = 0

    def fix_scale(self, y: np.ndarray) -> np.ndarray:
        """The Jacobians' component scale: ``op.state_scale(y)`` unless a state was mapped (or fixed) before."""
        if self._scale is None:
            self._scale = self.op.state_scale(y)
        return self._scale

    def _positive_steps(self, y: np.ndarray) -> PositiveSteps:
        if self._steps is None:
            stepper = self.op.theta_stepper(self.fix_scale(y), self.theta, 1)
            self._steps = PositiveSteps(self.op, stepper)
        return self._steps

    @property
    def scale(self) -> np.ndarray | None:
        """The component scale of the Jacobian differences (set by the first state mapped)."""
        return self._scale

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """Φ(y): the state one period after phase 0 (a new array)."""
        return self.cycle(y)[0]

    def cycle(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Φ(y), z_CM in the plate frame at the start of each of the period's steps, m)."""
        z = np.empty(self.steps_per_period)
        for j in range(self.steps_per_period):
            z[j] = self.op.z_cm(y)
            y = self.step(y, j)
        self.periods += 1
        return y, z

    def step(self, y: np.ndarray, j: int) -> np.ndarray:
        """The state after step j (0 … steps_per_period − 1) of a period, from the state y before it."""
        return self._positive_steps(y).advance(j * self.h, y, self.h)

    def cost(self) -> dict:
        """Steps, rejected (bisected) steps, vacuum repairs and the grains they restored, Jacobians."""
        s = self._steps
        if s is None:
            return {"periods": 0}
        return {"periods": self.periods, "steps": s.substeps, "rejected_steps": s.rejected,
                "vacuum_repairs": s.repairs, "vacuum_repaired_grains": s.repaired_grains,
                "jacobians": s.stepper.evaluations}


class PlateRamp:
    """The plate's stroke a0 grown linearly from 0 over ``periods`` drive periods (start-up).

    ``apply(t)`` sets the operator's plate acceleration a0 ω0² and plate speed a0 ω0 (with which the
    gas slips past the side walls) to factor(t) times their values, factor(t) = min(1, t f0 / periods)
    (t the absolute time, s; 1 for ``periods`` = 0); ``restore()`` puts the full values back. Shared
    by :func:`periodic_state` and :func:`hydro.simulate.simulate`.
    """

    RAMPED = (P_PLATE_ACC, P_VPLATE)

    def __init__(self, op: FVOperator, periods: float):
        if not periods >= 0.0:
            raise SceneError(f"ramp_periods = {periods!r} is not allowed; use >= 0")
        self.op, self.full = op, op.params[list(self.RAMPED)].copy()
        self.duration = periods / op.scene.driving.frequency if periods > 0.0 else 0.0

    def factor(self, t: float) -> float:
        return 1.0 if self.duration == 0.0 else min(1.0, max(t, 0.0) / self.duration)

    def apply(self, t: float) -> None:
        self.op.params[list(self.RAMPED)] = self.full * self.factor(t)

    def restore(self) -> None:
        self.op.params[list(self.RAMPED)] = self.full


@dataclasses.dataclass
class PeriodicState:
    """The periodic state of the plate-frame continuum and how it was reached (SI).

    ``state``: y* at drive phase 0; ``cycle_z_cm``: z_CM,plate over its last period (at the
    steps); ``strobe_z_cm``, ``mean_z_cm``, ``change``: per period of the iteration, z_CM at
    phase 0, the period mean of z_CM (lab = plate frame, module docstring) and the change of
    the state (the larger of the grain and energy measures).
    """

    state: np.ndarray
    cycle_z_cm: np.ndarray
    strobe_z_cm: np.ndarray
    mean_z_cm: np.ndarray
    change: np.ndarray
    converged: bool

    @property
    def z_cm_mean(self) -> float:
        """Time-averaged z_CM above the plate's mean position (m)."""
        return float(self.mean_z_cm[-1])

    @property
    def periods(self) -> int:
        return int(self.change.size)


def period_change(op: FVOperator, y_old: np.ndarray, y_new: np.ndarray) -> float:
    """max(Σ|Δn| Δz / Σ n Δz, Σ|ΔE| Δz / Σ E Δz): the share of grains and energy moved (dimensionless)."""
    w = op.grid.widths
    n_old, n_new = y_old[op.n_slice], y_new[op.n_slice]
    E_old, E_new = y_old[op.energy_slice], y_new[op.energy_slice]
    return float(max(np.dot(np.abs(n_new - n_old), w) / np.dot(n_old, w),
                     np.dot(np.abs(E_new - E_old), w) / np.dot(E_old, w)))


def periodic_state(period_map: PeriodMap, y0: np.ndarray | None = None, tolerance: float = DEFAULT_TOLERANCE,
                   max_periods: int = DEFAULT_MAX_PERIODS, ramp_periods: int = DEFAULT_RAMP_PERIODS, progress: bool = True) -> PeriodicState:
    """Iterate Φ from ``y0`` (default: the fixed-wall steady state) until a period changes < ``tolerance``.

    Over the first ``ramp_periods`` periods the plate's acceleration a0 ω0² grows linearly to
    its value (:class:`PlateRamp`; period k at (k + 1)/ramp_periods of it), so that the first strokes do not throw
    the fixed-wall start against the top wall in one shock; convergence is only tested after the
    ramp. Stops unconverged after ``max_periods`` (``converged`` False, the last state kept: pass
    it as ``y0`` with ``ramp_periods=0`` to continue). A state that loses positivity raises
    :class:`lfo.core.errors.SolverError`.
    """
    if not tolerance > 0.0:
        raise SceneError(f"tolerance = {tolerance!r} is not allowed; use > 0")
    op = period_map.op
    ramp = PlateRamp(op, ramp_periods)
    y = initial_state(op)[0] if y0 is None else np.array(y0, dtype=float)
    strobe, mean, change = [], [], []
    z_cycle = np.empty(0)
    converged = False
    with progress_bar(total=max_periods, unit="period", disable=not progress, desc="periodic state") as bar:
        for k in range(max_periods):
            ramp.apply((k + 1) * period_map.period)             # constant over each period of the ramp
            try:
                y_next, z_cycle = period_map.cycle(y)
            finally:
                ramp.restore()
            strobe.append(z_cycle[0])
            mean.append(float(np.mean(z_cycle)))
            change.append(period_change(op, y, y_next))
            y = y_next
            bar.update(1)
            bar.set_postfix(change=f"{change[-1]:.1e}", z_cm=f"{1e3 * mean[-1]:.3f} mm")
            if k + 1 > ramp_periods and change[-1] < tolerance:
                converged = True
                break
    if not np.all(np.isfinite(y)):
        raise SolverError("the periodic-state iteration produced a non-finite state")
    return PeriodicState(state=y, cycle_z_cm=z_cycle, strobe_z_cm=np.array(strobe), mean_z_cm=np.array(mean),
                         change=np.array(change), converged=converged)


def transfer_state(y: np.ndarray, source: FVOperator, target: FVOperator) -> np.ndarray:
    """A state of ``source`` on the grid of ``target`` (same scene and height): a start for grid sequencing.

    ln n and ln T (and ln T_z of a two-temperature source) are interpolated linearly between cell centres
    (constant beyond the end centres), u between faces (0 at the walls); n (and E, T unchanged) is then
    scaled to the column's mass. A two-temperature target of a one-temperature source gets T_z = T.
    """
    if abs(source.grid.height - target.grid.height) > 1e-12 * target.grid.height:
        raise SceneError(f"transfer_state needs the same column height, not {source.grid.height!r} and "
                         f"{target.grid.height!r} m")
    n, u, T = source.fields(y)
    zs, zt = source.grid.centres, target.grid.centres
    n_t = np.exp(np.interp(zt, zs, np.log(n)))
    T_t = np.exp(np.interp(zt, zs, np.log(T)))
    u_t = np.interp(target.grid.faces[1:-1], source.grid.faces, u)
    n_t *= target.mass_per_area / target.grid.integrate(n_t)
    T_z = None
    if target.z_energy_slice is not None:
        T_z = np.exp(np.interp(zt, zs, np.log(source.vertical_temperature(y))))
    return target.state(n_t, T_t, u_t, T_z=T_z)


def plate_frame_operator(scene, model, cells: int, column_height: float, stretch: float) -> FVOperator:
    """The operator of a plate-frame run: ``plate_frame_model(model)`` on the run grid of :mod:`hydro.run_column`."""
    return FVOperator(continuum_scene(scene, column_height), plate_frame_model(model),
                      run_grid(scene, cells, stretch, column_height))

