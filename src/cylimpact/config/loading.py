"""Reading configuration files: YAML with duplicate keys rejected, and merging like Snakemake.

PyYAML (and Snakemake, which reads config files through it) silently keeps the last of two equal
keys in a mapping, so `N: 40` followed by `N: 20`, or two `fig07:` blocks, would run a
configuration nobody wrote.  `read_yaml` composes the node tree first and rejects any mapping
with a repeated key, naming the file, the line and the dotted key.
"""

from __future__ import annotations

import collections.abc
import copy
from pathlib import Path

import yaml

from cylimpact.config.errors import ConfigError, key


def _check_duplicates(node, path, source):
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for knode, vnode in node.value:
            if isinstance(knode, yaml.ScalarNode) and knode.tag != "tag:yaml.org,2002:merge":
                name = knode.value
                if name in seen:
                    raise ConfigError(
                        f"config file {source}, line {knode.start_mark.line + 1}: duplicate key "
                        f"'{key((*path, name))}' (first given on line {seen[name] + 1}); each key may appear once")
                seen[name] = knode.start_mark.line
                _check_duplicates(vnode, (*path, name), source)
            else:
                _check_duplicates(vnode, path, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_duplicates(item, (*path, i), source)


def parse_yaml(text: str, source="<string>"):
    """Parse YAML text (safe loader) after checking that no mapping repeats a key."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        if node is not None:
            _check_duplicates(node, (), source)
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f", line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"config file {source}{where}: not valid YAML ({problem})") from None


def read_yaml(path):
    """Read one config file (YAML or JSON) with duplicate keys rejected; not yet validated."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"config file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"config file {path} cannot be read ({exc})") from None
    return parse_yaml(text, path)


def merge(base: dict, update) -> dict:
    """Deep-merge `update` into a copy of `base`, like Snakemake's update_config (mappings merge,
    everything else is replaced)."""
    out = copy.deepcopy(base) if isinstance(base, dict) else {}
    for k, v in (update or {}).items():
        if isinstance(v, collections.abc.Mapping):
            out[k] = merge(out.get(k) if isinstance(out.get(k), dict) else {}, v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def read_configs(paths) -> dict:
    """Read and deep-merge several config files in order (later ones win), duplicates rejected."""
    cfg: dict = {}
    for p in paths:
        data = read_yaml(p)
        if not isinstance(data, dict):
            raise ConfigError(f"config file {p}: expected a mapping at the top level, got {type(data).__name__}")
        cfg = merge(cfg, data)
    return cfg
