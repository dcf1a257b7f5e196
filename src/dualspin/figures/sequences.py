"""Paper Figs. 6, 8, 9, 10 and 11: phase-trajectory projection sequences.

A projection sequence (paper §4.2) shows, for every value of a swept parameter (x
axis, in the parameter's unit), the samples of one state component — δ1 [deg] —
taken at a fixed interval in the sampling window after the transient (y axis): one
point where the motion has settled, a vertical spread where it has not.  Samples are
coloured by the class the study gave the run, named for what it measures: *settled in
the window* (half-range of the samples at most the settle tolerance), *not settled in
the window* (bounded, wider; the study's ``oscillating``), diverged, failed.  "Not
settled" is not "unstable": a stable equilibrium approached slowly is not settled at
the end of a 7-s run.  Where the hopf analysis of the same case is among the inputs
(Figs. 6, 8), the densities at which the equilibrium is linearly stable (every
Re λ < 0) are shaded, so the two can be told apart.

A run that diverged gets a triangle at the top of the panel, since its samples stop
(NaN) at divergence, and a run the solver could not finish (class ``failed``: step size
underflow or ``max_steps``; neither bounded nor divergent) a black cross there, its
samples before the stop in grey.  Poincaré-section crossings, where the Dataset has
them, are drawn as open grey rings.

Marks on the sequence:

* grey dashed lines (and bands): the refined brackets where the class changes
  (``transition_lower`` .. ``transition_upper``);
* Figs. 6 and 8: the Hopf point of the equilibrium from its eigenvalues (hopf study,
  matched to the sequence by case name) and the paper's ρ ≈ 0.5 kg m⁻³ (dotted);
* Figs. 10 and 11: the critical value found by bisection (threshold study, matched by
  panel and swept parameter), the range of that value over the sign patterns of the
  initial state (light band), and the paper's value (dotted).

Each figure has one legend, of the marks drawn in it; the values of the marks of each
panel (where the class changes, the Hopf point, the critical value, the paper's value)
and what a panel lacks (no class change, no Hopf point, a critical value lost to a
solver failure) are in a note beside that panel.  A panel whose samples span less than
0.01 of their unit is ticked in an explicit power of ten with the band's width in the
axis label (:mod:`dualspin.figures.ticks`).

Inputs are study Datasets in any order: projection sequences (variable
``projection``), hopf analyses (``hopf_density``) and thresholds (``critical`` over
``variant``); each function picks what it needs and ignores the claims they carry.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from . import legend, style
from .hopf import growth_rate, stable_intervals
from ..io import flag_codes
from .labels import (COMPONENT_NAMES, FIELD_SYMBOLS, axis_label, case_wind, fixed_conditions,
                     paper_value, symbol_tex)
from .quantity import DEGREE, duration_units, quantity, times_ten, with_unit
from .ticks import band_axis

__all__ = ["density_sequence", "wind_density_sequences", "wind_sequence",
           "static_moment_sequences", "damping_moment_sequences", "split_inputs",
           "match_hopf", "panel_thresholds", "class_labels", "CLASS_NAMES"]

REQUIRED = ("value", "projection", "status", "attrs:parameter")
THRESHOLD_REQUIRED = ("critical",)

DEFAULT_STATUS = {0: "settled", 1: "oscillating", 2: "diverged", 3: "failed"}
STATUS_COLOURS = {"settled": style.OKABE_ITO[0], "oscillating": style.OKABE_ITO[2],
                  "diverged": style.OKABE_ITO[1], "failed": style.REFERENCE_GREY}
#: The study's class names as the figures say them: what the class measures.
CLASS_NAMES = {"settled": "settled", "oscillating": "not settled", "diverged": "diverged",
               "failed": "solver failure"}
#: The marks at the top of the panel for stopped runs: label, marker, colour.
TOP_MARKS = {"diverged": ("diverged (mark at top)", "v", style.OKABE_ITO[1]),
             "failed": ("solver failure, neither bounded nor divergent (mark at top)", "X",
                        "black")}
MARK_COLOUR = style.OKABE_ITO[3]
PAPER_LINE = {"color": "black", "linestyle": ":", "lw": 1.1, "zorder": 4}
TRANSITION_LINE = {"color": "0.3", "linestyle": "--", "lw": 0.7, "zorder": 2}
STABLE_BAND = {"color": style.OKABE_ITO[5], "alpha": 0.16, "lw": 0, "zorder": 0}

#: Legend labels of the marks (the same on every panel; values go into the notes).
SECTION_LABEL = "Poincaré-section crossings (maxima)"
TRANSITION_LABEL = "class change (refined bracket)"
STABLE_LABEL = "equilibrium linearly stable: every Re λ < 0 (hopf study)"
HOPF_LABEL = "Hopf point from the eigenvalues (hopf study)"
CRITICAL_LABEL = "critical value by bisection (threshold study)"
PAPER_LABEL = "paper's value"

#: Field -> the quantity's name on the x axis (the Dataset's long_name otherwise).
PARAMETER_NAMES = {"density": "air density", "wy2": "vertical wind speed",
                   "wz2": "lateral wind speed", "cm_alpha3": "cubic static-moment coefficient",
                   "cm_q3": "cubic damping-moment coefficient"}
#: The paper's claim of the Hopf point read from its Fig. 6.
PAPER_HOPF_CLAIM = "hopf.rho"

OUTSIDE = ", off the axis"
X_MARGIN = 0.03               # of the swept range, on each side

MAX_LABELLED_TRANSITIONS = 3
RASTER_POINTS = 20000           # point clouds larger than this are rasterised in the SVG
SINGLE_PANEL = (style.PAGE_WIDTH, 3.3)      # [inch]
STACKED_PANEL_HEIGHT = 2.4                  # [inch], Fig. 8 rows
GRID_PANEL_HEIGHT = 3.5                     # [inch], Figs. 10, 11 (2 x 2)


# ----------------------------------------------------------------- inputs

def split_inputs(datasets: list[xr.Dataset], who: str):
    """Sort ``datasets`` into (sequences, hopf analyses, thresholds) by their contents.

    Raises an input error naming the first Dataset that is none of the three or lacks a
    required variable, or if there is no sequence at all.
    """
    sequences, hopf, thresholds = [], [], []
    for k, ds in enumerate(datasets):
        if "projection" in ds.variables:
            style.require_variables(ds, REQUIRED, who,
                                    f"dataset {k} (case {ds.attrs.get('case', '?')})")
            sequences.append(ds)
        elif "critical" in ds.variables and "variant" in ds.dims:
            thresholds.append(ds)
        elif "hopf_density" in ds.variables or "eig_real" in ds.variables:
            hopf.append(ds)
        else:
            raise style.input_error(who, f"dataset {k} is neither a projection sequence "
                                    "(projection), a hopf analysis (hopf_density) nor a "
                                    "threshold set (critical over variant)", ds)
    if not sequences:
        raise style.input_error(who, "no projection-sequence dataset given (need at least one)")
    return sequences, hopf, thresholds


def _wind(ds: xr.Dataset) -> tuple[float, float]:
    """(w_y2, w_z2) [m s⁻¹] of a case (attributes, else its case name)."""
    return case_wind(ds.attrs)


def match_hopf(sequence: xr.Dataset, hopf: list[xr.Dataset]) -> xr.Dataset | None:
    """The hopf analysis of the same case as ``sequence``: same ``case`` attribute, else
    same feature point and wind; None if there is none."""
    case = sequence.attrs.get("case")
    for h in hopf:
        if case is not None and h.attrs.get("case") == case:
            return h
    for h in hopf:
        if (h.attrs.get("feature_point") == sequence.attrs.get("feature_point")
                and _wind(h) == _wind(sequence)):
            return h
    return None


def _strings(ds: xr.Dataset, name: str, n: int, default: str) -> list[str]:
    if name not in ds.variables:
        return [default] * n
    return [str(v) for v in np.atleast_1d(ds[name].values)]


def panel_thresholds(sequence: xr.Dataset, thresholds: list[xr.Dataset]):
    """(dataset, variant index) of every threshold variant on ``sequence``'s panel that
    sweeps the same parameter."""
    panel = str(sequence.attrs.get("panel", ""))
    parameter = sequence.attrs["parameter"]
    out = []
    for ds in thresholds:
        n = ds.sizes["variant"]
        panels = _strings(ds, "panel", n, "")
        swept = _strings(ds, "swept", n, parameter)
        out += [(ds, i) for i in range(n) if panels[i] == panel and swept[i] == parameter]
    return out


def _status_names(ds: xr.Dataset) -> dict[int, str]:
    """Status code -> meaning, from the CF flag attributes (settled/oscillating/diverged/
    failed; outputs without the fourth class have three)."""
    attrs = ds["status"].attrs
    values = np.atleast_1d(attrs.get("flag_values", list(DEFAULT_STATUS)))
    meanings = str(attrs.get("flag_meanings", " ".join(DEFAULT_STATUS.values()))).split()
    if len(values) != len(meanings):
        return dict(DEFAULT_STATUS)
    return {int(v): m for v, m in zip(values, meanings)}


def _finite(value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def _window_text(ds: xr.Dataset) -> str:
    """``t = 3.5–7 s``: the sampling window (sample times, else transient..duration)."""
    if "sample_time" in ds.variables:
        t = np.asarray(ds["sample_time"].values, float)
        t = t[np.isfinite(t)]
        lo, hi = (float(t.min()), float(t.max())) if t.size else (math.nan, math.nan)
        units = duration_units(ds["sample_time"].attrs.get("units"))
    else:
        lo, hi = _finite(ds.attrs.get("transient")), _finite(ds.attrs.get("duration"))
        units = "s"
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return ""
    return f"t = {lo:.4g}–{with_unit(f'{hi:.4g}', units)}"


def class_labels(ds: xr.Dataset) -> dict[str, str]:
    """Study class -> legend text saying what it measures, e.g. ``not settled in the
    window t = 3.5–7 s: half-range of δ1 > 0.01 deg`` (the settle tolerance is the
    attribute ``settle_tolerance_deg``; without it the criterion is left out)."""
    window = _window_text(ds)
    where = f" in the window {window}" if window else " in the sampling window"
    tol = _finite(ds.attrs.get("settle_tolerance_deg"))
    _, symbol = COMPONENT_NAMES.get(str(ds.attrs.get("component", "delta1")), ("", ""))

    def criterion(relation: str) -> str:
        if not math.isfinite(tol):
            return ""
        return f": half-range of {symbol or 'the samples'} {relation} " \
               f"{with_unit(f'{tol:g}', DEGREE)}"

    return {"settled": f"settled{where}{criterion('≤')}",
            "oscillating": f"not settled{where}{criterion('>')}",
            "diverged": "diverged: samples before divergence",
            "failed": "failed: samples before the solver stopped"}


def _matrix(ds: xr.Dataset, name: str) -> np.ndarray:
    """Variable ``name`` as a float array (value, other), other flattened."""
    var = ds[name]
    other = [d for d in var.dims if d != "value"]
    values = var.transpose("value", *other).values.astype(float)
    return values.reshape(ds.sizes["value"], -1)


def _draw_cloud(ax, ds: xr.Dataset, names: dict[int, str]) -> np.ndarray:
    """The sampled projection of every value, coloured by class, and the top marks of
    stopped runs.  Returns every sample drawn on the y axis (for its scale)."""
    x = ds["value"].values.astype(float)
    y = _matrix(ds, "projection")
    status = np.asarray(ds["status"].values).astype(int).ravel()
    labels = class_labels(ds)
    n_points = int(np.isfinite(y).sum())
    drawn = [y[np.isfinite(x)].ravel()]
    if "section" in ds.variables:
        sec = _matrix(ds, "section")
        xs, ys = np.repeat(x, sec.shape[1]), sec.ravel()
        ok = np.isfinite(xs) & np.isfinite(ys)
        if ok.any():
            ax.plot(xs[ok], ys[ok], linestyle="none", marker="o", ms=2.2, mfc="none",
                    mec=style.REFERENCE_GREY, mew=0.4, zorder=2,
                    rasterized=ok.sum() > RASTER_POINTS, label=SECTION_LABEL)
            drawn.append(ys[ok])
    for code, name in names.items():
        sel = status == code
        if not sel.any():
            continue
        xs, ys = np.repeat(x[sel], y.shape[1]), y[sel].ravel()
        ok = np.isfinite(xs) & np.isfinite(ys)
        if ok.any():
            ax.plot(xs[ok], ys[ok], linestyle="none", marker="o", ms=1.3, mew=0,
                    color=STATUS_COLOURS.get(name, "black"), zorder=3,
                    label=labels.get(name, name), rasterized=n_points > RASTER_POINTS)
    for name, (label, marker, colour) in TOP_MARKS.items():
        sel = np.isin(status, [c for c, n in names.items() if n == name]) & np.isfinite(x)
        if sel.any():
            ax.plot(x[sel], np.full(int(sel.sum()), 0.965), transform=ax.get_xaxis_transform(),
                    linestyle="none", marker=marker, ms=3.0, mew=0, zorder=5, color=colour,
                    label=label)
    return np.concatenate(drawn)


def _class_name(names: dict[int, str], code) -> str:
    name = names.get(code, str(code))
    return CLASS_NAMES.get(name, name)


def _draw_transitions(ax, ds: xr.Dataset, names: dict[int, str], units: str) -> list[str]:
    """Grey band and dashed line at every bracket where the class changes; the note
    lines naming each change and where it is."""
    if "transition_lower" not in ds.variables or "transition_upper" not in ds.variables:
        return []
    lower = np.atleast_1d(ds["transition_lower"].values).astype(float)
    upper = np.atleast_1d(ds["transition_upper"].values).astype(float)
    n = lower.size
    start = [int(v) for v in np.atleast_1d(ds["transition_from"].values)] \
        if "transition_from" in ds.variables else [None] * n
    end = [int(v) for v in np.atleast_1d(ds["transition_to"].values)] \
        if "transition_to" in ds.variables else [None] * n
    found = [(lo, hi, a, b) for lo, hi, a, b in zip(lower, upper, start, end)
             if math.isfinite(lo) and math.isfinite(hi)]
    if not found:
        return ["no change of class over the sweep"]
    lines = []
    for k, (lo, hi, a, b) in enumerate(found):
        ax.axvspan(lo, hi, color="0.6", alpha=0.3, lw=0, zorder=1)
        ax.axvline((lo + hi) / 2, label=TRANSITION_LABEL if k == 0 else None,
                   **TRANSITION_LINE)
        if k < MAX_LABELLED_TRANSITIONS:
            change = (f"{_class_name(names, a)} → {_class_name(names, b)}"
                      if a is not None and b is not None else "class change")
            lines.append(f"{change} at {quantity((lo + hi) / 2, units)}")
    if len(found) > MAX_LABELLED_TRANSITIONS:
        lines.append(f"and {len(found) - MAX_LABELLED_TRANSITIONS} more class changes")
    return lines


def _where(x: float, span: tuple[float, float]) -> str:
    """``OUTSIDE`` if ``x`` lies outside the swept range ``span`` (the mark is clipped)."""
    lo, hi = span
    return OUTSIDE if math.isfinite(lo) and not lo <= x <= hi else ""


def _draw_stability(ax, hopf: xr.Dataset) -> None:
    """Shade the densities where the equilibrium of ``hopf`` is linearly stable."""
    if "density" not in hopf.variables or "eig_real" not in hopf.variables:
        return
    intervals = stable_intervals(hopf["density"].values.astype(float), growth_rate(hopf))
    for k, (lo, hi) in enumerate(intervals):
        ax.axvspan(lo, hi, label=STABLE_LABEL if k == 0 else None, **STABLE_BAND)


def _draw_hopf(ax, hopf: xr.Dataset | None, span: tuple[float, float]) -> list[str]:
    """The stable densities, the Hopf point of the equilibrium (from its eigenvalues) and
    the paper's reading; the note lines with their values."""
    lines = []
    density = FIELD_SYMBOLS["density"][1]
    if hopf is None:
        lines.append("no hopf analysis of this case among the inputs")
    else:
        _draw_stability(ax, hopf)
        rho = _finite(hopf["hopf_density"].values) if "hopf_density" in hopf.variables \
            else math.nan
        kind = str(hopf.attrs.get("criticality", "")).strip()
        if math.isfinite(rho):
            ax.axvline(rho, color=MARK_COLOUR, lw=1.2, zorder=4, label=HOPF_LABEL)
            lines.append(f"Hopf point ρ = {quantity(rho, density, 3)}"
                         + (f", {kind}" if kind else "") + _where(rho, span))
        else:
            lines.append("no Hopf point on the equilibrium branch")
    paper = paper_value(PAPER_HOPF_CLAIM)
    if math.isfinite(paper):
        ax.axvline(paper, label=PAPER_LABEL, **PAPER_LINE)
        lines.append(f"paper: Hopf point at ρ ≈ {quantity(paper, density, 6)}"
                     + _where(paper, span))
    return lines


