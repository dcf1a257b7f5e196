"""What the figures show, read off the outputs drawn in them: plain sentences for the
projection sequences, the thresholds and the critical trajectory, and the claims of the
table that refer to each figure.

Inputs: :class:`~dualspin.report.inputs.ReportInputs` and the figure's
:class:`~dualspin.report.content.FigureInfo`; each output in its study's schema
(projection sequence: ``value`` of the swept parameter in its unit, ``status`` as a CF
flag variable and the class changes ``transition_lower``/``_upper``/``_from``/``_to``;
threshold: ``critical`` per ``variant`` with its bracket, ``end_time`` [s] and
``critical_by_sign``; critical trajectory: ``delta_c``, ``delta_m`` [deg], ``t_diverged``
[s] and the run ``near_*`` just below the model's own threshold).  Output: plain text
and :class:`FigureReading` data, no HTML.  A value held as NaN reads as "no value" with
its recorded reason; nothing raises on a missing variable.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
import pandas as pd
import xarray as xr

from ..figures.labels import FIELD_SYMBOLS, symbol_tex
from ..io import flag_codes, scalar_value
from ..model.catalog import DEFAULT_MODEL
from .claims import explanation
from .content import FigureInfo
from .hopf_findings import hopf_sentences, model_hopf_sentences
from .inputs import DatasetEntry, ReportInputs, units_of
from .reasons import reason_for
from .tallies import verdict_tally
from .units import num, plain_text, with_unit
from .values import angle_text, plain_symbol, read_value

__all__ = ["FigureReading", "sequence_findings", "threshold_findings", "critical_findings",
           "figure_claims", "figure_findings", "figure_reading"]


@dataclass(frozen=True)
class FigureReading:
    """What the report says of one figure: the claims about it, their verdicts counted
    (``3 reproduced, 1 deviates``), each deviating claim with its explanation, and the
    sentences read off the outputs drawn in it."""

    claims: pd.DataFrame
    tally: str
    deviations: list[tuple[str, str]]
    findings: list[str]


def _class_names(ds: xr.Dataset) -> list[str]:
    """The classes of a sequence's ``status`` by code (``settled oscillating diverged``)."""
    if "status" not in ds.variables:
        return []
    return str(ds["status"].attrs.get("flag_meanings", "settled oscillating diverged")).split()


def _class_changes(ds: xr.Dataset, symbol: str, units: str) -> list[str]:
    """``oscillating → settled between ρ = 0.49 and 0.51 kg m⁻³``, one per class change."""
    names = _class_names(ds)
    lower = np.atleast_1d(ds["transition_lower"].values)
    upper = np.atleast_1d(ds["transition_upper"].values)
    missing = xr.DataArray(np.full(lower.size, -1))
    start = np.atleast_1d(ds.get("transition_from", missing).values)
    end = np.atleast_1d(ds.get("transition_to", missing).values)
    return [f"{_class_name(names, a)} → {_class_name(names, b)} between {symbol} = "
            f"{num(lo, 5)} and {with_unit(num(hi, 5), units)}"
            for lo, hi, a, b in zip(lower, upper, start, end)]


def _class_name(names: list[str], code) -> str:
    """The class of a code, or the code itself where ``names`` has none for it."""
    return names[int(code)] if 0 <= int(code) < len(names) else str(code)


def _run_tally(ds: xr.Dataset, n_runs: int) -> str:
    """``; 3 of 45 runs diverged, 0 failed (...)`` from a sequence's ``status``."""
    codes = flag_codes(ds["status"])
    status = np.asarray(ds["status"].values)
    n_div = int((status == codes["diverged"]).sum()) if "diverged" in codes else 0
    text = f"; {n_div} of {n_runs} runs diverged"
    if "failed" in codes:
        text += (f", {int((status == codes['failed']).sum())} failed (the solver could not "
                 "finish them: neither bounded nor divergent)")
    return text


def sequence_findings(entry: DatasetEntry) -> str:
    """What a projection sequence shows: where its class changes (or the range over
    which it keeps its class), how many runs diverged and how many failed; units and
    numbers spelled as the report spells them (:func:`~dualspin.report.units.plain_text`),
    as in every sentence here."""
    ds = entry.ds
    parameter = str(ds.attrs.get("parameter", ""))
    symbol = plain_symbol(symbol_tex(str(ds.attrs.get("parameter_symbol", "")))
                          or FIELD_SYMBOLS.get(parameter, (parameter,))[0])
    units = units_of(ds, "value")
    values = ds["value"].values.astype(float) if "value" in ds.variables else np.zeros(0)
    text = f"{entry.case}: "
    if "transition_lower" in ds.variables and np.atleast_1d(ds["transition_lower"].values).size:
        text += "; ".join(_class_changes(ds, symbol, units))
    elif values.size:
        text += (f"no change of class for {symbol} from {num(values.min(), 4)} to "
                 f"{with_unit(num(values.max(), 4), units)}")
    else:
        text += "no values"
    if "status" in ds.variables and values.size:
        text += _run_tally(ds, values.size)
    return plain_text(text + ".")


