r"""Cycles continued from a Hopf point: the first cycle, the branch, its folds and stops.

From a :class:`~dualspin.engine.hopf.HopfPoint` ``(x_H, μ_H)`` with period ``T_H`` and
unit eigenvector ``q``, the first cycle is solved at a fixed projection
``⟨Re q, x0 − x_H⟩`` on the Hopf eigenvector, its parameter predicted by the normal form;
then the branch is followed by pseudo-arclength steps in ``(x0/s_x, T/T_H, μ/s_μ)``
(:mod:`dualspin.engine.cycle_arclength`), the step adapted to the corrector, every cycle
described by its period, amplitude and Floquet multipliers
(:mod:`dualspin.engine.shooting`).  On the way it records the folds of cycles (where
``μ`` turns back) and the stability changes (where a multiplier crosses the unit
circle; :mod:`dualspin.engine.cycle_branch`), and it stops for one of
:data:`~dualspin.engine.cycle_branch.STOP_REASONS`.

Input: a :class:`~dualspin.engine.system.System`, its parameters ``p`` and the Hopf
point; states in the system's units, periods in its time units, the parameter in its
own.  Output: a :class:`~dualspin.engine.cycle_branch.CycleBranch`.  A bad argument
raises :class:`ValueError` naming it; a first cycle that cannot be found raises
:class:`~dualspin.engine.shooting.ShootingError`; any later failure ends the branch
with its reason, never an exception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from .checks import finite_number, finite_state, positive_number, require_finite_rhs, whole_number
from .cycle_arclength import (CorrectorFailure, CycleProblem, adapt_step, arclength_step,
                              correct, tangent)
from .cycle_branch import CycleBranch, CycleFold, assemble_branch, cycle_fold, stability_change
from .hopf import HopfPoint
from .shooting import PeriodicOrbit, ShootingError, VariationalFlow
from .system import System

__all__ = ["FirstCycle", "HopfStart", "continue_cycles_from_hopf", "hopf_start",
           "first_cycle_parameters", "first_cycle"]


class FirstCycle(NamedTuple):
    """The first cycle of a branch: scaled ``v``, unit tangent, arclength from the Hopf point
    (along the initial direction) and its orbit."""

    v: np.ndarray
    tangent: np.ndarray
    arclength: float
    orbit: PeriodicOrbit


class HopfStart(NamedTuple):
    """The numbers of a Hopf point a branch starts from, checked: ``μ_H``, ``x_H`` (n,), the
    period ``T_H = 2π/ω`` and the eigenvector ``q`` (n,) complex."""

    value: float
    state: np.ndarray
    period: float
    eigenvector: np.ndarray


@dataclass(frozen=True)
class _Settings:
    """Where the branch stops, how its step may change and the corrector's tolerance and
    iterations (the continuation's arguments, checked)."""

    lo: float
    hi: float
    steps: int
    step_size: float
    h_min: float
    h_max: float
    max_period: float
    max_amplitude: np.ndarray | None
    cos_turn: float
    trivial_tol: float
    tol: float
    max_newton: int


def first_cycle_parameters(hopf: HopfPoint, mu_h: float, radius: float) -> list[float]:
    """The parameters to try for the first cycle, of normal-form radius ``radius``, in order.

    With a non-degenerate Hopf point the normal-form prediction
    ``μ_nf = μ_H − ω l1 ρ²/(dRe λ/dμ)`` (:meth:`HopfPoint.predicted_parameter`), then
    ``μ_H`` and the mirror ``2μ_H − μ_nf``; otherwise ``μ_H`` alone.
    """
    if hopf.criticality != "degenerate" and hopf.crossing_speed != 0 and np.isfinite(hopf.l1):
        mu_nf = hopf.predicted_parameter(radius)
        return [mu_nf, mu_h, 2 * mu_h - mu_nf]
    return [mu_h]


def first_cycle(problem: CycleProblem, start: HopfStart, amplitude0: float,
                guesses: list[float]) -> FirstCycle:
    """The cycle through ``x0 ≈ x_H + amplitude0·Re q`` at a fixed projection on ``Re q``.

    The corrector solves periodicity, the phase condition at ``x_H + amplitude0·Re q`` and
    ``⟨t0, v − v_H⟩ = ⟨t0, v_pred − v_H⟩`` with ``t0 ∝ (Re q/s_x, 0, 0)``, from
    ``v_pred = (x_H + amplitude0·Re q, T_H, μ)`` for each ``μ`` of ``guesses`` until one
    converges.  Raises :class:`ShootingError` when none does.
    """
    x_h, T_h, mu_h, q = start.state, start.period, start.value, start.eigenvector
    scale = problem.scale
    v_h = np.concatenate([x_h, [T_h, mu_h]]) / scale
    t0 = np.concatenate([q.real / scale[0], [0.0, 0.0]])
    t0 /= np.linalg.norm(t0)
    x_ref0 = x_h + amplitude0 * q.real
    f_ref0 = np.asarray(problem.system.rhs(x_ref0, problem.params_at(mu_h)), float)
    f_ref0 /= np.linalg.norm(f_ref0)
    errors = []
    for mu_g in guesses:
        v_pred = np.concatenate([x_ref0, [T_h, mu_g]]) / scale
        sigma0 = float(t0 @ (v_pred - v_h))
        try:
            c = correct(problem, v_pred, v_h, t0, sigma0, x_ref0, f_ref0)
        except CorrectorFailure as exc:
            errors.append(f"{problem.name} = {mu_g:.6g}: {exc}")
            continue
        return FirstCycle(c.v, tangent(c.G, t0), float(t0 @ (c.v - v_h)),
                          problem.orbit(c.v, c.flow, c.params))
    raise ShootingError(f"no cycle of amplitude {amplitude0:g} near the Hopf point "
                        f"{problem.name} = {mu_h:.6g}: " + "; ".join(errors))


def _rejection(orbit: PeriodicOrbit, name: str, settings: _Settings) -> tuple[str, str] | None:
    """Why a corrected cycle is not kept: outside the parameter bounds, or inaccurate."""
    mu = orbit.parameter
    if not settings.lo <= mu <= settings.hi:
        return "parameter_bounds", f"{name} = {mu:.8g} left [{settings.lo:g}, {settings.hi:g}]"
    dev = abs(orbit.multipliers[orbit.trivial_index] - 1.0)
    if dev > settings.trivial_tol:
        return "inaccurate", (f"trivial multiplier off 1 by {dev:.2e} at {name} = {mu:.8g}, T = "
                              f"{orbit.period:.6g} (largest |multiplier| "
                              f"{abs(orbit.multipliers[0]):.3g}): single shooting is "
                              "ill-conditioned here")
    return None


def _branch_end(problem: CycleProblem, orbit: PeriodicOrbit, flow: VariationalFlow,
                settings: _Settings, amplitude_first: float) -> tuple[str, str] | None:
    """Why the branch ends at a kept cycle: its period, amplitude, divergence or collapse."""
    name, mu = problem.name, orbit.parameter
    if orbit.period > settings.max_period:
        return "period", (f"period T = {orbit.period:.6g} exceeds max_period = "
                          f"{settings.max_period:.6g} at {name} = {mu:.8g} (approach to a "
                          "homoclinic orbit?)")
    max_amp = settings.max_amplitude
    if max_amp is not None and np.any(orbit.amplitude > max_amp):
        return "amplitude", (f"amplitude {orbit.amplitude.tolist()} exceeds {max_amp.tolist()} "
                             f"at {name} = {mu:.8g}")
    divergence = problem.system.divergence
    if divergence is not None:
        if max(divergence(xi) for xi in problem.divergence_states(flow)) > 0:
            return "divergence", f"the cycle crosses the divergence bound at {name} = {mu:.8g}"
    if np.max(orbit.amplitude) < 0.25 * amplitude_first:
        return "collapsed", (f"the cycles shrank back to an equilibrium at {name} = {mu:.8g} "
                             "(another Hopf point)")
    return None


def _trace(problem: CycleProblem, hopf: HopfPoint, first: FirstCycle,
           settings: _Settings) -> CycleBranch:
    """The branch from its first cycle: arclength steps until a stop (see the continuation).

    A failed step is retried at half the length (:func:`adapt_step`); a corrected cycle
    is kept unless rejected, with the fold and the stability change of the step.
    """
    v_k, t_k = first.v, first.tangent
    orbits, arclength = [first.orbit], [first.arclength]
    folds: list[CycleFold] = []
    changes: list[tuple[float, str]] = []
    amplitude_first = float(np.max(first.orbit.amplitude))
    stop = None
    h = settings.step_size
    while stop is None and len(orbits) < settings.steps:
        try:
            step = arclength_step(problem, v_k, t_k, h, settings.cos_turn)
        except (CorrectorFailure, np.linalg.LinAlgError) as exc:
            h = adapt_step(h, None, settings.h_min, settings.h_max)
            if h is None:
                stop = "shooting_failed", _failure_message(problem, v_k, settings.h_min, exc)
            continue
        c = step.correction
        orbit = problem.orbit(c.v, c.flow, c.params)
        stop = _rejection(orbit, problem.name, settings)
        if stop is not None:
            break
        fold = cycle_fold(problem, v_k, t_k, h, step, orbits[-1], orbit)
        if fold is not None:
            folds.append(fold)
        change = stability_change(orbits[-1], orbit)
        if change is not None:
            changes.append(change)
        orbits.append(orbit)
        arclength.append(arclength[-1] + h)
        v_k, t_k = c.v, step.tangent
        stop = _branch_end(problem, orbit, c.flow, settings, amplitude_first)
        h = adapt_step(h, c.iterations, settings.h_min, settings.h_max)
    stop = stop or ("steps", f"reached steps = {settings.steps}")
    return assemble_branch(problem, hopf, orbits, arclength, folds, changes, stop)


def _failure_message(problem: CycleProblem, v_k: np.ndarray, h_min: float, exc: Exception) -> str:
    u = v_k * problem.scale
    return (f"step fell below min_step = {h_min:.3g} at {problem.name} = {u[-1]:.8g}, "
            f"T = {u[-2]:.6g}: {exc}")


def continue_cycles_from_hopf(system: System, p: Any, hopf: HopfPoint, *, steps: int = 200,
                              step_size: float = 0.02, amplitude0: float | None = None,
                              parameter_bounds: tuple[float, float] = (-math.inf, math.inf),
                              max_period: float | None = None, max_amplitude=None,
                              state_scale: float | None = None,
                              parameter_scale: float | None = None,
                              max_step: float | None = None, min_step: float | None = None,
                              tol: float = 1e-9, max_newton: int = 8,
                              max_turn_deg: float = 25.0, trivial_tol: float = 1e-3) -> CycleBranch:
    """Follow the cycles born at ``hopf`` by pseudo-arclength continuation in ``(x0, T, μ)``.

    Parameters
    ----------
    steps:
        Maximum number of cycles on the branch.
    step_size:
        Initial arclength step in the scaled variables ``(x0/s_x, T/T_H, μ/s_μ)``;
        adapted between ``min_step`` (default ``1e-4·step_size``) and ``max_step``
        (default ``4·step_size``): grown ×1.5 after a corrector that converged in
        ≤ 4 iterations, halved after a failure or when the tangent turns by more
        than ``max_turn_deg``.
    amplitude0:
        Size of the first cycle: ``x0 ≈ x_H + amplitude0·Re q`` (``‖q‖ = 1``), so
        component ``i`` of it oscillates with amplitude ≈ ``amplitude0·|q_i|``.
        Default ``step_size·s_x``.  Its parameter is predicted from the normal form
        (``μ ≈ μ_H − ω l1 ρ²/(dRe λ/dμ)``, ``ρ = amplitude0/2``) and then solved for.
    parameter_bounds:
        ``(lo, hi)``; the branch stops when ``μ`` leaves them.
    max_period:
        Stop once ``T`` exceeds it (approach to a homoclinic orbit); default ``50·T_H``.
    max_amplitude:
        Scalar or ``(n,)``; stop once any component amplitude exceeds it.
    state_scale, parameter_scale:
        ``s_x`` (default ``max(1, ‖x_H‖∞)``) and ``s_μ`` (default ``hi − lo`` if both
        bounds are finite, else ``max(1, |μ_H|)``).
    tol:
        Corrector tolerance on the scaled Newton step.
    trivial_tol:
        Stop (``"inaccurate"``) once the trivial multiplier is farther than this from
        1: single shooting has become too ill-conditioned to be trusted, typically
        because a multiplier has grown huge near a homoclinic orbit.

    Stops (``stop_reason``) on: ``"steps"``, ``"parameter_bounds"``, ``"period"``,
    ``"amplitude"``, ``"divergence"`` (``system.divergence > 0`` somewhere on the
    cycle), ``"collapsed"`` (the amplitude returned below a quarter of the first
    cycle's: the branch ends at another Hopf point), ``"inaccurate"`` (see
    ``trivial_tol``) or ``"shooting_failed"`` (the step fell below ``min_step``).
    The last point of the branch is the last one accepted; a point outside the
    parameter bounds or an inaccurate one is not kept.  The first cycle failing raises
    :class:`ShootingError`.
    """
    lo, hi = _parameter_bounds(parameter_bounds)
    step_size = positive_number(step_size, "step_size")
    steps = whole_number(steps, "steps", 1)
    start = hopf_start(system, p, hopf)
    s_x = (positive_number(state_scale, "state_scale") if state_scale is not None
           else max(1.0, float(np.max(np.abs(start.state)))))
    if parameter_scale is not None:
        s_mu = positive_number(parameter_scale, "parameter_scale")
    else:
        s_mu = hi - lo if np.isfinite(hi - lo) else max(1.0, abs(start.value))
    amp0 = (positive_number(amplitude0, "amplitude0") if amplitude0 is not None
            else step_size * s_x)
    settings = _settings(system, start, (lo, hi), steps, step_size, max_period, max_amplitude,
                         max_step, min_step, tol, max_newton, max_turn_deg, trivial_tol)
    scale = np.concatenate([np.full(system.dimension, s_x), [start.period, s_mu]])
    problem = CycleProblem(system, p, hopf.parameter, scale, 1e-6 * s_mu, settings.tol,
                           settings.max_newton)
    first = first_cycle(problem, start, amp0,
                        first_cycle_parameters(hopf, start.value, amp0 / 2.0))
    return _trace(problem, hopf, first, settings)


def hopf_start(system: System, p: Any, hopf: HopfPoint) -> HopfStart:
    """The Hopf point's value, state, period and eigenvector, checked finite.

    Raises :class:`ValueError` naming the field that is not finite (or of the wrong
    shape), or the parameter of ``p`` that makes ``f(x_H)`` non-finite.
    """
    mu_h = finite_number(hopf.value, "hopf.value")
    x_h = finite_state(system, hopf.state, "hopf.state")
    T_h = positive_number(hopf.period, "hopf.period")
    q = np.asarray(hopf.eigenvector, dtype=complex)
    n = system.dimension
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise ValueError(f"hopf.eigenvector = {q.tolist()}: must be {n} finite complex numbers")
    require_finite_rhs(system, system.with_parameter(p, hopf.parameter, mu_h), x_h, "hopf.state")
    return HopfStart(mu_h, x_h, T_h, q)


def _settings(system: System, start: HopfStart, bounds: tuple[float, float], steps: int,
              step_size: float, max_period, max_amplitude, max_step, min_step, tol, max_newton,
              max_turn_deg, trivial_tol) -> _Settings:
    """The continuation's limits and corrector settings, checked, with their defaults."""
    max_period = (50.0 * start.period if max_period is None
                  else _positive_or_inf(max_period, "max_period"))
    if max_amplitude is None:
        max_amp = None
    else:
        max_amp = np.broadcast_to(np.asarray(max_amplitude, float), (system.dimension,))
        if not np.all(max_amp > 0):  # NaN fails too; +inf (no limit) is allowed
            raise ValueError(f"max_amplitude = {max_amplitude!r}: must be numbers > 0 "
                             "(inf for no limit), one or one per state component")
    h_max = 4.0 * step_size if max_step is None else positive_number(max_step, "max_step")
    h_min = 1e-4 * step_size if min_step is None else positive_number(min_step, "min_step")
    if not h_min <= h_max:
        raise ValueError(f"min_step = {h_min!r} exceeds max_step = {h_max!r}")
    tol = positive_number(tol, "tol")
    max_newton = whole_number(max_newton, "max_newton", 1)
    max_turn_deg = finite_number(max_turn_deg, "max_turn_deg")
    if not 0 < max_turn_deg < 180:
        raise ValueError(f"max_turn_deg = {max_turn_deg!r}: must be in (0, 180) degrees")
    trivial_tol = positive_number(trivial_tol, "trivial_tol")
    return _Settings(bounds[0], bounds[1], steps, step_size, h_min, h_max, max_period, max_amp,
                     math.cos(math.radians(max_turn_deg)), trivial_tol, tol, max_newton)


def _parameter_bounds(bounds) -> tuple[float, float]:
    """``(lo, hi)`` with ``lo < hi``; either may be infinite, neither NaN."""
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"parameter_bounds = {bounds!r}: must be two numbers (lo, hi)") from exc
    if math.isnan(lo) or math.isnan(hi) or not lo < hi:
        raise ValueError(f"parameter_bounds = {bounds!r}: must be two numbers lo < hi "
                         "(±inf for no bound)")
    return lo, hi


def _positive_or_inf(value, what: str) -> float:
    v = float(value)
    if not v > 0:  # NaN fails too
        raise ValueError(f"{what} = {value!r}: must be a number > 0 (inf for no limit)")
    return v
