r"""The variational equations of a compiled system, as a compiled system of their own.

For ``x' = f(x, p)`` with ``n`` states and ``m`` parameters, the extended state

.. math::  z = (x,\ \operatorname{vec}Φ,\ y) \in \mathbb{R}^{n + n^2 + n}

(``Φ`` row-major, ``z[n + i n + j] = Φ_{ij}``) obeys

.. math::  x' = f(x, p), \qquad Φ' = J(x, p)\,Φ, \qquad
           y' = J(x, p)\,y + \frac{f(x, p_+) − f(x, p_-)}{2h},

with ``J_{ij} = ∂f_i/∂x_j``.  From ``Φ(0) = I`` and ``y(0) = 0``, ``Φ(t) = ∂φ_t/∂x_0``
(the monodromy matrix at ``t = T`` of a periodic orbit) and ``y(t) = ∂φ_t/∂μ`` for the
parameter ``μ`` that ``p_± = p(μ ± h)`` differ in: the central difference is
``O(h²)`` accurate in ``∂f/∂μ``.

The parameter vector of the extended system is ``P = (p, p_+, p_-, h)``, ``3m + 1``
numbers.  With ``h = 0`` the parametric part is off: ``f`` is not evaluated at ``p_±``
(pass any finite vectors, e.g. ``p`` itself) and ``y' = J y`` keeps ``y = 0``.  One
extended system thus serves the monodromy, the parametric derivative and plain
sampling of the orbit, and the integration driver is compiled once for all of them
(each driver costs seconds to compile).

How the system enters the machine code
--------------------------------------
As :func:`dualspin.engine._dop853.build_driver` builds its driver:
:func:`_variational_rhs_template` calls the module globals ``_RHS``, ``_JAC`` and ``_N``
(placeholders here); :func:`variational_system` copies it into a fresh namespace in
which they are the system's ``@njit`` right-hand side and Jacobian and its dimension,
and compiles the copy (plain ``@njit``, no cache of its own).  The copy has no closure
and is tied to this file, so the driver built on it keeps an on-disk cache key
(:func:`dualspin.engine._dop853.driver_key`) that covers this module and the modules
of the system's kernels.
"""

from __future__ import annotations

import threading
import types

import numpy as np
from numba import njit
from numba.core.dispatcher import Dispatcher

from .batch import CompiledSystem

__all__ = ["variational_system", "variational_parameters", "variational_start",
           "variational_dimension", "DIFFERENCE_STEP"]

#: Name of the last entry of the extended parameter vector: the step ``h`` of ``μ``.
DIFFERENCE_STEP = "difference_step"

# Placeholders: rebound to the system's kernels in each compiled copy of the template.
_RHS = None
_JAC = None
_N = 0


def _variational_rhs_template(z, P, out):
    """``dz/dt`` of ``z = (x, vec Φ, y)`` into ``out``; ``P = (p, p₊, p₋, h)``."""
    n = _N
    m = (P.size - 1) // 3
    x = z[:n]
    p = P[:m]
    J = np.empty((n, n))
    _RHS(x, p, out[:n])
    _JAC(x, p, J)
    for i in range(n):                      # Φ' = J Φ, row-major
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += J[i, k] * z[n + k * n + j]
            out[n + i * n + j] = acc
    base = n + n * n
    for i in range(n):                      # y' = J y (+ ∂f/∂μ below)
        acc = 0.0
        for k in range(n):
            acc += J[i, k] * z[base + k]
        out[base + i] = acc
    h = P[3 * m]
    if h != 0.0:
        f_plus = np.empty(n)
        f_minus = np.empty(n)
        _RHS(x, P[m:2 * m], f_plus)
        _RHS(x, P[2 * m:3 * m], f_minus)
        for i in range(n):
            out[base + i] += (f_plus[i] - f_minus[i]) / (2.0 * h)


_BUILT: dict[tuple, CompiledSystem] = {}
_LOCK = threading.Lock()


def variational_system(system: CompiledSystem, jacobian) -> CompiledSystem:
    """The extended system ``z = (x, vec Φ, y)`` of ``system`` (see the module docstring).

    ``jacobian`` is an ``@njit`` function ``jac(x, p, out) -> None`` writing
    ``out[i, j] = ∂f_i/∂x_j`` into ``out`` (n, n), plain ``@njit`` like the right-hand
    side.  The result has ``n + n² + n`` states and ``3m + 1`` parameters, no divergence
    bound, and is built once per ``(rhs, jacobian)`` and process, so that its driver is
    compiled (or loaded from the cache) once.
    """
    if not isinstance(system, CompiledSystem):
        raise ValueError(f"system must be a CompiledSystem, got {type(system).__name__}")
    if not isinstance(jacobian, Dispatcher):
        raise ValueError(f"jacobian must be a numba @njit function jac(x, p, out) -> None, got "
                         f"{jacobian!r}")
    if system.time_dependent:
        raise ValueError("variational_system: the system's right-hand side depends on time; "
                         "periodic orbits and their monodromy need an autonomous system")
    key = (system.rhs, jacobian, system.state_names, system.parameter_names)
    with _LOCK:
        if key not in _BUILT:
            _BUILT[key] = _build(system, jacobian)
        return _BUILT[key]


def _build(system: CompiledSystem, jacobian) -> CompiledSystem:
    n = system.dimension
    namespace = dict(globals())
    namespace.update(_RHS=system.rhs, _JAC=jacobian, _N=n)
    name = f"variational_{getattr(system.rhs, '__name__', 'rhs')}"
    fn = types.FunctionType(_variational_rhs_template.__code__, namespace, name)
    fn.__qualname__ = name
    fn.__doc__ = _variational_rhs_template.__doc__
    x = system.state_names
    states = (x + tuple(f"d{a}/d{b}0" for a in x for b in x)
              + tuple(f"d{a}/dmu" for a in x))
    params = system.parameter_names
    parameters = (params + tuple(f"{q}+" for q in params) + tuple(f"{q}-" for q in params)
                  + (DIFFERENCE_STEP,))
    return CompiledSystem(rhs=njit(fn), state_names=states, parameter_names=parameters)


def variational_dimension(n: int) -> int:
    """States of the extended system of an ``n``-state system: ``n + n² + n``."""
    return n + n * n + n


def variational_start(x0) -> np.ndarray:
    """``z(0) = (x0, vec I, 0)``."""
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    return np.concatenate([x0, np.eye(n).ravel(), np.zeros(n)])


def variational_parameters(p, p_plus=None, p_minus=None, step: float = 0.0) -> np.ndarray:
    """``P = (p, p₊, p₋, h)``; without ``p_±`` (and ``h = 0``) the parametric part is off."""
    p = np.asarray(p, dtype=float)
    if p_plus is None or p_minus is None:
        if step != 0.0:
            raise ValueError(f"step = {step!r}: a difference step needs p_plus and p_minus")
        p_plus = p_minus = p
    return np.concatenate([p, np.asarray(p_plus, float), np.asarray(p_minus, float),
                           [float(step)]])
