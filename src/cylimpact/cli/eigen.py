"""`cylimpact eigen`: build and write the three eigen-tables (inner, outer, total) of one geometry.

Files: <out-dir>/{inner,outer,total}_N<N>.h5 (schema: docs/schema.md), the same names the
workflow's eigen_table rule writes under results/eigen/<geometry>/.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from cylimpact.config.cost import DEFAULT_LIMITS
from cylimpact.model.material import CYLINDERS, Geometry, Material

_DEFAULT = Material()


def table_paths(out_dir, n_modes: int) -> dict:
    """{'inner'|'outer'|'total': Path} of the set for N = n_modes in out_dir."""
    return {c: Path(out_dir) / f"{c}_N{n_modes}.h5" for c in CYLINDERS}


def _positive_float(label: str, unit: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{label} = {text!r} is not a number ({unit})") from None
        if not math.isfinite(v) or v <= 0:
            raise argparse.ArgumentTypeError(f"{label} = {text} must be a finite number > 0 ({unit})")
        return v
    return parse


def _mode_count(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"N = {text!r} must be a whole number >= 1") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"N = {v} must be >= 1")
    return v


def add_parser(subparsers):
    p = subparsers.add_parser(
        "eigen", help="build the inner/outer/total eigen-tables of one geometry",
        description="Build the eigen-tables (wave numbers, modes, projections) of the inner "
                    "(a1..b1), outer (b1..b2) and total (a1..b2) cylinder and write "
                    "OUT_DIR/{inner,outer,total}_N<N>.h5.")
    p.add_argument("--a1", type=_positive_float("a1", "m"), required=True, help="inner radius of the inner cylinder (m)")
    p.add_argument("--b1", type=_positive_float("b1", "m"), required=True, help="outer radius of the inner cylinder = inner radius of the outer one (m)")
    p.add_argument("--b2", type=_positive_float("b2", "m"), required=True, help="outer radius of the outer cylinder (m)")
    p.add_argument("--N", type=_mode_count, required=True, help="modes per cylinder (>= 1)")
    p.add_argument("--out-dir", type=Path, required=True, help="folder for the three .h5 files (created if needed)")
    p.add_argument("--lam", type=_positive_float("lam", "Pa"), default=_DEFAULT.lam, help="Lame constant lambda (Pa; default %(default)g)")
    p.add_argument("--mu", type=_positive_float("mu", "Pa"), default=_DEFAULT.mu, help="shear modulus mu (Pa; default %(default)g)")
    p.add_argument("--wave-speed", type=_positive_float("wave-speed", "m/s"), default=_DEFAULT.wave_speed,
                   help="longitudinal wave speed C (m/s; default %(default)g)")
    p.add_argument("--force", action="store_true", help="overwrite files in OUT_DIR that are not cylimpact eigen-tables")
    p.add_argument("--max-mem-mb", type=_positive_float("max-mem-mb", "MB"), default=DEFAULT_LIMITS["max_mem_mb"],
                   help="refuse N whose estimated memory exceeds this (MB; default %(default)s)")
    p.set_defaults(_parser=p)
    return p


def run(args) -> int:
    from cylimpact.io.eigen import write_table
    from cylimpact.model.eigen_table import build_eigen_set

    if not args.a1 < args.b1 < args.b2:
        msg = f"radii must satisfy a1 < b1 < b2, got a1={args.a1}, b1={args.b1}, b2={args.b2} (m)"
        parser = getattr(args, "_parser", None)
        if parser is None:
            raise ValueError(msg)
        parser.error(msg)  # exits with status 2
    from cylimpact.cli._files import CliError, check_output_folder
    from cylimpact.config.cost import eigen_cost

    est = eigen_cost(args.N)
    if est.mem_mb > args.max_mem_mb:
        raise CliError(f"--N = {args.N}: the eigen-tables need ~{est.mem_mb:.3g} MB, more than --max-mem-mb = "
                       f"{args.max_mem_mb:g}; use fewer modes")
    names = [p.name for p in table_paths(args.out_dir, args.N).values()]
    check_output_folder(args.out_dir, names, "--out-dir", args.force, ("cylimpact_version", "cylinder"),
                        "cylimpact eigen-table")
    geo = Geometry(args.a1, args.b1, args.b2)
    mat = Material(lam=args.lam, mu=args.mu, wave_speed=args.wave_speed)
    t0 = time.perf_counter()
    es = build_eigen_set(geo, args.N, mat)
    paths = table_paths(args.out_dir, args.N)
    for name, path in paths.items():
        write_table(es, name, path)
        print(path)
    print(f"built and wrote {len(paths)} tables (N = {args.N}) in {time.perf_counter() - t0:.2f} s")
    return 0