def _bracket(ds: xr.Dataset, i: int) -> str:
    """`` (bracket 21.49 – 21.52, end time 14 s)`` of variant ``i``; ``""`` if none."""
    if "critical_lower" not in ds.variables or "critical_upper" not in ds.variables:
        return ""
    text = (f" (bracket {num(ds['critical_lower'].values[i], 5)} – "
            f"{num(ds['critical_upper'].values[i], 5)}")
    if "end_time" in ds.variables:
        text += f", end time {num(ds['end_time'].values[i], 4)} s"
    return text + ")"


def _sign_spread(ds: xr.Dataset, i: int) -> str:
    """The range of variant ``i``'s critical value over the sign patterns of the initial
    state, and how many patterns gave none, with the recorded reason."""
    if "critical_by_sign" not in ds.variables:
        return ""
    signs = np.asarray(ds["critical_by_sign"].isel(variant=i).values, float)
    found = signs[np.isfinite(signs)]
    text = ""
    if found.size:
        text += (f"; over the {found.size} sign patterns of the initial state "
                 f"{num(found.min(), 5)} – {num(found.max(), 5)}")
    if found.size < signs.size:
        why = reason_for(ds, "critical_by_sign", {"variant": i})
        text += (f"; {signs.size - found.size} of {signs.size} sign patterns without a "
                 "value" + (f": {why}" if why else ""))
    return text


def threshold_findings(entry: DatasetEntry) -> list[str]:
    """One sentence per threshold variant: the critical value (or why it was not
    found), its bracket and end time, its spread over the sign patterns."""
    ds = entry.ds
    out = []
    for i in range(ds.sizes.get("variant", 0)):
        label = str(ds["variant_label"].values[i]) if "variant_label" in ds.variables else f"variant {i}"
        swept = str(ds["swept"].values[i]) if "swept" in ds.variables else ""
        symbol = plain_symbol(FIELD_SYMBOLS.get(swept, (swept,))[0]) or "critical value"
        critical = read_value(ds, "critical", {"variant": i})
        if critical.present and not critical.found:
            text = f"{label}: critical {symbol} not found" + (f": {critical.why}" if critical.why else "")
        else:
            text = f"{label}: critical {symbol} = {critical.text(5)}"
        out.append(plain_text(text + _bracket(ds, i) + _sign_spread(ds, i) + "."))
    return out


def _critical_run(ds: xr.Dataset) -> str:
    """How the run at the critical trajectory's parameters ended, where not bounded."""
    dm = scalar_value(ds, "delta_m")
    t_div = scalar_value(ds, "t_diverged")
    if math.isfinite(t_div):
        return f"; the run diverged at t = {num(t_div, 3)} s"
    if "status" in ds.variables and flag_codes(ds["status"]).get("failed") == \
            int(np.asarray(ds["status"].values).ravel()[0]):
        return (f"; the solver could not finish the run (stopped at t = "
                f"{num(scalar_value(ds, 't_stop'), 3)} s)")
    if not math.isfinite(dm) and reason_for(ds, "delta_m"):
        return f" ({reason_for(ds, 'delta_m')})"
    return ""


def _near_threshold(ds: xr.Dataset) -> str:
    """δc and δm of the run just below the model's own threshold, or why there is none."""
    near_c, near_m = scalar_value(ds, "near_delta_c"), scalar_value(ds, "near_delta_m")
    if math.isfinite(near_c) or math.isfinite(near_m):
        return (f"; just below this model's own threshold (m_z2 = "
                f"{num(scalar_value(ds, 'near_cm_alpha3'), 5)}): δc = {angle_text(near_c)}, "
                f"δm = {angle_text(near_m)}")
    if "near_delta_m" in ds.variables or "threshold_reason" in ds.variables:
        why = reason_for(ds, "near_delta_m") or reason_for(ds, "near_cm_alpha3")
        if why:
            return f"; no run just below this model's own threshold: {why}"
    return ""


