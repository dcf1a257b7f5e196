"""Table 3: Jacobian eigenvalues and the type of the equilibrium under a steady wind.

The equilibrium is found by Newton's method from the origin; its state is stored as
the angles of attack δ1, δ2 [rad] (``equilibrium_angle``, also in degrees) and the
transverse rates ωη, ωζ [rad/s] (``equilibrium_rate``).  Where Newton does not
reach one (no convergence, a singular Jacobian, a non-finite iterate) the case is a
result all the same: the equilibrium, eigenvalues and modes are NaN, the
classification ``"not found"``, every claim NaN with the reason as its note, and the
reason is kept in ``equilibrium_reason``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..engine import classify_equilibrium, oscillation_modes, sorted_eigenvalues
from .common import (DEG, NOT_FOUND, ClaimSet, find_equilibrium, parameters_from_slice,
                     reason_variable, rocket_system, wind_tag)

__all__ = ["equilibrium_eigenvalues"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "eigenvalues",
    "runs": "equilibrium_eigenvalues",
    "order": 2,
    "title": "Jacobian eigenvalues at the equilibrium under wind (Table 3)",
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {},
        "required": [],
        "case": {
            "required": ["feature_point", "wy2", "wz2"],
            "properties": {"feature_point": {"type": "string"}, "wy2": {"type": "number"},
                           "wz2": {"type": "number"}},
        },
    },
}


def equilibrium_eigenvalues(slice_: dict, progress=None) -> xr.Dataset:
    """Equilibrium, eigenvalues, modes and classification for one wind case.

    Claims: ``eig.<fp>.<wind>.mode<k>.re|im`` [1/s, rad/s] and ``eig.<fp>.<wind>.class``
    (passes when the equilibrium is a stable focus, as the paper finds for every case;
    fails, NaN, when no equilibrium was found).
    """
    spec = slice_["study"]["spec"]
    fp, wy, wz = spec["feature_point"], float(spec["wy2"]), float(spec["wz2"])
    p = parameters_from_slice(slice_, wy2=wy, wz2=wz)
    system = rocket_system()
    eq = find_equilibrium(system, p, np.zeros(4))
    x_eq, iters = eq.state, eq.iterations
    n = system.dimension
    if eq.found:
        ev = sorted_eigenvalues(system.jacobian(x_eq, p))
        kind = classify_equilibrium(ev)
        modes = oscillation_modes(ev)
    else:
        ev, kind = np.full(n, np.nan + 1j * np.nan), NOT_FOUND
        modes = np.full(n // 2, np.nan + 1j * np.nan)
    if progress:
        progress(f"{fp} wy2={wy:g} wz2={wz:g} m/s: " + (f"{kind}, Newton {iters} iterations"
                                                        if eq.found else eq.reason))

    prefix = f"eig.{fp.lower()}.{wind_tag(wy, wz)}"
    claims = ClaimSet()
    for k, lam in enumerate(modes, start=1):
        claims.add(f"{prefix}.mode{k}.re", lam.real, "s-1",
                   note="real part of the pair" if eq.found else eq.reason)
        claims.add(f"{prefix}.mode{k}.im", lam.imag, "rad s-1",
                   note="frequency of the pair" if eq.found else eq.reason)
    claims.add(f"{prefix}.class", float(kind == "stable focus") if eq.found else np.nan, "1",
               passed=kind == "stable focus",
               note=f"equilibrium is a {kind}" if eq.found else eq.reason)

    eig = np.arange(ev.size)
    mode = np.arange(1, modes.size + 1)
    ds = xr.Dataset(
        {
            "equilibrium_angle": ("angle", x_eq[:2], {"long_name": "angles of attack at "
                                                      "equilibrium", "units": "rad"}),
            "equilibrium_rate": ("rate", x_eq[2:], {"long_name": "transverse rates at "
                                                    "equilibrium", "units": "rad s-1"}),
            "delta1_eq_deg": ((), x_eq[0] * DEG, {"long_name": "pitch angle of attack at "
                                                  "equilibrium", "units": "degree"}),
            "delta2_eq_deg": ((), x_eq[1] * DEG, {"long_name": "yaw angle of attack at "
                                                  "equilibrium", "units": "degree"}),
            "eig_real": ("eig", ev.real, {"long_name": "real part of Jacobian eigenvalue",
                                          "units": "s-1"}),
            "eig_imag": ("eig", ev.imag, {"long_name": "imaginary part of Jacobian eigenvalue",
                                          "units": "rad s-1"}),
            "mode_damping": ("mode", modes.real, {"long_name": "real part of complex pair "
                                                  "(mode 1 = larger frequency)", "units": "s-1"}),
            "mode_frequency": ("mode", modes.imag, {"long_name": "imaginary part of complex "
                                                    "pair", "units": "rad s-1"}),
            "classification": ((), kind, {"long_name": "type of the equilibrium", "units": "1"}),
            "newton_iterations": ((), iters, {"long_name": "Newton iterations (0 when no "
                                              "equilibrium was found)", "units": "1"}),
            "equilibrium_reason": reason_variable((), eq.reason, "why the equilibrium is NaN "
                                                  "(empty where it was found)"),
        },
        coords={
            "angle": ("angle", list(system.state_names[:2]), {"long_name": "angle of attack"}),
            "rate": ("rate", list(system.state_names[2:]), {"long_name": "transverse rate"}),
            "eig": ("eig", eig, {"long_name": "eigenvalue index (decreasing imaginary part)"}),
            "mode": ("mode", mode, {"long_name": "oscillation mode"}),
            "wy2": ((), wy, {"long_name": "vertical wind w_y2", "units": "m s-1"}),
            "wz2": ((), wz, {"long_name": "lateral wind w_z2", "units": "m s-1"}),
        },
        attrs={"feature_point": fp, "case": slice_["study"]["case"]},
    )
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override")
