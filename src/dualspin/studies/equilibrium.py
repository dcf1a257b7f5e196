"""Fig. 4: the equilibrium branch versus one wind component, by Newton continuation.

Along the branch ``x*(w)`` the study records the eigenvalues and type of every
point, the air-relative total angle of attack (zero when the rocket has turned
fully into the wind), and a least-squares line through the origin
``δ_i*(w) ≈ k_i w``: its slope ``k_i`` [deg/(m/s)] and the largest departure
``max |δ_i* − k_i w|`` [deg] measure how linear the response is.

A branch may be lost (Newton fails at the first wind, or the continuation cannot go
on, as at a fold): from there on its points are NaN with the reason in
``equilibrium_reason``, their type ``"not found"``, and the line is fitted over the
points found (NaN when there are none besides calm air).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine import classify_equilibrium
from ..model import air_relative_angle_of_attack, total_angle_of_attack
from .common import (DEG, NOT_FOUND, ClaimSet, branch_eigenvalues, follow_branch,
                     parameters_from_slice, reason_variable, rocket_system)

__all__ = ["equilibrium_branch", "line_through_origin"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "equilibrium_branch",
    "runs": "equilibrium_branch",
    "order": 1,
    "title": "Equilibrium of the angular motion versus wind speed (Fig. 4)",
    "setting_units": {"max": "m s-1", "step": "m s-1"},
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {},
        "required": [],
        "case": {
            "required": ["feature_point", "component", "max", "step"],
            "properties": {
                "feature_point": {"type": "string"},
                "component": {"enum": ["wy2", "wz2"]},
                "max": {"$ref": "#/$defs/positive_setting"},
                "step": {"$ref": "#/$defs/positive_setting"},
                "compare": {
                    "type": "object",
                    "additionalProperties": False,
                    "required": ["feature_point", "claim"],
                    "properties": {"feature_point": {"type": "string"}, "claim": {"type": "string"}},
                },
            },
        },
    },
}

# The response counts as "about linear" when the departure from the straight line
# stays below this fraction of the largest offset along the branch.
LINEARITY_FRACTION = 0.02


def line_through_origin(w: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares slope ``k`` of ``y ≈ k w`` and the largest residual ``max |y − k w|``.

    Over the pairs where ``y`` is finite (a branch point found); NaN, NaN when no such
    pair has ``w ≠ 0``.
    """
    w, y = np.asarray(w, dtype=float), np.asarray(y, dtype=float)
    use = np.isfinite(y)
    w, y = w[use], y[use]
    if not np.any(w):
        return np.nan, np.nan
    k = float(np.dot(w, y) / np.dot(w, w))
    return k, float(np.max(np.abs(y - k * w)))


def _lost_note(w: np.ndarray, found: np.ndarray, reasons: np.ndarray) -> str:
    """``; fitted over the 3 of 7 points found; equilibrium branch lost …``, or nothing."""
    if found.all():
        return ""
    return (f"; fitted over the {int(found[1:].sum())} of {w.size - 1} points found in wind; "
            f"{reasons[~found][0]}")


def _compare(slice_: dict, spec: dict, comp: str, w: np.ndarray, slope: float, claims: ClaimSet,
             progress) -> None:
    """Claim that the rocket turns less at the other feature point under the same winds."""
    other = spec["compare"]["feature_point"]
    p = case_inputs.parameters_for(slice_, other)
    branch, reasons = follow_branch(rocket_system(), p, comp, w, np.zeros(4))
    acted = 0 if comp == "wy2" else 1
    slope_other, _ = line_through_origin(w[1:], branch.state[1:, acted] * DEG)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = float(abs(slope) / abs(slope_other))
    if progress:
        progress(f"{other} under the same {comp}: slope {slope_other:.5f} deg/(m/s)")
    claims.add(spec["compare"]["claim"], ratio, "1", passed=ratio > 1.0,
               note=f"equilibrium shift per m/s of {comp}: {abs(slope):.4g} deg at "
                    f"{spec['feature_point']} against {abs(slope_other):.4g} deg at {other} "
                    f"(0 to {w[-1]:g} m/s)" + _lost_note(w, reasons == "", reasons))


