r"""Fig. 12: the trajectory near the static-moment threshold, with δc and δm.

With ``m_z(δ) = m_z0 + m_z2 δ²`` the total static moment changes sign at
``δc = sqrt(−m_z0/m_z2)``: beyond it the moment no longer restores.  The paper runs
the motion at m_z2 = 22.7, w_y2 = 60 m/s (just below its threshold 22.78) and finds an
oscillation amplitude δm ≈ 25.49°, close to δc = 25.6°.

This study integrates the configured case and reports δc and δm (the largest total
angle of attack over the window; NaN when the motion diverges).  Because the
threshold of this model need not equal the paper's, it also brackets the model's own
critical m_z2 at the same wind and end time, and reports δm for the largest bounded
m_z2 of that bracket: the paper's statement is about the motion *near the threshold*.

How each run ended is kept (``status``, ``near_status``: reached the end, diverged, or
the solver failed, with the stop time), and so is every run of the threshold search
(the ``run`` dimension).  A solver failure (step size underflow, or the optional
setting ``max_steps`` reached) gives no δm; a threshold the search could not
establish is NaN with its reason (``threshold_reason``) and the run below it is then
not integrated (``near_status`` = not_integrated, the reason in ``near_reason``).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine.outcomes import failure_causes
from ..engine.thresholds import critical_values
from ..model import total_angle_of_attack
from ..model.compiled import parameter_vector
from . import outcomes
from .common import (DEG, ClaimSet, attrs, case_parameters, integrate_finite,
                     rocket_compiled_system, time_attrs)
from .outcomes import DIVERGED, FAILED, NOT_INTEGRATED, REACHED_END

__all__ = ["critical_trajectory"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "critical_trajectory",
    "runs": "critical_trajectory",
    "order": 7,
    "title": "Trajectory near the static-moment threshold (Fig. 12)",
    "setting_units": {"duration": "s", "sample_interval": "s"},
    "integrates": ["trajectories"],
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {"max_steps": {"type": "integer", "minimum": 1}},
        "required": [],
        "case": {
            "required": ["feature_point", "fixed", "duration", "sample_interval"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"type": "string"},
                "fixed": {"$ref": "#/$defs/overrides"},
                "duration": {"$ref": "#/$defs/positive_setting"},
                "sample_interval": {"$ref": "#/$defs/positive_setting"},
            },
        },
    },
}

#: Relative tolerance of the model's own threshold bracket.
THRESHOLD_TOLERANCE = 1e-4


def critical_trajectory(slice_: dict, progress=None) -> xr.Dataset:
    """Run the Fig. 12 case of the configuration slice."""
    spec = slice_["study"]["spec"]
    duration = float(spec["duration"]["value"])
    dt = float(spec["sample_interval"]["value"])
    p = case_parameters(slice_, spec.get("fixed"))
    if not p.cm_alpha3 > 0 or not p.cm_alpha < 0:
        raise case_inputs.ConfigError(f"case {slice_['study']['case']!r}: needs cm_alpha < 0 and "
                              f"cm_alpha3 > 0 for delta_c to exist (have {p.cm_alpha}, {p.cm_alpha3})")
    system = rocket_compiled_system()
    bound = outcomes.detection_bound(slice_)
    x0 = case_inputs.initial_state(slice_)
    pv = parameter_vector(p, bound)
    max_steps = outcomes.max_steps(slice_)

    crit = critical_values(system, pv, "cm_alpha3", 0.0, 4.0 * p.cm_alpha3, x0, duration,
                           tolerance=THRESHOLD_TOLERANCE * p.cm_alpha3, max_steps=max_steps)
    # The run just below the threshold has m_z2 = NaN when there is no threshold: it
    # is then not integrated, with the reason.
    near = pv.copy()
    near[system.parameter_index("cm_alpha3")] = crit.bounded_side[0]
    sol, not_run = integrate_finite(system, np.stack([pv, near]), x0, duration,
                                    sample_interval=dt, max_steps=max_steps,
                                    why="no threshold")
    state, status = sol.samples, sol.status
    t_stop = np.where(status != REACHED_END, sol.final_time, np.nan)
    cause = failure_causes(sol, max_steps)[0]
    total = total_angle_of_attack(state[..., 0], state[..., 1]) * DEG
    with warnings.catch_warnings():       # a run stopped at once, or not integrated
        warnings.simplefilter("ignore", RuntimeWarning)
        delta_m = np.where(status == REACHED_END, np.nanmax(total, axis=1), np.nan)
    delta_c = float(np.sqrt(-p.cm_alpha / p.cm_alpha3) * DEG)
    delta_c_near = float(np.sqrt(-p.cm_alpha / crit.bounded_side[0]) * DEG)
    t_div = t_stop[0] if status[0] == DIVERGED else np.nan
    if status[0] == DIVERGED:
        outcome = f"diverged at t = {t_stop[0]:.3f} s"
    elif status[0] == FAILED:
        outcome = f"solver failure ({cause}) at t = {t_stop[0]:.3f} s"
    else:
        outcome = f"bounded, delta_m = {delta_m[0]:.3f} deg"
    if progress:
        progress(f"m_z2 = {p.cm_alpha3:g}: {outcome}; model threshold in "
                 f"[{crit.lower[0]:.5g}, {crit.upper[0]:.5g}]")

    ds = xr.Dataset(
        {
            "delta1": ("time", state[0, :, 0] * DEG, attrs("pitch angle of attack delta1", "degree")),
            "delta2": ("time", state[0, :, 1] * DEG, attrs("yaw angle of attack delta2", "degree")),
            "omega_eta": ("time", state[0, :, 2], attrs("transverse rate omega_eta", "rad s-1")),
            "omega_zeta": ("time", state[0, :, 3], attrs("transverse rate omega_zeta", "rad s-1")),
            "total_aoa": ("time", total[0], attrs("total angle of attack", "degree")),
            "near_delta1": ("time", state[1, :, 0] * DEG,
                            attrs("delta1 just below the model's own threshold", "degree")),
            "near_delta2": ("time", state[1, :, 1] * DEG,
                            attrs("delta2 just below the model's own threshold", "degree")),
            "near_total_aoa": ("time", total[1],
                               attrs("total angle of attack just below the model's threshold", "degree")),
            "delta_c": ((), delta_c, attrs("angle where the total static moment changes sign", "degree")),
            "delta_m": ((), delta_m[0], attrs("largest total angle of attack (NaN unless the run "
                                              "reached its end)", "degree")),
            "near_cm_alpha3": ((), crit.bounded_side[0],
                               attrs("largest bounded m_z2 of the model's threshold bracket", "rad-3")),
            "near_delta_c": ((), delta_c_near, attrs("delta_c at near_cm_alpha3", "degree")),
            "near_delta_m": ((), delta_m[1],
                             attrs("largest total angle of attack at near_cm_alpha3", "degree")),
            "diverged": ((), np.int8(status[0] == DIVERGED),
                         attrs("1 if the configured case diverged (not if the solver failed)", "1")),
            "t_diverged": ((), t_div, attrs("time of divergence (NaN unless diverged)", "s")),
            "status": outcomes.trajectory_status((), status[0], "how the configured run ended"),
            "t_stop": ((), t_stop[0], attrs("time the configured run stopped (divergence or "
                                            "solver failure; NaN if it reached the end)", "s")),
            "near_status": outcomes.trajectory_status(
                (), status[1], "how the run just below the model's own threshold ended",
                skippable=True),
            "near_t_stop": ((), t_stop[1], attrs("time the run below the threshold stopped "
                                                 "(NaN if it reached the end or was not "
                                                 "made)", "s")),
            "near_reason": outcomes.reasons((), not_run[1], "why the run just below the "
                                            "threshold was not made (empty where it was)"),
            "threshold_reason": outcomes.reasons((), crit.reason[0], "why the model's own "
                                                 "threshold is NaN (empty where it is a number)"),
            **outcomes.run_log([(crit, {})], "rad-3", {}),
        },
        coords={"time": ("time", sol.sample_time, time_attrs())},
        attrs={"feature_point": spec["feature_point"], "case": slice_["study"]["case"],
               "figure": spec.get("figure", ""), "cm_alpha3": p.cm_alpha3, "wy2": p.wy2,
               "wz2": p.wz2, "initial_state": str(x0.tolist()),
               "threshold_lower": crit.lower[0], "threshold_upper": crit.upper[0],
               "integrator": "dualspin batch DOP853, rtol 1e-10, atol 1e-12",
               "max_steps": max_steps,
               "divergence_margin_rad": outcomes.DETECTION_MARGIN},
    )
    claims = ClaimSet()
    claims.add("delta_c", delta_c, "degree", note=f"sqrt(-m_z0/m_z2) with m_z0 = {p.cm_alpha:g}, "
                                                f"m_z2 = {p.cm_alpha3:g}")
    claims.add("delta_m", delta_m[0], "degree", passed=None if np.isfinite(delta_m[0]) else False,
               note=(f"{outcome}: this model's critical m_z2 at this wind is "
                     f"{crit.critical[0]:.4g} (< {p.cm_alpha3:g})" if status[0] == DIVERGED else
                     f"{outcome}: no amplitude over the window" if status[0] == FAILED else
                     f"largest total angle of attack over {duration:g} s"))
    claims.add("delta_m.near_threshold", delta_m[1], "degree",
               passed=None if np.isfinite(delta_m[1]) else False,
               note=(f"largest total angle of attack at m_z2 = {crit.bounded_side[0]:.5g}, the "
                     f"bounded end of this model's threshold bracket (delta_c there = "
                     f"{delta_c_near:.3f} deg)" if status[1] != NOT_INTEGRATED else
                     f"this model's threshold is not known: {crit.reason[0]}")
               + (f"; that run ended: solver failure at t = {t_stop[1]:.3f} s"
                  if status[1] == FAILED else ""))
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override")
