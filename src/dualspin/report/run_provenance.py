"""Where this run's outputs come from: the commits and package versions that wrote them,
the configuration hashes, when each output was written and the span of the run.

Input: :class:`~dualspin.report.inputs.ReportInputs` and the time the report is built.
Output: a :class:`RunProvenance`, plain data, no HTML.  An output without a creation
time stamp is listed without one; nothing raises.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass

from ..case_inputs import slice_sha256
from ..io.provenance import git_commit, package_versions
from .inputs import ReportInputs, created_time

__all__ = ["OutputStamp", "RunProvenance", "run_provenance", "wall_time_text", "distinct"]


@dataclass(frozen=True)
class OutputStamp:
    """One study output: its path, study, when it was written (None if it does not say)
    and the SHA-256 of its configuration slice (``—`` if it records none)."""

    path: str
    study: str
    created: dt.datetime | None
    config_sha256: str


@dataclass(frozen=True)
class RunProvenance:
    """The report's build (time, package versions, commit), the distinct commits and
    package versions of the outputs, the whole configuration's SHA-256 (None without a
    configuration) and every output's :class:`OutputStamp`, in input order."""

    built: dt.datetime
    built_with: str
    built_at_commit: str
    commits: list[str]
    versions: list[str]
    config_sha256: str | None
    outputs: list[OutputStamp]

    @property
    def first_written(self) -> dt.datetime | None:
        """When the first output that says so was written; None if none does."""
        times = [o.created for o in self.outputs if o.created is not None]
        return min(times) if times else None

    @property
    def last_written(self) -> dt.datetime | None:
        """When the last output that says so was written; None if none does."""
        times = [o.created for o in self.outputs if o.created is not None]
        return max(times) if times else None


def distinct(values) -> list[str]:
    """The non-empty ``values`` without repeats, in first-seen order."""
    return list(dict.fromkeys(v for v in values if v))


def run_provenance(inputs: ReportInputs, built: dt.datetime) -> RunProvenance:
    """The :class:`RunProvenance` of a report built at ``built`` from ``inputs``."""
    entries = inputs.datasets
    return RunProvenance(
        built, package_versions(), git_commit(),
        distinct(str(e.ds.attrs.get("git_commit", "")) for e in entries),
        distinct(str(e.ds.attrs.get("package_versions", "")) for e in entries),
        slice_sha256(inputs.config) if inputs.config else None,
        [OutputStamp(e.path, e.study, created_time(e.ds), str(e.ds.attrs.get("config_sha256", "—")))
         for e in entries])


def wall_time_text(first: dt.datetime, last: dt.datetime) -> str:
    """The wall time of the pipeline as far as the outputs' time stamps [1 s] tell it,
    with what that span leaves out."""
    span = (last - first).total_seconds()
    return (f"{span:.0f} s between the first and the last study output, from their "
            "creation time stamps (the created attribute, else the time stamp that "
            "opens history; 1-s resolution). It leaves out the run time of the "
            "first job and the figure and report jobs after the last output, so the "
            "whole run took somewhat longer. Outputs kept from an earlier run keep "
            "their own time stamps.")
