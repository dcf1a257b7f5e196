"""Numbers with their units as the figures print them.

Every unit shown in a figure or in Table 3 comes from the dataset's CF unit string
through :func:`~dualspin.figures.labels.unit_text`, the spelling the report uses too
(:func:`dualspin.units.unit_label`), so that one unit is spelled one way everywhere; this
module only joins a number to it: ``0.289 kg m⁻³``, ``60 m s⁻¹``, and ``26.23°`` with no
space before the degree sign.  Powers of ten are written out (``4.5×10⁻⁵``), never
as ``4.5e-05``.
"""

from __future__ import annotations

import math
import re

from ..units import MINUS, SUPERSCRIPT
from .labels import unit_text

__all__ = ["with_unit", "quantity", "times_ten", "power_text", "duration_units", "MINUS",
           "DEGREE", "SECOND"]

#: The CF units of angles and times in the study outputs, for inputs that do not say.
DEGREE = "degree"
SECOND = "s"


def with_unit(text: str, units: str | None) -> str:
    """``text`` followed by the display form of the CF unit ``units`` (nothing for a
    dimensionless quantity)."""
    unit = unit_text(units)
    if not unit:
        return text
    return f"{text}{unit}" if unit == "°" else f"{text} {unit}"


def duration_units(units: str | None) -> str:
    """The unit of a time axis without its reference time: ``s since 2000-01-01
    00:00:00`` -> ``s``.  The study outputs count time from the start of each run, so
    the figures show it as a duration; other units come back unchanged."""
    return re.sub(r"\s+since\s.*$", "", (units or "").strip()) or SECOND


def power_text(exponent: int) -> str:
    """``10⁻⁶`` for ``-6``."""
    return "10" + str(int(exponent)).translate(SUPERSCRIPT)


def times_ten(value: float, digits: int = 2) -> str:
    """``value`` to ``digits`` significant digits, as ``4.5×10⁻⁵`` outside 0.01–1000
    (plain inside it), negative numbers with a minus sign (−); ``n/a`` for NaN."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        return "n/a"
    if not math.isfinite(value):
        return "n/a"
    if value == 0 or 1e-2 <= abs(value) < 1e3:
        return f"{value:.{digits}g}".replace("-", MINUS)
    mantissa, exponent = f"{value:.{digits - 1}e}".split("e")
    return f"{mantissa.replace('-', MINUS)}×{power_text(int(exponent))}"


def quantity(value, units: str | None, digits: int = 4) -> str:
    """``value`` to ``digits`` significant digits with its unit: ``26.23°``;
    ``n/a`` for NaN or None."""
    return with_unit(times_ten(value, digits), units) if times_ten(value) != "n/a" else "n/a"
