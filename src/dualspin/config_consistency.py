"""The settings of a configuration consistent with each other and with the paper file.

Checks that a schema cannot express, run by :func:`dualspin.config.validate` once the
schema and the units have passed (so every key read here is present and of its type):

* references: every ``feature_point`` a case, its calibration checks or its
  comparison names is defined; a calibration check that frees a coefficient of one
  flight condition (:data:`FEATURE_POINT_KEYS`) names its feature point; every claim
  a calibration excludes is a Table 3 claim of ``data/paper_claims.csv``;
* orderings: an equilibrium branch's step not above its maximum wind [m/s]; a
  projection sequence's sweep ``start < stop``, ``step <= stop - start``,
  ``refine <= step``, ``transient < duration`` and a sample interval inside the
  window [s]; a threshold's ``end_time <= max_end_time`` [s] and each variant's bracket
  ``lower < upper`` wider than its tolerance; the Hopf branch of non-zero length with
  its step inside it [kg/m³], the protocol window non-empty and inside the long run
  [s]; sample intervals within durations [s];
* sweeps: no swept field from which others derive
  (:data:`dualspin.case_inputs.UNSWEEPABLE`), none both swept and fixed, the start of
  a positive field's sweep above 0;
* claims: each claim id computed by one case only.

:func:`consistency_errors` returns one message per problem, each naming the key path,
the value and the allowed range (``config key '<path>' = <value>: must be <rule>``);
it raises nothing.
"""

from __future__ import annotations

from .case_inputs import UNSWEEPABLE, lateral_wind, setting
from .model import FIELD_SPECS

__all__ = ["consistency_errors", "FEATURE_POINT_KEYS"]

#: Coefficients that belong to one flight condition (not to the airframe).
FEATURE_POINT_KEYS = ("speed", "spin_rate", "cd", "cl_alpha", "density", "cm_alpha", "cm_q",
                      "cm_magnus")


def consistency_errors(config: dict) -> list[str]:
    """Every inconsistency of ``config``'s settings, in the order: references of each
    case, then each study's orderings, duplicate claims, the phase trajectories' window."""
    studies = config.get("studies", {})
    fps = sorted(config.get("feature_points", {}))
    errors = [message for study, block in studies.items()
              for case, spec in block.get("cases", {}).items()
              for message in _case_reference_errors(study, case, spec, fps)]
    errors += _sequence_errors(studies.get("projection_sequence"))
    errors += _threshold_errors(studies.get("threshold"))
    errors += _hopf_errors(studies.get("hopf"))
    errors += _critical_errors(studies.get("critical_trajectory"))
    errors += _duplicate_claims(studies)
    return errors + _phase_window_errors(studies.get("phase_trajectories"))


def _need(ok: bool, key: str, value, rule: str) -> list[str]:
    """The message of one broken rule, or none."""
    return [] if ok else [f"config key '{key}' = {value!r}: must be {rule}"]


def _case_reference_errors(study: str, case: str, spec: dict, fps: list[str]) -> list[str]:
    """The feature points, Table 3 claims and branch step one case refers to."""
    where = f"studies.{study}.cases.{case}"
    refs = [("feature_point", spec.get("feature_point"))]
    refs += [(f"checks.{i}.feature_point", c.get("feature_point"))
             for i, c in enumerate(spec.get("checks", []))]
    if "compare" in spec:
        refs.append(("compare.feature_point", spec["compare"]["feature_point"]))
    errors = [f"config key '{where}.{key}' = {fp!r}: must be one of the feature points {fps}"
              for key, fp in refs if fp is not None and fp not in fps]
    errors += [f"config key '{where}.checks.{i}' = {chk!r}: freeing {chk['free']!r} needs a "
               f"feature_point (one of {fps})"
               for i, chk in enumerate(spec.get("checks", []))
               if chk["free"] in FEATURE_POINT_KEYS and "feature_point" not in chk]
    if study == "calibration":
        errors += _excluded_claim_errors(where, spec.get("exclude", []))
    if study == "equilibrium_branch" and "step" in spec and "max" in spec:
        if spec["step"]["value"] > spec["max"]["value"]:
            errors.append(f"config key '{where}.step.value' = {spec['step']['value']!r}: "
                          f"must be <= max ({spec['max']['value']})")
    return errors


