"""Typing the values given with `snakemake --config`, by the schema.

Snakemake parses `--config numerics='{N: 30}'` with YAML's base loader, so every nested value
arrives as a string ('30'); only top-level scalars are converted (int, float, bool).  Before
validation, `coerce(overrides)` walks the overrides beside the schema and converts a string
wherever the schema expects an integer, a number or a boolean (for `oneOf` choices, the first
kind the string parses as).  A string that does not parse stays a string, so it is reported by the
schema check with the same one-line message as a bad value in a config file.  Strings where the
schema wants a string (names, labels) are left alone: `label: 007` stays '007'.

Only the command-line overrides are coerced: a quoted "30" written in a config file is still an
error, as in the file it is a string.
"""

from __future__ import annotations

import math

from cylimpact.config.schema import schema

_BOOLS = {"true": True, "false": False, "yes": True, "no": False, "on": True, "off": False}


def _resolve(node: dict) -> dict:
    while isinstance(node, dict) and "$ref" in node:
        ref = node["$ref"]
        if not ref.startswith("#/"):
            break
        target = schema()
        for part in ref[2:].split("/"):
            target = target[part]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _choices(node: dict) -> list[dict]:
    """The alternatives of a schema node (itself, or its oneOf/anyOf branches), refs resolved."""
    node = _resolve(node)
    out = []
    for comb in ("oneOf", "anyOf"):
        if comb in node:
            for branch in node[comb]:
                out += _choices(branch)
    return out or [node]


def _types(node: dict) -> list[str]:
    t = node.get("type")
    if t is None and "enum" in node:
        return sorted({type(v).__name__ for v in node["enum"]})
    return t if isinstance(t, list) else ([t] if t else [])


def _parse_scalar(text: str, kind: str):
    s = text.strip()
    if kind == "boolean":
        return _BOOLS.get(s.lower())
    if kind == "integer":
        try:
            return int(s)
        except ValueError:
            pass
        try:
            v = float(s)
        except ValueError:
            return None
        return int(v) if math.isfinite(v) and v == int(v) else None
    if kind == "number":
        try:
            return int(s)
        except ValueError:
            pass
        try:
            return float(s)
        except ValueError:
            return None
    return None


def _coerce(value, node):
    choices = _choices(node)
    if isinstance(value, str):
        for ch in choices:
            types = _types(ch)
            if "string" in types or "str" in types:
                return value
            for kind in ("integer", "number", "boolean"):
                if kind in types:
                    parsed = _parse_scalar(value, kind)
                    if parsed is not None:
                        return parsed
        return value
    if isinstance(value, dict):
        obj = next((c for c in choices if "object" in _types(c) or "properties" in c), None)
        if obj is None:
            return value
        props, extra = obj.get("properties", {}), obj.get("additionalProperties")
        out = {}
        for k, v in value.items():
            sub = props.get(k, extra if isinstance(extra, dict) else None)
            out[k] = _coerce(v, sub) if sub is not None else v
        return out
    if isinstance(value, list):
        arr = next((c for c in choices if "array" in _types(c) or "items" in c), None)
        if arr is None or not isinstance(arr.get("items"), dict):
            return value
        return [_coerce(v, arr["items"]) for v in value]
    return value


def coerce(overrides) -> dict:
    """The `--config` overrides with strings converted to the types the schema expects there."""
    return _coerce(dict(overrides or {}), schema())
