"""The sections of the reproduction report, each built from :class:`ReportInputs`.

Each function returns ready HTML (every text escaped).  A section whose inputs are
missing says so instead of failing.
"""

from __future__ import annotations

import datetime as dt
import math
import re

import numpy as np
import pandas as pd
import xarray as xr

from ..io import flag_codes, scalar_value
from .. import config as cfg
from ..figures.labels import FIELD_SYMBOLS, case_wind, symbol_tex
from ..io.provenance import DOI, REFERENCE, git_commit, package_versions
from ..model import FIELD_SPECS
from .claims import CLAIM_HEADER, claim_table, explanation
from .content import (FIGURE_INFO, HOPF_PROTOCOL, HOPF_RIGOROUS, SECTION_TITLES, VERDICT_TEXT,
                      FigureInfo, figure_info, section_key)
from .inputs import DatasetEntry, ReportInputs, created_time, units_of
from .markup import esc, table, verdict_badge, zoomable_figure
from .reasons import reason_for, recorded_reasons
from .units import num, plain_text, unit_label, with_unit

__all__ = ["header", "contents", "reproduction", "figures", "hopf", "parameters",
           "calibration", "provenance", "solver_failures", "not_computed", "explanation",
           "claim_table", "CLAIM_HEADER", "VERDICTS"]

VERDICTS = ("reproduced", "deviates", "recorded", "pending")
NOT_IN_PAPER = "Computed by the pipeline, not claims of the paper"
SECTIONS = (("reproduction", "Reproduction table"), ("figures", "Figures"),
            ("hopf", "The Hopf question: rigorous analysis and the paper's protocol"),
            ("parameters", "Parameters and their provenance"),
            ("calibration", "Calibration of the omitted parameters"),
            ("provenance", "Provenance of this run"))


def _plain_symbol(text: str) -> str:
    """A mathtext symbol as plain text for HTML: ``$w_{y2}$`` -> ``w_y2``, ``$\\rho$`` -> ``ρ``."""
    text = text.strip("$").replace(r"\rho", "ρ").replace(r"\delta", "δ")
    return re.sub(r"_\{([^}]*)\}", r"_\1", text)


def _section(index: int, parts: list[str]) -> str:
    """``<section id=key>`` with the heading of :data:`SECTIONS` [index] around ``parts``."""
    key, title = SECTIONS[index]
    return f'<section id="{key}"><h2>{esc(title)}</h2>{"".join(parts)}</section>'


def _deg(value, digits: int = 4) -> str:
    """An angle as ``25.6°``, or ``—`` if missing."""
    return with_unit(num(value, digits), "deg")


def _value(ds: xr.Dataset, name: str, digits: int = 4, index: dict | None = None) -> str:
    """Value ``name`` of an output with its unit (text), or, where it is NaN, "no value"
    with the reason the output records for it."""
    if name not in ds.variables:
        return "—"
    var = ds[name].isel({d: i for d, i in (index or {}).items() if d in ds[name].dims})
    value = float(np.asarray(var.values, float).ravel()[0]) if var.size == 1 else math.nan
    if math.isfinite(value):
        return with_unit(num(value, digits), units_of(ds, name))
    why = reason_for(ds, name, index)
    return f"no value: {why}" if why else "no value"


def _notice(text: str) -> str:
    return f'<p class="notice">{esc(text)}</p>'


# ----------------------------------------------------------------- header

def verdict_counts(table: pd.DataFrame) -> dict[str, int]:
    """Number of claims per verdict, the four known verdicts first."""
    counts = table["verdict"].value_counts().to_dict()
    ordered = {v: int(counts.pop(v, 0)) for v in VERDICTS}
    return {**ordered, **{str(k): int(v) for k, v in counts.items()}}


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

def _section_number(section: str) -> str:
    number = section.split(" ", 1)[0] if section else ""
    return number if re.fullmatch(r"\d+(\.\d+)*", number) else ""