def _draw_thresholds(ax, marks, symbol: str, units: str,
                     span: tuple[float, float]) -> list[str]:
    """Critical values by bisection (with their sign-pattern range) and the paper's;
    the note lines with their values."""
    lines = []
    for ds, i in marks:
        crit = _finite(ds["critical"].values[i])
        if "critical_by_sign" in ds.variables:
            by_sign = np.asarray(ds["critical_by_sign"].isel(variant=i).values, float)
            by_sign = by_sign[np.isfinite(by_sign)]
            if by_sign.size and np.ptp(by_sign) > 0:
                ax.axvspan(by_sign.min(), by_sign.max(), color=MARK_COLOUR, alpha=0.13, lw=0,
                           zorder=1, label="critical value over the sign patterns of the "
                                           "initial state")
                lines.append(f"over the {by_sign.size} sign patterns: "
                             f"{times_ten(by_sign.min(), 4)} to "
                             f"{quantity(by_sign.max(), units)}")
        if "critical_lower" in ds.variables and "critical_upper" in ds.variables:
            lo, hi = _finite(ds["critical_lower"].values[i]), _finite(ds["critical_upper"].values[i])
            if math.isfinite(lo) and math.isfinite(hi):
                ax.axvspan(lo, hi, color=MARK_COLOUR, alpha=0.35, lw=0, zorder=1)
        if math.isfinite(crit):
            end = _finite(ds["end_time"].values[i]) if "end_time" in ds.variables else math.nan
            unit_t = duration_units(ds["end_time"].attrs.get("units")
                                    if "end_time" in ds.variables else None)
            note = f", bisection to {with_unit(f'{end:g}', unit_t)}" if math.isfinite(end) else ""
            ax.axvline(crit, color=MARK_COLOUR, lw=1.2, zorder=4, label=CRITICAL_LABEL)
            lines.insert(0, f"critical {symbol} = {quantity(crit, units)}{note}"
                         + _where(crit, span))
        elif _search_failed(ds, i):
            lines.insert(0, f"no critical {symbol}: lost to a solver failure")
        else:
            lines.insert(0, f"no critical {symbol} in the bracket")
        claims = _strings(ds, "claim_id", ds.sizes["variant"], "")
        paper = paper_value(claims[i]) if claims[i] else math.nan
        if math.isfinite(paper):
            ax.axvline(paper, label=PAPER_LABEL, **PAPER_LINE)
            lines.append(f"paper: {quantity(paper, units, 6)}" + _where(paper, span))
    return lines


