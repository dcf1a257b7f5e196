"""How every integrated trajectory of a study ended, as NetCDF variables.

Each study that integrates trajectories keeps, per trajectory, an int8 status with
the CF attributes ``flag_values`` and ``flag_meanings`` (CF conventions §3.5) and the
attribute ``status_of = "trajectory"``, so that a reader can count the outcomes of
any output without knowing its layout:

* plain trajectories: ``0 reached_end``, ``1 diverged`` (the total angle of attack
  crossed the divergence bound, or the state became non-finite), ``2 failed`` (the
  solver stopped with a finite state inside the bound: step size underflow or
  ``max_steps`` step attempts; see :mod:`dualspin.engine.outcomes`), and, in the
  variables of runs whose parameters may come from an earlier search,
  ``3 not_integrated`` (a parameter or the initial state was not finite, so the run
  was not made: :func:`dualspin.studies.common.integrate_finite`);
* projection sequences: the class of the motion, ``0 settled``, ``1 oscillating``,
  ``2 diverged``, ``3 failed``.

Each code is defined once, here (the integrator's three come from
:mod:`dualspin.engine.outcomes`): a trajectory status never gives one integer two
meanings, and its ``flag_meanings`` list every code the variable can hold.  Beside it
the time of the stop [s] (NaN where the run reached its end or was not made).
Thresholds add their own outcome (``status_of = "threshold"``: ``0 bracketed``,
``1 no_change``, ``2 failed``) and a reason string wherever the value is NaN.

The optional study setting ``max_steps`` (an integer ≥ 1) bounds the step attempts
of every trajectory of the study; without it the integrator's default holds.

Where divergence is detected
----------------------------
Eq. 17 divides by cos δ1 and cos δ2 (``docs/model.md``): it is singular where |δ1| or
|δ2| reaches 90°, and there the total angle of attack arccos(cos δ1 cos δ2) is 90°.
A motion that runs away therefore *reaches* a divergence bound of 90° but cannot
cross it: the solver stalls on it, its step size underflowing within about 1e-10 rad
of the bound, which is a solver failure by the integrator's rules.  The studies
therefore hand the integrator the bound less :data:`DETECTION_MARGIN` (1e-6 rad,
6e-5°, four orders of magnitude wider than the stalls): reaching the bound is then
the integrator's own divergence stop, located on the dense output, and a failure
anywhere else stays a failure.
"""

from __future__ import annotations

from numbers import Integral

import numpy as np

from .. import case_inputs
from ..engine.outcomes import DEFAULT_MAX_STEPS, DIVERGED, FAILED, REACHED_END, STOP_MEANINGS
from ..engine.thresholds import ThresholdBracket

__all__ = ["REACHED_END", "DIVERGED", "FAILED", "NOT_INTEGRATED", "TRAJECTORY_MEANINGS",
           "TRAJECTORY_FLAGS", "SKIPPABLE_TRAJECTORY_FLAGS", "THRESHOLD_MEANINGS",
           "DETECTION_MARGIN", "max_steps", "detection_bound", "trajectory_status", "stop_time",
           "threshold_status", "reasons", "run_log"]

#: How far below ``divergence_bound`` the integrator stops a run as divergent [rad].
DETECTION_MARGIN = 1e-6
#: Status of a run that was not made: its parameter vector or initial state is not
#: finite (the integrator's own codes are 0 reached_end, 1 diverged, 2 failed).
NOT_INTEGRATED = len(STOP_MEANINGS)
#: Meaning of each trajectory status, indexed by its code (CF ``flag_meanings`` order).
TRAJECTORY_MEANINGS = (*STOP_MEANINGS, "not_integrated")


def _flags(meanings: tuple[str, ...], status_of: str) -> dict:
    return {"flag_values": np.arange(len(meanings), dtype=np.int8),
            "flag_meanings": " ".join(meanings), "status_of": status_of}


#: CF flag attributes of a plain trajectory's status (a run that is always made).
TRAJECTORY_FLAGS = _flags(STOP_MEANINGS, "trajectory")
#: The same for a run that is not made when its inputs are not finite.
SKIPPABLE_TRAJECTORY_FLAGS = _flags(TRAJECTORY_MEANINGS, "trajectory")
#: Outcome of a threshold search, by code.
BRACKETED, NO_CHANGE, SEARCH_FAILED = 0, 1, 2
THRESHOLD_MEANINGS = ("bracketed", "no_change", "failed")


def max_steps(slice_: dict) -> int:
    """The study's optional ``max_steps`` setting (step attempts per trajectory)."""
    value = slice_["study"]["settings"].get("max_steps", DEFAULT_MAX_STEPS)
    if isinstance(value, bool) or not isinstance(value, Integral) or value < 1:
        raise case_inputs.ConfigError(f"config key 'studies.{slice_['study']['name']}.max_steps' = "
                              f"{value!r}: must be an integer >= 1 (step attempts per "
                              "trajectory)")
    return int(value)


