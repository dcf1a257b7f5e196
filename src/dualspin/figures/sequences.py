"""Paper Figs. 6, 8, 9, 10 and 11: phase-trajectory projection sequences.

A projection sequence (paper §4.2) shows, for every value of a swept parameter (x
axis, in the parameter's unit), the samples of one state component — δ1 [deg] —
taken at a fixed interval after the transient (y axis): one point where the motion
settles, a vertical spread where it keeps oscillating.  Samples are coloured by the
class the study gave the run (settled / oscillating / diverged / failed); a run that
diverged gets a triangle at the top of the panel, since its samples stop (NaN) at
divergence, and a run the solver could not finish (class ``failed``: step size
underflow or ``max_steps``; neither bounded nor divergent) a black cross there, its
samples before the stop in grey.  Each mark has a legend entry only when present.
Poincaré-section crossings, where the Dataset has them, are drawn as open grey rings.

Marks on the sequence:

* grey dashed lines (and bands): the refined brackets where the class changes
  (``transition_lower`` .. ``transition_upper``); none if the sequence never changes;
* Figs. 6 and 8: the Hopf point of the equilibrium from its eigenvalues (hopf study,
  matched to the sequence by case name) and the paper's ρ ≈ 0.5 kg/m³ (dotted);
* Figs. 10 and 11: the critical value found by bisection (threshold study, matched by
  panel and swept parameter), the range of that value over the 16 sign patterns of the
  initial state (light band), and the paper's value (dotted); a critical value lost to
  a solver failure is said so in the legend.

Inputs are study Datasets in any order: projection sequences (variable
``projection``), hopf analyses (``hopf_density``) and thresholds (``critical`` over
``variant``); each function picks what it needs and ignores the claims they carry.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr
from matplotlib.lines import Line2D

from . import style
from .labels import (COMPONENT_NAMES, FIELD_SYMBOLS, axis_label, case_wind, fixed_conditions,
                     fmt, paper_value, symbol_tex, unit_text)

__all__ = ["density_sequence", "wind_density_sequences", "wind_sequence",
           "static_moment_sequences", "damping_moment_sequences", "split_inputs",
           "match_hopf", "panel_thresholds"]

REQUIRED = ("value", "projection", "status", "attrs:parameter")
THRESHOLD_REQUIRED = ("critical",)

DEFAULT_STATUS = {0: "settled", 1: "oscillating", 2: "diverged", 3: "failed"}
STATUS_COLOURS = {"settled": style.OKABE_ITO[0], "oscillating": style.OKABE_ITO[2],
                  "diverged": style.OKABE_ITO[1], "failed": style.REFERENCE_GREY}
#: Legend labels of the point clouds of stopped runs, by class.
STOPPED_LABELS = {"diverged": "diverged: samples before divergence",
                  "failed": "failed: samples before the solver stopped"}
#: The marks at the top of the panel for stopped runs: label, marker, colour.
TOP_MARKS = {"diverged": ("diverged (mark at top)", "v", style.OKABE_ITO[1]),
             "failed": ("solver failure, neither bounded nor divergent (mark at top)", "X",
                        "black")}
MARK_COLOUR = style.OKABE_ITO[3]
PAPER_LINE = {"color": "black", "linestyle": ":", "lw": 1.1, "zorder": 4}
TRANSITION_LINE = {"color": "0.3", "linestyle": "--", "lw": 0.7, "zorder": 2}

#: Field -> the quantity's name on the x axis (the Dataset's long_name otherwise).
PARAMETER_NAMES = {"density": "air density", "wy2": "vertical wind speed",
                   "wz2": "lateral wind speed", "cm_alpha3": "cubic static-moment coefficient",
                   "cm_q3": "cubic damping-moment coefficient"}
#: The paper's claim of the Hopf point read from its Fig. 6.
PAPER_HOPF_CLAIM = "hopf.rho"

#: Legend labels of the markers that mean the same on every panel.
GENERIC_LABELS = (*STOPPED_LABELS.values(), *(mark[0] for mark in TOP_MARKS.values()),
                  "Poincaré-section crossings")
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
    """(w_y2, w_z2) [m/s] of a case (attributes, else its case name)."""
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


# ----------------------------------------------------------------- drawing

def _matrix(ds: xr.Dataset, name: str) -> np.ndarray:
    """Variable ``name`` as a float array (value, other), other flattened."""
    var = ds[name]
    other = [d for d in var.dims if d != "value"]
    values = var.transpose("value", *other).values.astype(float)
    return values.reshape(ds.sizes["value"], -1)


def _draw_cloud(ax, ds: xr.Dataset, names: dict[int, str]) -> None:
    """The sampled projection of every value, coloured by status, and the divergence marks."""
    x = ds["value"].values.astype(float)
    y = _matrix(ds, "projection")
    status = np.asarray(ds["status"].values).astype(int).ravel()
    n_points = int(np.isfinite(y).sum())
    if "section" in ds.variables:
        sec = _matrix(ds, "section")
        xs, ys = np.repeat(x, sec.shape[1]), sec.ravel()
        ok = np.isfinite(xs) & np.isfinite(ys)
        if ok.any():
            ax.plot(xs[ok], ys[ok], linestyle="none", marker="o", ms=2.2, mfc="none",
                    mec=style.REFERENCE_GREY, mew=0.4, zorder=2,
                    rasterized=ok.sum() > RASTER_POINTS, label="Poincaré-section crossings")
    for code, name in names.items():
        sel = status == code
        if not sel.any():
            continue
        xs, ys = np.repeat(x[sel], y.shape[1]), y[sel].ravel()
        ok = np.isfinite(xs) & np.isfinite(ys)
        if ok.any():
            ax.plot(xs[ok], ys[ok], linestyle="none", marker="o", ms=1.3, mew=0,
                    color=STATUS_COLOURS.get(name, "black"), zorder=3,
                    label=STOPPED_LABELS.get(name, name), rasterized=n_points > RASTER_POINTS)
    for name, (label, marker, colour) in TOP_MARKS.items():
        sel = np.isin(status, [c for c, n in names.items() if n == name]) & np.isfinite(x)
        if sel.any():
            ax.plot(x[sel], np.full(int(sel.sum()), 0.965), transform=ax.get_xaxis_transform(),
                    linestyle="none", marker=marker, ms=3.0, mew=0, zorder=5, color=colour,
                    label=label)


def _draw_transitions(ax, ds: xr.Dataset, names: dict[int, str], unit: str) -> None:
    """Grey band and dashed line at every bracket where the status changes."""
    if "transition_lower" not in ds.variables or "transition_upper" not in ds.variables:
        return
    lower = np.atleast_1d(ds["transition_lower"].values).astype(float)
    upper = np.atleast_1d(ds["transition_upper"].values).astype(float)
    n = lower.size
    start = [int(v) for v in np.atleast_1d(ds["transition_from"].values)] \
        if "transition_from" in ds.variables else [None] * n
    end = [int(v) for v in np.atleast_1d(ds["transition_to"].values)] \
        if "transition_to" in ds.variables else [None] * n
    if not np.isfinite(lower).any():
        ax.plot([], [], label="no change of class over the sweep", **TRANSITION_LINE)
    labelled = 0
    for lo, hi, a, b in zip(lower, upper, start, end):
        if not (math.isfinite(lo) and math.isfinite(hi)):
            continue
        ax.axvspan(lo, hi, color="0.6", alpha=0.3, lw=0, zorder=1)
        label = None
        if labelled < MAX_LABELLED_TRANSITIONS:
            change = (f"{names.get(a, a)} → {names.get(b, b)}" if a is not None and b is not None
                      else "status change")
            label = f"{change} at {fmt((lo + hi) / 2)}" + (f" {unit}" if unit else "")
            labelled += 1
        ax.axvline((lo + hi) / 2, label=label, **TRANSITION_LINE)


def _where(x: float, span: tuple[float, float]) -> str:
    """``OUTSIDE`` if ``x`` lies outside the swept range ``span`` (the mark is clipped)."""
    lo, hi = span
    return OUTSIDE if math.isfinite(lo) and not lo <= x <= hi else ""


def _draw_hopf(ax, hopf: xr.Dataset | None, span: tuple[float, float]) -> None:
    """The Hopf point of the equilibrium (from its eigenvalues) and the paper's reading."""
    if hopf is not None:
        rho = _finite(hopf["hopf_density"].values) if "hopf_density" in hopf.variables \
            else math.nan
        kind = str(hopf.attrs.get("criticality", "")).strip()
        if math.isfinite(rho):
            ax.axvline(rho, color=MARK_COLOUR, lw=1.2, zorder=4,
                       label=f"Hopf point from the eigenvalues: ρ = {fmt(rho, 3)} kg/m³"
                             + (f", {kind}" if kind else "") + _where(rho, span))
        else:
            ax.plot([], [], color=MARK_COLOUR, lw=1.2,
                    label="no Hopf point on the equilibrium branch")
    paper = paper_value(PAPER_HOPF_CLAIM)
    if math.isfinite(paper):
        ax.axvline(paper, label=f"paper: Hopf point at ρ ≈ {paper:g} kg/m³"
                   + _where(paper, span), **PAPER_LINE)


