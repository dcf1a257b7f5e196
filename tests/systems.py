"""Test systems shared by the engine tests: NumPy forms for :class:`dualspin.engine.System`."""

from __future__ import annotations

import math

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


def linear_change(system: System, T) -> System:
    """``system`` in the coordinates ``x = T v`` (``T`` invertible): ``ẋ = T f(T⁻¹x)``.

    Equilibria map to ``T v*`` and the Jacobian to ``T J T⁻¹`` (same eigenvalues); an
    eigenvector ``q_v`` becomes ``T q_v``.  The first Lyapunov coefficient is computed
    with ``⟨q, q⟩ = 1`` and ``⟨p, q⟩ = 1`` and scales as ``|q|²`` (Kuznetsov's formula is
    cubic in ``q`` and linear in ``p̄``), so with ``q_v`` of unit length in ``v``:
    ``l1_x = l1_v / ‖T q_v‖²``.
    """
    T = np.asarray(T, dtype=float)
    Tinv = np.linalg.inv(T)

    def rhs(x, p):
        return system.rhs(np.asarray(x, float) @ Tinv.T, p) @ T.T

    def jac(x, p):
        return T @ system.jacobian(Tinv @ np.asarray(x, float), p) @ Tinv

    names = tuple(f"x{i + 1}" for i in range(T.shape[0]))
    return System(rhs, jac, system.with_parameter, names)


# A Hopf point with a stable mode slaved to it, the nonlinearity not polynomial:
#     ż = (μ + iω) z + [c3 r² + c5 (e^{r²} − 1 − r²) + α u] z,   u̇ = −κ u + β r²,
# z = v1 + i v2, r² = |z|², state v = (v1, v2, u).  At μ = 0 the centre manifold is
# u = (β/κ) r² + O(r⁴), on which ż = iω z + (c3 + αβ/κ) z|z|² + O(|z|⁵); with
# q = (1, −i, 0)/√2 (⟨q, q⟩ = 1) and ⟨p, q⟩ = 1 this gives z = √2 w on the centre
# manifold and l1 = 2(c3 + αβ/κ)/ω (c5 enters at fifth order only).  The term α u z
# makes B and the A⁻¹ term of Kuznetsov's formula non-zero; c5 makes the finite
# differences of the Jacobian inexact.
def _slaved_rhs(x, p):
    x = np.asarray(x, dtype=float)
    v1, v2, u = x[..., 0], x[..., 1], x[..., 2]
    r2 = v1 * v1 + v2 * v2
    g = p["mu"] + p["c3"] * r2 + p["c5"] * np.expm1(r2) - p["c5"] * r2 + p["alpha"] * u
    w = p["omega"]
    return np.stack([g * v1 - w * v2, g * v2 + w * v1, -p["kappa"] * u + p["beta"] * r2],
                    axis=-1)


def _slaved_jac(x, p):
    v1, v2, u = np.asarray(x, dtype=float)
    r2 = v1 * v1 + v2 * v2
    g = p["mu"] + p["c3"] * r2 + p["c5"] * (math.expm1(r2) - r2) + p["alpha"] * u
    k = 2.0 * (p["c3"] + p["c5"] * math.expm1(r2))  # ∂g/∂v_i = k v_i
    w, a, b = p["omega"], p["alpha"], p["beta"]
    return np.array([[g + k * v1 * v1, -w + k * v1 * v2, a * v1],
                     [w + k * v1 * v2, g + k * v2 * v2, a * v2],
                     [2.0 * b * v1, 2.0 * b * v2, -p["kappa"]]])


SLAVED = System(_slaved_rhs, _slaved_jac, replace_parameter, ("v1", "v2", "u"))
SLAVED_PARAMETERS = {"mu": 0.0, "omega": 1.3, "c3": -0.4, "c5": 0.7, "alpha": 0.9,
                     "beta": 1.1, "kappa": 2.0}


def slaved_l1(p) -> float:
    """Closed-form l1 of :data:`SLAVED` at μ = 0 (``⟨q, q⟩ = 1``, ``⟨p, q⟩ = 1``)."""
    return 2.0 * (p["c3"] + p["alpha"] * p["beta"] / p["kappa"]) / p["omega"]


# A non-normal linear part: v1' = μ v1 + v2, v2' = −ω² v1 + μ v2 + c v1² v2.  In
# (v1, w = v2/ω) the linear part is a rotation and the cubic term c v1² w, which gives
# l1 = c/(4ω) for the unit eigenvector (1, i)/√2 there (the planar formula
# (f_xxx + f_xyy + g_xxy + g_yyy)/(8ω)); mapped back by diag(1, ω), ‖T q‖² = (1 + ω²)/2,
# so l1 = c / (2ω(1 + ω²)) with ⟨q, q⟩ = 1 and ⟨p, q⟩ = 1 in (v1, v2).  As ω → 0 the
# linear part tends to a Jordan block: a Bogdanov–Takens point.
def _shear_rhs(x, p):
    x = np.asarray(x, dtype=float)
    v1, v2 = x[..., 0], x[..., 1]
    mu, w = p["mu"], p["omega"]
    return np.stack([mu * v1 + v2, -w * w * v1 + mu * v2 + p["c"] * v1 * v1 * v2], axis=-1)


def _shear_jac(x, p):
    v1, v2 = np.asarray(x, dtype=float)
    mu, w, c = p["mu"], p["omega"], p["c"]
    return np.array([[mu, 1.0], [-w * w + 2.0 * c * v1 * v2, mu + c * v1 * v1]])


SHEAR = System(_shear_rhs, _shear_jac, replace_parameter, ("v1", "v2"))


def shear_l1(p) -> float:
    """Closed-form l1 of :data:`SHEAR` at μ = 0 (``⟨q, q⟩ = 1``, ``⟨p, q⟩ = 1``)."""
    w = p["omega"]
    return p["c"] / (2.0 * w * (1.0 + w * w))


def rotation(angle: float) -> np.ndarray:
    """The plane rotation by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])
