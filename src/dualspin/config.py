"""Reading and validating the YAML configuration.

A run's configuration is checked before any job starts:

0. :func:`load_config` reads the YAML file strictly: a key given twice in one
   mapping, at any depth, is an error naming the key path, both lines and the file
   (:mod:`dualspin.strict_yaml`);
1. the JSON schema (``workflow/schemas/config.schema.yaml``): types, known keys,
   signs of strictly positive quantities, allowed option values;
2. :func:`validate`: every number finite, every unit the one the key expects, the
   settings consistent (:mod:`dualspin.config_consistency`: every feature point a case
   names defined, sweep ends, brackets and windows ordered, each claim id computed by
   one case), every feature point's parameter set and every case's (with its
   ``fixed`` overrides, each wind, both ends of its sweep) accepted by
   :class:`~dualspin.model.RocketParameters`, and the initial state inside the model's
   range: eq. 17 divides by cos δ1 and cos δ2, so |δ1|, |δ2| < 90°, and the total
   angle of attack arccos(cos δ1 cos δ2) must be below ``divergence_bound``;
3. the cost of every case estimated from the configuration (:mod:`dualspin.cost`)
   against the ``budget`` block (defaults in the schema): trajectory-seconds, wall
   time and peak memory per job, wall time of the whole configuration.

Input: a YAML file (or a mapping) of entries ``{value, unit, ...}``; output: the same
mapping, unchanged, once every check passes.  Errors are :class:`ConfigError` (defined
in :mod:`dualspin.case_inputs`, whose builders raise it too) with a message naming the
file or key path, the value and the allowed range, all problems found together, one
per line.  The parameter sets, initial state and slices a job runs with
are built from the validated mapping by :mod:`dualspin.case_inputs`.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from .case_inputs import (ANGLE_UNITS, ConfigError, initial_state, model_name, overrides,
                          parameters_for)
from .config_consistency import consistency_errors
from .config_models import model_errors, model_parameter_errors, parameter_unit_errors
from .model import FIELD_SPECS, ParameterError
from .model.catalog import DEFAULT_MODEL, model_catalog
from .strict_yaml import DuplicateKeyError, read_yaml
from .studies.catalog import study_catalog

__all__ = ["ConfigError", "load_config", "load_config_or_overlay", "validate",
           "default_schema_path", "study_schema", "BUDGET_UNITS"]

#: Files read here, part of the source digest of every module that imports this one.
__data_files__ = ("data/config.schema.yaml",)

#: Settings of a case whose unit depends on the case's model: checked by
#: :mod:`dualspin.config_models` (the component's unit, the branch parameter's).
MODEL_UNIT_KEYS = ("settle_tolerance", "portrait_value", "branch")
INITIAL_STATE_UNITS = {"delta1": "angle", "delta2": "angle", "omega_eta": "rad s-1",
                       "omega_zeta": "rad s-1"}
#: Units of the ``budget`` keys (see :mod:`dualspin.cost`).
BUDGET_UNITS = {"max_job_time": "s", "max_total_time": "s", "max_job_memory": "GiB"}


def default_schema_path() -> Path:
    """The configuration schema shipped with the package (``dualspin/data/config.schema.yaml``;
    ``workflow/schemas/config.schema.yaml`` of a checkout links to it)."""
    return Path(__file__).resolve().parent / "data" / "config.schema.yaml"


def study_schema(schema: dict) -> dict:
    """``schema`` (the configuration schema as read) with the block of every study the
    study catalog holds in ``properties.studies.properties``: the schema each study module
    declares (:mod:`dualspin.studies.catalog`), where the file gives none of its own."""
    out = copy.deepcopy(schema)
    studies = out.setdefault("properties", {}).setdefault("studies", {})
    blocks = studies.setdefault("properties", {})
    for name, declared in study_catalog().items():
        blocks.setdefault(name, copy.deepcopy(_plain(declared.block_schema())))
    return out


def _plain(node):
    """A declaration's read-only mappings as plain dicts and lists (for jsonschema)."""
    if isinstance(node, dict | MappingProxyType):
        return {k: _plain(v) for k, v in node.items()}
    if isinstance(node, list | tuple):
        return [_plain(v) for v in node]
    return node


