"""Figs. 6, 8–11: phase trajectory projection sequences over one parameter.

§4.2 of the paper; docs/protocols.md, 'Projection sequences'.

A case sweeps one model parameter from ``sweep.start`` to ``sweep.stop`` in steps of
``sweep.step``, with the feature point's other parameters (and the case's ``fixed``
overrides) held.  Every trajectory starts from the configured initial state with the
wind present from t = 0; after ``transient`` the projected angle is sampled every
``sample_interval`` (the paper: every 50th of 3000 points over 7 s).  Where the class
of the motion (settled / oscillating / diverged) changes, the step is refined by
bisection down to ``sweep.refine``.  A run the solver could not finish (step size
underflow, or the optional setting ``max_steps`` reached) is of a fourth class,
``failed``: kept with its stop time and cause, never counted as divergent, and a
change to or from it is reported but not refined (``docs/protocols.md``).  The
Poincaré variant records the projected angle where it peaks (the section dδ_j/dt = 0
crossed downwards): one point per turn of a limit cycle, the shrinking envelope of a
decaying motion.

The case's model (``model``, the rocket by default) gives the projected states and
their sections (:attr:`dualspin.model.base.Model.sections`: the rate of each state a
projection may show, crossed downwards); an angle is written in degrees, and
``settle_tolerance`` is configured in the unit the model's configuration gives the
component (``deg`` for an angle).

Claims a case may state (``claims`` in the configuration):

* ``onset`` — the largest parameter value at which the projection stops being a point
  (the boundary settled ↔ oscillating nearest the end of the sweep);
* ``divergence`` — the boundary between bounded (settled or oscillating) and divergent
  motion nearest the bounded end of the sweep (the paper's reading of its Figs. 10–11);
  NaN when a failed run lies between that end and the boundary, since a divergence
  could hide behind it;
* ``no_divergence`` — a check that no value of the sweep diverges; it fails when any
  value failed, since those runs show nothing either way.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine.sequences import (DIVERGED, FAILED, OSCILLATING, SETTLED, STATUS_MEANINGS,
                                projection_sequence)
from ..model.catalog import DEFAULT_MODEL, model_declaration
from . import outcomes
from .common import ClaimSet, attrs, case_model, field_attrs, parameter_grid, time_attrs

__all__ = ["projection_sequence_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "projection_sequence",
    "runs": "projection_sequence_study",
    "order": 4,
    "title": "Phase trajectory projection sequence over one parameter (Figs. 6, 8-11)",
    "setting_units": {"duration": "s", "transient": "s", "sample_interval": "s",
                      "settle_tolerance": "deg"},
    "integrates": ["sections"],
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {
            "duration": {"$ref": "#/$defs/positive_setting"},
            "transient": {"$ref": "#/$defs/nonnegative_setting"},
            "sample_interval": {"$ref": "#/$defs/positive_setting"},
            "settle_tolerance": {"$ref": "#/$defs/positive_setting"},
            "max_steps": {"type": "integer", "minimum": 1},
        },
        "required": ["duration", "transient", "sample_interval", "settle_tolerance"],
        "case": {
            "required": ["component", "sweep"],
            "properties": {
                "model": {"$ref": "#/$defs/model_name"},
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "panel": {"type": "string"},
                "component": {"$ref": "#/$defs/parameter_name"},
                "fixed": {"$ref": "#/$defs/model_overrides"},
                "sweep": {"$ref": "#/$defs/sequence_sweep"},
                "settle_tolerance": {"$ref": "#/$defs/positive_setting"},
                "duration": {"$ref": "#/$defs/positive_setting"},
                "transient": {"$ref": "#/$defs/nonnegative_setting"},
                "sample_interval": {"$ref": "#/$defs/positive_setting"},
                "claims": {
                    "type": "object",
                    "additionalProperties": False,
                    "properties": {
                        "onset": {"type": "string"},
                        "divergence": {"type": "string"},
                        "no_divergence": {"type": "string"},
                    },
                },
            },
        },
    },
}

#: Poincaré crossings kept per trajectory.
MAX_CROSSINGS = 64


def projection_sequence_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one projection-sequence case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case = slice_["study"]["case"]
    sweep, name = spec["sweep"], spec["sweep"]["parameter"]
    if case_inputs.model_name(spec) == DEFAULT_MODEL and name in case_inputs.UNSWEEPABLE:
        raise case_inputs.ConfigError(f"config key 'studies.projection_sequence.cases.{case}.sweep."
                              f"parameter' = {name!r}: cannot be swept (damping_length derives "
                              f"from it); allowed: any other model field")
    duration = case_inputs.setting(settings, spec, "duration")
    transient = case_inputs.setting(settings, spec, "transient")
    interval = case_inputs.setting(settings, spec, "sample_interval")
    component = spec["component"]
    cm = case_model(slice_)
    model, p = cm.model, cm.parameters
    scale, unit = model.display(component)
    tolerance = spec.get("settle_tolerance", settings["settle_tolerance"])
    settle = case_inputs.to_model_unit(tolerance["value"], tolerance["unit"],
                                       model.state(component).unit)
    max_steps = outcomes.max_steps(slice_)

    pv = cm.vector()
    x0 = cm.initial_state
    values = parameter_grid(sweep["start"], sweep["stop"], sweep["step"])
    if progress:
        progress(f"{values.size} values of {name} in [{values[0]:g}, {values[-1]:g}] "
                 f"{sweep['unit']}, {duration:g} s each")
    seq = projection_sequence(
        cm.compiled(), pv, name, values, x0, component=component, t_end=duration,
        transient=transient, sample_interval=interval, settle_tolerance=settle,
        refine_tolerance=sweep["refine"], section=model.sections[component],
        section_direction=-1, max_crossings=MAX_CROSSINGS, max_steps=max_steps,
        progress=progress)
    if progress:
        counts = {m: int(np.sum(seq.status == k)) for k, m in enumerate(STATUS_MEANINGS)}
        progress(f"{seq.values.size} values after {seq.rounds} refinement round(s): {counts}")

    trans = seq.transitions
    ds = xr.Dataset(
        {
            "projection": (("value", "sample"), seq.projection * scale,
                           attrs(f"{component} sampled after the transient", unit)),
            "section": (("value", "crossing"), seq.section * scale,
                        attrs(f"{component} at its maxima (Poincare section d{component}/dt = 0)",
                              unit)),
            "status": ("value", seq.status,
                       {"long_name": "class of the motion", "units": "1",
                        "flag_values": np.array([SETTLED, OSCILLATING, DIVERGED, FAILED],
                                                np.int8),
                        "flag_meanings": " ".join(STATUS_MEANINGS), "status_of": "trajectory"}),
            "amplitude": ("value", seq.amplitude * scale,
                          attrs(f"half-range of {component} after the transient", unit)),
            "centre": ("value", seq.centre * scale,
                       attrs(f"mid-range of {component} after the transient", unit)),
            "t_diverged": ("value", seq.t_diverged, attrs("time of divergence (NaN unless diverged)", "s")),
            "t_stop": ("value", seq.t_stop,
                       attrs("time the integration stopped (divergence or solver failure; NaN "
                             "if it reached the end)", "s")),
            "failure": outcomes.reasons("value", seq.failure,
                                        "cause of the solver failure (empty unless failed)"),
            "transition_lower": ("transition", np.array([t.lower for t in trans]),
                                 attrs("lower end of a bracket where the class changes", sweep["unit"])),
            "transition_upper": ("transition", np.array([t.upper for t in trans]),
                                 attrs("upper end of a bracket where the class changes", sweep["unit"])),
            "transition_from": ("transition", np.array([t.from_status for t in trans], np.int8),
                                attrs("class below the bracket", "1")),
            "transition_to": ("transition", np.array([t.to_status for t in trans], np.int8),
                              attrs("class above the bracket", "1")),
        },
        coords={
            "value": ("value", seq.values,
                      field_attrs(name, model.parameter(name).long_name, sweep["unit"])),
            "sample_time": ("sample", seq.sample_time,
                            time_attrs("time of the stroboscopic sample")),
        },
        attrs={
            "model": model.name, "parameter": name,
            "parameter_symbol": model.parameter(name).symbol or name,
            "component": component, "feature_point": spec.get("feature_point", ""),
            "case": case, "figure": spec.get("figure", ""), "panel": spec.get("panel", ""),
            **_held(model, p, name),
            "duration": duration, "transient": transient, "sample_interval": interval,
            **_tolerance_attr(tolerance),
            "refine_tolerance": sweep["refine"], "refined": int(seq.refined),
            "refinement_rounds": seq.rounds, "initial_state": str(x0.tolist()),
            "integrator": "dualspin batch DOP853, rtol 1e-10, atol 1e-12",
            "max_steps": max_steps,
            f"divergence_margin_{_unit_tag(model_declaration(model.name).divergence_unit)}":
                outcomes.DETECTION_MARGIN,
        },
    )
    claims = _claims(spec.get("claims", {}), seq, sweep["unit"], component, scale, unit)
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds


#: The rocket's parameters a sequence's attributes record, when they are not swept.
_HELD = ("wy2", "wz2", "cm_alpha3", "cm_q3", "density")


def _held(model, p, name: str) -> dict:
    """The values held over the sweep, as attributes: the rocket's winds, cubic
    coefficients and density; every parameter of a model whose parameter object is a
    mapping.  NaN for the swept one."""
    if isinstance(p, dict):
        return {k: (float(v) if k != name else np.nan) for k, v in p.items()}
    return {k: (getattr(p, k) if k != name else np.nan) for k in _HELD if k in model.parameters}


def _tolerance_attr(tolerance: dict) -> dict:
    """``settle_tolerance_<unit>``: the configured tolerance with its unit in the name."""
    return {f"settle_tolerance_{_unit_tag(tolerance['unit'])}": tolerance["value"]}


def _unit_tag(unit: str) -> str:
    """A unit as part of an attribute name: ``deg``, ``rad``, ``1``, ``m_s-1``."""
    return unit.replace(" ", "_")


def _claims(wanted: dict, seq, unit: str, component: str, scale: float,
            shown: str) -> ClaimSet:
    claims = ClaimSet()
    text = shown.replace("degree", "deg")
    bracket = "bracket [{:.6g}, {:.6g}] " + unit
    if "onset" in wanted:
        hits = seq.transitions_between(SETTLED, OSCILLATING)
        t = hits[-1] if hits else None
        claims.add(wanted["onset"], (t.lower + t.upper) / 2 if t else np.nan,
                   unit, passed=None if t else False,
                   note=("largest value where the sampled projection stops being a point: "
                         + bracket.format(t.lower, t.upper) + _failures(seq)) if t else
                   "the projection is never a point in the sweep: its half-range after the "
                   f"transient goes from {seq.amplitude[0] * scale:.3g} {text} at the start to "
                   f"{seq.amplitude[-1] * scale:.3g} {text} at the end of the sweep")
    failed = seq.status == FAILED
    if "divergence" in wanted:
        bounded_at_start = seq.status[0] != DIVERGED
        bounded = (SETTLED, OSCILLATING)
        hits = [t for t in seq.transitions
                if DIVERGED in (t.from_status, t.to_status)
                and {t.from_status, t.to_status} & set(bounded)]
        t = (hits[0] if bounded_at_start else hits[-1]) if hits else None
        # A failed run between the bounded end and the edge may hide a nearer divergence.
        hidden = (failed & ((seq.values < t.upper) if bounded_at_start else (seq.values > t.lower))
                  if t else failed)
        if t and not hidden.any():
            claims.add(wanted["divergence"], (t.lower + t.upper) / 2, unit, passed=None,
                       note="edge of divergence nearest the bounded end of the sequence: "
                            + bracket.format(t.lower, t.upper) + _failures(seq))
        elif hidden.any():
            claims.add(wanted["divergence"], np.nan, unit, passed=False,
                       note=f"{int(hidden.sum())} value(s) between the bounded end of the sweep "
                            f"and any edge of divergence failed (solver), first at "
                            f"{seq.values[hidden][0]:.6g} {unit} "
                            f"({seq.failure[hidden][0]}): the edge cannot be placed")
        else:
            claims.add(wanted["divergence"], np.nan, unit, passed=False,
                       note="no divergence within the sweep")
    if "no_divergence" in wanted:
        n = int(np.sum(seq.status == DIVERGED))
        claims.add(wanted["no_divergence"], n, "1", passed=n == 0 and not failed.any(),
                   note=f"{n} of {seq.values.size} values diverge; the largest half-range of the "
                        f"projection is {np.nanmax(seq.amplitude) * scale:.3g} {text}"
                        + _failures(seq))
    return claims


def _failures(seq) -> str:
    """``; 3 values failed (solver: max_steps) from 12.5``, or nothing when none did."""
    failed = seq.status == FAILED
    if not failed.any():
        return ""
    causes = ", ".join(sorted(set(seq.failure[failed])))
    return (f"; {int(failed.sum())} of {seq.values.size} values failed (solver: {causes}), "
            f"first at {seq.values[failed][0]:.6g}")