def reproduction(inputs: ReportInputs) -> str:
    """Every claim, grouped by the paper's section (claims the paper does not list last)."""
    t = inputs.table
    numbers = [_section_number(s) for s in t["section"]]
    groups: dict[str, list[int]] = {}
    for i, number in enumerate(numbers):
        groups.setdefault(number, []).append(i)
    order = sorted((n for n in groups if n), key=lambda n: section_key(n)) + \
        ([""] if "" in groups else [])
    parts = [
             "<p>Every claim of the paper beside what the pipeline computed "
             "(<code>results/reproduction.csv</code>). Difference = reproduced − paper, "
             "relative difference in brackets. Where the paper states only a direction, its "
             "value reads negative or positive; where it states a property, the reproduced "
             "value reads as what holds, yes or no. On narrow screens each claim is a card, "
             "its verdict and both values at the top.</p>"]
    for number in order:
        title = SECTION_TITLES.get(number, f"§{number}") if number else NOT_IN_PAPER
        rows = t.iloc[groups[number]]
        counts = rows["verdict"].value_counts().to_dict()
        tally = ", ".join(f"{n} {v}" for v, n in counts.items())
        parts.append(f'<h3 id="claims-{esc(number or "other")}">{esc(title)}</h3>'
                     f'<p class="muted">{len(rows)} claims: {esc(tally)}</p>')
        parts.append(claim_table(rows))
    parts.append(not_computed(inputs))
    return _section(0, parts)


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

def _figure_claims(info: FigureInfo, inputs: ReportInputs) -> pd.DataFrame:
    """The claims about a figure: by the paper's section (or id) and by the outputs drawn."""
    t = inputs.table
    pattern = re.compile(info.claims)
    sources = inputs.claim_sources()
    keep = []
    for _, row in t.iterrows():
        claim, section = str(row["claim"]), str(row["section"])
        source = sources.get(claim)
        by_output = not section and source is not None and bool(set(source.figures) & set(info.figures))
        keep.append(bool(pattern.search(section) or pattern.search(claim) or by_output))
    return t[keep]


def _sequence_findings(entry: DatasetEntry) -> str:
    """What a projection sequence shows: where its class changes, how many runs diverged."""
    ds = entry.ds
    parameter = str(ds.attrs.get("parameter", ""))
    symbol = _plain_symbol(symbol_tex(str(ds.attrs.get("parameter_symbol", "")))
                           or FIELD_SYMBOLS.get(parameter, (parameter,))[0])
    units = units_of(ds, "value")
    values = ds["value"].values.astype(float) if "value" in ds.variables else np.zeros(0)
    meanings = str(ds["status"].attrs.get("flag_meanings", "settled oscillating diverged")).split() \
        if "status" in ds.variables else []

    def name(c):
        return meanings[int(c)] if 0 <= int(c) < len(meanings) else str(c)

    text = f"{entry.case}: "
    lower = np.atleast_1d(ds["transition_lower"].values) if "transition_lower" in ds.variables \
        else np.zeros(0)
    if lower.size:
        upper = np.atleast_1d(ds["transition_upper"].values)
        start = np.atleast_1d(ds.get("transition_from", xr.DataArray(np.full(lower.size, -1))).values)
        end = np.atleast_1d(ds.get("transition_to", xr.DataArray(np.full(lower.size, -1))).values)
        changes = [f"{name(a)} → {name(b)} between {symbol} = {num(lo, 5)} and "
                   f"{with_unit(num(hi, 5), units)}" for lo, hi, a, b in zip(lower, upper, start, end)]
        text += "; ".join(changes)
    elif values.size:
        text += (f"no change of class for {symbol} from {num(values.min(), 4)} to "
                 f"{with_unit(num(values.max(), 4), units)}")
    else:
        text += "no values"
    if "status" in ds.variables and values.size:
        codes = flag_codes(ds["status"])
        status = np.asarray(ds["status"].values)
        n_div = int((status == codes["diverged"]).sum()) if "diverged" in codes else 0
        text += f"; {n_div} of {values.size} runs diverged"
        if "failed" in codes:
            text += (f", {int((status == codes['failed']).sum())} failed (the solver could not "
                     "finish them: neither bounded nor divergent)")
    return text + "."


