"""HDF5 datasets with a Fletcher-32 checksum, so that a bit flipped on disk is an error on reading.

Every dataset the package writes goes through `dataset`: non-empty arrays are stored chunked with
HDF5's fletcher32 filter (reading a damaged chunk raises OSError, which the readers turn into an
error naming the file); the values are unchanged.
"""

from __future__ import annotations

import numpy as np


def dataset(group, name: str, data, unit: str | None = None, **kwargs):
    """Create group[name] from `data` with a checksum (non-empty arrays) and the `unit` attribute."""
    arr = np.asarray(data)
    if arr.size and arr.ndim:
        kwargs.setdefault("fletcher32", True)
    d = group.create_dataset(name, data=arr, **kwargs)
    if unit is not None:
        d.attrs["unit"] = unit
    return d