def _key(path) -> str:
    return ".".join(str(p) for p in path) or "<root>"


def _schema_message(err) -> str:
    key = _key(err.absolute_path)
    v, val = err.validator, err.validator_value
    inst = err.instance
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(inst) - set(allowed)) if isinstance(inst, dict) else []
        return (f"config key '{key}': unknown key(s) {extra}; allowed keys: {allowed}")
    if v == "required":
        return f"config key '{key}': {err.message}"
    if v in ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum"):
        op = {"exclusiveMinimum": ">", "minimum": ">=", "maximum": "<=",
              "exclusiveMaximum": "<"}[v]
        return f"config key '{key}' = {inst!r}: must be {op} {val}"
    if v == "type":
        return f"config key '{key}' = {inst!r}: must be of type {val}"
    if v == "enum":
        return f"config key '{key}' = {inst!r}: must be one of {val}"
    return f"config key '{key}' = {inst!r}: {err.message}"


def _leaves(err):
    """The innermost errors under ``err``: allOf/anyOf wrap the useful ones."""
    if not err.context:
        yield err
    for sub in err.context:
        yield from _leaves(sub)


def _schema_errors(config: dict, schema: dict) -> list[str]:
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema)
    errors = []
    for err in sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.absolute_path))):
        errors += [_schema_message(leaf) for leaf in _leaves(err)]
    return errors


