"""The panels of the projection-sequence figures (Figs. 6, 8–11), joined from study outputs.

A figure of projection sequences shows one panel per sequence, with the marks other
studies give for the same case (:mod:`.sequence_marks`): the hopf analysis of the case
(Figs. 6, 8) and the threshold variants of its panel (Figs. 10, 11).  This module sorts
the study Datasets it is given (:func:`split_inputs`), orders the sequences as the
figure shows them, matches each with its marks and returns each panel as plain data
(:class:`SequencePanel`); :mod:`dualspin.figures.sequences` draws it.  No Matplotlib.

Inputs, in any order (each function picks what it needs and ignores the claims they
carry):

* projection sequences: ``projection`` [deg] over (``value``, ``sample``), ``status``
  over ``value`` (a CF flag variable: ``settled oscillating diverged failed``), the
  coordinate ``value`` [the swept parameter's unit] and the attribute ``parameter``;
  optional ``section`` [deg] over (``value``, crossing), ``sample_time`` [s],
  ``transition_lower``/``transition_upper`` [parameter unit] and
  ``transition_from``/``transition_to`` (status codes) over ``transition``, and the
  attributes ``panel``, ``case``, ``feature_point``, ``component``,
  ``parameter_symbol``, ``settle_tolerance_deg`` [deg], the fixed fields;
* hopf analyses (``hopf_density`` or ``eig_real``) and threshold sets (``critical``
  over ``variant``), as :mod:`.sequence_marks` reads them.

Values keep the units of their Dataset (``units`` attributes).

Raises :class:`~dualspin.io.InputError` (a ValueError), before anything is drawn, naming
the Dataset (by position and case) and what it lacks when a sequence lacks ``value``,
``projection``, ``status`` or the attribute ``parameter``, when a Dataset is none of the
three kinds (a threshold set without ``critical`` over ``variant`` is none), and when no
sequence is given at all.  A panel letter no sequence has is no error: the panel is left
out, with the threshold variants of that letter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .inputs import input_error, require_variables
from .labels import COMPONENT_NAMES, FIELD_SYMBOLS, case_wind, fixed_conditions, symbol_tex
from .quantity import DEGREE, duration_units, with_unit
from .sequence_marks import (CriticalValue, HopfMarks, critical_value, finite, hopf_marks,
                             match_hopf, panel_thresholds)

__all__ = ["Points", "ClassSamples", "ClassChange", "SequencePanel", "split_inputs",
           "class_labels", "sequence_panel", "panels_in_order", "panels_by_wind",
           "panels_by_letter", "REQUIRED", "STOPPED_CLASSES", "PARAMETER_NAMES"]

REQUIRED = ("value", "projection", "status", "attrs:parameter")

DEFAULT_STATUS = {0: "settled", 1: "oscillating", 2: "diverged", 3: "failed"}
#: The classes of runs that stopped before the end of the window (their samples end).
STOPPED_CLASSES = ("diverged", "failed")
#: Field -> the quantity's name on the x axis (the Dataset's long_name otherwise).
PARAMETER_NAMES = {"density": "air density", "wy2": "vertical wind speed",
                   "wz2": "lateral wind speed", "cm_alpha3": "cubic static-moment coefficient",
                   "cm_q3": "cubic damping-moment coefficient"}


@dataclass(frozen=True)
class Points:
    """Points of a sequence: the swept value [parameter unit] and the sampled component
    [component unit] of each, both finite, of equal length."""

    value: np.ndarray
    sample: np.ndarray


@dataclass(frozen=True)
class ClassSamples:
    """The finite samples of the runs of one class.

    ``name``: the study's class (``settled``, ``oscillating``, ``diverged``, ``failed``);
    ``label``: what the class measures, for the legend (:func:`class_labels`).
    """

    name: str
    label: str
    points: Points


@dataclass(frozen=True)
class ClassChange:
    """A refined bracket ``lower`` .. ``upper`` [parameter unit] where the class changes,
    from class ``before`` to class ``after`` (study class names; None where the
    sequence does not say)."""

    lower: float
    upper: float
    before: str | None
    after: str | None

    @property
    def centre(self) -> float:
        """The middle of the bracket [parameter unit]."""
        return (self.lower + self.upper) / 2


@dataclass(frozen=True)
class SequencePanel:
    """One projection sequence with the marks of its panel.

    The swept parameter: field ``parameter``, its name and mathtext ``symbol``, ``units``
    (CF) and ``span`` (smallest, largest finite value; NaN for none).  The sampled
    component: ``component_name``, ``component_symbol``, ``sample_units`` (CF).
    ``panel``: the sequence's panel letter (``""`` for none); ``conditions``: feature
    point and fixed conditions, the panel's title.

    ``section``: the Poincaré-section crossings (None: none finite); ``classes``: the
    samples of each class present, in the order of the status flags; ``stopped``: class
    -> swept values of the runs that stopped that way (:data:`STOPPED_CLASSES`, those
    present); ``sample_count``: finite samples of the projection; ``axis_samples``:
    every sample the y axis must show (projection at finite values, section crossings).

    ``changes``: where the class changes (None: the sequence carries no transitions);
    ``hopf``: the Hopf marks (None: not asked for); ``critical``: the critical values of
    the threshold variants on the panel.
    """

    parameter: str
    parameter_name: str
    symbol: str
    units: str
    span: tuple[float, float]
    component_name: str
    component_symbol: str
    sample_units: str
    panel: str
    conditions: str
    section: Points | None
    classes: tuple[ClassSamples, ...]
    stopped: dict[str, np.ndarray]
    sample_count: int
    axis_samples: np.ndarray
    changes: tuple[ClassChange, ...] | None
    hopf: HopfMarks | None
    critical: tuple[CriticalValue, ...]


# ----------------------------------------------------------------- sorting the inputs

def split_inputs(datasets: list[xr.Dataset], who: str):
    """Sort ``datasets`` into (sequences, hopf analyses, thresholds) by their contents.

    Raises an input error naming the first Dataset that is none of the three or lacks a
    required variable, or if there is no sequence at all.
    """
    sequences, hopf, thresholds = [], [], []
    for k, ds in enumerate(datasets):
        if "projection" in ds.variables:
            require_variables(ds, REQUIRED, who, f"dataset {k} (case {ds.attrs.get('case', '?')})")
            sequences.append(ds)
        elif "critical" in ds.variables and "variant" in ds.dims:
            thresholds.append(ds)
        elif "hopf_density" in ds.variables or "eig_real" in ds.variables:
            hopf.append(ds)
        else:
            raise input_error(who, f"dataset {k} is neither a projection sequence "
                              "(projection), a hopf analysis (hopf_density) nor a "
                              "threshold set (critical over variant)", ds)
    if not sequences:
        raise input_error(who, "no projection-sequence dataset given (need at least one)")
    return sequences, hopf, thresholds


# ----------------------------------------------------------------- classes and samples

def _status_names(ds: xr.Dataset) -> dict[int, str]:
    """Status code -> meaning, from the CF flag attributes (settled/oscillating/diverged/
    failed; outputs without the fourth class have three)."""
    attrs = ds["status"].attrs
    values = np.atleast_1d(attrs.get("flag_values", list(DEFAULT_STATUS)))
    meanings = str(attrs.get("flag_meanings", " ".join(DEFAULT_STATUS.values()))).split()
    if len(values) != len(meanings):
        return dict(DEFAULT_STATUS)
    return {int(v): m for v, m in zip(values, meanings)}


def _window_text(ds: xr.Dataset) -> str:
    """``t = 3.5–7 s``: the sampling window (sample times, else transient..duration)."""
    if "sample_time" in ds.variables:
        t = np.asarray(ds["sample_time"].values, float)
        t = t[np.isfinite(t)]
        lo, hi = (float(t.min()), float(t.max())) if t.size else (math.nan, math.nan)
        units = duration_units(ds["sample_time"].attrs.get("units"))
    else:
        lo, hi = finite(ds.attrs.get("transient")), finite(ds.attrs.get("duration"))
        units = "s"
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return ""
    return f"t = {lo:.4g}–{with_unit(f'{hi:.4g}', units)}"


def _criterion(symbol: str, relation: str, tolerance: float) -> str:
    """``: half-range of δ1 ≤ 0.01°`` (``""`` without a finite tolerance [deg])."""
    if not math.isfinite(tolerance):
        return ""
    return f": half-range of {symbol or 'the samples'} {relation} " \
           f"{with_unit(f'{tolerance:g}', DEGREE)}"


def class_labels(ds: xr.Dataset) -> dict[str, str]:
    """Study class -> legend text saying what it measures, e.g. ``not settled in the
    window t = 3.5–7 s: half-range of δ1 > 0.01 deg`` (the settle tolerance is the
    attribute ``settle_tolerance_deg``; without it the criterion is left out)."""
    window = _window_text(ds)
    where = f" in the window {window}" if window else " in the sampling window"
    tol = finite(ds.attrs.get("settle_tolerance_deg"))
    _, symbol = COMPONENT_NAMES.get(str(ds.attrs.get("component", "delta1")), ("", ""))
    return {"settled": f"settled{where}{_criterion(symbol, '≤', tol)}",
            "oscillating": f"not settled{where}{_criterion(symbol, '>', tol)}",
            "diverged": "diverged: samples before divergence",
            "failed": "failed: samples before the solver stopped"}


def _matrix(ds: xr.Dataset, name: str) -> np.ndarray:
    """Variable ``name`` as a float array (value, other), other flattened."""
    var = ds[name]
    other = [d for d in var.dims if d != "value"]
    values = var.transpose("value", *other).values.astype(float)
    return values.reshape(ds.sizes["value"], -1)


def _points(x: np.ndarray, y: np.ndarray) -> Points | None:
    """The finite points of each row of ``y`` at its value in ``x`` (None: none)."""
    xs, ys = np.repeat(x, y.shape[1]), y.ravel()
    ok = np.isfinite(xs) & np.isfinite(ys)
    return Points(xs[ok], ys[ok]) if ok.any() else None


def _classes(x: np.ndarray, y: np.ndarray, status: np.ndarray, names: dict[int, str],
             labels: dict[str, str]) -> tuple[ClassSamples, ...]:
    """The samples ``y`` (value, sample) of each class present, in the order of ``names``,
    labelled by ``labels``; ``status`` holds each value's class code."""
    out = []
    for code, name in names.items():
        sel = status == code
        points = _points(x[sel], y[sel]) if sel.any() else None
        if points is not None:
            out.append(ClassSamples(name, labels.get(name, name), points))
    return tuple(out)


