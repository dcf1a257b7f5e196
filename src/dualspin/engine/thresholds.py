r"""Critical parameter values at which the motion diverges, by batched bisection.

For a problem k the map ``μ ↦ outcome(μ)`` of the trajectory from ``x0_k`` over
``[0, t_end]`` is evaluated at both ends of a bracket ``[lower_k, upper_k]``; exactly
one end must diverge and the other stay bounded (reach ``t_end``).  Each round
evaluates ``points`` interior values of every open bracket in one batched call and
keeps, from the bounded end, the last bounded value and the first divergent one, so
the width shrinks by ``points + 1`` per round (bisection is ``points = 1``).  The
critical value is reported as its final bracket, never as a single number read off
a plot.

Probes per round
----------------
Closing a bracket of width W to the tolerance τ takes ``log(W/τ) / log(points + 1)``
rounds of ``points`` runs each, so ``points / log(points + 1)`` runs per factor e of
width: bisection (``points = 1``) does the least work, 1.44 runs against 3.37 for
``points = 7``.  More probes per round only pay where a round would otherwise leave
threads idle: by default (``points=None``) a round has as many runs as the batched
integrator has threads, ``points = ceil(threads / K)`` for K problems, and a
single-threaded job of one problem bisects.

Solver failures
---------------
A run whose solver fails (step size underflow with a finite state, or ``max_steps``
step attempts; see :mod:`dualspin.engine.outcomes`) is neither bounded nor
divergent: nothing is known of its motion after the stop.  The rule:

* a failed checked end: the bracket is not established; the critical value is NaN
  (``failed``) with the run in ``reason``;
* a failed interior probe that the search needs — the first probe of its round,
  counted from the bounded end, that is not bounded: the critical value could lie
  on either side of it, and no later probe can tell which without that run; the
  search of that problem stops, its value is NaN, and ``reason`` names the run and
  the interval known so far;
* a failed probe beyond the first divergent one is not needed (that part of the
  bracket is dropped either way) and does not change the result.

A failure never shrinks a bracket and never yields a number.

The end time matters when divergence is slow.  :func:`converged_critical_values`
repeats the search with ``t_end`` doubled until the critical value moves by less than
a relative ``convergence`` (plus the bracket tolerance).  A trajectory divergent by
``t`` is divergent by ``2t``, so each rung's divergent end bounds the next rung's
bracket, and the search on a rung starts from the last one's bracket: it runs the
last bounded end at the new end time and, only while that diverges, steps away from
the divergent end, doubling the step.  A bracket that did not move costs one run, one
that moved by δ about ``2 log2(δ/τ)`` runs, against ``log2(W/τ)`` for the whole
width W.  The last rungs are the costly ones (their runs are the longest), and there
the brackets barely move.  A problem that has converged is not run again.

Reflections
-----------
Where the system is point-symmetric (``CompiledSystem.odd_parameters``), a problem that
is the reflection of another — reversed initial state, reversed odd parameters — has
the same outcome at every value, and :func:`critical_values` searches it once
(:mod:`dualspin.engine.symmetry`); so it does a problem given twice.  For the rocket
this halves the 16-sign-pattern searches over a full turn of wind directions: the wind
from φ + 180° on the pattern −s is the wind from φ on s.

Every integrated run is logged (``probe_*``) with its status and stop time.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numba
import numpy as np

from .batch import CompiledSystem, integrate_batch
from .outcomes import (DEFAULT_MAX_STEPS, DIVERGED, FAILED, REACHED_END, failure_causes,
                       failure_reason)
from .symmetry import image_sources

__all__ = ["ThresholdBracket", "ThresholdLadder", "critical_values", "converged_critical_values",
           "probes_per_round"]


@dataclass(frozen=True)
class ThresholdBracket:
    """Brackets of K critical values at one end time.

    ``bounded_side[k]`` is the end value at which problem k stays bounded and
    ``divergent_side[k]`` the one where it diverges; the critical value lies between.
    ``bracketed[k]`` is False when the checked ends did not show a change (both ends
    bounded, both divergent, or an end failed); ``failed[k]`` is True when a solver
    failure at a checked end or at a probe the search needs left the value unknown.
    Where either holds the entries are NaN and ``reason[k]`` says why (``""`` where
    the value is a number).

    ``probe_problem``, ``probe_value``, ``probe_status`` and ``probe_time`` log every
    run integrated, the checked ends first: its problem, parameter value, status
    (:mod:`dualspin.engine.outcomes` codes) and stop time [s] (NaN where it reached
    ``t_end``).  A problem that is the reflection of another under the system's point
    symmetry, or a copy of it, is not run: ``searched_as`` names the one that was, whose
    entries it shares.
    """

    parameter: str
    t_end: float
    bounded_side: np.ndarray
    divergent_side: np.ndarray
    bracketed: np.ndarray
    t_diverged: np.ndarray    # time of divergence at the divergent side [time units]
    rounds: int
    evaluations: int
    failed: np.ndarray        # (K,) bool
    reason: np.ndarray        # (K,) object str
    probe_problem: np.ndarray
    probe_value: np.ndarray
    probe_status: np.ndarray
    probe_time: np.ndarray    # [time units]
    #: (K,) the problem whose search gave problem k's entries: k itself, or the problem
    #: of which k is the reflection or a copy (:mod:`dualspin.engine.symmetry`).
    searched_as: np.ndarray | None = None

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

    ``final`` is the last rung computed; a problem that converged on an earlier rung
    was not run again, and its entries there are those of the rung at which it
    converged.  ``end_time_used[k]`` is the end time at which problem k first met the
    convergence.
    """

    rungs: list[ThresholdBracket] = field(default_factory=list)
    converged: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    end_time_used: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def final(self) -> ThresholdBracket:
        return self.rungs[-1]

    def converged_values(self) -> tuple[np.ndarray, ...]:
        """Per problem, the rung at which it converged (the last where it never did):
        its (critical, lower, upper, end time, reason), each a (K,) array."""
        t_rungs = np.array([r.t_end for r in self.rungs])
        used = np.where(self.converged, self.end_time_used, t_rungs[-1])
        pick = [int(np.flatnonzero(np.isclose(t_rungs, t))[0]) for t in used]

        def take(name: str, dtype=float) -> np.ndarray:
            return np.array([getattr(self.rungs[r], name)[k] for k, r in enumerate(pick)],
                            dtype=dtype)

        return (take("critical"), take("lower"), take("upper"), used,
                take("reason", object))


