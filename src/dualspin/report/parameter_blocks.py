"""The configuration's values as the report lists them: grouped in blocks (the airframe,
each feature point, the initial state, the divergence bound), each value with its
unit, provenance and source.

Input: the run's configuration (a mapping as :func:`dualspin.config.load_config` gives
it; each value a mapping ``{value, unit, provenance, source}`` or a plain value).
Output: :class:`ConfiguredValue` rows in :class:`ParameterBlock` s, plain text, no HTML.
A missing block is left out; nothing raises.
"""

from __future__ import annotations

from dataclasses import dataclass

from .units import num, plain_text, unit_label
from .values import quantity_name

__all__ = ["ConfiguredValue", "ParameterBlock", "configured_value", "parameter_blocks"]


@dataclass(frozen=True)
class ConfiguredValue:
    """One value of the configuration: its key, what it is, the value (to 6 significant
    digits), its unit as printed, its provenance (``paper``, ``fitted``, ``assumed``;
    None for a plain value, which has neither unit nor provenance nor source) and its
    source in words."""

    name: str
    quantity: str
    value: str
    unit: str
    provenance: str | None
    source: str


@dataclass(frozen=True)
class ParameterBlock:
    """A heading and the values under it, in configuration order."""

    title: str
    values: list[ConfiguredValue]


def configured_value(name: str, entry) -> ConfiguredValue:
    """The :class:`ConfiguredValue` of configuration key ``name``."""
    if not isinstance(entry, dict):
        return ConfiguredValue(name, quantity_name(name), str(entry), "", None, "")
    return ConfiguredValue(name, quantity_name(name), num(entry.get("value"), 6),
                           unit_label(str(entry.get("unit", ""))),
                           str(entry.get("provenance", "")), plain_text(entry.get("source", "")))


def _block(title: str, entries: dict) -> ParameterBlock:
    return ParameterBlock(title, [configured_value(name, entry) for name, entry in entries.items()])


def parameter_blocks(config: dict) -> list[ParameterBlock]:
    """The airframe, each feature point (titled with its description), the initial
    state and, where configured, the divergence bound."""
    blocks = [_block("Airframe (all feature points)", config.get("rocket", {}))]
    for fp, block in config.get("feature_points", {}).items():
        description = block.get("description", "") if isinstance(block, dict) else ""
        title = f"Feature point {fp}" + (f": {description}" if description else "")
        blocks.append(_block(title, {k: v for k, v in block.items() if k != "description"}))
    blocks.append(_block("Initial state", config.get("initial_state", {})))
    if "divergence_bound" in config:
        blocks.append(_block("Divergence", {"divergence_bound": config["divergence_bound"]}))
    return blocks
