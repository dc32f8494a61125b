"""The continuum's responses to a drive step and to the drive switched off, as sums of its linear modes.

The fixed-wall steady state y0 of the scene (:func:`lfo.app.continuum.scene_continuum` with the plate at rest)
and its linear modes A v_k = λ_k v_k (:mod:`linear_stability.modes`, with the slow real modes as well,
:data:`RESPONSE_SHIFTS`). No time stepping:

- ``step_up`` / ``step_down``: a0 → a0 (1 ± step). The new steady state y1 is solved on the same grid
  (Newton from y0) and the change Δ = y1 − y0 (scaled, kept part) is written on the modes with the left
  eigenvectors w_k, c_k = w_kᴴ Δ / w_kᴴ v_k. After the step

      δy(t) = Σ_k c_k (1 − e^{λ_k t}) v_k + ρ,        ρ = Δ − Σ_k c_k v_k,

  ρ the part of the change that the computed modes do not carry (its share of K is returned as
  ``unresolved_share``: 0.7 on the default scene's grid, where the shift-invert search finds few of the modes
  of rates 100–1000 1/s). ρ relaxes as ρ − e^{M⁻¹A t} ρ, e^{M⁻¹A t} ρ written on the Ritz modes of its own
  shift-invert Krylov space (:func:`remainder_modes`; van den Eshof & Hochbruck, SIAM J. Sci. Comput. 27,
  1438 (2006)), so the responses are continuous at t = 0. δy → Δ as t → ∞.
- ``drive_off``: the plate stops (an inelastic wall at rest, e_w its restitution). There is no steady state
  to relax to (the column collapses), and the linear modes give only the early-time response, to first
  order in t: δy(t) = t ΔF with ΔF = f_off(y0) the sudden change of the right-hand side (f(y0) = 0). Its
  energy part is exact at t → 0: dK/dt = A ∫ ΔF_E dz, the loss at the plate now at rest plus the cooling
  −A ∫ ((3/2) n ζ T + Q_side) dz (the dissipative part); z_CM does not move at first order (ΔF has no
  density part). Valid for t ≪ the cooling time K/|dK/dt| (returned as "cooling_time_s").

Observables (per the particles' definitions, SI): the total kinetic energy of the grains
K = A ∫ (½ m n u² + (3/2) n T) dz (J; A the cross-section; its perturbation about u = 0 is A ∫ δE dz, the
½ m n u² term being of second order), z_CM (m) and the temperature profile δT(z) (J, cell centres). All are
deviations from the initial steady state. The fluctuation energy K − ½ M V_CM² of the measured routes is K
to first order (V_CM² is of second order; at the steady state u = 0, so K0 is all fluctuation energy).

Values at times t are point values, or with ``bin_width`` w the means over [t − w/2, t + w/2], as the
measured routes' responses are bin means (:mod:`lfo.analysis.step_response`): each mode's e^{λt} becomes
(e^{λ(t + w/2)} − e^{λ(t − w/2)})/(λ w) = e^{λ(t − w/2)} φ(λ w) (:mod:`lfo.analysis.exp_mean`).

Everything the three protocols share — the fixed plate's steady state, its modes with their left vectors —
is a :class:`ResponseBasis`, solved once (:func:`response_basis`) and passed to every
:func:`predicted_response`.
"""

from __future__ import annotations

import dataclasses
from functools import cached_property

import numpy as np

from lfo.analysis.exp_mean import exp_mean
from lfo.core.errors import SceneError, SolverError
from linear_stability.eigen import _left_vector

PROTOCOLS = ("step_up", "step_down", "drive_off")
RESPONSE_SHIFTS = (-1.0, -10.0, -100.0, -1000.0)
"""1/s; real shifts added to the LFO search so that the slow relaxation modes are in the sum."""
REMAINDER_RATE = 300.0
"""1/s; the real shift σ of the remainder's Krylov space (M − A/σ)⁻¹ M, within the 100–1000 1/s that ρ
relaxes at (σ = 300 or 1000: the same responses to 1e-4 of the step's change)."""
REMAINDER_KRYLOV = 30
"""Dimension of the remainder's Krylov space (30 or 60: the same responses to 1e-4 of the step's change)."""