def _search_failed(ds: xr.Dataset, i: int) -> bool:
    """Whether variant ``i``'s threshold search was stopped by a solver failure
    (``critical_status`` flagged ``failed``)."""
    if "critical_status" not in ds.variables:
        return False
    code = flag_codes(ds["critical_status"]).get("failed")
    return code is not None and int(np.atleast_1d(ds["critical_status"].values)[i]) == code


def _panel_letter(ax, ds: xr.Dataset, index: int) -> None:
    """``(a)``.. from the Dataset's ``panel`` attribute, else from its position."""
    letter = str(ds.attrs.get("panel", "")).strip() or chr(ord("a") + index)
    ax.set_title(f"({letter})", loc="left", fontweight="bold")


def _draw_panel(ax, ds: xr.Dataset, *, hopf=None, mark_hopf=False, thresholds=(),
                xlabel=True) -> list[str]:
    """One projection sequence with its marks, axis labels and title; returns the
    panel's note lines (the values of its marks, what it lacks)."""
    parameter = ds.attrs["parameter"]
    known_symbol, known_unit = FIELD_SYMBOLS.get(parameter, ("", ""))
    symbol = symbol_tex(str(ds.attrs.get("parameter_symbol", ""))) or known_symbol or parameter
    units = ds["value"].attrs.get("units", known_unit)
    names = _status_names(ds)
    values = ds["value"].values.astype(float)
    finite = values[np.isfinite(values)]
    span = (float(finite.min()), float(finite.max())) if finite.size else (math.nan, math.nan)
    samples = _draw_cloud(ax, ds, names)
    lines = _draw_transitions(ax, ds, names, units)
    if mark_hopf:
        lines += _draw_hopf(ax, hopf, span)
    if thresholds:
        lines += _draw_thresholds(ax, thresholds, symbol, units, span)
    if span[1] > span[0]:
        margin = X_MARGIN * (span[1] - span[0])
        ax.set_xlim(span[0] - margin, span[1] + margin)
    component = str(ds.attrs.get("component", "delta1"))
    what, comp_symbol = COMPONENT_NAMES.get(component, (component, ""))
    name = PARAMETER_NAMES.get(parameter, ds["value"].attrs.get("long_name", parameter))
    if xlabel:
        ax.set_xlabel(axis_label(name, symbol, units))
    band_axis(ax, samples, f"sampled {what} {comp_symbol}".strip(),
              ds["projection"].attrs.get("units", DEGREE))
    fp = str(ds.attrs.get("feature_point", "")).strip()
    title = [fp, fixed_conditions(ds.attrs, parameter)]
    cubic = [ds.attrs.get(f) for f in ("cm_alpha3", "cm_q3") if f != parameter]
    if len(cubic) == 2 and all(_finite(c) == 0.0 for c in cubic):
        title.append("linear aerodynamics")
    ax.set_title(", ".join(p for p in title if p))
    return lines


