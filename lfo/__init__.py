"""granular-lfo: the low-frequency oscillation of a vibrated granular column.

The package ``lfo`` holds the shared vocabulary (the :class:`~lfo.core.scene.Scene`, run files,
the one LFO analysis pipeline) and the ``lfo`` command. The simulation routes live in the
sibling packages ``particles`` (event-driven hard spheres), ``hydro`` (1-D continuum) and
``linear_stability`` (linear modes of the continuum).

``import lfo`` also reaches the main objects of the Python API (:mod:`lfo.app.api`):
``lfo.Scene``, ``lfo.simulate``, ``lfo.analyze``, ``lfo.steady``, ``lfo.eigen``,
``lfo.hydro_run``, ``lfo.comparison``, ``lfo.LFOResult``. They are loaded on first use
(module ``__getattr__``), so ``import lfo`` stays fast and imports neither the routes nor
the command line.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

from lfo.core import jit_cache  # noqa: F401, E402  (numba's cache directory, before any kernel is compiled)

#: name -> module of the objects ``import lfo`` reaches.
_LAZY = {"Scene": "lfo.core.scene", "LFOResult": "lfo.core.result", "UserError": "lfo.core.errors",
         **{name: "lfo.app.api" for name in ("analyze", "simulate", "hydro_run", "steady", "eigen", "comparison",
                                         "Analysis", "Run", "Steady", "Eigen", "Comparison")}}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'lfo' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
