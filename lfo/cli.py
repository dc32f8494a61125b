"""The ``lfo`` command: parses, calls the library, prints.

Each sub-command lives in ``lfo/commands/<name>.py`` and exposes ``register(subparsers)``.
A :class:`~lfo.errors.UserError` becomes one line ``error: ...`` on stderr and exit code 2;
Ctrl-C ends with exit code 130 after the command has saved what it had.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from lfo import __version__
from lfo.errors import UserError

#: The sub-command modules, in the order ``lfo --help`` lists them.
COMMANDS = ("run", "compare", "scene", "analyze", "particles", "profile", "hydro", "eigen", "export", "sweep",
            "figures", "render", "camera")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lfo",
        description="The low-frequency oscillation (LFO) of a vibrated granular column.")
    parser.add_argument("--version", action="version", version=f"granular-lfo {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"lfo.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"lfo.commands.{name}":
                raise
            continue
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