def _threshold_findings(entry: DatasetEntry) -> list[str]:
    """One sentence per threshold variant: the critical value, its bracket and spread."""
    ds = entry.ds
    out = []
    for i in range(ds.sizes.get("variant", 0)):
        label = str(ds["variant_label"].values[i]) if "variant_label" in ds.variables else f"variant {i}"
        swept = str(ds["swept"].values[i]) if "swept" in ds.variables else ""
        symbol = _plain_symbol(FIELD_SYMBOLS.get(swept, (swept,))[0]) or "critical value"
        critical = _value(ds, "critical", 5, {"variant": i})
        if critical.startswith("no value"):
            why = reason_for(ds, "critical", {"variant": i})
            text = f"{label}: critical {symbol} not found" + (f": {why}" if why else "")
        else:
            text = f"{label}: critical {symbol} = {critical}"
        if "critical_lower" in ds.variables and "critical_upper" in ds.variables:
            text += (f" (bracket {num(ds['critical_lower'].values[i], 5)} – "
                     f"{num(ds['critical_upper'].values[i], 5)}")
            if "end_time" in ds.variables:
                text += f", end time {num(ds['end_time'].values[i], 4)} s"
            text += ")"
        if "critical_by_sign" in ds.variables:
            signs = np.asarray(ds["critical_by_sign"].isel(variant=i).values, float)
            found = signs[np.isfinite(signs)]
            if found.size:
                text += (f"; over the {found.size} sign patterns of the initial state "
                         f"{num(found.min(), 5)} – {num(found.max(), 5)}")
            if found.size < signs.size:
                why = reason_for(ds, "critical_by_sign", {"variant": i})
                text += (f"; {signs.size - found.size} of {signs.size} sign patterns without a "
                         "value" + (f": {why}" if why else ""))
        out.append(text + ".")
    return out


def _critical_findings(entry: DatasetEntry) -> str:
    ds = entry.ds
    dc, dm = scalar_value(ds, "delta_c"), scalar_value(ds, "delta_m")
    text = f"{entry.case}: δc = {_value(ds, 'delta_c')}, δm = {_deg(dm)}"
    if math.isfinite(dc) and math.isfinite(dm) and dc:
        text += f" (δm/δc = {dm / dc:.3f})"
    t_div = scalar_value(ds, "t_diverged")
    if math.isfinite(t_div):
        text += f"; the run diverged at t = {num(t_div, 3)} s"
    elif "status" in ds.variables and flag_codes(ds["status"]).get("failed") == \
            int(np.asarray(ds["status"].values).ravel()[0]):
        text += (f"; the solver could not finish the run (stopped at t = "
                 f"{num(scalar_value(ds, 't_stop'), 3)} s)")
    elif not math.isfinite(dm) and reason_for(ds, "delta_m"):
        text += f" ({reason_for(ds, 'delta_m')})"
    near_c, near_m = scalar_value(ds, "near_delta_c"), scalar_value(ds, "near_delta_m")
    if math.isfinite(near_c) or math.isfinite(near_m):
        text += (f"; just below this model's own threshold (m_z2 = "
                 f"{num(scalar_value(ds, 'near_cm_alpha3'), 5)}): δc = {_deg(near_c)}, "
                 f"δm = {_deg(near_m)}")
    elif "near_delta_m" in ds.variables or "threshold_reason" in ds.variables:
        why = reason_for(ds, "near_delta_m") or reason_for(ds, "near_cm_alpha3")
        if why:
            text += f"; no run just below this model's own threshold: {why}"
    return text + "."


#: The studies that integrate trajectories, in the order of the pipeline.
TRAJECTORY_STUDIES = ("phase_trajectories", "projection_sequence", "threshold",
                      "critical_trajectory", "hopf")


def _trajectory_counts(ds: xr.Dataset) -> tuple[int, int] | None:
    """(failed, integrated) over the trajectory status variables of one output (those
    with ``status_of = "trajectory"``); None if it records none."""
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


