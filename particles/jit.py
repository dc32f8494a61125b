"""numba options of the event loop's kernels that numba may change between versions.

``_nrt=False`` (private to numba) compiles a kernel without reference counting of its
arrays. The event loop allocates nothing, and with reference counting numba increfs and
decrefs the arrays handed to its inlined helpers on every event (a sizeable share of the run
time: docs/measurements.md §1.3). numba checks a kernel's options when it compiles it, so a
numba that drops the option would fail at the first call; :data:`NO_NRT` holds the option
only when this numba accepts it, and is empty otherwise (the kernels then compile with
reference counting, slower and otherwise the same).
"""

from __future__ import annotations

from numba import njit

from lfo.core.numba_startup import fast_numba_start

fast_numba_start()


def _probe():
    return 0


def _option_parser(dispatcher):
    """numba's check of a dispatcher's options, called as numba calls it when it compiles;
    None if that internal entry point has moved."""
    try:
        from numba.core.compiler import Flags
        parse = dispatcher.targetdescr.options.parse_as_flags
    except (ImportError, AttributeError):
        return None
    return lambda: parse(Flags(), dispatcher.targetoptions)


def accepts(option: str, value) -> bool:
    """Whether numba's CPU target accepts the decorator option ``option=value``.

    Asks numba to check the option as it does when it compiles (no compilation); if that
    entry point has moved, compiles a trivial function with the option instead.
    """
    dispatcher = njit(**{option: value})(_probe)
    check = _option_parser(dispatcher)
    if check is not None:
        try:
            check()
        except KeyError:        # numba's "Unrecognized options"
            return False
        return True
    try:
        dispatcher.compile(())
    except Exception:           # whatever a numba without the option raises
        return False
    return True


def without_refcounts(option: str = "_nrt") -> dict:
    """``{option: False}`` when numba accepts it (see the module docstring), else ``{}``."""
    return {option: False} if accepts(option, False) else {}


#: keyword options that switch off numba's reference counting in a kernel (or nothing)
NO_NRT = without_refcounts()