def _by_panel(sequences: list[xr.Dataset]) -> list[xr.Dataset]:
    """Sequences ordered by their ``panel`` attribute (a..d), unlabelled ones after."""
    order = {id(ds): k for k, ds in enumerate(sequences)}
    return sorted(sequences, key=lambda d: (str(d.attrs.get("panel", "")).strip() or "~",
                                            order[id(d)]))


def _single(datasets, out_base, who: str, *, mark_hopf: bool) -> None:
    """One full-width panel per sequence, stacked (Figs. 6 and 9), one legend below."""
    sequences, hopf, _ = split_inputs(datasets, who)
    with style.styled():
        fig = style.new_figure(SINGLE_PANEL[0], SINGLE_PANEL[1] * len(sequences))
        axes = fig.subplots(len(sequences), 1, squeeze=False).ravel()
        for k, (ax, ds) in enumerate(zip(axes, sequences)):
            lines = _draw_panel(ax, ds, hopf=match_hopf(ds, hopf), mark_hopf=mark_hopf)
            legend.note(ax, lines, "below")
            if len(sequences) > 1:
                _panel_letter(ax, ds, k)
        legend.figure_legend(fig, axes)
        style.save(fig, out_base)


def _grid(datasets, out_base, who: str) -> None:
    """Panels (a)–(d) in a 2 × 2 grid, thresholds marked (Figs. 10 and 11)."""
    sequences, _, thresholds = split_inputs(datasets, who)
    for k, ds in enumerate(thresholds):
        style.require_variables(ds, THRESHOLD_REQUIRED, who, f"threshold dataset {k}")
    sequences = _by_panel(sequences)
    ncols = min(2, len(sequences))
    nrows = math.ceil(len(sequences) / ncols)
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH if ncols == 2 else style.COLUMN_WIDTH * 1.4,
                               GRID_PANEL_HEIGHT * nrows)
        axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
        for k, (ax, ds) in enumerate(zip(axes, sequences)):
            lines = _draw_panel(ax, ds, thresholds=panel_thresholds(ds, thresholds))
            legend.note(ax, lines, "below")
            _panel_letter(ax, ds, k)
        for ax in axes[len(sequences):]:
            ax.set_visible(False)
        legend.figure_legend(fig, axes[:len(sequences)])
        style.save(fig, out_base)