def _stopped(x: np.ndarray, status: np.ndarray, names: dict[int, str]) -> dict[str, np.ndarray]:
    """Class -> the finite swept values ``x`` of the runs that stopped that way."""
    out = {}
    for name in STOPPED_CLASSES:
        sel = np.isin(status, [c for c, n in names.items() if n == name]) & np.isfinite(x)
        if sel.any():
            out[name] = x[sel]
    return out


def _changes(ds: xr.Dataset, names: dict[int, str]) -> tuple[ClassChange, ...] | None:
    """The finite brackets where the class changes (None: no transition variables)."""
    if "transition_lower" not in ds.variables or "transition_upper" not in ds.variables:
        return None
    lower = np.atleast_1d(ds["transition_lower"].values).astype(float)
    upper = np.atleast_1d(ds["transition_upper"].values).astype(float)
    ends = []
    for var in ("transition_from", "transition_to"):
        ends.append([names.get(int(v), str(int(v))) for v in np.atleast_1d(ds[var].values)]
                    if var in ds.variables else [None] * lower.size)
    return tuple(ClassChange(float(lo), float(hi), a, b)
                 for lo, hi, a, b in zip(lower, upper, *ends)
                 if math.isfinite(lo) and math.isfinite(hi))


# ----------------------------------------------------------------- panels

