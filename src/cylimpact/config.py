"""Configuration: loading, validation (JSON schema + physical checks) and sweep expansion.

The same `validate_config` runs at workflow start (Snakefile) and from Python, so a bad
input always gets one message naming the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from importlib import resources
from pathlib import Path

import jsonschema
import yaml

SCHEMA_PATH = Path(str(resources.files("cylimpact") / "schema" / "config.schema.json"))


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range."""


def _key(path) -> str:
    return ".".join(str(p) for p in path) or "<top level>"


def _schema_message(err: jsonschema.ValidationError) -> str:
    where = _key(err.absolute_path)
    if err.validator == "additionalProperties":
        return f"config: unknown key under '{where}': {err.message}"
    if err.validator == "required":
        return f"config: missing required key under '{where}': {err.message}"
    if err.validator in ("oneOf", "anyOf"):
        allowed = err.schema.get("description", "see workflow/schemas/config.schema.json")
        return f"config: '{where}' = {err.instance!r} is not allowed; expected {allowed}"
    return f"config: '{where}' = {err.instance!r} is not allowed: {err.message}"


def _finite(obj, path=()):
    """Raise on any NaN or infinite number anywhere in the config."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite(v, (*path, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _finite(v, (*path, i))
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise ConfigError(f"config: '{_key(path)}' = {obj!r} is not allowed: values must be finite numbers")


def _check_geometries(cfg):
    for name, g in cfg["geometries"].items():
        if not g["a1"] < g["b1"]:
            raise ConfigError(f"config: 'geometries.{name}': a1 = {g['a1']} must be < b1 = {g['b1']} (m)")
        if not g["b1"] < g["b2"]:
            raise ConfigError(f"config: 'geometries.{name}': b1 = {g['b1']} must be < b2 = {g['b2']} (m)")


def _check_sweeps(cfg):
    for fig, entry in cfg["figures"].items():
        for i, sw in enumerate(entry["sweeps"]):
            where = f"figures.{fig}.sweeps.{i}"
            if sw["geometry"] not in cfg["geometries"]:
                raise ConfigError(f"config: '{where}.geometry' = {sw['geometry']!r} is not defined; "
                                  f"defined geometries: {sorted(cfg['geometries'])}")
            de = sw["delta_e"]
            if isinstance(de, dict) and de["stop"] < de["start"]:
                raise ConfigError(f"config: '{where}.delta_e': stop = {de['stop']} must be >= start = {de['start']}")
            ser = sw.get("series")
            if ser:
                t0, t1 = ser.get("t0_ms", 0.0), ser.get("t1_ms", sw["t_end_ms"])
                if not t0 < t1 <= sw["t_end_ms"]:
                    raise ConfigError(f"config: '{where}.series': need t0_ms < t1_ms <= t_end_ms, "
                                      f"got {t0}, {t1}, {sw['t_end_ms']}")


def validate_config(cfg: dict) -> dict:
    """Validate a configuration dict; return it unchanged or raise ConfigError with one message."""
    if not isinstance(cfg, dict):
        raise ConfigError(f"config: expected a mapping at the top level, got {type(cfg).__name__}")
    schema = json.loads(SCHEMA_PATH.read_text())
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(cfg),
                    key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    _finite(cfg)
    if errors:
        raise ConfigError(_schema_message(_most_specific(errors[0])))
    _check_geometries(cfg)
    _check_sweeps(cfg)
    return cfg


def _most_specific(err):
    """For oneOf/anyOf failures, prefer the branch error that went deepest."""
    while err.context:
        err = max(err.context, key=lambda e: len(e.absolute_path))
    return err


def load_config(path) -> dict:
    """Read a YAML config file and validate it."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"config file {path} does not exist")
    with open(path) as fh:
        return validate_config(yaml.safe_load(fh))


# ----------------------------------------------------------------------------- sweeps

def delta_e_values(spec) -> list[float]:
    """Expand a delta_e spec (list, or {start, stop, num}) into a list of floats (m^3/N)."""
    if isinstance(spec, list):
        return [float(v) for v in spec]
    n = spec["num"]
    if n == 1:
        return [float(spec["start"])]
    step = (spec["stop"] - spec["start"]) / (n - 1)
    return [round(spec["start"] + i * step, 12) for i in range(n)]


def _as_list(v):
    return list(v) if isinstance(v, list) else [v]


def resolved_sweep(cfg: dict, sweep: dict) -> dict:
    """A sweep with every default filled in from `numerics` and `load` (canonical form)."""
    num, load = cfg["numerics"], cfg["load"]
    out = {
        "geometry": sweep["geometry"],
        "radii": cfg["geometries"][sweep["geometry"]],
        "material": cfg["material"],
        "p0": load["p0"],
        "alpha": sweep.get("alpha", load["alpha"]),
        "delta_e": delta_e_values(sweep["delta_e"]),
        "N": _as_list(sweep.get("N", num["N"])),
        "n": _as_list(sweep.get("n", num["n"])),
        "detection": sweep.get("detection", num["detection"]),
        "impact_requires_closing": sweep.get("impact_requires_closing", num["impact_requires_closing"]),
        "max_events_per_ms": sweep.get("max_events_per_ms", num["max_events_per_ms"]),
        "t_end_ms": sweep["t_end_ms"],
        "series": None,
    }
    if sweep.get("series"):
        s = sweep["series"]
        out["series"] = {"quantities": list(s["quantities"]), "t0_ms": s.get("t0_ms", 0.0),
                         "t1_ms": s.get("t1_ms", sweep["t_end_ms"]), "every": s.get("every", 1)}
    return out


def sweep_id(resolved: dict) -> str:
    """Content hash of a resolved sweep: equal specs share one id (and one computation)."""
    blob = json.dumps(resolved, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def sweep_runs(resolved: dict) -> list[dict]:
    """All runs of a sweep in a fixed order: for each N, each n, each delta_e."""
    return [{"N": N, "n": n, "delta_e": de}
            for N in resolved["N"] for n in resolved["n"] for de in resolved["delta_e"]]


def sweep_chunks(resolved: dict, runs_per_job: int) -> list[dict]:
    """Split a sweep's runs into jobs: one N per job, at most runs_per_job runs each."""
    chunks = []
    for N in resolved["N"]:
        runs = [r for r in sweep_runs(resolved) if r["N"] == N]
        for c in range(0, len(runs), runs_per_job):
            chunks.append({"N": N, "index": c // runs_per_job, "runs": runs[c:c + runs_per_job]})
    return chunks


def all_sweeps(cfg: dict, figures=None) -> dict:
    """{sweep_id: resolved sweep} for the given figures (default: all), order-stable."""
    out = {}
    for fig in figures or sorted(cfg["figures"]):
        for sw in cfg["figures"][fig]["sweeps"]:
            res = resolved_sweep(cfg, sw)
            out.setdefault(sweep_id(res), res)
    return out


def with_overrides(cfg: dict, **changes) -> dict:
    """Deep copy of cfg with top-level sections updated (for tests and the CLI)."""
    new = copy.deepcopy(cfg)
    for section, values in changes.items():
        new[section].update(values)
    return validate_config(new)