def _broadcast(name: str, value, k: int) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (k,)).copy()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


class _Runs:
    """Integrates probes of the K problems and logs every run."""

    def __init__(self, system, params, x0, index, parameter, t_end, rtol, atol, max_steps,
                 direction=None, state_direction=None):
        self.args = (system, params, x0, index, t_end, rtol, atol, max_steps)
        self.direction = direction
        self.state_direction = state_direction
        self.parameter = parameter
        self.log: list[tuple[np.ndarray, ...]] = []

    def __call__(self, rows: np.ndarray, vals: np.ndarray):
        """(status, stop time [NaN at t_end], failure reason) of each run."""
        system, params, x0, index, t_end, rtol, atol, max_steps = self.args
        p, x = params[rows].copy(), x0[rows]
        if self.state_direction is not None:
            x = x + vals[:, None] * self.state_direction[rows]
        elif self.direction is None:
            p[:, index] = vals
        else:
            p += vals[:, None] * self.direction[rows]
        sol = integrate_batch(system, p, np.ascontiguousarray(x), t_end, rtol=rtol, atol=atol,
                              max_steps=max_steps)
        t_stop = np.where(sol.status != REACHED_END, sol.final_time, np.nan)
        causes = failure_causes(sol, max_steps)
        reasons = np.array([failure_reason(c, self.parameter, v, t) if c else ""
                            for c, v, t in zip(causes, vals, t_stop)], dtype=object)
        self.log.append((rows, vals, sol.status, t_stop))
        return sol.status, t_stop, reasons

    def arrays(self):
        if not self.log:
            return np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int8), np.zeros(0)
        rows, vals, status, t = (np.concatenate(parts) for parts in zip(*self.log))
        return rows.astype(np.int64), vals.astype(float), status.astype(np.int8), t


