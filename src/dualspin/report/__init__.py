"""Layer 4: the self-contained HTML reproduction report.

:func:`write_report` reads the reproduction table, the figures (PNG), the study
outputs (NetCDF) and the configuration, and writes one HTML file with the images
embedded as ``data:`` URIs and the CSS inline: it opens offline, needs no scripts
and reads from phone width up (the claims turn into cards on narrow screens, each
figure opens at its full size).  Sections: the reproduction table grouped by the
paper's sections, with the reasons the outputs record for the values they could not
compute; each figure beside the paper's claim and our reading; the Hopf analysis
beside the paper's protocol; the parameters with their provenance; the calibration;
the provenance of the run.  Units and numbers are spelled one way throughout
(:mod:`dualspin.report.units`).
"""

from __future__ import annotations

import datetime as dt
import os
from pathlib import Path

from ..io import atomic_path
from . import sections
from .inputs import ReportInputs, load_inputs
from .markup import page

__all__ = ["build_report", "write_report", "ReportInputs", "load_inputs"]

TITLE = "Reproduction report: Chen, Wang & Yang (2025), Aerospace 12(8) 675"


def build_report(inputs: ReportInputs, generated: dt.datetime | None = None) -> str:
    """The report as one HTML document."""
    generated = generated or dt.datetime.now(dt.timezone.utc)
    body = "".join([
        sections.header(inputs, generated),
        sections.contents(),
        sections.reproduction(inputs),
        sections.figures(inputs),
        sections.beyond(inputs),
        sections.hopf(inputs),
        sections.parameters(inputs),
        sections.calibration(inputs),
        sections.provenance(inputs, generated),
    ])
    return page(TITLE, body)


def write_report(out: str | os.PathLike, table: str | os.PathLike, figures=(), datasets=(),
                 config: dict | None = None) -> Path:
    """Build the report from files and write it to ``out`` atomically; returns ``out``.

    A bad input raises :class:`~dualspin.io.InputError` naming the file, before anything
    is written."""
    text = build_report(load_inputs(table, figures, datasets, config))
    with atomic_path(out) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(out)
