r"""Calibration: recover the parameters the paper omits (m, l, …) from its Table 3.

Only the combinations S/m, S·l, S·l² and S·l·d·|m_y| are identifiable from Table 3,
so the calibration fixes d (hence S) and fits the configured set (``fit``, e.g. mass
and length) by least squares

.. math:: \min_θ \sum_j \big(λ_j^{model}(θ) − λ_j^{paper}\big)^2

over every real and imaginary part of Table 3 except those in ``exclude``.  Each
model value is an eigenvalue of the Jacobian at the equilibrium found by Newton.
The uncertainty is that of the table's rounding: the fit is repeated on
``perturbations`` tables with every entry shifted by an independent uniform error in
±``rounding``, and the spread of those refits is reported (standard deviation and
half-range).  Rounding errors are small, so each refit solves the least-squares
problem linearised at the optimum, ``Δθ = argmin ‖S Δθ − ε‖`` with the sensitivity
``S = ∂λ/∂θ`` from central differences; a test checks this against full nonlinear
refits.  ``checks`` refit with one more parameter free (e.g. the FP1 Magnus
coefficient, or d): each should land on its configured value.

A fit may leave the model's range: a trial value outside a parameter's allowed
values (a length ≤ 0, say) or one at which Newton finds no equilibrium for some case
of Table 3 (:class:`FitError`).  For a check that is a result, the check failed: its
value and spread are NaN, the reason is kept in ``check_reason`` and in the claim's
note, and the other checks go on.  For the main fit it is an error naming the fitted
parameters and the values at which the fit left the range: without it there is no
fitted value, no residual and no spread, nothing to write.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.optimize import least_squares

from .. import case_inputs
from ..engine import NewtonError, newton_equilibrium, oscillation_modes, sorted_eigenvalues
from ..model import FIELD_SPECS, ParameterError
from ..paper import paper_claims
from .common import ClaimSet, per_element_units, reason_variable, rocket_system

__all__ = ["calibrate", "table3_entries", "Table3Entry", "FitError"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "calibration",
    "runs": "calibrate",
    "order": 3,
    "title": "Calibration of omitted rocket parameters against Table 3",
    "slice": "all",      # a calibration reads every feature point
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {},
        "required": [],
        "case": {
            "required": ["fit", "exclude", "rounding", "perturbations", "seed"],
            "properties": {
                "fit": {
                    "type": "array",
                    "minItems": 1,
                    "uniqueItems": True,
                    "items": {"enum": ["mass", "length", "diameter", "canard_spin_momentum"]},
                },
                "checks": {
                    "type": "array",
                    "items": {
                        "type": "object",
                        "additionalProperties": False,
                        "required": ["free"],
                        "properties": {
                            "free": {
                                "enum": [
                                    "mass", "length", "diameter", "canard_spin_momentum", "cm_magnus",
                                    "cm_q", "cm_alpha", "cl_alpha",
                                ],
                            },
                            "feature_point": {"type": "string"},
                        },
                    },
                },
                "exclude": {"type": "array", "items": {"type": "string"}},
                "rounding": {"type": "number", "exclusiveMinimum": 0},
                "perturbations": {"type": "integer", "minimum": 0, "maximum": 100000},
                "seed": {"type": "integer", "minimum": 0},
            },
        },
    },
}


class FitError(ParameterError):
    """A least-squares fit tried values of its free parameters outside the model's range."""

_CLAIM = re.compile(r"^eig\.(?P<fp>[^.]+)\.(?:wy(?P<wy>[\dp]+))?(?:wz(?P<wz>[\dp]+))?"
                    r"\.mode(?P<mode>\d)\.(?P<part>re|im)$")


@dataclass(frozen=True)
class Table3Entry:
    claim: str
    feature_point: str
    wy2: float
    wz2: float
    mode: int
    part: str
    value: float


def table3_entries(feature_points) -> list[Table3Entry]:
    """The numeric Table 3 entries of the paper data file, matched to feature points."""
    names = {fp.lower(): fp for fp in feature_points}
    out = []
    for claim, row in paper_claims().iterrows():
        m = _CLAIM.match(claim)
        if not m or m["fp"] not in names or not np.isfinite(row["paper"]):
            continue
        wy = float(m["wy"].replace("p", ".")) if m["wy"] else 0.0
        wz = float(m["wz"].replace("p", ".")) if m["wz"] else 0.0
        out.append(Table3Entry(claim, names[m["fp"]], wy, wz, int(m["mode"]), m["part"],
                               float(row["paper"])))
    return out


