r"""How large a disturbance the rocket survives: the critical disturbance amplitude.

At each value of a varied parameter (``vary``: the air density across the Hopf point,
or the wind speed below the §4.4 thresholds) the motion starts from the equilibrium
disturbed in angle only,

.. math::  δ_1 = δ_{1,eq} + A \cos ψ,\quad δ_2 = δ_{2,eq} + A \sin ψ,\quad
           ω_η = ω_{η,eq},\quad ω_ζ = ω_{ζ,eq}

(``rates: rest``: the rates left at the equilibrium's, the rocket displaced, not kicked),
or along the least-damped mode (``rates: mode``: the state ``Re(A v e^{iψ})`` of the
eigenvector v of the eigenvalue of largest real part with Im λ > 0, scaled so that its
angles have the norm A; the rates are the mode's), for ``phases`` phases ψ evenly
spread over a turn.  The second excites only the mode whose cycle the Hopf point
gives birth to, so that near it the critical amplitude approaches the unstable cycle's;
a displacement at rest splits between both modes, and about twice that is needed.

For each ψ the amplitude A at which the motion *escapes* — its total angle of attack
exceeds ``escape`` within ``duration`` — is bracketed by batched bisection along that
ray of initial states
(:func:`dualspin.engine.thresholds.critical_values` with ``state_direction``) in
[0, ``amplitude.upper``] to ``amplitude.tolerance``.  The escape angle lies between the
small motions about the equilibrium and the large coning cycle (about 44° at FP1), so
escaping means diverging or leaving for that cycle.  The critical disturbance amplitude
is the smallest over the phases (``critical``, with the largest beside it): the safety
margin that a single initial state cannot show.

It is a margin *within the duration*: where the motion about the equilibrium grows or
decays slowly (near the Hopf point, where the critical mode's damping vanishes) a
disturbance that escapes only later counts as survived, and the critical amplitude
there exceeds the unstable cycle's.  The escape angle and the case's ``duration`` and
``escape`` (over the study's) say which window is meant.

Where the equilibrium is unstable every disturbance escapes and the critical amplitude
is the bisection's floor (0 to the tolerance); where none within ``amplitude.upper``
escapes it is NaN with the reason.  An equilibrium Newton does not find is NaN too.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..engine.thresholds import critical_values
from . import outcomes
from .common import attrs, case_model, field_attrs, find_equilibrium, parameter_grid

__all__ = ["disturbance_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "disturbance",
    "runs": "disturbance_study",
    "order": 11,
    "title": "Critical disturbance amplitude: the smallest initial angle from which the motion "
             "escapes",
    "setting_units": {"duration": "s", "escape": "deg"},
    "integrates": ["trajectories"],
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {
            "duration": {"$ref": "#/$defs/positive_setting"},
            "escape": {"$ref": "#/$defs/positive_setting"},
            "max_steps": {"type": "integer", "minimum": 1},
        },
        "required": ["duration", "escape"],
        "case": {
            "required": ["feature_point", "vary", "phases", "amplitude"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "panel": {"type": "string"},
                "fixed": {"$ref": "#/$defs/overrides"},
                "vary": {"$ref": "#/$defs/parameter_grid"},
                "phases": {"type": "integer", "minimum": 1, "maximum": 360},
                "rates": {"enum": ["rest", "mode"]},
                "amplitude": {
                    "type": "object", "additionalProperties": False,
                    "required": ["upper", "tolerance", "unit"],
                    "properties": {"upper": {"type": "number", "exclusiveMinimum": 0},
                                   "tolerance": {"type": "number", "exclusiveMinimum": 0},
                                   "unit": {"const": "deg"}},
                },
                "duration": {"$ref": "#/$defs/positive_setting"},
                "escape": {"$ref": "#/$defs/positive_setting"},
            },
        },
    },
}


def _directions(model, system, p0, name, value, state, psi, rates) -> np.ndarray:
    """(phases, n) unit disturbances at phases ``psi``: in angle only (``rest``), or
    along the least-damped oscillatory mode (``mode``), angles of norm 1 [rad]."""
    i1, i2 = model.index("delta1"), model.index("delta2")
    out = np.zeros((psi.size, model.dimension))
    if rates == "rest":
        out[:, i1], out[:, i2] = np.cos(psi), np.sin(psi)
        return out
    p = model.with_parameter(p0, name, value)
    lam, vec = np.linalg.eig(system.jacobian(state, p))
    upper = np.flatnonzero(lam.imag > 0)
    v = vec[:, upper[np.argmax(lam[upper].real)]]
    for k, phase in enumerate(psi):
        d = np.real(v * np.exp(1j * phase))
        out[k] = d / np.hypot(d[i1], d[i2])
    return out


def disturbance_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one critical-disturbance case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case = slice_["study"]["case"]
    cm = case_model(slice_)
    model, system, csys = cm.model, cm.system(), cm.compiled()
    vary, amp = spec["vary"], spec["amplitude"]
    values = parameter_grid(vary["start"], vary["stop"], vary["step"])
    psi = 2.0 * np.pi * np.arange(spec["phases"]) / spec["phases"]
    duration = float(spec.get("duration", settings["duration"])["value"])
    escape_deg = float(spec.get("escape", settings["escape"])["value"])
    escape = math.radians(escape_deg)
    max_steps = outcomes.max_steps(slice_)
    n, k_phase = values.size, psi.size

    states = np.full((n, model.dimension), np.nan)
    reasons = np.full(n, "", dtype=object)
    guess = model.guess(cm.parameters)
    for i, v in enumerate(values):
        p = model.with_parameter(cm.parameters, vary["parameter"], float(v))
        eq = find_equilibrium(system, p, guess)
        states[i], reasons[i] = eq.state, eq.reason
        if eq.found:
            guess = eq.state
    found = np.flatnonzero(reasons == "")
    crit = np.full((n, k_phase), np.nan)
    crit_reason = np.full((n, k_phase), "", dtype=object)
    crit_reason[reasons != ""] = reasons[reasons != ""][:, None]
    if found.size:
        rows = np.repeat(found, k_phase)
        params = np.array([cm.vector(model.with_parameter(cm.parameters, vary["parameter"],
                                                          float(values[i]))) for i in found])
        params = np.repeat(params, k_phase, 0)
        params[:, -1] = escape - outcomes.DETECTION_MARGIN     # the escape angle as the bound
        direction = np.concatenate([_directions(model, system, cm.parameters, vary["parameter"],
                                                float(values[i]), states[i], psi,
                                                spec.get("rates", "rest")) for i in found])
        log = (lambda msg: progress(f"amplitudes: {msg}")) if progress else None
        result = critical_values(csys, params, "disturbance amplitude", 0.0,
                                 math.radians(amp["upper"]), states[rows], duration,
                                 tolerance=math.radians(amp["tolerance"]), max_steps=max_steps,
                                 state_direction=direction, progress=log)
        crit[found] = np.degrees(result.critical).reshape(found.size, k_phase)
        crit_reason[found] = result.reason.reshape(found.size, k_phase)
    with np.errstate(all="ignore"):
        smallest = np.where(np.all(np.isnan(crit), axis=1), np.nan, np.nanmin(crit, axis=1))
        largest = np.where(np.all(np.isnan(crit), axis=1), np.nan, np.nanmax(crit, axis=1))
    if progress:
        progress(f"critical disturbance over {vary['parameter']}: "
                 + ", ".join(f"{v:g}: {a:.3g} deg" for v, a in zip(values, smallest)))
    factor, unit = model.display("delta1")
    ds = xr.Dataset(
        {
            "critical": (vary["parameter"], smallest,
                         attrs("critical disturbance amplitude: the smallest over the phases",
                               "degree")),
            "critical_largest": (vary["parameter"], largest,
                                 attrs("largest critical amplitude over the phases", "degree")),
            "critical_by_phase": ((vary["parameter"], "phase"), crit,
                                  attrs("critical amplitude at each phase of the disturbance",
                                        "degree")),
            "equilibrium_delta1": (vary["parameter"], states[:, 0] * factor,
                                   attrs("equilibrium delta1", unit)),
            "equilibrium_delta2": (vary["parameter"], states[:, 1] * factor,
                                   attrs("equilibrium delta2", unit)),
            "critical_reason": outcomes.reasons((vary["parameter"], "phase"), crit_reason,
                                                "why the critical amplitude is NaN (empty "
                                                "where it is a number)"),
        },
        coords={
            vary["parameter"]: (vary["parameter"], values,
                                field_attrs(vary["parameter"],
                                            model.parameter(vary["parameter"]).long_name,
                                            vary["unit"])),
            "phase": ("phase", np.degrees(psi),
                      {"long_name": "phase psi of the disturbance in (delta1, delta2)",
                       "units": "degree"}),
        },
        attrs={"feature_point": spec["feature_point"], "case": case,
               "figure": spec.get("figure", ""), "panel": spec.get("panel", ""),
               "varied": vary["parameter"], "escape_deg": escape_deg,
               "duration": duration, "amplitude_tolerance_deg": amp["tolerance"],
               "initial_rates": ("those of the least-damped mode" if spec.get("rates") == "mode"
                                 else "those of the equilibrium (a displacement, no kick)"),
               "max_steps": max_steps})
    return ds
