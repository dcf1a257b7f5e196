"""The sections of the reproduction report as HTML, each built from :class:`ReportInputs`.

This module only assembles markup (with :mod:`dualspin.report.markup`, every text
escaped): what the results mean is read elsewhere, as plain data —
:mod:`~dualspin.report.tallies` (claims per verdict and per paper section),
:mod:`~dualspin.report.findings` (what each figure shows),
:mod:`~dualspin.report.trajectories` (solver failures),
:mod:`~dualspin.report.hopf_findings`, :mod:`~dualspin.report.calibration_findings`,
:mod:`~dualspin.report.parameter_blocks` and :mod:`~dualspin.report.run_provenance`.
Each function returns ready HTML; a section whose inputs are missing says so instead
of failing.  Nothing here raises on missing inputs.
"""

from __future__ import annotations

import datetime as dt

from ..case_inputs import slice_sha256
from ..io.provenance import DOI, REFERENCE
from ..model.catalog import DEFAULT_MODEL
from .calibration_findings import (calibration_outputs, fit_settings, fitted_parameters,
                                   identifiability_checks, residual_summary, residuals)
from .claims import claim_table
from .content import (FIGURE_INFO, HOPF_PROTOCOL, HOPF_RIGOROUS, VERDICT_TEXT, FigureInfo,
                      figure_info)
from .findings import FigureReading, figure_reading
from .hopf_findings import L1_NORMALISATION, hopf_claims, hopf_header, hopf_rows, hopf_sentences
from .inputs import DatasetEntry, ReportInputs
from .markup import esc, table, verdict_badge, zoomable_figure
from .parameter_blocks import ConfiguredValue, parameter_blocks
from .reasons import recorded_reasons
from .run_provenance import RunProvenance, run_provenance, wall_time_text
from .tallies import claim_groups, verdict_counts, verdict_tally
from .trajectories import solver_failures
from .units import num, unit_label
from .values import Reading

__all__ = ["SECTIONS", "header", "contents", "reproduction", "not_computed", "figures", "beyond",
           "hopf",
           "parameters", "calibration", "provenance", "number_cell"]

#: (id, heading) of the report's sections, in page order.
SECTIONS = (("reproduction", "Reproduction table"), ("figures", "Figures"),
            ("beyond", "Beyond the paper"),
            ("hopf", "The Hopf question: rigorous analysis and the paper's protocol"),
            ("parameters", "Parameters and their provenance"),
            ("calibration", "Calibration of the omitted parameters"),
            ("provenance", "Provenance of this run"))


def _section(key: str, parts: list[str]) -> str:
    """``<section id=key>`` with the heading :data:`SECTIONS` gives ``key`` around ``parts``."""
    title = dict(SECTIONS)[key]
    return f'<section id="{key}"><h2>{esc(title)}</h2>{"".join(parts)}</section>'


def _notice(text: str) -> str:
    return f'<p class="notice">{esc(text)}</p>'


def _code(text) -> str:
    return f"<code>{esc(text)}</code>"


def number_cell(reading: Reading, digits: int) -> str:
    """A value for a table cell (HTML), without its unit; where it is NaN or absent,
    "no value" and the recorded reason, muted."""
    if reading.found:
        return esc(num(reading.value, digits))
    return f'<span class="why">{esc(reading.missing_text())}</span>'


# ----------------------------------------------------------------- header

