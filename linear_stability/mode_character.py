"""What a linear mode is: its energy decomposition, the split of its eigenvalue by term group, its character.

Energy norm (docs/physics.md §5.6). About a state (n0, u0 = 0, T0) a perturbation (δn, δu, δT) has

    ‖δ‖² = ∫ [ ½ m n0 |δu|²  +  ½ (p_n/n0) |δn|²  +  ¾ (n0/T0) |δT|² ] dz        (J/m² per unit²)
             kinetic           compression            thermal

with p_n = ∂p/∂n at fixed T. Without gravity, transport and losses its rate of change is a divergence
(p_T = p/T makes the pdV exchange between the compression and thermal parts cancel), so it is the
quadratic invariant of the linearised Euler equations of the dense gas (Chu's energy); every term of the
right-hand side then changes it by a definite amount.

Rayleigh split. The right-hand side is the sum of four groups of terms, f = Σ_g f_g:

- ``transport``: mass flux, momentum flux (pressure, advection, viscous stress), gravity, side-wall friction,
  and in the energy equation advection, pdV work and viscous heating;
- ``conduction``: the heat flux q = −κ ∂z T − μ ∂z n through the interior faces;
- ``plate``: the plate's energy flux q(0) (its input and its inelastic loss);
- ``dissipation``: collisional cooling (3/2) n ζ T and the side-wall loss Q_side.

Each group is linearised by itself (its own coloured-difference Jacobian J_g, :meth:`hydro.fv_operator.FVOperator.jacobian`
with ``terms``), so that J = Σ_g J_g. For a mode A v = λ v and any inner product, ⟨v, A v⟩ = λ ⟨v, v⟩, hence

    λ = Σ_g λ_g,   λ_g = ⟨v, J_g v⟩ / ⟨v, v⟩      (1/s; ⟨·,·⟩ the energy norm's inner product)

exactly, and Re λ_g is the rate at which the group's terms change the mode's energy norm (½ d‖δ‖²/dt / ‖δ‖²).
In the finite-volume system the near vacuum is slaved (:mod:`linear_stability.fv_linearised`): the norm
is taken over the kept cells and faces, where (Σ_g J_g) δy = λ δy holds; in the P2 system M dx/dt = A x
the split is λ_g = ⟨v, M⁻¹ A_g v⟩ / ⟨v, v⟩ with the same norm assembled on the elements.

Character (:func:`classify`), from the real parts of the split (which terms set the decay) and the shares:

- ``mechanical`` (momentum and z_CM): an underdamped mode, |Im λ| > |Re λ| (an oscillation is an exchange
  between kinetic and compression energy: the LFO, the column's acoustic modes), or a real mode whose
  decay the transport terms dominate, |Re λ_transport| ≥ |Re(λ_conduction + λ_plate)|, |Re λ_dissipation|,
  with kinetic + compression ≥ ½ of its energy norm (creeping, overdamped motion of the column);
- otherwise the mode's decay is set by the heat flux or by the losses: ``thermal`` (conduction-dominated)
  when |Re(λ_conduction + λ_plate)| ≥ |Re λ_dissipation| — conduction inside the column and through the
  plate's boundary condition —, ``dissipative`` (cooling-dominated) otherwise.

Floquet modes of the plate-frame's periodic state (:func:`floquet_characters`): a mode is
δX(t) = e^{λt} X̃(t), X̃ periodic, and with the norm fixed at the state of drive phase 0,
d ln‖δX‖/dt = Re⟨δX, J(t) δX⟩/‖δX‖², so that over one period

    Re λ = (1/P) ∫_0^P Σ_g Re⟨δX, J_g(t) δX⟩/‖δX‖² dt

(ln‖δX(P)‖ − ln‖δX(0)‖ = P Re λ): the split of the decay rate, averaged over the period. δX(t) is
integrated exactly over each step of the period map with J held at the step's start (an exponential
integrator of the linearised equations, :func:`floquet_characters`); its growth over the period differs
from the θ-map's multiplier by the time discretisation (``split_residual``). The imaginary part has no such
split (the phase of X̃ winds); it is not given, and the energy shares are period means.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

GROUPS = ("transport", "conduction", "plate", "dissipation")
"""The term groups of the right-hand side (module docstring)."""
CHARACTERS = ("mechanical", "thermal", "dissipative")
MECHANICAL_SHARE = 0.5
"""A mode whose kinetic + compression parts hold at least this share of its energy norm is mechanical."""


@dataclass(frozen=True)
class ModeCharacter:
    """One mode's eigenvalue λ (1/s), its energy shares, its split λ = Σ_g λ_g and its character.

    ``energy``: kinetic, compression and thermal shares of the energy norm (sum 1); ``split``: λ_g (complex,
    1/s) by :data:`GROUPS`; ``split_residual``: |Σ_g λ_g − λ| / |λ| (round-off and difference error for a
    steady state; for a Floquet mode that of the time discretisation, module docstring).
    """

    eigenvalue: complex
    energy: dict
    split: dict
    split_residual: float
    character: str
    zcm_weight: float = 0.0

    @property
    def decay_time(self) -> float:
        """−1/Re λ, s."""
        return -1.0 / self.eigenvalue.real if self.eigenvalue.real != 0 else np.inf

    def summary(self) -> dict:
        """JSON-ready (SI)."""
        return {"character": self.character, "eigenvalue_real": float(self.eigenvalue.real),
                "eigenvalue_imag": float(self.eigenvalue.imag), "decay_time_s": float(self.decay_time),
                "zcm_weight_m": float(self.zcm_weight),
                "energy": {k: float(v) for k, v in self.energy.items()},
                "split_real": {k: float(np.real(v)) for k, v in self.split.items()},
                "split_imag": {k: float(np.imag(v)) for k, v in self.split.items()},
                "split_residual": float(self.split_residual)}


def classify(eigenvalue: complex, energy: dict, split: dict) -> str:
    """The mode's character from its eigenvalue, energy shares and split (module docstring)."""
    if abs(eigenvalue.imag) > abs(eigenvalue.real):
        return "mechanical"
    transport = abs(np.real(split["transport"]))
    heat_flux = abs(np.real(split["conduction"] + split["plate"]))
    losses = abs(np.real(split["dissipation"]))
    if transport >= max(heat_flux, losses) and energy["kinetic"] + energy["compression"] >= MECHANICAL_SHARE:
        return "mechanical"
    return "thermal" if heat_flux >= losses else "dissipative"