class _Model:
    """Table 3 as a function of the free parameters ``θ``."""

    def __init__(self, slice_: dict, entries: list[Table3Entry], free: list[tuple[str, str | None]]):
        self.slice, self.entries, self.free = slice_, entries, free
        self.cases = sorted({(e.feature_point, e.wy2, e.wz2) for e in entries})
        self.system = rocket_system()
        self._guess = {c: np.zeros(4) for c in self.cases}

    def default(self) -> np.ndarray:
        """The configured values of the free parameters (a shared one read at any point)."""
        first = next(iter(self.slice["feature_points"]))
        return np.array([getattr(case_inputs.parameters_for(self.slice, fp or first), name)
                         for name, fp in self.free], dtype=float)

    def describe(self, theta: np.ndarray) -> str:
        """``mass = 45.9 kg, length = 2.91 m``: free parameters and values in words."""
        return ", ".join(f"{n}{f'.{fp.lower()}' if fp else ''} = {float(v):.6g} {_unit(n)}"
                         for (n, fp), v in zip(self.free, theta))

    def predict(self, theta: np.ndarray) -> np.ndarray:
        """Table 3 at the free parameters ``theta``; :class:`FitError` outside the model's
        range (a parameter not allowed, or no equilibrium found by Newton)."""
        modes = {}
        for fp, wy, wz in self.cases:
            over = {n: float(v) for (n, f), v in zip(self.free, theta) if f in (None, fp)}
            try:
                p = case_inputs.parameters_for(self.slice, fp, wy2=wy, wz2=wz, **over)
                x, _ = newton_equilibrium(self.system, p, self._guess[(fp, wy, wz)])
            except (ParameterError, NewtonError) as exc:
                raise FitError(f"left the model's range at {self.describe(theta)} "
                               f"({fp}, wy2 = {wy:g}, wz2 = {wz:g} m/s): {exc}") from None
            self._guess[(fp, wy, wz)] = x
            modes[(fp, wy, wz)] = oscillation_modes(sorted_eigenvalues(self.system.jacobian(x, p)))
        vals = []
        for e in self.entries:
            lam = modes[(e.feature_point, e.wy2, e.wz2)][e.mode - 1]
            vals.append(lam.real if e.part == "re" else lam.imag)
        return np.array(vals)


