"""Equilibria by Newton's method and their natural-parameter continuation.

Newton: ``x_{k+1} = x_k − J(x_k)^{-1} f(x_k)`` until ``‖Δx‖∞ < xtol`` and
``‖f‖∞ < ftol``.  Continuation: the branch ``x*(μ)`` is followed in steps of the
parameter ``μ``, each predicted by secant extrapolation of the last two points and
corrected by Newton; a step whose corrector fails is halved (down to ``min_step``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .system import System

__all__ = ["NewtonError", "ContinuationError", "newton_equilibrium", "continue_equilibrium",
           "EquilibriumBranch"]


class NewtonError(RuntimeError):
    """Newton's method did not converge to an equilibrium."""


class ContinuationError(RuntimeError):
    """The equilibrium branch could not be followed across a parameter value."""


def newton_equilibrium(system: System, p: Any, x0, *, xtol: float = 1e-12, ftol: float = 1e-9,
                       max_iter: int = 50) -> tuple[np.ndarray, int]:
    """Solve ``f(x, p) = 0`` from the guess ``x0``.

    Returns the equilibrium and the number of iterations used.  Raises
    :class:`NewtonError` when the iteration stalls, produces a non-finite state or
    hits a singular Jacobian.
    """
    x = np.array(x0, dtype=float)
    for it in range(1, max_iter + 1):
        f = system.rhs(x, p)
        try:
            dx = np.linalg.solve(system.jacobian(x, p), -f)
        except np.linalg.LinAlgError as exc:
            raise NewtonError(f"singular Jacobian at x = {x.tolist()}") from exc
        x = x + dx
        if not np.all(np.isfinite(x)):
            raise NewtonError(f"Newton iterate became non-finite after {it} steps")
        if np.max(np.abs(dx)) < xtol and np.max(np.abs(system.rhs(x, p))) < ftol:
            return x, it
    raise NewtonError(f"Newton did not converge in {max_iter} iterations (last ‖f‖∞ = "
                      f"{np.max(np.abs(system.rhs(x, p))):.3e})")


@dataclass(frozen=True)
class EquilibriumBranch:
    """Points of an equilibrium branch: ``parameter[k]`` and ``state[k, :]``."""

    name: str
    parameter: np.ndarray
    state: np.ndarray
    iterations: np.ndarray


def continue_equilibrium(system: System, p: Any, name: str, values, x0, *,
                         min_step: float | None = None, **newton_kw) -> EquilibriumBranch:
    """Follow the equilibrium through the parameter values ``values`` (monotone).

    ``x0`` is a guess for the equilibrium at ``values[0]``.  Intermediate points
    inserted by step halving are used for prediction only; the branch is returned
    at exactly ``values``.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or values.size < 1:
        raise ValueError(f"values must be a non-empty 1-D array, got shape {values.shape}")
    steps = np.diff(values)
    if values.size > 1 and not (np.all(steps > 0) or np.all(steps < 0)):
        raise ValueError("values must be strictly monotone for continuation")
    if min_step is None:
        min_step = 1e-6 * max(np.max(np.abs(steps)) if steps.size else 1.0, 1e-12)
    x, it = newton_equilibrium(system, system.with_parameter(p, name, values[0]), x0, **newton_kw)
    hist_mu, hist_x = [values[0]], [x]
    out_x, out_it = [x], [it]
    for target in values[1:]:
        mu = hist_mu[-1]
        h = target - mu
        while True:
            trial = mu + h
            if len(hist_mu) >= 2:
                slope = (hist_x[-1] - hist_x[-2]) / (hist_mu[-1] - hist_mu[-2])
                guess = hist_x[-1] + slope * (trial - hist_mu[-1])
            else:
                guess = hist_x[-1]
            try:
                x, it = newton_equilibrium(system, system.with_parameter(p, name, trial), guess,
                                           **newton_kw)
            except NewtonError as exc:
                if abs(h) / 2 < min_step:
                    raise ContinuationError(
                        f"equilibrium branch lost at {name} = {trial:.6g}: {exc}") from exc
                h /= 2
                continue
            hist_mu.append(trial)
            hist_x.append(x)
            if trial == target:
                break
            mu, h = trial, target - trial
        out_x.append(x)
        out_it.append(it)
    return EquilibriumBranch(name, values, np.array(out_x), np.array(out_it))
