"""Numba's on-disk cache, keyed by the source of every module that holds jitted kernels.

Numba invalidates a cached function only when its own file changes, not when a callee in another
module does (event_loop.run_loop inlines kernel.advance). Keying the cache directory by a hash of
all kernel sources makes any edit recompile everything that depends on it.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

KERNEL_MODULES = ("kernel.py", "event_loop.py", "dimension.py", "fem_contact.py")


def _source_hash() -> str:
    h = hashlib.sha256(numba.__version__.encode())
    here = Path(__file__).parent
    for name in KERNEL_MODULES:
        p = here / name
        if p.exists():
            h.update(p.read_bytes())
    return h.hexdigest()[:16]


if not os.environ.get("NUMBA_CACHE_DIR"):
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "cylimpact"
    numba.config.CACHE_DIR = str(base / f"numba-{_source_hash()}")
