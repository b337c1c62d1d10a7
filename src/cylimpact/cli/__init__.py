"""Command line: `python -m cylimpact <command> ...` (also the `cylimpact` console script).

Each command is a module `cylimpact.cli.<name>` exposing ``add_parser(subparsers)`` (registers
its sub-parser) and ``run(args) -> int`` (exit status).  The top of the import hierarchy: it may
import every other layer, and nothing imports it.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys

from cylimpact import __version__

# Commands in help order; any further module of this package is added after.
KNOWN_COMMANDS = ("eigen", "simulate", "find")


def _command_names() -> list[str]:
    found = sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))
    return list(KNOWN_COMMANDS) + [n for n in found if n not in KNOWN_COMMANDS]


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors ('cylimpact simulate: error: ...'), and numbers such as
    -1e9 read as values, not as options."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-inf$|^-nan$")

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> tuple[argparse.ArgumentParser, dict]:
    """The parser and {command name: module} of every available command."""
    parser = Parser(
        prog="cylimpact",
        description="Two concentric hollow elastic cylinders with a clearance: eigen-tables, runs, results.")
    parser.add_argument("--version", action="version", version=f"cylimpact {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=Parser)
    commands = {}
    for name in _command_names():
        mod = importlib.import_module(f"{__name__}.{name}")
        mod.add_parser(sub)
        commands[name] = mod
    return parser, commands


def _user_errors() -> tuple:
    """Exceptions that mean a bad input, a bad file or an unwritable place: one line, status 2."""
    from cylimpact.cli._files import CliError
    from cylimpact.config import ConfigError
    from cylimpact.io.eigen import EigenTableError
    from cylimpact.io.index import RunIndexError
    from cylimpact.io.runs import SimulationFileError

    return (CliError, ConfigError, EigenTableError, SimulationFileError, RunIndexError, OSError)


def main(argv: list[str] | None = None) -> int:
    """Run one command; a user error is printed as one line (never a traceback), exit status 2."""
    from cylimpact.cli._files import one_line

    parser, commands = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(commands[args.command].run(args) or 0)
    except KeyboardInterrupt:
        print(f"cylimpact {args.command}: interrupted", file=sys.stderr)
        return 130
    except _user_errors() as exc:
        print(f"cylimpact {args.command}: error: {one_line(exc)}", file=sys.stderr)
        return 2