def critical_findings(entry: DatasetEntry) -> str:
    """δc, δm and their ratio, how the run ended, and the run just below the model's
    own threshold."""
    ds = entry.ds
    dc, dm = scalar_value(ds, "delta_c"), scalar_value(ds, "delta_m")
    text = f"{entry.case}: δc = {read_value(ds, 'delta_c').text()}, δm = {angle_text(dm)}"
    if math.isfinite(dc) and math.isfinite(dm) and dc:
        text += f" (δm/δc = {dm / dc:.3f})"
    return plain_text(text + _critical_run(ds) + _near_threshold(ds) + ".")


def _wind_text(value: float, lower: float, upper: float, exact: bool) -> str:
    """A mean wind of a probability level with its 95 % interval (unbounded ends named)."""
    if not math.isfinite(value):
        return "outside the searched range"
    if exact:
        return f"{num(value, 4)} m/s"
    low = f"{num(lower, 4)}" if math.isfinite(lower) else "below the sample"
    high = f"{num(upper, 4)}" if math.isfinite(upper) else "above the sample"
    return f"{num(value, 4)} m/s (95 %: {low} to {high})"


def monte_carlo_findings(entry: DatasetEntry) -> list[str]:
    """Per axis and intensity, the mean winds at which P(divergence) reaches its levels."""
    ds = entry.ds
    levels = ds["level"].values
    out = []
    for a, axis in enumerate(ds["axis"].values):
        parts = []
        for i, sigma in enumerate(ds["sigma"].values):
            label = str(ds["sigma_label"].values[i]) if "sigma_label" in ds else ""
            named = f" ({label})" if label and not label[0].isdigit() else ""
            winds = [_wind_text(float(ds["wind_at_level"].values[i, a, j]),
                                float(ds["wind_at_level_lower"].values[i, a, j]),
                                float(ds["wind_at_level_upper"].values[i, a, j]), sigma == 0)
                     for j in range(levels.size)]
            if sigma == 0:
                parts.append(f"σ = 0: deterministic, divergent from {winds[0]}")
            else:
                parts.append(f"σ = {num(float(sigma), 3)} m/s{named}: " + ", ".join(
                    f"P = {num(100 * q, 3)} % at {w}" for q, w in zip(levels, winds)))
        out.append(plain_text(
            f"{entry.case}, mean wind along {axis} ({int(ds.attrs.get('samples', 0))} "
            f"trajectories per point, within {num(float(ds.attrs.get('end_time_s', math.nan)), 3)}"
            f" s): " + "; ".join(parts) + "."))
    return out


def figure_claims(info: FigureInfo, inputs: ReportInputs) -> pd.DataFrame:
    """The claims about a figure: those whose paper section (or id) matches
    ``info.claims``, and those the paper does not list computed by an output drawn in it."""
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


def figure_findings(info: FigureInfo, inputs: ReportInputs) -> list[str]:
    """Sentences read off the outputs drawn in the figure, in input order; for Fig. 7
    the hopf study's window-against-long-run sentences, for the Hopf figure all of its."""
    out: list[str] = []
    drawn = [d for d in inputs.datasets if set(d.figures) & set(info.figures)]
    for entry in drawn:
        if "projection" in entry.ds.variables:
            out.append(sequence_findings(entry))
        elif "critical" in entry.ds.variables and "variant" in entry.ds.dims:
            out += threshold_findings(entry)
        elif "delta_c" in entry.ds.variables:
            out.append(critical_findings(entry))
        elif "wind_at_level" in entry.ds.variables:
            out += monte_carlo_findings(entry)
        elif "eig_real" in entry.ds.variables and \
                entry.ds.attrs.get("model", DEFAULT_MODEL) != DEFAULT_MODEL:
            out += model_hopf_sentences(entry)
    if info.name in ("fig7", "hopf"):
        out += [s for entry in inputs.by_study("hopf", model=DEFAULT_MODEL)
                for s in hopf_sentences(entry)
                if info.name == "hopf" or "window" in s]
    return out


def figure_reading(info: FigureInfo, inputs: ReportInputs) -> FigureReading:
    """The claims about a figure with their verdicts and explanations, and its findings."""
    rows = figure_claims(info, inputs)
    deviations = [(str(row["claim"]), plain_text(explanation(row)))
                  for _, row in rows[rows["verdict"] == "deviates"].iterrows()]
    return FigureReading(rows, verdict_tally(rows), deviations, figure_findings(info, inputs))
