"""NetCDF output: units, long names, provenance, and atomic writes."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from dualspin.io import read_dataset, write_dataset
from dualspin.io import netcdf


def _ds():
    return xr.Dataset(
        {"delta1": ("time", np.linspace(0, 1, 5), {"units": "deg", "long_name": "pitch angle"}),
         "label": ((), "stable focus", {"units": "1", "long_name": "type"})},
        coords={"time": ("time", np.arange(5.0), {"units": "s", "long_name": "time"})})


def test_written_file_carries_units_and_provenance(tmp_path):
    path = write_dataset(_ds(), tmp_path / "sub" / "out.nc", title="t", config_sha256="abc")
    ds = read_dataset(path)
    for key in ("title", "source", "references", "history", "config_sha256", "git_commit",
                "package_versions"):
        assert ds.attrs[key], key
    assert "10.3390/aerospace12080675" in ds.attrs["references"]
    assert ds.attrs["config_sha256"] == "abc"
    assert ds["delta1"].attrs["units"] == "deg"
    assert str(ds["label"].values) == "stable focus"
    np.testing.assert_allclose(ds["delta1"].values, np.linspace(0, 1, 5))


def test_variables_without_units_are_refused(tmp_path):
    ds = _ds()
    ds["bare"] = ("time", np.zeros(5))
    with pytest.raises(ValueError, match="bare.units"):
        write_dataset(ds, tmp_path / "x.nc", title="t", config_sha256="abc")
    assert not list(tmp_path.iterdir())


def test_interrupted_write_leaves_no_file(tmp_path, monkeypatch):
    target = tmp_path / "out.nc"

    def explode(self, path, **kw):
        with open(path, "wb") as fh:
            fh.write(b"CDF\x01truncated")
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", explode)
    with pytest.raises(KeyboardInterrupt):
        netcdf.write_dataset(_ds(), target, title="t", config_sha256="abc")
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_keeps_previous_file(tmp_path, monkeypatch):
    target = write_dataset(_ds(), tmp_path / "out.nc", title="old", config_sha256="abc")
    monkeypatch.setattr(xr.Dataset, "to_netcdf", lambda *a, **k: (_ for _ in ()).throw(OSError))
    with pytest.raises(OSError):
        write_dataset(_ds(), target, title="new", config_sha256="abc")
    monkeypatch.undo()
    assert read_dataset(target).attrs["title"] == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.nc"]
