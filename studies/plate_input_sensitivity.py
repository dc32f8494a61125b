"""How much of the continuum's LFO frequency comes from the plate's energy input responding to the gas?

A diagnostic. The LFO mode of the main-job continuum (hydro.model.ContinuumModel.main_job) is
recomputed with the linearised plate input δq0 = (∂q0/∂y) δy changed in the energy row of
the first cell, dE0/dt ∋ q0/Δz0: frozen (δq0 = 0), only its density part or only its energy
part frozen, or its density part multiplied by k. ∂q0/∂y is a central difference of the
operator's face-0 heat flux over the unknowns it depends on. The modified Jacobian is put in
place of ``op.jacobian`` for one call of linear_stability.modes.continuum_modes (a diagnostic,
not a model option). Prints f_LFO (PSD peak) and τ = 1/σ of each variant and writes them to
``--out`` (default studies/results/plate_input_sensitivity.md).

    OMP_NUM_THREADS=1 python studies/plate_input_sensitivity.py [--layers 8 12 16]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hydro.steady import DEFAULT_CELLS, steady
from lfo.core import provenance
from hydro.model import ContinuumModel
from lfo.core.scene import Scene
from linear_stability.modes import continuum_modes

FACTORS = (1.5, 2.0, 3.0)


def plate_flux_gradient(op, y0: np.ndarray, columns) -> np.ndarray:
    """∂q0/∂y (W/m² per state unit) by central differences over ``columns``."""
    scale = op.state_scale(y0)
    g = np.zeros(op.n_state)
    for c in columns:
        h = 1e-6 * scale[c]
        up, down = y0.copy(), y0.copy()
        up[c] += h
        down[c] -= h
        g[c] = (op.diagnostics(0.0, up)["q"][0] - op.diagnostics(0.0, down)["q"][0]) / (2 * h)
    return g


def mode_with(scene, model, state, change: np.ndarray):
    """The LFO mode with ``change`` (per state unit, W/m²) added to ∂q0/∂y in the first cell's energy row."""
    op = state.operator
    row, dz0 = op.energy_slice.start, op.grid.widths[0]
    exact = op.jacobian

    def jacobian(t, y, central=False):
        J = exact(t, y, central=central).tolil()
        for c in np.nonzero(change)[0]:
            J[row, c] += change[c] / dz0
        return J.tocsc()

    op.jacobian = jacobian
    try:
        return continuum_modes(scene, model, steady=state).lfo
    finally:
        del op.jacobian          # back to the class's method


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layers", type=int, nargs="+", default=[8, 12, 16])
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "plate_input_sensitivity.md"),
                        help="table to write (default: %(default)s)")
    args = parser.parse_args(argv)
    record = provenance.stamp()
    model = ContinuumModel.main_job()
    lines = [f"Model: `hydro.model.ContinuumModel.main_job()`, {DEFAULT_CELLS} cells.\n",
             "| F | plate input δq0 | f_LFO (Hz) | τ (s) |", "|---|---|---|---|"]
    for layers in args.layers:
        scene = Scene.default().with_values({"grains.layers": layers})
        state = steady(scene, model)
        op = state.operator
        N = op.n_cells
        density_cols, energy_cols = [0, 1, 2], [2 * N - 1, 2 * N, 2 * N + 1]
        momentum_cols = [N, N + 1]
        g = plate_flux_gradient(op, state.state, density_cols + momentum_cols + energy_cols)
        density, energy = np.zeros_like(g), np.zeros_like(g)
        density[density_cols], energy[energy_cols] = g[density_cols], g[energy_cols]
        variants = [("as is", np.zeros_like(g)), ("input frozen", -g), ("density part frozen", -density),
                    ("energy part frozen", -energy)]
        variants += [(f"density part x {k:g}", (k - 1.0) * density) for k in FACTORS]
        for name, change in variants:
            m = mode_with(scene, model, state, change)
            lines.append(f"| {layers} | {name} | {m.psd_peak_frequency:.3f} | {1.0 / m.decay_rate:.3f} |")
            print(lines[-1], flush=True)
    provenance.write_markdown(args.out, "Plate-input sensitivity of the continuum's LFO", "\n".join(lines), record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
