"""Output checks shared by the commands, run before any computation: the target is not a
folder, its folder can be written, and an existing file is one of ours (or --force)."""

from __future__ import annotations

import tempfile
from pathlib import Path


class CliError(ValueError):
    """A user error on the command line: printed as one line, exit status 2."""


def is_ours(path: Path, required_attrs=("cylimpact_version",)) -> bool:
    """Whether `path` is an HDF5 file written by this package (carrying `required_attrs`)."""
    import h5py

    try:
        if not h5py.is_hdf5(path):
            return False
        with h5py.File(path, "r") as f:
            return all(a in f.attrs for a in required_attrs)
    except OSError:
        return False


def _writable_folder(folder: Path, flag: str) -> None:
    """Create `folder` if needed and prove a file can be created in it."""
    probe = folder
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise CliError(f"{flag}: {probe} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".cylimpact-probe."):
            pass
    except OSError as exc:
        raise CliError(f"{flag}: cannot write in {folder} ({exc.strerror or exc})") from None


def check_output_file(path, flag: str, force: bool, required_attrs=("cylimpact_version",), what="cylimpact file"):
    """Check `path` can be (re)written by a command that writes one HDF5 file there."""
    path = Path(path)
    if path.is_dir():
        raise CliError(f"{flag} {path} is a folder; give the name of the file to write")
    if path.exists() or path.is_symlink():
        if not path.is_file():
            raise CliError(f"{flag} {path} exists and is not a regular file")
        if not force and not is_ours(path, required_attrs):
            raise CliError(f"{flag} {path} exists and is not a {what}; refusing to overwrite it "
                           "(pass --force to replace it)")
    _writable_folder(path.parent if str(path.parent) else Path("."), flag)
    return path


def check_output_folder(folder, files, flag: str, force: bool, required_attrs=("cylimpact_version",),
                        what="cylimpact file"):
    """Check `folder` can hold `files` (names inside it), each absent, ours, or --force."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise CliError(f"{flag} {folder} exists and is not a folder")
    for f in files:
        p = folder / f
        if p.is_dir():
            raise CliError(f"{flag}: {p} is a folder, but the command writes a file of that name")
        if p.exists() and not force and not is_ours(p, required_attrs):
            raise CliError(f"{flag}: {p} exists and is not a {what}; refusing to overwrite it "
                           "(pass --force to replace it)")
    _writable_folder(folder, flag)
    return folder


def one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    if isinstance(exc, OSError) and exc.filename and str(exc.filename) not in text:
        text = f"{text}: {exc.filename}"
    return " ".join(text.split())
