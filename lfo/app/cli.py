"""The ``lfo`` command: parses, calls the library, prints.

Each sub-command lives in ``lfo/app/commands/<name>.py`` and exposes ``register(subparsers)``.
A :class:`~lfo.core.errors.UserError` becomes one line ``error: ...`` on stderr and exit code 2;
Ctrl-C ends with exit code 130 after the command has saved what it had, SIGTERM alike (it is
raised as :class:`~lfo.app.interrupts.Terminated`, a KeyboardInterrupt, so the commands print the
same "continue with ..." hint) with exit code 143; either is delivered again if it lands in a finalizer
(:mod:`lfo.app.interrupts`). A reader that closes the pipe early (``lfo eigen | head -1``)
ends the command quietly with exit code 141 (as a process killed by SIGPIPE), no traceback.
Numerical RuntimeWarnings (overflow, invalid value) are held back while a command runs: shown
after a result, dropped before the one error line that explains the failure.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings

from lfo import __version__
from lfo.app.interrupts import Terminated, interrupts_reach_the_command
from lfo.core.errors import UserError

#: The sub-command modules, in the order ``lfo --help`` lists them.
COMMANDS = ("run", "compare", "scene", "analyze", "particles", "profile", "hydro", "eigen", "timescales", "export", "sweep",
            "figures", "render", "camera")


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser of ``lfo``; given the command line ``argv``, with only the sub-command it
    names when it names one (importing a command's module imports what the command runs:
    a run of ``lfo particles`` does not pay for the continuum's and the camera's imports)."""
    parser = argparse.ArgumentParser(
        prog="lfo",
        description="The low-frequency oscillation (LFO) of a vibrated granular column.")
    parser.add_argument("--version", action="version", version=f"granular-lfo {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _commands_to_register(argv):
        try:
            module = importlib.import_module(f"lfo.app.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"lfo.app.commands.{name}":
                raise
            continue
        module.register(subparsers)
    return parser


def _commands_to_register(argv: list[str] | None) -> tuple[str, ...]:
    """The command named by the first word of ``argv`` that is not an option (``lfo`` has no
    option that takes a value), or all of :data:`COMMANDS` (for ``lfo --help``, a bad name,
    or no ``argv``)."""
    first = next((word for word in argv or () if not word.startswith("-")), None)
    return (first,) if first in COMMANDS else COMMANDS


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with interrupts_reach_the_command(), warnings.catch_warnings(record=True) as held:
            warnings.simplefilter("default", RuntimeWarning)
            code = int(args.func(args) or 0)
        for w in held:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
        sys.stdout.flush()               # a closed pipe shows here, inside the handler below
        return code
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        _silence_stdout()
        return 141
    except KeyboardInterrupt as exc:
        print("terminated" if isinstance(exc, Terminated) else "interrupted", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):   # no real file descriptor (captured output): nothing to flush
        pass


if __name__ == "__main__":
    sys.exit(main())