def solver_failures(inputs: ReportInputs) -> str:
    """One sentence: per study, how many of its trajectories the solver could not finish
    (zero stated as zero; "not recorded" for outputs that keep no status)."""
    studies = [s for s in TRAJECTORY_STUDIES if inputs.by_study(s)]
    studies += sorted({d.study for d in inputs.datasets if d.study not in studies
                       and _trajectory_counts(d.ds) is not None})
    parts = []
    for study in studies:
        counts = [_trajectory_counts(d.ds) for d in inputs.by_study(study)]
        known = [c for c in counts if c is not None]
        if not known:
            parts.append(f"{study}: not recorded")
            continue
        failed, total = sum(c[0] for c in known), sum(c[1] for c in known)
        text = f"{study}: {failed} of {total} trajectories"
        if len(known) < len(counts):
            text += f" ({len(counts) - len(known)} output(s) without a record)"
        parts.append(text)
    if not parts:
        return ""
    return ("Solver failures (runs the integrator could not finish, for step size underflow "
            "or max_steps; counted apart from divergence, as neither bounded nor divergent "
            "motion), per study: " + "; ".join(parts) + ".")


def _figure_findings(info: FigureInfo, inputs: ReportInputs) -> list[str]:
    """Sentences read off the outputs drawn in the figure."""
    out: list[str] = []
    drawn = [d for d in inputs.datasets if set(d.figures) & set(info.figures)]
    for entry in drawn:
        if "projection" in entry.ds.variables:
            out.append(_sequence_findings(entry))
        elif "critical" in entry.ds.variables and "variant" in entry.ds.dims:
            out += _threshold_findings(entry)
        elif "delta_c" in entry.ds.variables:
            out.append(_critical_findings(entry))
    if info.name in ("fig7", "hopf"):
        out += [s for entry in inputs.by_study("hopf") for s in _hopf_sentences(entry)
                if info.name == "hopf" or "window" in s]
    return out


def _reading(rows: pd.DataFrame, findings: list[str]) -> str:
    counts = rows["verdict"].value_counts().to_dict()
    if len(rows):
        tally = ", ".join(f"{n} {v}" for v, n in counts.items())
        text = f"<p><strong>Our reading.</strong> {len(rows)} claims: {esc(tally)}."
        deviating = rows[rows["verdict"] == "deviates"]
        for _, row in deviating.iterrows():
            text += f" <code>{esc(row['claim'])}</code>: {esc(plain_text(explanation(row)))}"
        text += "</p>"
    else:
        text = "<p><strong>Our reading.</strong> No claim of the table refers to this figure.</p>"
    if findings:
        text += "<ul>" + "".join(f"<li>{esc(plain_text(s))}</li>" for s in findings) + "</ul>"
    return text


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
    known = [info.name for info in FIGURE_INFO]
    names = [n for n in known if n in inputs.figures] + \
        [n for n in inputs.figures if n not in known]
    for name in names:
        info = figure_info(name)
        rows = _figure_claims(info, inputs)
        paper = (f'<p class="paper-says"><strong>The paper.</strong> {esc(info.paper)}</p>'
                 if info.paper else "")
        parts.append(
            f'<section id="fig-{esc(name)}"><h3>{esc(info.title)}</h3>'
            '<div class="figure-block">'
            + zoomable_figure(name, inputs.figures[name], info.title, esc(info.shows),
                              back=f"fig-{name}") +
            f'<div>{paper}<div class="our-reading">{_reading(rows, _figure_findings(info, inputs))}'
            f"</div></div></div>")
        if len(rows):
            parts.append(claim_table(rows, caption=f"claims about {info.title.split(' — ')[0]}"))
        parts.append("</section>")
    missing = [info for info in FIGURE_INFO if info.name not in inputs.figures]
    if missing:
        items = "".join(f"<li>{esc(info.title)}</li>" for info in missing)
        parts.append("<h3>Figures not made in this run</h3><p>The configuration of this run "
                     f"defines no cases for these figures:</p><ul>{items}</ul>")
    return _section(1, parts)


# ----------------------------------------------------------------- Hopf

def _case_label(entry: DatasetEntry) -> str:
    """``fp1_rho_wy20 (w_y2 = 20 m s⁻¹)``: the case and its wind."""
    wy2, wz2 = case_wind({**entry.ds.attrs, "case": entry.case})
    wind = ", ".join(with_unit(f"{name} = {num(v, 6)}", "m s-1")
                     for name, v in (("w_y2", wy2), ("w_z2", wz2)) if v)
    return f"{entry.case} ({wind or 'no wind'})"