def header(inputs: ReportInputs, generated: dt.datetime) -> str:
    """Title, the paper, the verdict summary and what each verdict means."""
    counts = verdict_counts(inputs.table)
    summary = "".join(f"<li>{verdict_badge(v)} {n}</li>" for v, n in counts.items())
    legend = "".join(f"<li>{verdict_badge(v)} {esc(text)}</li>" for v, text in VERDICT_TEXT.items())
    return (
        "<header>"
        "<h1>Reproduction report: wind-induced responses of nonlinear angular motion for a "
        "dual-spin rocket</h1>"
        f'<p>{esc(REFERENCE.removesuffix(DOI).strip())} <a href="{esc(DOI)}">{esc(DOI)}</a></p>'
        f'<p class="muted">Built {esc(generated.strftime("%Y-%m-%d %H:%M UTC"))} from '
        f"{len(inputs.table)} claims, {len(inputs.figures)} figures and "
        f"{len(inputs.datasets)} study outputs.</p>"
        f'<ul class="summary" aria-label="claims per verdict">{summary}</ul>'
        f'<details><summary>What the verdicts mean</summary><ul>{legend}</ul></details>'
        "</header>")


def contents() -> str:
    """Links to the sections."""
    items = "".join(f'<li><a href="#{key}">{esc(title)}</a></li>' for key, title in SECTIONS)
    return f'<nav aria-label="contents"><h2 id="contents">Contents</h2><ol>{items}</ol></nav>'


# ----------------------------------------------------------------- reproduction table

def reproduction(inputs: ReportInputs) -> str:
    """Every claim, grouped by the paper's section (claims the paper does not list last)."""
    parts = [
             "<p>Every claim of the paper beside what the pipeline computed "
             "(<code>results/reproduction.csv</code>). Difference = reproduced − paper, "
             "relative difference in brackets. Where the paper states only a direction, its "
             "value reads negative or positive; where it states a property, the reproduced "
             "value reads as what holds, yes or no. On narrow screens each claim is a card, "
             "its verdict and both values at the top.</p>"]
    for group in claim_groups(inputs.table):
        parts.append(f'<h3 id="claims-{esc(group.number or "other")}">{esc(group.title)}</h3>'
                     f'<p class="muted">{len(group.rows)} claims: '
                     f"{esc(verdict_tally(group.rows))}</p>")
        parts.append(claim_table(group.rows))
    parts.append(not_computed(inputs))
    return _section("reproduction", parts)


def not_computed(inputs: ReportInputs) -> str:
    """Every reason the study outputs record for a value they hold as NaN (their
    ``*_reason`` variables and ``reason`` attributes), one row per output and text."""
    rows = []
    for entry in inputs.datasets:
        for reason in recorded_reasons(entry):
            where = reason.where + (f" ({reason.count} values)" if reason.count > 1 else "")
            rows.append([f"<code>{esc(entry.study)}/{esc(entry.case)}</code>",
                         esc(reason.what), esc(where), esc(reason.text)])
    head = '<h3 id="not-computed">Values the studies could not compute</h3>'
    if not inputs.datasets:
        return head + "<p>No study outputs were given to the report.</p>"
    if not rows:
        return head + ("<p>No study output records a reason for a missing value: none has "
                       "a non-empty <code>*_reason</code> variable or a <code>reason</code> "
                       "attribute. A claim without a reproduced value says why in the "
                       "table.</p>")
    return (head + "<p>A value the model cannot give (an equilibrium Newton's method does not "
            "reach, a branch lost at a fold, a threshold whose search failed) is kept as NaN "
            "with the reason in words; these are the reasons the outputs record.</p>"
            + table(("output", "what", "where", "reason"), rows, css="reasons stacked",
                    columns=("output", "what", "where", "reason")))


# ----------------------------------------------------------------- figures

def _sentences(items: list[str]) -> str:
    """A list of plain sentences as ``<ul>``."""
    return "<ul>" + "".join(f"<li>{esc(s)}</li>" for s in items) + "</ul>"


def _reading(reading: FigureReading) -> str:
    """"Our reading": the claims' tally, each deviation with its explanation, findings."""
    if len(reading.claims):
        text = (f"<p><strong>Our reading.</strong> {len(reading.claims)} claims: "
                f"{esc(reading.tally)}.")
        for claim, why in reading.deviations:
            text += f" {_code(claim)}: {esc(why)}"
        text += "</p>"
    else:
        text = "<p><strong>Our reading.</strong> No claim of the table refers to this figure.</p>"
    return text + (_sentences(reading.findings) if reading.findings else "")


