r"""The classical stability factors: McCoy's Sg and Sd at every feature point and along a
sweep of one parameter, and the stability boundary against the engine's Hopf point.

Without wind the rocket's equilibrium is the undisturbed flight (the origin), and its
linearised motion is one complex second-order equation (:mod:`dualspin.model.linear_theory`,
docs/linear_theory.md): H, P, M and T, the gyroscopic and dynamic stability factors
Sg = P²/(4M) and Sd = 2T/H, the two modes (damping rate and frequency), and the margin
Sd(2 − Sd) − 1/Sg of the stability condition 1/Sg < Sd(2 − Sd).  The wind of a case,
if any, is removed: the study asks about the undisturbed flight.

A case names its feature point and a sweep (``sweep``: parameter, start, stop, step);
the study computes the factors

* at every feature point of the configuration (dimension ``feature_point``);
* along the sweep at the case's feature point (dimension ``value``), where the margin
  changes sign the boundary is refined by Brent's method (``boundary_value``), and the
  engine's Hopf point is located on the same grid independently
  (:func:`dualspin.engine.hopf.detect_hopf`, ``hopf_value``).

The claim ``boundary`` is a consistency check: the boundary 1/Sg = Sd(2 − Sd) and the
Hopf point must be one point, to :data:`AGREEMENT` relative; its verdict in the
reproduction table is ``consistent`` or ``inconsistent``.  Where the sweep holds no
sign change, or the Hopf point is not found, the values are NaN with the reason
(``boundary_reason``, ``hopf_reason``) and the check fails.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr
from scipy.optimize import brentq

from .. import case_inputs
from ..engine import ContinuationError, NewtonError
from ..engine.hopf import HopfError, detect_hopf
from ..model.linear_theory import LinearTheory, linear_theory
from .common import (ClaimSet, attrs, case_model, field_attrs, find_equilibrium,
                     parameter_grid, reason_variable)

__all__ = ["stability_factors_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "stability_factors",
    "runs": "stability_factors_study",
    "order": 8,
    "title": "Classical stability factors Sg and Sd (McCoy) and the stability boundary",
    "slice": "all",      # the factors at every feature point
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {},
        "required": [],
        "case": {
            "required": ["feature_point", "sweep"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "fixed": {"$ref": "#/$defs/overrides"},
                "sweep": {"$ref": "#/$defs/parameter_grid"},
                "claims": {"type": "object", "additionalProperties": False,
                           "properties": {"boundary": {"type": "string"}}},
            },
        },
    },
}

#: Relative agreement of the stability boundary with the Hopf point for ``boundary``.
AGREEMENT = 1e-9
#: What each linear-theory quantity is called and its unit, for the outputs.
QUANTITIES = {
    "H": ("damping sum H of the complex equation", "s-1"),
    "P": ("gyroscopic coupling P of the complex equation", "s-1"),
    "M": ("static-moment coefficient M of the complex equation", "s-2"),
    "T": ("lift and Magnus coupling T of the complex equation", "s-1"),
    "Sg": ("gyroscopic stability factor Sg = P^2/(4M)", "1"),
    "Sd": ("dynamic stability factor Sd = 2T/H", "1"),
    "margin": ("stability margin Sd(2 - Sd) - 1/Sg (> 0: both modes decay)", "1"),
    "fast_frequency": ("frequency of the fast mode of the complex angle", "rad s-1"),
    "slow_frequency": ("frequency of the slow mode of the complex angle", "rad s-1"),
    "fast_damping": ("damping rate of the fast mode (Re lambda, < 0 decays)", "s-1"),
    "slow_damping": ("damping rate of the slow mode (Re lambda, < 0 decays)", "s-1"),
    "asymmetry": ("departure of the Jacobian from the rotationally symmetric form", "1"),
}


def _values(theory: LinearTheory | None) -> dict[str, float]:
    if theory is None:
        return {k: math.nan for k in QUANTITIES}
    fast, slow = theory.modes
    return {"H": theory.H, "P": theory.P, "M": theory.M, "T": theory.T, "Sg": theory.Sg,
            "Sd": theory.Sd, "margin": theory.margin, "fast_frequency": fast.imag,
            "slow_frequency": slow.imag, "fast_damping": fast.real, "slow_damping": slow.real,
            "asymmetry": theory.asymmetry}


def _theory(system, model, p) -> tuple[LinearTheory | None, str]:
    """The linear theory at the equilibrium of ``p`` (Newton from the model's guess)."""
    eq = find_equilibrium(system, p, model.guess(p))
    if not eq.found:
        return None, eq.reason
    return linear_theory(system.jacobian(eq.state, p)), ""


def stability_factors_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one stability-factor case of the configuration slice."""
    spec, case = slice_["study"]["spec"], slice_["study"]["case"]
    log = progress or (lambda _msg: None)
    cm = case_model(slice_)
    model, system = cm.model, cm.system()
    p = model.baseline(cm.parameters)
    sweep = spec["sweep"]
    name = sweep["parameter"]
    values = parameter_grid(sweep["start"], sweep["stop"], sweep["step"])

    points = sorted(slice_["feature_points"])
    fixed = case_inputs.overrides(spec.get("fixed"))
    at_points = [_theory(system, model,
                         model.baseline(case_inputs.parameters_for(slice_, fp, **fixed)))
                 for fp in points]
    along = [_theory(system, model, model.with_parameter(p, name, float(v))) for v in values]
    for fp, (theory, why) in zip(points, at_points):
        log(f"{fp}: " + (f"Sg = {theory.Sg:.4g}, Sd = {theory.Sd:.4g}, margin "
                         f"{theory.margin:.4g}, {'stable' if theory.stable else 'unstable'}"
                         if theory else why))

    boundary, boundary_reason = _boundary(system, model, p, name, values, along)
    hopf, hopf_reason = _hopf(system, model, p, name, values)
    log(f"stability boundary at {name} = {boundary:.10g}, Hopf point at {hopf:.10g}")

    data = {}
    for key, (long_name, unit) in QUANTITIES.items():
        data[f"{key}_at_point"] = ("feature_point", [_values(t)[key] for t, _ in at_points],
                                   attrs(f"{long_name}, without wind", unit))
        data[key] = ("value", [_values(t)[key] for t, _ in along],
                     attrs(f"{long_name}, along the sweep", unit))
    data["stable_at_point"] = ("feature_point", np.array([int(t.stable) if t else -1
                                                           for t, _ in at_points], np.int8),
                               attrs("1 if both modes decay, 0 if not, -1 if not found", "1"))
    data["stable"] = ("value", np.array([int(t.stable) if t else -1 for t, _ in along], np.int8),
                      attrs("1 if both modes decay, 0 if not, -1 if not found", "1"))
    unit = sweep["unit"]
    data["boundary_value"] = ((), boundary, attrs(f"{name} where 1/Sg = Sd(2 - Sd)", unit))
    data["hopf_value"] = ((), hopf, attrs(f"{name} at the engine's Hopf point", unit))
    at_boundary = _theory(system, model, model.with_parameter(p, name, boundary))[0] \
        if math.isfinite(boundary) else None
    data["boundary_frequency"] = ((), at_boundary.boundary_frequency if at_boundary else math.nan,
                                  attrs("omega = PT/H at the boundary", "rad s-1"))
    ds = xr.Dataset(data, coords={
        "feature_point": ("feature_point", np.array(points, dtype=object),
                          {"long_name": "feature point"}),
        "value": ("value", values, field_attrs(name, model.parameter(name).long_name, unit)),
    }, attrs={"model": model.name, "parameter": name, "feature_point": spec["feature_point"],
              "case": case, "figure": spec.get("figure", "")})
    ds["boundary_reason"] = reason_variable((), boundary_reason, "why there is no boundary "
                                            "(empty where there is one)")
    ds["hopf_reason"] = reason_variable((), hopf_reason, "why there is no Hopf point (empty "
                                        "where there is one)")
    ds["point_reason"] = reason_variable("feature_point", [why for _, why in at_points],
                                         "why the equilibrium is not found (empty where it is)")
    claims = _claims(spec.get("claims", {}), name, unit, boundary, hopf, boundary_reason,
                     hopf_reason)
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds


def _boundary(system, model, p, name, values, along) -> tuple[float, str]:
    """The root of the margin nearest the start of the sweep, by Brent's method."""
    margin = np.array([t.margin if t else math.nan for t, _ in along])
    sign = np.sign(margin)
    change = np.flatnonzero(np.isfinite(margin[:-1]) & np.isfinite(margin[1:])
                            & (sign[:-1] * sign[1:] < 0))
    if not change.size:
        return math.nan, (f"the margin Sd(2 - Sd) - 1/Sg does not change sign from {name} = "
                          f"{values[0]:g} to {values[-1]:g}")
    k = int(change[0])

    def f(v: float) -> float:
        theory, why = _theory(system, model, model.with_parameter(p, name, v))
        if theory is None:
            raise NewtonError(why)
        return theory.margin

    try:
        root = brentq(f, float(values[k]), float(values[k + 1]), xtol=1e-14, rtol=1e-14)
    except (NewtonError, ValueError) as exc:
        return math.nan, f"the boundary could not be refined: {exc}"
    return float(root), ""


def _hopf(system, model, p, name, values) -> tuple[float, str]:
    """The engine's Hopf point of largest parameter value on the sweep's grid."""
    try:
        hopfs = detect_hopf(system, p, name, values, model.guess(p), lyapunov=False)
    except (ContinuationError, NewtonError, HopfError) as exc:
        return math.nan, f"no Hopf point: {exc}"
    if not hopfs:
        return math.nan, "no complex pair crosses the imaginary axis on the sweep"
    return float(max(h.value for h in hopfs)), ""


def _claims(wanted, name, unit, boundary, hopf, boundary_reason, hopf_reason) -> ClaimSet:
    claims = ClaimSet()
    if "boundary" in wanted:
        if math.isfinite(boundary) and math.isfinite(hopf):
            rel = abs(boundary - hopf) / abs(hopf)
            claims.add(wanted["boundary"], boundary, unit, passed=rel <= AGREEMENT,
                       note=f"1/Sg = Sd(2 - Sd) at {name} = {boundary:.10g}, the engine's Hopf "
                            f"point at {hopf:.10g} (relative difference {rel:.1e}, tolerance "
                            f"{AGREEMENT:g})")
        else:
            claims.add(wanted["boundary"], boundary, unit, passed=False,
                       note="; ".join(r for r in (boundary_reason, hopf_reason) if r))
    return claims
