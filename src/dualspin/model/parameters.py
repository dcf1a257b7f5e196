"""Parameters of the dual-spin angular-motion model, as one immutable object.

Every field may be a scalar or a NumPy array; arrays broadcast against each other
and against the state, so one object can describe a whole sweep (many winds, many
densities) at once.  Validation happens on construction: a bad value raises
:class:`ParameterError` naming the field, the value and the allowed range.

Symbols (paper -> field), units SI throughout:

=================  ==================  =========================================
paper              field               meaning
=================  ==================  =========================================
v                  ``speed``           flight speed of the centre of mass [m/s]
ω_aξ               ``spin_rate``       axial spin rate of the rocket body [rad/s]
c_x                ``cd``              drag coefficient [-]
c_y                ``cl_alpha``        lift-force slope [1/rad]
ρ                  ``density``         air density [kg/m³]
A                  ``inertia_transverse``  transverse moment of inertia [kg·m²]
C_a                ``inertia_axial``   axial moment of inertia of the body [kg·m²]
m_z (Table 1)      ``cm_alpha``        static-moment slope [1/rad]
m_zz               ``cm_q``            transverse damping-moment coefficient [-]
m_y (Table 1)      ``cm_magnus``       Magnus-moment coefficient [-]
m_z2 (§4.4 my2')   ``cm_alpha3``       δ² term of the static moment [1/rad³]
m_zz2              ``cm_q3``           δ² term of the damping moment [1/rad²]
m                  ``mass``            rocket mass [kg]
l                  ``length``          reference length (moment arm) [m]
d                  ``diameter``        calibre; S = π d²/4 [m]
L                  ``damping_length``  arm of the damping moment [m]
C_f·ω_fξ           ``canard_spin_momentum``  axial momentum of the canards [kg·m²/s]
C_Nδ·δ_C           ``canard_force``    canard control-force coefficient × deflection [-]
C_Mδ·δ_C           ``canard_moment``   canard control-moment coefficient × deflection [-]
γ_f                ``canard_roll``     roll angle of the canard assembly [rad]
w_x2, w_y2, w_z2   ``wx2, wy2, wz2``   wind in the velocity frame [m/s]
=================  ==================  =========================================
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["ParameterError", "RocketParameters", "LIFT_WIND_MODES", "FIELD_SPECS", "PAPER_SYMBOLS",
           "Scalar"]

#: A field value: one number, or an array of them for a batch of parameter sets.
Scalar = float | np.ndarray

#: How the lift's wind terms K_y, K_z are formed (see docs/model.md, 'Lift wind terms'):
#: ``"axial"`` (default) uses K_y = K_z = v_rξ, the lift of c_y·(v_r² ξ − (v_r·ξ) v_r);
#: ``"as_printed"`` uses K_y = v_rη, K_z = v_rζ as eq. 15 of the paper prints them.
LIFT_WIND_MODES = ("axial", "as_printed")


class ParameterError(ValueError):
    """A model parameter is outside its allowed range."""


@dataclass(frozen=True)
class FieldSpec:
    unit: str
    long_name: str
    rule: str  # "positive", "nonnegative", "finite"


FIELD_SPECS: dict[str, FieldSpec] = {
    "speed": FieldSpec("m s-1", "flight speed v", "positive"),
    "spin_rate": FieldSpec("rad s-1", "body spin rate omega_a_xi", "finite"),
    "cd": FieldSpec("1", "drag coefficient c_x", "finite"),
    "cl_alpha": FieldSpec("rad-1", "lift-force slope c_y", "finite"),
    "density": FieldSpec("kg m-3", "air density rho", "positive"),
    "inertia_transverse": FieldSpec("kg m2", "transverse moment of inertia A", "positive"),
    "inertia_axial": FieldSpec("kg m2", "axial moment of inertia C_a", "positive"),
    "cm_alpha": FieldSpec("rad-1", "static-moment slope m_z0", "finite"),
    "cm_q": FieldSpec("1", "transverse damping-moment coefficient m_zz0", "finite"),
    "cm_magnus": FieldSpec("1", "Magnus-moment coefficient m_y", "finite"),
    "cm_alpha3": FieldSpec("rad-3", "delta^2 term of the static moment m_z2", "finite"),
    "cm_q3": FieldSpec("rad-2", "delta^2 term of the damping moment m_zz2", "finite"),
    "mass": FieldSpec("kg", "rocket mass m", "positive"),
    "length": FieldSpec("m", "reference length l", "positive"),
    "diameter": FieldSpec("m", "calibre d", "positive"),
    "damping_length": FieldSpec("m", "arm of the damping moment L", "positive"),
    "canard_spin_momentum": FieldSpec("kg m2 s-1", "canard axial momentum C_f*omega_f_xi", "finite"),
    "canard_force": FieldSpec("1", "canard force coefficient C_N_delta*delta_C", "finite"),
    "canard_moment": FieldSpec("1", "canard moment coefficient C_M_delta*delta_C", "finite"),
    "canard_roll": FieldSpec("rad", "canard roll angle gamma_f", "finite"),
    "wx2": FieldSpec("m s-1", "wind along X2 (velocity direction)", "finite"),
    "wy2": FieldSpec("m s-1", "wind along Y2 (vertical)", "finite"),
    "wz2": FieldSpec("m s-1", "wind along Z2 (lateral)", "finite"),
}

#: How the paper writes the fields that studies sweep or fix (plain text, ``_`` subscript).
PAPER_SYMBOLS: dict[str, str] = {
    "density": "ρ", "wy2": "w_y2", "wz2": "w_z2", "wx2": "w_x2", "cm_alpha3": "m_z2",
    "cm_q3": "m_zz2", "cm_alpha": "m_z0", "cm_q": "m_zz0", "cm_magnus": "m_y", "speed": "v",
    "spin_rate": "ω_aξ", "cl_alpha": "c_y", "cd": "c_x", "mass": "m",
}


_RULE_TEXT = {"positive": "a finite number > 0", "nonnegative": "a finite number >= 0",
              "finite": "a finite number"}


def _check(name: str, value: Any) -> Scalar:
    spec = FIELD_SPECS[name]
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"parameter '{name}' = {value!r}: must be {_RULE_TEXT[spec.rule]} [{spec.unit}]"
        ) from None
    bad = ~np.isfinite(arr)
    if spec.rule == "positive":
        bad |= ~(arr > 0)
    elif spec.rule == "nonnegative":
        bad |= ~(arr >= 0)
    if np.any(bad):
        first = arr[bad].flat[0] if arr.ndim else float(arr)
        raise ParameterError(
            f"parameter '{name}' = {first!r}: must be {_RULE_TEXT[spec.rule]} [{spec.unit}]"
        )
    return float(arr) if arr.ndim == 0 else arr


@dataclass(frozen=True)
class RocketParameters:
    """All coefficients of the 4-D angular-motion ODE (docs/model.md, 'Parameters').

    Construct with keyword arguments; every field listed in :data:`FIELD_SPECS`
    is validated.  Derived quantities (reference area, spin coupling P, q = ρS/2)
    are properties so that they can never disagree with the fields.
    """

    speed: Scalar
    spin_rate: Scalar
    cd: Scalar
    cl_alpha: Scalar
    density: Scalar
    inertia_transverse: Scalar
    inertia_axial: Scalar
    cm_alpha: Scalar
    cm_q: Scalar
    cm_magnus: Scalar
    mass: Scalar
    length: Scalar
    diameter: Scalar
    damping_length: Scalar
    cm_alpha3: Scalar = 0.0
    cm_q3: Scalar = 0.0
    canard_spin_momentum: Scalar = 0.0
    canard_force: Scalar = 0.0
    canard_moment: Scalar = 0.0
    canard_roll: Scalar = 0.0
    wx2: Scalar = 0.0
    wy2: Scalar = 0.0
    wz2: Scalar = 0.0
    lift_wind: str = field(default="axial")

    def __post_init__(self) -> None:
        for name in FIELD_SPECS:
            object.__setattr__(self, name, _check(name, getattr(self, name)))
        if self.lift_wind not in LIFT_WIND_MODES:
            raise ParameterError(
                f"parameter 'lift_wind' = {self.lift_wind!r}: must be one of {LIFT_WIND_MODES}"
            )
        u = np.asarray(self.speed) - np.asarray(self.wx2)
        if np.any(u <= 0):
            raise ParameterError(
                f"parameter 'wx2' = {float(np.max(self.wx2))!r}: must be < speed "
                f"({float(np.min(self.speed))!r} m/s) so that the air-relative axial speed is positive"
            )

    # -- derived quantities -------------------------------------------------
    @property
    def area(self):
        """Reference area S = π d²/4 [m²]."""
        return math.pi * np.asarray(self.diameter) ** 2 / 4.0

    @property
    def dynamic_factor(self):
        """q = ρ S / 2 [kg/m]; multiply by a squared speed to get a force."""
        return np.asarray(self.density) * self.area / 2.0

    @property
    def spin_coupling(self):
        """Gyroscopic coupling P = (C_a ω_aξ + C_f ω_fξ)/A [rad/s]."""
        return (np.asarray(self.inertia_axial) * self.spin_rate
                + self.canard_spin_momentum) / np.asarray(self.inertia_transverse)

    @property
    def airspeed(self):
        """Air-relative speed v_r = sqrt((v − w_x2)² + w_y2² + w_z2²) [m/s]."""
        u = np.asarray(self.speed) - self.wx2
        return np.sqrt(u * u + np.asarray(self.wy2) ** 2 + np.asarray(self.wz2) ** 2)

    @property
    def shape(self) -> tuple[int, ...]:
        """Broadcast shape of all array-valued fields (``()`` for a single set)."""
        return np.broadcast_shapes(*(np.shape(getattr(self, n)) for n in FIELD_SPECS))

    def replace(self, **changes: Any) -> "RocketParameters":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)
