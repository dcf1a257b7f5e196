"""Provenance of every output file: the versions of the packages that computed it."""

from __future__ import annotations

import sys
from importlib import metadata

import numpy as np
import xarray as xr

from dualspin.io import read_dataset, write_dataset


def test_every_netcdf_records_the_versions_of_the_compiler_and_the_numerics(tmp_path):
    ds = xr.Dataset({"delta1": ("time", np.zeros(3), {"units": "rad", "long_name": "delta1"})},
                    coords={"time": ("time", np.arange(3.0), {"units": "s", "long_name": "time"})})
    path = write_dataset(ds, tmp_path / "out.nc", title="t", config_sha256="abc")
    recorded = dict(item.split("=", 1)
                    for item in read_dataset(path).attrs["package_versions"].split())
    assert recorded["python"] == sys.version.split()[0]
    for name in ("numba", "llvmlite", "numpy", "scipy"):
        assert recorded[name] == metadata.version(name), name
