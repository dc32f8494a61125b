"""``lfo figures --quick``: every figure of paper_figures/ drawn from the quick grid's sweep, and the
paper's claims about them checked on those runs (paper_figures.claims; bands of 2 standard errors
propagated from the runs' own jackknife errors).

What the quick grid can resolve: 7 particle runs of 40 s (after a 2 s transient) at d = 1 mm,
L = 5 mm, F = 8 and 12 (N = 200, 300), S_d = 150, 250, 400 at a0 = 4 mm, and a0 = 2 mm at
S_d = 250, F = 12. Each run holds ≈ 400 LFO periods; its jackknife errors are ≈ 1 % on f_LFO,
5-10 % on τ and 10-25 % on I_LFO. So it tells α from 0 and from a value ≈ 0.05-0.1 away
(2 σ_α), an f_LFO difference between two a0 of ≳ 2 %, a slope of τ/τ_d of ≈ 1 per unit B and a
factor 1.5 in I_LFO over the S_d or F range. It cannot test the paper's d = 0.5 and 2.5 mm series,
F = 16, a0 = 1 and 3 mm, S_d = 100 or 500, nor the continuum (no Floquet route: its cost exceeds
these runs'); one seed per point, so the errors are within-run only.

The claims these runs contradict are strict xfails: each records the measured numbers (with the
Scene's default contact law, McNamara & Falcon's saturating law that the paper cites) and flips to
a failure when the physics changes so that the claim holds. Under the earlier default (the power
law floored at r_min = 0.5) five claims failed; under the cited law three of them hold.
"""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from paper_figures import claims
from paper_figures.common import PARTICLES, FigureInput
from paper_figures.make import FIGURES, make_figures

LFO = [sys.executable, "-m", "lfo.app.cli"]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_figures_quick")
    return make_figures(out, quick=True, workers=2, progress=False, say=lambda *a: None)


@pytest.fixture(scope="module")
def rows(made):
    return [r for r in made.outcome.rows if r["status"] == "ok" and r["route"] == PARTICLES]


def test_quick_grid_runs_every_task_and_finds_every_lfo(made, rows):
    assert made.outcome.complete, [r["message"] for r in made.outcome.rows if r["status"] != "ok"]
    assert len(rows) == 7
    missing = [(r["F"], r["S_d"], r["a0"], r["message"]) for r in rows if r["f_lfo_hz"] is None]
    assert not missing


def test_every_figure_is_written_as_png_pdf_and_csv(made):
    names = {p.name for p in made.files}
    for number in FIGURES:
        stems = {n.rsplit(".", 1)[0] for n in names if n.startswith(f"fig{number}_") and n.endswith(".png")}
        assert len(stems) == 1, (number, names)
        stem = stems.pop()
        for ext in ("png", "pdf", "csv"):
            path = made.store.parent / f"{stem}.{ext}"
            assert path.stat().st_size > 1000, path
        with open(made.store.parent / f"{stem}.csv") as handle:
            assert len(list(csv.DictReader(handle))) >= 3, stem


def test_camera_figures_draw_the_camera_file_they_read_and_reuse_it(made):
    """Figs. 3 and 4 (the quick grid's 16 s default-scene run at 250 fps, rendered and read back): Fig. 3's
    CSV is the time-averaged profile of the camera run file in the store, Fig. 4's CSV its z_CM(t) beside the
    grains' at the frame times; drawing them again reuses the run, the movie and both readings."""
    from lfo.core.runfile import RunFile
    from paper_figures import fig3_camera

    data = FigureInput(made.outcome.rows, made.store, made.store.parent, "(test)", quick=True)
    files = fig3_camera.camera_files(data)
    profile = np.loadtxt(made.store.parent / "fig3_camera.csv", delimiter=",", skiprows=1)
    check = np.loadtxt(made.store.parent / "fig4_camera_check.csv", delimiter=",", skiprows=1)
    with RunFile(files.camera) as cam, RunFile(files.run) as rf:
        np.testing.assert_allclose(profile[:, 0], cam.stats["profile_z"])
        np.testing.assert_allclose(profile[:, 1], cam.stats["profile_density"], equal_nan=True)
        np.testing.assert_array_equal(check[:, 2], cam.timeseries("z_cm"))
        np.testing.assert_array_equal(check[:, 0], rf.frame_times)
        np.testing.assert_array_equal(check[:, 1], rf.timeseries("z_cm")[np.rint(rf.frame_times * rf.fs).astype(int)])
    stamps = {p: p.stat().st_mtime_ns for p in (files.run, files.movie, files.camera, files.unstacked)}
    fig3_camera.draw(data)
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps


