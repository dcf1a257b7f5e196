"""NetCDF output with units, long names and provenance, written atomically; NetCDF input
that says plainly what is wrong with a file.

Every variable and coordinate must carry ``units`` and ``long_name`` (coordinates
of strings or indices get ``units = "1"`` if they lack one); :func:`write_dataset`
refuses a Dataset that does not.  The file is written through :func:`atomic_path`
(a temporary name in the target directory, moved into place with :func:`os.replace`),
so an interrupted job never leaves a truncated file at the target path.

The files follow the CF conventions, version 1.8 (``Conventions = "CF-1.8"``), and
:func:`write_dataset` takes care of the parts that are a matter of encoding:

* a coordinate variable must be numeric and strictly monotonic (CF §1.3, §5), so a
  dimension labelled by strings, ``claim`` with the claim ids say, is written as the
  dimension ``claim_index`` (an integer index, no coordinate variable) with the labels
  in the string variable ``claim`` over it, an auxiliary coordinate that the variables
  over that dimension name in their ``coordinates`` attribute (CF §5, §6.1);
  :func:`read_dataset` makes ``claim`` the labelled dimension again, so a Dataset
  reads back as it was written;
* strings, labels or texts, are character arrays (CF §2.2) in UTF-8 (``_Encoding``), over
  a dimension ``string<n>`` of their longest length in bytes: the form every CF tool
  reads, where some do not read NetCDF-4 variable-length strings;
* no coordinate has a ``_FillValue`` (CF §2.5.1: coordinates have no missing values);
* CF-1.8 knows no 64-bit integers (CF §2.2): integer variables are written as 32-bit
  integers, and a value outside that range is refused with the variable's name;
  integer attributes become 32-bit ones where they fit.

Units are the studies' business: UDUNITS strings (``degree``, ``rad s-1``, ``kg m-3``),
time axes with ``standard_name = "time"`` and a reference time
(:func:`dualspin.studies.common.time_attrs`).  :func:`read_dataset` leaves time values
as the seconds they were written as (no conversion to dates).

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
           "require_variables", "flag_codes"]


#: Name of the index dimension of a dimension labelled by strings (``claim`` -> ``claim_index``).
INDEX_SUFFIX = "_index"
_INT32 = np.iinfo(np.int32)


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


def _is_text(var: xr.Variable) -> bool:
    return var.dtype.kind in "OUS"


def labels_as_auxiliary(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with every dimension coordinate of strings ``d`` turned into an auxiliary
    coordinate ``d`` over the index dimension ``d + INDEX_SUFFIX`` (CF §5, §6.1)."""
    for dim in [d for d in ds.dims if d in ds.coords and _is_text(ds[d].variable)]:
        index = f"{dim}{INDEX_SUFFIX}"
        if index in ds.dims or index in ds.variables:
            raise ValueError(f"Dataset dimension {dim!r} is labelled by strings, and its index "
                             f"dimension name {index!r} is already taken")
        labels = ds[dim].variable
        ds = ds.drop_vars(dim).rename_dims({dim: index})
        ds = ds.assign_coords({dim: ((index,), labels.values, labels.attrs)})
    return ds


def labels_as_dimensions(ds: xr.Dataset) -> xr.Dataset:
    """The inverse of :func:`labels_as_auxiliary`: each string coordinate ``d`` over a
    dimension ``d + INDEX_SUFFIX`` without variable of its own becomes the dimension
    coordinate ``d`` again."""
    for index in [d for d in ds.dims if str(d).endswith(INDEX_SUFFIX)]:
        dim = str(index)[:-len(INDEX_SUFFIX)]
        if (index in ds.variables or dim not in ds.coords or dim in ds.dims
                or ds[dim].dims != (index,) or not _is_text(ds[dim].variable)):
            continue
        labels = ds[dim].variable
        ds = ds.drop_vars(dim).rename_dims({index: dim})
        ds = ds.assign_coords({dim: ((dim,), labels.values, labels.attrs)})
    return ds


