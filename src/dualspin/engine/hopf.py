r"""Hopf bifurcations of equilibria along a branch, with their first Lyapunov coefficient.

Detection
    Along an equilibrium branch ``x*(μ)`` the eigenvalues of ``J(x*(μ), μ)`` are
    *tracked by continuity* (each eigenvalue is matched to the nearest one at the
    next parameter value, predicted by linear extrapolation), so that two complex
    pairs crossing the imaginary axis close to each other keep their identity.  A
    Hopf point is where the real part of the upper member (``Im λ > 0``) of a
    tracked pair passes through zero.  At each grid value ``Re λ`` is given a sign,
    zero when ``|Re λ| ≤ 10⁻¹²·max|λ|`` (on the axis within rounding):

    * opposite signs at two neighbouring values: a Hopf point between them, refined
      by Brent's method on ``μ ↦ Re λ(μ)``, every evaluation solving for the
      equilibrium by Newton;
    * a run of zeros with opposite signs on either side, or a run that reaches the
      first or the last grid value: one Hopf point at the grid value of the run
      where ``|Re λ|`` is smallest (a run with the same sign on both sides is a
      tangency, not a crossing, and the whole branch on the axis is no crossing).

    So a Hopf point that lies exactly on a grid value, the first and the last
    included, is found once.

Crossing speed
    ``d Re λ/dμ`` by a central difference, or by a second-order one-sided difference
    into the grid (the bracket) at its ends, so that no parameter outside the
    values asked for is evaluated.

First Lyapunov coefficient
    Kuznetsov's formula with ``⟨q, q⟩ = 1``, ``⟨p, q⟩ = 1``, its error estimate and
    the degenerate points where it is refused: see :mod:`dualspin.engine.lyapunov`.
    With the normal form ``ż = (β + iω) z + c_1 z|z|²``, ``l_1 = Re c_1 / ω``,
    ``β = Re λ(μ)`` and ``x ≈ x_H + 2 Re(z q)``, a cycle exists to leading order where
    ``β / l_1 < 0``, of radius ``ρ² = −β / (ω l_1)`` and component amplitudes
    ``2 ρ |q_i|`` (:meth:`HopfPoint.predicted_amplitude`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from .checks import finite_grid, finite_number, finite_state, positive_number, whole_number
from .equilibria import (ContinuationError, EquilibriumBranch, NewtonError, continue_equilibrium,
                         newton_equilibrium)
from .lyapunov import HopfError, first_lyapunov_coefficient, hopf_eigenvectors, lyapunov_coefficient
from .stability import sorted_eigenvalues
from .system import System

__all__ = ["HopfError", "HopfPoint", "eigenvalues_along_branch", "track_eigenvalues",
           "detect_hopf", "hopf_points_on_branch", "refine_hopf", "first_lyapunov_coefficient",
           "CRITICALITIES", "GRID_ZERO"]

CRITICALITIES = ("supercritical", "subcritical", "degenerate")

#: ``|Re λ| ≤ GRID_ZERO·max|λ|`` at a grid value counts as on the imaginary axis.
GRID_ZERO = 1e-12


@dataclass(frozen=True)
class HopfPoint:
    """A Hopf point ``(μ_H, x_H)`` of an equilibrium branch.

    Attributes
    ----------
    parameter:
        Name of the continuation parameter ``μ``.
    value:
        ``μ_H``.
    state:
        Equilibrium ``x_H``, shape ``(n,)``.
    omega:
        Frequency ``ω = Im λ(μ_H) > 0`` [rad per time unit of the system].
    crossing_speed:
        ``d Re λ / dμ`` at ``μ_H`` (transversality: must be non-zero).
    l1:
        First Lyapunov coefficient with ``⟨q, q⟩ = 1``, ``⟨p, q⟩ = 1`` (see
        :mod:`dualspin.engine.lyapunov`); NaN when not computed.
    l1_error:
        Upper estimate of the error of ``l1``: finite-difference truncation and
        rounding, the linear solves and the eigen-decomposition
        (:mod:`dualspin.engine.lyapunov`); ``|l1| > l1_error`` always, a point where
        it is not being refused as a Bautin point.
    criticality:
        ``"supercritical"`` (``l1 < 0``: stable cycles on the side where the
        equilibrium is unstable), ``"subcritical"`` (``l1 > 0``: unstable cycles on
        the side where it is stable), or ``"degenerate"`` when ``l1`` was not
        computed (``lyapunov=False``), so that the normal form does not tell.
    eigenvector:
        ``q``, ``A q = iω q``, ``⟨q, q⟩ = 1``, ``Re q ⊥ Im q``, shape ``(n,)`` complex.
    adjoint:
        ``p``, ``Aᵀ p = −iω p``, ``⟨p, q⟩ = 1``, shape ``(n,)`` complex.
    """

    parameter: str
    value: float
    state: np.ndarray
    omega: float
    crossing_speed: float
    l1: float
    l1_error: float
    criticality: str
    eigenvector: np.ndarray
    adjoint: np.ndarray

    @property
    def period(self) -> float:
        """Period ``2π/ω`` of the infinitesimal cycle."""
        return 2.0 * math.pi / self.omega

    def normal_form_radius(self, value: float) -> float:
        """Leading-order radius ``ρ = sqrt(−β/(ω l1))``, ``β = (dRe λ/dμ)(μ − μ_H)``.

        NaN on the side of ``μ_H`` where no cycle exists (or if ``l1`` is zero).
        """
        beta = self.crossing_speed * (float(value) - self.value)
        if self.l1 == 0.0 or not np.isfinite(self.l1):
            return float("nan")
        r2 = -beta / (self.omega * self.l1)
        return math.sqrt(r2) if r2 >= 0 else float("nan")

    def predicted_amplitude(self, value: float) -> np.ndarray:
        """Leading-order half peak-to-peak amplitude ``2ρ|q_i|`` of each component."""
        return 2.0 * self.normal_form_radius(value) * np.abs(self.eigenvector)

    def predicted_parameter(self, radius: float) -> float:
        """Parameter at which the normal form has a cycle of radius ``ρ``."""
        return self.value - self.omega * self.l1 * radius**2 / self.crossing_speed


def eigenvalues_along_branch(system: System, branch: EquilibriumBranch, p: Any) -> np.ndarray:
    """Eigenvalues of the Jacobian at every point of ``branch``, shape ``(K, n)`` complex.

    Each row is ordered by :func:`~dualspin.engine.stability.sorted_eigenvalues`
    (decreasing imaginary part); use :func:`track_eigenvalues` to follow
    individual eigenvalues through the branch.
    """
    jac = np.stack([system.jacobian(np.asarray(x, float), system.with_parameter(p, branch.name, mu))
                    for mu, x in zip(branch.parameter, branch.state)])
    return sorted_eigenvalues(jac)


def track_eigenvalues(eigenvalues) -> np.ndarray:
    """Reorder the columns of ``eigenvalues`` (shape ``(K, n)``) so each follows one eigenvalue.

    Row ``k`` is matched to a prediction from the tracked rows before it (linear
    extrapolation from ``k−2, k−1``, constant for ``k = 1``) by the assignment
    minimising the total distance (Hungarian algorithm), which keeps two pairs
    apart when their frequencies or real parts cross between grid points as long
    as the grid resolves their motion.
    """
    ev = np.asarray(eigenvalues, dtype=complex)
    if ev.ndim != 2:
        raise ValueError(f"eigenvalues must have shape (K, n), got {ev.shape}")
    bad = np.argwhere(~np.isfinite(ev))
    if bad.size:
        k, j = (int(i) for i in bad[0])
        raise ValueError(f"eigenvalues[{k}, {j}] = {complex(ev[k, j])!r}: every eigenvalue must "
                         "be finite")
    out = np.empty_like(ev)
    out[0] = ev[0]
    for k in range(1, ev.shape[0]):
        pred = out[k - 1] if k == 1 else 2.0 * out[k - 1] - out[k - 2]
        _, col = linear_sum_assignment(np.abs(pred[:, None] - ev[k][None, :]))
        out[k] = ev[k][col]
    return out


def _crossings(column: np.ndarray, scale: np.ndarray) -> list[tuple[str, int]]:
    """Where ``Re`` of one tracked eigenvalue passes through zero (module docstring).

    ``column[k]`` is the eigenvalue at grid value ``k`` and ``scale[k]`` the largest
    ``|λ|`` there.  Returns ``("between", k)`` for a sign change between values ``k``
    and ``k + 1`` and ``("at", k)`` for a zero at value ``k``, only where the
    eigenvalue is the upper member of a complex pair.
    """
    K = column.size
    upper = column.imag > 0
    sign = np.where(np.abs(column.real) <= GRID_ZERO * scale, 0, np.sign(column.real))
    found: list[tuple[str, int]] = []
    k = 0
    while k < K:
        if not upper[k]:
            k += 1
            continue
        if sign[k] != 0:
            if k + 1 < K and upper[k + 1] and sign[k + 1] == -sign[k]:
                found.append(("between", k))
            k += 1
            continue
        end = k
        while end < K and upper[end] and sign[end] == 0:
            end += 1
        before = sign[k - 1] if k > 0 and upper[k - 1] else 0
        after = sign[end] if end < K and upper[end] else 0
        touches_end = k == 0 or end == K
        if (touches_end and not (k == 0 and end == K)) or before * after < 0:
            found.append(("at", k + int(np.argmin(np.abs(column[k:end].real)))))
        k = end
    return found


def detect_hopf(system: System, p: Any, name: str, values, x0, *, rtol: float = 1e-10,
                lyapunov: bool = True, fd_step: float | None = None,
                **newton_kw) -> list[HopfPoint]:
    """Hopf points of the equilibrium branch followed through ``values`` of ``name``.

    ``values`` must be finite, strictly monotone and fine enough that the tracked
    eigenvalues move less between grid points than their separation; ``x0`` is a
    guess for the equilibrium at ``values[0]``.  Each bracket with a sign change of
    ``Re λ`` of a complex pair is refined by :func:`refine_hopf` to
    ``|Δμ| ≤ rtol·max|μ|`` (the two pairs of a bracket where two cross are refined
    separately); a Hopf point on a grid value is taken there (module docstring).
    Returned in the order of ``values``.  A real eigenvalue changing sign (fold or
    branch point) is not a Hopf point and is ignored.  With ``lyapunov=True`` a
    degenerate Hopf point raises :class:`HopfError` (see
    :func:`~dualspin.engine.lyapunov.lyapunov_coefficient`).
    """
    _check_refinement(rtol, fd_step)
    branch = continue_equilibrium(system, p, name, finite_grid(values, "values"), x0,
                                  **newton_kw)
    return hopf_points_on_branch(system, p, branch, rtol=rtol, lyapunov=lyapunov,
                                 fd_step=fd_step, **newton_kw)


def _check_refinement(rtol: float, fd_step: float | None) -> None:
    # brentq is given rtol/10 and itself needs at least 4 eps.
    lo = 40 * np.finfo(float).eps
    if not (isinstance(rtol, (int, float, np.floating)) and lo <= rtol < 1):
        raise ValueError(f"rtol = {rtol!r}: must be a number in [{lo:.1e}, 1)")
    if fd_step is not None:
        positive_number(fd_step, "fd_step")


def hopf_points_on_branch(system: System, p: Any, branch: EquilibriumBranch,
                          eigenvalues=None, *, rtol: float = 1e-10, lyapunov: bool = True,
                          fd_step: float | None = None, **newton_kw) -> list[HopfPoint]:
    """The Hopf points of an equilibrium branch already followed (see :func:`detect_hopf`).

    ``eigenvalues`` (K, n) along the branch may be passed when they are at hand
    (:func:`eigenvalues_along_branch`); they are tracked here.
    """
    _check_refinement(rtol, fd_step)
    values = finite_grid(branch.parameter, "branch.parameter")
    raw = eigenvalues_along_branch(system, branch, p) if eigenvalues is None else eigenvalues
    ev = track_eigenvalues(raw)
    if ev.shape[0] != values.size:
        raise ValueError(f"eigenvalues has {ev.shape[0]} rows for {values.size} branch points")
    scale = np.max(np.abs(ev), axis=1)
    events = sorted((k, j, kind) for j in range(ev.shape[1])
                    for kind, k in _crossings(ev[:, j], scale))
    found = []
    for k, j, kind in events:
        if kind == "between":
            found.append(refine_hopf(
                system, p, branch.name, (values[k], values[k + 1]), branch.state[k],
                eigenvalue_guess=(ev[k, j], ev[k + 1, j]), rtol=rtol, samples=3,
                lyapunov=lyapunov, fd_step=fd_step, **newton_kw))
        else:
            found.append(_hopf_on_grid(system, p, branch.name, values, branch.state, ev[:, j], k,
                                       lyapunov, fd_step, newton_kw))
    return found


def refine_hopf(system: System, p: Any, name: str, bracket, x0, *,
                eigenvalue_guess: tuple[complex, complex] | None = None, rtol: float = 1e-10,
                samples: int = 9, lyapunov: bool = True, fd_step: float | None = None,
                **newton_kw) -> HopfPoint:
    """Refine a Hopf point of ``name`` inside ``bracket = (μ_a, μ_b)``.

    ``x0`` is a guess for the equilibrium at ``μ_a``.  The equilibrium is continued
    over ``samples`` equally spaced values of the bracket and the eigenvalues are
    tracked across them (:func:`track_eigenvalues`); the complex pair is the one
    whose real part passes through zero (module docstring: a zero on a sample,
    either end included, is taken there).  If several sign changes occur, pass
    ``eigenvalue_guess = (λ(μ_a), λ(μ_b))`` (upper members, ``Im λ > 0``) to choose
    the pair.  The root of ``Re λ(μ)`` is found by Brent's method to
    ``|Δμ| ≤ rtol·max(|μ_a|, |μ_b|)``; ``d Re λ/dμ`` by a difference inside the
    bracket; ``l1`` by Kuznetsov's formula (:mod:`dualspin.engine.lyapunov`) unless
    ``lyapunov=False`` (then ``l1`` is NaN and the criticality ``"degenerate"``).

    Raises :class:`ValueError` for a bracket without (or with several) crossings
    and :class:`HopfError` when the equilibrium is lost inside the bracket or, with
    ``lyapunov=True``, when the Hopf point is degenerate.
    """
    a, b = (finite_number(v, f"bracket[{i}] of {name!r}") for i, v in enumerate(bracket))
    if a == b:
        raise ValueError(f"bracket = {bracket!r}: must be two distinct finite values of {name!r}")
    _check_refinement(rtol, fd_step)
    samples = whole_number(samples, "samples", 2)
    finite_state(system, x0, "x0")
    if eigenvalue_guess is not None:
        guess = np.asarray(eigenvalue_guess, dtype=complex)
        if guess.shape != (2,) or not np.all(np.isfinite(guess)):
            raise ValueError(f"eigenvalue_guess = {eigenvalue_guess!r}: must be two finite "
                             "complex numbers (λ at μ_a and at μ_b)")
    grid = np.linspace(a, b, samples)
    try:
        branch = continue_equilibrium(system, p, name, grid, x0, **newton_kw)
    except (NewtonError, ContinuationError) as exc:
        raise HopfError(f"equilibrium lost over {name} in [{a:g}, {b:g}]: {exc}") from exc
    ev = track_eigenvalues(np.linalg.eigvals(np.stack([
        system.jacobian(x, system.with_parameter(p, name, mu))
        for mu, x in zip(grid, branch.state)])))
    if eigenvalue_guess is None:
        columns = range(ev.shape[1])
    else:
        columns = [int(np.argmin(np.abs(ev[0] - complex(eigenvalue_guess[0]))))]
    scale = np.max(np.abs(ev), axis=1)
    crossings = [(j, kind, k) for j in columns for kind, k in _crossings(ev[:, j], scale)]
    if not crossings:
        raise ValueError(f"no complex pair changes the sign of its real part for {name} in "
                         f"[{a:g}, {b:g}]")
    if len(crossings) > 1:
        raise ValueError(f"{len(crossings)} sign changes of Re λ of complex pairs for {name} in "
                         f"[{a:g}, {b:g}]: narrow the bracket or pass eigenvalue_guess")
    j, kind, k = crossings[0]
    if kind == "at":
        return _hopf_on_grid(system, p, name, grid, branch.state, ev[:, j], k, lyapunov,
                             fd_step, newton_kw)
    lo, hi = min(a, b), max(a, b)
    a, b = float(grid[k]), float(grid[k + 1])
    solve_at = _equilibrium_solver(system, p, name, (a, branch.state[k], complex(ev[k, j])),
                                   (b, branch.state[k + 1], complex(ev[k + 1, j])), newton_kw)
    scale_mu = max(abs(a), abs(b))
    mu_h = brentq(lambda m: solve_at(m)[1].real, a, b, xtol=0.1 * rtol * scale_mu,
                  rtol=0.1 * rtol, maxiter=200)
    h = max(1e-4 * abs(b - a), 1e-9 * max(1.0, abs(mu_h)))
    return _hopf_point(system, p, name, mu_h, solve_at, h, lo, hi, lyapunov, fd_step)


def _hopf_on_grid(system: System, p: Any, name: str, values: np.ndarray, states: np.ndarray,
                  column: np.ndarray, k: int, lyapunov: bool, fd_step: float | None,
                  newton_kw: dict) -> HopfPoint:
    """The Hopf point at grid value ``values[k]``, where ``Re λ`` is zero within rounding."""
    mu_h = float(values[k])
    anchor = (mu_h, np.asarray(states[k], float), complex(column[k]))
    solve_at = _equilibrium_solver(system, p, name, anchor, anchor, newton_kw)
    spacing = np.abs(np.diff(values))[max(k - 1, 0):k + 1]
    h = max(1e-4 * float(np.min(spacing)), 1e-9 * max(1.0, abs(mu_h)))
    return _hopf_point(system, p, name, mu_h, solve_at, h, float(np.min(values)),
                       float(np.max(values)), lyapunov, fd_step)


def _equilibrium_solver(system: System, p: Any, name: str, end_a, end_b, newton_kw: dict):
    """``μ ↦ (x*(μ), λ(μ))`` near the ends ``(μ, x, λ)`` of a sub-bracket (equal for one point).

    Newton starts from the linear interpolation of the ends' equilibria; the pair
    followed is the upper eigenvalue nearest the chord between the ends' eigenvalues.
    """
    a, xa, la = end_a
    b, xb, lb = end_b
    cache: dict[float, tuple[np.ndarray, complex]] = {a: (xa, la), b: (xb, lb)}

    def solve_at(mu: float) -> tuple[np.ndarray, complex]:
        if mu not in cache:
            w = (mu - a) / (b - a) if b != a else 0.0
            try:
                x, _ = newton_equilibrium(system, system.with_parameter(p, name, mu),
                                          (1 - w) * xa + w * xb, **newton_kw)
            except NewtonError as exc:
                raise HopfError(f"equilibrium lost at {name} = {mu:.12g}: {exc}") from exc
            ev_mu = np.linalg.eigvals(system.jacobian(x, system.with_parameter(p, name, mu)))
            upper = ev_mu[ev_mu.imag > 0]
            if upper.size == 0:
                raise HopfError(f"the complex pair became real at {name} = {mu:.12g}")
            ref = (1 - w) * la + w * lb
            cache[mu] = (x, complex(upper[np.argmin(np.abs(upper - ref))]))
        return cache[mu]

    return solve_at


def _crossing_speed(solve_at, mu: float, h: float, lo: float, hi: float) -> float:
    """``d Re λ/dμ`` at ``mu``: a central difference, or a one-sided one (second order)
    that stays inside ``[lo, hi]``."""
    def re(m):
        return solve_at(m)[1].real

    if mu - h < lo and mu + 2 * h <= hi:
        return (-3.0 * re(mu) + 4.0 * re(mu + h) - re(mu + 2 * h)) / (2 * h)
    if mu + h > hi and mu - 2 * h >= lo:
        return (3.0 * re(mu) - 4.0 * re(mu - h) + re(mu - 2 * h)) / (2 * h)
    return (re(mu + h) - re(mu - h)) / (2 * h)


def _hopf_point(system: System, p: Any, name: str, mu_h: float, solve_at, h: float, lo: float,
                hi: float, lyapunov: bool, fd_step: float | None) -> HopfPoint:
    """The :class:`HopfPoint` at ``mu_h``: crossing speed, and ``l1`` if asked."""
    x_h, lam_h = solve_at(mu_h)
    speed = _crossing_speed(solve_at, mu_h, h, lo, hi)
    p_h = system.with_parameter(p, name, mu_h)
    if lyapunov:
        try:
            res = lyapunov_coefficient(system, p_h, np.asarray(x_h, float), lam_h, fd_step)
        except HopfError as exc:
            raise HopfError(f"Hopf point at {name} = {mu_h:.12g}: {exc}") from exc
        l1, err, omega, q, padj = res
    else:
        q, padj = hopf_eigenvectors(np.asarray(system.jacobian(x_h, p_h), float), lam_h)
        l1, err, omega = float("nan"), float("nan"), lam_h.imag
    return HopfPoint(parameter=name, value=float(mu_h), state=np.asarray(x_h, float),
                     omega=float(omega), crossing_speed=float(speed), l1=float(l1),
                     l1_error=float(err), criticality=_criticality(l1),
                     eigenvector=q, adjoint=padj)


def _criticality(l1: float) -> str:
    if not np.isfinite(l1):
        return "degenerate"
    return "supercritical" if l1 < 0 else "subcritical"
