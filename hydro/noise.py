"""Fluctuating hydrodynamics of the 1-D column: Landau–Lifshitz noise in the gas, shot noise at the plate.

Landau & Lifshitz (Fluid Mechanics, ch. XVII) add to the viscous stress and to the heat flux
random fields s_ij and g_i, white in space and time, with (temperature T in energy units)

    ⟨s_ij(r,t) s_kl(r',t')⟩ = 2T [η(δ_ik δ_jl + δ_il δ_jk − ⅔ δ_ij δ_kl) + γ_b δ_ij δ_kl] δ(r−r') δ(t−t'),
    ⟨g_i(r,t) g_j(r',t')⟩   = 2 κ T² δ_ij δ(r−r') δ(t−t').

The 1-D model sees cross-section averages over the column's area A = Lx·Ly. The zz stress has
⟨s_zz s_zz⟩ = 2T(4η/3 + γ_b) δ(r−r')δ(t−t'); averaged over x, y it becomes
2T(4η/3 + γ_b) δ(z−z')δ(t−t')/A. Averaged further over a control volume of height Δz and a
time step Δt, the value the discrete equations see is a Gaussian of variance

    Var σ̃_i = 2 T_i η_tot,i / (A Δz_i Δt)     (Pa²; at cell centre i, where the operator's
                                               viscous stress lives; η_tot = 4η/3 + γ_b),
    Var q̃_k = 2 κ_k T_k² / (A h_k Δt)         ((W/m²)²; at interior face k, where the heat
                                               flux lives; h_k the spacing of the two centres),

independent between cells, faces and steps. They enter :class:`hydro.fv_operator.FVOperator`
through its noise hook (``extra_stress``, ``extra_heat_flux``): the same flux divergences as
the deterministic fluxes, and σ̃ also in the viscous work σ ∂_z u, so mass is conserved exactly
and momentum and energy change only through fluxes.

The plate: shot noise of the grain–plate collisions
---------------------------------------------------
Why the Landau–Lifshitz stress cannot be used at the plate (with it, the predicted I_LFO grows
in proportion to the number of cells and comes almost entirely from the stress noise of cells 0
and 1: docs/measurements.md §2.5; docs/physics.md §4.11). z_CM responds to a momentum impulse at
height z through the adjoint field ψ(z) (the z_CM response at the LFO frequency per unit
impulse per area). Every plate law except the adiabatic one makes the plate's energy input
a function of the gas state at the plate (the collision rate ∝ the contact density there),
and an impulse next to the plate is absorbed by the plate through its pressure, which
changes that input: ψ(0+) is finite while ψ(0) = 0 (the plate does not move). The response
to the stress noise, Σ_i σ̃_i (ψ_{i+1} − ψ_i), then holds σ̃_0 ψ_1 with Var σ̃_0 ∝ 1/Δz_0: the
continuum limit of a white stress at a point where ψ jumps is infinite. (The discrete jump
is even spread over cells 0 and 1, because the plate law extrapolates the wall values from
both: ψ_1 ≈ 1.5 ψ(0+), so cell 1's stress diverges too.) The Landau–Lifshitz noise is the
coarse-grained stress of collisions *inside* the gas; the momentum and the energy that
cross the plate are exchanged in individual collisions, and their fluctuation is the
shot noise of those collisions — finite, set by the collision statistics at the plate, and
independent of the grid. That is the model used here:

- in the cells read by the plate law (``WALL_CELLS`` = 2: the log-linear extrapolation of the
  wall values in :mod:`hydro.fv_operator` reads cells 0 and 1) the Landau–Lifshitz stress
  is replaced by the plate's impulse noise F̃ (Pa, upward on the gas): σ̃_0 = σ̃_1 = −F̃, so
  F̃ enters the gas at face 2, just above the stencil of the plate law, where ψ has its
  continuum value ψ(0+) + O(Δz);
- the plate's energy noise q̃_w (W/m², into the gas) is added to the energy of cell 0
  (ΔE_0 = q̃_w Δt/Δz_0), as the mean plate flux q(0) is;
- (F̃, q̃_w) is Gaussian, white, with the covariance of the sums of the impulses Δp and
  energies ΔE of the collisions per area and time (:func:`plate_collision_moments`),
  divided by A Δt. The collisions are those of the kinetic plate model of
  :mod:`hydro.physics.plate_input`: a Maxwellian gas of contact density n_w p*(φ_w) and
  temperature T_w meets a plate moving at U = V cos θ (V = a0 ω0 for the "kinetic" and
  "flux" plates, 0 for the "inelastic" wall at rest), a grain of approach speed w = U − v
  gets Δp = m(1 + e_w) w and ΔE = m(1 + e_w) U w − (m/2)(1 − e_w²) w², at the rate density
  n_w f(v) w (v < U); averaged over the plate phase θ (the noise at frequencies ≪ f0).
  The "thermal" wall exchanges energy by conduction, not in modelled collisions: it gets the
  impulse noise only (V = 0).
- the "adiabatic" wall (a reflecting wall that exchanges no energy, used for the equilibrium
  tests) keeps the Landau–Lifshitz stress in every cell: ψ is smooth there (ψ(0+) = 0), the
  noise of the wall cells contributes O(Δz) and the fluctuation–dissipation theorem holds
  cell by cell (``tests/test_hydro_noise.py``). ``plate_noise = "shot"`` or ``"stress"`` forces
  either treatment for any wall ("stress" is the old, grid-dependent model).

The increment of a step of length Δt is

    ΔN = Δt [f(t, y; σ̃, q̃) − f(t, y; 0, 0)] + Δt q̃_w/Δz_0 ê_{E_0}    (f is affine in σ̃, q̃),

with every amplitude taken at the state y at the start of the step (Itô). With ξ the vector
of independent standard normals of the step (cell stresses, interior faces, the two plate
sources, in that order) it is exactly ΔN = √Δt B(y) ξ, B = :meth:`LandauLifshitzNoise.forcing_matrix`;
the linear-response prediction (:mod:`linear_stability.noise_covariance`) uses Q = B Bᵀ of the
same object, so the time-domain and the predicted noise are one model.

What the amplitudes assume (and where they are only a model):

- The fluctuation–dissipation theorem holds for elastic grains (e = 1): the equilibrium
  column then has exactly the Boltzmann statistics of N grains (tested in
  ``tests/test_hydro_noise.py``: Var z_CM = T²/(N m g) · d⟨z_CM⟩/dT, which is Var(z)/N for an
  ideal barometric gas). For inelastic grains the local-T amplitudes are the standard
  choice, but the granular noise is known to be stronger than FDT (Brey, Maynar, García de
  Soria); an enhancement factor is a named option (``amplitude``), 1 by default; it scales
  the plate noise too.
- The density-gradient heat flux −μ ∂_z n gets no noise (μ vanishes at e = 1).
- The plate's collisions are independent (Poisson) and the gas hitting it Maxwellian at the
  contact density; the impulse enters the gas at face 2 rather than spread over the first
  mean free path (ψ varies over the gas height ≫ ℓ, so this is within the plate model's own
  accuracy).
- Cells holding few grains (the near-vacuum over the plug) are outside fluctuating
  hydrodynamics: a cell with n A Δz < ``min_grains`` grains gets its noise amplitudes scaled
  by n A Δz / min_grains (a face by the smaller of its two cells), so that noise cannot
  drive an almost empty cell to negative density. Default 1 grain; 0 disables the taper.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ndtr

from hydro.fv_operator import P_VPLATE
from hydro.physics.plate_input import PHASES
from lfo.core.errors import SceneError

WALL_CELLS = 2
"""Cells read by the plate law of :mod:`hydro.fv_operator` (its wall values extrapolate cells 0 and 1)."""
PLATE_NOISE_KINDS = ("auto", "shot", "stress")
PLATE_SPEED_BOTTOMS = ("flux", "kinetic")
"""Plate laws whose collisions are with a plate moving at V = a0 ω0 (the others: a wall at rest)."""
_SQRT_2PI = math.sqrt(2.0 * math.pi)


def stress_std(T, eta_total, area, dz, dt):
    """Standard deviation (Pa) of the cross-section- and step-averaged stochastic stress.

    T in J, η_tot = 4η/3 + γ_b in Pa s, area in m², dz in m, dt in s.
    """
    return np.sqrt(2.0 * T * eta_total / (area * dz * dt))


def heat_flux_std(T, kappa, area, dz, dt):
    """Standard deviation (W/m²) of the averaged stochastic heat flux (κ in 1/(m s), T in J)."""
    return np.sqrt(2.0 * kappa * T * T / (area * dz * dt))


def approach_moments(a, kmax: int) -> np.ndarray:
    """M_k(a) = ∫_{x<a} (a − x)^k φ(x) dx for k = 0 … kmax (φ the standard normal density).

    M_0 = Φ(a), M_1 = a Φ + φ, and M_{k+1} = a M_k + k M_{k−1} (integration by parts).
    For a Maxwellian of thermal speed c and a plate at speed U = a c, the collisions per area
    and time carrying w^k (w = U − v the approach speed) sum to n c^(k+1) M_{k+1}(a).
    """
    a = np.asarray(a, dtype=float)
    pdf = np.exp(-0.5 * a * a) / _SQRT_2PI
    cdf = ndtr(a)
    out = [cdf, a * cdf + pdf]
    for k in range(1, kmax):
        out.append(a * out[k] + k * out[k - 1])
    return np.array(out[: kmax + 1])


def plate_collision_moments(n_w, T_w, m, e_w, v_plate, phases: int = PHASES):
    """Means and covariance of what plate collisions give the gas, per m² of plate and per s.

    Returns (means, cov): means = (momentum flux in Pa, energy flux in W/m²) and cov the 2×2
    intensities ⟨Σ Δp²⟩, ⟨Σ Δp ΔE⟩, ⟨Σ ΔE²⟩ (kg² m⁻² s⁻³ etc.: the variance of the sums over a
    plate area a and a time t is cov·a·t). n_w contact density (m⁻³), T_w (J), m (kg), e_w the
    grain–plate restitution, v_plate the plate speed amplitude V (m/s); averaged over the plate
    phase (trapezoidal rule, ``phases`` nodes, as :func:`hydro.physics.plate_input.kinetic_plate_flux`).
    With c = √(T_w/m), a = U/c (module docstring for Δp, ΔE):

        Σ Δp      = m (1 + e_w) n c² M_2,
        Σ ΔE      = n [m (1 + e_w) U c² M_2 − (m/2)(1 − e_w²) c³ M_3],
        Σ Δp²     = m² (1 + e_w)² n c³ M_3,
        Σ Δp ΔE   = m² (1 + e_w) n [(1 + e_w) U c³ M_3 − ½ (1 − e_w²) c⁴ M_4],
        Σ ΔE²     = m² n [(1 + e_w)² U² c³ M_3 − (1 + e_w)(1 − e_w²) U c⁴ M_4 + ¼ (1 − e_w²)² c⁵ M_5].
    """
    c = math.sqrt(T_w / m)
    U = v_plate * np.cos(2.0 * np.pi * np.arange(phases) / phases)
    M = approach_moments(U / c, 5)
    gain, loss = 1.0 + e_w, 1.0 - e_w * e_w
    p_mean = m * gain * n_w * c**2 * M[2]
    e_mean = n_w * (m * gain * U * c**2 * M[2] - 0.5 * m * loss * c**3 * M[3])
    pp = m**2 * gain**2 * n_w * c**3 * M[3]
    pe = m**2 * gain * n_w * (gain * U * c**3 * M[3] - 0.5 * loss * c**4 * M[4])
    ee = m**2 * n_w * (gain**2 * U**2 * c**3 * M[3] - gain * loss * U * c**4 * M[4] + 0.25 * loss**2 * c**5 * M[5])
    means = np.array([p_mean.mean(), e_mean.mean()])
    cov = np.array([[pp.mean(), pe.mean()], [pe.mean(), ee.mean()]])
    return means, cov


class LandauLifshitzNoise:
    """Draws the stochastic increments ΔN of one step for an :class:`~hydro.fv_operator.FVOperator`.

    Parameters
    ----------
    operator : the shared finite-volume operator (gives the grid, the transport
        coefficients at the flux points and the noise hook).
    rng : numpy Generator (seeded by the caller; its state is part of a checkpoint).
    amplitude : multiplies every standard deviation (1 = fluctuation–dissipation value).
    min_grains : taper below this number of grains per cell (see the module docstring).
    heat_noise : include the stochastic heat flux (True) or only the stress.
    plate_noise : "auto" (default: the plate's collision shot noise for every bottom but
        "adiabatic"), "shot" or "stress" (the Landau–Lifshitz stress also in the wall cells).
    """

    def __init__(self, operator, rng: np.random.Generator, amplitude: float = 1.0,
                 min_grains: float = 1.0, heat_noise: bool = True, plate_noise: str = "auto"):
        if not amplitude >= 0.0:
            raise SceneError(f"noise amplitude = {amplitude!r} is not allowed; use >= 0")
        if not min_grains >= 0.0:
            raise SceneError(f"noise min_grains = {min_grains!r} is not allowed; use >= 0")
        if plate_noise not in PLATE_NOISE_KINDS:
            raise SceneError(f"plate_noise = {plate_noise!r} is not allowed; use one of {', '.join(PLATE_NOISE_KINDS)}")
        self.operator = operator
        self.rng = rng
        self.amplitude = float(amplitude)
        self.min_grains = float(min_grains)
        self.heat_noise = bool(heat_noise)
        bottom = operator.model.bottom
        self.plate_shot = plate_noise == "shot" or (plate_noise == "auto" and bottom != "adiabatic")
        self.plate_energy = self.plate_shot and bottom in PLATE_SPEED_BOTTOMS + ("inelastic",)
        self.plate_speed = float(operator.params[P_VPLATE]) if bottom in PLATE_SPEED_BOTTOMS else 0.0
        self.area = operator.scene.area
        self.plate_stress = self._plate_stress_pattern() if self.plate_shot else None

    def _plate_stress_pattern(self) -> np.ndarray:
        """The cell stresses (Pa) that put a unit plate impulse rate (1 Pa, upward) into the gas.

        Faces 2 and 3 get the weights w_2 = z_3/(z_3 − z_2) and w_3 = −z_2/(z_3 − z_2) (z_k the
        face heights; 3 and −2 on a uniform grid), so that the response is the linear
        extrapolation of ψ from faces 2 and 3 to the plate, ψ(0+) + O(Δz²). With σ̃ entering face
        k as (σ̃_k − σ̃_{k−1})/h: σ̃_0 = σ̃_1 = −1, σ̃_2 = −w_3, σ̃_k = 0 above.
        """
        z = self.operator.grid.faces
        pattern = np.zeros(self.operator.n_cells)
        pattern[:WALL_CELLS] = -1.0
        pattern[WALL_CELLS] = z[2] / (z[3] - z[2])
        return pattern

    @property
    def n_sources(self) -> int:
        """Independent standard normals per step: N cell stresses, N−1 faces, 2 plate sources."""
        return 2 * self.operator.n_cells + 1

    def standard_deviations(self, y: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(std of the Landau–Lifshitz σ̃ at the N cells in Pa, of q̃ at the N−1 interior faces in W/m²) at y.

        With the plate shot noise the wall cells' entries are 0 (the plate's impulse noise,
        :meth:`plate_factor`, takes their place).
        """
        grid = self.operator.grid
        T_c, eta_c, T_f, kappa_f = self.operator.transport_at_flux_points(y)
        s_std = self.amplitude * stress_std(T_c, eta_c, self.area, grid.widths, dt)
        q_std = self.amplitude * heat_flux_std(T_f, kappa_f, self.area, grid.spacings, dt)
        if not self.heat_noise:
            q_std = np.zeros_like(q_std)
        if self.min_grains > 0.0:
            grains = y[self.operator.n_slice] * self.area * grid.widths
            taper = np.clip(grains / self.min_grains, 0.0, 1.0)
            s_std *= taper
            q_std *= np.minimum(taper[:-1], taper[1:])
        if self.plate_shot:
            s_std[:WALL_CELLS] = 0.0
        return s_std, q_std

    def plate_factor(self, y: np.ndarray, dt: float) -> np.ndarray:
        """L (2×2, lower triangular) with (F̃ in Pa, q̃_w in W/m²) = L ξ, ξ two standard normals.

        L Lᵀ = amplitude² × cov / (A Δt), cov of :func:`plate_collision_moments` at the plate's
        contact state (zero energy row for walls without modelled energy exchange; all zero
        without the plate shot noise).
        """
        L = np.zeros((2, 2))
        if not self.plate_shot or self.amplitude == 0.0:
            return L
        n_w, T_w, e_w = self.operator.plate_contact_state(y)
        _, cov = plate_collision_moments(n_w, T_w, self.operator.scene.mass, e_w, self.plate_speed)
        cov = self.amplitude**2 * cov / (self.area * dt)
        L[0, 0] = math.sqrt(cov[0, 0])
        if self.plate_energy and L[0, 0] > 0.0:
            L[1, 0] = cov[1, 0] / L[0, 0]
            L[1, 1] = math.sqrt(max(cov[1, 1] - L[1, 0] ** 2, 0.0))
        return L

    def fluxes(self, y: np.ndarray, dt: float, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """The noise fluxes of a step of dt seconds at y for the step's standard normals ξ
        (:attr:`n_sources` of them: cell stresses, interior faces, the two plate sources):
        (σ̃ at cells in Pa, q̃ at interior faces in W/m², the plate's energy noise q̃_w in W/m²),
        σ̃_i = std(σ̃_i) ξ_i, q̃_k = std(q̃_k) ξ_{N+k}, (F̃, q̃_w) = L (ξ_{2N−1}, ξ_{2N}).
        σ̃ holds −F̃ in the wall cells with the plate shot noise."""
        s_std, q_std = self.standard_deviations(y, dt)
        N = self.operator.n_cells
        stress = s_std * xi[:N]
        heat = q_std * xi[N:2 * N - 1]
        force, plate_heat = self.plate_factor(y, dt) @ xi[2 * N - 1:]
        if self.plate_shot:
            stress += force * self.plate_stress
        return stress, heat, float(plate_heat)

    def increment(self, t: float, y: np.ndarray, dt: float) -> np.ndarray:
        """ΔN = dt [f(t, y; σ̃, q̃) − f(t, y; 0, 0)] + dt q̃_w/Δz_0 on E_0: the stochastic change over one
        step, for normals ξ drawn from ``rng``."""
        stress, heat, plate_heat = self.fluxes(y, dt, self.rng.standard_normal(self.n_sources))
        op = self.operator
        out = dt * (op.rhs(t, y, extra_stress=stress, extra_heat_flux=heat) - op.rhs(t, y))
        for row in plate_energy_rows(op):
            out[row] += dt * plate_heat / op.grid.widths[0]
        return out

    def forcing_matrix(self, y: np.ndarray, t: float = 0.0) -> np.ndarray:
        """B (n_state × n_sources, dense, state units per √s): ΔN = √Δt B ξ exactly for a step Δt at y,
        ξ the step's standard normals in the order :meth:`fluxes` takes them. Q = B Bᵀ is the
        white-noise covariance rate of the state.

        f is affine in the noise fluxes and each one reaches only its own stencil (a cell stress:
        the momentum of the cell's two faces and the cell's energy; an interior-face heat flux:
        the energies of its two cells), so sources three apart share one evaluation of f.
        """
        op = self.operator
        N = op.n_cells
        s_std, q_std = self.standard_deviations(y, 1.0)
        L = self.plate_factor(y, 1.0)
        base = op.rhs(t, y)
        B = np.zeros((op.n_state, self.n_sources))
        mom, en = N - 1, 2 * N - 1          # state index of face k's momentum: mom + k; of cell i's energy: en + i
        zn = 3 * N - 1                      # of cell i's z-energy (two temperatures): zn + i
        two_t = op.z_energy_slice is not None
        stress_rows = [[r for r in (mom + i, mom + i + 1) if N <= r < en] + [en + i] + ([zn + i] if two_t else [])
                       for i in range(N)]
        heat_rows = [[en + k, en + k + 1] + ([zn + k, zn + k + 1] if two_t else []) for k in range(N - 1)]
        for std, rows, offset, hook in ((s_std, stress_rows, 0, "extra_stress"),
                                        (q_std, heat_rows, N, "extra_heat_flux")):
            for colour in range(3):
                idx = np.arange(colour, std.size, 3)
                unit = np.zeros(std.size)
                unit[idx] = std[idx]
                diff = op.rhs(t, y, **{hook: unit}) - base
                for i in idx:
                    B[rows[i], offset + i] = diff[rows[i]]
        if self.plate_shot:
            impulse = op.rhs(t, y, extra_stress=self.plate_stress) - base
            for j in range(2):
                column = L[0, j] * impulse
                for row in plate_energy_rows(op):
                    column[row] += L[1, j] / op.grid.widths[0]
                B[:, 2 * N - 1 + j] = column
        return B


def plate_energy_rows(op) -> tuple[int, ...]:
    """State rows that the plate's energy noise enters: E of cell 0, and E_z of cell 0 for the two-temperature
    gas (a plate impact changes c_z only, as the mean plate flux does)."""
    if getattr(op, "z_energy_slice", None) is None:
        return (op.energy_slice.start,)
    return (op.energy_slice.start, op.z_energy_slice.start)
