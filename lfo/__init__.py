"""granular-lfo: the low-frequency oscillation of a vibrated granular column.

The package ``lfo`` holds the shared vocabulary (the :class:`~lfo.scene.Scene`, run files,
the one LFO analysis pipeline) and the ``lfo`` command. The simulation routes live in the
sibling packages ``particles`` (event-driven hard spheres), ``hydro`` (1-D continuum) and
``linear_stability`` (linear modes of the continuum).
"""

__version__ = "0.1.0"

from lfo import jit_cache  # noqa: F401, E402  (numba's cache directory, before any kernel is compiled)
