r"""The critical wind speed against the direction of the wind, from 0° to 360°.

The wind W (cos φ, sin φ) lies in the plane (w_y2, w_z2): φ = 0° is the vertical wind
w_y2 of the paper's §4.4, φ = 90° the lateral w_z2.  For each direction of the grid
(``directions``: start, stop, step in degrees; a full turn by default) the critical W
at which the motion diverges is bracketed by batched bisection along that ray of
parameter space (:func:`dualspin.engine.thresholds.critical_values` with a
``direction``), from the checked bracket ``speed`` ([lower, upper], ``tolerance``).
The end time starts at the study's ``end_time`` and doubles until each direction's
threshold moves by less than ``convergence`` (relative), as in the threshold study;
each direction keeps the value of the rung at which it converged.  At that end time
the search is repeated from the 16 sign patterns of the initial state (the band); where
the direction opposite is on the grid too, at the longer of the two end times, so that
under the rocket's point symmetry (a half roll reverses the state and the wind) the
searches of one are the reflections of the other's and run once
(:mod:`dualspin.engine.symmetry`).

The band's brackets close to ``speed.band_tolerance`` (by default ``speed.tolerance``):
it is drawn, not compared, and a tenth of a metre per second is finer than its width.
The case's ``fixed`` block sets the cubic coefficients (m_z2 = 30, or m_zz2 = −25); its
wind, if any, is replaced by the direction's.

Claims: ``axis_claims`` map ``wy`` and ``wz`` to consistency claim ids, checked in the
reproduction table against the §4.4 thresholds the case names (``against``: the claim
ids of the threshold study for the same coefficient) within the bisection tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..engine.thresholds import converged_critical_values, critical_values
from . import outcomes
from .common import ClaimSet, attrs, case_model, sign_combinations

__all__ = ["wind_direction_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "wind_direction",
    "runs": "wind_direction_study",
    "order": 9,
    "title": "Critical wind speed against the direction of the wind (polar threshold)",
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
            "required": ["feature_point", "directions", "speed"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "fixed": {"$ref": "#/$defs/overrides"},
                "directions": {
                    "type": "object", "additionalProperties": False,
                    "required": ["start", "stop", "step", "unit"],
                    "properties": {"start": {"type": "number"}, "stop": {"type": "number"},
                                   "step": {"type": "number", "exclusiveMinimum": 0},
                                   "unit": {"const": "deg"}},
                },
                "speed": {
                    "type": "object", "additionalProperties": False,
                    "required": ["lower", "upper", "tolerance", "unit"],
                    "properties": {"lower": {"type": "number", "minimum": 0},
                                   "upper": {"type": "number", "exclusiveMinimum": 0},
                                   "tolerance": {"type": "number", "exclusiveMinimum": 0},
                                   "band_tolerance": {"type": "number", "exclusiveMinimum": 0},
                                   "unit": {"const": "m s-1"}},
                },
                "claims": {"$ref": "#/$defs/axis_claims"},
                "against": {"$ref": "#/$defs/axis_claims"},
            },
        },
    },
}

#: The direction of each axis claim [deg].
AXES = {"wy": 0.0, "wz": 90.0}


def _directions(spec: dict) -> np.ndarray:
    """The direction grid [deg]: start, start + step, … below stop (a full turn omits
    its end, the same direction as its start)."""
    d = spec["directions"]
    n = int(math.floor((d["stop"] - d["start"]) / d["step"] + 1e-9))
    grid = d["start"] + d["step"] * np.arange(n + 1)
    if n and abs((grid[-1] - grid[0]) % 360.0) < 1e-9:
        grid = grid[:-1]
    return grid


def _band_end_times(model, base: np.ndarray, phi: np.ndarray, used: np.ndarray) -> np.ndarray:
    """The end time of each direction's 16-pattern searches: its own converged end time,
    or, where the model is point-symmetric in the wind (a half roll reverses the state
    and the wind) and the opposite direction is on the grid, the longer of the two.
    The opposite direction's searches are then the reflections of these (the pattern −s
    at φ + 180° is the pattern s at φ) and are not run again; a longer end time only
    brings the critical values closer to their limit (a run divergent by t is divergent
    by 2t)."""
    odd = model.odd_parameters(base) if model.odd_parameters is not None else None
    times = used.copy()
    if not odd or not {"wy2", "wz2"} <= set(odd):
        return times
    for i, angle in enumerate(phi):
        opposite = np.flatnonzero(np.isclose((phi - angle) % 360.0, 180.0))
        if opposite.size:
            times[i] = max(used[i], used[opposite[0]])
    return times


def wind_direction_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one polar-threshold case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case = slice_["study"]["case"]
    cm = case_model(slice_)
    model, system = cm.model, cm.compiled()
    calm = model.baseline(cm.parameters)
    base = cm.vector(calm)
    phi = _directions(spec)
    names = list(model.vector_names)
    direction = np.zeros((phi.size, base.size))
    direction[:, names.index("wy2")] = np.cos(np.radians(phi))
    direction[:, names.index("wz2")] = np.sin(np.radians(phi))
    sp = spec["speed"]
    max_steps = outcomes.max_steps(slice_)
    x0 = cm.initial_state
    log = (lambda msg: progress(f"directions: {msg}")) if progress else None
    ladder = converged_critical_values(
        system, base, "wind speed", sp["lower"], sp["upper"], x0,
        end_time=settings["end_time"]["value"], max_end_time=settings["max_end_time"]["value"],
        convergence=settings["convergence"], tolerance=sp["tolerance"], max_steps=max_steps,
        direction=direction, progress=log)
    # Each direction keeps the rung at which it converged (else the last).
    crit, lower, upper, used, reason = ladder.converged_values()
    if progress:
        progress(f"{phi.size} directions: critical wind {np.nanmin(crit):.4g} to "
                 f"{np.nanmax(crit):.4g} m/s at end times {sorted(set(used.tolist()))} s")

    signs, patterns = sign_combinations(x0)
    by_sign = np.full((phi.size, len(patterns)), np.nan)
    band_time = _band_end_times(model, base, phi, used)
    band_tol = sp.get("band_tolerance", sp["tolerance"])
    for t in sorted(set(band_time.tolist())):
        rows = np.flatnonzero(band_time == t)
        spread = critical_values(system, np.repeat(base[None], rows.size * len(patterns), 0),
                                 "wind speed", sp["lower"], sp["upper"],
                                 np.tile(signs, (rows.size, 1)), t, tolerance=band_tol,
                                 max_steps=max_steps, progress=log,
                                 direction=np.repeat(direction[rows], len(patterns), 0))
        by_sign[rows] = spread.critical.reshape(rows.size, len(patterns))
    if progress:
        progress(f"over the 16 initial-state signs: {np.nanmin(by_sign):.4g} to "
                 f"{np.nanmax(by_sign):.4g} m/s")

    ds = xr.Dataset(
        {
            "critical_speed": ("direction", crit,
                               attrs("critical wind speed (midpoint of the bracket)", "m s-1")),
            "critical_lower": ("direction", lower, attrs("lower end of the bracket", "m s-1")),
            "critical_upper": ("direction", upper, attrs("upper end of the bracket", "m s-1")),
            "end_time": ("direction", used, attrs("end time at which the bracket converged",
                                                  "s")),
            "band_end_time": ("direction", band_time,
                              attrs("end time of the searches over the sign patterns", "s")),
            "critical_by_sign": (("direction", "sign"), by_sign,
                                 attrs("critical wind speed for each sign pattern of the "
                                       "initial state", "m s-1")),
            "band_lower": ("direction", np.nanmin(by_sign, axis=1),
                           attrs("smallest critical speed over the 16 sign patterns", "m s-1")),
            "band_upper": ("direction", np.nanmax(by_sign, axis=1),
                           attrs("largest critical speed over the 16 sign patterns", "m s-1")),
            "critical_reason": outcomes.reasons("direction", reason, "why the critical speed "
                                                "is NaN (empty where it is a number)"),
        },
        coords={
            "direction": ("direction", phi,
                          {"long_name": "direction of the wind in (w_y2, w_z2) from w_y2",
                           "units": "degree"}),
            "sign_pattern": ("sign", patterns,
                             {"long_name": "signs of (delta1, delta2, omega_eta, omega_zeta) "
                                           "of the initial state"}),
        },
        attrs={"feature_point": spec["feature_point"], "case": case,
               "figure": spec.get("figure", ""), "initial_state": str(x0.tolist()),
               "tolerance_m_s-1": sp["tolerance"], "band_tolerance_m_s-1": band_tol,
               "convergence": settings["convergence"],
               "max_steps": max_steps, "cm_alpha3": calm.cm_alpha3, "cm_q3": calm.cm_q3})
    claims = ClaimSet()
    for axis, claim in spec.get("claims", {}).items():
        hit = np.flatnonzero(np.isclose(phi % 360.0, AXES[axis]))
        value = float(crit[hit[0]]) if hit.size else math.nan
        other = spec.get("against", {}).get(axis, "")
        claims.add(claim, value, "m s-1", passed=None if other else False,
                   note=(f"critical wind speed at phi = {AXES[axis]:g} deg, bracket "
                         f"[{lower[hit[0]]:.6g}, {upper[hit[0]]:.6g}] m s-1 at t_end = "
                         f"{used[hit[0]]:g} s" if hit.size else
                         f"the direction grid holds no {AXES[axis]:g} deg"),
                   compare=other, tolerance=float(sp["tolerance"]))
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds
