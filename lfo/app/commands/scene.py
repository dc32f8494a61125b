"""``lfo scene [FILE] [--json] [--write FILE]``: show a scene and its derived groups."""

from __future__ import annotations

from pathlib import Path

from lfo.app.commands.common import add_scene_argument, load_scene, print_json
from lfo.core.errors import SceneError
from lfo.core.scene import Scene

#: Derived groups, their units and descriptions, in print order.
DERIVED_ROWS = (
    ("N", "", "number of grains"),
    ("F", "", "layers at rest, N d^2 / L^2"),
    ("m", "kg", "grain mass"),
    ("phi_mean", "", "mean packing fraction in the container"),
    ("Gamma", "", "a0 omega0^2 / g"),
    ("S_d", "", "(a0 omega0)^2 / (g d)"),
    ("B", "", "a0 f0 F / sqrt(g L)"),
    ("tau_osc", "s", "a0 f0 / g"),
    ("tau_heat", "s", "F a0 f0 / g"),
    ("tau_d", "s", "a0 f0 / (g F)"),
)


def register(subparsers) -> None:
    parser = subparsers.add_parser("scene", help="print a scene and its derived groups",
                                   description=__doc__)
    add_scene_argument(parser)
    parser.add_argument("--json", action="store_true", help="print JSON {scene, derived}")
    parser.add_argument("--write", metavar="FILE",
                        help="write the scene (default: the built-in one) as a commented TOML file")
    parser.add_argument("--force", action="store_true", help="with --write: replace an existing file")
    parser.set_defaults(func=run)


def format_derived(scene: Scene) -> str:
    """The derived groups as aligned text lines."""
    derived = scene.derived()
    lines = []
    for key, unit, text in DERIVED_ROWS:
        if key in derived:
            value = derived[key]
            shown = f"{value:d}" if isinstance(value, int) else f"{value:.4g}"
            lines.append(f"  {key:<9} = {shown:>11} {unit:<3} {text}")
    return "\n".join(lines)


def run(args) -> int:
    scene = load_scene(args.scene, args.set)
    if args.write:
        target = Path(args.write)
        if target.exists() and not args.force:
            raise SceneError(f"{str(target)!r} already exists; pass --force to replace it")
        tmp = target.with_name(target.name + ".tmp")
        try:
            tmp.write_text(scene.to_toml(), encoding="utf-8")
            tmp.replace(target)
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            raise SceneError(f"cannot write {str(target)!r}: {exc}") from None
        print(f"wrote {target}")
        return 0
    if args.json:
        print_json({"scene": scene.to_dict(), "derived": scene.derived()})
        return 0
    print(scene.to_toml().rstrip())
    print()
    print("# derived groups (SI units)")
    print(format_derived(scene))
    return 0
