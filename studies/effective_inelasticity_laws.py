"""The continuum's effective inelasticities ε_eff(T) of the named restitution laws, side by side.

For each law of :data:`lfo.core.contact_law.NAMED_RESTITUTION` (on the particle and the wall contacts of the
default scene, the rest of its contact law unchanged: μ = 0.08, β0 = 0.4) and each thermal speed
√(T/m), as in the contact-friction table of ``continuum_ingredients.md``:

- ε_n, the normal law's energy loss per collision in units of T (:func:`hydro.physics.effective_inelasticity.
  effective_inelasticity`, closed form, docs/physics.md §4.6), for pairs and at a wall at rest, and the
  constant restitution with the same cooling, e_eff = √(1 − ε_n);
- T_r/T of the rotational balance and ε_f, the Walton rule's tangential loss
  (:mod:`hydro.physics.frictional_inelasticity`, docs/physics.md §4.7), and ε_n + ε_f.

Nothing is fitted; tests/test_effective_inelasticity.py checks both against sampled collisions of the
particle engine's own rule.

    python studies/effective_inelasticity_laws.py [--speeds S ...] [--out PAGE]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hydro.physics.effective_inelasticity import effective_inelasticity
from hydro.physics.frictional_inelasticity import frictional_inelasticity, rotation_ratio
from lfo.core import provenance
from lfo.core.contact_law import NAMED_RESTITUTION
from lfo.core.scene import Scene

RESULTS = Path(__file__).resolve().parent / "results"
SPEEDS = tuple(10.0 ** (k / 2) for k in range(-4, 1))
"""√(T/m) (m/s) of the rows, 0.01 to 1 in half decades: those of the contact-friction table in
continuum_ingredients.md."""


def law_scene(name: str) -> Scene:
    """The default scene with the named restitution law on its particle and wall contacts."""
    return Scene.default().with_values({"contacts.particle.restitution": name, "contacts.wall.restitution": name})


def rows(name: str, speeds) -> list[str]:
    """The table's rows of the law ``name`` at the thermal speeds ``speeds`` (m/s)."""
    scene = law_scene(name)
    m, contacts = scene.mass, scene.contacts
    temperature = m * np.asarray(speeds, dtype=float) ** 2
    tau = rotation_ratio(temperature, m, contacts)
    out = []
    for k, speed in enumerate(speeds):
        T = temperature[k:k + 1]
        pair = float(effective_inelasticity(T, m, contacts.particle.restitution, "particle")[0])
        wall = float(effective_inelasticity(T, m, contacts.wall.restitution, "wall")[0])
        pair_f = float(frictional_inelasticity(T, m, contacts, "particle")[0])
        wall_f = float(frictional_inelasticity(T, m, contacts, "wall")[0])
        out.append(f"| `{name}` | {speed:.3g} | {pair:.4f} | {np.sqrt(1 - pair):.4f} | {float(tau[k]):.4f} | "
                   f"{pair_f:.4f} | {pair + pair_f:.4f} | {wall:.4f} | {np.sqrt(1 - wall):.4f} | {wall + wall_f:.4f} |")
    return out


def page(names, speeds) -> str:
    laws = "; ".join(f"`{name}`: {NAMED_RESTITUTION[name]}" for name in names)
    lines = [f"The default scene's contact laws (μ = 0.08, β0 = 0.4) with each named restitution law ({laws}) "
             "on the particle and the wall contacts. ε in units of T per collision; e_eff = √(1 − ε_n), the "
             "constant restitution that cools the gas as the law does. √(T/m) is the thermal speed; the impact "
             "speeds are s = √(4T/m) (pairs) and √(2T/m) (walls) in the Maxwellian weights "
             "(docs/physics.md §4.6).", "",
             "| restitution | √(T/m) (m/s) | pairs: ε_n | pairs: e_eff | T_r/T | pairs: ε_f | pairs: ε_n + ε_f | "
             "walls: ε_n | walls: e_eff | walls: ε_n + ε_f |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        lines += rows(name, speeds)
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS), help="√(T/m) values (m/s); default: 0.01 to 1 in half decades")
    parser.add_argument("--restitution", nargs="+", default=["power-floor-0.5", "mcnamara-falcon"],
                        choices=sorted(NAMED_RESTITUTION), metavar="NAME", help="named laws (default: %(default)s)")
    parser.add_argument("--out", default=str(RESULTS / "effective_inelasticity_laws.md"),
                        help="page to write (default: %(default)s)")
    args = parser.parse_args(argv)
    record = provenance.stamp()
    text = page(args.restitution, args.speeds)
    print(text)
    provenance.write_markdown(args.out, "Effective inelasticities ε_eff(T) of the named restitution laws", text, record)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