def _int32_range(name: str, values) -> None:
    """ValueError naming ``name`` if an integer of ``values`` is outside the int32 range."""
    values = np.asarray(values)
    if values.size and (values.min() < _INT32.min or values.max() > _INT32.max):
        raise ValueError(f"{name} = {values.min()} .. {values.max()}: outside the 32-bit "
                         f"integer range [{_INT32.min}, {_INT32.max}] that CF-1.8 allows")


def _fits_int32(value) -> bool:
    return bool(np.all((np.asarray(value) >= _INT32.min) & (np.asarray(value) <= _INT32.max)))


def _narrow_attrs(attrs: dict) -> dict:
    """Integer attributes (Python int, int64) as int32 where they fit, booleans as int8."""
    out = {}
    for key, value in attrs.items():
        if isinstance(value, (bool, np.bool_)):
            value = np.int8(value)
        elif isinstance(value, (int, np.integer)) and _fits_int32(value):
            value = np.int32(value)
        elif (isinstance(value, np.ndarray) and value.dtype.kind in "iu"
              and value.dtype.itemsize > 4 and _fits_int32(value)):
            value = value.astype(np.int32)
        out[key] = value
    return out


def cf_layout(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` as :func:`write_dataset` writes it: labels as auxiliary coordinates
    (:func:`labels_as_auxiliary`), integer attributes narrowed to 32 bits.  Raises
    ValueError naming an integer variable with a value outside the 32-bit range."""
    ds = labels_as_auxiliary(ds)
    for name, var in ds.variables.items():
        if var.dtype.kind in "iu" and var.dtype.itemsize > 4:
            _int32_range(f"variable {name}", var.values)
        var.attrs = _narrow_attrs(var.attrs)
    ds.attrs = _narrow_attrs(ds.attrs)
    return ds


def _encoding(ds: xr.Dataset) -> dict:
    """Strings as character arrays (UTF-8), floats compressed, 64-bit integers as 32-bit
    ones (checked by :func:`cf_layout`) and no ``_FillValue`` on a coordinate (CF §2.5.1)."""
    enc = {}
    for name, var in ds.variables.items():
        if var.dtype.kind in "OU":
            enc[name] = {"dtype": "S1"}
        elif np.issubdtype(var.dtype, np.floating) and var.ndim > 0:
            enc[name] = {"zlib": True, "complevel": 4}
        elif var.dtype.kind in "iu" and var.dtype.itemsize > 4:
            enc[name] = {"dtype": "int32"}
        if name in ds.coords:
            enc.setdefault(name, {})["_FillValue"] = None
    return enc


def write_dataset(ds: xr.Dataset, path: str | os.PathLike, *, title: str, config_sha256: str,
                  command: str = "") -> Path:
    """Write ``ds`` to NetCDF-4 at ``path`` (atomically) with provenance attributes, in
    the CF-1.8 layout of :func:`cf_layout`.  Raises ValueError (and writes nothing) when
    a variable lacks ``units`` or ``long_name`` or an integer does not fit in 32 bits."""
    ds = ds.copy()
    _check_metadata(ds)
    ds = cf_layout(ds)
    ds.attrs.update(provenance_attrs(title, config_sha256, command))
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
    return Path(path)


def read_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Open a dualspin NetCDF file fully into memory (the file is closed afterwards).

    Dimensions written as an index with string labels (:func:`labels_as_auxiliary`) are
    labelled dimensions again; time values stay in seconds, as written (not decoded to
    dates).  ``ds.encoding["source"]`` is set to ``path`` as given.  Raises :class:`InputError`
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
        with xr.open_dataset(path, engine="netcdf4", decode_times=False,
                             decode_timedelta=False) as ds:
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
    ds = labels_as_dimensions(ds)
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


def flag_codes(var: xr.DataArray) -> dict[str, int]:
    """Meaning -> code of a CF flag variable (``flag_meanings``, ``flag_values``; without
    ``flag_values`` the codes are 0, 1, ...); ``{}`` when the two lists do not match."""
    meanings = str(var.attrs.get("flag_meanings", "")).split()
    values = np.atleast_1d(var.attrs.get("flag_values", np.arange(len(meanings))))
    return {m: int(v) for v, m in zip(values, meanings)} if len(values) == len(meanings) else {}
