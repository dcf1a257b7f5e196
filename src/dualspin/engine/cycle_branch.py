r"""A branch of cycles as a result: its points, folds and stability changes.

:class:`CycleBranch` holds the ``K`` cycles of a continuation from a Hopf point in
arclength order (parameter in its own units, period in the system's time units,
amplitudes in the state's units, complex Floquet multipliers), with the folds of
cycles (:class:`CycleFold`) and the stability changes found between neighbours and
the reason it stopped.  :func:`cycle_fold` tells whether a step of the continuation
passed a fold and where, :func:`stability_change` whether a multiplier crossed the
unit circle between two cycles and how, :func:`assemble_branch` stacks the cycles.
Nothing here raises: a fold that cannot be located is taken at the nearer end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from operator import attrgetter
from typing import Any, NamedTuple

import numpy as np

from .cycle_arclength import ArclengthStep, CycleProblem, locate_fold
from .hopf import HopfPoint
from .shooting import PeriodicOrbit, sample_orbit
from .system import System

__all__ = ["CycleFold", "CycleBranch", "cycle_fold", "stability_change", "assemble_branch",
           "STOP_REASONS"]

STOP_REASONS = ("steps", "parameter_bounds", "period", "amplitude", "divergence",
                "collapsed", "inaccurate", "shooting_failed")


class CycleFold(NamedTuple):
    """A fold (limit point) of cycles: the branch turns back in the parameter."""

    parameter: float
    period: float
    amplitude: np.ndarray


@dataclass(frozen=True)
class CycleBranch:
    """Cycles continued from a Hopf point, ``K`` points in arclength order.

    Attributes
    ----------
    name:
        Continuation parameter.
    parameter, period:
        ``(K,)``.
    state0:
        ``(K, n)`` point of each orbit (on the phase section of its predecessor).
    amplitude:
        ``(K, n)`` half peak-to-peak amplitudes.
    multipliers:
        ``(K, n)`` complex Floquet multipliers by decreasing modulus.
    stable:
        ``(K,)`` orbital stability (all non-trivial ``|μ| < 1``).
    arclength:
        ``(K,)`` pseudo-arclength in the scaled variables, from the Hopf point.
    folds:
        Folds of cycles found (refined to the zero of ``dμ/ds``).
    stability_changes:
        ``(parameter, kind)`` where the number of non-trivial multipliers outside
        the unit circle changes; ``kind`` is ``"fold"`` (a real multiplier through
        +1), ``"period-doubling"`` (through −1) or ``"torus"`` (a complex pair);
        the parameter is interpolated in ``log|μ|``.
    stop_reason:
        One of :data:`STOP_REASONS`; ``stop_message`` says more.
    hopf:
        The Hopf point the branch was started from.
    """

    name: str
    parameter: np.ndarray
    period: np.ndarray
    state0: np.ndarray
    amplitude: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    arclength: np.ndarray
    folds: list[CycleFold]
    stability_changes: list[tuple[float, str]]
    stop_reason: str
    stop_message: str
    hopf: HopfPoint
    system: System = field(repr=False, compare=False)
    params: Any = field(repr=False, compare=False)

    def __len__(self) -> int:
        return int(self.parameter.size)

    def sample(self, k: int, num: int = 200) -> tuple[np.ndarray, np.ndarray]:
        """Times and states over one period of cycle ``k``."""
        p = self.system.with_parameter(self.params, self.name, float(self.parameter[k]))
        return sample_orbit(self.system, p, self.state0[k], float(self.period[k]), num)


def cycle_fold(problem: CycleProblem, v_k: np.ndarray, t_k: np.ndarray, h: float,
               step: ArclengthStep, previous: PeriodicOrbit,
               orbit: PeriodicOrbit) -> CycleFold | None:
    """The fold of cycles inside the step of arclength ``h`` from ``v_k``, or ``None``.

    A fold is there when the ``μ``-component of the tangent changes sign between ``t_k``
    and the step's (an :class:`~dualspin.engine.cycle_arclength.ArclengthStep`); it is
    located by :func:`~dualspin.engine.cycle_arclength.locate_fold`, or, where that
    fails, taken at the end nearer the turning point (of ``previous`` and ``orbit``,
    the larger ``μ`` when ``μ`` was increasing).
    """
    g0, g1 = t_k[-1], step.tangent[-1]
    if not g0 * g1 < 0:
        return None
    fold = locate_fold(problem, v_k, t_k, h, step.x_ref, step.f_ref, g0, g1)
    if fold is None:
        pick = max if g0 > 0 else min  # μ was increasing: the fold is a maximum of μ
        fold = pick((previous, orbit), key=attrgetter("parameter"))
    return CycleFold(fold.parameter, fold.period, fold.amplitude)


def _unstable(orbit: PeriodicOrbit) -> int:
    return int(np.sum(np.abs(orbit.nontrivial_multipliers) > 1.0))


def stability_change(a: PeriodicOrbit, b: PeriodicOrbit) -> tuple[float, str] | None:
    """Where and how a multiplier crossed the unit circle between orbits ``a`` and ``b``.

    ``None`` when both have as many non-trivial multipliers outside the circle.
    Otherwise the crossing multiplier is that of ``b`` nearest the circle, matched to
    the nearest of ``a``; the parameter is interpolated linearly in ``log|μ|`` to
    ``|μ| = 1``, and the kind is ``"torus"`` (complex), ``"fold"`` (real, > 0) or
    ``"period-doubling"`` (real, < 0).
    """
    if _unstable(a) == _unstable(b):
        return None
    mb = b.nontrivial_multipliers
    ma = a.nontrivial_multipliers
    j = int(np.argmin(np.abs(np.log(np.abs(mb)))))
    m_b = mb[j]
    m_a = ma[int(np.argmin(np.abs(ma - m_b)))]
    la, lb = math.log(abs(m_a)), math.log(abs(m_b))
    w = -la / (lb - la) if lb != la else 0.5
    mu = a.parameter + w * (b.parameter - a.parameter)
    if abs(m_b.imag) > 1e-6 * abs(m_b):
        kind = "torus"
    else:
        kind = "fold" if m_b.real > 0 else "period-doubling"
    return float(mu), kind


def assemble_branch(problem: CycleProblem, hopf: HopfPoint, orbits: list[PeriodicOrbit],
                    arclength: list[float], folds: list[CycleFold],
                    changes: list[tuple[float, str]], stop: tuple[str, str]) -> CycleBranch:
    """The :class:`CycleBranch` of the ``K`` orbits in arclength order, stacked per field."""
    return CycleBranch(
        name=problem.name,
        parameter=np.array([o.parameter for o in orbits]),
        period=np.array([o.period for o in orbits]),
        state0=np.array([o.x0 for o in orbits]),
        amplitude=np.array([o.amplitude for o in orbits]),
        multipliers=np.array([o.multipliers for o in orbits]),
        stable=np.array([o.stable for o in orbits]),
        arclength=np.array(arclength),
        folds=folds, stability_changes=changes, stop_reason=stop[0], stop_message=stop[1],
        hopf=hopf, system=problem.system, params=problem.params)