def _draw_thresholds(ax, marks, symbol: str, unit: str, span: tuple[float, float]) -> None:
    """Critical values by bisection (with their sign-pattern range) and the paper's."""
    suffix = f" {unit}" if unit else ""
    for ds, i in marks:
        crit = _finite(ds["critical"].values[i])
        if "critical_by_sign" in ds.variables:
            by_sign = np.asarray(ds["critical_by_sign"].isel(variant=i).values, float)
            by_sign = by_sign[np.isfinite(by_sign)]
            if by_sign.size and np.ptp(by_sign) > 0:
                ax.axvspan(by_sign.min(), by_sign.max(), color=MARK_COLOUR, alpha=0.13, lw=0,
                           zorder=1, label="range over the initial-state sign patterns")
        if "critical_lower" in ds.variables and "critical_upper" in ds.variables:
            lo, hi = _finite(ds["critical_lower"].values[i]), _finite(ds["critical_upper"].values[i])
            if math.isfinite(lo) and math.isfinite(hi):
                ax.axvspan(lo, hi, color=MARK_COLOUR, alpha=0.35, lw=0, zorder=1)
        if math.isfinite(crit):
            end = _finite(ds["end_time"].values[i]) if "end_time" in ds.variables else math.nan
            note = f" to {end:g} s" if math.isfinite(end) else ""
            ax.axvline(crit, color=MARK_COLOUR, lw=1.2, zorder=4,
                       label=f"critical {symbol} = {fmt(crit)}{suffix}, bisection{note}"
                             + _where(crit, span))
        elif _search_failed(ds, i):
            ax.plot([], [], color=MARK_COLOUR, lw=1.2,
                    label=f"no critical {symbol}: lost to a solver failure")
        else:
            ax.plot([], [], color=MARK_COLOUR, lw=1.2, label=f"no critical {symbol} in the bracket")
        claims = _strings(ds, "claim_id", ds.sizes["variant"], "")
        paper = paper_value(claims[i]) if claims[i] else math.nan
        if math.isfinite(paper):
            ax.axvline(paper, label=f"paper: {paper:g}{suffix}" + _where(paper, span),
                       **PAPER_LINE)


