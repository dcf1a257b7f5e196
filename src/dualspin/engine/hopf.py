r"""Hopf bifurcations of equilibria and their first Lyapunov coefficient.

Detection
    Along an equilibrium branch ``x*(μ)`` the eigenvalues of ``J(x*(μ), μ)`` are
    *tracked by continuity* (each eigenvalue is matched to the nearest one at the
    next parameter value, predicted by linear extrapolation), so that two complex
    pairs crossing the imaginary axis close to each other keep their identity.  A
    Hopf point is bracketed wherever the real part of the upper member
    (``Im λ > 0``) of a tracked pair changes sign, then refined by Brent's method on
    ``μ ↦ Re λ(μ)``, every evaluation solving for the equilibrium by Newton.

First Lyapunov coefficient
    Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed. (Springer 2004):
    the planar formula (3.20) of §3.5 in its n-dimensional projection form (ch. 5,
    §10.2).  With ``A = J(x_H)``, ``A q = iω q``, ``Aᵀ p = −iω p``,
    ``⟨p, q⟩ = p̄ᵀ q = 1``:

    .. math::

        l_1 = \frac{1}{2ω}\,\mathrm{Re}\Big[⟨p, C(q,q,\bar q)⟩
              − 2⟨p, B(q, A^{-1}B(q,\bar q))⟩
              + ⟨p, B(\bar q, (2iωI − A)^{-1}B(q,q))⟩\Big],

    where ``B`` and ``C`` are the second and third derivatives of ``f`` as
    symmetric multilinear forms.  They are computed here from finite differences
    of the analytic Jacobian (one derivative order less than differencing ``f``):
    ``B(u, v) = ∂_s J(x + s u) v`` by a central difference and ``C(u, u, w) =
    ∂²_s J(x + s u) w`` by a central second difference, extended to complex
    arguments by multilinearity (``C(q, q, ·)`` by polarisation over
    ``Re q ± Im q``).  The difference step is chosen where l1 is stable under a
    change of step (see :func:`first_lyapunov_coefficient`).

    *Normalisation.*  ``q`` is scaled to ``⟨q, q⟩ = 1`` (Kuznetsov's choice) and
    its phase is fixed so that ``Re q ⊥ Im q`` with ``‖Re q‖ ≥ ‖Im q‖`` (``Re q``
    is the major axis of the linear ellipse).  ``l_1`` scales with ``|q|²``; only
    its sign is invariant.  In this normalisation the Poincaré normal form is
    ``ż = (β + iω) z + c_1 z|z|²`` with ``l_1 = Re c_1 / ω``, ``β = Re λ(μ)`` and
    ``x ≈ x_H + 2 Re(z q)``; so, to leading order, a cycle exists where
    ``β / l_1 < 0`` with radius ``ρ² = −β / (ω l_1)`` and component amplitudes
    ``2 ρ |q_i|`` (:meth:`HopfPoint.predicted_amplitude`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from .equilibria import (ContinuationError, EquilibriumBranch, NewtonError, continue_equilibrium,
                         newton_equilibrium)
from .stability import sorted_eigenvalues
from .system import System

__all__ = ["HopfError", "HopfPoint", "eigenvalues_along_branch", "track_eigenvalues",
           "detect_hopf", "hopf_points_on_branch", "refine_hopf", "first_lyapunov_coefficient",
           "CRITICALITIES"]

CRITICALITIES = ("supercritical", "subcritical", "degenerate")

# Finite-difference steps.  C comes from second differences of J with step h along the
# unit vectors Re q, Im q, Re q ± Im q, B from first differences with step h/10.  The
# best h balances truncation, O(h²), against rounding, O(ε‖J‖/h²), and the latter
# dominates when the nonlinearity is weak compared with the linear part (a rocket:
# ‖J‖ ≈ ω² ≈ 300 s⁻² while l1 is set by trigonometric terms).  So by default l1 is
# computed on a ladder of steps h = 10^(−2 − k/2)·max(1, ‖x_H‖∞), k = 0…6, and the value
# is taken where two neighbouring steps agree best; their difference is the error
# estimate.
_LADDER = 10.0 ** (-2.0 - 0.5 * np.arange(7))


class HopfError(RuntimeError):
    """A Hopf point could not be refined (equilibrium or eigenvalue lost)."""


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
        First Lyapunov coefficient in Kuznetsov's normalisation (module docstring).
    l1_error:
        Estimate of the finite-difference error of ``l1`` (difference between two
        neighbouring steps, see :func:`first_lyapunov_coefficient`).
    criticality:
        ``"supercritical"`` (``l1 < 0``: stable cycles on the side where the
        equilibrium is unstable), ``"subcritical"`` (``l1 > 0``: unstable cycles on
        the side where it is stable) or ``"degenerate"`` (``|l1|`` not above ten
        times ``l1_error``: a Bautin point within numerical accuracy).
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
    out = np.empty_like(ev)
    out[0] = ev[0]
    for k in range(1, ev.shape[0]):
        pred = out[k - 1] if k == 1 else 2.0 * out[k - 1] - out[k - 2]
        _, col = linear_sum_assignment(np.abs(pred[:, None] - ev[k][None, :]))
        out[k] = ev[k][col]
    return out


def _crosses(a: complex, b: complex) -> bool:
    """Upper member of a complex pair whose real part changes sign from ``a`` to ``b``."""
    return a.imag > 0 and b.imag > 0 and (a.real < 0) != (b.real < 0)


def detect_hopf(system: System, p: Any, name: str, values, x0, *, rtol: float = 1e-10,
                lyapunov: bool = True, fd_step: float | None = None,
                **newton_kw) -> list[HopfPoint]:
    """Hopf points of the equilibrium branch followed through ``values`` of ``name``.

    ``values`` must be monotone and fine enough that the tracked eigenvalues move
    less between grid points than their separation; ``x0`` is a guess for the
    equilibrium at ``values[0]``.  Each bracket with a sign change of ``Re λ`` of a
    complex pair is refined by :func:`refine_hopf` to ``|Δμ| ≤ rtol·max|μ|`` (the two
    pairs of a bracket where two cross are refined separately).
    Returned in the order of ``values``.  A real eigenvalue changing sign (fold or
    branch point) is not a Hopf point and is ignored.
    """
    branch = continue_equilibrium(system, p, name, np.asarray(values, dtype=float), x0,
                                  **newton_kw)
    return hopf_points_on_branch(system, p, branch, rtol=rtol, lyapunov=lyapunov,
                                 fd_step=fd_step, **newton_kw)


def hopf_points_on_branch(system: System, p: Any, branch: EquilibriumBranch,
                          eigenvalues=None, *, rtol: float = 1e-10, lyapunov: bool = True,
                          fd_step: float | None = None, **newton_kw) -> list[HopfPoint]:
    """The Hopf points of an equilibrium branch already followed (see :func:`detect_hopf`).

    ``eigenvalues`` (K, n) along the branch may be passed when they are at hand
    (:func:`eigenvalues_along_branch`); they are tracked here.
    """
    values = branch.parameter
    raw = eigenvalues_along_branch(system, branch, p) if eigenvalues is None else eigenvalues
    ev = track_eigenvalues(raw)
    found = []
    for k in range(len(values) - 1):
        for j in range(ev.shape[1]):
            if _crosses(ev[k, j], ev[k + 1, j]):
                found.append(refine_hopf(
                    system, p, branch.name, (values[k], values[k + 1]), branch.state[k],
                    eigenvalue_guess=(ev[k, j], ev[k + 1, j]), rtol=rtol, samples=3,
                    lyapunov=lyapunov, fd_step=fd_step, **newton_kw))
    return found


def refine_hopf(system: System, p: Any, name: str, bracket, x0, *,
                eigenvalue_guess: tuple[complex, complex] | None = None, rtol: float = 1e-10,
                samples: int = 9, lyapunov: bool = True, fd_step: float | None = None,
                **newton_kw) -> HopfPoint:
    """Refine a Hopf point of ``name`` inside ``bracket = (μ_a, μ_b)``.

    ``x0`` is a guess for the equilibrium at ``μ_a``.  The equilibrium is continued
    over ``samples`` equally spaced values of the bracket and the eigenvalues are
    tracked across them (:func:`track_eigenvalues`); the complex pair is the one
    whose real part changes sign.  If several sign changes occur, pass
    ``eigenvalue_guess = (λ(μ_a), λ(μ_b))`` (upper members, ``Im λ > 0``) to choose
    the pair.  The root of ``Re λ(μ)`` is found by Brent's method to
    ``|Δμ| ≤ rtol·max(|μ_a|, |μ_b|)``; ``d Re λ/dμ`` by a central difference;
    ``l1`` by Kuznetsov's formula (see :func:`first_lyapunov_coefficient`) unless
    ``lyapunov=False`` (then ``l1`` is NaN and the criticality ``"degenerate"``).

    Raises :class:`ValueError` for a bracket without (or with several) crossings
    and :class:`HopfError` when the equilibrium is lost inside the bracket.
    """
    a, b = (float(v) for v in bracket)
    if not (np.isfinite(a) and np.isfinite(b) and a != b):
        raise ValueError(f"bracket = {bracket!r}: must be two distinct finite values of {name!r}")
    # brentq is given rtol/10 and itself needs at least 4 eps.
    if not 40 * np.finfo(float).eps <= rtol < 1:
        raise ValueError(f"rtol = {rtol!r}: must be in [{40 * np.finfo(float).eps:.1e}, 1)")
    if int(samples) < 2:
        raise ValueError(f"samples = {samples!r}: must be an integer >= 2")
    grid = np.linspace(a, b, int(samples))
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
    crossings = [(j, k) for j in columns for k in range(grid.size - 1)
                 if _crosses(ev[k, j], ev[k + 1, j])]
    if not crossings and eigenvalue_guess is not None:
        # The caller saw a sign change that sits, within rounding, on an end of the bracket.
        j = columns[0]
        for k, kk in ((0, 0), (grid.size - 1, grid.size - 2)):
            if ev[k, j].imag > 0 and abs(ev[k, j].real) <= 1e-12 * abs(ev[k, j]):
                crossings = [(j, kk)]
                break
    if not crossings:
        raise ValueError(f"no complex pair changes the sign of its real part for {name} in "
                         f"[{a:g}, {b:g}]")
    if len(crossings) > 1:
        raise ValueError(f"{len(crossings)} sign changes of Re λ of complex pairs for {name} in "
                         f"[{a:g}, {b:g}]: narrow the bracket or pass eigenvalue_guess")
    j, k = crossings[0]
    a, b = float(grid[k]), float(grid[k + 1])
    xa, xb = branch.state[k], branch.state[k + 1]
    la, lb = complex(ev[k, j]), complex(ev[k + 1, j])

    def eig_at(mu, x):
        return np.linalg.eigvals(system.jacobian(x, system.with_parameter(p, name, mu)))

    cache: dict[float, tuple[np.ndarray, complex]] = {a: (xa, la), b: (xb, lb)}

    def solve_at(mu: float) -> tuple[np.ndarray, complex]:
        if mu not in cache:
            w = (mu - a) / (b - a)
            try:
                x, _ = newton_equilibrium(system, system.with_parameter(p, name, mu),
                                          (1 - w) * xa + w * xb, **newton_kw)
            except NewtonError as exc:
                raise HopfError(f"equilibrium lost at {name} = {mu:.12g}: {exc}") from exc
            ev_mu = eig_at(mu, x)
            upper = ev_mu[ev_mu.imag > 0]
            if upper.size == 0:
                raise HopfError(f"the complex pair became real at {name} = {mu:.12g}")
            # The pair followed is the one nearest the chord between the sub-bracket's ends.
            ref = (1 - w) * la + w * lb
            cache[mu] = (x, complex(upper[np.argmin(np.abs(upper - ref))]))
        return cache[mu]

    if la.real * lb.real > 0:  # a root on an end, within rounding
        mu_h = a if abs(la.real) <= abs(lb.real) else b
    else:
        scale = max(abs(a), abs(b))
        mu_h = brentq(lambda m: solve_at(m)[1].real, a, b, xtol=0.1 * rtol * scale,
                      rtol=0.1 * rtol, maxiter=200)
    x_h, lam_h = solve_at(mu_h)
    h = max(1e-4 * abs(b - a), 1e-9 * max(1.0, abs(mu_h)))
    speed = (solve_at(mu_h + h)[1].real - solve_at(mu_h - h)[1].real) / (2 * h)
    p_h = system.with_parameter(p, name, mu_h)
    if lyapunov:
        l1, err, omega, q, padj = _lyapunov(system, p_h, x_h, lam_h, fd_step)
    else:
        q, padj = _eigenvectors(system.jacobian(x_h, p_h), lam_h)
        l1, err, omega = float("nan"), float("nan"), lam_h.imag
    return HopfPoint(parameter=name, value=float(mu_h), state=np.asarray(x_h, float),
                     omega=float(omega), crossing_speed=float(speed), l1=float(l1),
                     l1_error=float(err), criticality=_criticality(l1, err),
                     eigenvector=q, adjoint=padj)


def _criticality(l1: float, err: float) -> str:
    if not np.isfinite(l1) or abs(l1) <= 10.0 * err:
        return "degenerate"
    return "supercritical" if l1 < 0 else "subcritical"


def _eigenvectors(A: np.ndarray, lam: complex) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvector ``q`` and adjoint ``p`` of ``A`` for the eigenvalue ``λ``.

    ``A q = λ q``, ``⟨q, q⟩ = 1``, ``Re q ⊥ Im q`` with ``Re q`` the major axis;
    ``Aᵀ p = λ̄ p``, ``⟨p, q⟩ = 1``.
    """
    vals, vecs = np.linalg.eig(A)
    q = vecs[:, np.argmin(np.abs(vals - lam))]
    q = q / np.linalg.norm(q)
    # Rotate the phase so that Re q is the major axis: maximise ‖Re(e^{iθ} q)‖.
    a, b = q.real, q.imag
    theta = 0.5 * math.atan2(-2.0 * float(a @ b), float(a @ a - b @ b))
    q = q * np.exp(1j * theta)
    vals_t, vecs_t = np.linalg.eig(A.T)
    padj = vecs_t[:, np.argmin(np.abs(vals_t - np.conj(lam)))]
    padj = padj / np.conj(np.vdot(padj, q))
    return q, padj


