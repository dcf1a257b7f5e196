"""Axis and legend text shared by the bifurcation figures: symbols, units, numbers.

Datasets name quantities by field (``cm_alpha3``), symbol (``m_z2``) and CF unit
strings (``kg m-3``, ``degree``); figures show them as mathtext symbols (``$m_{z2}$``)
and units as products of powers, spelled as the report spells them (``kg m⁻³``,
``m s⁻¹``, ``rad⁻³``, ``°``).  The paper's own values, for marks beside the reproduced
ones, come from the paper data file by claim id.
"""

from __future__ import annotations

import functools
import math
import re

from ..model import FIELD_SPECS, PAPER_SYMBOLS
from ..units import unit_label

__all__ = ["unit_text", "symbol_tex", "axis_label", "fmt", "paper_value", "FIELD_SYMBOLS",
           "COMPONENT_NAMES", "fixed_conditions", "case_wind"]

_GREEK = {"ρ": r"\rho", "δ": r"\delta", "ω": r"\omega", "η": r"\eta", "ζ": r"\zeta",
          "λ": r"\lambda", "μ": r"\mu", "α": r"\alpha"}

#: State component -> (what it is, its mathtext symbol).
COMPONENT_NAMES = {
    "delta1": ("pitch angle of attack", r"$\delta_1$"),
    "delta2": ("yaw angle of attack", r"$\delta_2$"),
    "omega_eta": ("transverse rate", r"$\omega_\eta$"),
    "omega_zeta": ("transverse rate", r"$\omega_\zeta$"),
    "total_aoa": ("total angle of attack", r"$\delta$"),
}


def unit_text(units: str | None) -> str:
    """A CF unit string as the figures and Table 3 print it, the report's spelling
    (:func:`dualspin.units.unit_label`): ``kg m-3`` -> ``kg m⁻³``, ``s-1`` -> ``s⁻¹``,
    ``m s-1`` -> ``m s⁻¹``, ``rad-3`` -> ``rad⁻³``, ``degree`` (or ``deg``) -> ``°``,
    ``degree/(m s-1)`` -> ``°/(m s⁻¹)``; ``1`` or empty -> ``""``.  Unknown forms come
    back unchanged.  The superscripts are plain characters, drawn outside ``$...$``."""
    return unit_label(units)


def symbol_tex(symbol: str) -> str:
    """A plain symbol as mathtext: ``w_y2`` -> ``$w_{y2}$``, ``ρ`` -> ``$\\rho$``.

    Text already in mathtext (``$...$``) is returned unchanged.
    """
    if not symbol or symbol.startswith("$"):
        return symbol
    base, _, sub = symbol.partition("_")
    base = "".join(_GREEK.get(c, c) for c in base)
    return f"${base}_{{{sub}}}$" if sub else f"${base}$"


#: Field name -> (mathtext symbol, CF unit) of the parameters the studies fix or sweep.
FIELD_SYMBOLS = {name: (symbol_tex(PAPER_SYMBOLS[name]), FIELD_SPECS[name].unit)
                 for name in ("density", "wy2", "wz2", "cm_alpha3", "cm_q3")}


def axis_label(name: str, symbol: str, units: str | None) -> str:
    """``name symbol [unit]``, without the bracket for dimensionless quantities."""
    text = " ".join(p for p in (name, symbol) if p)
    unit = unit_text(units)
    return f"{text} [{unit}]" if unit else text


def fmt(value, digits: int = 4) -> str:
    """A number to ``digits`` significant digits; ``n/a`` for NaN or None."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "n/a"
    return "n/a" if not math.isfinite(v) else f"{v:.{digits}g}"


@functools.lru_cache(maxsize=None)
def _paper_table():
    from ..paper import paper_claims

    return paper_claims()


def paper_value(claim: str) -> float:
    """The paper's value of claim ``claim`` (NaN if the claim or its value is unknown)."""
    table = _paper_table()
    if claim not in table.index:
        return math.nan
    value = table.loc[claim, "paper"]
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def fixed_conditions(attrs: dict, skip: str = "") -> str:
    """The non-zero fixed parameters of a case, e.g. ``$w_{y2}$ = 60 m s⁻¹``, led by
    ``no wind`` when no wind component is set.  ``skip`` (the swept field) is left out."""
    parts, windy = [], skip in ("wy2", "wz2")
    for field, (symbol, units) in FIELD_SYMBOLS.items():
        if field in (skip, "density") or field not in attrs:
            continue
        try:
            value = float(attrs[field])
        except (TypeError, ValueError):
            continue
        if math.isfinite(value) and value != 0.0:
            windy |= field in ("wy2", "wz2")
            unit = unit_text(units)
            parts.append(f"{symbol} = {value:g}" + (f" {unit}" if unit else ""))
    return ", ".join(parts if windy else ["no wind", *parts])


def case_wind(attrs: dict) -> tuple[float, float]:
    """(w_y2, w_z2) [m s⁻¹] of a case: its ``wy2``/``wz2`` attributes where finite, else read
    from its case name (``fp1_rho_wy20`` -> 20), else 0."""
    out = []
    for key in ("wy2", "wz2"):
        try:
            value = float(attrs[key])
        except (KeyError, TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value):
            m = re.search(rf"{key[:2]}(\d+(?:p\d+)?)", str(attrs.get("case", "")))
            value = float(m[1].replace("p", ".")) if m else 0.0
        out.append(value)
    return out[0], out[1]
