r"""Phase trajectory projection sequences over one parameter, refined where they change.

For each value μ_k of a parameter, the trajectory from a fixed initial state is
integrated to ``t_end``; the part before ``transient`` is dropped and one state
component x_j is sampled every ``sample_interval`` (a stroboscopic map of the
autonomous flow).  Listing the samples against μ gives the sequence diagram.

Each value is put in one of four classes:

* ``SETTLED`` — the sampled projection spans at most ``2·settle_tolerance``: the
  motion has come to a point (an equilibrium) within the window;
* ``OSCILLATING`` — it is bounded but spans more: its amplitude is half the range;
* ``DIVERGED`` — the integrator's divergence stop fired before ``t_end`` (bound
  crossed or non-finite state); the time is kept;
* ``FAILED`` — the solver could not continue with a finite state inside the bound
  (step size underflow, or ``max_steps`` step attempts); the time and the cause are
  kept.  Nothing is known of the motion after the stop, so a failure is never
  counted as divergent (nor as bounded) motion.

Wherever two neighbouring values fall in different classes among settled,
oscillating and diverged, points are inserted between them (``points_per_round``
at a time, so that one batched call serves every bracket at once) until every such
bracket is at most ``refine_tolerance`` wide: the automated form of "observe the
sequence, narrow the interval, reduce the step".  A change to or from ``FAILED`` is
reported among the transitions but never refined: it marks where the solver, under
its settings, stopped coping, not a change of the motion, and bisecting it would
spend integrations on a boundary of the solver.

A Poincaré variant records x_j where the trajectory crosses a section
``s(x, p) = 0`` (located on the dense output by the batch integrator).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import outcomes
from .batch import CompiledSystem, integrate_batch
from .outcomes import DEFAULT_MAX_STEPS, failure_causes

__all__ = ["SETTLED", "OSCILLATING", "DIVERGED", "FAILED", "STATUS_MEANINGS", "Transition",
           "ProjectionSequence", "projection_sequence", "classify_projection"]

SETTLED, OSCILLATING, DIVERGED, FAILED = 0, 1, 2, 3
STATUS_MEANINGS = ("settled", "oscillating", "diverged", "failed")


@dataclass(frozen=True)
class Transition:
    """The class changes from ``from_status`` at ``lower`` to ``to_status`` at ``upper``."""

    lower: float
    upper: float
    from_status: int
    to_status: int

    @property
    def width(self) -> float:
        return self.upper - self.lower

    @property
    def involves_failure(self) -> bool:
        """Whether one side is a solver failure (such a change is reported, not refined)."""
        return FAILED in (self.from_status, self.to_status)


@dataclass(frozen=True)
class ProjectionSequence:
    """A refined projection sequence; arrays are indexed by ascending parameter value."""

    parameter: str
    component: int
    values: np.ndarray        # (V,)
    sample_time: np.ndarray   # (S,) [time units of the system]
    projection: np.ndarray    # (V, S) component j at the sample times, NaN after a stop
    section: np.ndarray       # (V, C) component j at section crossings, NaN padded
    status: np.ndarray        # (V,) int8 class: SETTLED, OSCILLATING, DIVERGED or FAILED
    amplitude: np.ndarray     # (V,) half-range of the projection (samples before a stop)
    centre: np.ndarray        # (V,) mid-range of the projection (samples before a stop)
    t_diverged: np.ndarray    # (V,) time of divergence; NaN unless DIVERGED
    transitions: tuple[Transition, ...]
    rounds: int               # refinement rounds used
    refined: bool             # every change among settled/oscillating/diverged is within
                              # the tolerance (changes to or from FAILED are never refined)
    t_stop: np.ndarray        # (V,) time the integration stopped (divergence or failure);
                              # NaN where it reached t_end
    failure: np.ndarray       # (V,) object: cause of a solver failure ("max_steps" or
                              # "step size underflow"); "" unless FAILED

    def transitions_between(self, a: int, b: int) -> list[Transition]:
        """The transitions between classes ``a`` and ``b``, in either direction."""
        return [t for t in self.transitions if {t.from_status, t.to_status} == {a, b}]


def classify_projection(projection: np.ndarray, diverged: np.ndarray, settle_tolerance: float,
                        failed: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Class, amplitude (half-range) and centre (mid-range) of sampled projections.

    ``projection`` has shape (V, S); ``diverged`` (V,) bool, True where the divergence
    stop fired; ``failed`` (V,) bool, True where the solver failed (None: nowhere).
    A failure is ``FAILED`` whatever its samples show; a value without any finite
    sample that did not fail is ``DIVERGED`` (it stopped before the window).
    """
    with warnings.catch_warnings():     # a trajectory stopped before the window: all NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        hi, lo = np.nanmax(projection, axis=1), np.nanmin(projection, axis=1)
    amplitude, centre = (hi - lo) / 2.0, (hi + lo) / 2.0
    failed = np.zeros(amplitude.shape, bool) if failed is None else np.asarray(failed, bool)
    status = np.where(amplitude <= settle_tolerance, SETTLED, OSCILLATING).astype(np.int8)
    status[(np.asarray(diverged, bool) | ~np.isfinite(amplitude)) & ~failed] = DIVERGED
    status[failed] = FAILED
    return status, amplitude, centre


