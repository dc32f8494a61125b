"""Steps that keep the density and the energy positive: bisection of failed steps, repair of the near vacuum.

A step of the linearly implicit θ-method (:class:`hydro.numerics.theta_stepper.LinearlyImplicitStepper`)
can leave n ≤ 0 or E = (3/2) n T ≤ 0 (with two temperatures also E_z ≤ 0 or E_z ≥ E, i.e. T_z or T_xy ≤ 0) in a cell where they approach zero: the dilute gas at
the plate, the near-vacuum over a lifted plug, a cell emptied by a violent plate stroke. Such
a step is rejected and redone as two half steps, each of which may be halved again, down to
h / 2^max_halvings; the Jacobian is re-evaluated at the start of every retried step. The
bisection clips and floors nothing: the scheme stays the conservative one (the mass rows
telescope in every sub-step: mass conserved to round-off) and an accepted state is a state of
the scheme. The one exception is the repair of the near vacuum below.

With noise, the halves must see the same Wiener path: a step of length h draws ξ (standard
normals, ΔN = √h B(y) ξ in :mod:`hydro.noise`), and its halves get the Brownian-bridge split

    ξ₁ = (ξ + ζ)/√2,   ξ₂ = (ξ − ζ)/√2,    ζ a fresh standard normal vector,

i.e. W₁ = W/2 + √(h/4) ζ and W₂ = W − W₁ for W = √h ξ: the increments of the two halves add
up to the rejected one, and (W₁, W₂) are exactly the independent N(0, h/2) increments of the
same path. The rejection therefore does not truncate the noise (re-drawing would). The second
half takes its amplitudes at the mid state (Itô); the weak order stays 1.

The near vacuum is repaired instead of bisected. Over a lifted plug the density falls by
tens of decades (cells holding 1e-10 … 1e-20 grains); there the temperature is slaved to
conduction at rates of 1e7–1e8 1/s, and one linearised step — a Newton step on that stiff
nonlinear balance — can overshoot to E < 0 at any step size that is not ≪ 1e-7 s, and
bisection does not help (docs/measurements.md §2.3). A failure
confined to cells that held fewer than ``vacuum_grains`` grains (default 1e-3) before the
step is repaired: such a cell gets its previous density and temperature back, and every n
(and E, so T is unchanged) is then scaled by the one factor that restores the column's mass,
so the mass stays conserved to round-off. What the repairs add is counted (``repairs``,
``repaired_grains``: the grains per column restored, < 1e-3 per repaired cell); nothing else is touched.

If a step still fails at the smallest sub-step, :class:`lfo.core.errors.SolverError` says which
field, in which cell and at what height, at what time, and what to try.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core.errors import SolverError

DEFAULT_MAX_HALVINGS = 8
"""Smallest sub-step h/256."""
DEFAULT_VACUUM_GRAINS = 1e-3
"""Cells holding fewer grains than this (n A Δz) count as vacuum and are repaired, not bisected."""


class PositiveSteps:
    """Advance the FV state by steps h that keep n > 0 and E > 0 everywhere.

    Parameters
    ----------
    op : the :class:`hydro.fv_operator.FVOperator` (state layout, grid, names in messages).
    stepper : a :class:`hydro.numerics.theta_stepper.LinearlyImplicitStepper` on ``op.rhs``.
    noise : a :class:`hydro.noise.LandauLifshitzNoise` on ``op``, or None (deterministic).
    rng : numpy Generator for the step's normals (and the bridges); needed with ``noise``.
    max_halvings : depth of the bisection before giving up.
    vacuum_grains : cells below this many grains are repaired (module docstring); 0: never.
    """

    def __init__(self, op, stepper, noise=None, rng=None, max_halvings: int = DEFAULT_MAX_HALVINGS,
                 vacuum_grains: float = DEFAULT_VACUUM_GRAINS):
        self.op, self.stepper, self.noise, self.rng = op, stepper, noise, rng
        self.max_halvings = int(max_halvings)
        self.vacuum_grains = float(vacuum_grains)
        self.repairs = 0
        self.repaired_grains = 0.0
        self.rejected = 0
        self.substeps = 0
        self.smallest = math.inf

    def advance(self, t: float, y: np.ndarray, h: float) -> np.ndarray:
        """One step of h from (t, y), bisected where needed."""
        xi = None if self.noise is None else self.rng.standard_normal(self.noise.n_sources)
        return self._step(t, y, h, xi, 0)

    def _step(self, t, y, h, xi, depth):
        solver_failed = False
        try:
            y_new = self.stepper.step(t, y, h, drive=self._drive(t, y, h, xi))
            problem = _first_nonpositive(self.op, y_new)
        except SolverError:                      # a singular or overflowing linear system
            solver_failed, problem = True, ("a finite state", 0)
        if problem is not None and not solver_failed:
            repaired = self._repair_vacuum(y, y_new)
            if repaired is not None:
                y_new, problem = repaired, None
        if problem is None:
            self.substeps += 1
            self.smallest = min(self.smallest, h)
            return y_new
        if depth >= self.max_halvings:
            field, cell = problem
            raise SolverError(
                f"the continuum lost positivity at t = {t:.6g} s: {field} <= 0 (or not finite) in cell {cell} at "
                f"z = {1e3 * self.op.grid.centres[cell]:.3g} mm (n there {y[cell]:.3g} m^-3) even with "
                f"steps of {h:.3g} s ({self.max_halvings} halvings)")
        self.rejected += 1
        self.stepper.refresh_now()
        half = 0.5 * h
        if xi is None:
            y_mid = self._step(t, y, half, None, depth + 1)
            self.stepper.refresh_now()
            return self._step(t + half, y_mid, half, None, depth + 1)
        zeta = self.rng.standard_normal(xi.size)
        y_mid = self._step(t, y, half, (xi + zeta) / math.sqrt(2.0), depth + 1)
        self.stepper.refresh_now()
        return self._step(t + half, y_mid, half, (xi - zeta) / math.sqrt(2.0), depth + 1)

    def _repair_vacuum(self, y, y_new):
        """y_new with its failed cells restored, if they all held < vacuum_grains grains at y; else None."""
        op = self.op
        n, E, n_new, E_new = y[op.n_slice], y[op.energy_slice], y_new[op.n_slice], y_new[op.energy_slice]
        bad = ~((n_new > 0.0) & (E_new > 0.0))
        if getattr(op, "z_energy_slice", None) is not None:
            E_z_new = y_new[op.z_energy_slice]
            bad |= ~((E_z_new > 0.0) & (E_z_new < E_new))
        if not np.all(np.isfinite(y_new)) or self.vacuum_grains <= 0.0:
            return None
        grains = n * op.scene.area * op.grid.widths
        if np.any(grains[bad] >= self.vacuum_grains):
            return None
        out = y_new.copy()
        out_n, out_E = out[op.n_slice], out[op.energy_slice]
        out_n[bad], out_E[bad] = n[bad], E[bad]
        restored = op.grid.integrate(out_n) - op.grid.integrate(n_new)
        factor = op.grid.integrate(n_new) / op.grid.integrate(out_n)
        out_n *= factor
        out_E *= factor
        if getattr(op, "z_energy_slice", None) is not None:
            out_Ez = out[op.z_energy_slice]
            out_Ez[bad] = y[op.z_energy_slice][bad]
            out_Ez *= factor
        self.repairs += 1
        self.repaired_grains += restored * op.scene.area
        return out

    def _drive(self, t, y, h, xi):
        """h f(t + h/2, y) + ΔN for the step's normals ξ, in one evaluation of the operator.

        ΔN is the increment of :meth:`hydro.noise.LandauLifshitzNoise.increment`,
        h [f(y; σ̃, q̃) − f(y; 0, 0)] + h q̃_w/Δz_0 on E_0; f is affine in (σ̃, q̃) and t enters it
        only through g_eff(t), so h f(t + h/2, y) + ΔN = h f(t + h/2, y; σ̃, q̃) + h q̃_w/Δz_0 on E_0.
        (σ̃, q̃, q̃_w) are :meth:`hydro.noise.LandauLifshitzNoise.fluxes` for ξ.
        """
        if xi is None:
            return h * self.op.rhs(t + 0.5 * h, y)
        stress, heat, plate_heat = self.noise.fluxes(y, h, xi)
        drive = h * self.op.rhs(t + 0.5 * h, y, extra_stress=stress, extra_heat_flux=heat)
        drive[self.op.energy_slice.start] += h * plate_heat / self.op.grid.widths[0]
        if getattr(self.op, "z_energy_slice", None) is not None:     # a plate impact changes c_z only
            drive[self.op.z_energy_slice.start] += h * plate_heat / self.op.grid.widths[0]
        return drive


def _first_nonpositive(op, y):
    """(field name, cell) of the first cell with n <= 0 or E <= 0 (or a non-finite value), else None."""
    n, E = y[op.n_slice], y[op.energy_slice]
    checks = [("n", n), ("T", E)]
    if getattr(op, "z_energy_slice", None) is not None:            # 0 < T_z < 3T, i.e. T_z > 0 and T_xy > 0
        E_z = y[op.z_energy_slice]
        checks += [("T_z", E_z), ("T_xy", E - E_z)]
    for name, values in checks:
        bad = ~(values > 0.0)
        if bad.any():
            return name, int(np.argmax(bad))
    if not np.all(np.isfinite(y[op.momentum_slice])):
        return "u", int(np.argmax(~np.isfinite(y[op.momentum_slice])))
    return None
