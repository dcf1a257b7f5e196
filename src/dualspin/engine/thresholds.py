r"""Critical parameter values at which the motion diverges, by batched bisection.

For a problem k the map ``μ ↦ diverged(μ)`` (did the trajectory from ``x0_k`` cross
the divergence bound before ``t_end``?) is evaluated at both ends of a bracket
``[lower_k, upper_k]``; exactly one end must diverge.  Each round evaluates
``points`` interior values of every open bracket in one batched call and keeps, from
the bounded end, the last bounded value and the first divergent one, so the width
shrinks by ``points + 1`` per round (bisection is ``points = 1``).  The critical value
is reported as its final bracket, never as a single number read off a plot.

The end time matters when divergence is slow.  :func:`converged_critical_values`
repeats the search with ``t_end`` doubled until the critical value moves by less than
a relative ``convergence`` (plus the bracket tolerance).  A trajectory divergent by
``t`` is divergent by ``2t``, so each rung's divergent end bounds the next rung's
bracket.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .batch import CompiledSystem, integrate_batch

__all__ = ["ThresholdBracket", "ThresholdLadder", "critical_values", "converged_critical_values"]


@dataclass(frozen=True)
class ThresholdBracket:
    """Brackets of K critical values at one end time.

    ``bounded_side[k]`` is the end value at which problem k stays bounded and
    ``divergent_side[k]`` the one where it diverges; the critical value lies between.
    ``bracketed[k]`` is False when the initial bracket did not contain a change (both
    ends bounded, or both divergent); its entries are then NaN.
    """

    parameter: str
    t_end: float
    bounded_side: np.ndarray
    divergent_side: np.ndarray
    bracketed: np.ndarray
    t_diverged: np.ndarray    # time of divergence at the divergent side [time units]
    rounds: int
    evaluations: int

    @property
    def lower(self) -> np.ndarray:
        return np.minimum(self.bounded_side, self.divergent_side)

    @property
    def upper(self) -> np.ndarray:
        return np.maximum(self.bounded_side, self.divergent_side)

    @property
    def critical(self) -> np.ndarray:
        """Midpoint of the bracket."""
        return (self.bounded_side + self.divergent_side) / 2.0


@dataclass(frozen=True)
class ThresholdLadder:
    """The search repeated at growing end times.

    ``final`` is the last rung computed (every problem is recomputed on each rung);
    ``end_time_used[k]`` is the end time at which problem k first met the convergence.
    """

    rungs: list[ThresholdBracket] = field(default_factory=list)
    converged: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    end_time_used: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def final(self) -> ThresholdBracket:
        return self.rungs[-1]


def _broadcast(name: str, value, k: int) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (k,)).copy()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def critical_values(system: CompiledSystem, params, parameter: str, lower, upper, x0,
                    t_end: float, *, tolerance, points: int = 7, rtol: float = 1e-10,
                    atol: float = 1e-12, max_rounds: int = 200,
                    progress: Callable[[str], None] | None = None) -> ThresholdBracket:
    """Bracket, for each of K problems, the value of ``parameter`` where divergence begins.

    ``params`` (K, m) or (m,) are the base parameter vectors, ``x0`` (K, n) or (n,) the
    initial states, ``lower``/``upper``/``tolerance`` numbers or (K,) arrays.  The search
    ends when every bracket is at most ``tolerance`` wide, or as narrow as floating point
    allows (no representable value strictly inside).  A run counts as divergent when the
    integrator's divergence stop fires or it fails (step underflow, ``max_steps``): a
    failure to continue is a loss of the motion too.
    """
    index = system.parameter_index(parameter)
    params = np.atleast_2d(np.asarray(params, dtype=float))
    x0 = np.atleast_2d(np.asarray(x0, dtype=float))
    k = max(params.shape[0], x0.shape[0], np.size(lower), np.size(upper))
    params = np.broadcast_to(params, (k, params.shape[1])).copy()
    x0 = np.broadcast_to(x0, (k, x0.shape[1])).copy()
    lo, hi = _broadcast("lower", lower, k), _broadcast("upper", upper, k)
    tol = _broadcast("tolerance", tolerance, k)
    if np.any(hi <= lo):
        bad = int(np.flatnonzero(hi <= lo)[0])
        raise ValueError(f"upper = {hi[bad]!r} must be > lower = {lo[bad]!r} (problem {bad})")
    if np.any(tol <= 0):
        raise ValueError(f"tolerance must be > 0, got {tol.tolist()}")
    if points < 1:
        raise ValueError(f"points = {points!r}: must be an integer >= 1")

    def diverged(rows: np.ndarray, vals: np.ndarray):
        p = params[rows].copy()
        p[:, index] = vals
        sol = integrate_batch(system, p, x0[rows], t_end, rtol=rtol, atol=atol)
        return sol.diverged, sol.t_diverged

    rows = np.arange(k)
    d_ends, t_ends = diverged(np.concatenate([rows, rows]), np.concatenate([lo, hi]))
    d_lo, d_hi = d_ends[:k], d_ends[k:]
    bracketed = d_lo != d_hi
    good = np.where(bracketed & ~d_lo, lo, hi)        # bounded side
    bad = np.where(bracketed & ~d_lo, hi, lo)         # divergent side
    t_bad = np.where(bracketed & ~d_lo, t_ends[k:], t_ends[:k])
    evaluations, rounds = 2 * k, 0
    frac = np.arange(1, points + 1) / (points + 1)
    resolved = np.zeros(k, bool)      # bracket as narrow as floating point allows
    while True:
        open_ = np.flatnonzero(bracketed & ~resolved & (np.abs(bad - good) > tol * (1 + 1e-12)))
        if open_.size == 0:
            break
        if rounds >= max_rounds:
            raise RuntimeError(f"critical_values: {open_.size} bracket(s) still wider than the "
                               f"tolerance after max_rounds = {max_rounds} rounds")
        trial = good[open_, None] + (bad - good)[open_, None] * frac[None, :]   # (O, P) from the bounded side
        inside = (trial != good[open_, None]) & (trial != bad[open_, None])
        stuck = ~inside.any(axis=1)
        resolved[open_[stuck]] = True
        if stuck.all():
            break
        open_, trial = open_[~stuck], trial[~stuck]
        rounds += 1
        d, t = diverged(np.repeat(open_, points), trial.ravel())
        d, t = d.reshape(trial.shape), t.reshape(trial.shape)
        evaluations += d.size
        for row, (kk, dk) in enumerate(zip(open_, d)):
            first = int(np.argmax(dk)) if dk.any() else points
            if first > 0:
                good[kk] = trial[row, first - 1]
            if first < points:
                bad[kk], t_bad[kk] = trial[row, first], t[row, first]
        if progress:
            width = np.max(np.abs(bad - good)[open_])
            progress(f"t_end = {t_end:g}: round {rounds}, {open_.size} open bracket(s), "
                     f"widest {width:.3g}")
    nan = np.where(bracketed, 0.0, np.nan)
    return ThresholdBracket(parameter, float(t_end), good + nan, bad + nan, bracketed,
                            np.where(bracketed, t_bad, np.nan), rounds, evaluations)


def converged_critical_values(system: CompiledSystem, params, parameter: str, lower, upper, x0,
                              *, end_time: float, max_end_time: float, convergence: float,
                              tolerance, factor: float = 2.0, points: int = 7,
                              rtol: float = 1e-10, atol: float = 1e-12,
                              progress: Callable[[str], None] | None = None) -> ThresholdLadder:
    """:func:`critical_values` at ``end_time``, ``factor·end_time``, … until converged.

    Problem k has converged at rung i when its critical value moved by at most
    ``convergence·|critical| + tolerance_k`` from rung i − 1; the ladder stops when all
    have, or when the next end time would exceed ``max_end_time``.
    ``end_time_used[k]`` is the first end time at which problem k had converged (NaN if
    it never did).
    """
    if not (0 < end_time <= max_end_time):
        raise ValueError(f"end_time = {end_time!r}: must be in (0, max_end_time = {max_end_time}]")
    if not factor > 1:
        raise ValueError(f"factor = {factor!r}: must be > 1")
    rungs: list[ThresholdBracket] = []
    t = float(end_time)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    tol = np.asarray(tolerance, dtype=float)
    converged = None
    used = None
    while True:
        rung = critical_values(system, params, parameter, lo, hi, x0, t, tolerance=tol,
                               points=points, rtol=rtol, atol=atol, progress=progress)
        if converged is None:
            converged = np.zeros(rung.critical.shape, bool)
            used = np.full(rung.critical.shape, np.nan)
        if rungs:
            prev = rungs[-1].critical
            moved = np.abs(rung.critical - prev)
            now = (moved <= convergence * np.abs(rung.critical) + tol) & ~converged
            used[now] = t
            converged |= now
        rungs.append(rung)
        if converged.all() or t * factor > max_end_time * (1 + 1e-12):
            break
        # Divergent by t implies divergent by factor·t: keep the divergent ends.
        ok = rung.bracketed
        bounded_end = np.where(np.asarray(rung.bounded_side) == rung.lower, lo, hi)
        new_lo = np.where(ok, np.minimum(bounded_end, rung.divergent_side), lo)
        new_hi = np.where(ok, np.maximum(bounded_end, rung.divergent_side), hi)
        lo, hi = new_lo, new_hi
        t *= factor
    return ThresholdLadder(rungs, converged, used)
