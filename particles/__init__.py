"""Event-driven hard-sphere simulation of a scene (docs/physics.md §3).

- :mod:`particles.system`        a scene as flat parameter arrays (geometry, cells, flags)
- :mod:`particles.initial_state` packed bed / random gas, deterministic from the seed
- :mod:`particles.predict`       event times: pair, wall, lid, plate (transcendental), skin exit
- :mod:`particles.scheduler`     tournament-tree event queue
- :mod:`particles.cells`         cell lists of the list centres (cells >= d + skin)
- :mod:`particles.neighbours`    neighbour lists with a skin (Donev et al. 2005)
- :mod:`particles.contact_rules` restitution laws and frictional collisions
- :mod:`particles.event_loop`    the jitted event loop, the TC model, collapse detection
- :mod:`particles.engine`        :class:`Engine`: state, chunked runs, checkpoint boundaries
- :mod:`particles.simulate`      ``simulate(scene, out=..., ...)``: a scene to a run file
- :mod:`particles.profiles`      time-averaged phi(z), T(z) from snapshots
- :mod:`particles.fluxes`        plate energy input, wall/pair/lid losses, weight shares
"""

import lfo.core.jit_cache  # noqa: F401  (first: numba's cache directory, before any kernel is compiled)
from particles.simulate import simulate

__all__ = ["simulate"]