def _hopf_sentences(entry: DatasetEntry) -> list[str]:
    """Plain sentences on one hopf case: the crossing, its kind, the orbits, the long run."""
    ds = entry.ds
    label = _case_label(entry)
    rho = scalar_value(ds, "hopf_density")
    l1 = scalar_value(ds, "first_lyapunov")
    kind = str(ds.attrs.get("criticality", "")).strip()
    out = []
    if math.isfinite(rho):
        text = (f"{label}: a pair of eigenvalues of the equilibrium crosses the imaginary axis at "
                f"ρ = {_value(ds, 'hopf_density')}, frequency {_value(ds, 'hopf_frequency')}")
        if math.isfinite(l1):
            text += f"; first Lyapunov coefficient l1 = {num(l1, 3)}"
        if kind:
            text += f": the bifurcation is {kind}"
            if kind == "subcritical":
                text += ", so the cycle born there is unstable and no small stable oscillation exists near it"
            elif kind == "supercritical":
                text += ", so a small stable limit cycle is born there"
        out.append(text + ".")
    elif "density" in ds.variables:
        rhos = ds["density"].values.astype(float)
        span = (f" for ρ from {num(np.nanmin(rhos), 3)} to "
                f"{with_unit(num(np.nanmax(rhos), 3), units_of(ds, 'density'))}"
                if rhos.size else "")
        why = reason_for(ds, "hopf_density")
        out.append(f"{label}: no Hopf point{span}: {why}." if why else
                   f"{label}: no eigenvalue pair of the equilibrium crosses the imaginary axis"
                   f"{span}; there is no Hopf point in that range.")
    if "cycle_amplitude" in ds.variables and ds["cycle_amplitude"].size:
        stable = int((np.asarray(ds["cycle_stable"].values) == 1).sum()) \
            if "cycle_stable" in ds.variables else None
        folds = ds.sizes.get("fold", 0)
        text = f"{label}: {ds['cycle_amplitude'].size} periodic orbits on the branch"
        if stable is not None:
            text += f", {stable} of them stable"
        text += f"; {folds} fold{'s' if folds != 1 else ''}."
        out.append(text)
    protocol, long = scalar_value(ds, "amplitude_protocol"), scalar_value(ds, "amplitude_long")
    if math.isfinite(protocol) or math.isfinite(long):
        portrait = ds.attrs.get("portrait_density", "")
        end = float(np.nanmax(ds["long_time"].values)) if "long_time" in ds.variables \
            and ds["long_time"].size else math.nan
        text = (f"{label}: at ρ = {with_unit(num(portrait, 3), 'kg m-3')} the half-range of δ1 is "
                f"{_deg(protocol, 3)} in the paper's 7-s window after its transient and "
                f"{_deg(long, 3)} at the end of the {num(end, 4)}-s run")
        if math.isfinite(protocol) and math.isfinite(long) and protocol > 0:
            ratio = long / protocol
            text += (": the oscillation of the window dies away, a transient rather than a limit "
                     "cycle" if ratio < 0.5 else
                     ": the oscillation grows beyond the window" if ratio > 1.5 else
                     ": the oscillation persists at about the window's amplitude")
        out.append(text + ".")
    return out


def _cell(ds: xr.Dataset, name: str, digits: int) -> str:
    """A number of an output for a table cell (HTML), without its unit; where it is NaN,
    "no value" and the reason the output records."""
    value = scalar_value(ds, name) if name in ds.variables else math.nan
    if math.isfinite(value):
        return esc(num(value, digits))
    why = reason_for(ds, name)
    return f'<span class="why">no value{esc(": " + why if why else "")}</span>'


