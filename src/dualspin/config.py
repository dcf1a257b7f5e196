"""Reading, validating and slicing the YAML configuration.

A run's configuration is checked before any job starts:

0. :func:`load_config` reads the YAML file strictly: a key given twice in one
   mapping, at any depth, is an error naming the key path, both lines and the file
   (:mod:`dualspin.strict_yaml`);
1. the JSON schema (``workflow/schemas/config.schema.yaml``): types, known keys,
   signs of strictly positive quantities, allowed option values;
2. :func:`validate`: every number finite, every unit the one the key expects,
   every case's feature point defined, every feature point's parameter set and every
   case's (with its ``fixed`` overrides, each wind, both ends of its sweep) accepted by
   :class:`~dualspin.model.RocketParameters`, and the initial state inside the model's
   range: eq. 17 divides by cos δ1 and cos δ2, so |δ1|, |δ2| < 90°, and the total
   angle of attack arccos(cos δ1 cos δ2) must be below ``divergence_bound``;
3. the cost of every case estimated from the configuration (:mod:`dualspin.cost`)
   against the ``budget`` block (defaults in the schema): trajectory-seconds, wall
   time and peak memory per job, wall time of the whole configuration.

Errors are :class:`ConfigError` with a message naming the key path, the value and
the allowed range.  A *slice* (:func:`case_slice`) is the self-contained part of the
configuration one job needs; its SHA-256 goes into the job's NetCDF attributes.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .model import FIELD_SPECS, ParameterError, RocketParameters
from .strict_yaml import DuplicateKeyError, read_yaml

__all__ = ["ConfigError", "load_config", "validate", "parameters_for", "initial_state",
           "divergence_bound", "case_slice", "slice_sha256", "STUDIES", "default_schema_path",
           "overrides", "setting", "lateral_wind", "UNSWEEPABLE"]

#: Files read here, part of the source digest of every module that imports this one.
__data_files__ = ("data/config.schema.yaml",)

STUDIES = ("phase_trajectories", "equilibrium_branch", "eigenvalues", "calibration",
           "projection_sequence", "threshold", "hopf", "critical_trajectory")
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
INITIAL_STATE_UNITS = {"delta1": "angle", "delta2": "angle", "omega_eta": "rad s-1",
                       "omega_zeta": "rad s-1"}
#: Coefficients that belong to one flight condition (not to the airframe).
FEATURE_POINT_KEYS = ("speed", "spin_rate", "cd", "cl_alpha", "density", "cm_alpha", "cm_q",
                      "cm_magnus")
#: Fields the configuration derives others from (damping_length from length, S from
#: diameter): sweeping them alone would leave the derived ones behind.
UNSWEEPABLE = ("length", "diameter")
SETTING_UNITS = {"duration": "s", "sample_interval": "s", "max": "m s-1", "step": "m s-1",
                 "transient": "s", "settle_tolerance": "deg", "end_time": "s", "max_end_time": "s",
                 "portrait_density": "kg m-3", "protocol_duration": "s", "protocol_transient": "s",
                 "protocol_sample_interval": "s",
                 "long_duration": "s"}
#: Units of the ``budget`` keys (see :mod:`dualspin.cost`).
BUDGET_UNITS = {"max_job_time": "s", "max_total_time": "s", "max_job_memory": "GiB"}


class ConfigError(ValueError):
    """The configuration is invalid; the message names the key, value and allowed range."""


def default_schema_path() -> Path:
    """The configuration schema shipped with the package (``dualspin/data/config.schema.yaml``;
    ``workflow/schemas/config.schema.yaml`` of a checkout links to it)."""
    return Path(__file__).resolve().parent / "data" / "config.schema.yaml"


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


def _schema_errors(config: dict, schema_path: Path) -> list[str]:
    import jsonschema

    schema = read_yaml(schema_path)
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


def _unit_errors(config: dict) -> list[str]:
    errors = []

    def expect(path: tuple, entry: dict, unit: str):
        if entry.get("unit") != unit:
            errors.append(f"config key '{_key(path + ('unit',))}' = {entry.get('unit')!r}: "
                          f"must be {unit!r}")

    for name, entry in config.get("rocket", {}).items():
        expect(("rocket", name), entry, FIELD_SPECS[name].unit)
    for fp, block in config.get("feature_points", {}).items():
        for name, entry in block.items():
            if name != "description":
                expect(("feature_points", fp, name), entry, FIELD_SPECS[name].unit)
    for name, entry in config.get("initial_state", {}).items():
        want = INITIAL_STATE_UNITS[name]
        if want == "angle":
            if entry.get("unit") not in ANGLE_UNITS:
                errors.append(f"config key 'initial_state.{name}.unit' = {entry.get('unit')!r}: "
                              f"must be one of {sorted(ANGLE_UNITS)}")
        else:
            expect(("initial_state", name), entry, want)
    for key, entry in config.get("budget", {}).items():
        expect(("budget", key), entry, BUDGET_UNITS[key])
    if config.get("divergence_bound", {}).get("unit") != "deg":
        errors.append(f"config key 'divergence_bound.unit' = "
                      f"{config.get('divergence_bound', {}).get('unit')!r}: must be 'deg'")
    for study, block in config.get("studies", {}).items():
        for key, entry in block.items():
            if key in SETTING_UNITS:
                expect(("studies", study, key), entry, SETTING_UNITS[key])
        if study == "hopf" and "branch" in block:
            expect(("studies", study, "branch"), block["branch"], FIELD_SPECS["density"].unit)
        for case, spec in block.get("cases", {}).items():
            path = ("studies", study, "cases", case)
            for key, entry in spec.items():
                if key in SETTING_UNITS and isinstance(entry, dict):
                    expect(path + (key,), entry, SETTING_UNITS[key])
            parts = [(path, spec)] + [(path + ("variants", i), v)
                                      for i, v in enumerate(spec.get("variants", []))]
            for where, part in parts:
                for name, entry in part.get("fixed", {}).items():
                    expect(where + ("fixed", name), entry, FIELD_SPECS[name].unit)
                if "sweep" in part:
                    expect(where + ("sweep",), part["sweep"], FIELD_SPECS[part["sweep"]["parameter"]].unit)
    return errors


def _reference_errors(config: dict) -> list[str]:
    errors = []
    fps = sorted(config.get("feature_points", {}))
    for study, block in config.get("studies", {}).items():
        for case, spec in block.get("cases", {}).items():
            refs = [("feature_point", spec.get("feature_point"))]
            refs += [(f"checks.{i}.feature_point", c.get("feature_point"))
                     for i, c in enumerate(spec.get("checks", []))]
            if "compare" in spec:
                refs.append(("compare.feature_point", spec["compare"]["feature_point"]))
            for key, fp in refs:
                if fp is not None and fp not in fps:
                    errors.append(f"config key 'studies.{study}.cases.{case}.{key}' = {fp!r}: "
                                  f"must be one of the feature points {fps}")
            for i, chk in enumerate(spec.get("checks", [])):
                if chk["free"] in FEATURE_POINT_KEYS and "feature_point" not in chk:
                    errors.append(f"config key 'studies.{study}.cases.{case}.checks.{i}' = "
                                  f"{chk!r}: freeing {chk['free']!r} needs a feature_point "
                                  f"(one of {fps})")
            if study == "calibration":
                known = _table3_claims()
                for i, cid in enumerate(spec.get("exclude", [])):
                    if cid not in known:
                        errors.append(f"config key 'studies.{study}.cases.{case}.exclude.{i}' = "
                                      f"{cid!r}: must be a Table 3 claim id of the paper file "
                                      f"(e.g. {sorted(known)[0]!r})")
            if study == "equilibrium_branch" and "step" in spec and "max" in spec:
                if spec["step"]["value"] > spec["max"]["value"]:
                    errors.append(f"config key 'studies.{study}.cases.{case}.step.value' = "
                                  f"{spec['step']['value']!r}: must be <= max ({spec['max']['value']})")
    errors += _range_errors(config)
    sample = config.get("studies", {}).get("phase_trajectories")
    if sample and sample["sample_interval"]["value"] > sample["duration"]["value"]:
        errors.append(f"config key 'studies.phase_trajectories.sample_interval.value' = "
                      f"{sample['sample_interval']['value']!r}: must be <= duration "
                      f"({sample['duration']['value']} s)")
    return errors


def _table3_claims() -> set[str]:
    """Claim ids of the numeric Table 3 entries (``eig.<fp>.<case>.<mode>.<re|im>``)."""
    from .paper import paper_claims

    return {c for c in paper_claims().index if c.startswith("eig.") and c.endswith((".re", ".im"))}


def _range_errors(config: dict) -> list[str]:
    """Orderings between settings: sweep ends, brackets, windows."""
    errors = []
    studies = config.get("studies", {})

    def need(ok: bool, key: str, value, rule: str):
        if not ok:
            errors.append(f"config key '{key}' = {value!r}: must be {rule}")

    def sweep_errors(key: str, part: dict, ends: tuple[str, str]):
        sw, name = part["sweep"], part["sweep"]["parameter"]
        need(name not in UNSWEEPABLE, f"{key}.sweep.parameter", name,
             f"a field other than {list(UNSWEEPABLE)} (others derive from them)")
        need(name not in part.get("fixed", {}), f"{key}.fixed.{name}", part.get("fixed", {}).get(name),
             "absent: the parameter is swept")
        if FIELD_SPECS.get(name) and FIELD_SPECS[name].rule == "positive":
            need(sw[ends[0]] > 0, f"{key}.sweep.{ends[0]}", sw[ends[0]],
                 f"> 0 ({name} must be positive)")

    seq = studies.get("projection_sequence")
    if seq:
        for case, spec in seq["cases"].items():
            key = f"studies.projection_sequence.cases.{case}"
            sweep_errors(key, spec, ("start", "stop"))
            sw = spec["sweep"]
            need(sw["stop"] > sw["start"], f"{key}.sweep.stop", sw["stop"],
                 f"> sweep.start ({sw['start']})")
            need(sw["step"] <= sw["stop"] - sw["start"], f"{key}.sweep.step", sw["step"],
                 f"<= stop - start ({sw['stop'] - sw['start']:g})")
            need(sw["refine"] <= sw["step"], f"{key}.sweep.refine", sw["refine"],
                 f"<= sweep.step ({sw['step']})")
            dur, tr = setting(seq, spec, "duration"), setting(seq, spec, "transient")
            need(tr < dur, f"{key}.transient", tr, f"< duration ({dur} s)")
            dt = setting(seq, spec, "sample_interval")
            need(dt <= dur - tr, f"{key}.sample_interval", dt,
                 f"<= duration - transient ({dur - tr:g} s)")
    thr = studies.get("threshold")
    if thr:
        need(thr["end_time"]["value"] <= thr["max_end_time"]["value"],
             "studies.threshold.end_time.value", thr["end_time"]["value"],
             f"<= max_end_time ({thr['max_end_time']['value']} s)")
        for case, spec in thr["cases"].items():
            if "order_claim" in spec:
                lateral = [lateral_wind(v) for v in spec["variants"]]
                need(lateral.count(True) == 1 and lateral.count(False) == 1,
                     f"studies.threshold.cases.{case}.order_claim", spec["order_claim"],
                     "given only for a case with one lateral-wind (w_z2) and one other variant")
            for i, var in enumerate(spec["variants"]):
                sweep_errors(f"studies.threshold.cases.{case}.variants.{i}", var, ("lower", "upper"))
                sw, key = var["sweep"], f"studies.threshold.cases.{case}.variants.{i}.sweep"
                need(sw["upper"] > sw["lower"], f"{key}.upper", sw["upper"],
                     f"> lower ({sw['lower']})")
                need(sw["tolerance"] < sw["upper"] - sw["lower"], f"{key}.tolerance",
                     sw["tolerance"], f"< upper - lower ({sw['upper'] - sw['lower']:g})")
    hopf = studies.get("hopf")
    if hopf:
        br = hopf["branch"]
        need(br["start"] != br["stop"], "studies.hopf.branch.stop", br["stop"],
             f"different from start ({br['start']})")
        need(br["step"] <= abs(br["stop"] - br["start"]), "studies.hopf.branch.step", br["step"],
             f"<= |stop - start| ({abs(br['stop'] - br['start']):g})")
        window = hopf["protocol_duration"]["value"] - hopf["protocol_transient"]["value"]
        need(window > 0, "studies.hopf.protocol_transient.value", hopf["protocol_transient"]["value"],
             f"< protocol_duration ({hopf['protocol_duration']['value']} s)")
        need(hopf["protocol_sample_interval"]["value"] <= window,
             "studies.hopf.protocol_sample_interval.value", hopf["protocol_sample_interval"]["value"],
             f"<= protocol_duration - protocol_transient ({window:g} s)")
        need(hopf["long_duration"]["value"] >= hopf["protocol_duration"]["value"],
             "studies.hopf.long_duration.value", hopf["long_duration"]["value"],
             f">= protocol_duration ({hopf['protocol_duration']['value']} s): the window is "
             "the start of the long run")
        for case, spec in hopf["cases"].items():
            need("density" not in spec.get("fixed", {}), f"studies.hopf.cases.{case}.fixed.density",
                 spec.get("fixed", {}).get("density"), "absent: the branch sweeps the density")
    crit = studies.get("critical_trajectory")
    if crit:
        for case, spec in crit["cases"].items():
            need(spec["sample_interval"]["value"] <= spec["duration"]["value"],
                 f"studies.critical_trajectory.cases.{case}.sample_interval.value",
                 spec["sample_interval"]["value"], f"<= duration ({spec['duration']['value']} s)")
    errors += _duplicate_claims(studies)
    return errors


def lateral_wind(variant: dict) -> bool:
    """Whether a threshold variant's wind is lateral (w_z2), swept or fixed."""
    fixed = variant.get("fixed", {})
    return variant["sweep"]["parameter"] == "wz2" or fixed.get("wz2", {}).get("value", 0.0) != 0.0


