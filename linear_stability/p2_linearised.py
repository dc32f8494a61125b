"""Independent P2 finite-element discretisation of the linearised 1-D continuum.

This is the cross-check of the finite-volume eigenvalues: the same equations
(docs/physics.md §4.1) linearised by hand around a steady profile ``n0(z), T0(z), u0 = 0`` and
discretised with continuous finite elements (scikit-fem; quadratic for δu and δT, linear for δn,
see "Elements" below), with no code shared with the
finite-volume operator except the pointwise constitutive laws.

Linearised equations (δ: perturbation; p_n = ∂p/∂n etc., all at (n0, T0)):

    ∂t δn            = −∂z(n0 δu)
    m n0 ∂t δu       = −∂z δp + ∂z(μ_v ∂z δu) − m g δn − β δu
    (3/2) n0 ∂t δT   = −(3/2) n0 T0' δu − ∂z δq − p0 ∂z δu − δΛ
    δp = p_n δn + p_T δT,   δΛ = Λ_n δn + Λ_T δT,
    δq = −(κ_n δn + κ_T δT) T0' − κ ∂z δT − (μ_n δn + μ_T δT) n0' − μ ∂z δn,

with μ_v = 4η/3 + γ_b (Pa s), κ and μ the heat-flux coefficients of q = −κ T' − μ n',
Λ(n, T) the energy sink per volume (W/m³: collisional cooling (3/2) n ζ T plus side-wall
losses), β(n, T) an optional linear drag (kg/(m³ s)); the viscous heating (∂z u)² is of
second order. Walls: δu = 0 at z = 0 and z = H (or, at the top, the drag of a near-vacuum
slab, ``top_resistance``); top adiabatic (δq = 0); bottom one of
``"adiabatic"``, ``"temperature"`` (δT(0) = 0) or ``"flux"`` (q(0) = J(n, T) at the wall,
so δq(0) = J_n δn + J_T δT). The weak form integrates the flux divergences by parts, so
mass is conserved exactly (the density equation's test function 1 gives d/dt ∫δn = 0).

Elements: δu and δT are continuous quadratics (P2), δn is a continuous linear (P1), the
Taylor–Hood pair for the pressure–velocity coupling (the staggered grid's counterpart in the
finite-volume operator). Equal order is not stable here: a P2 density of values 1 at the
vertices and −½ at the midpoints is orthogonal to every w′ of a quadratic w on each element, so
the pressure gradient does not act on it (at constant p_n; nearly so where p_n varies), and the
density equation has no diffusion to damp it. Such modes, moved only by the weak couplings
(cooling, the density heat flux), appear as clusters of slow real modes whose number grows with
the elements and whose rates do not converge; they hybridise with the column's slow thermal
and dissipative modes (docs/physics.md §5.5). The P1 density removes them and keeps the
acoustic eigenvalues fourth-order accurate. All forms are assembled on the P2 basis; the
density's trial and test space is the P1 subspace, x_n(P2 nodes) = P x_n(vertices) with P the
P1 interpolation, so its blocks are Pᵀ K, K P and Pᵀ K P.

The result is ``M dx/dt = A x`` with x = [δn at the element vertices, δu at interior P2 nodes,
δT at free P2 nodes], returned as a :class:`~linear_stability.eigen.LinearSystem` with the z_CM
functional δz_CM = ∫ z δn dz / ∫ n0 dz and a kick of uniform δu = 1 m/s.

Pointwise derivatives of the constitutive laws are central differences with relative step
1e-6 (error ~1e-12 relative, far below the discretisation error).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementLineP1, ElementLineP2, LinearForm, MeshLine, asm

from lfo.core.errors import SolverError
from linear_stability.eigen import LinearSystem

Law = Callable[[np.ndarray, np.ndarray], np.ndarray]


def _zero(n, T):
    return np.zeros_like(n)


@dataclass(frozen=True)
class Medium:
    """Pointwise constitutive laws (vectorised numpy functions of n [1/m³], T [J]); SI.

    pressure p (Pa); viscosity μ_v = 4η/3 + γ_b (Pa s); conductivity κ (1/(m s), T in J);
    density_heat_flux μ (J m²/s... such that μ ∂z n is W/m²); sink Λ (W/m³);
    drag β (kg/(m³ s)); wall_flux J(n_w, T_w) (W/m², only for bottom="flux").
    """

    grain_mass: float
    gravity: float
    pressure: Law
    viscosity: Law = _zero
    conductivity: Law = _zero
    density_heat_flux: Law = _zero
    sink: Law = _zero
    drag: Law = _zero
    wall_flux: Law | None = None

    @classmethod
    def ideal_elastic(cls, grain_mass: float, gravity: float, drag_rate: float = 0.0) -> "Medium":
        """Elastic ideal gas p = n T without transport; optional drag β = m n γ (γ = drag_rate, 1/s)."""
        return cls(grain_mass=grain_mass, gravity=gravity, pressure=lambda n, T: n * T,
                   drag=lambda n, T: grain_mass * n * drag_rate)


def _partials(law: Law, n: np.ndarray, T: np.ndarray, h: float = 1e-6):
    """(law, ∂law/∂n, ∂law/∂T) at (n, T) by central differences."""
    dn, dT = h * np.abs(n) + 1e-300, h * np.abs(T) + 1e-300
    f = law(n, T)
    fn = (law(n + dn, T) - law(n - dn, T)) / (2 * dn)
    fT = (law(n, T + dT) - law(n, T - dT)) / (2 * dT)
    return f, fn, fT


@dataclass(frozen=True)
class P2Linearisation:
    """The assembled P2 system and what is needed to read its vectors."""

    system: LinearSystem
    basis: Basis
    free_u: np.ndarray   # P2 node indices carrying δu
    free_T: np.ndarray   # P2 node indices carrying δT
    density: sp.csr_matrix = None   # P: δn at the P2 nodes = P @ (δn at the vertices), the P1 interpolation
    parts: dict = None           # A split by term group (transport, conduction, plate, dissipation): A = Σ parts
    energy_parts: dict = None    # kinetic, compression, thermal matrices of the energy norm (linear_stability.mode_character)
    energy_matrix: object = None  # their sum

    def fields(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Split a state vector into nodal δn, δu, δT on all P2 nodes (sorted by z) and z."""
        nn, nv = self.basis.N, self.density.shape[1]
        order = np.argsort(self.basis.doflocs[0])
        du, dT = np.zeros(nn, x.dtype), np.zeros(nn, x.dtype)
        du[self.free_u] = x[nv:nv + len(self.free_u)]
        dT[self.free_T] = x[nv + len(self.free_u):]
        return {"z": self.basis.doflocs[0][order], "n": (self.density @ x[:nv])[order], "u": du[order],
                "T": dT[order]}


