"""Initial states for the time-dependent continuum.

- :func:`isothermal_column`: the exact discrete hydrostatic equilibrium of the operator at a
  uniform temperature T: u = 0 and, at every interior face k,
  −(p_k − p_{k−1})/h_k − m g (w_k n_{k−1} + (1 − w_k) n_k) = 0 with p = n T p*(φ)
  (docs/physics.md §4.1 at rest), marched upward from the plate, with n at the plate fixed by
  ∫ n dz = N/(Lx Ly). For e = 1 and no losses it is the equilibrium state; otherwise a start.
- :func:`initial_state`: the steady state (:func:`hydro.steady.steady`) of the scene under the
  model with the plate motion switched off (:func:`fixed_wall_model`), or the isothermal
  column when there is none.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import brentq

from hydro.physics import closures as cl
from hydro.fv_operator import P_E, P_G, P_PHI_C, P_PHI_F, FVOperator
from lfo.core.errors import SolverError


def isothermal_column(op: FVOperator, T: float) -> np.ndarray:
    """State vector of the discrete isothermal hydrostatic column at temperature T (J)."""
    grid, par = op.grid, op.params
    m, g, e = op.scene.mass, par[P_G], par[P_E]
    volume = math.pi * op.scene.grains.diameter ** 3 / 6.0
    n_max = par[P_PHI_C] * (1.0 - 1e-12) / volume

    def pressure(n):
        phi = volume * n
        return n * T * cl.pressure_star(phi, e, cl.chi(phi, par[P_PHI_F], par[P_PHI_C]))

    def march(n0):
        n = np.empty(grid.cells)
        n[0] = n0
        for k in range(1, grid.cells):
            w, h, below = grid.weights[k - 1], grid.spacings[k - 1], n[k - 1]
            p_below = pressure(below)
            balance = lambda x: pressure(x) - p_below + h * m * g * (w * below + (1.0 - w) * x)
            if balance(0.0) < 0.0:
                n[k] = brentq(balance, 0.0, below, xtol=1e-300, rtol=1e-15)
            else:
                n[k] = below * math.exp(-m * g * h / T)
        return n

    def excess(log_n0):
        return grid.integrate(march(math.exp(log_n0))) / op.mass_per_area - 1.0

    lo = math.log(op.mass_per_area / grid.height)  # uniform column: too little mass
    hi = math.log(n_max)
    if excess(hi) < 0.0:
        raise SolverError(f"no isothermal column at T = {T:.3g} J: even at phi_c = {par[P_PHI_C]} at the "
                          f"plate it holds less than the scene's {op.scene.n_particles} grains")
    n = march(math.exp(brentq(excess, lo, hi, xtol=1e-14)))
    if np.any(n <= 0.0):
        raise SolverError(f"isothermal column at T = {T:.3g} J empties below the lid "
                          f"(n = 0 from z = {1e3 * grid.centres[np.argmin(n > 0)]:.1f} mm); raise T")
    n *= op.mass_per_area / grid.integrate(n)
    return op.state(n, np.full(grid.cells, T))


def initial_state(op: FVOperator) -> tuple[np.ndarray, str]:
    """(state, description): the scene's initial temperature if set, else the steady state.

    ``scene.run.initial_temperature`` > 0 gives the isothermal column at that T. Otherwise the
    steady state of :func:`fixed_wall_model` on the same grid (for a two-temperature model the
    one-temperature steady state with T_z = T, a start that the run relaxes); if there is none
    (SolverError), the isothermal column at T = m (a0 ω0)², the naive plate temperature.
    """
    from hydro.steady import steady

    scene = op.scene
    if scene.run.initial_temperature > 0.0:
        T = scene.run.initial_temperature
        return isothermal_column(op, T), f"isothermal column at run.initial_temperature = {T:.4g} J"
    model = fixed_wall_model(op.model)
    if model.two_temperature:   # a start only: the one-temperature state, isotropic (T_z = T)
        model = dataclasses.replace(model, two_temperature=False)
    try:
        state = steady(scene, model, grid=op.grid)
        return (op.state(state.n, state.T),
                f"steady state of the fixed-wall model (bottom = {model.bottom!r}, no plate motion"
                + (", one temperature, T_z = T)" if op.model.two_temperature else ")"))
    except SolverError as exc:
        T = scene.mass * (scene.driving.amplitude * scene.omega0) ** 2
        return isothermal_column(op, T), f"isothermal column at T = m (a0 w0)^2 = {T:.4g} J (no steady state: {exc})"


def fixed_wall_model(model):
    """The model with the plate motion switched off: the steady counterpart of a time-resolved run.

    The time-resolved plate (``plate_motion``) with an ``"inelastic"`` bottom gets its energy only
    through the oscillating gravity; without the motion that wall feeds nothing and there is no
    steady state. Its fixed-wall counterpart is the cycle-averaged input of the same plate at
    finite speed, ``bottom = "kinetic"`` (:mod:`hydro.physics.plate_input`, the a0 -> 0 limit at fixed a0 f0).
    Any other bottom is kept.
    """
    if model.plate_motion and model.bottom == "inelastic":
        return dataclasses.replace(model, plate_motion=False, bottom="kinetic")
    return dataclasses.replace(model, plate_motion=False)
