"""Solver failures counted per study: how many of the trajectories each study integrated
the solver could not finish (step size underflow, ``max_steps``).

A failed run is neither bounded nor divergent motion and is never counted as a
divergence (``docs/protocols.md``, 'Divergence').  The counts are read from the
trajectory status variables of the outputs: the CF flag variables with the attribute
``status_of = "trajectory"`` (flag ``failed``; ``not_integrated`` marks entries that were
never run).  Output: plain numbers and one plain sentence, no HTML.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..io import flag_codes
from .inputs import ReportInputs

__all__ = ["TRAJECTORY_STUDIES", "trajectory_counts", "solver_failures"]

#: The studies that integrate trajectories, in the order of the pipeline.
TRAJECTORY_STUDIES = ("phase_trajectories", "projection_sequence", "threshold",
                      "critical_trajectory", "hopf")


def trajectory_counts(ds: xr.Dataset) -> tuple[int, int] | None:
    """(failed, integrated) over the trajectory status variables of one output; None if
    it has none."""
    found, failed, total = False, 0, 0
    for var in ds.variables.values():
        if var.attrs.get("status_of") != "trajectory":
            continue
        found = True
        codes = flag_codes(var)
        values = np.asarray(var.values).ravel()
        integrated = values != codes["not_integrated"] if "not_integrated" in codes \
            else np.ones(values.size, bool)
        total += int(integrated.sum())
        failed += int((values == codes["failed"]).sum()) if "failed" in codes else 0
    return (failed, total) if found else None


def _study_failures(inputs: ReportInputs, study: str) -> str:
    """``threshold: 0 of 12 trajectories``; ``not recorded`` where no output of the
    study keeps a status."""
    counts = [trajectory_counts(d.ds) for d in inputs.by_study(study)]
    known = [c for c in counts if c is not None]
    if not known:
        return f"{study}: not recorded"
    failed, total = sum(c[0] for c in known), sum(c[1] for c in known)
    text = f"{study}: {failed} of {total} trajectories"
    if len(known) < len(counts):
        text += f" ({len(counts) - len(known)} output(s) without a record)"
    return text


def solver_failures(inputs: ReportInputs) -> str:
    """One sentence: per study, how many of its trajectories the solver could not finish
    (zero stated as zero; "not recorded" for outputs that keep no status); the studies
    of :data:`TRAJECTORY_STUDIES` in that order, then any other with a status, by name.
    ``""`` when no output is of such a study."""
    studies = [s for s in TRAJECTORY_STUDIES if inputs.by_study(s)]
    studies += sorted({d.study for d in inputs.datasets if d.study not in studies
                       and trajectory_counts(d.ds) is not None})
    parts = [_study_failures(inputs, study) for study in studies]
    if not parts:
        return ""
    return ("Solver failures (runs the integrator could not finish, for step size underflow "
            "or max_steps; counted apart from divergence, as neither bounded nor divergent "
            "motion), per study: " + "; ".join(parts) + ".")
