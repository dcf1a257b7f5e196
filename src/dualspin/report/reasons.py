"""Why a value of a study output is NaN, as the studies record it.

A value the model cannot give is a result, not an error (``docs/protocols.md``): the
study writes NaN and keeps the reason in words beside it
(:func:`dualspin.studies.common.reason_variable`), in one of three places:

* a string variable named ``<value>_reason`` or ``<prefix>_reason`` over the value's
  dimensions or some of them (``equilibrium_reason`` for ``equilibrium_delta1``,
  ``hopf_reason`` for ``hopf_density``, ``check_reason`` for ``check_value``,
  ``critical_reason``, ``near_reason``, ``threshold_reason``), ``""`` where the value
  was computed;
* a ``reason`` attribute of the value's variable;
* a ``reason`` attribute of the output itself.

:func:`reason_for` finds the reason of one value, :func:`recorded_reasons` lists every
reason an output records.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from .inputs import DatasetEntry, units_of
from .units import plain_text, num, with_unit

__all__ = ["Reason", "reason_for", "recorded_reasons", "is_reason_variable"]

#: Values whose reason variable is not named after them.
_REASON_OF = {"first_lyapunov": "hopf_reason", "criticality": "hopf_reason",
              "near_cm_alpha3": "threshold_reason"}


@dataclass(frozen=True)
class Reason:
    """One reason an output records: for ``count`` values at ``where``."""

    variable: str    # the reason variable, or the variable whose attribute it is
    what: str        # what is NaN, in words
    where: str       # the coordinates of the values it explains ("" for a scalar)
    count: int
    text: str


def is_reason_variable(ds: xr.Dataset, name: str) -> bool:
    """A string variable named ``reason`` or ``*_reason``."""
    name = str(name)
    return ((name == "reason" or name.endswith("_reason")) and name in ds.variables
            and ds[name].dtype.kind in "OUS")


def _candidates(name: str) -> list[str]:
    """``near_delta_m`` -> ``near_delta_m_reason``, ``near_delta_reason``, ``near_reason``."""
    parts = name.split("_")
    out = ["_".join(parts[:k]) + "_reason" for k in range(len(parts), 0, -1)]
    if name in _REASON_OF:
        out.insert(1, _REASON_OF[name])
    return out


def _text(values) -> str:
    texts = [str(v).strip() for v in np.atleast_1d(np.asarray(values, dtype=object)).ravel()]
    return "; ".join(dict.fromkeys(t for t in texts if t))


def reason_for(ds: xr.Dataset, name: str, index: dict[str, int] | None = None) -> str:
    """Why value ``name`` of an output (at ``index``, dimension -> position) is NaN, as
    the output records it; ``""`` if it records nothing."""
    index = index or {}
    if name in ds.variables and str(ds[name].attrs.get("reason", "")).strip():
        return plain_text(ds[name].attrs["reason"]).strip()
    for candidate in _candidates(name):
        if not is_reason_variable(ds, candidate):
            continue
        var = ds[candidate]
        text = _text(var.isel({d: i for d, i in index.items() if d in var.dims}).values)
        if text:
            return plain_text(text)
    return plain_text(ds.attrs.get("reason", "")).strip()


def _what(ds: xr.Dataset, name: str) -> str:
    """The long name of a reason variable without its ``(empty where ...)`` tail."""
    text = str(ds[name].attrs.get("long_name", "")).split(" (empty", 1)[0].strip()
    return text or name


def _label(ds: xr.Dataset, dims: tuple, position: tuple) -> str:
    """``density = 0.3 kg m⁻³, w_y2 = 60 m/s``: the coordinates of one element, by the
    dimension's own coordinate or a label along it."""
    parts = []
    for dim, i in zip(dims, position):
        # the dimension's own coordinate, else one along it (a label such as variant_label)
        along = [str(c) for c in ds.coords if ds[c].dims == (dim,)]
        name = dim if dim in ds.coords else next(
            (c for c in along if "label" in c), along[0] if along else None)
        if name is None:
            parts.append(f"{dim} #{i}")
            continue
        value = ds[name].values[i]
        text = (with_unit(num(value, 6), units_of(ds, name))
                if np.issubdtype(np.asarray(value).dtype, np.number) else str(value))
        parts.append(f"{dim} = {text}" if name == dim else text)
    return ", ".join(parts)


def _grouped(ds: xr.Dataset, name: str) -> list[Reason]:
    """The non-empty entries of one reason variable, those of one text together."""
    var = ds[name]
    values = np.asarray(var.values, dtype=object)
    groups: dict[str, list[tuple]] = {}
    for position in np.ndindex(values.shape):
        text = str(values[position]).strip()
        if text:
            groups.setdefault(text, []).append(position)
    out = []
    for text, positions in groups.items():
        first = _label(ds, var.dims, positions[0])
        where = first if len(positions) == 1 else \
            f"{first} … {_label(ds, var.dims, positions[-1])}"
        out.append(Reason(name, _what(ds, name), plain_text(where), len(positions),
                          plain_text(text)))
    return out


def recorded_reasons(entry: DatasetEntry) -> list[Reason]:
    """Every reason an output records: its reason variables' non-empty entries (one
    :class:`Reason` per distinct text), the ``reason`` attributes of its variables and
    its own ``reason`` attribute."""
    ds = entry.ds
    out: list[Reason] = []
    for name in ds.variables:
        if is_reason_variable(ds, name):
            out += _grouped(ds, str(name))
        elif str(ds[name].attrs.get("reason", "")).strip():
            long_name = str(ds[name].attrs.get("long_name", "")).strip()
            what = f"{name} ({long_name})" if long_name else str(name)
            out.append(Reason(str(name), what, "", int(ds[name].size),
                              plain_text(ds[name].attrs["reason"])))
    if str(ds.attrs.get("reason", "")).strip():
        out.append(Reason("", "the output", "", 1, plain_text(ds.attrs["reason"])))
    return out
