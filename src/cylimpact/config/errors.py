"""The one error type of the configuration layer and the dotted key names its messages use."""

from __future__ import annotations


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type, out of range or too costly to run.

    The message is one line naming the key, the value and what is allowed."""


def key(path) -> str:
    """Dotted name of a config path: ('figures', 'fig02', 'sweeps', 0) -> 'figures.fig02.sweeps.0'."""
    return ".".join(str(p) for p in path) or "<top level>"
