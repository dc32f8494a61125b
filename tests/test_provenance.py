"""The provenance stamp of result files (lfo.core.provenance) against git, numba and the OS themselves."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numba
import pytest

from lfo.core import provenance

ROOT = provenance.REPOSITORY


def _git(*args):
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)


needs_git = pytest.mark.skipif(shutil.which("git") is None or _git("rev-parse", "HEAD").returncode != 0,
                               reason="not a git checkout")


@needs_git
def test_repository_is_the_folder_of_pyproject():
    assert (ROOT / "pyproject.toml").is_file() and (ROOT / "lfo" / "core" / "provenance.py").is_file()


def test_commit_is_git_head_and_dirty_follows_git_status():
    head = _git("rev-parse", "HEAD").stdout.strip()
    status = _git("status", "--porcelain", "--", ".", ":(exclude)benchmarks/results",
                  ":(exclude)studies/results").stdout.strip()
    assert len(head) == 40
    assert provenance.commit() == head + (" dirty" if status else "")


@needs_git
def test_stamp_in_a_page_written_by_a_script(tmp_path):
    """A child process (as a study is run) writes a page: it names HEAD, numba, its command and the CPU."""
    out = tmp_path / "table.md"
    script = ("import sys; from lfo.core import provenance; "
              "provenance.write_markdown(sys.argv[1], 'A table', '| a |\\n|---|\\n| 1 |')")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1")
    subprocess.run([sys.executable, "-c", script, str(out), "--flag"], check=True, env=env, cwd=tmp_path)
    text = out.read_text()
    assert text.startswith("# A table\n")
    assert _git("rev-parse", "HEAD").stdout.strip() in text
    assert f"numba {numba.__version__}" in text
    assert "OMP_NUM_THREADS=1" in text and "--flag" in text
    assert f"{os.cpu_count()} cores" in text
    assert text.rstrip().endswith("| 1 |")
    assert not (tmp_path / "table.md.part").exists()


def test_rewrite_keeps_the_hand_written_reading(tmp_path):
    out = tmp_path / "t.md"
    provenance.write_markdown(out, "T", "| old |")
    out.write_text(out.read_text() + f"\n{provenance.READING_MARKER}\nReading: the old row is wrong.\n")
    provenance.write_markdown(out, "T", "| new |")
    text = out.read_text()
    assert "| new |" in text and "| old |" not in text
    assert text.count(provenance.READING_MARKER) == 1 and "Reading: the old row is wrong." in text


def test_stamp_is_json_and_names_the_machine():
    record = json.loads(json.dumps(provenance.stamp()))
    assert record["numba"] == numba.__version__
    assert record["machine"]["cores"] == os.cpu_count()
    assert len(record["machine"]["load_average"]) == 3
    assert record["machine"]["cpu"]
    meta = provenance.png_metadata(record)
    assert record["command"] in meta["Description"]


def test_stamp_png_keeps_the_pixels(tmp_path):
    import matplotlib.image as mpimg
    import numpy as np
    from PIL import Image

    pixels = np.random.default_rng(0).integers(0, 256, (7, 5, 4)).astype(np.uint8)
    path = tmp_path / "f.png"
    Image.fromarray(pixels, "RGBA").save(path)
    record = provenance.stamp()
    provenance.stamp_png(path, record)
    with Image.open(path) as im:
        assert record["command"] in im.text["Description"]
        assert np.array_equal(np.asarray(im.convert("RGBA")), pixels)
    assert mpimg.imread(path).shape == (7, 5, 4)