def first_lyapunov_coefficient(system: System, p: Any, x_eq, *, eigenvalue: complex | None = None,
                               fd_step: float | None = None) -> tuple[float, float, np.ndarray]:
    """First Lyapunov coefficient at a Hopf equilibrium ``x_eq``: ``(l1, ω, q)``.

    Kuznetsov's n-dimensional formula (module docstring) with ``⟨q, q⟩ = 1``,
    ``⟨p, q⟩ = 1``; ``l1 < 0`` supercritical, ``l1 > 0`` subcritical.  The critical
    eigenvalue is ``eigenvalue`` if given, else the one with ``Im λ > 0`` nearest
    the imaginary axis; ``ω = Im λ``.  ``fd_step`` is the finite-difference step of
    the second differences of the Jacobian along the unit vectors built from ``q``
    (the first differences use a tenth of it); by default the step is chosen on a
    ladder from ``1e-2`` to ``1e-5`` times ``max(1, ‖x_eq‖∞)`` where neighbouring
    steps agree best.  Pass a smaller one if the nonlinearity of ``f`` acts on a
    state scale much smaller than that.
    """
    x = np.asarray(x_eq, dtype=float)
    if x.shape != (system.dimension,) or not np.all(np.isfinite(x)):
        raise ValueError(f"x_eq = {x.tolist()}: must be {system.dimension} finite numbers")
    if eigenvalue is None:
        ev = np.linalg.eigvals(system.jacobian(x, p))
        upper = ev[ev.imag > 0]
        if upper.size == 0:
            raise ValueError("the Jacobian at x_eq has no complex pair: not a Hopf point")
        eigenvalue = upper[np.argmin(np.abs(upper.real))]
    l1, _, omega, q, _ = _lyapunov(system, p, x, complex(eigenvalue), fd_step)
    return l1, omega, q


