"""The exponents of the time scales over a sweep (lfo.app.sweep.scaling) and the sweep's timescales routes.

- ln τ = c + p ln F + q ln(a0 f0/g) recovers the exponents of an exact power law to round-off, and on noisy
  values with known errors its 95 % intervals cover the true exponents at the nominal rate;
- the paper's exponents are flagged where the data follow another law, unresolved rows are left out;
- the ``timescales`` route of a sweep gives the same row as ``lfo timescales``' particle route on the same
  run files (one pipeline), and its file options are checked.
"""

import math

import numpy as np
import pytest

from lfo.app.sweep.scaling import exponents, power_law
from lfo.core.errors import UserError

G = 9.81


def grid_rows(law, noise=0.0, rng=None, resolved=True):
    """Sweep rows on F = 4 … 16 × S_d = 100 … 500 (d = 1 mm, a0 = 4 mm) with tau_heat = law(F, a0 f0/g)."""
    rows = []
    for F in (4.0, 8.0, 12.0, 16.0):
        for S_d in (100.0, 150.0, 200.0, 300.0, 500.0):
            a0 = 4e-3
            f0 = math.sqrt(S_d * G * 1e-3) / (2 * math.pi * a0)
            x = a0 * f0 / G
            tau = law(F, x)
            err = noise * tau
            if rng is not None:
                tau *= math.exp(noise * rng.standard_normal())
            rows.append({"F": F, "S_d": S_d, "a0": a0, "f0": f0, "tau_heat_s": tau,
                         "tau_heat_err_s": err if noise else None, "tau_heat_resolved": resolved})
    return rows


def test_exact_power_law_is_recovered():
    fit = exponents(grid_rows(lambda F, x: 0.3 * F**0.7 * x**1.3), "tau_heat")
    assert fit["p"] == pytest.approx(0.7, abs=1e-10) and fit["q"] == pytest.approx(1.3, abs=1e-10)
    assert fit["points"] == 20 and fit["left_out"] == 0
    assert not fit["p_holds"] and fit["q_holds"] is not None          # paper: (1, 1); p = 0.7 exactly is not 1


def test_weighted_intervals_cover_the_true_exponents():
    """5 % log-normal scatter with its error given: the 95 % intervals (Student, 17 dof) cover p and q in ≥ 90 of
    100 noise draws and the 68 % ones in no more than 80."""
    from scipy import stats

    q95, q68 = stats.t.ppf(0.975, 17), stats.t.ppf(0.8413, 17)
    hits = {"p": [0, 0], "q": [0, 0]}
    for seed in range(100):
        fit = exponents(grid_rows(lambda F, x: F * x, noise=0.05, rng=np.random.default_rng(seed)), "tau_heat")
        for key in hits:
            z = abs(fit[key] - 1.0) / fit[f"{key}_err"]
            hits[key][0] += z <= q95
            hits[key][1] += z <= q68
    assert all(h[0] >= 90 and h[1] <= 80 for h in hits.values()), hits


def test_papers_scaling_holds_on_its_own_law_and_unresolved_rows_are_left_out():
    rng = np.random.default_rng(1)
    rows = grid_rows(lambda F, x: 2.0 * F * x, noise=0.05, rng=rng)
    rows += grid_rows(lambda F, x: 1e3 * F * x, noise=0.05, rng=rng, resolved=False)   # would wreck the fit
    fit = exponents(rows, "tau_heat")
    assert fit["left_out"] == 20 and fit["points"] == 20
    assert fit["p_holds"] and fit["q_holds"]
    flat = exponents(grid_rows(lambda F, x: 2.0 * x, noise=0.05, rng=rng), "tau_heat")     # no F dependence
    assert not flat["p_holds"] and flat["p_sigmas"] < -3 and flat["q_holds"]


def test_too_few_points_is_no_fit():
    assert "p" not in power_law([4, 8, 12], [1e-3, 2e-3, 3e-3], [1.0, 2.0, 3.0])


@pytest.mark.parametrize("options, words", [({"repeats": 0}, "routes.timescales.repeats = 0"),
                                            ({"hold": -1.0}, "routes.timescales.hold = -1.0"),
                                            ({"duration": 3.0}, "routes.timescales.duration")])
def test_bad_timescales_route_options_are_one_line(options, words):
    from lfo.app.sweep.file import sweep_from_dict

    with pytest.raises(UserError) as caught:
        sweep_from_dict({"routes": {"timescales": options}})
    assert words in str(caught.value) and "\n" not in str(caught.value)


def test_sweep_route_is_the_commands_particle_route(tmp_path):
    """A one-point sweep's timescales row (4 layers, short holds) against lfo.app.timescales.particle_times on the
    run files the task wrote (reused, not run again): the same times, errors and resolved flags."""
    from lfo.app.sweep.file import sweep_from_dict
    from lfo.app.sweep.tasks import RUNS, protocol_of, run_task
    from lfo.app.timescales import SCALES, particle_times

    sweep = sweep_from_dict({"set": {"grains.layers": 4}, "routes": {"timescales": {
        "seeds": [3], "hold": 0.2, "repeats": 3, "start": 0.3, "off_recover": 0.6}}})
    task = sweep.tasks()[0]
    row = run_task(task, tmp_path)
    assert row["status"] == "ok", row["message"]
    times = particle_times(task.scene(), protocol_of(task.options), tmp_path / RUNS / task.name, progress=False)
    assert all(n.startswith("reused") for n in times.notes[:2])
    for scale in SCALES:
        assert row[f"{scale}_s"] == times.times.get(scale)
        assert row[f"{scale}_err_s"] == times.errors.get(scale)
    assert row["tau_diss_s"] is not None and row["cpu_seconds"] > 0