def _figure_block(info: FigureInfo, inputs: ReportInputs) -> str:
    """One figure: the image, what the paper says, our reading, the claims about it."""
    name = info.name
    reading = figure_reading(info, inputs)
    paper = (f'<p class="paper-says"><strong>The paper.</strong> {esc(info.paper)}</p>'
             if info.paper else "")
    block = (f'<section id="fig-{esc(name)}"><h3>{esc(info.title)}</h3>'
             '<div class="figure-block">'
             + zoomable_figure(name, inputs.figures[name], info.title, esc(info.shows),
                               back=f"fig-{name}")
             + f'<div>{paper}<div class="our-reading">{_reading(reading)}</div></div></div>')
    if len(reading.claims):
        block += claim_table(reading.claims, caption=f"claims about {info.title.split(' — ')[0]}")
    return block + "</section>"


#: The category that opens the figures of the section "Beyond the paper".
BEYOND = "Beyond the paper"


def _is_beyond(info: FigureInfo) -> bool:
    return info.category.startswith(BEYOND)


def _drawn(inputs: ReportInputs, *, beyond: bool) -> list[str]:
    """The figures of this run, in the declared order (any unknown one last), of the
    section "Beyond the paper" or of the paper's."""
    known = [info.name for info in FIGURE_INFO]
    names = [n for n in known if n in inputs.figures] + \
        [n for n in inputs.figures if n not in known]
    return [n for n in names if _is_beyond(figure_info(n)) == beyond]


def beyond(inputs: ReportInputs) -> str:
    """The figures beyond the paper (category "Beyond the paper: ..."): each with what it
    shows, how it was computed and the checks it carries."""
    names = _drawn(inputs, beyond=True)
    parts = ["<p>Questions the paper does not ask, answered by the same engine: each figure "
             "with what it shows and how it was computed, and the checks of the pipeline "
             "against itself or against closed forms that it carries.</p>"]
    parts += [_figure_block(figure_info(name), inputs) for name in names]
    if not names:
        parts.append(_notice("This run draws no figure beyond the paper."))
    return _section("beyond", parts)


def figures(inputs: ReportInputs) -> str:
    """Each figure beside what the paper says about it and what the pipeline found."""
    parts = [
             "<p>Every figure is drawn by the pipeline from its own NetCDF outputs. Beside each: "
             "what the paper says about it, and our reading, with the claims of the table that "
             "refer to it. A figure opens at its full size when clicked, and scrolls sideways "
             "where the screen is narrower.</p>"]
    tally = solver_failures(inputs)
    if tally:
        parts.append(f'<p id="solver-failures">{esc(tally)}</p>')
    parts += [_figure_block(figure_info(name), inputs) for name in _drawn(inputs, beyond=False)]
    missing = [info for info in FIGURE_INFO
               if info.name not in inputs.figures and not _is_beyond(info)]
    if missing:
        items = "".join(f"<li>{esc(info.title)}</li>" for info in missing)
        parts.append("<h3>Figures not made in this run</h3><p>The configuration of this run "
                     f"defines no cases for these figures:</p><ul>{items}</ul>")
    return _section("figures", parts)


# ----------------------------------------------------------------- Hopf

def _hopf_table(entries: list[DatasetEntry]) -> str:
    """One row per hopf case: the Hopf point, l1, its kind, the orbits, the two ranges."""
    rows = [[esc(r.case), number_cell(r.density, 4), number_cell(r.frequency, 4),
             number_cell(r.first_lyapunov, 3),
             esc(r.kind) if r.kind else number_cell(r.criticality, 1), f"{r.orbits} ({r.stable})",
             str(r.folds), number_cell(r.amplitude_protocol, 3), number_cell(r.amplitude_long, 3)]
            for r in hopf_rows(entries)]
    return table(hopf_header(entries[0].ds), rows, numeric=(1, 2, 3, 5, 6, 7, 8))


