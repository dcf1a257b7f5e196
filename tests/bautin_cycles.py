"""The branch of cycles of the Bautin normal form :data:`systems.BAUTIN` in closed form.

r' = μr + r³ − r⁵, θ' = 1: the cycle r² = s has period 2π and lies at μ = s² − s, so the
branch is u(s) = (√s, 0, 2π, s² − s) (the point on the positive x-axis, where the flow
is (0, √s): the phase condition keeps y0 = 0), with tangent
du/ds = (1/(2√s), 0, 0, 2s − 1); its fold is at s = 1/2, μ = −1/4.  In the scaled
variables of a continuation v = u / SCALE.
"""

from __future__ import annotations

import math

import numpy as np

from dualspin.engine.cycle_arclength import CycleProblem
from systems import BAUTIN

#: (s_x, s_x, T_H, s_μ) of the continuation.
SCALE = np.array([1.0, 1.0, 2 * math.pi, 1.0])


def bautin_problem(max_newton: int = 8) -> CycleProblem:
    """The cycles of BAUTIN in μ, central difference 1e-6, corrector tolerance 1e-9."""
    return CycleProblem(BAUTIN, {"mu": 0.0}, "mu", SCALE, 1e-6, 1e-9, max_newton)


def bautin_cycle(s: float) -> np.ndarray:
    """The scaled v of the cycle r² = s."""
    return np.array([math.sqrt(s), 0.0, 2 * math.pi, s * s - s]) / SCALE


def bautin_tangent(s: float) -> np.ndarray:
    """The unit tangent in v of the branch at r² = s, towards larger s."""
    t = np.array([1.0 / (2.0 * math.sqrt(s)), 0.0, 0.0, 2.0 * s - 1.0]) / SCALE
    return t / np.linalg.norm(t)
