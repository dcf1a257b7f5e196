"""Checks of the model each case runs, against what the model declares.

A case runs the model its ``model`` key names (``rocket4``, the rocket, by default;
:mod:`dualspin.model.catalog`).  The studies whose schema lets a case name a model
(``hopf``, ``projection_sequence``) read every model-dependent name through it, so the
schema leaves those names free and they are checked here, with messages that name the
key, the value and what is allowed:

* the model is in the catalog; a case of the rocket names its ``feature_point``, a case
  of another model names none and reads ``models.<name>``;
* ``models.<name>`` gives exactly the model's parameters and states, each in its
  declared unit (an angle, stored in ``rad``, configured in ``deg`` or ``rad``), a
  divergence bound in the unit of the model's divergence function (``deg`` for an
  angle), and a parameter set the model accepts;
* a case's ``component`` is a state with a Poincaré section, its branch names a
  parameter of its model, in its unit (:func:`parameter_unit_errors` does the same for
  its ``fixed`` values and sweep, called by :func:`dualspin.config.validate`); its
  ``settle_tolerance`` is in the configured unit of its component; a Hopf branch of its
  own comes with its ``portrait_value`` in the branch parameter's unit, and its ends
  are ordered as the study's are.

The declarations are read from the model modules' source; only
:func:`model_parameter_errors` builds the models, to ask them whether they accept the
parameter sets a case runs.
Input: a configuration the schema accepted; output: a list of messages (empty when
every check passes).
"""

from __future__ import annotations

from collections.abc import Mapping

from .case_inputs import ANGLE_UNITS, model_name, model_values
from .model.catalog import DEFAULT_MODEL, ModelDeclaration, model_catalog

__all__ = ["model_errors", "config_unit", "parameter_unit_errors", "model_parameter_errors"]


def config_unit(unit: str) -> tuple[str, ...]:
    """The units a configuration may give a quantity of the model unit ``unit`` in: an
    angle in ``deg`` or ``rad``, anything else in its own unit."""
    return tuple(ANGLE_UNITS) if unit == "rad" else (unit,)


def _unit(key: str, entry, allowed: tuple[str, ...]) -> list[str]:
    got = entry.get("unit") if isinstance(entry, Mapping) else None
    if got in allowed:
        return []
    want = repr(allowed[0]) if len(allowed) == 1 else f"one of {list(allowed)}"
    return [f"config key '{key}.unit' = {got!r}: must be {want}"]


def parameter_unit_errors(where: str, part: dict, decl: ModelDeclaration) -> list[str]:
    """A case's (or variant's) ``fixed`` values and sweep: parameters of model ``decl``,
    each in its declared unit."""
    named = [(f"{where}.fixed.{name}", name, entry) for name, entry in part.get("fixed", {}).items()]
    if "sweep" in part:
        named.append((f"{where}.sweep", part["sweep"]["parameter"], part["sweep"]))
    errors = []
    for key, name, entry in named:
        if name not in decl.parameters:
            shown = f"{key}.parameter" if key.endswith(".sweep") else key
            errors.append(f"config key '{shown}': {name!r} is not a parameter of model "
                          f"{decl.name!r} (one of {list(decl.parameters)})")
        else:
            errors += _unit(key, entry, (decl.parameters[name],))
    return errors


def _block_errors(name: str, block: dict, decl: ModelDeclaration) -> list[str]:
    """``models.<name>``: the model's parameters and states, in their units."""
    errors = []
    for part, declared in (("parameters", decl.parameters), ("initial_state", decl.states)):
        given = block[part]
        missing = [k for k in declared if k not in given]
        unknown = [k for k in given if k not in declared]
        if missing or unknown:
            errors.append(f"config key 'models.{name}.{part}': must give exactly "
                          f"{list(declared)} (missing {missing}, unknown {unknown})")
        for key in given:
            if key in declared:
                allowed = ((declared[key],) if part == "parameters"
                           else config_unit(declared[key]))
                errors += _unit(f"models.{name}.{part}.{key}", given[key], allowed)
    errors += _unit(f"models.{name}.divergence_bound", block["divergence_bound"],
                    ("deg",) if decl.divergence_unit == "rad" else (decl.divergence_unit,))
    return errors


