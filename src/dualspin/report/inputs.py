"""What the report is built from: the reproduction table, the figure images, the study
Datasets and the configuration, read and checked once.

Every input but the table is optional: a run with few studies gives a report that
says what is missing.  Errors name the file.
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

from .. import config as cfg
from ..io import read_dataset
from ..paper import paper_claims
from .markup import png_size

__all__ = ["DatasetEntry", "ReportInputs", "load_inputs", "read_table", "created_time",
           "TEXT_COLUMNS", "NUMBER_COLUMNS"]

TEXT_COLUMNS = ("claim", "unit", "tolerance", "verdict", "note", "expect", "statement")
NUMBER_COLUMNS = ("paper", "reproduced", "abs_diff", "rel_diff")
REQUIRED_COLUMNS = ("claim", "verdict")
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

    def by_study(self, study: str) -> list[DatasetEntry]:
        """The outputs of one study, in input order."""
        return [d for d in self.datasets if d.study == study]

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
    every claim joined on (``section``, empty for claims the paper does not list)."""
    try:
        table = pd.read_csv(path, dtype={c: str for c in TEXT_COLUMNS}, keep_default_na=False,
                            na_values={c: ["", "nan", "NaN"] for c in NUMBER_COLUMNS})
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: the reproduction table is empty") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"{path}: the reproduction table lacks columns {', '.join(missing)}")
    for column in TEXT_COLUMNS:
        if column not in table.columns:
            table[column] = ""
    for column in NUMBER_COLUMNS:
        table[column] = pd.to_numeric(table[column], errors="coerce") \
            if column in table.columns else np.nan
    sections = paper_claims()["section"].astype(str)
    table["section"] = [sections.get(c, "") for c in table["claim"]]
    return table


def _study_of(path: Path, ds: xr.Dataset) -> str:
    """The study of an output: its folder (``results/<study>/<case>.nc``), else its contents."""
    if path.parent.name in cfg.STUDIES:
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
    data = Path(path).read_bytes()
    png_size(data, os.fspath(path))
    return data


def load_inputs(table: str | os.PathLike, figures=(), datasets=(),
                config: dict | None = None) -> ReportInputs:
    """Read the table, the PNG figures (named by file stem: ``fig6.png`` -> ``fig6``) and
    the NetCDF outputs.  Raises FileNotFoundError or ValueError naming the bad file."""
    images = {}
    for path in figures:
        name = Path(path).stem
        if name in images:
            raise ValueError(f"{path}: a second figure named {name!r}")
        images[name] = _read_png(path)
    entries = []
    for path in datasets:
        path = Path(path)
        try:
            ds = read_dataset(path)
        except (OSError, ValueError) as exc:
            if isinstance(exc, FileNotFoundError):
                raise
            raise ValueError(f"{path}: not a readable NetCDF file ({exc})") from None
        entries.append(DatasetEntry(os.fspath(path), _study_of(path, ds),
                                    str(ds.attrs.get("case", path.stem)), ds))
    return ReportInputs(read_table(table), images, entries, config)