def _search_failed(ds: xr.Dataset, i: int) -> bool:
    """Whether variant ``i``'s threshold search was stopped by a solver failure
    (``critical_status`` flagged ``failed``)."""
    if "critical_status" not in ds.variables:
        return False
    var = ds["critical_status"]
    meanings = str(var.attrs.get("flag_meanings", "")).split()
    values = np.atleast_1d(var.attrs.get("flag_values", np.arange(len(meanings))))
    codes = [int(v) for v, m in zip(values, meanings) if m == "failed"]
    return bool(codes) and int(np.atleast_1d(var.values)[i]) in codes


def _is_generic(label: str) -> bool:
    """Whether a legend label means the same on every panel (status classes, markers)."""
    return label in STATUS_COLOURS or label in GENERIC_LABELS


def _legend(ax, where: str, *, specific_only: bool = False) -> None:
    """The panel's legend, below it (``below``) or to its right (``right``); with
    ``specific_only`` only the entries that differ between panels (marks, values)."""
    handles, labels = ax.get_legend_handles_labels()
    unique = {lab: h for lab, h in zip(labels, handles)
              if not (specific_only and _is_generic(lab))}
    if not unique:
        return
    handles = [_legend_handle(h) for h in unique.values()]
    if where == "right":
        ax.legend(handles, list(unique), loc="upper left", bbox_to_anchor=(1.01, 1.0))
    else:
        ax.legend(handles, list(unique), loc="upper center", bbox_to_anchor=(0.5, -0.2),
                  ncols=1 if specific_only else 2)


