"""results/index.csv: one row per run of every figure (cylimpact.config.index), read and written.

Columns: figure, entry (index of the sweep in the figure's entry), label, sweep (id), geometry,
solver, detection, delta_e (m^3/N), N, n, t_end_ms (ms), series (stored quantities, '+'-joined),
file (the simulation file), run (the run's group in it, e.g. /runs/0003).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from cylimpact.config.index import COLUMNS
from cylimpact.io.atomic import write_text


class RunIndexError(ValueError):
    """The run index is missing or not one this package wrote."""


def write_index(rows: list[dict], path) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r[k] for k in COLUMNS})
    write_text(buf.getvalue(), path)


def read_index(path) -> list[dict]:
    path = Path(path)
    if not path.exists():
        raise RunIndexError(f"run index {path} is missing: build it with `snakemake {path}` (part of every run)")
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames is None or list(reader.fieldnames) != list(COLUMNS):
            raise RunIndexError(f"{path} is not a run index of this package (columns {reader.fieldnames}); "
                              f"rebuild it with `snakemake {path}`")
        return list(reader)
