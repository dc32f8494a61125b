"""numba's start-up without its probe for SciPy's BLAS (half a CPU-second of SciPy imports).

When numba loads its NumPy implementations (at the first compilation or cache load of a
process) ``numba.np.arraymath`` probes for a BLAS by importing ``scipy.linalg.cython_blas``,
which imports all of ``scipy.linalg`` and ``scipy.sparse``: about 0.5 CPU-s, as much as the rest
of a short ``lfo particles`` run. The probe only chooses how jitted ``np.correlate`` and
``np.convolve`` form their inner products (a BLAS dot or numba's own loop; the kernels of this
package call neither). :func:`load_numba_numpy_support` imports ``numba.np.arraymath`` with that
import failing, so the probe answers "no BLAS", then lets ``scipy.linalg`` import normally again:
jitted ``np.dot`` and ``np.linalg`` check for BLAS when they compile and find it.
"""

from __future__ import annotations

import sys

#: the module numba's probe imports
PROBED = "scipy.linalg.cython_blas"


def load_numba_numpy_support() -> None:
    """Import ``numba.np.arraymath`` without its SciPy BLAS probe (nothing if numba's NumPy
    support or SciPy's BLAS are imported already)."""
    if "numba.np.arraymath" in sys.modules or PROBED in sys.modules:
        return
    sys.modules[PROBED] = None          # "import scipy.linalg.cython_blas" raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        del sys.modules[PROBED]
