"""Units and numbers as the report prints them, spelled one way everywhere.

The outputs carry CF unit strings (``s-1``, ``kg m-3``, ``deg/(m s-1)``; CF conventions
§3.1, UDUNITS syntax); the report prints each as a product of powers with superscript
exponents and the degree sign: ``s⁻¹``, ``rad s⁻¹``, ``m s⁻¹``, ``kg m⁻³``, ``rad⁻³``,
``°``, ``°/(m s⁻¹)`` (:func:`dualspin.units.unit_label`, the spelling the figures
share).  Slash forms met in texts (``1/s``, ``m/s``, ``kg/m3``) are spelled the same
way.  Numbers never appear in exponent form (``1e+02``): a power of ten is written
``× 10ⁿ``, a minus sign as U+2212, a percentage with two significant digits in fixed
notation.
"""

from __future__ import annotations

import math
import re

from ..units import MINUS, unit_label
from ..units import SUPERSCRIPT as _SUPERSCRIPT

__all__ = ["unit_label", "with_unit", "tolerance_label", "num", "percent", "plain_text",
           "MINUS"]


def with_unit(value: str, units: str | None) -> str:
    """``value`` followed by its unit: ``25.6°`` (no space before the degree sign, as
    for any plane angle), ``0.42 kg m⁻³``; ``value`` alone if it is unitless or ``—``."""
    label = unit_label(units)
    if not label or value in ("", "—"):
        return value
    return f"{value}{label}" if label == "°" else f"{value} {label}"


def tolerance_label(text: str) -> str:
    """A tolerance of the reproduction table as printed: ``±0.01 s-1`` -> ``±0.01 s⁻¹``,
    ``±10 %`` unchanged, ``sign`` -> ``same sign``, ``check`` -> ``check holds``."""
    text = (text or "").strip()
    if text == "sign":
        return "same sign"
    if text == "check":
        return "check holds"
    m = re.fullmatch(r"±\s*([0-9.eE+-]+)(?:\s+(.+))?", text)
    if not m or (m[2] or "").strip() == "%":
        return text
    try:
        value = num(float(m[1]), 6)
    except ValueError:
        return text
    return "±" + with_unit(value, m[2] or "")


def num(value, digits: int = 5, *, signed: bool = False) -> str:
    """A number to ``digits`` significant digits, ``−`` for minus, a power of ten as
    ``× 10ⁿ`` (``7.73 × 10⁻⁸``, never ``7.73e-08``); ``—`` if missing or not finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "—"
    if not math.isfinite(v):
        return "—"
    text = f"{v:+.{digits}g}"
    sign, text = text[0], text[1:]
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa} × 10{str(int(exponent)).translate(_SUPERSCRIPT)}"
    if sign == "-" and v != 0:
        return MINUS + text
    return ("+" + text) if signed else text


def percent(fraction, *, signed: bool = True) -> str:
    """A relative difference as a percentage with two significant digits in fixed
    notation: ``−100 %``, ``+2.1 %``, ``+0.025 %``; ``< 10⁻⁶ %`` in magnitude below that;
    ``—`` if missing or not finite."""
    try:
        p = 100.0 * float(fraction)
    except (TypeError, ValueError):
        return "—"
    if not math.isfinite(p):
        return "—"
    sign = (MINUS if p < 0 else "+" if signed else "") if p != 0 else ""
    a = abs(p)
    if a == 0:
        return "0 %"
    if a < 1e-6:
        return f"{sign}< 10⁻⁶ %"
    magnitude = math.floor(math.log10(a))
    decimals = max(0, 1 - magnitude)
    text = f"{a:.{decimals}f}"
    if decimals and float(text) >= 10.0 ** (magnitude + 1):     # 9.96 -> 10, not 10.0
        text = f"{a:.{decimals - 1}f}"
    return f"{sign}{text} %"


# ----------------------------------------------------------------- units inside texts

#: Unit spellings of the studies' notes, the paper data file and the configuration's
#: source texts, each after a number (or after "per"), as the report prints them.
_TEXT_UNITS = (
    ("deg/(m s-1)", "°/(m s⁻¹)"), ("deg/(m/s)", "°/(m s⁻¹)"), ("degree/(m s-1)", "°/(m s⁻¹)"),
    ("kg/m^3", "kg m⁻³"), ("kg/m3", "kg m⁻³"), ("kg/m³", "kg m⁻³"), ("kg m-3", "kg m⁻³"),
    ("rad/s", "rad s⁻¹"), ("rad s-1", "rad s⁻¹"), ("m/s", "m s⁻¹"), ("m s-1", "m s⁻¹"),
    ("1/s", "s⁻¹"), ("s-1", "s⁻¹"), ("kg m2 s-1", "kg m² s⁻¹"), ("kg m2", "kg m²"),
    ("rad-1", "rad⁻¹"), ("rad-2", "rad⁻²"), ("rad-3", "rad⁻³"), ("degrees", "°"), ("degree", "°"),
    ("deg", "°"),
)
_NUMBER = r"(?:\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)"
_UNIT_AFTER = re.compile(
    r"(?P<lead>(?<![\w.])" + _NUMBER + r"[\])]?|\bper)(?P<space> ?)(?P<unit>"
    + "|".join(re.escape(u) for u, _ in sorted(_TEXT_UNITS, key=lambda p: -len(p[0])))
    + r")(?![\w/^-])")
_EXPONENT = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?)[eE]([+-]?\d+)(?![\w.])")
_TEXT_MAP = dict(_TEXT_UNITS)
_PLUS_MINUS = re.compile(r"(?<![\w+-])\+(?:/)?-(?= ?\d)")


def plain_text(text: str) -> str:
    """A text of the outputs with its units and numbers spelled as the rest of the
    report: ``0.576 deg`` -> ``0.576°``, ``3.4 kg/m3`` -> ``3.4 kg m⁻³``, ``[1, 2] rad-3``
    -> ``[1, 2] rad⁻³``, ``per m/s`` ->
    ``per m s⁻¹``, ``4.2e-06`` -> ``4.2 × 10⁻⁶``, ``+-`` -> ``±``.  Words and
    identifiers are left alone (a unit is only recognised after a number, or a bracket
    closing a list of numbers, or "per")."""
    text = str(text or "")

    def unit(m: re.Match) -> str:
        label = _TEXT_MAP[m["unit"]]
        if label == "°" and m["lead"] != "per":
            return f"{m['lead']}°"
        return f"{m['lead']} {label}"

    text = _UNIT_AFTER.sub(unit, text)
    text = _EXPONENT.sub(lambda m: f"{m[1]} × 10{str(int(m[2])).translate(_SUPERSCRIPT)}",
                         text)
    return _PLUS_MINUS.sub("±", text)
