"""NetCDF output with units, long names and provenance, written atomically; NetCDF input
that says plainly what is wrong with a file.

Every variable and coordinate must carry ``units`` and ``long_name`` (coordinates
of strings or indices get ``units = "1"`` if they lack one); :func:`write_dataset`
refuses a Dataset that does not.  The file is written through :func:`atomic_path`
(a temporary name in the target directory, moved into place with :func:`os.replace`),
so an interrupted job never leaves a truncated file at the target path.

:func:`read_dataset` raises :class:`~dualspin.io.errors.InputError` naming the file
when it is missing, empty, truncated or not NetCDF, and :func:`require_variables`
when a Dataset lacks what its consumer needs; :func:`source_of` gives the file a
Dataset was read from, for such messages.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import xarray as xr

from .atomic import atomic_path
from .errors import InputError
from .provenance import provenance_attrs

__all__ = ["write_dataset", "read_dataset", "atomic_path", "scalar_value", "source_of",
           "require_variables"]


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
    """Open a dualspin NetCDF file fully into memory (the file is closed afterwards).

    ``ds.encoding["source"]`` is set to ``path`` as given.  Raises :class:`InputError`
    naming ``path`` if it is missing, a directory, empty, or not a readable NetCDF file
    (truncated, damaged, another format).
    """
    name = os.fspath(path)
    p = Path(path)
    if not p.exists():
        raise InputError(f"{name}: no such file")
    if p.is_dir():
        raise InputError(f"{name}: is a directory, not a NetCDF file")
    try:
        if p.stat().st_size == 0:
            raise InputError(f"{name}: empty file, not a NetCDF file")
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except InputError:
        raise
    except PermissionError as exc:
        raise InputError(f"{name}: cannot be read ({exc.strerror})") from None
    except (OSError, RuntimeError, ValueError, KeyError) as exc:
        reason = (exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)) \
            or type(exc).__name__
        what = ("a truncated or damaged NetCDF file" if _has_netcdf_signature(p)
                else "not a NetCDF file")
        raise InputError(f"{name}: {what} ({reason})") from None
    ds.encoding["source"] = name
    return ds


#: The first bytes of a NetCDF file: classic (CDF1, CDF2, CDF5) or NetCDF-4 (HDF5).
SIGNATURES = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def _has_netcdf_signature(path: Path) -> bool:
    """Whether ``path`` starts like a NetCDF file (then a failure to read means damage)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError:
        return False
    return head.startswith(SIGNATURES)


def source_of(ds: xr.Dataset) -> str:
    """The file ``ds`` was read from (``ds.encoding["source"]``); '' for one built in memory."""
    return str(ds.encoding.get("source", "") or "")


def require_variables(ds: xr.Dataset, names: Iterable[str], needed_by: str) -> None:
    """Raise :class:`InputError` naming the file and every variable of ``names`` that
    ``ds`` lacks (among data variables and coordinates); ``needed_by`` says who needs them."""
    missing = [n for n in names if n not in ds.variables]
    if missing:
        where = source_of(ds) or "dataset"
        raise InputError(f"{where}: lacks variable(s) {', '.join(missing)} needed by "
                         f"{needed_by}; it has {', '.join(map(str, ds.variables)) or 'none'}")


def scalar_value(ds: xr.Dataset, name: str) -> float:
    """A scalar variable of ``ds`` as a float; NaN when absent or not a finite number."""
    if name not in ds.variables:
        return float("nan")
    try:
        v = float(np.asarray(ds[name].values).ravel()[0])
    except (IndexError, TypeError, ValueError):
        return float("nan")
    return v if np.isfinite(v) else float("nan")
