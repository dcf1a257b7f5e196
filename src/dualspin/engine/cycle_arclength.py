r"""Pseudo-arclength steps along a branch of cycles: predictor, corrector, step control, folds.

The unknowns of a cycle of ``x' = f(x, μ)`` are ``u = (x0, T, μ)`` (``n + 2`` numbers:
a point of the orbit in the state's units, the period in the system's time units, the
parameter in its own), scaled to ``v = u / s = (x0/s_x, T/T_H, μ/s_μ)`` so that a unit
step means as much in each.  A cycle is a zero of the ``n + 1`` equations

.. math:: R(v) = \begin{pmatrix} φ_T(x_0; μ) − x_0 \\ ⟨f_{ref}, x_0 − x_{ref}⟩
          \end{pmatrix},

periodicity and the phase condition on the previous cycle (``x_ref`` its point,
``f_ref`` the unit flow direction there), with the Jacobian

.. math:: G = \begin{pmatrix} M − I & f(φ_T(x_0)) & ∂φ_T/∂μ \\ f_{ref}^T & 0 & 0
          \end{pmatrix} \operatorname{diag}(s),

``M`` the monodromy and ``∂φ_T/∂μ`` from the parametric variational equation
(:func:`dualspin.engine.shooting.variational_flow`, ``∂f/∂μ`` by a central difference
of step ``10⁻⁶ s_μ``).  From a cycle ``v_k`` with unit tangent ``t_k`` (the kernel of
``G``), a step of arclength ``h`` is predicted at ``v_k + h t_k`` and corrected by
Newton's method on ``R(v) = 0``, ``⟨t_k, v − v_k⟩ = h`` (Keller's pseudo-arclength
condition), so the branch passes folds, where ``μ`` turns back.  A fold lies where the
``μ``-component of the tangent changes sign; it is located by Brent's method on the
arclength of the step.

A corrector that gives no cycle (an iterate with ``T ≤ 0`` or non-finite, a failed
integration, a singular matrix, no convergence) raises :class:`CorrectorFailure`;
the continuation retries with a shorter step.  References: Kuznetsov, *Elements of
Applied Bifurcation Theory*, 3rd ed. (Springer 2004), ch. 10; Doedel, Keller &
Kernévez, *Int. J. Bifurcation and Chaos* 1 (1991) 493 and 745.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import brentq

from .shooting import (AMPLITUDE_SAMPLES, PeriodicOrbit, ShootingError, VariationalFlow,
                       describe_orbit, period_grid, variational_flow)
from .system import System

__all__ = ["CorrectorFailure", "CycleProblem", "Correction", "ArclengthStep", "predict",
           "correct", "tangent", "arclength_step", "adapt_step", "locate_fold",
           "DIVERGENCE_SAMPLES", "GROWTH_ITERATIONS"]

#: Samples per period at which a continued cycle is checked against the divergence bound.
DIVERGENCE_SAMPLES = 64
#: A corrector that converges in at most this many iterations lets the next step grow.
GROWTH_ITERATIONS = 4


class CorrectorFailure(Exception):
    """The corrector gave no cycle from its prediction (the step is retried shorter)."""


class Correction(NamedTuple):
    """A converged corrector: the cycle ``v`` (scaled), the Jacobian ``G`` (n+1, n+2) of its
    last iterate, that iterate's flow and parameters, and the Newton iterations taken."""

    v: np.ndarray
    G: np.ndarray
    flow: VariationalFlow
    params: Any
    iterations: int


class ArclengthStep(NamedTuple):
    """A step from ``v_k``: its :class:`Correction`, the unit tangent there and the phase
    reference ``(x_ref, f_ref)`` taken at ``v_k``."""

    correction: Correction
    tangent: np.ndarray
    x_ref: np.ndarray
    f_ref: np.ndarray


