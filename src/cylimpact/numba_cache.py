"""Numba's on-disk cache, keyed by the source of every package module with jitted kernels.

Numba invalidates a cached function only when its own file changes, not when a callee in another
module does (the modal event loop inlines kernel.advance). Keying the cache directory by a hash
of all kernel sources makes any edit recompile everything that depends on it.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

PACKAGE_DIR = Path(__file__).parent


def kernel_modules() -> list[Path]:
    """Every package module with jitted functions (sorted, so the hash is stable)."""
    out = []
    for p in PACKAGE_DIR.rglob("*.py"):
        text = p.read_text()
        if p.name != "numba_cache.py" and ("@njit" in text or "@numba." in text):
            out.append(p)
    return sorted(out)


def _source_hash() -> str:
    h = hashlib.sha256(numba.__version__.encode())
    for p in kernel_modules():
        h.update(str(p.relative_to(PACKAGE_DIR)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


if not os.environ.get("NUMBA_CACHE_DIR"):
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "cylimpact"
    numba.config.CACHE_DIR = str(base / f"numba-{_source_hash()}")