def linearise_p2(nodes: np.ndarray, n0: Callable, T0: Callable, medium: Medium,
                 bottom: str = "adiabatic", top_resistance: float | None = None) -> P2Linearisation:
    """Assemble ``M dx/dt = A x`` on the element vertices ``nodes`` (m, increasing, 0..H).

    n0, T0: callables z -> steady number density (1/m³) and temperature (J), evaluated at the
    P2 nodes; their derivatives are those of the P2 interpolant.
    top_resistance: None for a wall at the top (δu = 0); or R = ∫ dz/μ_v (m/(Pa s)) of a
    quasi-static viscous slab of near vacuum between the top node and a wall above it: δu
    is then free at the top, where the slab exerts the momentum flux δu/R and carries the
    mass flux n0 δu away (see :mod:`linear_stability.fv_linearised`).
    """
    if bottom not in ("adiabatic", "temperature", "flux"):
        raise SolverError(f"bottom wall {bottom!r} not one of 'adiabatic', 'temperature', 'flux'")
    if bottom == "flux" and medium.wall_flux is None:
        raise SolverError("bottom='flux' needs Medium.wall_flux J(n, T)")
    nodes = np.asarray(nodes, float)
    if nodes.ndim != 1 or len(nodes) < 3 or np.any(np.diff(nodes) <= 0):
        raise SolverError("P2 nodes must be an increasing 1-D array of at least 3 points")
    mesh = MeshLine(nodes)
    basis = Basis(mesh, ElementLineP2(), intorder=6)
    zdof = basis.doflocs[0]
    density = sp.csr_matrix(Basis(mesh, ElementLineP1()).probes(basis.doflocs))   # P (module docstring)
    n0_h, T0_h = basis.interpolate(n0(zdof)), basis.interpolate(T0(zdof))
    m, g = medium.grain_mass, medium.gravity

    n, T = np.asarray(n0_h), np.asarray(T0_h)          # at the quadrature points
    p, pn, pT = _partials(medium.pressure, n, T)
    k, kn, kT = _partials(medium.conductivity, n, T)
    mu, mun, muT = _partials(medium.density_heat_flux, n, T)
    _, Ln, LT = _partials(medium.sink, n, T)
    coef = dict(n=n, dn=np.asarray(n0_h.grad[0]), dT=np.asarray(T0_h.grad[0]), p=p, pn=pn, pT=pT,
                mv=medium.viscosity(n, T), k=k, kn=kn, kT=kT, mu=mu, mun=mun, muT=muT, Ln=Ln, LT=LT,
                beta=medium.drag(n, T))

    def form(expr):
        @BilinearForm
        def f(u, v, w):
            return expr(u, u.grad[0], v, v.grad[0], coef)
        return asm(f, basis)

    # each block: (trial value, trial gradient, test value, test gradient, coefficients), by the term
    # groups of linear_stability.mode_character (transport, conduction, plate, dissipation)
    masses = {
        "Mnn": lambda a, da, b, db, c: a * b,
        "Muu": lambda a, da, b, db, c: m * c["n"] * a * b,
        "MTT": lambda a, da, b, db, c: 1.5 * c["n"] * a * b,
    }
    blocks = {
        ("Anu", "transport"): lambda a, da, b, db, c: db * c["n"] * a,
        ("Aun", "transport"): lambda a, da, b, db, c: db * c["pn"] * a - m * g * b * a,
        ("Auu", "transport"): lambda a, da, b, db, c: -db * c["mv"] * da - c["beta"] * b * a,
        ("AuT", "transport"): lambda a, da, b, db, c: db * c["pT"] * a,
        ("ATn", "conduction"): lambda a, da, b, db, c: db * (-c["kn"] * c["dT"] * a - c["mun"] * c["dn"] * a
                                                             - c["mu"] * da),
        ("ATn", "dissipation"): lambda a, da, b, db, c: -c["Ln"] * b * a,
        ("ATu", "transport"): lambda a, da, b, db, c: -1.5 * c["n"] * c["dT"] * b * a - c["p"] * b * da,
        ("ATT", "conduction"): lambda a, da, b, db, c: db * (-c["kT"] * c["dT"] * a - c["k"] * da
                                                             - c["muT"] * c["dn"] * a),
        ("ATT", "dissipation"): lambda a, da, b, db, c: -c["LT"] * b * a,
    }
    # the energy norm of linear_stability.mode_character: ½ (p_n/n0) δn², ½ m n0 δu², ¾ (n0/T0) δT²
    norms = {
        "compression": lambda a, da, b, db, c: 0.5 * c["pn"] / c["n"] * a * b,
        "kinetic": lambda a, da, b, db, c: 0.5 * m * c["n"] * a * b,
        "thermal": lambda a, da, b, db, c: 0.75 * c["n"] / c["T"] * a * b,
    }
    coef["T"] = T
    K = {name: form(expr).tolil() for name, expr in masses.items()}
    parts = {key: form(expr).tolil() for key, expr in blocks.items()}
    E = {name: form(expr) for name, expr in norms.items()}

    bottom_dof = int(np.argmin(zdof))
    top_dof = int(np.argmax(zdof))
    if bottom == "flux":
        nw, Tw = np.array([n0(nodes[:1])[0]]), np.array([T0(nodes[:1])[0]])
        _, Jn, JT = _partials(medium.wall_flux, nw, Tw)
        for name, value in (("ATn", Jn[0]), ("ATT", JT[0])):
            parts[(name, "plate")] = sp.lil_matrix((basis.N, basis.N))
            parts[(name, "plate")][bottom_dof, bottom_dof] = value

    if top_resistance is not None:
        parts[("Auu", "transport")][top_dof, top_dof] -= 1.0 / top_resistance
        parts[("Anu", "transport")][top_dof, top_dof] -= n0(nodes[-1:])[0]
    all_dofs = np.arange(basis.N)
    walls = [bottom_dof] if top_resistance is not None else [bottom_dof, top_dof]
    free_u = np.setdiff1d(all_dofs, walls)
    free_T = np.setdiff1d(all_dofs, [bottom_dof]) if bottom == "temperature" else all_dofs
    idx = {"n": all_dofs, "u": free_u, "T": free_T}
    size = {"n": density.shape[1], "u": len(free_u), "T": len(free_T)}

    def block(matrix, row, col):
        """The (row, col) block of a P2 matrix, the density's rows and columns on its P1 subspace."""
        out = sp.csr_matrix(matrix)[idx[row]][:, idx[col]]
        out = density.T @ out if row == "n" else out
        return sp.csr_matrix(out @ density if col == "n" else out)

    def operator(group):
        """The group's part of A (None-free: absent blocks are zero)."""
        def b(name, row, col):
            matrix = parts.get((name, group))
            return block(matrix, row, col) if matrix is not None else sp.csr_matrix((size[row], size[col]))
        return sp.bmat([[b("Ann", "n", "n"), b("Anu", "n", "u"), b("AnT", "n", "T")],
                        [b("Aun", "u", "n"), b("Auu", "u", "u"), b("AuT", "u", "T")],
                        [b("ATn", "T", "n"), b("ATu", "T", "u"), b("ATT", "T", "T")]], format="csc")

    groups = {group: operator(group) for group in ("transport", "conduction", "plate", "dissipation")}
    A = sp.csc_matrix(sum(groups.values()))
    M = sp.block_diag([block(K["Mnn"], "n", "n"), block(K["Muu"], "u", "u"), block(K["MTT"], "T", "T")],
                      format="csc")
    zero = {key: sp.csr_matrix((size[key], size[key])) for key in idx}
    energy_parts = {
        "kinetic": sp.block_diag([zero["n"], block(E["kinetic"], "u", "u"), zero["T"]], format="csr"),
        "compression": sp.block_diag([block(E["compression"], "n", "n"), zero["u"], zero["T"]], format="csr"),
        "thermal": sp.block_diag([zero["n"], zero["u"], block(E["thermal"], "T", "T")], format="csr"),
    }

    @LinearForm
    def first_moment(v, w):
        return w.x[0] * v

    @LinearForm
    def integral(v, w):
        return w["n0"] * v

    column_number = asm(integral, basis, n0=n0_h).sum()   # ∫ n0 dz, 1/m²
    zcm = np.concatenate([density.T @ asm(first_moment, basis) / column_number,
                          np.zeros(len(free_u) + len(free_T))])
    kick = np.concatenate([np.zeros(size["n"]), np.ones(len(free_u)), np.zeros(len(free_T))])
    return P2Linearisation(LinearSystem(A=A, M=M, zcm=zcm, kick=kick), basis, free_u, free_T, density, groups,
                           energy_parts, sp.csr_matrix(sum(energy_parts.values())))