def equilibrium_branch(slice_: dict, progress=None) -> xr.Dataset:
    """Follow the equilibrium from calm air to ``max`` in steps of ``step`` of one component.

    Claims: ``equilibrium.slope.<fp>.<wy|wz>`` — the slope of the angle the wind acts
    on (δ1 for w_y2, δ2 for w_z2) [deg/(m/s)]; passes when it is negative (the rocket
    turns into the wind) and the branch is linear within ``LINEARITY_FRACTION``.
    """
    spec = slice_["study"]["spec"]
    fp, comp = spec["feature_point"], spec["component"]
    w_max, step = float(spec["max"]["value"]), float(spec["step"]["value"])
    n = int(round(w_max / step))
    w = np.linspace(0.0, n * step, n + 1)
    p = parameters_from_slice(slice_)
    system = rocket_system()
    branch, reasons = follow_branch(system, p, comp, w, np.zeros(4))
    found = reasons == ""
    x = branch.state
    along = p.replace(**{comp: w})            # the whole branch as one batch of parameter sets
    with np.errstate(invalid="ignore"):       # the Jacobian is NaN where the branch was lost
        ev = branch_eigenvalues(system.jacobian(x, along))
    kinds = np.array([classify_equilibrium(e) if ok else NOT_FOUND for e, ok in zip(ev, found)],
                     dtype=object)

    delta_deg = x[:, :2] * DEG
    fits = [line_through_origin(w[1:], delta_deg[1:, i]) for i in range(2)]
    acted = 0 if comp == "wy2" else 1
    slope, departure = fits[acted]
    span = float(np.max(np.abs(delta_deg[found, acted]))) if found.any() else np.nan
    linear = departure <= LINEARITY_FRACTION * span
    if progress:
        progress(f"{fp} {comp} 0..{w[-1]:g} m/s: {w.size} points, slope {slope:.5f} deg/(m/s)")
    tag = "wy" if comp == "wy2" else "wz"
    claims = ClaimSet()
    claims.add(f"equilibrium.slope.{fp.lower()}.{tag}", slope, "degree/(m s-1)",
               passed=slope < 0 and linear,
               note=(f"delta{acted + 1} slope; largest departure from the line "
                     f"{departure:.3g} deg = {_fraction(departure, span)} of the {span:.3g} deg "
                     f"offset; {'all' if np.all(kinds == 'stable focus') else 'not all'} points "
                     f"stable foci" + _lost_note(w, found, reasons)))

    if "compare" in spec:
        _compare(slice_, spec, comp, w, slope, claims, progress)

    ds = xr.Dataset(
        {
            "delta1_eq": ("wind", delta_deg[:, 0], {"long_name": "pitch angle of attack at "
                                                    "equilibrium", "units": "degree"}),
            "delta2_eq": ("wind", delta_deg[:, 1], {"long_name": "yaw angle of attack at "
                                                    "equilibrium", "units": "degree"}),
            "omega_eta_eq": ("wind", x[:, 2], {"long_name": "transverse rate omega_eta at "
                                               "equilibrium", "units": "rad s-1"}),
            "omega_zeta_eq": ("wind", x[:, 3], {"long_name": "transverse rate omega_zeta at "
                                                "equilibrium", "units": "rad s-1"}),
            "total_aoa_eq": ("wind", total_angle_of_attack(x[:, 0], x[:, 1]) * DEG,
                             {"long_name": "total angle of attack at equilibrium",
                              "units": "degree"}),
            "air_relative_aoa_eq": ("wind", air_relative_angle_of_attack(x, along) * DEG,
                                    {"long_name": "angle between axis and air-relative "
                                                  "velocity at equilibrium", "units": "degree"}),
            "eig_real": (("wind", "eig"), ev.real, {"long_name": "real part of Jacobian "
                                                    "eigenvalue", "units": "s-1"}),
            "eig_imag": (("wind", "eig"), ev.imag, {"long_name": "imaginary part of Jacobian "
                                                    "eigenvalue", "units": "rad s-1"}),
            "classification": ("wind", kinds, {"long_name": "type of the equilibrium",
                                               "units": "1"}),
            "newton_iterations": ("wind", branch.iterations, {"long_name": "Newton "
                                                              "iterations of the corrector "
                                                              "(0 where the branch was lost)",
                                                              "units": "1"}),
            "equilibrium_reason": reason_variable("wind", reasons, "why the equilibrium is NaN "
                                                  "(empty where it was found)"),
            "slope": ("angle", [fits[0][0], fits[1][0]],
                      {"long_name": "least-squares slope of delta_i through the origin",
                       "units": "degree/(m s-1)"}),
            "max_departure": ("angle", [fits[0][1], fits[1][1]],
                              {"long_name": "largest departure of delta_i from the fitted line",
                               "units": "degree"}),
        },
        coords={
            "wind": ("wind", w, {"long_name": f"wind component {comp}", "units": "m s-1"}),
            "eig": ("eig", np.arange(ev.shape[1]), {"long_name": "eigenvalue index "
                                                    "(decreasing imaginary part)"}),
            "angle": ("angle", ["delta1", "delta2"], {"long_name": "angle of attack"}),
        },
        attrs={"feature_point": fp, "case": slice_["study"]["case"], "wind_component": comp},
    )
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override")


def _fraction(part: float, whole: float) -> str:
    """``part / whole`` as a percentage, ``nan`` when it is not a number."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = part / whole if whole else np.nan
    return f"{ratio:.2%}" if np.isfinite(ratio) else "nan"
