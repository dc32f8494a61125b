"""The modes route of ``lfo timescales`` measured as the measured routes are, and τ_diss one quantity in all routes.

- τ_diss is the drive-off's initial cooling time E(0)/|dE/dt(0)| of the fluctuation energy: a measured route
  reports it from its exp fit (τ (c + a)/a), which on a synthetic cooling curve of known E(0) and dE/dt(0)
  recovers it within its error, and differs from the fit's τ when the offset c is not 0;
- the modes report K0/|dK/dt(0)| of the fixed plate's steady state, which here is computed independently: K0
  as A ∫ E dz of the steady state, dK/dt as the energy balance with the plate at rest (the heat flux through
  the plate, now an inelastic wall at rest, less the cooling and the side-wall loss, from the operator's
  diagnostics; docs/physics.md §5.6);
- the fixed plate's steady state is solved once (plus once per stepped drive, the states the steps relax to) and
  its linearisation once, each shift of the eigen search once, for all three protocols and the named modes.
"""

import dataclasses
from collections import Counter

import numpy as np
import pytest

from lfo.analysis.step_response import Response
from lfo.app.timescales import COOLING_FLOOR, Protocol, measure
from lfo.core.scene import Scene


def cooling_windows(t, c, a, tau, noise, windows, seed):
    """Windows (windows, bins) of E = c + a e^(−t/τ) with independent Gaussian noise of rms ``noise``."""
    rng = np.random.default_rng(seed)
    return c + a * np.exp(-t / tau) + noise * rng.standard_normal((windows, t.size))


@pytest.mark.parametrize("c", [0.0, 0.4])
def test_measured_route_reports_the_initial_cooling_time(c):
    """E(0)/|E'(0)| = τ (c + a)/a recovered within 3 jackknife errors, on sample-resolution bins of 0.5 ms."""
    fs, tau, a = 2000.0, 5e-3, 1.0
    t = (np.arange(int(0.15 * fs)) + 0.5) / fs
    samples = cooling_windows(t, c, a, tau, 0.02, 8, seed=3)
    response = Response("drive_off", "fluctuation_energy", t, samples.mean(axis=0),
                        samples.std(axis=0, ddof=1) / np.sqrt(8), samples)
    out = measure({("drive_off", "fluctuation_energy"): response}, "synthetic")
    truth = tau * (c + a) / a
    value, err = out.times["tau_diss"], out.errors["tau_diss"]
    assert abs(value - truth) < 3 * err, (value, err, truth)
    assert err < 0.1 * truth and out.resolved["tau_diss"]
    fit = out.fits[("drive_off", "fluctuation_energy")]
    assert fit.params["tau"] == pytest.approx(tau, rel=0.1)           # the decay time of the excess over c
    if c > 0:                                                         # ... is not the initial cooling time
        assert abs(fit.params["tau"] - truth) > 5 * err
    assert fit.t_fit[-1] < 4 * tau            # stopped where the excess fell to COOLING_FLOOR of its first bin
    assert COOLING_FLOOR == pytest.approx(0.05)


def small_fixed_scene():
    """The default column with the fixed plate's continuum of constant e (the scene's nominal 0.93) on a plug grid
    of 300 cells: a steady state in a fraction of a second."""
    return Scene.default().with_values({"continuum.plate": "fixed", "continuum.plug_grid": 300,
                                        "continuum.closures": "constant", "continuum.contact_friction": False,
                                        "continuum.tc_model": False})


def test_modes_route_solves_once_and_its_tau_diss_is_the_initial_cooling_time(monkeypatch):
    import importlib

    from hydro.fv_operator import FVOperator
    from lfo.app.timescales import mode_times

    steady_module, eigen, modes = (importlib.import_module(m) for m in
                                   ("hydro.steady", "linear_stability.eigen", "linear_stability.modes"))
    steadies, linearised, shifts = [], Counter(), Counter()
    steady, linear, shift_invert = steady_module.steady, modes.fv_linear_system, eigen._shift_invert

    def counted_steady(scene, *args, **kw):
        out = steady(scene, *args, **kw)
        steadies.append((scene.driving.amplitude, out))
        return out

    def counted_linear(op, y, *args, **kw):
        linearised[y.tobytes()] += 1
        return linear(op, y, *args, **kw)

    def counted_shift(system, shift, k, *args):
        shifts[complex(shift)] += 1
        return shift_invert(system, shift, k, *args)

    monkeypatch.setattr(steady_module, "steady", counted_steady)
    monkeypatch.setattr(modes, "fv_linear_system", counted_linear)
    monkeypatch.setattr(eigen, "_shift_invert", counted_shift)
    sc = small_fixed_scene()
    step = 0.1
    out = mode_times(sc, Protocol(step=step))
    a0 = sc.driving.amplitude
    assert sorted(round(a / a0, 12) for a, _ in steadies) == [1 - step, 1.0, 1 + step]
    assert list(linearised.values()) == [1]
    assert max(shifts.values()) == 1, shifts

    state = next(s for a, s in steadies if a == a0)           # the steady state, independently of the route
    op = state.operator
    K0 = sc.area * op.grid.integrate(state.state[op.energy_slice])
    rest = FVOperator(sc, dataclasses.replace(op.model, bottom="inelastic"), op.grid)
    d = op.diagnostics(0.0, state.state)
    rate = sc.area * (rest.diagnostics(0.0, state.state)["q"][0]
                      - op.grid.integrate(d["dissipation"] + d["side_loss"]))
    assert rate < 0
    assert out.times["tau_diss"] == pytest.approx(K0 / abs(rate), rel=1e-9)
    assert out.named["source"].startswith("eigenmodes")
    assert out.times["tau_heat"] is not None and out.errors["tau_heat"] is None      # fitted, deterministic
    assert ("step_up", "kinetic_energy") in out.fits and ("step_down", "z_cm") in out.responses
