"""The marks other studies put on a projection-sequence panel (Figs. 6, 8, 10, 11).

* Figs. 6 and 8: the hopf analysis of the sequence's case (:func:`match_hopf`: same
  ``case`` attribute, else same feature point and wind) gives the densities ρ [kg m⁻³]
  where the equilibrium is linearly stable, its Hopf point and its criticality
  (:func:`hopf_marks`), beside the paper's Hopf point;
* Figs. 10 and 11: every threshold variant of the sequence's panel that sweeps the same
  parameter (:func:`panel_thresholds`: coordinates ``panel`` and ``swept`` over
  ``variant``) gives a critical value by bisection with its bracket, its range over the
  sign patterns of the initial state, the end time reached and whether a solver failure
  stopped the search (:func:`critical_value`), beside the paper's value (``claim_id``).

Inputs are study Datasets: a hopf analysis (``hopf_density`` [kg m⁻³], ``eig_real``
[s⁻¹] over ``density``, attribute ``criticality``) and a threshold set (``critical`` over
``variant``, optional ``critical_lower``, ``critical_upper``, ``critical_by_sign``,
``end_time`` [s], ``critical_status``), read as the studies write them; a value a Dataset
lacks is NaN.  Values keep the units of their Dataset; the paper's values come from the
paper data file by claim id (NaN where it has none).  Raises nothing of its own: the
caller checks that a threshold set has ``critical`` (:mod:`.sequence_panels`).  No
Matplotlib.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..io import flag_codes
from .labels import FIELD_SYMBOLS, case_wind, paper_value
from .quantity import duration_units
from .stability import growth_rate, stable_intervals

__all__ = ["HopfMarks", "CriticalValue", "match_hopf", "panel_thresholds", "hopf_marks",
           "critical_value", "finite", "PAPER_HOPF_CLAIM"]

#: The paper's claim of the Hopf point read from its Fig. 6.
PAPER_HOPF_CLAIM = "hopf.rho"


@dataclass(frozen=True)
class HopfMarks:
    """The hopf analysis of a panel's case.

    ``analysed``: whether one was among the inputs; ``stable``: the intervals of ρ
    [``units``] where the equilibrium is linearly stable; ``density``: the Hopf point
    [``units``] (NaN: none on the branch); ``criticality`` (``subcritical``, ... or
    ``""``); ``paper``: the paper's Hopf point [``units``] (NaN if unknown).
    """

    analysed: bool
    stable: tuple[tuple[float, float], ...]
    density: float
    criticality: str
    paper: float
    units: str


@dataclass(frozen=True)
class CriticalValue:
    """The critical value of one threshold variant on a panel [the panel's unit].

    ``value``: by bisection (NaN: none found); ``lower``, ``upper``: its bracket (NaN
    where the set has none); ``by_sign``: the finite critical values over the sign
    patterns of the initial state; ``end_time`` [``end_time_units``]: the end time the
    bisection reached (NaN if unknown); ``lost``: whether a solver failure stopped the
    search; ``paper``: the paper's value (NaN if unknown).
    """

    value: float
    lower: float
    upper: float
    by_sign: np.ndarray
    end_time: float
    end_time_units: str
    lost: bool
    paper: float

    @property
    def bracket(self) -> tuple[float, float] | None:
        """(lower, upper) where both ends are known, else None."""
        if math.isfinite(self.lower) and math.isfinite(self.upper):
            return self.lower, self.upper
        return None

    @property
    def sign_range(self) -> tuple[float, float] | None:
        """(smallest, largest) critical value over the sign patterns; None where there
        are none or all are equal."""
        if self.by_sign.size and np.ptp(self.by_sign) > 0:
            return float(self.by_sign.min()), float(self.by_sign.max())
        return None


def finite(value) -> float:
    """``value`` as a float; NaN where it is not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def match_hopf(sequence: xr.Dataset, hopf: list[xr.Dataset]) -> xr.Dataset | None:
    """The hopf analysis of the same case as ``sequence``: same ``case`` attribute, else
    same feature point and wind; None if there is none."""
    case = sequence.attrs.get("case")
    for h in hopf:
        if case is not None and h.attrs.get("case") == case:
            return h
    for h in hopf:
        if (h.attrs.get("feature_point") == sequence.attrs.get("feature_point")
                and case_wind(h.attrs) == case_wind(sequence.attrs)):
            return h
    return None


def _strings(ds: xr.Dataset, name: str, n: int, default: str) -> list[str]:
    """Variable ``name`` as strings, or ``n`` times ``default`` where ``ds`` lacks it."""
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


def hopf_marks(hopf: xr.Dataset | None) -> HopfMarks:
    """The Hopf marks of a panel from its matched analysis (None: none among the inputs)."""
    units = FIELD_SYMBOLS["density"][1]
    paper = paper_value(PAPER_HOPF_CLAIM)
    if hopf is None:
        return HopfMarks(False, (), math.nan, "", paper, units)
    stable = ()
    if "density" in hopf.variables and "eig_real" in hopf.variables:
        stable = tuple(stable_intervals(hopf["density"].values.astype(float), growth_rate(hopf)))
    rho = finite(hopf["hopf_density"].values) if "hopf_density" in hopf.variables else math.nan
    kind = str(hopf.attrs.get("criticality", "")).strip()
    return HopfMarks(True, stable, rho, kind, paper, units)


def _search_failed(ds: xr.Dataset, i: int) -> bool:
    """Whether variant ``i``'s threshold search was stopped by a solver failure
    (``critical_status`` flagged ``failed``)."""
    if "critical_status" not in ds.variables:
        return False
    code = flag_codes(ds["critical_status"]).get("failed")
    return code is not None and int(np.atleast_1d(ds["critical_status"].values)[i]) == code


def _variant_value(ds: xr.Dataset, name: str, i: int) -> float:
    """Variable ``name`` of variant ``i`` as a finite float, NaN where absent or not finite."""
    return finite(ds[name].values[i]) if name in ds.variables else math.nan


def critical_value(ds: xr.Dataset, i: int) -> CriticalValue:
    """The critical value of variant ``i`` of threshold set ``ds``."""
    by_sign = np.empty(0)
    if "critical_by_sign" in ds.variables:
        by_sign = np.asarray(ds["critical_by_sign"].isel(variant=i).values, float)
        by_sign = by_sign[np.isfinite(by_sign)]
    bracket = (math.nan, math.nan)
    if "critical_lower" in ds.variables and "critical_upper" in ds.variables:
        bracket = (_variant_value(ds, "critical_lower", i), _variant_value(ds, "critical_upper", i))
    unit_t = duration_units(ds["end_time"].attrs.get("units") if "end_time" in ds.variables
                            else None)
    claim = _strings(ds, "claim_id", ds.sizes["variant"], "")[i]
    return CriticalValue(finite(ds["critical"].values[i]), *bracket, by_sign,
                         _variant_value(ds, "end_time", i), unit_t, _search_failed(ds, i),
                         paper_value(claim) if claim else math.nan)
