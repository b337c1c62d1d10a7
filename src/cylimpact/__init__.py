"""cylimpact: exact modal solution of two concentric hollow cylinders with a clearance."""

__version__ = "0.1.0"

from . import numba_cache  # noqa: E402,F401  (numba cache keyed by the kernels' source; before any kernel)