def _shared_legend(fig, axes) -> None:
    """One legend below the figure for the entries common to all panels."""
    unique = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if _is_generic(lab):
                unique.setdefault(lab, h)
    if unique:
        fig.legend([_legend_handle(h) for h in unique.values()], list(unique),
                   loc="outside lower center", ncols=min(4, len(unique)))


def _legend_handle(handle):
    """Point-cloud handles drawn with a readable marker size in the legend."""
    if isinstance(handle, Line2D) and handle.get_linestyle() in ("None", "none", "") \
            and handle.get_markersize() < 2.5:
        return Line2D([], [], linestyle="none", marker=handle.get_marker(), ms=4,
                      color=handle.get_color(), mfc=handle.get_markerfacecolor(),
                      mec=handle.get_markeredgecolor(), label=handle.get_label())
    return handle


def _panel_letter(ax, ds: xr.Dataset, index: int) -> None:
    """``(a)``.. from the Dataset's ``panel`` attribute, else from its position."""
    letter = str(ds.attrs.get("panel", "")).strip() or chr(ord("a") + index)
    ax.set_title(f"({letter})", loc="left", fontweight="bold")


def _draw_panel(ax, ds: xr.Dataset, *, hopf=None, mark_hopf=False, thresholds=(),
                xlabel=True) -> None:
    """One projection sequence with its marks, axis labels and title."""
    parameter = ds.attrs["parameter"]
    known_symbol, known_unit = FIELD_SYMBOLS.get(parameter, ("", ""))
    symbol = symbol_tex(str(ds.attrs.get("parameter_symbol", ""))) or known_symbol or parameter
    units = ds["value"].attrs.get("units", known_unit)
    names = _status_names(ds)
    values = ds["value"].values.astype(float)
    finite = values[np.isfinite(values)]
    span = (float(finite.min()), float(finite.max())) if finite.size else (math.nan, math.nan)
    _draw_cloud(ax, ds, names)
    _draw_transitions(ax, ds, names, unit_text(units))
    if mark_hopf:
        _draw_hopf(ax, hopf, span)
    if thresholds:
        _draw_thresholds(ax, thresholds, symbol, unit_text(units), span)
    if span[1] > span[0]:
        margin = X_MARGIN * (span[1] - span[0])
        ax.set_xlim(span[0] - margin, span[1] + margin)
    component = str(ds.attrs.get("component", "delta1"))
    what, comp_symbol = COMPONENT_NAMES.get(component, (component, ""))
    name = PARAMETER_NAMES.get(parameter, ds["value"].attrs.get("long_name", parameter))
    if xlabel:
        ax.set_xlabel(axis_label(name, symbol, units))
    ax.set_ylabel(axis_label(f"sampled {what}", comp_symbol,
                             ds["projection"].attrs.get("units", "deg")))
    fp = str(ds.attrs.get("feature_point", "")).strip()
    title = [fp, fixed_conditions(ds.attrs, parameter)]
    cubic = [ds.attrs.get(f) for f in ("cm_alpha3", "cm_q3") if f != parameter]
    if len(cubic) == 2 and all(_finite(c) == 0.0 for c in cubic):
        title.append("linear aerodynamics")
    ax.set_title(", ".join(p for p in title if p))