def _branch_errors(where: str, spec: dict, decl: ModelDeclaration) -> list[str]:
    """A Hopf case's own branch and portrait value."""
    br = spec["branch"]
    key = f"{where}.branch"
    if br["parameter"] not in decl.parameters:
        return [f"config key '{key}.parameter' = {br['parameter']!r}: must be a parameter of "
                f"model {decl.name!r} (one of {list(decl.parameters)})"]
    unit = decl.parameters[br["parameter"]]
    errors = _unit(key, br, (unit,))
    if br["start"] == br["stop"]:
        errors.append(f"config key '{key}.stop' = {br['stop']!r}: must differ from "
                      f"branch.start ({br['start']!r})")
    elif br["step"] > abs(br["stop"] - br["start"]):
        errors.append(f"config key '{key}.step' = {br['step']!r}: must be <= |stop - start| "
                      f"= {abs(br['stop'] - br['start']):g} {unit}")
    if "portrait_value" not in spec:
        errors.append(f"config key '{where}.portrait_value': missing; a case with its own "
                      f"branch gives the value of {br['parameter']} [{unit}] of its long run")
    else:
        errors += _unit(f"{where}.portrait_value", spec["portrait_value"], (unit,))
    return errors


def _case_errors(study: str, case: str, spec: dict, config: dict,
                 catalog: dict[str, ModelDeclaration], any_model: bool) -> list[str]:
    where = f"studies.{study}.cases.{case}"
    name = model_name(spec)
    if name not in catalog:
        return [f"config key '{where}.model' = {name!r}: must be one of {list(catalog)}"]
    decl = catalog[name]
    errors = []
    if name == DEFAULT_MODEL:
        if any_model and "feature_point" not in spec:
            errors.append(f"config key '{where}.feature_point': missing; a case of the rocket "
                          f"names one of {sorted(config.get('feature_points', {}))}")
        if "portrait_value" in spec and "branch" not in spec:
            errors.append(f"config key '{where}.portrait_value': only with the case's own "
                          "branch (the study's portrait_density holds otherwise)")
    else:
        if "feature_point" in spec:
            errors.append(f"config key '{where}.feature_point' = {spec['feature_point']!r}: a "
                          f"case of model {name!r} reads models.{name}, not a feature point")
        if name not in config.get("models", {}):
            errors.append(f"config key 'models.{name}': missing; case {where} of model "
                          f"{name!r} reads its parameters, initial state and divergence bound "
                          "there")
        if study == "hopf" and "branch" not in spec:
            errors.append(f"config key '{where}.branch': missing; a case of model {name!r} "
                          "gives its own branch (the study's is in air density)")
    if not any_model:
        return errors
    if "component" in spec and spec["component"] not in decl.sections:
        errors.append(f"config key '{where}.component' = {spec['component']!r}: must be a "
                      f"state of model {name!r} with a Poincaré section (one of "
                      f"{list(decl.sections)})")
    elif "component" in spec and "settle_tolerance" in spec:
        errors += _unit(f"{where}.settle_tolerance", spec["settle_tolerance"],
                        config_unit(decl.states[spec["component"]]))
    if "branch" in spec:
        errors += _branch_errors(where, spec, decl)
    return errors


def _model_case_studies(schema: dict) -> set[str]:
    """The studies whose cases may name a model (their schema has the key ``model``)."""
    studies = schema.get("properties", {}).get("studies", {}).get("properties", {})
    return {study for study, block in studies.items()
            if "model" in block.get("properties", {}).get("cases", {})
            .get("additionalProperties", {}).get("properties", {})}


def model_errors(config: dict, schema: dict) -> list[str]:
    """Every check of the module notes on a configuration the schema accepted."""
    catalog = model_catalog()
    errors = []
    for name, block in config.get("models", {}).items():
        if name not in catalog or name == DEFAULT_MODEL:
            errors.append(f"config key 'models.{name}': must be one of "
                          f"{[m for m in catalog if m != DEFAULT_MODEL]} (the rocket is "
                          "configured by the top-level blocks)")
            continue
        errors += _block_errors(name, block, catalog[name])
    any_model = _model_case_studies(schema)
    for study, block in config.get("studies", {}).items():
        for case, spec in block.get("cases", {}).items():
            errors += _case_errors(study, case, spec, config, catalog, study in any_model)
    return errors


def model_parameter_errors(config: dict, parts) -> list[str]:
    """Every parameter set ``parts`` (``(key, value, model, overrides)``) of a model other
    than the rocket accepted by that model's ``make_parameters``."""
    from .model.catalog import load_model

    errors = []
    for key, value, name, fields in parts:
        shown = f" = {value!r}" if value is not None else ""
        try:
            load_model(name).make_parameters(model_values(config, name, **fields))
        except ValueError as exc:
            errors.append(f"config key '{key}'{shown}: {exc}")
    return errors