def _lyapunov(system: System, p: Any, x: np.ndarray, lam: complex,
              fd_step: float | None) -> tuple[float, float, float, np.ndarray, np.ndarray]:
    """``(l1, l1_error, ω, q, p)``; ``l1`` at ``fd_step`` or on the step ladder.

    With ``fd_step`` given the error is estimated from a second evaluation at four
    times the step; otherwise from the best-agreeing neighbours on the ladder.
    """
    omega = float(lam.imag)
    if not omega > 0:
        raise ValueError(f"eigenvalue {lam!r}: must have a positive imaginary part (ω > 0)")
    A = np.asarray(system.jacobian(x, p), dtype=float)
    q, padj = _eigenvectors(A, lam)
    if fd_step is not None:
        h = float(fd_step)
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"fd_step = {fd_step!r}: must be a finite number > 0")
        l1 = _l1_at(system, p, x, A, q, padj, omega, h)
        return l1, abs(l1 - _l1_at(system, p, x, A, q, padj, omega, 4.0 * h)), omega, q, padj
    s = max(1.0, float(np.max(np.abs(x))))
    with np.errstate(all="ignore"):
        vals = np.array([_l1_at(system, p, x, A, q, padj, omega, h * s) for h in _LADDER])
    diff = np.abs(np.diff(vals))
    if not np.any(np.isfinite(diff)):
        raise HopfError("the finite differences of the Jacobian are not finite at any step")
    k = int(np.nanargmin(diff))
    return float(vals[k + 1]), float(diff[k]), omega, q, padj


