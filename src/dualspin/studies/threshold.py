"""§4.4: critical values at which the angular motion diverges (Figs. 10–11).

Each case holds one or more *variants* (e.g. the critical m_z2 at w_y2 = 60 m/s and at
w_z2 = 60 m/s).  For every variant the value of the swept parameter at which the
trajectory from the configured initial state first crosses the divergence bound is
bracketed by batched bisection to ``sweep.tolerance``.  The end time starts at
``end_time`` and doubles until the critical value moves by less than ``convergence``
(relative); the ladder of brackets is kept, so the sensitivity to the end time can be
read off.  At the converged end time the search is repeated for all 16 sign
combinations of the initial state's magnitudes, to show how much the threshold
depends on the initial state.

A run the solver cannot finish (step size underflow, or the optional setting
``max_steps`` reached) is neither bounded nor divergent: a threshold whose checked
end, or a probe its search needs, failed is NaN and its reason is kept
(``critical_reason``, ``critical_by_sign_reason``; the rule is that of
:mod:`dualspin.engine.thresholds`).  Every run of every search is kept with its
status and stop time (the ``run`` dimension).

Claims: each variant's ``claim`` (the midpoint of its converged bracket) and, with
``order_claim``, a check that the variant with lateral wind w_z2 loses stability first
(nearer the bounded end of the sweep) than the one with vertical wind w_y2.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine.thresholds import converged_critical_values, critical_values
from ..model import FIELD_SPECS, PAPER_SYMBOLS
from ..model.compiled import parameter_vector
from . import outcomes
from .common import (ClaimSet, attrs, case_parameters, per_element_units, rocket_compiled_system,
                     sign_combinations)

__all__ = ["threshold_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "threshold",
    "runs": "threshold_study",
    "order": 5,
    "title": "Critical parameter values for divergence of the angular motion (section 4.4)",
    "setting_units": {"end_time": "s", "max_end_time": "s"},
    "integrates": ["trajectories"],
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {
            "end_time": {"$ref": "#/$defs/positive_setting"},
            "max_end_time": {"$ref": "#/$defs/positive_setting"},
            "convergence": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
            "max_steps": {"type": "integer", "minimum": 1},
        },
        "required": ["end_time", "max_end_time", "convergence"],
        "case": {
            "required": ["feature_point", "variants"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"type": "string"},
                "order_claim": {"type": "string"},
                "variants": {
                    "type": "array",
                    "minItems": 1,
                    "items": {
                        "type": "object",
                        "additionalProperties": False,
                        "required": ["claim", "sweep"],
                        "properties": {
                            "claim": {"type": "string"},
                            "panel": {"type": "string"},
                            "fixed": {"$ref": "#/$defs/overrides"},
                            "sweep": {"$ref": "#/$defs/threshold_sweep"},
                        },
                    },
                },
            },
        },
    },
}


def _label(variant: dict) -> str:
    fixed = case_inputs.overrides(variant.get("fixed"))
    parts = [f"{PAPER_SYMBOLS.get(k, k)} = {v:g} {FIELD_SPECS[k].unit}" for k, v in fixed.items()]
    return ", ".join(parts) or "no override"


def threshold_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one threshold case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case, variants = slice_["study"]["case"], spec["variants"]
    system = rocket_compiled_system()
    bound = outcomes.detection_bound(slice_)
    x0 = case_inputs.initial_state(slice_)
    t0, t_max = settings["end_time"]["value"], settings["max_end_time"]["value"]
    signs, patterns = sign_combinations(x0)
    max_steps = outcomes.max_steps(slice_)
    default_pattern = "".join("+" if v >= 0 else "-" for v in x0)

    n_var = len(variants)
    crit, lower, upper, used = (np.full(n_var, np.nan) for _ in range(4))
    ladders, by_sign, directions = [], np.full((n_var, len(patterns)), np.nan), []
    spreads, runs = [], []
    for i, var in enumerate(variants):
        sw = var["sweep"]
        pv = parameter_vector(case_parameters(slice_, var.get("fixed")), bound)
        log = (lambda msg, c=var["claim"]: progress(f"{c}: {msg}")) if progress else None
        ladder = converged_critical_values(
            system, pv, sw["parameter"], sw["lower"], sw["upper"], x0, end_time=t0,
            max_end_time=t_max, convergence=settings["convergence"], tolerance=sw["tolerance"],
            max_steps=max_steps, progress=log)
        final = ladder.final
        ladders.append(ladder)
        lower[i], upper[i] = final.lower[0], final.upper[0]
        crit[i] = final.critical[0]
        used[i] = ladder.end_time_used[0] if ladder.converged[0] else final.t_end
        directions.append("unknown" if not np.isfinite(crit[i]) else
                          "above" if final.divergent_side[0] > final.bounded_side[0] else "below")
        spread = critical_values(system, pv, sw["parameter"], sw["lower"], sw["upper"], signs,
                                 final.t_end, tolerance=sw["tolerance"], max_steps=max_steps)
        by_sign[i] = spread.critical
        spreads.append(spread)
        runs += [(rung, {"variant": [i], "search": ["end-time ladder"],
                         "sign_pattern": [default_pattern]}) for rung in ladder.rungs]
        runs.append((spread, {"variant": np.full(len(patterns), i),
                              "search": ["sign patterns"] * len(patterns),
                              "sign_pattern": patterns}))
        if progress:
            progress(f"{var['claim']}: {sw['parameter']} in [{lower[i]:.6g}, {upper[i]:.6g}] "
                     f"{sw['unit']} at t_end = {final.t_end:g} s; over the 16 initial-state "
                     f"signs {_range(by_sign[i])}")

    n_rungs = max(len(lad.rungs) for lad in ladders)
    ladder_t = np.full(n_rungs, np.nan)
    ladder_lo, ladder_hi = np.full((n_var, n_rungs), np.nan), np.full((n_var, n_rungs), np.nan)
    for i, lad in enumerate(ladders):
        for r, rung in enumerate(lad.rungs):
            ladder_t[r] = rung.t_end
            ladder_lo[i, r], ladder_hi[i, r] = rung.lower[0], rung.upper[0]
    units = {v["sweep"]["unit"] for v in variants}
    unit = units.pop() if len(units) == 1 else None

    def value(long_name: str) -> dict:
        # Variants sweeping parameters of different units: each in its swept_units.
        return attrs(long_name, unit) if unit else per_element_units(long_name, "swept_units")

    ds = xr.Dataset(
        {
            "critical": ("variant", crit, value("critical value (midpoint of the bracket)")),
            "critical_lower": ("variant", lower, value("lower end of the bracket")),
            "critical_upper": ("variant", upper, value("upper end of the bracket")),
            "end_time": ("variant", used, attrs("end time at which the bracket converged", "s")),
            "ladder_lower": (("variant", "ladder"), ladder_lo,
                             value("lower end of the bracket at each end time")),
            "ladder_upper": (("variant", "ladder"), ladder_hi,
                             value("upper end of the bracket at each end time")),
            "critical_by_sign": (("variant", "sign"), by_sign,
                                 value("critical value for each sign pattern of the initial "
                                       "state")),
            "critical_status": outcomes.threshold_status(
                "variant", [lad.final.bracketed[0] for lad in ladders],
                [lad.final.failed[0] for lad in ladders],
                "outcome of the search at the final end time"),
            "critical_reason": outcomes.reasons(
                "variant", [lad.final.reason[0] for lad in ladders],
                "why the critical value is NaN (empty where it is a number)"),
            "critical_by_sign_status": outcomes.threshold_status(
                ("variant", "sign"), np.stack([sp.bracketed for sp in spreads]),
                np.stack([sp.failed for sp in spreads]),
                "outcome of the search for each sign pattern of the initial state"),
            "critical_by_sign_reason": outcomes.reasons(
                ("variant", "sign"), np.stack([sp.reason for sp in spreads]),
                "why the critical value of the sign pattern is NaN (empty where it is a number)"),
            **outcomes.run_log(runs, unit or "1", {
                "variant": "variant of the run", "search": "search the run belongs to",
                "sign_pattern": "signs of the initial state of the run"},
                value_comment="" if unit else "each run in the swept_units of its variant "
                "(run_variant); units = '1' only because the variants sweep parameters of "
                "different units"),
        },
        coords={
            "variant_label": ("variant", [_label(v) for v in variants],
                              {"long_name": "fixed parameters of the variant"}),
            "claim_id": ("variant", [v["claim"] for v in variants], {"long_name": "claim id"}),
            "swept": ("variant", [v["sweep"]["parameter"] for v in variants],
                      {"long_name": "swept parameter"}),
            "swept_units": ("variant", [v["sweep"]["unit"] for v in variants],
                            {"long_name": "units of the swept parameter"}),
            "panel": ("variant", [v.get("panel", "") for v in variants], {"long_name": "figure panel"}),
            "diverges": ("variant", directions,
                         {"long_name": "side of the bracket on which the motion diverges"}),
            "ladder_end_time": ("ladder", ladder_t, attrs("end time of the ladder rung", "s")),
            "sign_pattern": ("sign", patterns,
                             {"long_name": "signs of (delta1, delta2, omega_eta, omega_zeta) "
                                           "of the initial state"}),
        },
        attrs={"feature_point": spec["feature_point"], "case": case,
               "figure": spec.get("figure", ""), "initial_state": str(x0.tolist()),
               "default_sign_pattern": default_pattern,
               "convergence": settings["convergence"],
               "integrator": "dualspin batch DOP853, rtol 1e-10, atol 1e-12",
               "max_steps": max_steps,
               "divergence_margin_rad": outcomes.DETECTION_MARGIN},
    )
    claims = ClaimSet()
    for i, var in enumerate(variants):
        conv = ("converged" if np.isfinite(used[i]) and ladders[i].converged[0]
                else "NOT converged by max_end_time")
        rungs = ", ".join(f"{r.t_end:g} s: {r.critical[0]:.4g}" for r in ladders[i].rungs)
        why = ladders[i].final.reason[0]
        lost = int(spreads[i].failed.sum())
        claims.add(var["claim"], crit[i], var["sweep"]["unit"],
                   passed=None if np.isfinite(crit[i]) else False,
                   note=(f"NaN: {why}; " if why else "")
                        + f"bracket [{lower[i]:.6g}, {upper[i]:.6g}] at t_end = "
                        f"{ladders[i].final.t_end:g} s ({conv}; by end time: {rungs}); over the 16 "
                        f"sign patterns of the initial state: {_range(by_sign[i])}"
                        + (f" ({lost} lost to solver failures)" if lost else ""))
    if "order_claim" in spec:
        lat = [i for i, v in enumerate(variants) if case_inputs.lateral_wind(v)]
        ver = [i for i, v in enumerate(variants) if not case_inputs.lateral_wind(v)]
        if len(lat) != 1 or len(ver) != 1:
            raise case_inputs.ConfigError(f"config key 'studies.threshold.cases.{case}.order_claim': needs "
                                  f"exactly one variant with lateral wind w_z2 and one without")
        a, b = lat[0], ver[0]
        # "First" means nearer the bounded end of the sweep.
        first = crit[a] < crit[b] if directions[a] == "above" else crit[a] > crit[b]
        claims.add(spec["order_claim"], crit[a] - crit[b], variants[a]["sweep"]["unit"],
                   passed=bool(first),
                   note=f"critical values: {crit[a]:.4g} (lateral) vs {crit[b]:.4g} (vertical)")
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override")


def _range(values: np.ndarray) -> str:
    """``22.1 to 23.4`` over the finite values, or ``none found``."""
    finite = values[np.isfinite(values)]
    return f"{finite.min():.4g} to {finite.max():.4g}" if finite.size else "none found"