def character_of(eigenvalue: complex, energy: dict, split: dict, zcm_weight: float = 0.0,
                 real_split: bool = False) -> ModeCharacter:
    """A :class:`ModeCharacter` from the energy shares and the split (normalising the shares).

    ``real_split``: only the real parts of the split are defined (Floquet modes): the residual is then
    |Σ_g Re λ_g − Re λ| / |Re λ|."""
    total = sum(energy.values())
    shares = {k: float(v / total) for k, v in energy.items()}
    if real_split:
        residual = abs(sum(np.real(v) for v in split.values()) - eigenvalue.real) / max(abs(eigenvalue.real), 1e-300)
    else:
        residual = abs(sum(split.values()) - eigenvalue) / max(abs(eigenvalue), 1e-300)
    return ModeCharacter(eigenvalue=complex(eigenvalue), energy=shares, split=dict(split), split_residual=float(residual),
                         character=classify(complex(eigenvalue), shares, split), zcm_weight=float(zcm_weight))


# ------------------------------------------------------------------ finite volumes
def fv_term_groups(op, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
    """f(t, y) of :class:`hydro.fv_operator.FVOperator` split into :data:`GROUPS` (each of the state's size).

    conduction: −(q_{i+1} − q_i)/Δz_i of the interior faces' heat flux; plate: q(0)/Δz_0 in cell 0;
    dissipation: −(3/2) n ζ T − Q_side; transport: the rest of f.
    """
    d = op.diagnostics(t, y)
    energy = op.energy_slice
    q = d["q"].copy()
    plate_flux, q[0] = q[0], 0.0
    widths = op.grid.widths
    groups = {name: np.zeros(op.n_state) for name in GROUPS}
    groups["conduction"][energy] = -(q[1:] - q[:-1]) / widths
    groups["plate"][energy.start] = plate_flux / widths[0]
    groups["dissipation"][energy] = -(d["dissipation"] + d["side_loss"])
    groups["transport"] = d["rhs"] - groups["conduction"] - groups["plate"] - groups["dissipation"]
    return groups


def fv_group_jacobians(op, t: float, y: np.ndarray) -> dict[str, sp.csc_matrix]:
    """∂f_g/∂y (FV variables, unscaled) of each group, by central coloured differences."""
    return {name: op.jacobian(t, y, central=True, terms=lambda tt, x, g=name: fv_term_groups(op, tt, x)[g])
            for name in GROUPS}


class FVEnergyNorm:
    """The energy norm of FV perturbations δy about the state y0 on cells 0 … ``top`` (module docstring).

    Cells carry δn and δT = (δE − (3/2) T0 δn)/((3/2) n0), faces 1 … top carry δu = δG/(m n0_face).
    """

    def __init__(self, op, y0: np.ndarray, top: int | None = None):
        self.op = op
        N = op.n_cells
        self.top = N - 1 if top is None else int(top)
        n0 = y0[op.n_slice]
        T0 = y0[op.energy_slice] / (1.5 * n0)
        m = op.scene.mass
        pressure = _cell_pressure_slope(op, n0, T0)
        c, f = slice(0, self.top + 1), slice(0, self.top)          # kept cells, kept faces (1 … top)
        self.n0, self.T0 = n0[c], T0[c]
        self.n_face = op.grid.to_faces(n0)[f]
        self.w_n = 0.5 * pressure[c] / self.n0 * op.grid.widths[c]
        self.w_T = 0.75 * self.n0 / self.T0 * op.grid.widths[c]
        self.w_u = 0.5 * m * self.n_face * op.grid.spacings[f]

    def fields(self, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(δn, δu, δT) on the norm's cells and faces of a full-column δy (linear in δy)."""
        op = self.op
        dn = dy[op.n_slice][: self.top + 1]
        du = dy[op.momentum_slice][: self.top] / (op.scene.mass * self.n_face)
        dT = (dy[op.energy_slice][: self.top + 1] - 1.5 * self.T0 * dn) / (1.5 * self.n0)
        return dn, du, dT

    def parts(self, dy: np.ndarray) -> dict[str, float]:
        """Kinetic, compression and thermal parts of ‖δy‖² (J/m² per unit² of δy)."""
        dn, du, dT = self.fields(dy)
        return {"kinetic": float(np.sum(self.w_u * abs(du) ** 2)),
                "compression": float(np.sum(self.w_n * abs(dn) ** 2)),
                "thermal": float(np.sum(self.w_T * abs(dT) ** 2))}

    def inner(self, a: np.ndarray, b: np.ndarray) -> complex:
        """⟨a, b⟩ (conjugate-linear in a)."""
        an, au, aT = self.fields(a)
        bn, bu, bT = self.fields(b)
        return complex(np.sum(self.w_n * np.conj(an) * bn) + np.sum(self.w_u * np.conj(au) * bu)
                       + np.sum(self.w_T * np.conj(aT) * bT))


def _cell_pressure_slope(op, n0: np.ndarray, T0: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """p_n = ∂p/∂n at fixed T in each cell (Pa m³), central difference of the operator's own pressure."""
    up = op.diagnostics(0.0, op.state(n0 * (1 + h), T0))["p"]
    down = op.diagnostics(0.0, op.state(n0 * (1 - h), T0))["p"]
    return (up - down) / (2 * h * n0)


def fv_characters(lin, modes) -> list[ModeCharacter]:
    """The character of each steady-state mode (:class:`linear_stability.eigen.Mode`) of the FV system ``lin``
    (:class:`linear_stability.fv_linearised.FVLinearisation`), in the order given."""
    op, y0 = lin.op, lin.y0
    jac = fv_group_jacobians(op, 0.0, y0)
    norm = FVEnergyNorm(op, y0, lin.top_cell)
    out = []
    for mode in modes:
        dy = lin.state_perturbation(mode.vector)
        size = norm.inner(dy, dy)
        split = {g: norm.inner(dy, J @ dy) / size for g, J in jac.items()}
        out.append(character_of(mode.eigenvalue, norm.parts(dy), split, mode.zcm_weight))
    return out


# ------------------------------------------------------------------ P2 elements
def p2_characters(p2, modes) -> list[ModeCharacter]:
    """The character of each mode of the P2 system ``p2`` (:class:`linear_stability.p2_linearised.P2Linearisation`,
    with its group matrices and energy norm), by λ_g = ⟨v, M⁻¹ A_g v⟩ / ⟨v, v⟩."""
    lu = splu(sp.csc_matrix(p2.system.mass()))
    out = []
    for mode in modes:
        v = mode.vector
        Ev = p2.energy_matrix @ v
        size = complex(np.conj(v) @ Ev)
        split = {g: complex(np.conj(Ev) @ _solve(lu, A @ v)) / size for g, A in p2.parts.items()}
        parts = {k: float(np.real(np.conj(v) @ (E @ v))) for k, E in p2.energy_parts.items()}
        out.append(character_of(mode.eigenvalue, parts, split, mode.zcm_weight))
    return out


# ------------------------------------------------------------------ Floquet modes
def floquet_characters(period_map, y_star: np.ndarray, modes, samples: int = 5) -> list[ModeCharacter]:
    """The character of each Floquet mode (:class:`linear_stability.eigen.Mode`, vector at drive phase 0) of
    the periodic state y* of ``period_map`` (:class:`hydro.plate_frame.PeriodMap`), module docstring.

    The linearised dynamics dX/dt = J(t) X along the periodic orbit, with J(t) = Σ_g J_g held at its value
    at the start of each of the map's steps, is integrated exactly over each step (X(t_j + s) =
    exp(s J_j) X_j, ``samples`` points per step for Simpson's rule of the rates). Along it the split
    Σ_g ∫ Re⟨X, J_g X⟩/‖X‖² dt = ln(‖X(P)‖/‖X(0)‖) holds exactly; it equals P Re λ insofar as this
    exponential map and the θ-map agree on the mode (``split_residual``: the relative difference, a check of
    the time discretisation). The split has real values (the decay rate's).
    """
    from scipy.integrate import simpson
    from scipy.sparse.linalg import expm_multiply

    op = period_map.op
    norm = FVEnergyNorm(op, y_star)
    steps, h = period_map.steps_per_period, period_map.h
    base, jacobians = np.asarray(y_star, dtype=float), []
    for j in range(steps):
        jacobians.append(fv_group_jacobians(op, j * h, base))
        base = period_map.step(base, j)
    totals = [sp.csc_matrix(sum(jac.values())) for jac in jacobians]
    period = steps * h
    out = []
    for mode in modes:
        X = np.asarray(mode.vector, dtype=complex)
        start = norm.inner(X, X).real
        rates = {g: 0.0 for g in GROUPS}
        shares = {"kinetic": 0.0, "compression": 0.0, "thermal": 0.0}
        for j in range(steps):
            path = expm_multiply(totals[j], X, start=0.0, stop=h, num=samples, endpoint=True)
            sizes = np.array([norm.inner(x, x).real for x in path])
            for g in GROUPS:
                values = [norm.inner(x, jacobians[j][g] @ x).real / size for x, size in zip(path, sizes)]
                rates[g] += simpson(values, dx=h / (samples - 1)) / period
            for x, size in zip(path[:-1], sizes[:-1]):
                for k, v in norm.parts(x).items():
                    shares[k] += v / size / (steps * (samples - 1))
            X = path[-1]
        growth = 0.5 * np.log(norm.inner(X, X).real / start) / period
        character = character_of(mode.eigenvalue, shares, {g: complex(r) for g, r in rates.items()},
                                 mode.zcm_weight, real_split=True)
        residual = abs(growth - mode.eigenvalue.real) / max(abs(mode.eigenvalue.real), 1e-300)
        out.append(dataclasses.replace(character, split_residual=float(residual)))
    return out


def _solve(lu, b: np.ndarray) -> np.ndarray:
    """lu⁻¹ b for a real factorisation and a complex b."""
    return lu.solve(np.ascontiguousarray(b.real)) + 1j * lu.solve(np.ascontiguousarray(b.imag))