def _l1_at(system: System, p: Any, x: np.ndarray, A: np.ndarray, q: np.ndarray,
           padj: np.ndarray, omega: float, h2: float) -> float:
    """Kuznetsov's formula with B, C from Jacobian differences of steps h2/10 and h2."""
    n = system.dimension
    h1 = 0.1 * h2

    def jac(y):
        return np.asarray(system.jacobian(y, p), dtype=float)

    def d1(u):  # ∂_s J(x + s u) = B(u, ·)
        return (jac(x + h1 * u) - jac(x - h1 * u)) / (2.0 * h1)

    def d2(u):  # ∂²_s J(x + s u) = C(u, u, ·)
        return (jac(x + h2 * u) - 2.0 * A + jac(x - h2 * u)) / (h2 * h2)

    qr, qi = q.real, q.imag
    Br, Bi = d1(qr), d1(qi)
    B_q = Br + 1j * Bi             # B(q, ·)
    B_qbar = Br - 1j * Bi          # B(q̄, ·)
    # C(q, q, ·) = C(qr,qr,·) − C(qi,qi,·) + 2i C(qr,qi,·); the mixed term by polarisation.
    C_qq = d2(qr) - d2(qi) + 0.5j * (d2(qr + qi) - d2(qr - qi))
    try:
        r11 = np.linalg.solve(A.astype(complex), B_q @ np.conj(q))
        r20 = np.linalg.solve(2j * omega * np.eye(n) - A, B_q @ q)
    except np.linalg.LinAlgError as exc:
        raise HopfError("A or 2iωI − A is singular at the Hopf point (a zero eigenvalue or "
                        "a 1:2 resonance): l1 is undefined") from exc
    val = (np.vdot(padj, C_qq @ np.conj(q)) - 2.0 * np.vdot(padj, B_q @ r11)
           + np.vdot(padj, B_qbar @ r20))
    return float(val.real / (2.0 * omega))