def _span(values: np.ndarray) -> tuple[float, float]:
    """(smallest, largest) finite swept value; NaN for none."""
    known = values[np.isfinite(values)]
    return (float(known.min()), float(known.max())) if known.size else (math.nan, math.nan)


def _conditions(ds: xr.Dataset, parameter: str) -> str:
    """``FP2, $w_{y2}$ = 60 m s⁻¹``: the feature point, the fixed conditions and, when
    both cubic coefficients not swept are zero, ``linear aerodynamics``."""
    title = [str(ds.attrs.get("feature_point", "")).strip(), fixed_conditions(ds.attrs, parameter)]
    cubic = [ds.attrs.get(f) for f in ("cm_alpha3", "cm_q3") if f != parameter]
    if len(cubic) == 2 and all(finite(c) == 0.0 for c in cubic):
        title.append("linear aerodynamics")
    return ", ".join(p for p in title if p)


def sequence_panel(ds: xr.Dataset, *, hopf: xr.Dataset | None = None, mark_hopf: bool = False,
                   thresholds=()) -> SequencePanel:
    """The panel of sequence ``ds``: with the Hopf marks of ``hopf`` (its matched
    analysis, or None) if ``mark_hopf``, and the critical values of ``thresholds``
    ((dataset, variant index) pairs, :func:`panel_thresholds`)."""
    parameter = ds.attrs["parameter"]
    known_symbol, known_unit = FIELD_SYMBOLS.get(parameter, ("", ""))
    names = _status_names(ds)
    component = str(ds.attrs.get("component", "delta1"))
    what, comp_symbol = COMPONENT_NAMES.get(component, (component, ""))
    x = ds["value"].values.astype(float)
    y = _matrix(ds, "projection")
    status = np.asarray(ds["status"].values).astype(int).ravel()
    section = _points(x, _matrix(ds, "section")) if "section" in ds.variables else None
    axis_samples = [y[np.isfinite(x)].ravel()] + ([section.sample] if section is not None else [])
    return SequencePanel(
        parameter=parameter,
        parameter_name=PARAMETER_NAMES.get(parameter, ds["value"].attrs.get("long_name",
                                                                            parameter)),
        symbol=symbol_tex(str(ds.attrs.get("parameter_symbol", ""))) or known_symbol
        or parameter,
        units=ds["value"].attrs.get("units", known_unit), span=_span(x),
        component_name=what, component_symbol=comp_symbol,
        sample_units=ds["projection"].attrs.get("units", DEGREE),
        panel=str(ds.attrs.get("panel", "")).strip(), conditions=_conditions(ds, parameter),
        section=section, classes=_classes(x, y, status, names, class_labels(ds)),
        stopped=_stopped(x, status, names), sample_count=int(np.isfinite(y).sum()),
        axis_samples=np.concatenate(axis_samples), changes=_changes(ds, names),
        hopf=hopf_marks(hopf) if mark_hopf else None,
        critical=tuple(critical_value(t, i) for t, i in thresholds))


