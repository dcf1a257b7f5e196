"""Units as every output of the package prints them: one spelling, the CF powers.

The study outputs carry CF unit strings (``s-1``, ``kg m-3``, ``deg/(m s-1)``; CF
conventions §3.1, UDUNITS syntax).  Figures, Table 3 and the report print each as a
product of powers with superscript exponents, the degree as its sign:

=================  ==============
CF unit            printed
=================  ==============
``s-1``            ``s⁻¹``
``rad s-1``        ``rad s⁻¹``
``m s-1``          ``m s⁻¹``
``kg m-3``         ``kg m⁻³``
``rad-3``          ``rad⁻³``
``degree``         ``°``
``degree/(m s-1)`` ``°/(m s⁻¹)``
=================  ==============

A unit ``u₁^e₁ u₂^e₂ …`` is written as its bases side by side, each exponent ``eᵢ ≠ 1``
in superscript (``kg m⁻³`` is kg·m⁻³); never as a fraction ``kg/m³``, except a ratio of
two units ``a/(b)``, which keeps its slash (a slope in degrees per unit wind speed,
``°/(m s⁻¹)``).  Slash forms met in texts (``1/s``, ``m/s``, ``kg/m3``) read as the CF
ones and print the same way.

This module imports nothing from the package, so that every layer may use it.
"""

from __future__ import annotations

import re

__all__ = ["unit_label", "MINUS", "SUPERSCRIPT"]

#: The minus sign of printed numbers and exponents (U+2212, not the hyphen).
MINUS = "\u2212"
#: Digits and signs -> their superscript forms, for exponents.
SUPERSCRIPT = str.maketrans("0123456789-+", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺")
#: Base units spelled otherwise in print.
_BASE = {"deg": "°", "degree": "°", "degrees": "°", "degree_angle": "°"}
_TOKEN = re.compile(r"([A-Za-z_°]+)\^?(-?\d+)?")


def _power(base: str, exponent: int) -> str:
    """``base`` raised to ``exponent``: ``m`` for 1, ``m⁻³`` for −3."""
    return base if exponent == 1 else base + str(exponent).translate(SUPERSCRIPT)


def _powers(units: str) -> list[tuple[str, int]] | None:
    """``kg m-3`` or ``kg/m3`` or ``1/s`` -> [(base, exponent), ...]; None if unparsed."""
    numerator, slash, denominator = units.partition("/")
    out = []
    for part, sign in ((numerator, 1), (denominator, -1)):
        tokens = part.replace("·", " ").replace("*", " ").split()
        for token in tokens:
            if token == "1":
                continue
            m = _TOKEN.fullmatch(token)
            if not m:
                return None
            out.append((m[1], sign * (int(m[2]) if m[2] else 1)))
    if slash and not denominator.strip():
        return None
    return out


def unit_label(units: str | None) -> str:
    """A CF unit string as printed: ``s-1`` -> ``s⁻¹``, ``kg m-3`` -> ``kg m⁻³``, ``deg``
    or ``degree`` -> ``°``, ``deg/(m s-1)`` -> ``°/(m s⁻¹)``, a time axis ``s since
    2000-01-01`` -> ``s``; ``1`` or empty -> ``""``.  The slash forms ``1/s``, ``m/s``,
    ``kg/m3`` read as the CF ones; a string of any other form comes back unchanged."""
    units = re.sub(r"\s+since\s.*$", "", (units or "").strip())   # a time axis: its unit
    if units in ("", "1"):
        return ""
    ratio = re.fullmatch(r"([^/()]+)/\(([^/()]+)\)", units)
    if ratio:
        return f"{unit_label(ratio[1]) or '1'}/({unit_label(ratio[2])})"
    powers = _powers(units)
    if not powers:
        return units
    return " ".join(_power(_BASE.get(b, b), e) for b, e in powers)
