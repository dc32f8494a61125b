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
A cached kernel is machine code already: when a jitted function is called from Python, its
load needs numba's runtime (NRT) symbols and nothing of those registries; the function is then
called, and on a cache miss numba compiles, and its compiler refreshes the context itself.
:func:`load_cached_kernels_without_registries` makes the cache loads of such a call initialise
the runtime only. Other loads keep the refresh: a ``vectorize`` builds its ufunc loop with the
lowering registries right after loading its kernel. :func:`fast_numba_start` installs this and
defers the NumPy support to the first refresh.
"""

from __future__ import annotations

import functools
import sys
import threading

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


#: ``calling`` is True in a thread while a jitted function called from Python finds its kernel
_CALL = threading.local()


def load_cached_kernels_without_registries() -> None:
    """Make the cache loads of a jitted function called from Python initialise numba's runtime
    only, not refresh the target context (see the module docstring)."""
    from numba.core import caching, dispatcher
    from numba.core.runtime import rtsys

    load = caching.Cache.load_overload
    if getattr(load, "without_registries", False):
        return
    compile_for_args = dispatcher.Dispatcher._compile_for_args

    @functools.wraps(compile_for_args)
    def _compile_for_args(self, *args, **kws):
        outer = getattr(_CALL, "calling", False)
        _CALL.calling = True
        try:
            return compile_for_args(self, *args, **kws)
        finally:
            _CALL.calling = outer

    @functools.wraps(load)
    def load_overload(self, sig, target_context):
        if not getattr(_CALL, "calling", False):
            return load(self, sig, target_context)
        target_context.refresh = functools.partial(rtsys.initialize, target_context)
        try:
            return load(self, sig, target_context)
        finally:
            del target_context.refresh          # the class's full refresh again

    load_overload.without_registries = True
    dispatcher.Dispatcher._compile_for_args = _compile_for_args
    caching.Cache.load_overload = load_overload


def fast_numba_start() -> None:
    """Load cached kernels without numba's registries, and numba's NumPy support (without the
    BLAS probe) only when the registries load, at the first compilation. A numba whose
    internals have moved starts as it would without this module, the NumPy support loaded now."""
    try:
        from numba.core import caching, dispatcher
        from numba.core.cpu import CPUContext
        from numba.core.runtime import rtsys
        (caching.Cache.load_overload, dispatcher.Dispatcher._compile_for_args,
         CPUContext.load_additional_registries, rtsys.initialize)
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
