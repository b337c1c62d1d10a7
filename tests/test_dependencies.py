"""The pinned dependencies import on the Python we support (nolds 0.6.3 does not on 3.11)."""
import importlib

import pytest


@pytest.mark.parametrize("name", ["numpy", "scipy", "numba", "h5py", "pandas", "matplotlib", "nolds", "snakemake",
                                  "jsonschema", "yaml"])
def test_dependency_imports(name):
    importlib.import_module(name)


def test_nolds_works_on_a_known_series():
    """nolds' correlation dimension of a sine (a closed curve) is close to 1."""
    import numpy as np
    import nolds

    x = np.sin(np.linspace(0, 60 * np.pi, 3000) * 1.0137)
    d2 = nolds.corr_dim(x, 2, rvals=list(np.geomspace(0.05, 0.3, 12)), fit="poly")
    assert 0.8 < d2 < 1.2