def test_camera_round_trip_of_the_quick_run(made):
    """The CI-sized camera round trip (Fig. 4's quick run: 16 s at 250 fps, TIFF). Bounds from
    studies/results/camera_round_trip.md (3 seeds x 120 s at 500 fps, H.264): read with the line-of-sight
    correction, f_LFO of a 16 s piece of the images is +0.1 % off the grains' with sd 1.2 % (20 pieces), so
    within 4 %; the low-passed signals correlate at 0.95, the corrected raw ones at 0.92 (above 0.9 in every seed).

    The mean z_CM, from the geometry of the image. A row's grain fraction saturates where grains stack along the
    line of sight (a row of grains at random in depth covers 1 − exp(−λ), λ the grains its lines of sight cross),
    so the paper's row average under-weights the dense plug against the gas; in the default scene the plug floats
    over the gas the plate heats, which holds more grains than the cold gas above it, so the plain image's z_CM
    lies below the grains'. The line-of-sight reading (λ = −ln(1 − ρ/κ)) undoes the stacking of grains at random
    in depth and keeps each row's centre (the chord of a disc is symmetric): what is left of the stacking and the
    rows' quantisation is less than one pixel, and less than the plain reading's offset."""
    from paper_figures.fig3_camera import PX_PER_MM

    with open(made.store.parent / "fig4_camera_check_summary.csv") as handle:
        c = {k: float(v) for k, v in next(csv.DictReader(handle)).items()}
    assert abs(c["f_lfo_image_unstacked_hz"] / c["f_lfo_grains_hz"] - 1) <= 0.04, c
    assert c["mean_overprediction_m"] < 0.0, c
    assert abs(c["mean_overprediction_unstacked_m"]) < min(1e-3 / PX_PER_MM, abs(c["mean_overprediction_m"])), c
    assert c["correlation_lowpassed"] > 0.9 and c["correlation_raw_unstacked"] > 0.9, c


def test_results_md_is_labelled_quick_and_has_every_quantity(made):
    text = made.results.read_text()
    assert "QUICK grid" in text
    for quantity in ("α, F = 8", "α, F = 12", "β of f̃", "τ/τ_d, weighted mean", "Ĩ_LFO (caption: ÷F)",
                     "Ĩ_LFO (eq. ILFOscaling: ÷F²)", "Ṽ_T²"):
        assert quantity in text, quantity


def test_fig10_csv_has_both_rescalings_related_by_F(made):
    with open(made.store.parent / "fig10_intensity.csv") as handle:
        points = [r for r in csv.DictReader(handle) if r["record"] == "point"]
    assert points
    for r in points:
        assert float(r["i_lfo_tilde_caption"]) == pytest.approx(float(r["i_lfo_tilde"]) / float(r["F"]), rel=1e-12)


def test_every_claim_has_the_points_it_needs(rows):
    """The decisions below are made on these groups (so an xfail cannot hide a missing point)."""
    assert [a["points"] for a in claims.alpha_claims(rows)] == [3, 4]
    assert len(claims.a0_agreement(rows)) == 1
    assert claims.collapse(rows)["series"] == 2
    assert claims.tau_trend(rows)["points"] == 7
    trends = claims.intensity_trends(rows)
    assert [(s["a0_m"], s["points"]) for s in trends["S_d"]] == [(4e-3, 3), (4e-3, 3)]
    assert [(s["S_d"], s["points"]) for s in trends["F"]] == [(150.0, 2), (250.0, 2), (400.0, 2)]


def test_f_lfo_falls_with_S_d(rows):
    """Paper Fig. 6: f_LFO ∝ S_d^(−α) in every series; α > 2 σ_α (measured: 0.32 ± 0.05, 0.39 ± 0.02)."""
    found = claims.alpha_claims(rows)
    assert found and all(a["falls"] for a in found), found


@pytest.mark.xfail(strict=True, reason="quick grid, cited contact law: alpha = 0.318 +- 0.050 at F = 8 agrees with the "
                   "paper's 0.3, but 0.388 +- 0.017 at F = 12 is 5 sigma above it: f_LFO falls faster with S_d at F = 12")
def test_alpha_agrees_with_the_paper_within_two_errors(rows):
    """Paper Fig. 6: α ≈ 0.3; |α − 0.3| < 2 σ_α in every series."""
    found = claims.alpha_claims(rows)
    assert found and all(a["agrees_with_paper"] for a in found), found


