"""numba's start-up without its probe for SciPy's BLAS (half a CPU-second of SciPy imports).

When numba loads its NumPy implementations (at the first compilation or cache load of a
process) ``numba.np.arraymath`` probes for a BLAS by importing ``scipy.linalg.cython_blas``,
which imports all of ``scipy.linalg`` and ``scipy.sparse``: about 0.5 CPU-s, as much as the rest
of a short ``lfo particles`` run. The probe only chooses how jitted ``np.correlate`` and
``np.convolve`` form their inner products (a BLAS dot or numba's own loop; the kernels of this
package call neither). :func:`load_numba_numpy_support` imports ``numba.np.arraymath`` with that
import failing, so the probe answers "no BLAS", then lets ``scipy.linalg`` import normally again:
jitted ``np.dot`` and ``np.linalg`` check for BLAS when they compile and find it.

A warm start loads every kernel from numba's cache, and before each load numba refreshes its
target context: it imports and installs all its typing and lowering registries (the CPython,
NumPy, typed-container, random, jitclass ... implementations), about 0.3 CPU-s, as much again.
A cached kernel is machine code already: its load needs numba's runtime (NRT) symbols and
nothing of those registries, which only a compilation reads (numba's compiler refreshes the
context itself, and a failed load falls back to a compilation).
:func:`load_cached_kernels_without_registries` makes a cache load initialise the runtime only;
:func:`fast_numba_start` installs both and defers the NumPy support to the first compilation.
"""

from __future__ import annotations

import functools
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


def load_cached_kernels_without_registries() -> None:
    """Make numba's cache loads initialise its runtime only, not refresh the target context
    (its registries load at the first compilation instead; see the module docstring)."""
    from numba.core import caching
    from numba.core.runtime import rtsys

    load = caching.Cache.load_overload
    if getattr(load, "without_registries", False):
        return

    @functools.wraps(load)
    def load_overload(self, sig, target_context):
        target_context.refresh = functools.partial(rtsys.initialize, target_context)
        try:
            return load(self, sig, target_context)
        finally:
            del target_context.refresh          # the class's full refresh again

    load_overload.without_registries = True
    caching.Cache.load_overload = load_overload


def fast_numba_start() -> None:
    """Load cached kernels without numba's registries, and numba's NumPy support (without the
    BLAS probe) only when the registries load, at the first compilation. A numba whose
    internals have moved starts as it would without this module, the NumPy support loaded now."""
    try:
        from numba.core import caching
        from numba.core.cpu import CPUContext
        from numba.core.runtime import rtsys
        caching.Cache.load_overload, CPUContext.load_additional_registries, rtsys.initialize
    except (ImportError, AttributeError):
        load_numba_numpy_support()
        return
    load_cached_kernels_without_registries()
    registries = CPUContext.load_additional_registries
    if getattr(registries, "numpy_support_first", False):
        return

    @functools.wraps(registries)
    def load_additional_registries(self):
        load_numba_numpy_support()
        registries(self)

    load_additional_registries.numpy_support_first = True
    CPUContext.load_additional_registries = load_additional_registries