def _excluded_claim_errors(where: str, exclude: list[str]) -> list[str]:
    """Claims a calibration excludes that are no Table 3 claim of the paper file."""
    known = _table3_claims()
    return [f"config key '{where}.exclude.{i}' = {cid!r}: must be a Table 3 claim id of the "
            f"paper file (e.g. {sorted(known)[0]!r})"
            for i, cid in enumerate(exclude) if cid not in known]


def _table3_claims() -> set[str]:
    """Claim ids of the numeric Table 3 entries (``eig.<fp>.<case>.<mode>.<re|im>``)."""
    from .paper import paper_claims

    return {c for c in paper_claims().index if c.startswith("eig.") and c.endswith((".re", ".im"))}


def _sweep_errors(key: str, part: dict, first: str) -> list[str]:
    """A sweep's parameter sweepable and not also fixed, and its ``first`` end above 0
    for a positive field; ``key`` is the path of the part that holds the sweep."""
    sw, name = part["sweep"], part["sweep"]["parameter"]
    errors = _need(name not in UNSWEEPABLE, f"{key}.sweep.parameter", name,
                   f"a field other than {list(UNSWEEPABLE)} (others derive from them)")
    errors += _need(name not in part.get("fixed", {}), f"{key}.fixed.{name}",
                    part.get("fixed", {}).get(name), "absent: the parameter is swept")
    if FIELD_SPECS.get(name) and FIELD_SPECS[name].rule == "positive":
        errors += _need(sw[first] > 0, f"{key}.sweep.{first}", sw[first],
                        f"> 0 ({name} must be positive)")
    return errors


def _sequence_errors(seq: dict | None) -> list[str]:
    """Each projection sequence's sweep ordered and its sampling window inside its run."""
    errors = []
    for case, spec in (seq["cases"] if seq else {}).items():
        key = f"studies.projection_sequence.cases.{case}"
        sw = spec["sweep"]
        errors += _sweep_errors(key, spec, "start")
        errors += _need(sw["stop"] > sw["start"], f"{key}.sweep.stop", sw["stop"],
                        f"> sweep.start ({sw['start']})")
        errors += _need(sw["step"] <= sw["stop"] - sw["start"], f"{key}.sweep.step", sw["step"],
                        f"<= stop - start ({sw['stop'] - sw['start']:g})")
        errors += _need(sw["refine"] <= sw["step"], f"{key}.sweep.refine", sw["refine"],
                        f"<= sweep.step ({sw['step']})")
        dur, tr = setting(seq, spec, "duration"), setting(seq, spec, "transient")
        errors += _need(tr < dur, f"{key}.transient", tr, f"< duration ({dur} s)")
        dt = setting(seq, spec, "sample_interval")
        errors += _need(dt <= dur - tr, f"{key}.sample_interval", dt,
                        f"<= duration - transient ({dur - tr:g} s)")
    return errors


def _threshold_errors(thr: dict | None) -> list[str]:
    """The end-time ladder ordered; each case's order claim and variants' brackets."""
    if not thr:
        return []
    errors = _need(thr["end_time"]["value"] <= thr["max_end_time"]["value"],
                   "studies.threshold.end_time.value", thr["end_time"]["value"],
                   f"<= max_end_time ({thr['max_end_time']['value']} s)")
    for case, spec in thr["cases"].items():
        if "order_claim" in spec:
            lateral = [lateral_wind(v) for v in spec["variants"]]
            errors += _need(lateral.count(True) == 1 and lateral.count(False) == 1,
                            f"studies.threshold.cases.{case}.order_claim", spec["order_claim"],
                            "given only for a case with one lateral-wind (w_z2) and one other "
                            "variant")
        for i, var in enumerate(spec["variants"]):
            errors += _bracket_errors(f"studies.threshold.cases.{case}.variants.{i}", var)
    return errors