def detection_bound(slice_: dict) -> float:
    """The total angle of attack [rad] at which a run is stopped as divergent:
    ``divergence_bound`` less :data:`DETECTION_MARGIN` (see the module notes)."""
    return case_inputs.divergence_bound(slice_) - DETECTION_MARGIN


def attrs(long_name: str, units: str) -> dict[str, str]:
    """NetCDF variable attributes (``studies.common`` re-exports this)."""
    return {"long_name": long_name, "units": units}


def trajectory_status(dims, status, long_name: str, *, skippable: bool = False) -> tuple:
    """A Dataset variable: trajectory status codes with their flag attributes.

    ``skippable`` marks a run that may not have been made (:data:`NOT_INTEGRATED`);
    a status that holds that code gets its meaning in any case.
    """
    status = np.asarray(status, np.int8)
    skipped = skippable or bool(np.any(status == NOT_INTEGRATED))
    flags = SKIPPABLE_TRAJECTORY_FLAGS if skipped else TRAJECTORY_FLAGS
    return (dims, status, {**attrs(long_name, "1"), **flags})


def stop_time(dims, status, final_time, long_name: str = "time the integration stopped "
              "(divergence or solver failure; NaN if it reached the end)") -> tuple:
    """A Dataset variable: ``final_time`` [s] where the run stopped early, NaN elsewhere."""
    status = np.asarray(status)
    return (dims, np.where(status != REACHED_END, final_time, np.nan), attrs(long_name, "s"))


def threshold_status(dims, bracketed, failed, long_name: str) -> tuple:
    """A Dataset variable: the outcome of threshold searches from their
    :class:`~dualspin.engine.thresholds.ThresholdBracket` ``bracketed`` and ``failed``."""
    failed, bracketed = np.asarray(failed, bool), np.asarray(bracketed, bool)
    code = np.where(failed, SEARCH_FAILED,
                    np.where(bracketed, BRACKETED, NO_CHANGE)).astype(np.int8)
    return (dims, code, {**attrs(long_name, "1"), **_flags(THRESHOLD_MEANINGS, "threshold")})


def reasons(dims, values, long_name: str) -> tuple:
    """A Dataset variable of strings (``""`` where there is nothing to say)."""
    return (dims, np.asarray(values, dtype=object).astype(str).astype(object),
            attrs(long_name, "1"))


def run_log(parts: list[tuple[ThresholdBracket, dict[str, np.ndarray]]], value_units: str,
            label_names: dict[str, str], value_comment: str = "") -> dict[str, tuple]:
    """Every run of the given threshold searches as variables over the dimension ``run``.

    ``parts`` pairs each search with per-problem labels (name -> (K,) array, indexed by
    the run's problem); ``label_names`` gives each label's long name.  Variables:
    ``run_value`` [``value_units``, a UDUNITS string; ``value_comment``, if given,
    becomes its ``comment``], ``run_end_time`` [s], ``run_status`` (flags),
    ``run_t_stop`` [s] and ``run_<label>``.
    """
    value, end, status, t_stop = [], [], [], []
    labels: dict[str, list] = {name: [] for name in label_names}
    for bracket, per_problem in parts:
        value.append(bracket.probe_value)
        end.append(np.full(bracket.probe_value.size, bracket.t_end))
        status.append(bracket.probe_status)
        t_stop.append(bracket.probe_time)
        for name in label_names:
            labels[name].append(np.asarray(per_problem[name])[bracket.probe_problem])
    def join(arrays, dtype=float):
        return np.concatenate(arrays).astype(dtype) if arrays else np.zeros(0, dtype)

    value_attrs = attrs("value of the swept parameter", value_units)
    if value_comment:
        value_attrs["comment"] = value_comment
    out = {"run_value": ("run", join(value), value_attrs),
           "run_end_time": ("run", join(end), attrs("end time of the run", "s")),
           "run_status": trajectory_status("run", join(status, np.int8),
                                           "how the run of the threshold search ended"),
           "run_t_stop": ("run", join(t_stop), attrs("time the run stopped (divergence or "
                                                     "solver failure; NaN if it reached the "
                                                     "end)", "s"))}
    for name, long_name in label_names.items():
        arrays = labels[name]
        data = np.concatenate(arrays) if arrays else np.zeros(0)
        if data.dtype.kind in "OUS":
            out[f"run_{name}"] = reasons("run", data, long_name)
        else:
            out[f"run_{name}"] = ("run", data, attrs(long_name, "1"))
    return out

