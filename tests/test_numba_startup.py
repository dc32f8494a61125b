"""lfo.core.numba_startup: numba's NumPy support loads without importing scipy.linalg, and
jitted linear algebra still works afterwards (in a fresh interpreter: the test process may
have imported both already)."""

import os
import subprocess
import sys

CHECK = """
import sys
from lfo.core.numba_startup import load_numba_numpy_support
load_numba_numpy_support()
assert "numba.np.arraymath" in sys.modules
assert "scipy.linalg" not in sys.modules, "numba's BLAS probe imported scipy.linalg"
import numba, numpy as np
@numba.njit
def f(a, b):
    return np.dot(a, b), np.linalg.solve(a, b), np.convolve(b, b)
a = np.array([[2.0, 1.0], [1.0, 3.0]])
b = np.array([1.0, 2.0])
dot, x, conv = f(a, b)
assert np.array_equal(dot, [4.0, 7.0])
assert np.allclose(a @ x, b, rtol=0, atol=1e-15)
assert np.array_equal(conv, [1.0, 4.0, 4.0])
import scipy.linalg
assert np.allclose(scipy.linalg.solve(a, b), x)
"""


def test_numba_loads_without_scipy_linalg_and_linalg_still_works(tmp_path):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, PYTHONPATH=root, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", CHECK], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr


UFUNC = """
import numba

@numba.vectorize(["float64(float64)"], cache=True)
def halve(x):
    return 0.5 * x
"""

KERNEL = """
import numba

@numba.njit(cache=True)
def sum_of_squares(a):
    total = 0.0
    for x in a:
        total += x * x
    return total
"""

WARM_LOAD = """
import sys
from lfo.core.numba_startup import fast_numba_start
fast_numba_start()
import numba, numpy as np
import kernel
assert kernel.sum_of_squares(np.arange(4.0)) == 14.0             # 0 + 1 + 4 + 9
loaded = sum(kernel.sum_of_squares.stats.cache_hits.values()) == 1
assert loaded == (sys.argv[1] == "warm"), kernel.sum_of_squares.stats
assert ("numba.np.arraymath" in sys.modules) == (not loaded), "registries loaded by a cache hit"
@numba.njit
def mean_of_squares(a):
    return kernel.sum_of_squares(a) / a.size
assert mean_of_squares(np.arange(4.0)) == 3.5                    # a compilation after the load
assert "numba.np.arraymath" in sys.modules
assert "scipy.linalg" not in sys.modules, "numba's BLAS probe imported scipy.linalg"
"""

VECTORIZE_AFTER_LOAD = """
import sys
from lfo.core.numba_startup import fast_numba_start
fast_numba_start()
import numpy as np
import kernel
assert kernel.sum_of_squares(np.arange(4.0)) == 14.0
import ufunc                     # builds its loop with the lowering registries after its load
assert np.array_equal(ufunc.halve(np.arange(4.0)), [0.0, 0.5, 1.0, 1.5])
"""


def test_a_cached_kernel_loads_without_the_registries_and_compiling_still_works(tmp_path):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    (tmp_path / "kernel.py").write_text(KERNEL)
    (tmp_path / "ufunc.py").write_text(UFUNC)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, str(tmp_path)]),
               NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    for stage, code in (("cold", WARM_LOAD), ("warm", WARM_LOAD), ("cold", VECTORIZE_AFTER_LOAD),
                        ("warm", VECTORIZE_AFTER_LOAD)):
        out = subprocess.run([sys.executable, "-c", code, stage], env=env, capture_output=True,
                             text=True, timeout=300)
        assert out.returncode == 0, f"{stage}: {out.stderr}"