def _hopf_table(entries: list[DatasetEntry]) -> str:
    first = entries[0].ds

    def unit(name: str, default: str) -> str:
        return f" [{unit_label(units_of(first, name) or default)}]"

    header = ("case", "Hopf point ρ" + unit("hopf_density", "kg m-3"),
              "frequency" + unit("hopf_frequency", "rad s-1"), "l1", "kind",
              "periodic orbits (stable)", "folds",
              "half-range, 7-s window" + unit("amplitude_protocol", "deg"),
              "half-range, long run" + unit("amplitude_long", "deg"))
    rows = []
    for entry in entries:
        ds = entry.ds
        n = ds["cycle_amplitude"].size if "cycle_amplitude" in ds.variables else 0
        stable = int((np.asarray(ds["cycle_stable"].values) == 1).sum()) \
            if "cycle_stable" in ds.variables else 0
        kind = str(ds.attrs.get("criticality", "") or "").strip()
        rows.append([esc(_case_label(entry)), _cell(ds, "hopf_density", 4),
                     _cell(ds, "hopf_frequency", 4), _cell(ds, "first_lyapunov", 3),
                     esc(kind) if kind else _cell(ds, "criticality", 1), f"{n} ({stable})",
                     str(ds.sizes.get("fold", 0)), _cell(ds, "amplitude_protocol", 3),
                     _cell(ds, "amplitude_long", 3)])
    return table(header, rows, numeric=(1, 2, 3, 5, 6, 7, 8))


def hopf(inputs: ReportInputs) -> str:
    """The Hopf claim of §4.3: the paper's protocol beside the rigorous analysis."""
    entries = inputs.by_study("hopf")
    rows = inputs.table[inputs.table["claim"].astype(str).str.startswith("hopf.")]
    parts = [
             '<div class="two-columns">'
             f"<div><h3>{esc('The paper’s protocol')}</h3><p>{esc(HOPF_PROTOCOL)}</p></div>"
             f"<div><h3>The rigorous analysis</h3><p>{esc(HOPF_RIGOROUS)}</p></div></div>"]
    if entries:
        parts.append("<h3>What the analysis finds</h3><ul>" + "".join(
            f"<li>{esc(plain_text(s))}</li>" for entry in entries for s in _hopf_sentences(entry))
            + "</ul>")
        parts.append(_hopf_table(entries))
        parts.append("<p>" + esc(
            "l1 is Kuznetsov's first Lyapunov coefficient with the critical eigenvector q of "
            "the Jacobian (A q = iω q) in the state units (rad, rad, rad s⁻¹, rad s⁻¹) scaled to "
            "⟨q, q⟩ = q̄ᵀq = 1 with Re q ⊥ Im q and the adjoint p (Aᵀp = −iω p) to ⟨p, q⟩ = 1; "
            "its magnitude scales with |q|² and so depends on that choice, its sign, which "
            "decides the kind of bifurcation, does not.") + "</p>")
    else:
        parts.append(_notice("This run has no outputs of the hopf study, so the rigorous "
                             "analysis is not part of this report; the claims below stay "
                             "pending."))
    if len(rows):
        parts.append(claim_table(rows, caption="the Hopf claims of the reproduction table"))
    return _section(2, parts)


# ----------------------------------------------------------------- parameters

def _quantity(name: str) -> str:
    spec = FIELD_SPECS.get(name)
    return spec.long_name if spec is not None else name.replace("_", " ")


def _entry_cells(name: str, entry) -> list[str]:
    if not isinstance(entry, dict):
        return [f"<code>{esc(name)}</code>", esc(_quantity(name)), esc(entry), "", "", ""]
    provenance = str(entry.get("provenance", ""))
    return [f"<code>{esc(name)}</code>", esc(_quantity(name)), esc(num(entry.get("value"), 6)),
            esc(unit_label(str(entry.get("unit", "")))),
            f'<span class="provenance provenance-{esc(provenance)}">{esc(provenance)}</span>',
            esc(plain_text(entry.get("source", "")))]


