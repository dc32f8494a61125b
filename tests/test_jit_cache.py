"""numba's cache keyed on the package's sources, and the optional ``_nrt`` kernel option."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
from numba import njit

from lfo.core import jit_cache
from particles import jit

ROOT = jit_cache.source_root()


def copy_tree(dest: Path) -> Path:
    for package in jit_cache.PACKAGES:
        shutil.copytree(ROOT / package, dest / package,
                        ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def edit_inlined_helper(path: Path) -> None:
    """Change one digit in the body of the first ``inline="always"`` function of ``path``."""
    text = path.read_text()
    start = text.index('inline="always")\ndef ')
    body = text.index(":\n", start)
    digit = next(k for k in range(body, len(text)) if text[k].isdigit())
    path.write_text(text[:digit] + str((int(text[digit]) + 1) % 10) + text[digit + 1:])


def test_the_key_covers_the_installed_packages_sources():
    """The key is read from the tree this package runs from: it holds the event loop, the contact
    rules it inlines and this module itself (a key over no files would never change)."""
    files = set(jit_cache.source_files(ROOT))
    assert {"particles/event_loop.py", "particles/contact_rules.py", "lfo/core/jit_cache.py",
            "hydro/fv_operator.py"} <= files


def test_an_edited_inlined_helper_gets_its_own_key(tmp_path):
    """One character changed in a helper that the event loop inlines (from the contact
    rules): a different key, so the old tree's kernels are not found."""
    a = copy_tree(tmp_path / "a")
    b = copy_tree(tmp_path / "b")
    assert jit_cache.source_key(a) == jit_cache.source_key(b) == jit_cache.source_key(ROOT)
    rules = b / "particles" / "contact_rules.py"
    before = rules.read_text()
    edit_inlined_helper(rules)
    after = rules.read_text()
    assert len(before) == len(after) and sum(x != y for x, y in zip(before, after)) == 1
    assert jit_cache.source_key(b) != jit_cache.source_key(a)


def test_a_new_module_changes_the_key(tmp_path):
    a = copy_tree(tmp_path / "a")
    key = jit_cache.source_key(a)
    (a / "hydro" / "extra.py").write_text("X = 1\n")
    assert jit_cache.source_key(a) != key


def test_keyed_directory():
    key = "0123abcd"
    assert jit_cache.keyed_cache_dir("/base", key) == os.path.join("/base", key)
    # a child process inherits the keyed directory and keeps it
    assert jit_cache.keyed_cache_dir(os.path.join("/base", key), key) == os.path.join("/base", key)
    assert jit_cache.keyed_cache_dir("", key) == str(jit_cache.default_base() / key)


def run_python(code: str, env: dict) -> str:
    full = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    full.update(env, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-c", code], env=full, check=True,
                          capture_output=True, text=True).stdout.strip()


def test_kernels_cache_below_the_key_even_with_numba_imported_first(tmp_path):
    """numba imported (and its config read) before the package: the engine's kernels still
    write their cache below <NUMBA_CACHE_DIR>/<key>."""
    code = ("import numba, numba.core.config as c; before = c.CACHE_DIR\n"
            "from particles.scheduler import new_queue\n"
            "new_queue(4)\n"
            "print(before); print(c.CACHE_DIR)")
    before, after = run_python(code, {"NUMBA_CACHE_DIR": str(tmp_path)}).splitlines()
    key = jit_cache.source_key(ROOT)
    assert before == str(tmp_path)
    assert after == str(tmp_path / key)
    cached = [p.name for p in (tmp_path / key).rglob("*.nbi")]
    assert any(name.startswith("scheduler.") for name in cached)
    assert not any(p.suffix == ".nbi" for p in tmp_path.glob("*"))


def test_default_base_without_numba_cache_dir(tmp_path):
    code = "import particles, numba.core.config as c; print(c.CACHE_DIR)"
    out = run_python(code, {"XDG_CACHE_HOME": str(tmp_path)})
    assert out == str(tmp_path / jit_cache.DIST_NAME / "numba" / jit_cache.source_key(ROOT))


def test_nrt_option_accepted_by_this_numba():
    assert jit.accepts("_nrt", False)
    assert jit.NO_NRT == {"_nrt": False}


def test_dropped_option_falls_back_to_no_option():
    """A numba that no longer knows the option: the options are empty and the kernel
    compiles with numba's defaults (here an unknown name stands for the dropped option)."""
    assert not jit.accepts("_option_numba_never_had", False)
    assert jit.without_refcounts("_option_numba_never_had") == {}


def test_compile_probe_when_numba_moved_its_option_parser(monkeypatch):
    monkeypatch.setattr(jit, "_option_parser", lambda dispatcher: None)
    assert jit.accepts("_nrt", False)
    assert not jit.accepts("_option_numba_never_had", False)


def _scaled_sum(x, a):
    s = 0.0
    for k in range(x.shape[0]):
        s += a * x[k]
    return s


def test_kernels_compile_with_either_option_set():
    """The same kernel with and without reference counting: equal sums (exactly 3 * 10)."""
    x = np.arange(5.0)
    for options in (jit.NO_NRT, jit.without_refcounts("_option_numba_never_had")):
        kernel = njit(error_model="numpy", **options)(_scaled_sum)
        assert kernel(x, 3.0) == 30.0