def hopf(inputs: ReportInputs) -> str:
    """The Hopf claim of §4.3: the paper's protocol beside the rigorous analysis."""
    entries = inputs.by_study("hopf", model=DEFAULT_MODEL)
    rows = hopf_claims(inputs.table)
    parts = [
             '<div class="two-columns">'
             f"<div><h3>{esc('The paper’s protocol')}</h3><p>{esc(HOPF_PROTOCOL)}</p></div>"
             f"<div><h3>The rigorous analysis</h3><p>{esc(HOPF_RIGOROUS)}</p></div></div>"]
    if entries:
        parts.append("<h3>What the analysis finds</h3>"
                     + _sentences([s for entry in entries for s in hopf_sentences(entry)]))
        parts.append(_hopf_table(entries))
        parts.append(f"<p>{esc(L1_NORMALISATION)}</p>")
    else:
        parts.append(_notice("This run has no outputs of the hopf study, so the rigorous "
                             "analysis is not part of this report; the claims below stay "
                             "pending."))
    if len(rows):
        parts.append(claim_table(rows, caption="the Hopf claims of the reproduction table"))
    return _section("hopf", parts)


# ----------------------------------------------------------------- parameters

def _value_cells(v: ConfiguredValue) -> list[str]:
    """The cells of one configured value; a plain value has no unit, provenance or source."""
    if v.provenance is None:
        return [_code(v.name), esc(v.quantity), esc(v.value), "", "", ""]
    return [_code(v.name), esc(v.quantity), esc(v.value), esc(v.unit),
            f'<span class="provenance provenance-{esc(v.provenance)}">{esc(v.provenance)}</span>',
            esc(v.source)]


def parameters(inputs: ReportInputs) -> str:
    """The rocket, feature points and initial state from the configuration, with provenance."""
    config = inputs.config
    if not config:
        return _section("parameters", [_notice("No configuration was given to the report.")])
    parts = ["<p>Every value as the configuration gives it. Provenance: <em>paper</em> — "
             "printed in the paper (Table 1 unless the source says otherwise); "
             "<em>fitted</em> — recomputed by the calibration study against Table 3; "
             "<em>assumed</em> — not in the paper, chosen and documented. The full "
             f"configuration has SHA-256 <code>{esc(slice_sha256(config))}</code>.</p>"]
    header = ("parameter", "quantity", "value", "unit", "provenance", "source")
    for block in parameter_blocks(config):
        parts.append(f"<h3>{esc(block.title)}</h3>"
                     + table(header, [_value_cells(v) for v in block.values], numeric=(2,)))
    options = config.get("options", {})
    if options:
        parts.append("<h3>Model options</h3>" + table(
            ("option", "value"), [[_code(k), esc(v)] for k, v in options.items()]))
    return _section("parameters", parts)


# ----------------------------------------------------------------- calibration

def _fitted_table(entry: DatasetEntry) -> str:
    rows = [[_code(p.name), esc(p.quantity), number_cell(p.fitted, 6),
             number_cell(p.configured, 6), number_cell(p.refit_sd, 3),
             number_cell(p.refit_half_range, 3), esc(unit_label(p.unit))]
            for p in fitted_parameters(entry.ds)]
    return table(("parameter", "quantity", "least squares", "configured", "refit sd",
                  "refit half-range", "unit"), rows, numeric=(2, 3, 4, 5),
                 caption="fitted parameters; spread from refits on tables perturbed "
                         "within their rounding")


