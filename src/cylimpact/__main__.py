"""Command line: `python -m cylimpact <command> ...` (also the `cylimpact` console script).

Each command lives in a module ``cylimpact.cli_<name>`` exposing
``add_parser(subparsers)`` (registers its sub-parser) and ``run(args) -> int`` (exit status).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from . import __version__

# Commands in help order; any further cylimpact.cli_* module found in the package is added after.
KNOWN_COMMANDS = ("eigen", "simulate")


def _command_names() -> list[str]:
    from . import __path__ as pkg_path

    found = sorted(m.name[4:] for m in pkgutil.iter_modules(pkg_path) if m.name.startswith("cli_"))
    return list(KNOWN_COMMANDS) + [n for n in found if n not in KNOWN_COMMANDS]


def _load(name: str):
    """Import cylimpact.cli_<name>; None only if that very module does not exist (yet)."""
    modname = f"{__package__ or 'cylimpact'}.cli_{name}"
    try:
        return importlib.import_module(modname)
    except ModuleNotFoundError as exc:
        if exc.name == modname:
            return None
        raise  # a dependency of the command module is missing: a real error


def build_parser() -> tuple[argparse.ArgumentParser, dict]:
    """The parser and {command name: module} of every available command."""
    parser = argparse.ArgumentParser(
        prog="cylimpact",
        description="Exact modal solution of two concentric hollow elastic cylinders with a clearance.")
    parser.add_argument("--version", action="version", version=f"cylimpact {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    commands = {}
    for name in _command_names():
        mod = _load(name)
        if mod is None:
            continue
        mod.add_parser(sub)
        commands[name] = mod
    return parser, commands


def main(argv: list[str] | None = None) -> int:
    parser, commands = build_parser()
    args = parser.parse_args(argv)
    return int(commands[args.command].run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