def parameters(inputs: ReportInputs) -> str:
    """The rocket, feature points and initial state from the configuration, with provenance."""
    config = inputs.config
    parts = []
    if not config:
        return _section(3, parts + [_notice("No configuration was given to the report.")])
    parts.append("<p>Every value as the configuration gives it. Provenance: <em>paper</em> — "
                 "printed in the paper (Table 1 unless the source says otherwise); "
                 "<em>fitted</em> — recomputed by the calibration study against Table 3; "
                 "<em>assumed</em> — not in the paper, chosen and documented. The full "
                 f"configuration has SHA-256 <code>{esc(cfg.slice_sha256(config))}</code>.</p>")
    header = ("parameter", "quantity", "value", "unit", "provenance", "source")
    blocks = [("Airframe (all feature points)", config.get("rocket", {}))]
    for fp, block in config.get("feature_points", {}).items():
        description = block.get("description", "") if isinstance(block, dict) else ""
        title = f"Feature point {fp}" + (f": {description}" if description else "")
        blocks.append((title, {k: v for k, v in block.items() if k != "description"}))
    blocks.append(("Initial state", config.get("initial_state", {})))
    if "divergence_bound" in config:
        blocks.append(("Divergence", {"divergence_bound": config["divergence_bound"]}))
    for title, block in blocks:
        rows = [_entry_cells(name, entry) for name, entry in block.items()]
        parts.append(f"<h3>{esc(title)}</h3>" + table(header, rows, numeric=(2,)))
    options = config.get("options", {})
    if options:
        parts.append("<h3>Model options</h3>" + table(
            ("option", "value"), [[f"<code>{esc(k)}</code>", esc(v)] for k, v in options.items()]))
    return _section(3, parts)


# ----------------------------------------------------------------- calibration

def _strings(ds: xr.Dataset, name: str) -> list[str]:
    return [str(v) for v in np.atleast_1d(ds[name].values)] if name in ds.variables else []


def _calibration_one(entry: DatasetEntry) -> str:
    ds = entry.ds
    parts = []
    if "fitted" in ds.variables:
        names = _strings(ds, "parameter")
        units = _strings(ds, "parameter_unit") or [""] * len(names)
        rows = [[f"<code>{esc(n)}</code>", esc(_quantity(n)),
                 _cell(ds.isel(parameter=i), "fitted", 6),
                 _cell(ds.isel(parameter=i), "configured", 6),
                 _cell(ds.isel(parameter=i), "refit_sd", 3),
                 _cell(ds.isel(parameter=i), "refit_half_range", 3),
                 esc(unit_label(units[i]))] for i, n in enumerate(names)]
        parts.append(table(("parameter", "quantity", "least squares", "configured",
                            "refit sd", "refit half-range", "unit"), rows, numeric=(2, 3, 4, 5),
                           caption="fitted parameters; spread from refits on tables perturbed "
                                   "within their rounding"))
    if "residual" in ds.variables:
        entries = _strings(ds, "entry")
        used = np.asarray(ds["used_in_fit"].values) if "used_in_fit" in ds.variables \
            else np.ones(len(entries))
        rows = [[f"<code>{esc(e)}</code>",
                 num(ds["paper"].values[i], 6) if "paper" in ds.variables else "—",
                 num(ds["model"].values[i], 6) if "model" in ds.variables else "—",
                 num(ds["residual"].values[i], 3, signed=True),
                 "yes" if int(used[i]) == 1 else "no (excluded)"] for i, e in enumerate(entries)]
        resid = np.asarray(ds["residual"].values, float)
        fitted = resid[np.asarray(used).astype(int) == 1]
        rms = float(np.sqrt(np.mean(fitted ** 2))) if fitted.size else math.nan
        parts.append(f"<p>Residuals (model − Table 3, real parts in {unit_label('s-1')}, "
                     f"imaginary parts in {unit_label('rad s-1')}): root mean square over the "
                     f"fitted entries {esc(num(rms, 3))}, largest |residual| "
                     f"{esc(num(np.nanmax(np.abs(fitted)) if fitted.size else math.nan, 3))}.</p>")
        parts.append(table(("Table 3 entry", "paper", "model", "residual", "used in fit"), rows,
                           numeric=(1, 2, 3)))
    if "check_value" in ds.variables:
        checks = _strings(ds, "check")
        rows = [[f"<code>{esc(c)}</code>", _cell(ds.isel(check=i), "check_value", 6),
                 _cell(ds.isel(check=i), "check_configured", 6),
                 _cell(ds.isel(check=i), "check_refit_sd", 3)]
                for i, c in enumerate(checks)]
        parts.append(table(("freed parameter", "free-fit value", "configured", "refit sd"), rows,
                           numeric=(1, 2, 3),
                           caption="identifiability checks: refits with one more parameter "
                                   "free, which should land on the configured value"))
    attrs = ", ".join(f"{k} = {ds.attrs[k]}" for k in ("perturbations", "rounding", "excluded")
                      if k in ds.attrs)
    if attrs:
        parts.append(f'<p class="muted">{esc(attrs)}</p>')
    return "".join(parts)