def panels_in_order(datasets: list[xr.Dataset], who: str, *,
                    mark_hopf: bool) -> list[SequencePanel]:
    """Figs. 6 and 9: a panel per sequence in the order given, each with the Hopf marks
    of its matched analysis if ``mark_hopf``."""
    sequences, hopf, _ = split_inputs(datasets, who)
    return [sequence_panel(ds, hopf=match_hopf(ds, hopf), mark_hopf=mark_hopf)
            for ds in sequences]


def panels_by_wind(datasets: list[xr.Dataset], who: str) -> list[SequencePanel]:
    """Fig. 8: a panel per sequence ordered by wind (w_y2, then w_z2), each with the Hopf
    marks of its matched analysis."""
    sequences, hopf, _ = split_inputs(datasets, who)
    sequences = sorted(sequences, key=lambda ds: case_wind(ds.attrs))
    return [sequence_panel(ds, hopf=match_hopf(ds, hopf), mark_hopf=True) for ds in sequences]


def panels_by_letter(datasets: list[xr.Dataset], who: str) -> list[SequencePanel]:
    """Figs. 10 and 11: a panel per sequence ordered by its ``panel`` attribute (a..d;
    unlabelled ones after, in the order given), each with the critical values of the
    threshold variants of its panel and parameter.  A panel no sequence has is left
    out, with its thresholds."""
    sequences, _, thresholds = split_inputs(datasets, who)
    order = {id(ds): k for k, ds in enumerate(sequences)}
    sequences = sorted(sequences, key=lambda d: (str(d.attrs.get("panel", "")).strip() or "~",
                                                 order[id(d)]))
    return [sequence_panel(ds, thresholds=panel_thresholds(ds, thresholds)) for ds in sequences]