def _by_panel(sequences: list[xr.Dataset]) -> list[xr.Dataset]:
    """Sequences ordered by their ``panel`` attribute (a..d), unlabelled ones after."""
    order = {id(ds): k for k, ds in enumerate(sequences)}
    return sorted(sequences, key=lambda d: (str(d.attrs.get("panel", "")).strip() or "~",
                                            order[id(d)]))


def _single(datasets, out_base, who: str, *, mark_hopf: bool) -> None:
    """One full-width panel per sequence, stacked (Figs. 6 and 9)."""
    sequences, hopf, _ = split_inputs(datasets, who)
    with style.styled():
        fig = style.new_figure(SINGLE_PANEL[0], SINGLE_PANEL[1] * len(sequences))
        axes = fig.subplots(len(sequences), 1, squeeze=False).ravel()
        for k, (ax, ds) in enumerate(zip(axes, sequences)):
            _draw_panel(ax, ds, hopf=match_hopf(ds, hopf), mark_hopf=mark_hopf)
            _legend(ax, "below")
            if len(sequences) > 1:
                _panel_letter(ax, ds, k)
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
            _draw_panel(ax, ds, thresholds=panel_thresholds(ds, thresholds))
            _legend(ax, "below", specific_only=True)
            _panel_letter(ax, ds, k)
        for ax in axes[len(sequences):]:
            ax.set_visible(False)
        _shared_legend(fig, axes[:len(sequences)])
        style.save(fig, out_base)


# ----------------------------------------------------------------- the figures

def density_sequence(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 6: δ1 [deg] sampled after the transient versus air density ρ [kg/m³] (FP1).

    Inputs: the projection sequence(s) in ρ and, optionally, the hopf analyses; the Hopf
    point of the matching analysis and the paper's ρ ≈ 0.5 kg/m³ are marked.  Writes
    ``out_base.png`` and ``out_base.svg``.
    """
    _single(datasets, out_base, "density_sequence", mark_hopf=True)


def wind_density_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 8: the δ1–ρ sequence at w_y2 = 0, 20, 40 m/s, one row each (ordered by wind),
    sharing the ρ axis, each with its Hopf point and the paper's.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    who = "wind_density_sequences"
    sequences, hopf, _ = split_inputs(datasets, who)
    sequences = sorted(sequences, key=_wind)
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH, STACKED_PANEL_HEIGHT * len(sequences))
        axes = fig.subplots(len(sequences), 1, squeeze=False, sharex=True).ravel()
        for k, (ax, ds) in enumerate(zip(axes, sequences)):
            _draw_panel(ax, ds, hopf=match_hopf(ds, hopf), mark_hopf=True,
                        xlabel=k == len(sequences) - 1)
            _legend(ax, "right")
            style.panel_label(ax, k)
        style.save(fig, out_base)


def wind_sequence(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 9: δ1 [deg] sampled after the transient versus w_y2 [m/s] with linear
    aerodynamics (FP1).  Writes ``out_base.png`` and ``out_base.svg``."""
    _single(datasets, out_base, "wind_sequence", mark_hopf=False)


def static_moment_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 10 (FP2, cubic static moment): δ1 [deg] versus m_z2 at w_y2 = 60 m/s (a) and
    w_z2 = 60 m/s (b), versus w_y2 (c) and w_z2 (d) [m/s] at m_z2 = 30.

    Inputs: the four sequences (attribute ``panel``) and the threshold sets whose
    critical values are marked on the panel of the same letter.  Writes
    ``out_base.png`` and ``out_base.svg``.
    """
    _grid(datasets, out_base, "static_moment_sequences")


def damping_moment_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 11 (FP2, cubic damping moment): δ1 [deg] versus m_zz2 at w_y2 = 60 m/s (a) and
    w_z2 = 60 m/s (b), versus w_y2 (c) and w_z2 (d) [m/s] at m_zz2 = −25.

    Inputs as for Fig. 10.  Writes ``out_base.png`` and ``out_base.svg``.
    """
    _grid(datasets, out_base, "damping_moment_sequences")