def probes_per_round(problems: int, threads: int | None = None) -> int:
    """Interior values per bracket and round that keep ``threads`` threads (default: the
    batched integrator's, :func:`numba.get_num_threads`) busy with ``problems`` brackets:
    ``ceil(threads / problems)``, at least 1."""
    if threads is None:
        threads = numba.get_num_threads()
    return max(1, -(-int(threads) // max(1, int(problems))))


def critical_values(system: CompiledSystem, params, parameter: str, lower, upper, x0,
                    t_end: float, *, tolerance, points: int | None = None,
                    rtol: float = 1e-10,
                    atol: float = 1e-12, max_rounds: int = 200,
                    max_steps: int = DEFAULT_MAX_STEPS, direction=None,
                    state_direction=None,
                    progress: Callable[[str], None] | None = None) -> ThresholdBracket:
    """Bracket, for each of K problems, the value of ``parameter`` where divergence begins.

    ``params`` (K, m) or (m,) are the base parameter vectors, ``x0`` (K, n) or (n,) the
    initial states, ``lower``/``upper``/``tolerance`` numbers or (K,) arrays.  The search
    ends when every bracket is at most ``tolerance`` wide, or as narrow as floating point
    allows (no representable value strictly inside).  A run is divergent when the
    integrator's divergence stop fires, bounded when it reaches ``t_end``; a solver
    failure (step size underflow, ``max_steps`` step attempts per run) is neither, and
    a problem whose search needs a failed run is NaN with the reason (module notes).
    ``points`` interior values per open bracket and round; by default as many runs per
    round as the integrator has threads, at least one per problem (module notes).

    With ``direction`` (K, m) or (m,) the search runs along a ray of parameter space
    instead of one parameter: the run at value μ has the parameter vector
    ``params + μ·direction`` (a wind of speed μ from the direction of the unit vector in
    its two components, say), and ``parameter`` only names μ in the reasons.  With
    ``state_direction`` (K, n) or (n,) it runs along a ray of *initial states* instead,
    the parameters held: the run at μ starts from ``x0 + μ·state_direction`` (the size
    of a disturbance of the equilibrium ``x0``).
    """
    problems = _Problems.of(system, params, parameter, lower, upper, x0, tolerance, points,
                            direction, state_direction)
    source = image_sources(system, problems.params, problems.x0, problems.lo, problems.hi,
                           problems.tol, index=problems.index, direction=problems.direction,
                           state_direction=problems.state_direction)
    searched = np.flatnonzero(source == np.arange(problems.k))
    if progress and searched.size < problems.k:
        progress(f"{problems.k - searched.size} of {problems.k} problems are reflections or "
                 "copies of others (point symmetry): searched once")
    sub = problems.subset(searched, None if points is not None else probes_per_round(
        searched.size))
    run = sub.runs(system, parameter, t_end, rtol, atol, max_steps)
    search = _Search(sub.k, t_end)
    search.check_ends(run, np.arange(sub.k), sub.lo, sub.hi)
    search.narrow(run, sub.tol, sub.points, progress, max_rounds)
    return _spread(search.bracket(parameter, run), searched, source)


def _spread(found: ThresholdBracket, searched: np.ndarray, source: np.ndarray
            ) -> ThresholdBracket:
    """The brackets of all K problems from those of the ``searched`` ones: problem k
    takes the entries of ``source[k]`` (itself where it was searched)."""
    at = np.searchsorted(searched, source)
    per_problem = {name: getattr(found, name)[at] for name in
                   ("bounded_side", "divergent_side", "bracketed", "t_diverged", "failed",
                    "reason")}
    return replace(found, **per_problem, probe_problem=searched[found.probe_problem],
                   searched_as=source.copy())


@dataclass
class _Problems:
    """The K problems of a search, validated and broadcast (see :func:`critical_values`)."""

    k: int
    index: int
    params: np.ndarray
    x0: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    tol: np.ndarray
    points: int
    direction: np.ndarray | None
    state_direction: np.ndarray | None

    def runs(self, system, parameter: str, t_end: float, rtol, atol, max_steps) -> _Runs:
        """The runs of these problems at end time ``t_end``."""
        return _Runs(system, self.params, self.x0, self.index, parameter, t_end, rtol, atol,
                     max_steps, self.direction, self.state_direction)

    @classmethod
    def of(cls, system, params, parameter, lower, upper, x0, tolerance, points, direction,
           state_direction) -> _Problems:
        ray = direction is not None or state_direction is not None
        index = -1 if ray else system.parameter_index(parameter)
        params = np.atleast_2d(np.asarray(params, dtype=float))
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        k = max(params.shape[0], x0.shape[0], np.size(lower), np.size(upper),
                np.atleast_2d(direction).shape[0] if direction is not None else 1,
                np.atleast_2d(state_direction).shape[0] if state_direction is not None else 1)
        params = np.broadcast_to(params, (k, params.shape[1])).copy()
        x0 = np.broadcast_to(x0, (k, x0.shape[1])).copy()
        lo, hi = _broadcast("lower", lower, k), _broadcast("upper", upper, k)
        tol = _broadcast("tolerance", tolerance, k)
        if np.any(hi <= lo):
            bad = int(np.flatnonzero(hi <= lo)[0])
            raise ValueError(f"upper = {hi[bad]!r} must be > lower = {lo[bad]!r} (problem {bad})")
        if np.any(tol <= 0):
            raise ValueError(f"tolerance must be > 0, got {tol.tolist()}")
        if points is None:
            points = probes_per_round(k)
        if points < 1:
            raise ValueError(f"points = {points!r}: must be an integer >= 1")

        if direction is not None:
            direction = np.broadcast_to(np.asarray(direction, dtype=float), params.shape).copy()
            if not np.all(np.isfinite(direction)) or not np.any(direction, axis=1).all():
                raise ValueError("direction must be finite and non-zero for every problem, got "
                                 f"{direction.tolist()}")
        if state_direction is not None:
            state_direction = np.broadcast_to(np.asarray(state_direction, dtype=float),
                                              x0.shape).copy()
            if not np.all(np.isfinite(state_direction)) or not np.any(state_direction, axis=1).all():
                raise ValueError("state_direction must be finite and non-zero for every problem")
        return cls(k, index, params, x0, lo, hi, tol, points, direction, state_direction)

    def subset(self, rows: np.ndarray, points: int | None = None) -> _Problems:
        """Problems ``rows`` only (``points`` per round, by default unchanged)."""
        def pick(a):
            return None if a is None else a[rows]
        return _Problems(rows.size, self.index, self.params[rows], self.x0[rows],
                         self.lo[rows], self.hi[rows], self.tol[rows],
                         self.points if points is None else points, pick(self.direction),
                         pick(self.state_direction))


class _Search:
    """The brackets of K problems at one end time while they are searched.

    ``good``/``bad`` are the bounded and the divergent end of each bracket, ``t_bad``
    the stop time of the run at ``bad``; ``bracketed`` says the ends were established,
    ``failed`` that a solver failure stopped the search (``reason`` says why).
    """

    def __init__(self, k: int, t_end: float):
        self.t_end = t_end
        self.good, self.bad, self.t_bad = np.zeros(k), np.zeros(k), np.full(k, np.nan)
        self.bracketed, self.failed = np.zeros(k, bool), np.zeros(k, bool)
        self.resolved = np.zeros(k, bool)    # bracket as narrow as floating point allows
        self.reason = np.full(k, "", dtype=object)
        self.evaluations = self.rounds = 0

    def check_ends(self, run: _Runs, rows: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
        """Run problems ``rows`` at both ends of ``[lo, hi]`` (values per row): a bracket
        where exactly one end diverges."""
        k = rows.size
        if not k:
            return
        s_ends, t_ends, r_ends = run(np.concatenate([rows, rows]), np.concatenate([lo, hi]))
        self.evaluations += 2 * k
        s_lo, s_hi = s_ends[:k], s_ends[k:]
        failed = (s_lo == FAILED) | (s_hi == FAILED)
        d_lo, d_hi = s_lo == DIVERGED, s_hi == DIVERGED
        bracketed = ~failed & (d_lo != d_hi)
        for j, kk in enumerate(rows):
            if failed[j]:
                self.reason[kk] = "checked end: " + "; ".join(
                    r for r in (r_ends[j], r_ends[k + j]) if r)
            elif not bracketed[j]:
                both = "divergent" if d_lo[j] else "bounded"
                self.reason[kk] = (f"no change in [{lo[j]:.10g}, {hi[j]:.10g}]: both ends "
                                   f"{both} by t = {self.t_end:g} s")
        up = bracketed & ~d_lo                  # diverges above: lo is the bounded end
        self.good[rows] = np.where(up, lo, hi)
        self.bad[rows] = np.where(up, hi, lo)
        self.t_bad[rows] = np.where(up, t_ends[k:], t_ends[:k])
        self.failed[rows], self.bracketed[rows] = failed, bracketed

    def carry(self, rung: ThresholdBracket, rows: np.ndarray) -> None:
        """Problems ``rows`` keep their brackets of an earlier ``rung`` (not run again)."""
        self.good[rows], self.bad[rows] = rung.bounded_side[rows], rung.divergent_side[rows]
        self.t_bad[rows] = rung.t_diverged[rows]
        self.bracketed[rows], self.failed[rows] = rung.bracketed[rows], rung.failed[rows]
        self.reason[rows] = rung.reason[rows]
        self.resolved[rows] = True

    def expand(self, run: _Runs, rows: np.ndarray, guess: np.ndarray, bad: np.ndarray,
               t_bad: np.ndarray, limit: np.ndarray, tol: np.ndarray) -> None:
        """Brackets of problems ``rows`` from a value ``bad`` known to diverge by this end
        time (at ``t_bad``) and a ``guess`` of a bounded one: run the guess, and while it
        diverges step away from ``bad`` with the step doubled each time, up to ``limit``
        (the bounded end of the problem's original bracket), which closes the search.

        A bracket that moved by δ is found in about ``2 log2(δ/τ)`` runs instead of the
        ``log2(W/τ)`` of a search over the whole width W, and in one run where it did
        not move.
        """
        self.bad[rows], self.t_bad[rows] = bad, t_bad
        toward = np.sign(limit - bad)
        step = np.maximum(np.abs(guess - bad), tol)
        trial = np.clip(guess, np.minimum(bad, limit), np.maximum(bad, limit))
        open_ = np.arange(rows.size)
        while open_.size:
            kk = rows[open_]
            st, t, why = run(kk, trial[open_])
            self.evaluations += open_.size
            keep = []
            for j, (o, status) in enumerate(zip(open_, st)):
                problem = rows[o]
                if status == REACHED_END:
                    self.good[problem], self.bracketed[problem] = trial[o], True
                elif status == FAILED:
                    self.failed[problem] = True
                    ends = sorted((float(limit[o]), float(self.bad[problem])))
                    self.reason[problem] = (f"{why[j]}: the search needs this run; the critical "
                                            f"value lies in [{ends[0]:.10g}, {ends[1]:.10g}]")
                elif trial[o] == limit[o]:
                    side = "above" if toward[o] < 0 else "below"
                    self.reason[problem] = (f"no change {side} {limit[o]:.10g}: divergent by "
                                            f"t = {self.t_end:g} s at the end of the bracket")
                else:
                    self.bad[problem], self.t_bad[problem] = trial[o], t[j]
                    step[o] *= 2.0
                    nxt = bad[o] + toward[o] * step[o]
                    trial[o] = limit[o] if (nxt - limit[o]) * toward[o] >= 0 else nxt
                    keep.append(o)
            open_ = np.array(keep, dtype=int)

    def narrow(self, run: _Runs, tol: np.ndarray, points: int, progress,
               max_rounds: int = 200) -> None:
        """Bisect (``points`` interior values per round) every open bracket to ``tol``."""
        good, bad, t_bad, failed, reason = self.good, self.bad, self.t_bad, self.failed, self.reason
        frac = np.arange(1, points + 1) / (points + 1)
        while True:
            open_ = np.flatnonzero(self.bracketed & ~failed & ~self.resolved
                                   & (np.abs(bad - good) > tol * (1 + 1e-12)))
            if open_.size == 0:
                break
            if self.rounds >= max_rounds:
                raise RuntimeError(f"critical_values: {open_.size} bracket(s) still wider than "
                                   f"the tolerance after max_rounds = {max_rounds} rounds")
            # (O, P) values from the bounded side
            trial = good[open_, None] + (bad - good)[open_, None] * frac[None, :]
            inside = (trial != good[open_, None]) & (trial != bad[open_, None])
            stuck = ~inside.any(axis=1)
            self.resolved[open_[stuck]] = True
            if stuck.all():
                break
            open_, trial = open_[~stuck], trial[~stuck]
            self.rounds += 1
            st, t, why = run(np.repeat(open_, points), trial.ravel())
            st, t, why = st.reshape(trial.shape), t.reshape(trial.shape), why.reshape(trial.shape)
            self.evaluations += st.size
            for row, (kk, sk) in enumerate(zip(open_, st)):
                not_bounded = np.flatnonzero(sk != REACHED_END)
                first = int(not_bounded[0]) if not_bounded.size else points
                if first < points and sk[first] == FAILED:
                    below = trial[row, first - 1] if first > 0 else good[kk]
                    later = np.flatnonzero(sk[first + 1:] == DIVERGED)
                    above = trial[row, first + 1 + later[0]] if later.size else bad[kk]
                    failed[kk] = True
                    reason[kk] = (f"{why[row, first]}: the search needs this run; the critical "
                                  f"value lies in [{min(below, above):.10g}, "
                                  f"{max(below, above):.10g}], on either side of it")
                    continue
                if first > 0:
                    good[kk] = trial[row, first - 1]
                if first < points:
                    bad[kk], t_bad[kk] = trial[row, first], t[row, first]
            if progress:
                width = np.max(np.abs(bad - good)[open_])
                lost = int(failed[open_].sum())
                progress(f"t_end = {self.t_end:g}: round {self.rounds}, {open_.size} open "
                         f"bracket(s), widest {width:.3g}"
                         + (f", {lost} stopped by a solver failure" if lost else ""))

    def bracket(self, parameter: str, run: _Runs) -> ThresholdBracket:
        number = self.bracketed & ~self.failed
        nan = np.where(number, 0.0, np.nan)
        return ThresholdBracket(parameter, float(self.t_end), self.good + nan, self.bad + nan,
                                self.bracketed.copy(), np.where(number, self.t_bad, np.nan),
                                self.rounds, self.evaluations, self.failed.copy(),
                                self.reason.copy(), *run.arrays())


def converged_critical_values(system: CompiledSystem, params, parameter: str, lower, upper, x0,
                              *, end_time: float, max_end_time: float, convergence: float,
                              tolerance, factor: float = 2.0, points: int | None = None,
                              rtol: float = 1e-10, atol: float = 1e-12,
                              max_steps: int = DEFAULT_MAX_STEPS, direction=None,
                              progress: Callable[[str], None] | None = None) -> ThresholdLadder:
    """:func:`critical_values` at ``end_time``, ``factor·end_time``, … until converged.

    Problem k has converged at rung i when its critical value moved by at most
    ``convergence·|critical| + tolerance_k`` from rung i − 1; the ladder stops when all
    have, or when the next end time would exceed ``max_end_time``.
    ``end_time_used[k]`` is the first end time at which problem k had converged (NaN if
    it never did).  A rung on which problem k is NaN (no change in the bracket, or a
    solver failure) neither converges it nor narrows its next bracket.  ``direction``
    as for :func:`critical_values`.

    Each rung starts from the last (module notes): a problem that has converged is not
    run again (its entries on later rungs are those of the rung at which it converged);
    one with a bracket keeps its divergent end, which diverges by the longer end time
    too, and first runs its bounded end, stepping away from the divergent end only while
    that diverges (:meth:`_Search.expand`); one without searches its whole bracket again.
    """
    if not (0 < end_time <= max_end_time):
        raise ValueError(f"end_time = {end_time!r}: must be in (0, max_end_time = {max_end_time}]")
    if not factor > 1:
        raise ValueError(f"factor = {factor!r}: must be > 1")
    problems = _Problems.of(system, params, parameter, lower, upper, x0, tolerance, points,
                            direction, None)
    k, tol = problems.k, problems.tol
    rungs: list[ThresholdBracket] = []
    t = float(end_time)
    converged = np.zeros(k, bool)
    used = np.full(k, np.nan)
    while True:
        run = problems.runs(system, parameter, t, rtol, atol, max_steps)
        search = _Search(k, t)
        if not rungs:
            search.check_ends(run, np.arange(k), problems.lo, problems.hi)
        else:
            prev = rungs[-1]
            ok = prev.bracketed & ~prev.failed
            carry = np.flatnonzero(converged)
            search.carry(prev, carry)
            again = np.flatnonzero(~converged & ~ok)
            search.check_ends(run, again, problems.lo[again], problems.hi[again])
            warm = np.flatnonzero(~converged & ok)
            # The end of the original bracket on the side where the motion stays bounded.
            limit = np.where(prev.divergent_side > prev.bounded_side, problems.lo, problems.hi)
            search.expand(run, warm, prev.bounded_side[warm], prev.divergent_side[warm],
                          prev.t_diverged[warm], limit[warm], tol[warm])
        search.narrow(run, tol, problems.points, progress)
        rung = search.bracket(parameter, run)
        if rungs:
            moved = np.abs(rung.critical - rungs[-1].critical)
            now = (moved <= convergence * np.abs(rung.critical) + tol) & ~converged
            used[now] = t
            converged |= now
        rungs.append(rung)
        if converged.all() or t * factor > max_end_time * (1 + 1e-12):
            break
        t *= factor
    return ThresholdLadder(rungs, converged, used)
