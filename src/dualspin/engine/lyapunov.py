r"""The first Lyapunov coefficient of a Hopf point, its error, and the degenerate cases.

Formula
    Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed. (Springer 2004):
    the planar formula (3.20) of §3.5 in its n-dimensional projection form (ch. 5,
    §10.2).  With ``A = J(x_H)``, ``A q = iω q``, ``Aᵀ p = −iω p``:

    .. math::

        l_1 = \frac{1}{2ω}\,\mathrm{Re}\Big[⟨p, C(q,q,\bar q)⟩
              − 2⟨p, B(q, A^{-1}B(q,\bar q))⟩
              + ⟨p, B(\bar q, (2iωI − A)^{-1}B(q,q))⟩\Big],

    where ``B`` and ``C`` are the second and third derivatives of ``f`` as
    symmetric multilinear forms.  They are computed from finite differences of the
    analytic Jacobian (one derivative order less than differencing ``f``):
    ``B(u, v) = ∂_s J(x + s u) v`` by a central difference with step ``h/10`` and
    ``C(u, u, w) = ∂²_s J(x + s u) w`` by a central second difference with step
    ``h``, extended to complex arguments by multilinearity (``C(q, q, ·)`` by
    polarisation over ``Re q ± Im q``).

Normalisation
    ``⟨q, q⟩ = q̄ᵀq = 1`` and ``⟨p, q⟩ = 1`` (Kuznetsov's choice); the phase of
    ``q`` is fixed so that ``Re q ⊥ Im q`` with ``‖Re q‖ ≥ ‖Im q‖`` (``Re q`` is the
    major axis of the linear ellipse).  ``l_1`` scales with ``|q|²``, so only its
    sign is invariant under a change of coordinates: in ``x = T v`` the value is
    ``l_1^{(v)} / ‖T q_v‖²`` for ``q_v`` of unit length in ``v``.  In this
    normalisation the Poincaré normal form is ``ż = (β + iω) z + c_1 z|z|²`` with
    ``l_1 = Re c_1 / ω`` and ``x ≈ x_H + 2 Re(z q)``.

Error (``l1_error``)
    An upper estimate, the sum of four parts:

    * truncation: ``l_1`` is evaluated on a ladder of steps
      ``h_k = 10^(−2 − k/2)·max(1, ‖x_H‖∞)``, ``k = 0…6``, and taken at the inner
      step whose larger difference to its two neighbours is smallest; that
      difference bounds its truncation error (the error is ``O(h²)`` and
      neighbouring steps differ by ``√10``, so the bound is about nine times the
      error itself);
    * rounding in the differences, which grows as ``r/h²``: ``r`` is the largest
      ``|l_1(h_j) − l_1(h_k)|·h_j²`` over the steps ``h_j`` smaller than the chosen
      ``h_k`` (where the deviations are rounding), and the estimate is ``3r/h_k²``
      (a coincidental agreement of two small steps does not hide it);
    * the two linear solves: ``ε·cond(A)·|T_2| + ε·cond(2iωI − A)·|T_3|`` over ``2ω``,
      ``T_2``, ``T_3`` the second and third terms of the formula;
    * the eigen-decomposition: ``(|T_1| + |T_2| + |T_3|)/(2ω)·(δλ/ω + 4 δλ_max/sep)``
      with ``δλ = ε‖Â‖_F κ`` the first-order uncertainty of an eigenvalue of the
      balanced matrix ``Â`` (``κ = ‖u‖‖v‖/|u^H v|`` its condition number, ``u``, ``v``
      its left and right eigenvectors), ``sep`` the distance from ``iω`` to the
      other eigenvalues (``−iω`` included).

    With an explicit ``fd_step`` ``l_1`` is taken at that step, the truncation part is
    the larger difference to the values at two and four times the step and ``r``
    comes from the value at half the step.

Degenerate points (:class:`HopfError`)
    ``l_1`` is refused, with the reason in the message, at a point where it is
    undefined or meaningless:

    * **Bogdanov–Takens**: ``ω ≤ 100 δλ``, the pair is a double zero eigenvalue
      within the accuracy of the eigenvalues;
    * **fold–Hopf** (zero–Hopf): another eigenvalue with ``|λ| ≤ 10⁻⁸‖Â‖_F``;
    * **1:1 resonance**, **1:2 resonance**, **double Hopf**: another pair with
      ``|Re λ| ≤ 10⁻⁸‖Â‖_F`` at ``±iω``, at ``±2iω`` or ``±iω/2``, or elsewhere on the axis
      (``10⁻⁸ ≈ √ε``, the accuracy of a double eigenvalue);
    * **Bautin** (generalised Hopf): ``|l_1| ≤ l1_error``, zero within its error,
      where the second Lyapunov coefficient decides.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from .checks import finite_state, positive_number, require_finite_parameters
from .system import System

__all__ = ["HopfError", "LyapunovCoefficient", "first_lyapunov_coefficient",
           "lyapunov_coefficient", "hopf_eigenvectors", "AXIS_TOL", "OMEGA_RESOLUTION"]

#: Another eigenvalue within ``AXIS_TOL·‖Â‖_F`` of the imaginary axis makes the point
#: degenerate (about √ε: a double eigenvalue is computed only to that accuracy).
AXIS_TOL = 1e-8
#: ``ω`` must exceed its first-order uncertainty by this factor; below, a double zero
#: eigenvalue (Bogdanov–Takens point).
OMEGA_RESOLUTION = 100.0

# Second-difference steps of the Jacobian, relative to max(1, ‖x_H‖∞).
_LADDER = 10.0 ** (-2.0 - 0.5 * np.arange(7))
_EPS = float(np.finfo(float).eps)


class HopfError(RuntimeError):
    """A Hopf point could not be refined (equilibrium or eigenvalue lost), or it is
    degenerate so that its first Lyapunov coefficient is undefined or zero within its
    error (Bogdanov–Takens, fold–Hopf, double Hopf, resonance, Bautin)."""


class LyapunovCoefficient(NamedTuple):
    """``l1`` with its error estimate, ``ω``, the eigenvector ``q`` and the adjoint ``p``."""

    l1: float
    error: float
    omega: float
    eigenvector: np.ndarray
    adjoint: np.ndarray


class _Spectrum(NamedTuple):
    """What the error model and the degeneracy checks need from ``A``."""

    eigenvalues: np.ndarray
    critical: int          # index of iω
    conjugate: int         # index of −iω
    norm: float            # ‖Â‖_F of the balanced matrix
    uncertainty: np.ndarray  # δλ_j = ε‖Â‖_F κ_j
    cond_a: float            # condition number of A
    cond_2w: float           # condition number of 2iωI − A


def hopf_eigenvectors(A: np.ndarray, lam: complex) -> tuple[np.ndarray, np.ndarray]:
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


def _spectrum(A: np.ndarray, lam: complex) -> _Spectrum:
    n = A.shape[0]
    Ab, _ = scipy.linalg.matrix_balance(A)
    vals, vl, vr = scipy.linalg.eig(Ab, left=True, right=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = (np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0)
                 / np.abs(np.sum(np.conj(vl) * vr, axis=0)))
    kappa = np.where(np.isfinite(kappa), kappa, np.inf)
    norm = float(np.linalg.norm(Ab))
    crit = int(np.argmin(np.abs(vals - lam)))
    others = np.abs(vals - np.conj(lam))
    others[crit] = np.inf
    conj = int(np.argmin(others))

    return _Spectrum(vals, crit, conj, norm, _EPS * norm * kappa, float(np.linalg.cond(A)),
                     float(np.linalg.cond(2j * lam.imag * np.eye(n) - A)))


def _refuse_degenerate(sp: _Spectrum, omega: float) -> None:
    """Raise :class:`HopfError` if the linear part makes ``l1`` undefined (module docstring)."""
    d_omega = float(sp.uncertainty[sp.critical])
    if not omega > OMEGA_RESOLUTION * d_omega:
        raise HopfError(f"ω = {omega:.3g} is zero within the accuracy of the eigenvalues "
                        f"(±{d_omega:.2g}): the pair ±iω is a double zero eigenvalue, a "
                        "Bogdanov–Takens point, where l1 is undefined")
    tol = AXIS_TOL * sp.norm
    for j, lam_j in enumerate(sp.eigenvalues):
        if j in (sp.critical, sp.conjugate) or abs(lam_j.real) > tol:
            continue
        w_j = abs(lam_j.imag)
        if abs(lam_j) <= tol:
            raise HopfError(f"an eigenvalue λ = {lam_j:.3g} is zero besides ±iω (ω = {omega:.6g}):"
                            " a fold–Hopf (zero–Hopf) point, where l1 is undefined")
        if abs(w_j - omega) <= tol:
            raise HopfError(f"±iω (ω = {omega:.6g}) is a double pair on the imaginary axis: a "
                            "1:1 resonance, where l1 is undefined")
        if abs(w_j - 2.0 * omega) <= tol or abs(2.0 * w_j - omega) <= tol:
            raise HopfError(f"another pair ±iω' with ω' = {w_j:.6g} = {w_j / omega:.6g} ω lies on "
                            f"the imaginary axis (ω = {omega:.6g}): a 1:2 resonance (double Hopf "
                            "point), where l1 is undefined")
        raise HopfError(f"another pair ±iω' with ω' = {w_j:.6g} lies on the imaginary axis "
                        f"(Re = {lam_j.real:.2g}; ω = {omega:.6g}): a double Hopf point, where "
                        "l1 of one pair does not decide the dynamics")


def _l1_at(system: System, p: Any, x: np.ndarray, A: np.ndarray, q: np.ndarray,
           padj: np.ndarray, omega: float, h2: float,
           sp: _Spectrum) -> tuple[float, float, float]:
    """Kuznetsov's formula with B, C from Jacobian differences of steps h2/10 and h2.

    Returns ``l1``, the sum of the magnitudes of the three terms over ``2ω`` (the scale
    of the rounding in the eigen-decomposition) and the rounding of the two solves.
    """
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
    t1 = np.vdot(padj, C_qq @ np.conj(q))
    t2 = -2.0 * np.vdot(padj, B_q @ r11)
    t3 = np.vdot(padj, B_qbar @ r20)
    size = (abs(t1) + abs(t2) + abs(t3)) / (2.0 * omega)
    solves = _EPS * (sp.cond_a * abs(t2) + sp.cond_2w * abs(t3)) / (2.0 * omega)
    return float((t1 + t2 + t3).real / (2.0 * omega)), size, solves


def lyapunov_coefficient(system: System, p: Any, x: np.ndarray, lam: complex,
                         fd_step: float | None = None) -> LyapunovCoefficient:
    """``l1`` with its error at the equilibrium ``x`` for the critical eigenvalue ``λ``.

    Raises :class:`HopfError` at a degenerate point (module docstring) and
    :class:`ValueError` for ``Im λ ≤ 0``, a non-finite Jacobian or a bad ``fd_step``.
    """
    omega = float(lam.imag)
    if not omega > 0:
        raise ValueError(f"eigenvalue {lam!r}: must have a positive imaginary part (ω > 0)")
    if fd_step is not None:
        fd_step = positive_number(fd_step, "fd_step")
    A = np.asarray(system.jacobian(x, p), dtype=float)
    if not np.all(np.isfinite(A)):
        raise ValueError(f"the Jacobian at x = {x.tolist()} is not finite")
    q, padj = hopf_eigenvectors(A, lam)
    sp = _spectrum(A, complex(lam))
    _refuse_degenerate(sp, omega)
    # Steps in decreasing order; k is the step l1 is taken at.
    if fd_step is not None:
        steps = fd_step * np.array([4.0, 2.0, 1.0, 0.5])
    else:
        steps = _LADDER * max(1.0, float(np.max(np.abs(x))))
    with np.errstate(all="ignore"):
        vals, size, solves = np.array([_l1_at(system, p, x, A, q, padj, omega, h, sp)
                                       for h in steps]).T
    if not np.all(np.isfinite(vals)):
        raise HopfError("the finite differences of the Jacobian are not finite at the steps "
                        f"{steps[~np.isfinite(vals)].tolist()}")
    if fd_step is not None:
        k = 2
        trunc = max(abs(vals[2] - vals[1]), abs(vals[2] - vals[0]))
    else:
        inner = np.maximum(np.abs(vals[1:-1] - vals[:-2]), np.abs(vals[1:-1] - vals[2:]))
        k = 1 + int(np.argmin(inner))
        trunc = float(inner[k - 1])
    # Rounding in the differences grows as r/h²; r from the deviations at the smaller steps.
    # One deviation is one sample of that noise, and the noise at step h_k can be several
    # times what it predicts (a Bautin point in rotated coordinates: 1.3e-6 at h = 1e-5,
    # 6.5e-8 at h = 1e-4 where r/h² gives 1.3e-8): hence the factor 10.
    r = max(abs(vals[j] - vals[k]) * steps[j] ** 2 for j in range(k + 1, steps.size))
    rounding = 10.0 * r / steps[k] ** 2
    l1 = float(vals[k])
    others = np.delete(sp.eigenvalues, sp.critical)
    sep = float(np.min(np.abs(others - sp.eigenvalues[sp.critical]))) if others.size else np.inf
    d_lam = sp.uncertainty
    rel_eig = float(d_lam[sp.critical]) / omega + 4.0 * float(np.max(d_lam)) / sep
    err = trunc + rounding + float(size[k]) * rel_eig + float(solves[k])
    if not abs(l1) > err:
        raise HopfError(f"l1 = {l1:.3e} is zero within its error ±{err:.2e}: a Bautin "
                        "(generalised Hopf) point, where the second Lyapunov coefficient "
                        "decides the criticality")
    return LyapunovCoefficient(l1, err, omega, q, padj)


def first_lyapunov_coefficient(system: System, p: Any, x_eq, *, eigenvalue: complex | None = None,
                               fd_step: float | None = None) -> tuple[float, float, np.ndarray]:
    """First Lyapunov coefficient at a Hopf equilibrium ``x_eq``: ``(l1, ω, q)``.

    Kuznetsov's n-dimensional formula (module docstring) with ``⟨q, q⟩ = 1``,
    ``⟨p, q⟩ = 1``; ``l1 < 0`` supercritical, ``l1 > 0`` subcritical.  The critical
    eigenvalue is ``eigenvalue`` if given, else the one with ``Im λ > 0`` nearest
    the imaginary axis; ``ω = Im λ``.  ``fd_step`` is the finite-difference step of
    the second differences of the Jacobian along the unit vectors built from ``q``
    (the first differences use a tenth of it); by default the step is chosen on a
    ladder from ``1e-2`` to ``1e-5`` times ``max(1, ‖x_eq‖∞)`` (module docstring).
    Pass a smaller one if the nonlinearity of ``f`` acts on a state scale much
    smaller than that.  Raises :class:`HopfError` at a degenerate point
    (Bogdanov–Takens, fold–Hopf, double Hopf, resonance, Bautin).
    """
    x = finite_state(system, x_eq, "x_eq")
    require_finite_parameters(p)
    if eigenvalue is None:
        ev = np.linalg.eigvals(system.jacobian(x, p))
        upper = ev[ev.imag > 0]
        if upper.size == 0:
            raise ValueError("the Jacobian at x_eq has no complex pair: not a Hopf point")
        eigenvalue = upper[np.argmin(np.abs(upper.real))]
    elif not np.isfinite(complex(eigenvalue)):
        raise ValueError(f"eigenvalue = {eigenvalue!r}: must be a finite complex number")
    res = lyapunov_coefficient(system, p, x, complex(eigenvalue), fd_step)
    return res.l1, res.omega, res.eigenvector