def calibration(inputs: ReportInputs) -> str:
    """The least-squares fit of the parameters the paper omits, its residuals and checks."""
    entries = [d for d in inputs.datasets
               if d.study == "calibration" or ("fitted" in d.ds.variables
                                               and "residual" in d.ds.variables)]
    parts = [
             "<p>The paper omits the rocket's mass and reference length; the calibration study "
             "recomputes them by least squares on the eigenvalues of Table 3.</p>"]
    if not entries:
        return _section(4, parts + [_notice("This run has no calibration output.")])
    for entry in entries:
        parts.append(f"<h3>Case {esc(entry.case)}</h3>" + _calibration_one(entry))
    return _section(4, parts)


# ----------------------------------------------------------------- provenance

def _unique(values) -> list[str]:
    return list(dict.fromkeys(v for v in values if v))


def provenance(inputs: ReportInputs, generated: dt.datetime) -> str:
    """Commit, packages, configuration hashes, dates and the span of the run."""
    parts = []
    entries = inputs.datasets
    stamps = [(created_time(e.ds), e) for e in entries]
    known = [(t, e) for t, e in stamps if t is not None]
    commits = _unique(str(e.ds.attrs.get("git_commit", "")) for e in entries)
    versions = _unique(str(e.ds.attrs.get("package_versions", "")) for e in entries)
    rows = [["report built", esc(generated.strftime("%Y-%m-%d %H:%M:%S UTC"))],
            ["report built with", f"<code>{esc(package_versions())}</code>, commit "
                                  f"<code>{esc(git_commit())}</code>"],
            ["git commit of the outputs",
             "<br>".join(f"<code>{esc(c)}</code>" for c in commits) or "—"],
            ["package versions of the outputs",
             "<br>".join(f"<code>{esc(v)}</code>" for v in versions) or "—"],
            ["configuration SHA-256",
             f"<code>{esc(cfg.slice_sha256(inputs.config))}</code> (whole configuration); each "
             "output carries the hash of its own slice, listed below"
             if inputs.config else "no configuration given"],
            ["study outputs", str(len(entries))]]
    if known:
        first, last = min(t for t, _ in known), max(t for t, _ in known)
        span = (last - first).total_seconds()
        rows += [["first output written", esc(first.strftime("%Y-%m-%d %H:%M:%S UTC"))],
                 ["last output written", esc(last.strftime("%Y-%m-%d %H:%M:%S UTC"))],
                 ["pipeline wall time",
                  esc(f"{span:.0f} s between the first and the last study output, from their "
                      "creation time stamps (the created attribute, else the time stamp that "
                      "opens history; 1-s resolution). It leaves out the run time of the "
                      "first job and the figure and report jobs after the last output, so the "
                      "whole run took somewhat longer. Outputs kept from an earlier run keep "
                      "their own time stamps.")]]
    else:
        rows.append(["pipeline wall time", "unknown: no output carries a creation time stamp"])
    parts.append(table(("item", "value"), rows))
    if entries:
        detail = [[f"<code>{esc(e.path)}</code>", esc(e.study),
                   esc(t.strftime("%Y-%m-%d %H:%M:%S") if t else "—"),
                   f"<code>{esc(e.ds.attrs.get('config_sha256', '—'))}</code>"]
                  for t, e in stamps]
        parts.append("<details><summary>Every output with its configuration hash</summary>"
                     + table(("file", "study", "created [UTC]", "config_sha256"), detail)
                     + "</details>")
    return _section(5, parts)