def fixed_plate_scene(scene):
    """The scene with ``continuum.plate = "fixed"`` (the steady state the modes are taken about)."""
    return dataclasses.replace(scene, continuum=dataclasses.replace(scene.continuum, plate="fixed"))


def drive_scene(scene, factor: float):
    """The scene with the plate amplitude a0 multiplied by ``factor``."""
    return dataclasses.replace(scene, driving=dataclasses.replace(scene.driving, amplitude=scene.driving.amplitude * factor))


@dataclasses.dataclass
class ResponseBasis:
    """The fixed plate's steady state and its modes, shared by the protocols' predictions.

    ``scene``: the scene with the plate fixed; ``model``: its ContinuumModel (with the wall friction used);
    ``steady``: its hydro.steady.SteadyState; ``cm``: a linear_stability.modes.ContinuumModes of that steady
    state (its LFO search) if already found, with ``known`` more modes of it found near the real shifts
    ``searched`` (1/s; e.g. the named modes' search), to which the modes near the real shifts
    :data:`RESPONSE_SHIFTS` not searched yet are added. The linearisation and the modes are found on first use
    (a drive-off prediction needs neither).
    """

    scene: object
    model: object
    steady: object
    cm: object = None
    known: tuple = ()
    searched: tuple = ()

    @cached_property
    def _found(self):
        from linear_stability.eigen import merged, modes_near
        from linear_stability.modes import GUESS_FREQUENCIES, MODES_PER_SHIFT, continuum_modes

        if self.cm is None:
            cm = continuum_modes(self.scene, self.model, steady=self.steady, guesses=GUESS_FREQUENCIES)
            lin, modes, searched = cm.linearisation, list(cm.modes), ()
        else:
            lin, modes, searched = self.cm.linearisation, merged(self.cm.modes, list(self.known)), self.searched
        skipped = []
        for shift in RESPONSE_SHIFTS:       # a shift whose search converges nothing leaves its modes to ρ's Ritz modes
            if shift in searched:
                continue
            try:
                modes = merged(modes, modes_near(lin.system, [shift], k=MODES_PER_SHIFT))
            except SolverError:
                skipped.append(shift)
        return lin, modes, tuple(skipped)

    @property
    def skipped_shifts(self) -> tuple:
        """The real shifts (1/s) whose search converged no mode: their modes are left to the remainder."""
        return self._found[2]

    @property
    def linearisation(self):
        """linear_stability.fv_linearised's linearisation about the steady state."""
        return self._found[0]

    @property
    def modes(self) -> list:
        """The modes of the sum (linear_stability.eigen.Mode, with their left vectors)."""
        return self._found[1]


def response_basis(scene, model=None) -> ResponseBasis:
    """The :class:`ResponseBasis` of ``scene`` with its plate fixed under ``model`` (default the scene's): its
    steady state (:func:`linear_stability.mode_timescales.fixed_plate_steady`), the modes searched on use."""
    from hydro.model import ContinuumModel
    from linear_stability.mode_timescales import fixed_plate_steady

    fixed = fixed_plate_scene(scene)
    model = ContinuumModel.from_scene(fixed) if model is None else model
    return ResponseBasis(fixed, model, fixed_plate_steady(fixed, model))