def _transitions(values: np.ndarray, status: np.ndarray) -> list[Transition]:
    change = np.flatnonzero(status[1:] != status[:-1])
    return [Transition(float(values[k]), float(values[k + 1]), int(status[k]), int(status[k + 1]))
            for k in change]


def projection_sequence(system: CompiledSystem, params, parameter: str, values, x0, *,
                        component: int | str, t_end: float, transient: float,
                        sample_interval: float, settle_tolerance: float,
                        refine_tolerance: float | None = None, points_per_round: int = 3,
                        max_points: int = 4000, section: Any = None, section_direction: int = 1,
                        max_crossings: int = 0, rtol: float = 1e-10, atol: float = 1e-12,
                        max_steps: int = DEFAULT_MAX_STEPS,
                        progress: Callable[[str], None] | None = None) -> ProjectionSequence:
    """The projection sequence of ``component`` over ``parameter`` = ``values``.

    ``params`` is the base parameter vector (m,); its entry ``parameter`` is replaced
    by each value.  ``settle_tolerance`` and the projection are in the component's
    units.  With ``refine_tolerance`` set, class changes among settled, oscillating
    and diverged are bracketed down to that width (at most ``max_points`` values in
    all; ``refined`` tells whether it sufficed); changes to or from ``FAILED`` are
    kept as they are.  ``max_steps`` bounds the step attempts of each trajectory.
    """
    base = np.asarray(params, dtype=float)
    if base.shape != (system.n_parameters,):
        raise ValueError(f"params has shape {base.shape}; the system has "
                         f"{system.n_parameters} parameters {system.parameter_names}")
    index = system.parameter_index(parameter)
    j = component if isinstance(component, int) else system.index(component)
    if not 0 <= j < system.dimension:
        raise ValueError(f"component = {component!r}: must be one of {system.state_names}")
    values = np.unique(np.asarray(values, dtype=float))
    if values.size < 2 or not np.all(np.isfinite(values)):
        raise ValueError("values must hold at least two distinct finite numbers")
    if refine_tolerance is not None and not refine_tolerance > 0:
        raise ValueError(f"refine_tolerance = {refine_tolerance!r}: must be > 0")
    if not (isinstance(points_per_round, int) and points_per_round >= 1):
        raise ValueError(f"points_per_round = {points_per_round!r}: must be an integer >= 1")
    if not settle_tolerance > 0:
        raise ValueError(f"settle_tolerance = {settle_tolerance!r}: must be > 0")

    def run(vals: np.ndarray):
        p = np.tile(base, (vals.size, 1))
        p[:, index] = vals
        sol = integrate_batch(system, p, x0, t_end, sample_interval=sample_interval,
                              transient=transient, section=section,
                              section_direction=section_direction, max_crossings=max_crossings,
                              rtol=rtol, atol=atol, max_steps=max_steps)
        proj = sol.samples[:, :, j]
        sec = (sol.crossing_state[:, :, j] if max_crossings
               else np.full((vals.size, 0), np.nan))
        tstop = np.where(sol.status != outcomes.REACHED_END, sol.final_time, np.nan)
        return sol.sample_time, proj, sec, sol.status, tstop, failure_causes(sol, max_steps)

    sample_time, proj, sec, stop, tstop, cause = run(values)
    rounds, refined = 0, refine_tolerance is None
    while refine_tolerance is not None:
        status, _, _ = classify_projection(proj, stop == outcomes.DIVERGED, settle_tolerance,
                                           stop == outcomes.FAILED)
        wide = [t for t in _transitions(values, status)
                if not t.involves_failure and t.width > refine_tolerance * (1 + 1e-9)]
        if not wide:
            refined = True
            break
        new = np.concatenate([np.linspace(t.lower, t.upper, points_per_round + 2)[1:-1]
                              for t in wide])
        new = np.setdiff1d(new, values)     # brackets as narrow as floating point allows
        if new.size == 0:
            break
        if values.size + new.size > max_points:
            break
        rounds += 1
        if progress:
            progress(f"refinement round {rounds}: {len(wide)} bracket(s), widest "
                     f"{max(t.width for t in wide):.3g}")
        _, p2, s2, st2, t2, c2 = run(new)
        values = np.concatenate([values, new])
        order = np.argsort(values, kind="stable")
        values = values[order]
        proj = np.concatenate([proj, p2])[order]
        sec = np.concatenate([sec, s2])[order]
        stop = np.concatenate([stop, st2])[order]
        tstop = np.concatenate([tstop, t2])[order]
        cause = np.concatenate([cause, c2])[order]
    status, amplitude, centre = classify_projection(proj, stop == outcomes.DIVERGED,
                                                    settle_tolerance, stop == outcomes.FAILED)
    tdiv = np.where(status == DIVERGED, tstop, np.nan)
    return ProjectionSequence(parameter, j, values, sample_time, proj, sec, status, amplitude,
                              centre, tdiv, tuple(_transitions(values, status)), rounds, refined,
                              tstop, cause)