# ----------------------------------------------------------------- the figures

def density_sequence(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 6: δ1 [deg] sampled after the transient versus air density ρ [kg m⁻³] (FP1).

    Inputs: the projection sequence(s) in ρ and, optionally, the hopf analyses; the
    densities where the matching analysis finds the equilibrium linearly stable are
    shaded, its Hopf point and the paper's ρ ≈ 0.5 kg m⁻³ marked.  Writes
    ``out_base.png`` and ``out_base.svg``.
    """
    _single(datasets, out_base, "density_sequence", mark_hopf=True)


def wind_density_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 8: the δ1–ρ sequence at w_y2 = 0, 20, 40 m s⁻¹, one row each (ordered by wind),
    sharing the ρ axis, each with its stable densities, its Hopf point and the paper's;
    the values in a note to the right of each row, one legend below.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    who = "wind_density_sequences"
    sequences, hopf, _ = split_inputs(datasets, who)
    sequences = sorted(sequences, key=_wind)
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH, STACKED_PANEL_HEIGHT * len(sequences) + 0.6)
        axes = fig.subplots(len(sequences), 1, squeeze=False, sharex=True).ravel()
        for k, (ax, ds) in enumerate(zip(axes, sequences)):
            lines = _draw_panel(ax, ds, hopf=match_hopf(ds, hopf), mark_hopf=True,
                                xlabel=k == len(sequences) - 1)
            legend.note(ax, lines, "right")
            style.panel_label(ax, k)
        legend.figure_legend(fig, axes)
        style.save(fig, out_base)


def wind_sequence(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 9: δ1 [deg] sampled after the transient versus w_y2 [m s⁻¹] with linear
    aerodynamics (FP1).  Writes ``out_base.png`` and ``out_base.svg``."""
    _single(datasets, out_base, "wind_sequence", mark_hopf=False)


def static_moment_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 10 (FP2, cubic static moment): δ1 [deg] versus m_z2 at w_y2 = 60 m s⁻¹ (a) and
    w_z2 = 60 m s⁻¹ (b), versus w_y2 (c) and w_z2 (d) [m s⁻¹] at m_z2 = 30.

    Inputs: the four sequences (attribute ``panel``) and the threshold sets whose
    critical values are marked on the panel of the same letter.  Writes
    ``out_base.png`` and ``out_base.svg``.
    """
    _grid(datasets, out_base, "static_moment_sequences")


def damping_moment_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 11 (FP2, cubic damping moment): δ1 [deg] versus m_zz2 at w_y2 = 60 m s⁻¹ (a) and
    w_z2 = 60 m s⁻¹ (b), versus w_y2 (c) and w_z2 (d) [m s⁻¹] at m_zz2 = −25.

    Inputs as for Fig. 10.  Writes ``out_base.png`` and ``out_base.svg``.
    """
    _grid(datasets, out_base, "damping_moment_sequences")
