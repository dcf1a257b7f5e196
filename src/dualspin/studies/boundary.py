r"""Stability boundaries in two parameters: the critical value of one parameter as a
function of another, each point a bracket from batched bisection.

A case varies one parameter over a grid (``vary``: parameter, start, stop, step) and at
every grid value brackets the critical value of another (``search``: parameter, lower,
upper, tolerance) at which the motion from the configured initial state diverges: the
critical m_z2 against the wind speed, the critical m_zz2 against m_z2 at a fixed wind.
All grid values are searched together, one batch per round, with the threshold study's
end-time ladder (``end_time`` doubled until each point moves by less than
``convergence``); each point keeps the value of the rung at which it converged.  A grid
value at which the bracket holds no change (the motion bounded, or divergent, over the
whole search range) is NaN with the reason: the boundary does not cross it there.

Claims (``claims``), consistency checks decided in the reproduction table against the
§4.4 thresholds (``against``) within the search tolerance:

* ``at`` ``{value, claim, against}``: the critical value at one grid value of the varied
  parameter (60 m/s), against a §4.4 threshold at the same point;
* ``crossing`` ``{level, claim, against, tolerance}``: where the curve crosses a level
  of the searched parameter (m_z2 = 30), the boundary is located along the *varied*
  parameter by bisection at that level, inside the grid interval where the curve
  crosses it, and compared with the §4.4 threshold of the varied parameter.  The paired
  thresholds of the paper then lie on one boundary.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..engine.thresholds import converged_critical_values
from . import outcomes
from .common import ClaimSet, attrs, case_model, field_attrs, parameter_grid

__all__ = ["boundary_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "boundary",
    "runs": "boundary_study",
    "order": 10,
    "title": "Stability boundary in two parameters: the critical value of one against another",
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
            "required": ["feature_point", "vary", "search"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "panel": {"type": "string"},
                "fixed": {"$ref": "#/$defs/overrides"},
                "vary": {"$ref": "#/$defs/parameter_grid"},
                "search": {"$ref": "#/$defs/threshold_sweep"},
                "claims": {
                    "type": "object", "additionalProperties": False,
                    "properties": {
                        "at": {"type": "object", "additionalProperties": False,
                               "required": ["value", "claim", "against"],
                               "properties": {"value": {"type": "number"},
                                              "claim": {"type": "string"},
                                              "against": {"type": "string"}}},
                        "crossing": {"type": "object", "additionalProperties": False,
                                     "required": ["level", "claim", "against", "tolerance"],
                                     "properties": {"level": {"type": "number"},
                                                    "claim": {"type": "string"},
                                                    "against": {"type": "string"},
                                                    "tolerance": {"type": "number",
                                                                  "exclusiveMinimum": 0}}},
                    },
                },
            },
        },
    },
}


def _ladder(system, params, name, lower, upper, x0, settings, tolerance, max_steps,
            progress=None):
    """Converged brackets of K problems: (critical, lower, upper, end time, reason)."""
    ladder = converged_critical_values(
        system, params, name, lower, upper, x0, end_time=settings["end_time"]["value"],
        max_end_time=settings["max_end_time"]["value"], convergence=settings["convergence"],
        tolerance=tolerance, max_steps=max_steps, progress=progress)
    return ladder.converged_values()


def boundary_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one two-parameter boundary case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case = slice_["study"]["case"]
    cm = case_model(slice_)
    model, system = cm.model, cm.compiled()
    vary, search = spec["vary"], spec["search"]
    grid = parameter_grid(vary["start"], vary["stop"], vary["step"])
    names = list(model.vector_names)
    base = cm.vector()
    params = np.repeat(base[None], grid.size, 0)
    params[:, names.index(vary["parameter"])] = grid
    max_steps = outcomes.max_steps(slice_)
    x0 = cm.initial_state
    log = (lambda msg: progress(f"grid: {msg}")) if progress else None
    crit, lower, upper, used, reason = _ladder(
        system, params, search["parameter"], search["lower"], search["upper"], x0, settings,
        search["tolerance"], max_steps, log)
    if progress:
        found = np.isfinite(crit)
        progress(f"{int(found.sum())} of {grid.size} grid values bracketed: critical "
                 f"{search['parameter']} from {np.nanmin(crit) if found.any() else math.nan:.4g}"
                 f" to {np.nanmax(crit) if found.any() else math.nan:.4g} {search['unit']}")
    claims = ClaimSet()
    wanted = spec.get("claims", {})
    crossing_value = math.nan
    if "at" in wanted:
        at = wanted["at"]
        hit = np.flatnonzero(np.isclose(grid, at["value"]))
        value = float(crit[hit[0]]) if hit.size else math.nan
        claims.add(at["claim"], value, search["unit"],
                   note=(f"critical {search['parameter']} at {vary['parameter']} = "
                         f"{at['value']:g} {vary['unit']} on the boundary grid" if hit.size else
                         f"the grid of {vary['parameter']} holds no {at['value']:g}"),
                   compare=at["against"], tolerance=float(search["tolerance"]))
    if "crossing" in wanted:
        cr = wanted["crossing"]
        crossing_value, note = _crossing(system, base, names, grid, crit, cr, vary, search, x0,
                                         settings, max_steps)
        claims.add(cr["claim"], crossing_value, vary["unit"], note=note, compare=cr["against"],
                   tolerance=float(cr["tolerance"]))
    ds = xr.Dataset(
        {
            "critical": ("grid", crit, attrs(f"critical {search['parameter']} (midpoint of the "
                                               "bracket)", search["unit"])),
            "critical_lower": ("grid", lower, attrs("lower end of the bracket", search["unit"])),
            "critical_upper": ("grid", upper, attrs("upper end of the bracket", search["unit"])),
            "end_time": ("grid", used, attrs("end time at which the bracket converged", "s")),
            "crossing_value": ((), crossing_value,
                               attrs(f"{vary['parameter']} where the boundary crosses the "
                                     "claimed level", vary["unit"])),
            "critical_reason": outcomes.reasons("grid", reason, "why the critical value is NaN "
                                                "(empty where it is a number)"),
        },
        coords={"grid": ("grid", grid, field_attrs(vary["parameter"],
                                                   model.parameter(vary["parameter"]).long_name,
                                                   vary["unit"]))},
        attrs={"feature_point": spec["feature_point"], "case": case,
               "figure": spec.get("figure", ""), "panel": spec.get("panel", ""),
               "varied": vary["parameter"], "searched": search["parameter"],
               "searched_units": search["unit"], "varied_units": vary["unit"],
               "crossing_level": float(wanted["crossing"]["level"]) if "crossing" in wanted
               else np.nan, "initial_state": str(x0.tolist()),
               "max_steps": max_steps})
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds


def _crossing(system, base, names, grid, crit, cr, vary, search, x0, settings, max_steps):
    """The varied parameter's value where the boundary meets the searched parameter's
    ``level``: bisection along the varied parameter at that level, inside the first grid
    interval where the curve crosses it; NaN with the reason where it does not."""
    level = float(cr["level"])
    side = np.sign(crit - level)
    k = np.flatnonzero(np.isfinite(side[:-1]) & np.isfinite(side[1:]) & (side[:-1] != side[1:]))
    if not k.size:
        return math.nan, (f"the boundary does not cross {search['parameter']} = {level:g} "
                          f"over {vary['parameter']} from {grid[0]:g} to {grid[-1]:g}")
    i = int(k[0])
    p = base.copy()
    p[names.index(search["parameter"])] = level
    lo, hi = sorted((float(grid[i]), float(grid[i + 1])))
    value, low, high, used, reason = _ladder(
        system, p, vary["parameter"], lo, hi, x0, settings, cr["tolerance"], max_steps)
    if not np.isfinite(value[0]):
        return math.nan, f"the crossing could not be bracketed in [{lo:g}, {hi:g}]: {reason[0]}"
    return float(value[0]), (f"boundary at {search['parameter']} = {level:g}: {vary['parameter']}"
                             f" in [{low[0]:.6g}, {high[0]:.6g}] {vary['unit']} at t_end = "
                             f"{used[0]:g} s, between the grid values {lo:g} and {hi:g}")
