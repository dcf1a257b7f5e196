"""What the report is built from: the reproduction table, the figure images, the study
Datasets and the configuration, read and checked once.

Every input but the table is optional: a run with few studies gives a report that
says what is missing.  A bad input raises :class:`~dualspin.io.InputError` naming the
file: a table lacking any of its columns (:data:`REQUIRED_COLUMNS`), a figure that is
not a PNG image, an output that is not a readable NetCDF file.
"""

from __future__ import annotations

import datetime as dt
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from .. import reproduction
from ..io import InputError, read_dataset
from ..model.catalog import DEFAULT_MODEL
from ..paper import paper_claims
from ..studies.catalog import study_catalog
from .markup import png_size

__all__ = ["DatasetEntry", "ReportInputs", "load_inputs", "read_table", "created_time",
           "units_of", "TEXT_COLUMNS", "NUMBER_COLUMNS"]

TEXT_COLUMNS = reproduction.TEXT_COLUMNS
NUMBER_COLUMNS = reproduction.NUMBER_COLUMNS
#: The report shows every column of the table: all are required (claim and verdict
#: first, so that a table with neither says so first).
REQUIRED_COLUMNS = ("claim", "verdict", *(c for c in reproduction.COLUMNS
                                          if c not in ("claim", "verdict")))
_STAMP = re.compile(r"^\s*(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")


@dataclass
class DatasetEntry:
    """One study output: its path, study (folder name), case and contents."""

    path: str
    study: str
    case: str
    ds: xr.Dataset

    @property
    def figures(self) -> tuple[str, ...]:
        """The figures the output is drawn in (its ``figure`` attribute: a name or a list)."""
        value = self.ds.attrs.get("figure", "")
        names = [value] if isinstance(value, str) else list(np.atleast_1d(value))
        return tuple(str(n).strip() for n in names if str(n).strip())


@dataclass
class ReportInputs:
    """The report's inputs; ``table`` has one row per claim and a ``section`` column."""

    table: pd.DataFrame
    figures: dict[str, bytes] = field(default_factory=dict)
    datasets: list[DatasetEntry] = field(default_factory=list)
    config: dict | None = None

    def by_study(self, study: str, model: str | None = None) -> list[DatasetEntry]:
        """The outputs of one study, in input order; with ``model``, only those of that
        model (their ``model`` attribute; ``rocket4`` where there is none)."""
        return [d for d in self.datasets if d.study == study
                and (model is None or d.ds.attrs.get("model", DEFAULT_MODEL) == model)]

    def claim_sources(self) -> dict[str, DatasetEntry]:
        """Claim id -> the output that computed it."""
        out = {}
        for entry in self.datasets:
            if "claim" in entry.ds.coords:
                for claim in np.atleast_1d(entry.ds["claim"].values):
                    out.setdefault(str(claim), entry)
        return out


def read_table(path: str | os.PathLike) -> pd.DataFrame:
    """The reproduction table (``results/reproduction.csv``) with the paper section of
    every claim joined on (``section``, empty for claims the paper does not list).

    Raises :class:`InputError` naming ``path`` if the table is missing, empty, not CSV
    or lacks any of :data:`REQUIRED_COLUMNS`."""
    table = reproduction.read_table(path, REQUIRED_COLUMNS)
    sections = paper_claims()["section"].astype(str)
    table["section"] = [sections.get(c, "") for c in table["claim"]]
    return table


def units_of(ds: xr.Dataset, name: str) -> str:
    """The CF unit string of variable ``name`` of an output (``""`` if it has none or
    names another variable for it, as ``see claim_unit``).

    Every unit the report prints from an output is read here, and printed by
    :func:`dualspin.report.units.unit_label`."""
    if name not in ds.variables:
        return ""
    units = str(ds[name].attrs.get("units", "")).strip()
    return "" if units.startswith("see ") else units


def _study_of(path: Path, ds: xr.Dataset) -> str:
    """The study of an output: its folder (``results/<study>/<case>.nc``), else its contents."""
    if path.parent.name in study_catalog():
        return path.parent.name
    checks = (("calibration", ("fitted", "residual")), ("hopf", ("hopf_density",)),
              ("projection_sequence", ("projection",)), ("threshold", ("critical",)),
              ("critical_trajectory", ("delta_c",)))
    for study, names in checks:
        if all(n in ds.variables for n in names):
            return study
    return path.parent.name


def created_time(ds: xr.Dataset) -> dt.datetime | None:
    """When an output was written: its ``created`` attribute, else the time stamp that
    opens its ``history``; None if neither parses."""
    for text in (ds.attrs.get("created"), ds.attrs.get("history")):
        if not text:
            continue
        m = _STAMP.match(str(text))
        if m:
            return dt.datetime.strptime(m[1], "%Y-%m-%dT%H:%M:%SZ").replace(tzinfo=dt.timezone.utc)
    return None


def _read_png(path: str | os.PathLike) -> bytes:
    """The bytes of a PNG figure; :class:`InputError` naming ``path`` if it is none."""
    name = os.fspath(path)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError(f"{name}: no such file") from None
    except OSError as exc:
        raise InputError(f"{name}: cannot be read ({exc.strerror or exc})") from None
    try:
        png_size(data, name)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    return data


def load_inputs(table: str | os.PathLike, figures=(), datasets=(),
                config: dict | None = None) -> ReportInputs:
    """Read the table, the PNG figures (named by file stem: ``fig6.png`` -> ``fig6``) and
    the NetCDF outputs.  Raises :class:`InputError` naming the bad file."""
    images = {}
    for path in figures:
        name = Path(path).stem
        if name in images:
            raise InputError(f"{path}: a second figure named {name!r}")
        images[name] = _read_png(path)
    entries = []
    for path in datasets:
        path = Path(path)
        ds = read_dataset(path)
        entries.append(DatasetEntry(os.fspath(path), _study_of(path, ds),
                                    str(ds.attrs.get("case", path.stem)), ds))
    return ReportInputs(read_table(table), images, entries, config)
