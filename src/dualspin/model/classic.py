r"""Classical systems with known bifurcations, used to test that the engine is generic.

Each system comes twice: as NumPy callables for :class:`~dualspin.engine.System`
(``rhs(x, p)``, ``jacobian(x, p)`` with ``p`` a dict of named parameters) and as
compiled kernels for batched integration (``rhs(x, p, out)`` with ``p`` a float64
vector ordered as ``PARAMETERS``).  The kernels are plain ``@njit``, without a cache
of their own: the integration driver they are compiled into is cached under a key of
their source (see :mod:`dualspin.engine._dop853`).

Lorenz (1963), parameters σ, r, b:

.. math::  x' = σ(y − x),\quad y' = x(r − z) − y,\quad z' = xy − bz

The non-trivial equilibria ``C± = (±\sqrt{b(r−1)}, ±\sqrt{b(r−1)}, r − 1)`` lose
stability in a *subcritical* Hopf bifurcation at ``r_H = σ(σ + b + 3)/(σ − b − 1)``
(24.7368… for σ = 10, b = 8/3).

Brusselator, parameters a, b:

.. math::  x' = a − (b + 1)x + x^2 y,\quad y' = bx − x^2 y

The equilibrium ``(a, b/a)`` loses stability in a *supercritical* Hopf bifurcation
at ``b_H = 1 + a²`` with frequency ``ω = a``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["LORENZ_PARAMETERS", "BRUSSELATOR_PARAMETERS", "lorenz_rhs", "lorenz_jacobian",
           "brusselator_rhs", "brusselator_jacobian", "lorenz_rhs_compiled",
           "brusselator_rhs_compiled", "lorenz_hopf_r", "brusselator_hopf_b"]

LORENZ_PARAMETERS = ("sigma", "r", "b")
BRUSSELATOR_PARAMETERS = ("a", "b")


def lorenz_hopf_r(sigma: float = 10.0, b: float = 8.0 / 3.0) -> float:
    """Closed-form Hopf value ``r_H = σ(σ + b + 3)/(σ − b − 1)`` of the Lorenz system."""
    return sigma * (sigma + b + 3.0) / (sigma - b - 1.0)


def brusselator_hopf_b(a: float) -> float:
    """Closed-form Hopf value ``b_H = 1 + a²`` of the Brusselator."""
    return 1.0 + a * a


def lorenz_rhs(x, p) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    X, Y, Z = np.moveaxis(x, -1, 0)
    s, r, b = p["sigma"], p["r"], p["b"]
    return np.stack([s * (Y - X), X * (r - Z) - Y, X * Y - b * Z], axis=-1)


def lorenz_jacobian(x, p) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    X, Y, Z = np.moveaxis(x, -1, 0)
    s, r, b = p["sigma"], p["r"], p["b"]
    J = np.zeros(x.shape + (3,))
    J[..., 0, 0], J[..., 0, 1] = -s, s
    J[..., 1, 0], J[..., 1, 1], J[..., 1, 2] = r - Z, -1.0, -X
    J[..., 2, 0], J[..., 2, 1], J[..., 2, 2] = Y, X, -b
    return J


def brusselator_rhs(x, p) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    X, Y = np.moveaxis(x, -1, 0)
    a, b = p["a"], p["b"]
    return np.stack([a - (b + 1.0) * X + X * X * Y, b * X - X * X * Y], axis=-1)


def brusselator_jacobian(x, p) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    X, Y = np.moveaxis(x, -1, 0)
    b = p["b"]
    J = np.zeros(x.shape + (2,))
    J[..., 0, 0], J[..., 0, 1] = -(b + 1.0) + 2.0 * X * Y, X * X
    J[..., 1, 0], J[..., 1, 1] = b - 2.0 * X * Y, -X * X
    return J


@njit
def lorenz_rhs_compiled(x, p, out):
    """Compiled Lorenz right-hand side; ``p = (σ, r, b)``."""
    out[0] = p[0] * (x[1] - x[0])
    out[1] = x[0] * (p[1] - x[2]) - x[1]
    out[2] = x[0] * x[1] - p[2] * x[2]


@njit
def brusselator_rhs_compiled(x, p, out):
    """Compiled Brusselator right-hand side; ``p = (a, b)``."""
    out[0] = p[0] - (p[1] + 1.0) * x[0] + x[0] * x[0] * x[1]
    out[1] = p[1] * x[0] - x[0] * x[0] * x[1]
