"""Fig. 3: phase trajectories under steady winds, each against the no-wind trajectory.

Every run starts from the configured initial state with the wind present from t = 0.
Besides the sampled state the study stores, per run, the equilibrium the motion
settles towards, the centre (mid-range) and half-range of δ1 and δ2 over the whole
window (the quantities the paper reads off its figure), and how the run ended
(``status``: reached the end, diverged, or the solver failed — step size underflow,
or the optional setting ``max_steps`` reached — with the stop time ``t_stop``).  A
failed run covers only part of the window, so its centre and half-range are NaN.  An
equilibrium Newton does not reach from the origin is NaN, with the reason in
``equilibrium_reason``.

When a case varies a single wind component, the study states the paper's readings of
Fig. 3 as claims on the angle that component acts on (δ1 for w_y2, δ2 for w_z2):

* ``phase.<case>.<angle>_centre_shift`` — least-squares slope of the centre's shift
  from the no-wind run against wind speed [deg/(m/s)];
* ``phase.<case>.<angle>_amplitude_change`` — relative change of the half-range from
  the no-wind run to the strongest wind [-];
* ``phase.<case>.shift_linearity`` — largest relative departure of the shifts from
  that straight line [-] (0 when the shift is proportional to the wind).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine.batch import integrate_batch
from ..model import total_angle_of_attack
from ..model.compiled import parameter_vector
from . import outcomes
from .common import (DEG, ClaimSet, attrs, find_equilibrium, parameters_from_slice,
                     reason_variable, rocket_compiled_system, rocket_system, time_attrs)
from .outcomes import DIVERGED, FAILED

__all__ = ["phase_trajectories"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "phase_trajectories",
    "runs": "phase_trajectories",
    "order": 0,
    "title": "Phase trajectories of the angular motion under steady wind (Fig. 3)",
    "setting_units": {"duration": "s", "sample_interval": "s"},
    "integrates": ["trajectories"],
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {
            "duration": {"$ref": "#/$defs/positive_setting"},
            "sample_interval": {"$ref": "#/$defs/positive_setting"},
            "max_steps": {"type": "integer", "minimum": 1},
        },
        "required": ["duration", "sample_interval"],
        "case": {
            "required": ["feature_point", "winds"],
            "properties": {
                "feature_point": {"type": "string"},
                "winds": {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/wind_pair"}},
            },
        },
    },
}


def phase_trajectories(slice_: dict, progress=None) -> xr.Dataset:
    """Integrate the no-wind reference and every wind set of the case."""
    spec, settings = slice_["study"]["spec"], slice_["study"]["settings"]
    t_end = float(settings["duration"]["value"])
    dt = float(settings["sample_interval"]["value"])
    winds = [{"wx2": 0.0, "wy2": 0.0, "wz2": 0.0}]
    winds += [{"wx2": float(w.get("wx2", 0.0)), "wy2": float(w["wy2"]), "wz2": float(w["wz2"])}
              for w in spec["winds"]]
    x0 = case_inputs.initial_state(slice_)
    bound = case_inputs.divergence_bound(slice_)
    system = rocket_system(bound)

    params = [parameters_from_slice(slice_, **wind) for wind in winds]
    pv = np.stack([parameter_vector(p, outcomes.detection_bound(slice_)) for p in params])
    max_steps = outcomes.max_steps(slice_)
    sol = integrate_batch(rocket_compiled_system(), pv, x0, t_end, sample_interval=dt,
                          max_steps=max_steps)
    diverged, failed = sol.status == DIVERGED, sol.status == FAILED
    eq, eq_reason = [], []
    for k, (wind, p) in enumerate(zip(winds, params)):
        found = find_equilibrium(system, p, np.zeros(4))   # NaN with its reason if not found
        eq.append(found.state)
        eq_reason.append(found.reason)
        if progress:
            status = (f"diverged at t = {sol.final_time[k]:.3f} s" if diverged[k] else
                      f"solver failure at t = {sol.final_time[k]:.3f} s" if failed[k] else
                      "bounded")
            progress(f"run {k + 1}/{len(winds)} wy2={wind['wy2']:g} wz2={wind['wz2']:g} m/s: {status}")

    time = sol.sample_time
    state = sol.samples                                     # (run, time, 4)
    eq = np.stack(eq)
    d1, d2 = state[..., 0] * DEG, state[..., 1] * DEG
    with np.errstate(all="ignore"):
        centre = np.stack([(np.nanmax(a, axis=1) + np.nanmin(a, axis=1)) / 2 for a in (d1, d2)], -1)
        half_range = np.stack([(np.nanmax(a, axis=1) - np.nanmin(a, axis=1)) / 2 for a in (d1, d2)], -1)
    centre[failed], half_range[failed] = np.nan, np.nan
    ds = xr.Dataset(
        {
            "delta1": (("run", "time"), d1, attrs("pitch angle of attack delta1", "degree")),
            "delta2": (("run", "time"), d2, attrs("yaw angle of attack delta2", "degree")),
            "omega_eta": (("run", "time"), state[..., 2], attrs("transverse rate omega_eta", "rad s-1")),
            "omega_zeta": (("run", "time"), state[..., 3], attrs("transverse rate omega_zeta", "rad s-1")),
            "total_aoa": (("run", "time"), total_angle_of_attack(state[..., 0], state[..., 1]) * DEG,
                          attrs("total angle of attack", "degree")),
            "delta1_eq": ("run", eq[:, 0] * DEG, attrs("equilibrium pitch angle of attack", "degree")),
            "delta2_eq": ("run", eq[:, 1] * DEG, attrs("equilibrium yaw angle of attack", "degree")),
            "equilibrium_reason": reason_variable("run", eq_reason, "why the equilibrium is NaN "
                                                  "(empty where it was found)"),
            "centre": (("run", "angle"), centre, attrs("mid-range of the angle over the window", "degree")),
            "half_range": (("run", "angle"), half_range,
                           attrs("half of the range of the angle over the window", "degree")),
            "diverged": ("run", diverged.astype(np.int8),
                         attrs("1 if the total angle of attack exceeded the bound", "1")),
            "t_diverged": ("run", np.where(diverged, sol.final_time, np.nan),
                           attrs("time of divergence (NaN unless diverged)", "s")),
            "status": outcomes.trajectory_status("run", sol.status, "how the run ended"),
            "t_stop": outcomes.stop_time("run", sol.status, sol.final_time),
        },
        coords={
            "time": ("time", time, time_attrs()),
            "run": ("run", np.arange(len(winds)), {"long_name": "run index (0 = no wind)"}),
            "wy2": ("run", [w["wy2"] for w in winds], attrs("vertical wind w_y2", "m s-1")),
            "wz2": ("run", [w["wz2"] for w in winds], attrs("lateral wind w_z2", "m s-1")),
            "angle": ("angle", ["delta1", "delta2"], {"long_name": "angle of attack"}),
        },
        attrs={"feature_point": spec["feature_point"], "case": slice_["study"]["case"],
               "initial_state": str(x0.tolist()),
               "integrator": "dualspin batch DOP853, rtol 1e-10, atol 1e-12",
               "max_steps": max_steps,
               "divergence_margin_rad": outcomes.DETECTION_MARGIN},
    )
    claims = _single_component_claims(slice_["study"]["case"], winds, centre, half_range)
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds


def _single_component_claims(case: str, winds: list[dict], centre: np.ndarray,
                             half_range: np.ndarray) -> ClaimSet:
    """The Fig. 3 readings for a case whose runs vary only w_y2 or only w_z2."""
    claims = ClaimSet()
    wy = np.array([w["wy2"] for w in winds[1:]])
    wz = np.array([w["wz2"] for w in winds[1:]])
    if np.any(wy) == np.any(wz):          # mixed winds (or none): no single axis to test
        return claims
    speed, k, name = (wy, 0, "delta1") if np.any(wy) else (wz, 1, "delta2")
    shift = centre[1:, k] - centre[0, k]
    slope = float(np.dot(speed, shift) / np.dot(speed, speed))
    departure = float(np.max(np.abs(shift - slope * speed)) / np.max(np.abs(shift)))
    strongest = int(np.argmax(np.abs(speed))) + 1
    change = float(half_range[strongest, k] / half_range[0, k] - 1.0)
    claims.add(f"phase.{case}.{name}_centre_shift", slope, "degree/(m s-1)",
               note=f"mid-range of {name} over the window, shift from the no-wind run")
    claims.add(f"phase.{case}.{name}_amplitude_change", change, "1",
               note=f"half-range of {name}: {half_range[0, k]:.3g} deg without wind, "
                    f"{half_range[strongest, k]:.3g} deg at {abs(speed[strongest - 1]):g} m/s")
    claims.add(f"phase.{case}.shift_linearity", departure, "1",
               note="largest departure of the centre shifts from a line through the origin, "
                    "relative to the largest shift")
    return claims
