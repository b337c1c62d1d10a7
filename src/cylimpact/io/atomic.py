"""Atomic file writing: write to a temporary name in the target folder, rename when complete.

A killed job therefore never leaves a file under the final name that a later step would accept.
The temporary file is `.<name>.<host>.<pid>.<random>.part`: a later run removes the ones whose
writer is gone (`remove_stale_parts`).  The file ends up with the permissions any new file of
the process gets (0666 less the umask: 0644 under umask 022), or those of the file it replaces,
not the 0600 of a temporary file.
"""

from __future__ import annotations

import contextlib
import os
import re
import socket
import stat
import tempfile
import threading
import time
from pathlib import Path

import h5py

_HOST = re.sub(r"[^A-Za-z0-9_-]", "_", socket.gethostname())[:40] or "host"
_PART = re.compile(r"^\.(?P<name>.+)\.(?P<host>[A-Za-z0-9_-]+)\.(?P<pid>\d+)\.[^.]+\.part$")
_UMASK_LOCK = threading.Lock()
FOREIGN_PART_AGE_S = 7 * 24 * 3600   # a .part of another host counts as abandoned after a week


def current_umask() -> int:
    """The process umask (read by setting and restoring it; serialised between threads)."""
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def _final_mode(path: Path) -> int:
    try:
        return stat.S_IMODE(os.stat(path).st_mode)     # replacing a file: keep its permissions
    except FileNotFoundError:
        return 0o666 & ~current_umask()                # a new file: what open() would have made


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{_HOST}.{os.getpid()}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _final_mode(path))
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@contextlib.contextmanager
def atomic_h5(path):
    """Open a new HDF5 file for writing that appears under `path` only when closed cleanly."""
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", track_order=True) as f:
            yield f


def write_csv(df, path, **kwargs):
    """Write a pandas DataFrame to CSV atomically (index off unless asked)."""
    kwargs.setdefault("index", False)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, **kwargs)


def write_text(text: str, path):
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)


def _writer_gone(host: str, pid: int, mtime: float) -> bool:
    if host != _HOST:
        return time.time() - mtime > FOREIGN_PART_AGE_S
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


def remove_stale_parts(root) -> list[Path]:
    """Remove every temporary `.part` file under root whose writing process no longer exists
    (a job killed with SIGKILL); files of live writers, and of other hosts younger than a
    week, are kept.  Returns the removed paths."""
    removed = []
    root = Path(root)
    if not root.is_dir():
        return removed
    for p in root.rglob(".*.part"):
        m = _PART.match(p.name)
        try:
            mtime = p.stat().st_mtime
        except FileNotFoundError:
            continue
        # a name without host and pid is from a version before they were recorded: abandoned
        if m is None or _writer_gone(m["host"], int(m["pid"]), mtime):
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
                removed.append(p)
    return removed
