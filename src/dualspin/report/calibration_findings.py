"""What the calibration study found: the fitted parameters with their spread, the
residuals against Table 3, and the identifiability checks.

Input: a calibration output in its study's schema: per ``parameter`` the least-squares
value ``fitted``, the ``configured`` one, the spread of refits on tables perturbed within
their rounding (``refit_sd``, ``refit_half_range``) and ``parameter_unit``; per Table 3
``entry`` the ``paper`` and ``model`` values, the ``residual`` (model − paper; real parts
[s⁻¹], imaginary parts [rad s⁻¹]) and ``used_in_fit``; per ``check`` the free-fit
``check_value``, ``check_configured`` and ``check_refit_sd``.  Output: plain data
(:class:`~dualspin.report.values.Reading` values, floats, text), no HTML.  A missing
variable gives no rows; a NaN value reads as "no value" with its recorded reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .inputs import DatasetEntry, ReportInputs
from .values import Reading, quantity_name, read_value, strings

__all__ = ["FittedParameter", "Residual", "IdentifiabilityCheck", "calibration_outputs",
           "fitted_parameters", "residuals", "residual_summary", "identifiability_checks",
           "fit_settings"]


@dataclass(frozen=True)
class FittedParameter:
    """A parameter fitted to Table 3: its code name, what it is, the least-squares and
    the configured value, the refits' standard deviation and half-range, its unit."""

    name: str
    quantity: str
    fitted: Reading
    configured: Reading
    refit_sd: Reading
    refit_half_range: Reading
    unit: str


@dataclass(frozen=True)
class Residual:
    """One Table 3 entry: the paper's value, the model's, model − paper, and whether the
    fit used it."""

    entry: str
    paper: float
    model: float
    residual: float
    used: bool


@dataclass(frozen=True)
class IdentifiabilityCheck:
    """A refit with one more parameter free: the parameter, its free-fit value, its
    configured value and the refits' standard deviation."""

    name: str
    value: Reading
    configured: Reading
    refit_sd: Reading


def calibration_outputs(inputs: ReportInputs) -> list[DatasetEntry]:
    """The calibration outputs: those of the study, and any holding both ``fitted`` and
    ``residual``."""
    return [d for d in inputs.datasets
            if d.study == "calibration" or ("fitted" in d.ds.variables
                                            and "residual" in d.ds.variables)]


def fitted_parameters(ds: xr.Dataset) -> list[FittedParameter]:
    """One :class:`FittedParameter` per ``parameter``; ``[]`` without ``fitted``."""
    if "fitted" not in ds.variables:
        return []
    names = strings(ds, "parameter")
    units = strings(ds, "parameter_unit") or [""] * len(names)
    return [FittedParameter(n, quantity_name(n),
                            *(read_value(ds, v, {"parameter": i}) for v in
                              ("fitted", "configured", "refit_sd", "refit_half_range")),
                            units[i]) for i, n in enumerate(names)]


def _entry_values(ds: xr.Dataset, name: str, n: int) -> np.ndarray:
    """Variable ``name`` over the Table 3 entries as floats; NaN where it is absent."""
    return np.asarray(ds[name].values, float) if name in ds.variables else np.full(n, math.nan)


def residuals(ds: xr.Dataset) -> list[Residual]:
    """One :class:`Residual` per Table 3 ``entry``; ``[]`` without ``residual``.  Without
    ``used_in_fit`` every entry counts as used."""
    if "residual" not in ds.variables:
        return []
    entries = strings(ds, "entry")
    used = np.asarray(ds["used_in_fit"].values) if "used_in_fit" in ds.variables \
        else np.ones(len(entries))
    paper, model = (_entry_values(ds, name, len(entries)) for name in ("paper", "model"))
    resid = np.asarray(ds["residual"].values, float)
    return [Residual(e, float(paper[i]), float(model[i]), float(resid[i]), int(used[i]) == 1)
            for i, e in enumerate(entries)]


def residual_summary(rows: list[Residual]) -> tuple[float, float]:
    """(root mean square, largest magnitude) of the residuals the fit used; NaN for
    both where it used none."""
    fitted = np.array([r.residual for r in rows if r.used], float)
    if not fitted.size:
        return math.nan, math.nan
    return float(np.sqrt(np.mean(fitted ** 2))), float(np.nanmax(np.abs(fitted)))


def identifiability_checks(ds: xr.Dataset) -> list[IdentifiabilityCheck]:
    """One :class:`IdentifiabilityCheck` per ``check``; ``[]`` without ``check_value``."""
    if "check_value" not in ds.variables:
        return []
    return [IdentifiabilityCheck(c, *(read_value(ds, v, {"check": i}) for v in
                                      ("check_value", "check_configured", "check_refit_sd")))
            for i, c in enumerate(strings(ds, "check"))]


def fit_settings(ds: xr.Dataset) -> str:
    """``perturbations = 200, rounding = 0.005``: the settings of the fit the output
    records (``perturbations``, ``rounding``, ``excluded``); ``""`` if none."""
    return ", ".join(f"{k} = {ds.attrs[k]}" for k in ("perturbations", "rounding", "excluded")
                     if k in ds.attrs)