@dataclass(frozen=True)
class CycleProblem:
    """The cycles of ``system`` in the parameter ``name``, in the scaled variables.

    ``scale`` is ``s = (s_x, …, s_x, T_H, s_μ)`` (n + 2,), ``dmu`` the step of the central
    difference ``∂f/∂μ``, ``tol`` the corrector's tolerance on the scaled Newton step
    and ``max_newton`` its iterations.
    """

    system: System
    params: Any
    name: str
    scale: np.ndarray
    dmu: float
    tol: float
    max_newton: int

    def params_at(self, mu: float) -> Any:
        """The parameters with ``name`` set to ``mu``."""
        return self.system.with_parameter(self.params, self.name, mu)

    def residual(self, v: np.ndarray, x_ref: np.ndarray, f_ref: np.ndarray):
        """``(R, G, flow, p_μ)`` at ``v``: the residual ``R`` (n+1,) of periodicity and phase,
        its Jacobian ``G`` (n+1, n+2) in ``v``, the flow (states saved for the amplitude
        and the divergence check over this iterate's period) and the parameters.
        Raises :class:`CorrectorFailure` for an inadmissible iterate or a failed flow."""
        n = self.system.dimension
        u = v * self.scale
        x, T, mu = u[:n], u[n], u[n + 1]
        if not (T > 0 and np.all(np.isfinite(u))):
            raise CorrectorFailure(f"non-admissible iterate (T = {T:.6g})")
        pm = self.params_at(mu)
        try:
            fl = variational_flow(self.system, pm, x, T,
                                  param=(self.params_at(mu + self.dmu),
                                         self.params_at(mu - self.dmu), self.dmu),
                                  times=np.concatenate([period_grid(T, AMPLITUDE_SAMPLES),
                                                        period_grid(T, DIVERGENCE_SAMPLES)]))
        except (ShootingError, ValueError) as exc:
            raise CorrectorFailure(str(exc)) from exc
        R = np.concatenate([fl.xT - x, [f_ref @ (x - x_ref)]])
        G = np.zeros((n + 1, n + 2))
        G[:n, :n] = fl.M - np.eye(n)
        G[:n, n] = self.system.rhs(fl.xT, pm)
        G[:n, n + 1] = fl.dmu
        G[n, :n] = f_ref
        return R, G * self.scale[None, :], fl, pm

    def phase_reference(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(x_ref, f_ref)`` of the cycle ``v``: its point and unit flow direction there."""
        n = self.system.dimension
        u = v * self.scale
        f = np.asarray(self.system.rhs(u[:n], self.params_at(u[n + 1])), float)
        return u[:n], f / np.linalg.norm(f)

    def orbit(self, v: np.ndarray, flow: VariationalFlow, params: Any) -> PeriodicOrbit:
        """The :class:`~dualspin.engine.shooting.PeriodicOrbit` of a corrected ``v``; ``M`` and
        the saved states belong to the last Newton iterate, within ``tol`` of ``v``."""
        n = self.system.dimension
        u = v * self.scale
        return describe_orbit(self.system, params, u[:n], u[n], flow.M,
                              flow.saved[:AMPLITUDE_SAMPLES + 1], flow.xT, u[n + 1])

    def divergence_states(self, flow: VariationalFlow) -> np.ndarray:
        """The ``DIVERGENCE_SAMPLES + 1`` states over one period that ``residual`` saved."""
        return flow.saved[AMPLITUDE_SAMPLES + 1:]


def predict(v: np.ndarray, t: np.ndarray, h: float) -> np.ndarray:
    """The predictor ``v + h t``: a step of arclength ``h`` along the unit tangent ``t``."""
    return v + h * t


def correct(problem: CycleProblem, v_pred: np.ndarray, v_base: np.ndarray, t_base: np.ndarray,
            sigma: float, x_ref: np.ndarray, f_ref: np.ndarray) -> Correction:
    """Newton's method from ``v_pred`` on ``R(v) = 0``, ``⟨t_base, v − v_base⟩ = σ``.

    Each iteration solves ``[G; t_baseᵀ] Δv = −(R, ⟨t_base, v − v_base⟩ − σ)``; converged
    when ``‖Δv‖∞ ≤ tol``.  Raises :class:`CorrectorFailure` when the matrix is singular,
    an iterate is inadmissible or the flow fails, or after ``max_newton`` iterations.
    """
    v = v_pred.copy()
    for it in range(1, problem.max_newton + 1):
        R, G, fl, pm = problem.residual(v, x_ref, f_ref)
        F = np.concatenate([R, [t_base @ (v - v_base) - sigma]])
        try:
            d = np.linalg.solve(np.vstack([G, t_base]), -F)
        except np.linalg.LinAlgError as exc:
            raise CorrectorFailure("singular corrector matrix") from exc
        v = v + d
        if np.max(np.abs(d)) <= problem.tol:
            return Correction(v, G, fl, pm, it)
    raise CorrectorFailure(f"corrector did not converge in {problem.max_newton} iterations")


def tangent(G: np.ndarray, t_prev: np.ndarray) -> np.ndarray:
    """The unit tangent: ``t`` with ``G t = 0`` and ``⟨t_prev, t⟩ > 0``.

    Solves ``[G; t_prevᵀ] t = (0, …, 0, 1)`` and normalises, so the branch keeps its
    direction through a fold.  Raises :class:`numpy.linalg.LinAlgError` when the
    bordered matrix is singular.
    """
    rhs = np.zeros(G.shape[1])
    rhs[-1] = 1.0
    t = np.linalg.solve(np.vstack([G, t_prev]), rhs)
    return t / np.linalg.norm(t)


def arclength_step(problem: CycleProblem, v_k: np.ndarray, t_k: np.ndarray, h: float,
                   cos_turn: float) -> ArclengthStep:
    """One step of arclength ``h`` from the cycle ``v_k`` with unit tangent ``t_k``.

    The phase reference is the cycle ``v_k``; predictor :func:`predict`, corrector
    :func:`correct` with ``σ = h``, new tangent :func:`tangent`.  Raises
    :class:`CorrectorFailure` when the corrector fails or the tangent turns by more
    than ``arccos(cos_turn)`` (the step jumped), :class:`numpy.linalg.LinAlgError` when
    the tangent is not defined.
    """
    x_ref, f_ref = problem.phase_reference(v_k)
    c = correct(problem, predict(v_k, t_k, h), v_k, t_k, h, x_ref, f_ref)
    t_new = tangent(c.G, t_k)
    if t_new @ t_k < cos_turn:
        raise CorrectorFailure(f"tangent turned by "
                               f"{math.degrees(math.acos(min(1.0, t_new @ t_k))):.1f}°")
    return ArclengthStep(c, t_new, x_ref, f_ref)


def adapt_step(h: float, iterations: int | None, h_min: float, h_max: float) -> float | None:
    """The next arclength step after a step of ``h``.

    ``iterations`` is what the corrector took, ``None`` when it failed.  After a
    failure the step is halved, and ``None`` returned once ``h/2 < h_min`` (the
    continuation gives up); after at most :data:`GROWTH_ITERATIONS` iterations it grows
    to ``min(1.5 h, h_max)``; otherwise it is kept.
    """
    if iterations is None:
        h = h / 2.0
        return None if h < h_min else h
    if iterations <= GROWTH_ITERATIONS:
        return min(1.5 * h, h_max)
    return h


class _TangentParameter:
    """``σ ↦ t_μ(σ)``: the ``μ``-component of the tangent at the cycle corrected at arclength
    ``σ`` along the step from ``v_base``, with the known ends ``t_μ(0) = g0``, ``t_μ(h) = g1``;
    each corrected cycle is kept in ``cycles[σ]``."""

    def __init__(self, problem: CycleProblem, v_base, t_base, h: float, x_ref, f_ref,
                 g0: float, g1: float):
        self.problem, self.v_base, self.t_base, self.h = problem, v_base, t_base, h
        self.x_ref, self.f_ref, self.g0, self.g1 = x_ref, f_ref, g0, g1
        self.cycles: dict[float, Correction] = {}

    def __call__(self, sig: float) -> float:
        if sig == 0.0:
            return self.g0
        if sig == self.h:
            return self.g1
        c = correct(self.problem, predict(self.v_base, self.t_base, sig), self.v_base,
                    self.t_base, sig, self.x_ref, self.f_ref)
        t = tangent(c.G, self.t_base)
        self.cycles[sig] = c
        return t[-1]


def locate_fold(problem: CycleProblem, v_base: np.ndarray, t_base: np.ndarray, h: float,
                x_ref: np.ndarray, f_ref: np.ndarray, g0: float,
                g1: float) -> PeriodicOrbit | None:
    """The cycle at the fold inside a step of arclength ``h`` from ``v_base``, or ``None``.

    ``g0`` and ``g1`` are the ``μ``-components of the tangent at the two ends, of
    opposite signs.  The fold is the zero of ``σ ↦ t_μ(σ)`` on ``(0, h)``, each value
    from a corrector on ``⟨t_base, v − v_base⟩ = σ``, found by Brent's method to
    ``10⁻¹⁰ h``.  ``None`` when a corrector fails or Brent's method does not converge.
    """
    g = _TangentParameter(problem, v_base, t_base, h, x_ref, f_ref, g0, g1)
    try:
        sig = brentq(g, 0.0, h, xtol=1e-10 * h, maxiter=60)
        if sig not in g.cycles:
            sig = min(max(sig, 1e-9 * h), (1.0 - 1e-9) * h)
            g(sig)
        c = g.cycles[sig]
        return problem.orbit(c.v, c.flow, c.params)
    except (CorrectorFailure, ValueError, RuntimeError):
        return None
