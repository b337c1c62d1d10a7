"""Where every output of a configuration lives (paths relative to the working directory).

One place for the names the workflow's rules declare, so that the previews, the report and the
run index read exactly the files the current configuration's DAG names, never a file left over
from another layout (an orphan chunk after `runs_per_job` changed, say).
"""

from __future__ import annotations

from cylimpact.config.sweeps import sweep_chunks

RESULTS = "results"
CYLINDERS = ("inner", "outer", "total")
ANALYSIS_FILES = {
    "counts": ("counts.csv", "clusters.csv"),
    "spectra": ("spectra.h5", "peaks.csv"),
    "dimension": ("dimension.csv", "dimension_curves.h5"),
}
INDEX = f"{RESULTS}/index.csv"


def eigen_path(geometry: str, cylinder: str, N: int) -> str:
    return f"{RESULTS}/eigen/{geometry}/{cylinder}_N{int(N)}.h5"


def eigen_paths(geometry: str, N: int) -> dict:
    """{'inner'|'outer'|'total': path} of one (geometry, N) set."""
    return {c: eigen_path(geometry, c, N) for c in CYLINDERS}


def sim_path(sid: str, N: int, chunk: int) -> str:
    return f"{RESULTS}/sim/{sid}/N{int(N)}_c{int(chunk)}.h5"


def sim_files(sid: str, resolved: dict, runs_per_job: int) -> list[str]:
    """The simulation files of one sweep, in run order (N in config order, then chunk index)."""
    return [sim_path(sid, c["N"], c["index"]) for c in sweep_chunks(resolved, runs_per_job)]


def analysis_path(sid: str, name: str) -> str:
    return f"{RESULTS}/analysis/{sid}/{name}"


def figure_path(fig: str, ext: str = "png") -> str:
    return f"{RESULTS}/figures/{fig}.{ext}"


def run_key(k: int) -> str:
    """The HDF5 group of the k-th run of a simulation file."""
    return f"/runs/{int(k):04d}"