def _residual_tables(entry: DatasetEntry) -> str:
    found = residuals(entry.ds)
    rms, largest = residual_summary(found)
    rows = [[_code(r.entry), esc(num(r.paper, 6)), esc(num(r.model, 6)),
             esc(num(r.residual, 3, signed=True)), "yes" if r.used else "no (excluded)"]
            for r in found]
    return (f"<p>Residuals (model − Table 3, real parts in {unit_label('s-1')}, "
            f"imaginary parts in {unit_label('rad s-1')}): root mean square over the "
            f"fitted entries {esc(num(rms, 3))}, largest |residual| {esc(num(largest, 3))}.</p>"
            + table(("Table 3 entry", "paper", "model", "residual", "used in fit"), rows,
                    numeric=(1, 2, 3)))


def _check_table(entry: DatasetEntry) -> str:
    rows = [[_code(c.name), number_cell(c.value, 6), number_cell(c.configured, 6),
             number_cell(c.refit_sd, 3)] for c in identifiability_checks(entry.ds)]
    return table(("freed parameter", "free-fit value", "configured", "refit sd"), rows,
                 numeric=(1, 2, 3),
                 caption="identifiability checks: refits with one more parameter "
                         "free, which should land on the configured value")


def _calibration_case(entry: DatasetEntry) -> str:
    """The tables of one calibration output that it has the variables for."""
    ds = entry.ds
    parts = [f"<h3>Case {esc(entry.case)}</h3>"]
    if "fitted" in ds.variables:
        parts.append(_fitted_table(entry))
    if "residual" in ds.variables:
        parts.append(_residual_tables(entry))
    if "check_value" in ds.variables:
        parts.append(_check_table(entry))
    settings = fit_settings(ds)
    if settings:
        parts.append(f'<p class="muted">{esc(settings)}</p>')
    return "".join(parts)


def calibration(inputs: ReportInputs) -> str:
    """The least-squares fit of the parameters the paper omits, its residuals and checks."""
    entries = calibration_outputs(inputs)
    parts = [
             "<p>The paper omits the rocket's mass and reference length; the calibration study "
             "recomputes them by least squares on the eigenvalues of Table 3.</p>"]
    if not entries:
        return _section("calibration", parts + [_notice("This run has no calibration output.")])
    return _section("calibration", parts + [_calibration_case(entry) for entry in entries])


# ----------------------------------------------------------------- provenance

def _stamp(time: dt.datetime | None, fmt: str = "%Y-%m-%d %H:%M:%S UTC") -> str:
    return esc(time.strftime(fmt)) if time is not None else "—"


def _provenance_rows(run: RunProvenance) -> list[list[str]]:
    """The rows of the provenance table: build, outputs, hashes, the span of the run."""
    rows = [["report built", _stamp(run.built)],
            ["report built with", f"{_code(run.built_with)}, commit {_code(run.built_at_commit)}"],
            ["git commit of the outputs", "<br>".join(map(_code, run.commits)) or "—"],
            ["package versions of the outputs", "<br>".join(map(_code, run.versions)) or "—"],
            ["configuration SHA-256",
             f"{_code(run.config_sha256)} (whole configuration); each output carries the hash "
             "of its own slice, listed below" if run.config_sha256 else "no configuration given"],
            ["study outputs", str(len(run.outputs))]]
    first, last = run.first_written, run.last_written
    if first is None or last is None:
        return rows + [["pipeline wall time", "unknown: no output carries a creation time stamp"]]
    return rows + [["first output written", _stamp(first)], ["last output written", _stamp(last)],
                   ["pipeline wall time", esc(wall_time_text(first, last))]]


def provenance(inputs: ReportInputs, generated: dt.datetime) -> str:
    """Commit, packages, configuration hashes, dates and the span of the run."""
    run = run_provenance(inputs, generated)
    parts = [table(("item", "value"), _provenance_rows(run))]
    if run.outputs:
        detail = [[_code(o.path), esc(o.study), _stamp(o.created, "%Y-%m-%d %H:%M:%S"),
                   _code(o.config_sha256)] for o in run.outputs]
        parts.append("<details><summary>Every output with its configuration hash</summary>"
                     + table(("file", "study", "created [UTC]", "config_sha256"), detail)
                     + "</details>")
    return _section("provenance", parts)
