"""What one case runs with: its slice of the configuration and the model inputs built from it.

The input is a configuration that :func:`dualspin.config.load_config` has validated, or
one case's *slice* of it (:func:`case_slice`), which has the same shared blocks and so
serves every function here in its place.  Each value of the configuration is an entry
``{value, unit, ...}``; the units are those :mod:`dualspin.config` checked.

Building the model inputs
-------------------------
* :func:`parameters_for`: the :class:`~dualspin.model.RocketParameters` of a feature
  point: the ``rocket`` block, the feature point's entries over it, then the overrides
  (a case's ``fixed`` block through :func:`overrides`, a wind, a swept value), each in
  the model's unit of its field (:data:`dualspin.model.FIELD_SPECS`).  The damping arm
  L follows ``options.damping_length`` unless overridden: ``length`` gives L = l,
  ``length_times_diameter`` L = l·d [m] (``docs/model.md``);
* :func:`initial_state`: ``(δ1, δ2, ωη, ωζ)`` [rad, rad, rad/s, rad/s], the angles
  converted from their configured unit (:data:`ANGLE_UNITS`: ``deg`` or ``rad``);
* :func:`divergence_bound`: the bound on the total angle of attack [rad], configured
  in degrees;
* :func:`model_name`: the model a case runs (its ``model`` key, ``rocket4`` when it
  names none).  The rocket is configured by the top-level blocks above; every other
  model by its block ``models.<name>`` (``parameters``, ``initial_state``,
  ``divergence_bound``), read by :func:`model_values`, :func:`model_initial_state`
  and :func:`model_divergence_bound` in the units its declaration gives
  (:mod:`dualspin.model.catalog`), an angle configured in ``deg`` or ``rad``;
* :func:`setting`: a study setting's value in its configured unit, a case's own
  overriding the study's; :func:`lateral_wind`: whether a threshold variant's wind is
  lateral (w_z2).

Slicing
-------
:func:`case_slice` cuts the self-contained configuration of one job, :func:`numeric_slice`
drops the texts that only document it, and :func:`slice_sha256` digests it; the job
records that digest as ``config_sha256``.

Errors
------
:class:`ConfigError` (a :class:`ValueError`) for a feature point, study or case the
configuration does not define, naming it and those it has;
:class:`~dualspin.model.ParameterError` from :class:`~dualspin.model.RocketParameters`
for a parameter set outside the model, naming the field, its value and its range.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from typing import Any

import numpy as np

from .model import RocketParameters
from .model.catalog import DEFAULT_MODEL, model_declaration
from .studies.catalog import study_catalog

__all__ = ["ConfigError", "ANGLE_UNITS", "UNSWEEPABLE", "parameters_for", "overrides",
           "initial_state", "divergence_bound", "setting", "lateral_wind", "case_slice",
           "numeric_slice", "slice_sha256", "model_name", "model_block", "model_values",
           "model_initial_state", "model_divergence_bound", "to_model_unit"]

#: Radians per unit of the angles a configuration may give [rad/unit].
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
#: Fields the configuration derives others from (damping_length from length, S from
#: diameter): sweeping them alone would leave the derived ones behind.
UNSWEEPABLE = ("length", "diameter")
#: Initial-state components in the order of the model's state vector.
STATE_KEYS = ("delta1", "delta2", "omega_eta", "omega_zeta")
#: Strings that document a value and that no study reads.
DOCUMENTING_KEYS = ("provenance", "source", "description")


class ConfigError(ValueError):
    """The configuration is invalid; the message names the key, value and allowed range."""


def parameters_for(config: dict, feature_point: str, **overrides: Any) -> RocketParameters:
    """The :class:`RocketParameters` of one feature point, with optional overrides.

    The feature point's entries override the shared ``rocket`` block; the damping
    length follows ``options.damping_length``.
    """
    if feature_point not in config["feature_points"]:
        raise ConfigError(f"feature point {feature_point!r}: must be one of "
                          f"{sorted(config['feature_points'])}")
    values: dict[str, Any] = {k: e["value"] for k, e in config["rocket"].items()}
    values.update({k: e["value"] for k, e in config["feature_points"][feature_point].items()
                   if k != "description"})
    options = config["options"]
    values.update(overrides)
    if "damping_length" not in overrides:
        ell = values["length"]
        values["damping_length"] = (ell if options["damping_length"] == "length"
                                    else ell * values["diameter"])
    return RocketParameters(**values, lift_wind=options["lift_wind"])


def overrides(fixed: dict | None) -> dict[str, float]:
    """Parameter overrides ``{field: value}`` from a case's ``fixed`` block (units checked)."""
    return {name: float(entry["value"]) for name, entry in (fixed or {}).items()}


def initial_state(config: dict) -> np.ndarray:
    """Initial state ``(δ1, δ2, ωη, ωζ)`` [rad, rad, rad/s, rad/s]."""
    s = config["initial_state"]
    out = []
    for name in STATE_KEYS:
        factor = ANGLE_UNITS.get(s[name]["unit"], 1.0)
        out.append(s[name]["value"] * factor)
    return np.array(out)


def divergence_bound(config: dict) -> float:
    """Bound on the total angle of attack beyond which motion is divergent [rad]."""
    return math.radians(config["divergence_bound"]["value"])


