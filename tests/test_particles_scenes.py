"""Small scenes shared by the particle-engine tests (no tests here)."""

import math

from lfo.core.scene import Scene

ELASTIC = {"restitution": {"law": "constant", "r0": 1.0}, "friction": 0.0, "tc": 0.0}


def box_scene(n=500, phi=0.3, diameter=1e-3, seed=1, law=None):
    """Cubic periodic box of n spheres at packing fraction phi, T = m (so sqrt(T/m) = 1 m/s)."""
    side = (n * math.pi * diameter**3 / 6.0 / phi) ** (1.0 / 3.0)
    base = Scene.from_dict({"container": {"kind": "periodic-box", "width_x": side,
                                          "width_y": side, "height": side},
                            "grains": {"count": n, "diameter": diameter},
                            "contacts": {"particle": law or ELASTIC},
                            "run": {"initial_temperature": 1.0, "seed": seed}})
    return base.with_values({"run.initial_temperature": base.mass})