def _bracket_errors(key: str, variant: dict) -> list[str]:
    """A threshold variant's sweep, and its bracket ``lower < upper`` wider than the
    tolerance; ``key`` is the variant's path."""
    sw = variant["sweep"]
    errors = _sweep_errors(key, variant, "lower")
    errors += _need(sw["upper"] > sw["lower"], f"{key}.sweep.upper", sw["upper"],
                    f"> lower ({sw['lower']})")
    return errors + _need(sw["tolerance"] < sw["upper"] - sw["lower"], f"{key}.sweep.tolerance",
                          sw["tolerance"], f"< upper - lower ({sw['upper'] - sw['lower']:g})")


def _hopf_errors(hopf: dict | None) -> list[str]:
    """The density branch, the protocol window inside the long run, no fixed density."""
    if not hopf:
        return []
    br = hopf["branch"]
    errors = _need(br["start"] != br["stop"], "studies.hopf.branch.stop", br["stop"],
                   f"different from start ({br['start']})")
    errors += _need(br["step"] <= abs(br["stop"] - br["start"]), "studies.hopf.branch.step",
                    br["step"], f"<= |stop - start| ({abs(br['stop'] - br['start']):g})")
    duration, transient = hopf["protocol_duration"]["value"], hopf["protocol_transient"]["value"]
    window = duration - transient
    errors += _need(window > 0, "studies.hopf.protocol_transient.value", transient,
                    f"< protocol_duration ({duration} s)")
    errors += _need(hopf["protocol_sample_interval"]["value"] <= window,
                    "studies.hopf.protocol_sample_interval.value",
                    hopf["protocol_sample_interval"]["value"],
                    f"<= protocol_duration - protocol_transient ({window:g} s)")
    errors += _need(hopf["long_duration"]["value"] >= duration, "studies.hopf.long_duration.value",
                    hopf["long_duration"]["value"],
                    f">= protocol_duration ({duration} s): the window is the start of the long run")
    for case, spec in hopf["cases"].items():
        errors += _need("density" not in spec.get("fixed", {}),
                        f"studies.hopf.cases.{case}.fixed.density",
                        spec.get("fixed", {}).get("density"), "absent: the branch sweeps the density")
    return errors


def _critical_errors(crit: dict | None) -> list[str]:
    """Each critical trajectory's sample interval within its duration."""
    return [message for case, spec in (crit["cases"] if crit else {}).items()
            for message in _need(spec["sample_interval"]["value"] <= spec["duration"]["value"],
                                 f"studies.critical_trajectory.cases.{case}.sample_interval.value",
                                 spec["sample_interval"]["value"],
                                 f"<= duration ({spec['duration']['value']} s)")]


def _phase_window_errors(phase: dict | None) -> list[str]:
    """The phase trajectories' sample interval within their duration."""
    if not phase or phase["sample_interval"]["value"] <= phase["duration"]["value"]:
        return []
    return [f"config key 'studies.phase_trajectories.sample_interval.value' = "
            f"{phase['sample_interval']['value']!r}: must be <= duration "
            f"({phase['duration']['value']} s)"]


def _duplicate_claims(studies: dict) -> list[str]:
    """Claim ids that more than one case would compute."""
    seen: dict[str, str] = {}
    errors = []
    for study, block in studies.items():
        for case, spec in block.get("cases", {}).items():
            ids = [v["claim"] if isinstance(v, dict) else v for v in spec.get("claims", {}).values()]
            ids += [v["claim"] for v in spec.get("variants", [])]
            ids += [spec["order_claim"]] if "order_claim" in spec else []
            for cid in ids:
                where = f"studies.{study}.cases.{case}"
                if cid in seen:
                    errors.append(f"config key '{where}' claim {cid!r}: already computed by "
                                  f"'{seen[cid]}'; claim ids must be unique")
                seen.setdefault(cid, where)
    return errors
