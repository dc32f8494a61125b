"""``lfo figures --quick``: every figure of paper_figures/ drawn from the quick grid's sweep, and the
paper's claims about them checked on those runs (paper_figures.claims; bands of 2 standard errors
propagated from the runs' own jackknife errors).

What the quick grid can resolve: 7 particle runs of 16 s (after a 2 s transient) at d = 1 mm,
F = 4 and 6 (N = 100, 150), S_d = 100, 200, 400, a0 = 4 mm (2 mm beside it at S_d = 200, F = 4).
Each run holds ≈ 150 LFO periods; its jackknife errors are a few per cent on f_LFO and
10-30 % on τ and I_LFO. So it can tell α from 0 and from a value 2 σ_α ≈ 0.1 away, an f_LFO
difference between two a0 of ≳ 5 %, a factor-two trend of I_LFO over S_d 100-400 or between
F = 4 and 6, and a drift of τ/τ_d across B of ≳ 50 %; it cannot test the paper's d = 0.5 and
2.5 mm series, F ≥ 8, nor the continuum (no Floquet route: its cost exceeds the runs').
"""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest

from paper_figures import claims
from paper_figures.common import PARTICLES
from paper_figures.make import FIGURES, make_figures

LFO = [sys.executable, "-m", "lfo.cli"]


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
        stems = {n.rsplit(".", 1)[0] for n in names if n.startswith(f"fig{number}_")}
        assert len(stems) == 1, (number, names)
        stem = stems.pop()
        for ext in ("png", "pdf", "csv"):
            path = made.store.parent / f"{stem}.{ext}"
            assert path.stat().st_size > 1000, path
        with open(made.store.parent / f"{stem}.csv") as handle:
            assert len(list(csv.DictReader(handle))) >= 3, stem


def test_results_md_is_labelled_quick_and_has_every_quantity(made):
    text = made.results.read_text()
    assert "QUICK grid" in text
    for quantity in ("α, F = 4", "α, F = 6", "β of f̃", "τ/τ_d, weighted mean", "Ĩ_LFO (caption: ÷F)",
                     "Ĩ_LFO (eq. ILFOscaling: ÷F²)", "Ṽ_T²"):
        assert quantity in text, quantity


def test_fig10_csv_has_both_rescalings_related_by_F(made):
    with open(made.store.parent / "fig10_intensity.csv") as handle:
        points = [r for r in csv.DictReader(handle) if r["record"] == "point"]
    assert points
    for r in points:
        assert float(r["i_lfo_tilde_caption"]) == pytest.approx(float(r["i_lfo_tilde"]) / float(r["F"]), rel=1e-12)


def test_f_lfo_falls_with_S_d(rows):
    """Paper Fig. 6: f_LFO ∝ S_d^(−α) in every series; α > 2 σ_α."""
    found = claims.alpha_claims(rows)
    assert len(found) == 2
    assert all(a["falls"] for a in found), found


def test_alpha_agrees_with_the_paper_within_two_errors(rows):
    """Paper Fig. 6: α ≈ 0.3; |α − 0.3| < 2 σ_α in every series."""
    found = claims.alpha_claims(rows)
    assert found and all(a["agrees_with_paper"] for a in found), found


def test_two_amplitudes_at_one_S_d_agree(rows):
    """Paper Fig. 6: at S_d = 200, F = 4, a0 = 2 and 4 mm (f0 = 111 and 56 Hz) give one f_LFO within 2 σ."""
    pairs = claims.a0_agreement(rows)
    assert len(pairs) == 1
    assert pairs[0]["agree"], pairs


def test_f_tilde_against_B_collapses_better_than_f_against_S_d(rows):
    """Paper Fig. 7: one power law through both series fits f̃(B) with a smaller χ²/dof than f_LFO(S_d)."""
    measure = claims.collapse(rows)
    assert measure is not None and measure["series"] == 2
    assert measure["better_in_B"], measure


def test_tau_over_tau_d_has_no_trend_in_B(rows):
    """Paper Fig. 9c: τ/τ_d roughly constant: the weighted slope in B within 2 σ of 0."""
    trend = claims.tau_trend(rows)
    assert trend is not None
    assert trend["no_trend"], trend


def test_intensity_rises_with_S_d(rows):
    """Paper Fig. 10: I_LFO grows with S_d in every series (slope of ln I in ln S_d > 2 σ)."""
    found = claims.intensity_trends(rows)["S_d"]
    assert len(found) == 2
    assert all(s["rises"] for s in found), found


def test_intensity_falls_with_F(rows):
    """Paper Fig. 10: at fixed d, a0, S_d, I_LFO is smaller for F = 6 than for F = 4 (slope < −2 σ)."""
    found = claims.intensity_trends(rows)["F"]
    assert len(found) == 3
    assert all(s["falls"] for s in found), found


@pytest.mark.parametrize("args, words", [
    (["--only", "5,11"], "'11' is not a figure"),
    (["--only", "x"], "'x' is not a figure"),
])
def test_bad_only_is_one_line_and_exit_2(tmp_path, args, words):
    proc = subprocess.run(LFO + ["figures", "--quick", "--out", str(tmp_path)] + args, capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and words in proc.stderr
    assert not (tmp_path / "store").exists()
