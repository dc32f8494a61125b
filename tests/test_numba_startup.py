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