def _duplicate_claims(studies: dict) -> list[str]:
    """Claim ids that more than one case would compute."""
    seen: dict[str, str] = {}
    errors = []
    for study, block in studies.items():
        for case, spec in block.get("cases", {}).items():
            ids = list(spec.get("claims", {}).values()) + [v["claim"] for v in spec.get("variants", [])]
            ids += [spec["order_claim"]] if "order_claim" in spec else []
            for cid in ids:
                where = f"studies.{study}.cases.{case}"
                if cid in seen:
                    errors.append(f"config key '{where}' claim {cid!r}: already computed by "
                                  f"'{seen[cid]}'; claim ids must be unique")
                seen.setdefault(cid, where)
    return errors


def setting(block: dict, spec: dict, key: str) -> float:
    """A study setting's value, the case's own if it overrides the study's."""
    return float(spec[key]["value"] if key in spec else block[key]["value"])


def overrides(fixed: dict | None) -> dict[str, float]:
    """Parameter overrides ``{field: value}`` from a case's ``fixed`` block (units checked)."""
    return {name: float(entry["value"]) for name, entry in (fixed or {}).items()}


def validate(config: dict, schema_path: str | Path | None = None) -> dict:
    """Check ``config`` completely; return it unchanged or raise :class:`ConfigError`.

    All problems found are reported together, one per line.
    """
    if not isinstance(config, dict):
        raise ConfigError(f"configuration must be a mapping, got {type(config).__name__}")
    errors = [f"config key '{_key(path)}' = {value!r}: must be a finite number"
              for path, value in _walk_numbers(config) if not math.isfinite(value)]
    errors += _schema_errors(config, schema_path or default_schema_path())
    if not errors:
        errors += _unit_errors(config) + _reference_errors(config)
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

    def end(key: str, name: str, value, base: dict = fixed):
        return (key, value, {**base, name: float(value)})

    if study == "phase_trajectories":
        return [(f"{where}.winds.{i}", w, {**fixed, **{k: float(v) for k, v in w.items()}})
                for i, w in enumerate(spec["winds"])]
    if study == "eigenvalues":
        return [(where, None, {**fixed, "wy2": float(spec["wy2"]), "wz2": float(spec["wz2"])})]
    if study == "equilibrium_branch":
        return [end(f"{where}.max.value", spec["component"], spec["max"]["value"])]
    if study == "projection_sequence":
        sw = spec["sweep"]
        return [end(f"{where}.sweep.{e}", sw["parameter"], sw[e]) for e in ("start", "stop")]
    if study == "threshold":
        return [end(f"{where}.variants.{i}.sweep.{e}", var["sweep"]["parameter"],
                    var["sweep"][e], overrides(var.get("fixed")))
                for i, var in enumerate(spec["variants"]) for e in ("lower", "upper")]
    if study == "hopf":
        return [end(f"studies.hopf.branch.{e}", "density", block["branch"][e])
                for e in ("start", "stop")]
    return [(f"{where}.fixed", None, fixed)]