def _fit(model: _Model, target: np.ndarray, used: np.ndarray, start: np.ndarray) -> np.ndarray:
    res = least_squares(lambda th: (model.predict(th) - target)[used], start,
                        x_scale=np.abs(start), xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return res.x


def sensitivity(model: _Model, theta: np.ndarray, rel_step: float = 1e-5) -> np.ndarray:
    """``S[j, k] = ∂λ_j/∂θ_k`` by central differences [unit of λ per unit of θ]."""
    cols = []
    for k in range(theta.size):
        h = rel_step * max(abs(theta[k]), 1e-8)
        up, down = theta.copy(), theta.copy()
        up[k] += h
        down[k] -= h
        cols.append((model.predict(up) - model.predict(down)) / (2 * h))
    return np.stack(cols, axis=-1)


def _fit_with_spread(model, entries, used, start, rounding, n, rng):
    """Best fit and ``n`` linearised refits on tables perturbed within ±rounding.

    The perturbations are drawn first, so that a fit that fails (:class:`FitError`)
    leaves the random draws of the fits after it as they would be.
    """
    target = np.array([e.value for e in entries])
    eps = rng.uniform(-rounding, rounding, (n, target.size))[:, used]
    best = _fit(model, target, used, start)
    s_used = sensitivity(model, best)[used]
    delta = np.linalg.lstsq(s_used, eps.T, rcond=None)[0].T
    return best, best + delta.reshape(n, best.size)


def calibrate(slice_: dict, progress=None) -> xr.Dataset:
    """Fit the configured parameters to Table 3 and run the identifiability checks."""
    spec = slice_["study"]["spec"]
    entries = table3_entries(slice_["feature_points"])
    if not entries:
        raise case_inputs.ConfigError("calibration: no Table 3 entry matches the configured feature points")
    excluded = set(spec["exclude"])
    used = np.array([e.claim not in excluded for e in entries])
    rng = np.random.default_rng(spec["seed"])
    n_pert, rounding = int(spec["perturbations"]), float(spec["rounding"])

    free = [(name, None) for name in spec["fit"]]
    model = _Model(slice_, entries, free)
    default = model.default()
    # Start well away from the configured values so the fit cannot inherit them.
    try:
        best, refits = _fit_with_spread(model, entries, used, 0.8 * default, rounding, n_pert,
                                        rng)
    except FitError as exc:
        raise FitError(f"calibration case {slice_['study']['case']!r}: the least-squares fit of "
                       f"{', '.join(spec['fit'])} to Table 3 {exc}; no calibration can be "
                       f"written (check the configured fit, exclude and feature points)") from None
    predicted = model.predict(best)
    if progress:
        progress(f"fit {spec['fit']} = {best.round(5).tolist()} ({n_pert} perturbed refits)")

    claims = ClaimSet()
    spread = refits.std(axis=0, ddof=1) if n_pert > 1 else np.full(best.size, np.nan)
    half_range = (np.ptp(refits, axis=0) / 2) if n_pert else np.full(best.size, np.nan)
    for (name, _), b, s, h, d in zip(free, best, spread, half_range, default):
        claims.add(f"calibration.{name}", b, _unit(name),
                   passed=abs(b - d) <= max(3 * s, h),
                   note=f"configured {d:g}; refit spread sd {s:.3g}, half-range {h:.3g}")

    check_rows = []
    for chk in spec.get("checks", []):
        fp = chk.get("feature_point")
        cfree = free + [(chk["free"], fp)]
        cmodel = _Model(slice_, entries, cfree)
        cdefault = cmodel.default()
        label = chk["free"] + (f".{fp.lower()}" if fp else "")
        try:
            cbest, crefits = _fit_with_spread(cmodel, entries, used, 0.8 * cdefault, rounding,
                                              n_pert, rng)
        except FitError as exc:
            why = f"the refit with {chk['free']} free {exc}"
            claims.add(f"calibration.check.{label}", np.nan, _unit(chk["free"]), passed=False,
                       note=f"free fit with {spec['fit']}; configured {cdefault[-1]:g}; failed: "
                            f"{why}")
            check_rows.append((label, np.nan, np.nan, np.nan, cdefault[-1], why,
                               _unit(chk["free"])))
            if progress:
                progress(f"check {label}: failed: {why}")
            continue
        s = crefits[:, -1].std(ddof=1) if n_pert > 1 else np.nan
        h = np.ptp(crefits[:, -1]) / 2 if n_pert else np.nan
        claims.add(f"calibration.check.{label}", cbest[-1], _unit(chk["free"]),
                   passed=abs(cbest[-1] - cdefault[-1]) <= max(3 * s, h),
                   note=f"free fit with {spec['fit']}; configured {cdefault[-1]:g}; "
                        f"refit sd {s:.3g}, half-range {h:.3g}")
        check_rows.append((label, cbest[-1], s, h, cdefault[-1], "", _unit(chk["free"])))
        if progress:
            progress(f"check {label}: {cbest[-1]:.5g} +- {s:.2g} (configured {cdefault[-1]:g})")

    paper = np.array([e.value for e in entries])
    labels = [name for name, _ in free]
    ds = xr.Dataset(
        {
            "fitted": ("parameter", best,
                       per_element_units("least-squares value", "parameter_unit")),
            "configured": ("parameter", default,
                           per_element_units("value in the configuration", "parameter_unit")),
            "refit_sd": ("parameter", spread,
                         per_element_units("standard deviation over perturbed-table refits",
                                           "parameter_unit")),
            "refit_half_range": ("parameter", half_range,
                                 per_element_units("half-range over perturbed-table refits",
                                                   "parameter_unit")),
            "parameter_unit": ("parameter", np.array([_unit(n) for n in labels], dtype=object),
                               {"long_name": "unit of the parameter (UDUNITS)", "units": "1"}),
            "paper": ("entry", paper, _rate_attrs("Table 3 value")),
            "model": ("entry", predicted, _rate_attrs("model value at the fitted parameters")),
            "residual": ("entry", predicted - paper, _rate_attrs("model minus Table 3")),
            "used_in_fit": ("entry", used.astype(np.int8), {"long_name": "1 if the entry was fitted",
                                                            "units": "1"}),
        },
        coords={
            "parameter": ("parameter", np.array(labels, dtype=object), {"long_name": "fitted parameter"}),
            "entry": ("entry", np.array([e.claim for e in entries], dtype=object),
                      {"long_name": "Table 3 entry (claim id)"}),
        },
        attrs={"case": slice_["study"]["case"], "perturbations": n_pert, "rounding": rounding,
               "excluded": ", ".join(sorted(excluded)) or "none"},
    )
    if check_rows:
        ds = ds.merge(_checks_dataset(check_rows))
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override")


def _checks_dataset(rows) -> xr.Dataset:
    """The identifiability checks: one row per extra free parameter."""
    label, value, sd, half, configured, why, unit = (list(col) for col in zip(*rows))
    return xr.Dataset(
        {
            "check_value": ("check", value, per_element_units(
                "value of the extra free parameter", "check_unit")),
            "check_refit_sd": ("check", sd, per_element_units("sd over perturbed refits",
                                                              "check_unit")),
            "check_refit_half_range": ("check", half, per_element_units(
                "half-range over perturbed refits", "check_unit")),
            "check_configured": ("check", configured, per_element_units("configured value",
                                                                        "check_unit")),
            "check_unit": ("check", np.array(unit, dtype=object),
                           {"long_name": "unit of the extra free parameter (UDUNITS)",
                            "units": "1"}),
            "check_reason": reason_variable("check", why, "why the check failed to give a "
                                            "value (empty where it gave one)"),
        },
        coords={"check": ("check", np.array(label, dtype=object),
                          {"long_name": "identifiability check (extra free parameter)"})},
    )


def _unit(name: str) -> str:
    return FIELD_SPECS[name].unit


def _rate_attrs(long_name: str) -> dict[str, str]:
    """Attributes of Table 3 entries: real parts [1/s] and imaginary parts [rad/s], one
    unit in UDUNITS, where the radian is 1."""
    return {"long_name": long_name, "units": "s-1",
            "comment": "real parts (.re) are decay rates in s-1, imaginary parts (.im) "
                       "angular frequencies in rad s-1, the same unit since the radian is 1"}
