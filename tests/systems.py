"""Test systems shared by the engine tests: NumPy forms for :class:`dualspin.engine.System`."""

from __future__ import annotations

import numpy as np

from dualspin.engine import System
from dualspin.model.classic import (brusselator_jacobian, brusselator_rhs, lorenz_jacobian,
                                    lorenz_rhs)


def replace_parameter(p, name, value):
    return {**p, name: value}


LORENZ = System(lorenz_rhs, lorenz_jacobian, replace_parameter, ("x", "y", "z"))
BRUSSELATOR = System(brusselator_rhs, brusselator_jacobian, replace_parameter, ("x", "y"))


# Bautin-type normal form r' = μr + r³ − r⁵, θ' = 1, in Cartesian coordinates.  Cycles
# r² = s± = (1 ± sqrt(1 + 4μ))/2 (s− for −1/4 < μ < 0, s+ for μ > −1/4), all of period 2π;
# subcritical Hopf at μ = 0 (l1 = 2 with ⟨q, q⟩ = 1); fold of cycles at μ = −1/4,
# r² = 1/2.  The non-trivial multiplier of the cycle r² = s is exp(2π·2s(1 − 2s)).
def _bautin_rhs(x, p):
    x = np.asarray(x, dtype=float)
    X, Y = x[..., 0], x[..., 1]
    s = X * X + Y * Y
    g = p["mu"] + s - s * s
    return np.stack([g * X - Y, g * Y + X], axis=-1)


def _bautin_jac(x, p):
    X, Y = x
    s = X * X + Y * Y
    g = p["mu"] + s - s * s
    k = 2.0 * (1.0 - 2.0 * s)  # ∂g/∂x = k X, ∂g/∂y = k Y
    return np.array([[g + k * X * X, -1.0 + k * X * Y], [1.0 + k * X * Y, g + k * Y * Y]])


BAUTIN = System(_bautin_rhs, _bautin_jac, replace_parameter, ("x", "y"))
