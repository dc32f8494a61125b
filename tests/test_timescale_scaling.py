"""The exponents of the time scales over a sweep (lfo.app.sweep.scaling) and the sweep's timescales routes.

- ln τ = c + p ln F + q ln(a0 f0/g) recovers the exponents of an exact power law to round-off, and on noisy
  values with known errors its 95 % intervals cover the true exponents at the nominal rate;
- the paper's exponents are flagged where the data follow another law, unresolved rows are left out;
- the ``timescales`` route of a sweep, on run files of known responses, gives their relaxation and oscillation
  times, and its file options are checked.
"""

import math

import numpy as np
import pytest

from lfo.app.sweep.scaling import AGREEMENT_SIGMAS, exponents, power_law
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
    # paper: (1, 1); the data's exact (0.7, 1.3) are not it, p below and q above
    assert not fit["p_holds"] and not fit["q_holds"]
    assert fit["p_sigmas"] < -AGREEMENT_SIGMAS and fit["q_sigmas"] > AGREEMENT_SIGMAS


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


TRUE_TIMES = {"tau_heat": 0.15, "tau_osc": 1.0 / 50.0, "tau_lfo": 0.1, "tau_diss": 0.03}
"""The times (s) of the synthetic protocol runs (:func:`synthetic_protocol_runs`)."""


def synthetic_protocol_runs(scene, protocol, folder, rng, noise=2e-3):
    """Run files in the place of the particle runs of ``protocol`` on ``scene``, under the names that
    lfo.app.timescales.particle_times gives them (so the route reuses them), holding exact laws with the
    TRUE_TIMES: after each switch of a0 the kinetic energy K relaxes to its new level K0 (a0/a0_base)² as
    e^(−t/τ_heat) and z_CM to Z0 a0/a0_base as e^(−t/τ_lfo) cos(t/τ_osc); after the drive stops z_CM stays put
    (no flight: the fluctuation energy is K) and K decays as e^(−t/τ_diss); relative white noise ``noise``."""
    from lfo.app.routes import run_file_name
    from lfo.core.drive_schedule import DriveSchedule
    from lfo.core.runfile import RunFileWriter

    folder.mkdir(parents=True)
    K0, Z0 = 1e-4, 5e-3
    for kind in ("step", "off"):
        run_scene = protocol.scene(scene, kind, 0)
        fs = run_scene.run.sample_rate
        t = np.arange(int(round(run_scene.run.duration * fs)) + 1) / fs
        schedule = DriveSchedule.from_scene(run_scene)
        K, z = np.full(t.size, K0), np.full(t.size, Z0)
        for switch in schedule.switches:
            after, since = t >= switch.time, t[t >= switch.time] - switch.time
            level = switch.a0_after / schedule.base_amplitude
            if switch.protocol == "drive_off":
                K[after] = K0 * np.exp(-since / TRUE_TIMES["tau_diss"])
                continue
            K_before, z_before = K[after][0], z[after][0]
            K[after] = K0 * level**2 + (K_before - K0 * level**2) * np.exp(-since / TRUE_TIMES["tau_heat"])
            if switch.protocol != "drive_on":
                z[after] = Z0 * level + (z_before - Z0 * level) * (np.exp(-since / TRUE_TIMES["tau_lfo"])
                                                                   * np.cos(since / TRUE_TIMES["tau_osc"]))
        path = folder / run_file_name(run_scene, f"timescales-{kind}", run_scene.run.duration)
        writer = RunFileWriter.create(path, run_scene, route="particles", fs=fs)
        writer.append_block({"kinetic_energy": K * (1 + noise * rng.standard_normal(t.size)),
                             "z_cm": z * (1 + noise * rng.standard_normal(t.size))})
        writer.finish()


def test_sweep_route_recovers_the_times_of_known_responses(tmp_path):
    """A one-point sweep's timescales route on run files of known responses (synthetic_protocol_runs, reused by the
    route in place of particle runs; 8 windows per protocol): its τ_heat, τ_osc, τ_lfo and τ_diss are the TRUE_TIMES
    within 4 of their jackknife errors and 1 %, each resolved."""
    from lfo.app.sweep.file import sweep_from_dict
    from lfo.app.sweep.tasks import RUNS, protocol_of, run_task

    sweep = sweep_from_dict({"set": {"grains.layers": 4}, "routes": {"timescales": {
        "seeds": [3], "hold": 1.0, "repeats": 8, "start": 0.3, "off_recover": 0.6}}})
    task = sweep.tasks()[0]
    folder = tmp_path / RUNS / task.name
    synthetic_protocol_runs(task.scene(), protocol_of(task.options), folder, np.random.default_rng(4))
    written = sorted(folder.iterdir())
    row = run_task(task, tmp_path)
    assert row["status"] == "ok", row["message"]
    assert sorted(folder.iterdir()) == written                  # reused, nothing simulated
    for scale, true in TRUE_TIMES.items():
        value, err = row[f"{scale}_s"], row[f"{scale}_err_s"]
        assert row[f"{scale}_resolved"] and err > 0, (scale, row)
        assert abs(value - true) <= 4 * err and abs(value - true) <= 0.01 * true, (scale, value, err, true)
