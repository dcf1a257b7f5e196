"""One value of a study output as the report reads it: a number with its unit, or "no
value" with the reason the output records for it.

A value an output holds as NaN is a result, not an error (``docs/protocols.md``): it is
read here as a :class:`Reading` whose ``why`` is the recorded reason
(:func:`dualspin.report.reasons.reason_for`).  Everything here returns plain text (no
HTML); the sections escape it.  Nothing raises on a missing variable: it reads as
absent (``present`` False, shown ``—``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..model import FIELD_SPECS
from .inputs import units_of
from .reasons import reason_for
from .units import num, with_unit

__all__ = ["Reading", "read_value", "angle_text", "plain_symbol", "quantity_name", "strings"]


@dataclass(frozen=True)
class Reading:
    """One value of an output: ``value`` (NaN where the output holds none) in ``units``
    (a CF unit string, ``""`` for none), the reason ``why`` it is NaN (``""`` if none is
    recorded), and whether the output has the variable at all."""

    value: float
    units: str
    why: str
    present: bool

    @property
    def found(self) -> bool:
        """The output holds a finite number."""
        return math.isfinite(self.value)

    def missing_text(self) -> str:
        """``no value: <why>``, or ``no value`` where no reason is recorded."""
        return f"no value: {self.why}" if self.why else "no value"

    def text(self, digits: int = 4) -> str:
        """The value to ``digits`` significant digits with its unit (``0.4213 kg m⁻³``);
        :meth:`missing_text` where it is NaN; ``—`` where the variable is absent."""
        if not self.present:
            return "—"
        if self.found:
            return with_unit(num(self.value, digits), self.units)
        return self.missing_text()


def read_value(ds: xr.Dataset, name: str, index: dict[str, int] | None = None) -> Reading:
    """Variable ``name`` of an output at ``index`` (dimension -> position; dimensions
    the variable lacks are ignored).  A variable that is not one number there, or not a
    finite one, reads as NaN with the reason the output records."""
    index = index or {}
    value = math.nan
    present = name in ds.variables
    if present:
        var = ds[name].isel({d: i for d, i in index.items() if d in ds[name].dims})
        if var.size == 1:
            try:
                value = float(np.asarray(var.values, float).ravel()[0])
            except (TypeError, ValueError):
                value = math.nan
    if math.isfinite(value):
        return Reading(value, units_of(ds, name), "", present)
    return Reading(math.nan, units_of(ds, name), reason_for(ds, name, index), present)


def angle_text(value, digits: int = 4) -> str:
    """An angle [deg] as ``25.6°``, or ``—`` if missing."""
    return with_unit(num(value, digits), "deg")


def plain_symbol(text: str) -> str:
    """A mathtext symbol as plain text: ``$w_{y2}$`` -> ``w_y2``, ``$\\rho$`` -> ``ρ``."""
    text = text.strip("$").replace(r"\rho", "ρ").replace(r"\delta", "δ")
    return re.sub(r"_\{([^}]*)\}", r"_\1", text)


def quantity_name(name: str) -> str:
    """What a parameter of the model is, in words (its long name); the name with spaces
    for one the model does not know."""
    spec = FIELD_SPECS.get(name)
    return spec.long_name if spec is not None else name.replace("_", " ")


def strings(ds: xr.Dataset, name: str) -> list[str]:
    """The entries of variable ``name`` as strings; ``[]`` if the output lacks it."""
    return [str(v) for v in np.atleast_1d(ds[name].values)] if name in ds.variables else []