def modal_amplitudes(system, modes, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(c_k, ρ): x = Σ_k c_k v_k (+ complex conjugates of the oscillatory modes) + ρ, c_k = w_kᴴ M x / w_kᴴ M v_k
    (w_k the mode's left vector, computed here for a mode found without it)."""
    M = system.mass()
    Mx = M @ x
    c = np.empty(len(modes), dtype=complex)
    carried = np.zeros(x.size)
    for k, mode in enumerate(modes):
        w = mode.left if mode.left is not None else _left_vector(system, mode.eigenvalue)
        c[k] = (np.conj(w) @ Mx) / (np.conj(w) @ (M @ mode.vector))
        part = c[k] * mode.vector
        carried += 2.0 * part.real if mode.is_oscillatory else part.real
    return c, x - carried


REMAINDER_LEFT = 0.05
"""Largest share of the remainder's K that its growing Ritz values (Re θ > 0: the Krylov space's field of values
reaches past the decaying spectrum of a non-normal operator) may hold at :data:`REMAINDER_CHECK_TIME`."""
REMAINDER_CHECK_TIME = 1.0
"""s; when the remainder must have relaxed (about one hold of the protocol)."""
REMAINDER_INSTANT = 1e4
"""|θ|/σ above which a Ritz value is an infinite eigenvalue of the singular mass matrix: relaxed at once."""
REMAINDER_NEUTRAL = 1e-4
"""|θ|/σ below which a Ritz value is the neutral (conserved-mass) mode: its part of ρ does not relax (a rate below
0.03 1/s at σ = 300 1/s, against holds of about 1 s)."""


def remainder_modes(system, rho: np.ndarray, rate: float = REMAINDER_RATE, size: int = REMAINDER_KRYLOV):
    """(θ_j in 1/s, columns u_j): e^{M⁻¹A t} ρ ≈ Σ_j e^{θ_j t} u_j, the shift-invert Krylov approximation.

    Arnoldi on B = (M − A/σ)⁻¹ M = −σ (A − σM)⁻¹ M from ρ (σ = ``rate``) gives V_m, H_m; B's eigenvalues
    are 1/(1 − λ/σ), so A_m = σ (I − H_m⁻¹) and e^{M⁻¹A t} ρ ≈ |ρ| V_m e^{A_m t} e₁, written on the
    eigenpairs of A_m (the Ritz modes).
    """
    M = system.mass()
    lu = system.shifted_lu(rate)
    beta = float(np.linalg.norm(rho))
    if beta == 0.0:
        return np.zeros(0), np.zeros((rho.size, 0))
    V = np.zeros((rho.size, size + 1))
    H = np.zeros((size + 1, size))
    V[:, 0] = rho / beta
    m = size
    for j in range(size):
        w = -rate * lu.solve(M @ V[:, j])
        for _ in range(2):                       # Gram-Schmidt, twice
            h = V[:, :j + 1].T @ w
            w -= V[:, :j + 1] @ h
            H[:j + 1, j] += h
        H[j + 1, j] = np.linalg.norm(w)
        if H[j + 1, j] <= 1e-12 * np.abs(H[:j + 2, j]).max():     # an invariant subspace holds ρ
            m = j + 1
            break
        V[:, j + 1] = w / H[j + 1, j]
    try:
        theta, S = np.linalg.eig(rate * (np.eye(m) - np.linalg.solve(H[:m, :m], np.eye(m))))
        weights = np.linalg.solve(S, beta * np.eye(m)[:, 0])
    except np.linalg.LinAlgError as exc:
        raise SolverError(f"the remainder's Krylov space is singular ({exc}); try another grid") from None
    U = (V[:, :m] @ S) * weights[None, :]
    instant = np.abs(theta) > REMAINDER_INSTANT * rate      # the singular mass matrix's infinite eigenvalues
    theta, U = theta[~instant], U[:, ~instant]             # relax at once (their part of ρ is in ρ − Σ u_j)
    theta = np.where(np.abs(theta) < REMAINDER_NEUTRAL * rate, 0.0, theta)     # conserved (the mass): never relaxes
    return theta, U


def observables(lin, op):
    """Linear functionals of a kept-part vector: K (J), z_CM (m), and the map to δT(z) (J), for ``lin``."""
    from linear_stability.fv_linearised import zcm_functional

    N = op.n_cells
    kinetic, zcm = kinetic_functional(op), zcm_functional(op)

    def evaluate(x):
        dy = lin.state_perturbation(x)
        n0 = lin.y0[op.n_slice]
        T0 = lin.y0[op.energy_slice] / (1.5 * n0)
        dn = dy[op.n_slice]
        dT = (dy[op.energy_slice] - 1.5 * T0 * dn) / (1.5 * n0)
        return kinetic @ dy, zcm @ dy, dT[:N]
    return evaluate


def relaxed_weights(t: np.ndarray, lam: np.ndarray, bin_width: float | None) -> np.ndarray:
    """1 − e^{λ t} per time and mode (len(t), len(λ)), or its mean over [t − w/2, t + w/2] (``bin_width`` w, s;
    needs t >= w/2): 1 − e^{λ (t − w/2)} φ(λ w), φ(z) = (e^z − 1)/z (:func:`lfo.analysis.exp_mean.exp_mean`)."""
    if bin_width is None:
        return -np.expm1(np.outer(t, lam))
    return 1.0 - np.exp(np.outer(t - 0.5 * bin_width, lam)) * exp_mean(np.asarray(lam) * bin_width)[None, :]


def predicted_response(scene, protocol: str, t: np.ndarray, step: float = 0.1, model=None,
                       basis: ResponseBasis | None = None, bin_width: float | None = None) -> dict[str, np.ndarray]:
    """The linear modes' prediction of the response to ``protocol`` at times ``t`` (s; module docstring).

    ``basis``: the :class:`ResponseBasis` of this scene (and ``model``), if solved already (:func:`response_basis`;
    default: solved here). ``bin_width`` (s): bin means instead of point values (module docstring).
    Returns "kinetic_energy" (J), "fluctuation_energy" (J, the same to first order), "z_cm" (m),
    "temperature_profile" (J, shape (len(t), cells)) as deviations from the initial steady state, "z" (m, the
    cells), and "eigenvalues" (1/s), "amplitudes_kinetic_energy" (J, each mode's share of K's change, complex),
    "unresolved_share" (|K_ρ| / (|K_ρ| + Σ_k |K_k|), K's share in the remainder) and "linear_early_time" (True
    for drive_off: only its early times are predicted, with "kinetic_energy_steady_j" K0, "kinetic_energy_rate_w" dK/dt(0) and "cooling_time_s"
    K0/|dK/dt(0)|).
    """
    from hydro.fv_operator import FVOperator
    from hydro.steady import steady

    if protocol not in PROTOCOLS:
        raise SceneError(f"protocol = {protocol!r} is not allowed; use one of {', '.join(PROTOCOLS)}")
    if not 0.0 < step < 1.0:
        raise SceneError(f"step = {step!r} is not allowed; use 0 < step < 1 (a relative change of a0)")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or np.any(t < 0):
        raise SceneError("t must be a 1-D array of times >= 0 s")
    if bin_width is not None and not (bin_width > 0 and np.all(t >= 0.5 * bin_width * (1 - 1e-12))):
        raise SceneError(f"bin_width = {bin_width!r} is not allowed; use a width > 0 s with every t >= bin_width/2")
    basis = response_basis(scene, model) if basis is None else basis
    if basis.scene != fixed_plate_scene(scene):
        raise SceneError("the response basis is not that of this scene (with its plate fixed); solve it with "
                         "response_basis(scene)")
    fixed, model, state = basis.scene, basis.model, basis.steady
    op = state.operator
    measure_full = kinetic_functional(op)
    if protocol == "drive_off":
        off = FVOperator(fixed, dataclasses.replace(model, bottom="inelastic"), op.grid)
        rate = off.rhs(0.0, state.state) - op.rhs(0.0, state.state)
        K0 = float(measure_full @ state.state)
        dK = float(measure_full @ rate)
        n0 = state.state[op.n_slice]
        dT = rate[op.energy_slice] / (1.5 * n0)
        return {"t": t, "kinetic_energy": dK * t, "fluctuation_energy": dK * t, "z_cm": np.zeros_like(t),
                "temperature_profile": np.outer(t, dT), "z": op.grid.centres.copy(), "kinetic_energy_rate_w": dK,
                "kinetic_energy_steady_j": K0, "cooling_time_s": K0 / abs(dK) if dK != 0 else np.inf,
                "linear_early_time": True}
    lin = basis.linearisation
    modes = basis.modes
    lam = np.array([m.eigenvalue for m in modes])
    factor = 1.0 + step if protocol == "step_up" else 1.0 - step
    moved = steady(drive_scene(fixed, factor), model, grid=op.grid, initial=state)
    change = ((moved.state - lin.y0) / lin.scale)[lin.keep]
    c, rho = modal_amplitudes(lin.system, modes, change)
    weights = relaxed_weights(t, lam, bin_width)
    measure = observables(lin, op)
    per_mode = [measure(m.vector) for m in modes]
    K_modes = np.array([k for k, _, _ in per_mode])
    Z_modes = np.array([z for _, z, _ in per_mode])
    T_modes = np.array([T for _, _, T in per_mode])
    twice = np.array([2.0 if m.is_oscillatory else 1.0 for m in modes])
    K_rho, Z_rho, T_rho = measure(rho)
    theta, ritz = remainder_modes(lin.system, rho)
    left = 1.0 - relaxed_weights(t, theta, bin_width)      # e^{θ_j t} (or its bin mean): ρ's part not yet relaxed
    per_ritz = [measure(u) for u in ritz.T]
    K_ritz = np.array([k for k, _, _ in per_ritz])
    K_rem = K_rho - (left @ K_ritz).real
    growing = theta.real > 0.0                     # a slow decaying part of ρ (creeping modes) may stay
    unrelaxed = abs(np.exp(theta[growing] * REMAINDER_CHECK_TIME) @ K_ritz[growing])
    if not np.all(np.isfinite(K_rem)) or unrelaxed > REMAINDER_LEFT * abs(K_rho) + 1e-300:
        raise SolverError(f"the remainder's growing Ritz modes hold at t = {REMAINDER_CHECK_TIME:g} s "
                          f"({unrelaxed:.3g} J of "
                          f"its {abs(K_rho):.3g} J left in K; a Ritz value with Re > 0 in the non-normal Krylov space); "
                          "try another grid or REMAINDER_KRYLOV")
    Z_rem = Z_rho - (left @ np.array([z for _, z, _ in per_ritz])).real
    T_rem = T_rho.real - (left @ np.array([T for _, _, T in per_ritz]).reshape(theta.size, op.n_cells)).real
    coef = weights * (twice * c)[None, :]
    amplitudes = twice * c * K_modes
    total = abs(K_rho) + np.sum(np.abs(amplitudes))
    kinetic = (coef * K_modes[None, :]).real.sum(axis=1) + K_rem
    return {
        "t": t,
        "kinetic_energy": kinetic,
        "fluctuation_energy": kinetic,
        "z_cm": (coef * Z_modes[None, :]).real.sum(axis=1) + Z_rem,
        "temperature_profile": (coef @ T_modes).real + T_rem,
        "z": op.grid.centres.copy(),
        "eigenvalues": lam,
        "amplitudes_kinetic_energy": amplitudes,
        "unresolved_share": float(abs(K_rho) / total) if total > 0 else 0.0,
        "skipped_shifts": list(basis.skipped_shifts),
        "kinetic_energy_steady_change_j": float(measure_full @ (moved.state - state.state)),
        "linear_early_time": False,
    }


def kinetic_functional(op) -> np.ndarray:
    """k with K = k · y at u = 0: A ∫ E dz (J), the grains' kinetic energy about a state at rest."""
    k = np.zeros(op.n_state)
    k[op.energy_slice] = op.scene.area * op.grid.widths
    return k