def _case_parameter_errors(config: dict) -> list[str]:
    """Every parameter set a case runs accepted by :class:`RocketParameters`.

    The model's constraints are each monotone in one field (positive fields, the
    air-relative axial speed v − w_x2 > 0), so the ends of a sweep stand for all of it.
    """
    errors = []
    for study, block in config["studies"].items():
        for case, spec in block.get("cases", {}).items():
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


# -- building model inputs -------------------------------------------------------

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


def initial_state(config: dict) -> np.ndarray:
    """Initial state ``(δ1, δ2, ωη, ωζ)`` [rad, rad, rad/s, rad/s]."""
    s = config["initial_state"]
    out = []
    for name in ("delta1", "delta2", "omega_eta", "omega_zeta"):
        factor = ANGLE_UNITS.get(s[name]["unit"], 1.0)
        out.append(s[name]["value"] * factor)
    return np.array(out)


def divergence_bound(config: dict) -> float:
    """Bound on the total angle of attack beyond which motion is divergent [rad]."""
    return math.radians(config["divergence_bound"]["value"])


def case_slice(config: dict, study: str, case: str) -> dict:
    """The self-contained configuration of one job: everything ``study``/``case`` reads.

    It keeps the shared blocks, only the feature points the case refers to, the study's
    settings and only this case.
    """
    if study not in config.get("studies", {}):
        raise ConfigError(f"study {study!r}: not in the configuration (have "
                          f"{sorted(config.get('studies', {}))})")
    block = config["studies"][study]
    if case not in block["cases"]:
        raise ConfigError(f"case {case!r} of study {study!r}: not in the configuration "
                          f"(have {sorted(block['cases'])})")
    spec = block["cases"][case]
    fps = {spec["feature_point"]} if "feature_point" in spec else set(config["feature_points"])
    if "compare" in spec:
        fps.add(spec["compare"]["feature_point"])
    if study == "calibration":
        fps = set(config["feature_points"])
    out = {k: copy.deepcopy(config[k]) for k in ("rocket", "options", "initial_state",
                                                  "divergence_bound")}
    out["feature_points"] = {fp: copy.deepcopy(config["feature_points"][fp]) for fp in sorted(fps)}
    settings = {k: copy.deepcopy(v) for k, v in block.items() if k != "cases"}
    out["study"] = {"name": study, "case": case, "settings": settings,
                    "spec": copy.deepcopy(spec)}
    return out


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
        return {k: numeric_slice(v) for k, v in slice_.items()
                if k not in ("provenance", "source", "description")}
    if isinstance(slice_, list):
        return [numeric_slice(v) for v in slice_]
    return slice_
