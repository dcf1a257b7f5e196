r"""The dual-spin rocket's angular motion as a :class:`~dualspin.model.base.Model`:
4 states ``(δ1, δ2, ωη, ωζ)``, the model of every case that names no other.

The equations are :mod:`dualspin.model.equations` (NumPy) and
:mod:`dualspin.model.compiled` (Numba); the parameters are the fields of
:class:`~dualspin.model.RocketParameters` (:data:`~dualspin.model.FIELD_SPECS`).  Its
configuration is the top-level ``rocket``, ``options``, ``feature_points``,
``initial_state`` and ``divergence_bound`` blocks (``config/README.md``).

The motion diverges once the total angle of attack δ = arccos(cos δ1 cos δ2) exceeds
the bound; δ changes by at most the distance the angles (δ1, δ2) move (δ is the angle
between (1, 0, 0) and u = (cos δ1 cos δ2, sin δ1 cos δ2, sin δ2), and u moves by
√(cos²δ2 dδ1² + dδ2²) ≤ |d(δ1, δ2)|), hence the Lipschitz weights (1, 1, 0, 0).  The
cycles of a Hopf branch are followed while the amplitudes of δ1 and δ2 stay within the
bound.
"""

from __future__ import annotations

from .base import Model, Quantity
from .gusts import rocket_gust_rhs_compiled
from .compiled import (PARAMETER_NAMES, parameter_vector, rocket_delta1_rate_compiled,
                       rocket_delta2_rate_compiled, rocket_divergence_compiled,
                       rocket_jacobian_compiled, rocket_rhs_compiled)
from .equations import (STATE_NAMES, STATE_UNITS, air_relative_angle_of_attack, jacobian, rhs,
                        total_angle_of_attack)
from .parameters import FIELD_SPECS, PAPER_SYMBOLS, RocketParameters

__all__ = ["rocket4_model"]

#: This model, as the configuration and the catalog name it (read from the source by
#: :mod:`dualspin.model.catalog`; the units are those of FIELD_SPECS and STATE_UNITS,
#: which a test holds them to).
MODEL_DECLARATION = {
    "name": "rocket4",
    "builds": "rocket4_model",
    "order": 1,
    "title": "dual-spin rocket, angular motion in wind: states (delta1, delta2, omega_eta, "
             "omega_zeta)",
    "states": {"delta1": "rad", "delta2": "rad", "omega_eta": "rad s-1", "omega_zeta": "rad s-1"},
    "parameters": {
        "speed": "m s-1", "spin_rate": "rad s-1", "cd": "1", "cl_alpha": "rad-1",
        "density": "kg m-3", "inertia_transverse": "kg m2", "inertia_axial": "kg m2",
        "cm_alpha": "rad-1", "cm_q": "1", "cm_magnus": "1", "cm_alpha3": "rad-3",
        "cm_q3": "rad-2", "mass": "kg", "length": "m", "diameter": "m",
        "damping_length": "m", "canard_spin_momentum": "kg m2 s-1", "canard_force": "1",
        "canard_moment": "1", "canard_roll": "rad", "wx2": "m s-1", "wy2": "m s-1",
        "wz2": "m s-1"},
    "sections": ["delta1", "delta2"],
    "divergence_unit": "rad",
}

_STATE_TEXT = {
    "delta1": ("angle of attack delta1", "δ1"), "delta2": ("angle of attack delta2", "δ2"),
    "omega_eta": ("transverse rate omega_eta", "ωη"),
    "omega_zeta": ("transverse rate omega_zeta", "ωζ"),
}


#: Plain-text names of the notes, where they are not the field's name.
_PARAMETER_TEXT = {"density": "rho"}


def _with_parameter(p: RocketParameters, name: str, value: float) -> RocketParameters:
    return p.replace(**{name: value})


def _divergence(x, bound: float) -> float:
    return float(total_angle_of_attack(x[0], x[1])) - bound


_CANARDS = tuple(PARAMETER_NAMES.index(name) for name in ("canard_force", "canard_moment"))
_AXIAL = PARAMETER_NAMES.index("lift_wind_axial")


def _odd_parameters(v) -> tuple[str, ...] | None:
    """The parameters that reverse with the state at the packed vector ``v`` (module
    notes): the transverse wind, or None where the canards or the lift-wind variant
    break the symmetry."""
    if v[_AXIAL] == 0.0 or any(v[k] != 0.0 for k in _CANARDS):
        return None
    return ("wy2", "wz2")


def _calm(p: RocketParameters) -> RocketParameters:
    return p.replace(wx2=0.0, wy2=0.0, wz2=0.0)


def rocket4_model() -> Model:
    """The rocket's 4-state angular-motion ODE (module notes)."""
    states = tuple(Quantity(name, unit, *_STATE_TEXT[name])
                   for name, unit in zip(STATE_NAMES, STATE_UNITS))
    parameters = {name: Quantity(name, spec.unit, spec.long_name, PAPER_SYMBOLS.get(name, ""),
                                 _PARAMETER_TEXT.get(name, ""))
                  for name, spec in FIELD_SPECS.items()}
    return Model(
        name="rocket4", title=MODEL_DECLARATION["title"], states=states, parameters=parameters,
        make_parameters=lambda values: RocketParameters(**values),
        with_parameter=_with_parameter, rhs=rhs, jacobian=jacobian, divergence=_divergence,
        rhs_compiled=rocket_rhs_compiled, jacobian_compiled=rocket_jacobian_compiled,
        divergence_compiled=rocket_divergence_compiled, pack=parameter_vector,
        vector_names=PARAMETER_NAMES,
        sections={"delta1": rocket_delta1_rate_compiled, "delta2": rocket_delta2_rate_compiled},
        divergence_lipschitz=(1.0, 1.0, 0.0, 0.0),
        observables={
            "total_aoa": (lambda x, p: total_angle_of_attack(x[..., 0], x[..., 1]),
                          "total angle of attack delta", "rad"),
            "air_relative_aoa": (air_relative_angle_of_attack,
                                 "angle between the axis and the air-relative velocity", "rad"),
        },
        bounded_states=("delta1", "delta2"), baseline=_calm, odd_parameters=_odd_parameters,
        forced_rhs_compiled=rocket_gust_rhs_compiled)