def _walk_numbers(node: Any, path: tuple = ()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk_numbers(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk_numbers(v, path + (i,))
    elif isinstance(node, float | int) and not isinstance(node, bool):
        yield path, node


def _unit_error(path: tuple, entry: dict, unit: str) -> list[str]:
    """The message for an entry at ``path`` whose ``unit`` is not ``unit``, or none."""
    if entry.get("unit") == unit:
        return []
    return [f"config key '{_key(path + ('unit',))}' = {entry.get('unit')!r}: must be {unit!r}"]


def _unit_errors(config: dict) -> list[str]:
    """Every entry in the unit its key expects: the model's fields in
    :data:`~dualspin.model.FIELD_SPECS` units, the settings in the units their study
    declares."""
    errors = []
    for name, entry in config.get("rocket", {}).items():
        errors += _unit_error(("rocket", name), entry, FIELD_SPECS[name].unit)
    for fp, block in config.get("feature_points", {}).items():
        for name, entry in block.items():
            if name != "description":
                errors += _unit_error(("feature_points", fp, name), entry, FIELD_SPECS[name].unit)
    for name, entry in config.get("initial_state", {}).items():
        errors += _initial_state_unit_errors(name, entry)
    for key, entry in config.get("budget", {}).items():
        errors += _unit_error(("budget", key), entry, BUDGET_UNITS[key])
    if config.get("divergence_bound", {}).get("unit") != "deg":
        errors.append(f"config key 'divergence_bound.unit' = "
                      f"{config.get('divergence_bound', {}).get('unit')!r}: must be 'deg'")
    for study, block in config.get("studies", {}).items():
        errors += _study_unit_errors(study, block)
    return errors


def _initial_state_unit_errors(name: str, entry: dict) -> list[str]:
    """An initial-state angle in one of :data:`ANGLE_UNITS`, a rate in rad s-1."""
    want = INITIAL_STATE_UNITS[name]
    if want != "angle":
        return _unit_error(("initial_state", name), entry, want)
    if entry.get("unit") in ANGLE_UNITS:
        return []
    return [f"config key 'initial_state.{name}.unit' = {entry.get('unit')!r}: "
            f"must be one of {sorted(ANGLE_UNITS)}"]


def _study_unit_errors(study: str, block: dict) -> list[str]:
    """A study's settings (a Hopf branch among them) and its cases' settings, ``fixed`` values and
    sweeps (their variants' too) in their units; the units of the settings are those the
    study declares (:mod:`dualspin.studies.catalog`), of the parameters those their
    case's model declares (the settings of :data:`MODEL_UNIT_KEYS`:
    :mod:`dualspin.config_models`)."""
    declared = study_catalog().get(study)
    units = declared.setting_units if declared is not None else {}
    catalog = model_catalog()
    errors = []
    for key, entry in block.items():
        if key in units:
            errors += _unit_error(("studies", study, key), entry, units[key])
    for case, spec in block.get("cases", {}).items():
        path = ("studies", study, "cases", case)
        for key, entry in spec.items():
            if key in units and key not in MODEL_UNIT_KEYS and isinstance(entry, dict):
                errors += _unit_error(path + (key,), entry, units[key])
        model = catalog[model_name(spec)]        # known: dualspin.config_models checked it
        parts = [(path, spec)] + [(path + ("variants", i), v)
                                  for i, v in enumerate(spec.get("variants", []))]
        for where, part in parts:
            errors += parameter_unit_errors(_key(where), part, model)
    return errors


def validate(config: dict, schema_path: str | Path | None = None) -> dict:
    """Check ``config`` completely; return it unchanged or raise :class:`ConfigError`.

    All problems found are reported together, one per line.
    """
    if not isinstance(config, dict):
        raise ConfigError(f"configuration must be a mapping, got {type(config).__name__}")
    errors = [f"config key '{_key(path)}' = {value!r}: must be a finite number"
              for path, value in _walk_numbers(config) if not math.isfinite(value)]
    schema = study_schema(read_yaml(schema_path or default_schema_path()))
    errors += _schema_errors(config, schema)
    if not errors:
        errors += model_errors(config, schema)
    if not errors:
        errors += _unit_errors(config) + consistency_errors(config)
    if not errors:
        for fp in config["feature_points"]:
            try:
                parameters_for(config, fp)
            except ParameterError as exc:
                errors.append(f"feature point '{fp}': {exc}")
    if not errors:
        errors += _initial_state_errors(config) + _case_parameter_errors(config)
    if not errors:
        errors += _budget_errors(config, schema_path)
    if errors:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(dict.fromkeys(errors)))
    return config


def _budget_errors(config: dict, schema_path) -> list[str]:
    """Cases whose estimated cost is over the configuration's budget (:mod:`dualspin.cost`).

    The estimator is imported by name when called, on purpose outside the static import
    closure of this module (:mod:`dualspin.sources`): it decides whether a run starts,
    never what a job computes, so a change to it must not make finished jobs rerun.
    """
    import importlib

    cost = importlib.import_module(f"{__package__}.cost")
    return cost.budget_errors(config, schema_path)


def _initial_state_errors(config: dict) -> list[str]:
    """The initial state inside the model's range: |δ1|, |δ2| < 90° (eq. 17 divides by
    cos δ1 and cos δ2) and the total angle of attack below ``divergence_bound``."""
    errors = []
    state = config["initial_state"]
    x0 = initial_state(config)
    for k, name in enumerate(("delta1", "delta2")):
        unit = state[name]["unit"]
        if not abs(x0[k]) < math.pi / 2:
            limit = 90.0 if unit == "deg" else math.pi / 2
            errors.append(f"config key 'initial_state.{name}.value' = {state[name]['value']!r} "
                          f"{unit}: must be in (-{limit:.6g}, {limit:.6g}) {unit}; the model "
                          f"(eq. 17) divides by cos {name}, which vanishes at +-90 deg")
    if errors:
        return errors
    total = math.degrees(math.acos(math.cos(x0[0]) * math.cos(x0[1])))
    bound = config["divergence_bound"]["value"]
    if not total < bound:
        errors.append(f"config key 'initial_state' = (delta1 {state['delta1']['value']!r} "
                      f"{state['delta1']['unit']}, delta2 {state['delta2']['value']!r} "
                      f"{state['delta2']['unit']}): the total angle of attack "
                      f"arccos(cos delta1 cos delta2) = {total:.6g} deg must be < "
                      f"divergence_bound ({bound:g} deg), or every trajectory diverges at t = 0")
    return errors


def _case_parts(study: str, block: dict, case: str, spec: dict) -> list[tuple[str, Any, dict]]:
    """``(key, value, overrides)`` of every parameter set a case runs: its ``fixed`` block
    with each wind, each variant, and each end of its sweep or branch (``key`` and
    ``value`` name the setting that adds to the overrides, if one does)."""
    fixed = overrides(spec.get("fixed"))
    where = f"studies.{study}.cases.{case}"
    if study == "phase_trajectories":
        return [(f"{where}.winds.{i}", w, {**fixed, **{k: float(v) for k, v in w.items()}})
                for i, w in enumerate(spec["winds"])]
    if study == "eigenvalues":
        return [(where, None, {**fixed, "wy2": float(spec["wy2"]), "wz2": float(spec["wz2"])})]
    if study == "equilibrium_branch":
        return [_swept_end(f"{where}.max.value", spec["component"], spec["max"]["value"], fixed)]
    if study == "projection_sequence":
        sw = spec["sweep"]
        return [_swept_end(f"{where}.sweep.{e}", sw["parameter"], sw[e], fixed)
                for e in ("start", "stop")]
    if study == "threshold":
        return [_swept_end(f"{where}.variants.{i}.sweep.{e}", var["sweep"]["parameter"],
                           var["sweep"][e], overrides(var.get("fixed")))
                for i, var in enumerate(spec["variants"]) for e in ("lower", "upper")]
    if study == "hopf":
        own = "branch" in spec
        br = spec["branch"] if own else block["branch"]
        where = f"{where}.branch" if own else "studies.hopf.branch"
        return [_swept_end(f"{where}.{e}", br.get("parameter", "density"), br[e], fixed)
                for e in ("start", "stop")]
    return [(f"{where}.fixed", None, fixed)]


def _swept_end(key: str, name: str, value, base: dict) -> tuple[str, Any, dict]:
    """The part of one end ``value`` of a sweep of field ``name`` over the overrides ``base``."""
    return (key, value, {**base, name: float(value)})


def _case_parameter_errors(config: dict) -> list[str]:
    """Every parameter set a case runs accepted by :class:`RocketParameters`.

    The model's constraints are each monotone in one field (positive fields, the
    air-relative axial speed v − w_x2 > 0), so the ends of a sweep stand for all of it.
    """
    errors = []
    for study, block in config["studies"].items():
        for case, spec in block.get("cases", {}).items():
            name = model_name(spec)
            if name != DEFAULT_MODEL:
                errors += model_parameter_errors(
                    config, [(f"{key} (case '{case}')", value, name, fields)
                             for key, value, fields in _case_parts(study, block, case, spec)])
                continue
            if "feature_point" not in spec:
                continue
            for key, value, fields in _case_parts(study, block, case, spec):
                shown = f" = {value!r}" if value is not None else ""
                try:
                    p = parameters_for(config, spec["feature_point"], **fields)
                except ParameterError as exc:
                    errors.append(f"config key '{key}'{shown} (case '{case}'): {exc}")
                    continue
                if study == "critical_trajectory" and not (p.cm_alpha < 0 < p.cm_alpha3):
                    errors.append(f"config key '{key}.cm_alpha3' = {p.cm_alpha3!r}: must be > 0 "
                                  f"with cm_alpha < 0 (have {p.cm_alpha!r}) for delta_c = "
                                  f"sqrt(-cm_alpha/cm_alpha3) to exist")
    return errors


def load_config(path: str | Path, schema_path: str | Path | None = None) -> dict:
    """Read a YAML configuration file and :func:`validate` it.

    The file is read by :func:`dualspin.strict_yaml.read_yaml`: a key given twice in one
    mapping is refused with the key path, the lines of both and the file.
    """
    try:
        config = read_yaml(path)
    except DuplicateKeyError as exc:
        raise ConfigError(f"invalid configuration:\n  {exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    return validate(config, schema_path)


def load_config_or_overlay(path: str | Path, schema_path: str | Path | None = None) -> dict:
    """A configuration file: validated alone (:func:`load_config`) when it holds every
    required top-level block; otherwise an *overlay*, such as ``config/full.yaml``, read
    strictly (a key given twice is refused) and left to the validation of the
    configuration it is merged into."""
    try:
        raw = read_yaml(path)
    except DuplicateKeyError as exc:
        raise ConfigError(f"invalid configuration:\n  {exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: must be a mapping of configuration blocks, got "
                          f"{type(raw).__name__}")
    required = read_yaml(schema_path or default_schema_path()).get("required", [])
    if all(key in raw for key in required):
        return validate(raw, schema_path)
    return raw