def model_name(spec: dict) -> str:
    """The model a case (its specification) runs: its ``model`` key, else the rocket."""
    return spec.get("model", DEFAULT_MODEL)


def model_block(config: dict, name: str) -> dict:
    """The configuration block ``models.<name>`` of a model other than the rocket."""
    blocks = config.get("models", {})
    if name not in blocks:
        raise ConfigError(f"config key 'models.{name}': missing; a case of model {name!r} "
                          f"reads its parameters there (have {sorted(blocks)})")
    return blocks[name]


def to_model_unit(value: float, unit: str, model_unit: str) -> float:
    """A configured value in the model's unit: an angle (model unit ``rad``) from its
    configured ``deg`` or ``rad``, anything else as given (its unit was checked)."""
    return float(value) * ANGLE_UNITS.get(unit, 1.0) if model_unit == "rad" else float(value)


def model_values(config: dict, name: str, **overrides: Any) -> dict[str, float]:
    """``{parameter: value}`` of model ``name`` from ``models.<name>.parameters``, with
    overrides (a case's ``fixed`` block, a swept value), in the model's units."""
    declared = model_declaration(name).parameters
    values = {k: to_model_unit(e["value"], e["unit"], declared.get(k, ""))
              for k, e in model_block(config, name)["parameters"].items()}
    values.update({k: float(v) for k, v in overrides.items()})
    return values


def model_initial_state(config: dict, name: str) -> np.ndarray:
    """The initial state of model ``name``, in its state order and units."""
    declared = model_declaration(name).states
    given = model_block(config, name)["initial_state"]
    return np.array([to_model_unit(given[k]["value"], given[k]["unit"], unit)
                     for k, unit in declared.items()])


def model_divergence_bound(config: dict, name: str) -> float:
    """The bound of model ``name``'s divergence function, in its declared unit."""
    entry = model_block(config, name)["divergence_bound"]
    return to_model_unit(entry["value"], entry["unit"],
                         model_declaration(name).divergence_unit)


def setting(block: dict, spec: dict, key: str) -> float:
    """A study setting's value, the case's own if it overrides the study's."""
    return float(spec[key]["value"] if key in spec else block[key]["value"])


def lateral_wind(variant: dict) -> bool:
    """Whether a threshold variant's wind is lateral (w_z2), swept or fixed."""
    fixed = variant.get("fixed", {})
    return variant["sweep"]["parameter"] == "wz2" or fixed.get("wz2", {}).get("value", 0.0) != 0.0


def case_slice(config: dict, study: str, case: str) -> dict:
    """The self-contained configuration of one job: everything ``study``/``case`` reads.

    It keeps the shared blocks, only the feature points the case refers to, the study's
    settings and only this case; for a case of another model than the rocket, the block
    ``models.<name>`` of its model in place of the rocket's blocks.
    """
    if study not in config.get("studies", {}):
        raise ConfigError(f"study {study!r}: not in the configuration (have "
                          f"{sorted(config.get('studies', {}))})")
    block = config["studies"][study]
    if case not in block["cases"]:
        raise ConfigError(f"case {case!r} of study {study!r}: not in the configuration "
                          f"(have {sorted(block['cases'])})")
    spec = block["cases"][case]
    name = model_name(spec)
    if name == DEFAULT_MODEL:
        out = {k: copy.deepcopy(config[k]) for k in ("rocket", "options", "initial_state",
                                                      "divergence_bound")}
        out["feature_points"] = {fp: copy.deepcopy(config["feature_points"][fp])
                                 for fp in sorted(_feature_points_read(config, study, spec))}
    else:
        out = {"models": {name: copy.deepcopy(model_block(config, name))}}
    settings = {k: copy.deepcopy(v) for k, v in block.items() if k != "cases"}
    out["study"] = {"name": study, "case": case, "settings": settings,
                    "spec": copy.deepcopy(spec)}
    return out


def _feature_points_read(config: dict, study: str, spec: dict) -> set[str]:
    """The feature points a case reads: its own and its comparison's; every one for a
    study that declares so (``"slice": "all"``, the calibration) or a case that names none."""
    declared = study_catalog().get(study)
    if declared is not None and declared.slice == "all":
        return set(config["feature_points"])
    fps = {spec["feature_point"]} if "feature_point" in spec else set(config["feature_points"])
    if "compare" in spec:
        fps.add(spec["compare"]["feature_point"])
    return fps


def slice_sha256(slice_: dict) -> str:
    """SHA-256 of a configuration slice in canonical JSON (sorted keys)."""
    text = json.dumps(slice_, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def numeric_slice(slice_: dict) -> dict:
    """``slice_`` without the strings that only document it: every ``provenance`` and
    ``source`` of a value and the ``description`` of a feature point.

    No study reads them, so this is what a job's result depends on: the workflow hands
    it to the job, hashes it to decide a rerun, and the job records its
    :func:`slice_sha256`.  An edit to a source text thus reruns no simulation.
    """
    if isinstance(slice_, dict):
        return {k: numeric_slice(v) for k, v in slice_.items() if k not in DOCUMENTING_KEYS}
    if isinstance(slice_, list):
        return [numeric_slice(v) for v in slice_]
    return slice_
