"""Equilibria by Newton's method and their natural-parameter continuation.

Newton: ``x_{k+1} = x_k − J(x_k)^{-1} f(x_k)`` until ``‖Δx‖∞ < xtol`` and
``‖f‖∞ < ftol``.  Continuation: the branch ``x*(μ)`` is followed in steps of the
parameter ``μ``, each predicted by secant extrapolation of the last two points and
corrected by Newton; a step whose corrector fails is halved (down to ``min_step``).

The branch is solved at exactly the values asked for: a full step lands on its grid
value itself, not on ``μ + (μ_target − μ)``, which differs from it by an ulp when the
subtraction rounds, and would cost a spurious ulp-sized step whose secant amplifies the
rounding of the states.  For the same reason the secant is taken over the last two
points only if they are at least ``1e-6`` of the step to be predicted apart, else over
the latest earlier point that is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .checks import (finite_grid, finite_state, positive_number, require_finite_parameters,
                     whole_number)
from .system import System

__all__ = ["NewtonError", "ContinuationError", "newton_equilibrium", "continue_equilibrium",
           "EquilibriumBranch"]

#: Shortest spacing of two branch points, relative to the step to be predicted, over
#: which a secant is taken.
SECANT_MIN_SPACING = 1e-6


class NewtonError(RuntimeError):
    """Newton's method did not converge to an equilibrium."""


class ContinuationError(RuntimeError):
    """The equilibrium branch could not be followed across a parameter value."""


def newton_equilibrium(system: System, p: Any, x0, *, xtol: float = 1e-12, ftol: float = 1e-9,
                       max_iter: int = 50) -> tuple[np.ndarray, int]:
    """Solve ``f(x, p) = 0`` from the guess ``x0``.

    Returns the equilibrium and the number of iterations used.  Raises
    :class:`ValueError` for a guess that is not ``n`` finite numbers, a non-finite
    parameter of ``p`` or a tolerance that is not a finite number > 0, and
    :class:`NewtonError` when the iteration stalls, produces a non-finite state or
    hits a singular Jacobian.
    """
    x = finite_state(system, x0, "x0")
    positive_number(xtol, "xtol")
    positive_number(ftol, "ftol")
    max_iter = whole_number(max_iter, "max_iter", 1)
    require_finite_parameters(p)
    with np.errstate(all="ignore"):
        f = np.asarray(system.rhs(x, p), dtype=float)
    if not np.all(np.isfinite(f)):
        raise NewtonError(f"f(x0) = {f.tolist()} is not finite at the guess x0 = {x.tolist()}")
    for it in range(1, max_iter + 1):
        try:
            dx = np.linalg.solve(system.jacobian(x, p), -f)
        except np.linalg.LinAlgError as exc:
            raise NewtonError(f"singular Jacobian at x = {x.tolist()}") from exc
        x = x + dx
        if not np.all(np.isfinite(x)):
            raise NewtonError(f"Newton iterate became non-finite after {it} steps")
        with np.errstate(all="ignore"):
            f = np.asarray(system.rhs(x, p), dtype=float)
        if not np.all(np.isfinite(f)):
            raise NewtonError(f"f became non-finite at the Newton iterate x = {x.tolist()} "
                              f"after {it} steps")
        if np.max(np.abs(dx)) < xtol and np.max(np.abs(f)) < ftol:
            return x, it
    raise NewtonError(f"Newton did not converge in {max_iter} iterations (last ‖f‖∞ = "
                      f"{np.max(np.abs(f)):.3e})")


@dataclass(frozen=True)
class EquilibriumBranch:
    """Points of an equilibrium branch: ``parameter[k]`` and ``state[k, :]``."""

    name: str
    parameter: np.ndarray
    state: np.ndarray
    iterations: np.ndarray


def continue_equilibrium(system: System, p: Any, name: str, values, x0, *,
                         min_step: float | None = None, **newton_kw) -> EquilibriumBranch:
    """Follow the equilibrium through the parameter values ``values`` (strictly monotone).

    ``x0`` is a guess for the equilibrium at ``values[0]``.  Intermediate points
    inserted by step halving are used for prediction only; the branch is returned
    at exactly ``values``, and the last corrector of each step is solved at exactly
    that value.  ``min_step`` (default ``1e-6`` of the largest step) is the shortest
    step halving may reach.  A value that is not finite, or a grid that is not
    strictly monotone, is refused with a :class:`ValueError` naming its index.
    """
    values = finite_grid(values, "values")
    steps = np.diff(values)
    if min_step is None:
        min_step = 1e-6 * max(np.max(np.abs(steps)) if steps.size else 1.0, 1e-12)
    else:
        min_step = positive_number(min_step, "min_step")
    require_finite_parameters(p)
    x, it = newton_equilibrium(system, system.with_parameter(p, name, float(values[0])), x0,
                               **newton_kw)
    hist_mu, hist_x = [float(values[0])], [x]
    out_x, out_it = [x], [it]
    for target in values[1:]:
        target = float(target)
        mu = hist_mu[-1]
        h = target - mu
        while True:
            # A full step lands on the grid value itself: mu + (target − mu) may round.
            trial = target if abs(h) >= abs(target - mu) else mu + h
            guess = _secant_guess(hist_mu, hist_x, trial)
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


def _secant_guess(hist_mu: list[float], hist_x: list[np.ndarray], trial: float) -> np.ndarray:
    """Secant prediction at ``trial`` from the last point and the latest earlier one that
    lies at least ``SECANT_MIN_SPACING·|trial − μ_last|`` away (constant if none does)."""
    mu1, x1 = hist_mu[-1], hist_x[-1]
    spacing = SECANT_MIN_SPACING * abs(trial - mu1)
    for mu0, x0 in zip(reversed(hist_mu[:-1]), reversed(hist_x[:-1])):
        if abs(mu1 - mu0) >= spacing and mu1 != mu0:
            return x1 + (x1 - x0) / (mu1 - mu0) * (trial - mu1)
    return x1