def test_two_amplitudes_at_one_S_d_agree(rows):
    """Paper Fig. 6: at S_d = 250, F = 12, a0 = 2 and 4 mm (f0 = 111 and 56 Hz) give one f_LFO within 2 σ
    (measured with the cited contact law: 8.05 and 8.08 Hz, Δ = 0.04 ± 0.11 Hz; with the floor r_min = 0.5
    they differed by 7 σ)."""
    pairs = claims.a0_agreement(rows)
    assert pairs and all(p["agree"] for p in pairs), pairs


def test_f_tilde_against_B_collapses_better_than_f_against_S_d(rows):
    """Paper Fig. 7: one power law through both series fits f̃(B) with a smaller χ²/dof than f_LFO(S_d)
    (measured: 8.5 against 107)."""
    measure = claims.collapse(rows)
    assert measure["better_in_B"], measure


@pytest.mark.xfail(strict=True, reason="quick grid, cited contact law: tau/tau_d = 29-95 (errors 5-13 %); a constant "
                   "37.8 has chi2 = 68.4 for 6 dof (5 % limit 12.6); slope 1.14 +- 0.41 per unit B. The lowest S_d "
                   "(150) gives 67 and 95 at F = 8 and 12, the other points 29-47")
def test_tau_over_tau_d_has_no_trend_in_B(rows):
    """Paper Fig. 9c: τ/τ_d roughly constant: the weighted slope in B within 2 σ of 0 (σ from the runs'
    errors) and a constant compatible with the points (χ², 5 %)."""
    trend = claims.tau_trend(rows)
    assert trend["no_trend"], trend


def test_intensity_rises_with_S_d(rows):
    """Paper Fig. 10: I_LFO grows with S_d in every series at a0 = 4 mm (slope of ln I in ln S_d > 2 σ;
    measured with the cited contact law: 1.23 ± 0.54 at F = 8, 1.19 ± 0.15 at F = 12)."""
    found = claims.intensity_trends(rows)["S_d"]
    assert found and all(s["rises"] for s in found), found


def test_intensity_falls_with_F(rows):
    """Paper Fig. 10: at fixed d, a0, S_d, I_LFO is smaller for F = 12 than for F = 8 (slope < −2 σ;
    measured with the cited contact law: d ln I / d ln F = −2.5, −2.3, −3.3 ± 0.4–0.5 at S_d = 150, 250, 400)."""
    found = claims.intensity_trends(rows)["F"]
    assert found and all(s["falls"] for s in found), found


@pytest.mark.parametrize("args, words", [
    (["--only", "5,11"], "'11' is not a figure"),
    (["--only", "x"], "'x' is not a figure"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers 2 is not allowed with --scheduler"),
])
def test_bad_option_is_one_line_and_exit_2(tmp_path, args, words):
    proc = subprocess.run(LFO + ["figures", "--quick", "--out", str(tmp_path)] + args, capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and words in proc.stderr
    assert not (tmp_path / "store").exists()


@pytest.mark.slow
def test_continuum_floquet_rows_are_drawn_as_lines_and_reported(made, rows, tmp_path):
    """The continuum's Floquet LFO (route floquet; ≈ 15 CPU-s a point, hence slow) at the quick grid's
    F = 12, a0 = 4 mm points: Figs. 6, 7, 9 draw it and RESULTS.md gives its α and τ/τ_d."""
    from lfo.app.sweep.file import sweep_from_dict
    from lfo.app.sweep.run import run_sweep
    from paper_figures import fig6, fig7, fig9
    from paper_figures.common import FigureInput
    from paper_figures.results import markdown

    sweep = sweep_from_dict({"set": {"driving.amplitude": 4e-3},
                             "point": [{"grains.layers": 12, "driving.S_d": s} for s in (150.0, 250.0, 400.0)],
                             "routes": {"floquet": {"model": "main"}}})
    outcome = run_sweep(sweep.tasks(), tmp_path / "store", workers=2, progress=False, say=lambda *a: None)
    floquet = [r for r in outcome.rows if r["status"] == "ok" and r["f_lfo_hz"] is not None]
    assert len(floquet) == 3, [r["message"] for r in outcome.rows]
    data = FigureInput(rows + floquet, made.store, tmp_path / "figures", "(test)")
    for module in (fig6, fig7, fig9):
        csv_path = [p for p in module.draw(data) if p.suffix == ".csv"][0]
        with open(csv_path) as handle:
            assert sum(r.get("route") == "floquet" for r in csv.DictReader(handle)) == 3, module
    text = markdown(rows + floquet, "test", "test", "test")
    line = next(t for t in text.splitlines() if t.startswith("| α, F = 12"))
    assert line.rstrip(" |").endswith("(3 pts)") and "— (3 pts)" not in line, line
