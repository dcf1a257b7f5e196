"""Layer 1: the dual-spin angular-motion model (pure mathematics, no I/O)."""

from .equations import (STATE_NAMES, STATE_UNITS, air_relative_angle_of_attack, jacobian, rhs,
                        total_angle_of_attack)
from .parameters import (FIELD_SPECS, LIFT_WIND_MODES, PAPER_SYMBOLS, ParameterError,
                         RocketParameters)

__all__ = ["RocketParameters", "ParameterError", "FIELD_SPECS", "PAPER_SYMBOLS", "LIFT_WIND_MODES",
           "rhs", "jacobian", "total_angle_of_attack", "air_relative_angle_of_attack", "STATE_NAMES",
           "STATE_UNITS"]
