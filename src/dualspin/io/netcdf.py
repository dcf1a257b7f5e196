"""NetCDF output with units, long names and provenance, written atomically.

Every variable and coordinate must carry ``units`` and ``long_name`` (coordinates
of strings or indices get ``units = "1"`` if they lack one); :func:`write_dataset`
refuses a Dataset that does not.  The file is written to a temporary name in the
target directory and moved into place with :func:`os.replace`, so an interrupted
job never leaves a truncated file at the target path.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from .provenance import provenance_attrs

__all__ = ["write_dataset", "read_dataset", "atomic_path", "scalar_value"]


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike):
    """Yield a temporary path beside ``target``; move it onto ``target`` on success.

    On any exception the temporary file is removed and ``target`` is left untouched.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())    # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _check_metadata(ds: xr.Dataset) -> None:
    missing = []
    for name, var in ds.variables.items():
        if name in ds.coords and ("units" not in var.attrs):
            var.attrs["units"] = "1"
        if "long_name" not in var.attrs and name in ds.coords:
            var.attrs["long_name"] = str(name)
        missing += [f"{name}.{a}" for a in ("units", "long_name") if a not in var.attrs]
    if missing:
        raise ValueError(f"Dataset variables lack required attributes: {missing}")


def _encoding(ds: xr.Dataset) -> dict:
    enc = {}
    for name, var in ds.variables.items():
        if var.dtype == object:
            enc[name] = {"dtype": str}
        elif np.issubdtype(var.dtype, np.floating) and var.ndim > 0:
            enc[name] = {"zlib": True, "complevel": 4}
    return enc


def write_dataset(ds: xr.Dataset, path: str | os.PathLike, *, title: str, config_sha256: str,
                  command: str = "") -> Path:
    """Write ``ds`` to NetCDF-4 at ``path`` (atomically) with provenance attributes."""
    ds = ds.copy()
    _check_metadata(ds)
    ds.attrs.update(provenance_attrs(title, config_sha256, command))
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
    return Path(path)


def read_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Open a dualspin NetCDF file fully into memory (the file is closed afterwards)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def scalar_value(ds: xr.Dataset, name: str) -> float:
    """A scalar variable of ``ds`` as a float; NaN when absent or not a finite number."""
    if name not in ds.variables:
        return float("nan")
    try:
        v = float(np.asarray(ds[name].values).ravel()[0])
    except (IndexError, TypeError, ValueError):
        return float("nan")
    return v if np.isfinite(v) else float("nan")
