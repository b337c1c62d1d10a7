"""Thread count of a job's compiled kernels (separate from the stage runners, so that a job that
only needs this does not depend on, and rerun with, the solver's modules)."""

from __future__ import annotations


def set_threads(threads: int) -> None:
    """Tie numba's thread count to the job's threads.

    BLAS reads its thread count when numpy/scipy load, before this can run; the Snakefile sets
    OPENBLAS_NUM_THREADS=1 for every job instead."""
    import numba

    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
