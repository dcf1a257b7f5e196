r"""The Brusselator as a :class:`~dualspin.model.base.Model`: a second model through the
same studies as the rocket, with bifurcations known in closed form.

.. math::  x' = a − (b + 1)x + x^2 y,\quad y' = bx − x^2 y

(Prigogine & Lefever 1968; dimensionless concentrations, time in the model's unit,
written ``s``).  The equilibrium ``(a, b/a)`` loses stability in a *supercritical* Hopf
bifurcation at ``b_H = 1 + a²``, with frequency ``ω = a`` and first Lyapunov
coefficient ``l1 = −(a² + 2)/(2a(2a² + 1))`` (the model's ``closed_forms``); stable
limit cycles surround it for ``b > b_H``.

Its configuration is the block ``models.brusselator`` (``parameters``,
``initial_state``, ``divergence_bound``; ``config/README.md``).  A trajectory counts as
divergent once ``max(|x|, |y|)`` exceeds the bound.  The equations are those of
:mod:`dualspin.model.classic`; this module adds the compiled Jacobian, divergence and
sections.  The compiled parameter vector is ``(a, b, divergence_bound)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .base import Model, Quantity
from .classic import brusselator_hopf_b, brusselator_jacobian, brusselator_rhs

__all__ = ["brusselator_model", "BrusselatorError"]

#: This model, as the configuration and the catalog name it (read from the source by
#: :mod:`dualspin.model.catalog`).
MODEL_DECLARATION = {
    "name": "brusselator",
    "builds": "brusselator_model",
    "order": 10,
    "title": "Brusselator, x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y (Hopf at b = 1 + a^2)",
    "states": {"x": "1", "y": "1"},
    "parameters": {"a": "1", "b": "1"},
    "sections": ["x", "y"],
    "divergence_unit": "1",
}

PARAMETERS = ("a", "b")
_BOUND = 2          # slot of the divergence bound in the compiled parameter vector


class BrusselatorError(ValueError):
    """A Brusselator parameter outside its range (a > 0, b finite)."""


def _parameters(values) -> dict:
    missing = [k for k in PARAMETERS if k not in values]
    extra = [k for k in values if k not in PARAMETERS]
    if missing or extra:
        raise BrusselatorError(f"Brusselator parameters {sorted(values)}: need exactly "
                               f"{list(PARAMETERS)}")
    out = {k: float(values[k]) for k in PARAMETERS}
    if not (math.isfinite(out["a"]) and out["a"] > 0):
        raise BrusselatorError(f"parameter 'a' = {out['a']!r}: must be a finite number > 0 [1]")
    if not math.isfinite(out["b"]):
        raise BrusselatorError(f"parameter 'b' = {out['b']!r}: must be a finite number [1]")
    return out


def _pack(p, bound) -> np.ndarray:
    return np.array([p["a"], p["b"], bound], dtype=float)


@njit
def brusselator_rhs_vector(x, p, out):
    """Compiled right-hand side; ``p = (a, b, bound)``."""
    out[0] = p[0] - (p[1] + 1.0) * x[0] + x[0] * x[0] * x[1]
    out[1] = p[1] * x[0] - x[0] * x[0] * x[1]


@njit
def brusselator_jacobian_vector(x, p, out):
    """Compiled Jacobian ``out[i, j] = ∂f_i/∂x_j``."""
    out[0, 0] = -(p[1] + 1.0) + 2.0 * x[0] * x[1]
    out[0, 1] = x[0] * x[0]
    out[1, 0] = p[1] - 2.0 * x[0] * x[1]
    out[1, 1] = -x[0] * x[0]


@njit
def brusselator_divergence_vector(x, p):
    """``max(|x|, |y|)`` less the bound: > 0 means divergent."""
    return max(abs(x[0]), abs(x[1])) - p[_BOUND]


@njit
def brusselator_x_rate(x, p):
    """dx/dt: crossed downwards at the maxima of x."""
    return p[0] - (p[1] + 1.0) * x[0] + x[0] * x[0] * x[1]


@njit
def brusselator_y_rate(x, p):
    """dy/dt: crossed downwards at the maxima of y."""
    return p[1] * x[0] - x[0] * x[0] * x[1]


def _hopf(p, name: str) -> float:
    """Closed-form Hopf value of parameter ``name`` at the others of ``p``."""
    if name == "b":
        return brusselator_hopf_b(p["a"])
    if name == "a":
        return math.sqrt(p["b"] - 1.0) if p["b"] > 1.0 else math.nan
    raise KeyError(f"no closed-form Hopf value of Brusselator parameter {name!r}")


def _hopf_frequency(p, name: str) -> float:
    """Closed-form frequency at the Hopf point: ω = a (the determinant a² of the Jacobian
    at (a, b_H/a), its trace being zero)."""
    _hopf(p, name)
    return p["a"] if name == "b" else math.sqrt(p["b"] - 1.0) if p["b"] > 1.0 else math.nan


def _first_lyapunov(p, name: str) -> float:
    """Closed-form first Lyapunov coefficient at the Hopf point (Kuznetsov's
    normalisation): l1 = −(a² + 2) / (2a(2a² + 1)) < 0, supercritical for every a > 0."""
    a = p["a"] if name == "b" else _hopf(p, name)
    return -(a * a + 2.0) / (2.0 * a * (2.0 * a * a + 1.0))


def brusselator_model() -> Model:
    """The Brusselator (module notes)."""
    return Model(
        name="brusselator", title=MODEL_DECLARATION["title"],
        states=(Quantity("x", "1", "concentration x", "x"),
                Quantity("y", "1", "concentration y", "y")),
        parameters={"a": Quantity("a", "1", "feed concentration a", "a"),
                    "b": Quantity("b", "1", "control concentration b", "b")},
        make_parameters=_parameters,
        with_parameter=lambda p, name, value: {**p, name: float(value)},
        rhs=brusselator_rhs, jacobian=brusselator_jacobian,
        divergence=lambda x, bound: float(np.max(np.abs(x))) - bound,
        rhs_compiled=brusselator_rhs_vector, jacobian_compiled=brusselator_jacobian_vector,
        divergence_compiled=brusselator_divergence_vector, pack=_pack,
        vector_names=PARAMETERS + ("divergence_bound",),
        sections={"x": brusselator_x_rate, "y": brusselator_y_rate},
        divergence_lipschitz=(1.0, 1.0),
        equilibrium_guess=lambda p: np.array([p["a"], p["b"] / p["a"]]),
        closed_forms={"hopf": _hopf, "hopf_frequency": _hopf_frequency,
                      "first_lyapunov": _first_lyapunov})
