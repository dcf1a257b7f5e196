r"""Periodic orbits by single shooting, Floquet multipliers, and their continuation.

Flow and monodromy
    ``φ_t(x0)`` and ``M = ∂φ_T/∂x0`` from the state together with the variational
    equations ``Φ' = J(x) Φ``, ``Φ(0) = I`` (``n + n²`` equations), integrated by
    DOP853 at ``rtol = 1e-11``, ``atol = 1e-12``: by the compiled integrator
    (:func:`dualspin.engine.batch.integrate_batch`, on the extended system of
    :mod:`dualspin.engine.variational`) when the system has a compiled counterpart
    (:class:`~dualspin.engine.system.System`), by SciPy's ``solve_ivp`` on the NumPy
    right-hand side and Jacobian otherwise; both are the same method and agree to
    rounding and the tolerances.  States along the orbit come from the
    integrator's 7th-order dense output.  The eigenvalues of ``M`` are the Floquet
    multipliers; one of them (eigenvector ``f(x0)``) is 1.  By Liouville's formula
    ``det M = exp(∫_0^T div f dt)``.

Shooting
    Newton on ``(x0, T)`` for ``φ_T(x0) − x0 = 0`` with the phase condition
    ``⟨f(x̂), x0 − x̂⟩ = 0`` (``x̂`` the guess, or the previous point of a branch),
    bordered system

    .. math:: \begin{pmatrix} M − I & f(φ_T(x_0)) \\ f(\hat x)^T & 0 \end{pmatrix}
              \begin{pmatrix} Δx_0 \\ ΔT \end{pmatrix} = −\begin{pmatrix}
              φ_T(x_0) − x_0 \\ ⟨f(\hat x), x_0 − \hat x⟩ \end{pmatrix}.

Continuation from a Hopf point
    Pseudo-arclength in ``u = (x0, T, μ)``, scaled to ``v = (x0/s_x, T/T_H, μ/s_μ)``:
    tangent ``t`` (unit in ``v``) from the kernel of the ``(n+1)×(n+2)`` Jacobian of
    (periodicity, phase), predictor ``v + h t``, corrector with the extra equation
    ``⟨t, v − v_k⟩ = h``.  ``∂φ_T/∂μ`` comes from the parametric variational
    equation ``y' = J y + ∂f/∂μ``, ``y(0) = 0`` (``∂f/∂μ`` by a central difference).
    Because the arclength, not ``μ``, is the step variable, the branch passes folds
    of cycles; a fold is where the ``μ``-component of ``t`` changes sign, refined by
    Brent's method on the arclength.  The first cycle is computed at a fixed
    projection ``⟨Re q, x0 − x_H⟩`` on the Hopf eigenvector.  References: Kuznetsov,
    *Elements of Applied Bifurcation Theory*, 3rd ed. (Springer 2004), ch. 10;
    Doedel, Keller & Kernévez, *Int. J. Bifurcation and Chaos* 1 (1991) 493 and 745.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numba
import numpy as np
from scipy.optimize import brentq

from .batch import STATUS_DIVERGED, STATUS_OK, integrate_batch
from .checks import (finite_number, finite_state, positive_number, require_finite_rhs,
                     whole_number)
from .hopf import HopfPoint
from .system import System
from .variational import variational_parameters, variational_start, variational_system

__all__ = ["ShootingError", "PeriodicOrbit", "CycleBranch", "CycleFold", "monodromy",
           "floquet_multipliers", "shoot_periodic_orbit", "sample_orbit",
           "continue_cycles_from_hopf", "STOP_REASONS"]

RTOL, ATOL = 1e-11, 1e-12
#: Step attempts per flow of the compiled integrator before it counts as failed (a flow
#: over one period takes tens to a few thousand steps).
MAX_STEPS = 200_000

STOP_REASONS = ("steps", "parameter_bounds", "period", "amplitude", "divergence",
                "collapsed", "inaccurate", "shooting_failed")

# Samples per period for the amplitude (extrema refined by a parabola through the
# three samples around each, which makes the error O(N⁻⁴) of the amplitude).
_SAMPLES = 512
# Samples per period at which a continued cycle is checked against the divergence bound.
_DIVERGENCE_SAMPLES = 64


class ShootingError(RuntimeError):
    """Shooting for a periodic orbit did not converge (or converged to an equilibrium)."""


class _Flow(NamedTuple):
    xT: np.ndarray
    M: np.ndarray | None
    dmu: np.ndarray | None
    saved: np.ndarray | None     # (k, n) states at the requested times


def _check_state(system: System, x, what: str) -> np.ndarray:
    return finite_state(system, x, what)


def _check_period(T) -> float:
    return positive_number(T, "T", unit=" (time units of the system)")


def _grid(T: float, num: int) -> np.ndarray:
    """``num + 1`` equally spaced times over one period ``[0, T]``."""
    return np.linspace(0.0, T, num + 1)


def _flow(system: System, p: Any, x0: np.ndarray, T: float, *, variational: bool = True,
          param: tuple[Any, Any, float] | None = None, times=None) -> _Flow:
    """Integrate ``x`` (and ``Φ``, and ``∂x/∂μ`` if ``param = (p₊, p₋, h)``) over ``[0, T]``.

    ``times`` (in ``[0, T]``) are where the states are saved, from the dense output.
    Raises :class:`ShootingError` when the integration fails or ends non-finite.
    """
    if system.compiled is not None:
        return _compiled_flow(system, p, x0, T, variational, param, times)
    return _scipy_flow(system, p, x0, T, variational, param, times)


def _packed(system: System, p: Any, what: str) -> np.ndarray:
    """``system.pack(p)`` as a (m,) float vector, checked against the compiled system."""
    m = system.compiled.n_parameters
    v = np.asarray(system.pack(p), dtype=float)
    if v.shape != (m,):
        raise ValueError(f"System.pack({what}) has shape {v.shape}: must be ({m},), one entry "
                         f"per parameter of the compiled system")
    return v


def _compiled_flow(system, p, x0, T, variational, param, times) -> _Flow:
    """:func:`_flow` on the compiled extended system ``z = (x, vec Φ, y)``.

    Always the full extended system (``y`` off unless ``param``): one compiled
    driver serves every use.  A single trajectory runs on one thread, which spares
    the launch of the thread pool.
    """
    n = system.dimension
    ext = variational_system(system.compiled, system.jacobian_compiled)
    pv = _packed(system, p, "p")
    if param is None:
        P = variational_parameters(pv)
    else:
        p_plus, p_minus, h = param
        P = variational_parameters(pv, _packed(system, p_plus, "p_plus"),
                                   _packed(system, p_minus, "p_minus"), h)
    save = () if times is None else times
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        sol = integrate_batch(ext, P, variational_start(x0), T, save_times=save, rtol=RTOL,
                              atol=ATOL, max_steps=MAX_STEPS)
    finally:
        numba.set_num_threads(threads)
    zT = sol.final_state[0]
    status = int(sol.status[0])
    if status != STATUS_OK or not np.all(np.isfinite(zT)):
        if status == STATUS_DIVERGED or status == STATUS_OK:
            why = "the state or its derivatives became non-finite"
        elif int(sol.n_steps[0] + sol.n_rejected[0]) >= MAX_STEPS:
            why = f"the limit of {MAX_STEPS} steps reached"
        else:
            why = "the step size fell below the spacing of the times"
        raise ShootingError(f"integration over T = {T:.6g} failed: {why} at "
                            f"t = {float(sol.final_time[0]):.6g}")
    M = zT[n:n + n * n].reshape(n, n).copy() if variational else None
    dmu = zT[n + n * n:].copy() if (variational and param is not None) else None
    saved = sol.saved[0, :, :n] if times is not None else None
    return _Flow(zT[:n].copy(), M, dmu, saved)


def _scipy_flow(system, p, x0, T, variational, param, times) -> _Flow:
    """:func:`_flow` by SciPy's DOP853 on the NumPy right-hand side and Jacobian."""
    from scipy.integrate import solve_ivp

    n = system.dimension
    if param is not None:
        p_plus, p_minus, h = param

    def fun(_t, y):
        x = y[:n]
        f = system.rhs(x, p)
        if not variational:
            return f
        J = system.jacobian(x, p)
        parts = [f, (J @ y[n:n + n * n].reshape(n, n)).ravel()]
        if param is not None:
            fmu = (system.rhs(x, p_plus) - system.rhs(x, p_minus)) / (2.0 * h)
            parts.append(J @ y[n + n * n:] + fmu)
        return np.concatenate(parts)

    y0 = [x0]
    if variational:
        y0.append(np.eye(n).ravel())
        if param is not None:
            y0.append(np.zeros(n))
    with np.errstate(all="ignore"):
        sol = solve_ivp(fun, (0.0, T), np.concatenate(y0), method="DOP853", rtol=RTOL, atol=ATOL,
                        dense_output=times is not None)
    yT = sol.y[:, -1]
    if not sol.success or not np.all(np.isfinite(yT)):
        raise ShootingError(f"integration over T = {T:.6g} failed: {sol.message}")
    M = yT[n:n + n * n].reshape(n, n) if variational else None
    dmu = yT[n + n * n:] if (variational and param is not None) else None
    saved = sol.sol(np.asarray(times, float))[:n].T if times is not None else None
    return _Flow(yT[:n], M, dmu, saved)


def monodromy(system: System, p: Any, x0, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``(φ_T(x0), M)``: the state after time ``T`` and the monodromy ``M = ∂φ_T/∂x0`` (n, n)."""
    x0 = _check_state(system, x0, "x0")
    T = _check_period(T)
    require_finite_rhs(system, p, x0, "x0")
    fl = _flow(system, p, x0, T)
    return fl.xT, fl.M


def _floquet(M: np.ndarray, f0: np.ndarray | None) -> tuple[np.ndarray, int]:
    """Multipliers by decreasing modulus and the index of the trivial one.

    The trivial multiplier is the one whose eigenvector is most nearly parallel to
    ``f(x0)`` (the flow direction), not merely the one nearest 1, so that it is
    told apart from a non-trivial multiplier near 1 (close to a fold of cycles).
    """
    vals, vecs = np.linalg.eig(M)
    order = np.lexsort((-vals.imag, -np.abs(vals)))
    vals, vecs = vals[order], vecs[:, order]
    fn = np.linalg.norm(f0) if f0 is not None else 0.0
    if fn > 0:
        align = np.abs(np.conj(vecs).T @ f0) / (np.linalg.norm(vecs, axis=0) * fn)
        # Among multipliers near 1, take the best aligned eigenvector.
        near = np.abs(vals - 1.0) < 0.5
        score = np.where(near, align, -1.0)
        k = int(np.argmax(score)) if np.any(near) else int(np.argmin(np.abs(vals - 1.0)))
    else:
        k = int(np.argmin(np.abs(vals - 1.0)))
    return vals, k


def floquet_multipliers(M, flow_direction=None) -> np.ndarray:
    """Eigenvalues of the monodromy ``M``, by decreasing modulus (shape ``(n,)`` complex)."""
    M = np.asarray(M, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or not np.all(np.isfinite(M)):
        raise ValueError(f"M must be a square matrix of finite numbers, got shape {M.shape}"
                         + ("" if np.all(np.isfinite(M)) else " with non-finite entries"))
    f0 = None if flow_direction is None else np.asarray(flow_direction, dtype=float)
    if f0 is not None and (f0.shape != (M.shape[0],) or not np.all(np.isfinite(f0))):
        raise ValueError(f"flow_direction = {f0.tolist()}: must be {M.shape[0]} finite numbers")
    return _floquet(M, f0)[0]


def _amplitude(x: np.ndarray) -> np.ndarray:
    """Half peak-to-peak amplitude of each column of periodic samples (last row = first)."""
    y = x[:-1]
    m = y.shape[0]
    out = np.empty(y.shape[1])
    for i in range(y.shape[1]):
        col = y[:, i]
        ext = []
        for k in (int(np.argmax(col)), int(np.argmin(col))):
            a, b, c = col[(k - 1) % m], col[k], col[(k + 1) % m]
            den = a - 2.0 * b + c
            ext.append(b - (c - a) ** 2 / (8.0 * den) if den != 0 else b)
        out[i] = 0.5 * (ext[0] - ext[1])
    return out


def sample_orbit(system: System, p: Any, x0, T: float,
                 num: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Times ``(num + 1,)`` over ``[0, T]`` and states ``(num + 1, n)`` of the orbit from ``x0``."""
    x0 = _check_state(system, x0, "x0")
    num = whole_number(num, "num", 2)
    T = _check_period(T)
    require_finite_rhs(system, p, x0, "x0")
    t = _grid(T, num)
    return t, _flow(system, p, x0, T, variational=False, times=t).saved


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit ``x(t + T) = x(t)`` through ``x0``.

    Attributes
    ----------
    parameter:
        Value of the continuation parameter (NaN when not known).
    x0:
        Point on the orbit, shape ``(n,)``; ``t = 0`` there.
    period:
        ``T`` [time units of the system].
    multipliers:
        Floquet multipliers, shape ``(n,)`` complex, by decreasing modulus; the
        trivial one (≈ 1) is ``multipliers[trivial_index]``.
    stable:
        All non-trivial multipliers have ``|μ| < 1`` (orbital asymptotic stability).
    amplitude:
        ``(max − min)/2`` of each component over one period, shape ``(n,)``.
    monodromy:
        ``M = ∂φ_T/∂x0``, shape ``(n, n)``.
    residual:
        ``‖φ_T(x0) − x0‖∞`` at the returned point.
    """

    parameter: float
    x0: np.ndarray
    period: float
    multipliers: np.ndarray
    trivial_index: int
    stable: bool
    amplitude: np.ndarray
    monodromy: np.ndarray
    residual: float
    system: System = field(repr=False, compare=False)
    params: Any = field(repr=False, compare=False)

    def sample(self, num: int = 200) -> tuple[np.ndarray, np.ndarray]:
        """Times ``(num + 1,)`` over one period and the states ``(num + 1, n)``."""
        return sample_orbit(self.system, self.params, self.x0, self.period, num)

    @property
    def nontrivial_multipliers(self) -> np.ndarray:
        return np.delete(self.multipliers, self.trivial_index)


def _orbit(system: System, p: Any, x0: np.ndarray, T: float, M: np.ndarray, xs: np.ndarray,
           xT: np.ndarray, parameter: float) -> PeriodicOrbit:
    """The orbit through ``x0`` of period ``T``; ``xs`` its ``_SAMPLES + 1`` states over one
    period (last = first), for the amplitude."""
    mult, k = _floquet(M, system.rhs(x0, p))
    nontrivial = np.delete(mult, k)
    return PeriodicOrbit(parameter=float(parameter), x0=np.array(x0, float), period=float(T),
                         multipliers=mult, trivial_index=k,
                         stable=bool(np.all(np.abs(nontrivial) < 1.0)),
                         amplitude=_amplitude(xs), monodromy=np.array(M),
                         residual=float(np.max(np.abs(xT - x0))), system=system, params=p)


def shoot_periodic_orbit(system: System, p: Any, x_guess, T_guess: float, *, tol: float = 1e-10,
                         max_iter: int = 30, parameter: float = float("nan")) -> PeriodicOrbit:
    """Periodic orbit near ``(x_guess, T_guess)`` by Newton's method on ``(x0, T)``.

    Converged when the Newton step satisfies ``‖Δ(x0, T)‖∞ ≤ tol·max(1, ‖x0‖∞, T)``.
    ``parameter`` is only recorded in the result.  Raises :class:`ShootingError`
    when Newton does not converge in ``max_iter`` iterations, the bordered matrix
    is singular, the integration fails, or the iterate collapses onto an
    equilibrium (amplitude below ``1e3·tol`` of the state scale).  Raises
    :class:`ValueError`, naming the argument, for a guess that is not finite, a
    non-finite parameter of ``p`` (or a right-hand side that is not finite at the
    guess), a guess on an equilibrium and a bad ``T_guess``, ``tol`` or ``max_iter``.
    """
    xg = _check_state(system, x_guess, "x_guess")
    T = _check_period(T_guess)
    positive_number(tol, "tol")
    max_iter = whole_number(max_iter, "max_iter", 1)
    n = system.dimension
    f_ref = require_finite_rhs(system, p, xg, "x_guess")
    fn = np.linalg.norm(f_ref)
    if not fn > 0:
        raise ValueError("x_guess is an equilibrium (f(x_guess) = 0): the phase condition "
                         "needs a point where the flow moves")
    f_ref = f_ref / fn
    x = xg.copy()
    for _ in range(max_iter):
        fl = _flow(system, p, x, T)
        fT = system.rhs(fl.xT, p)
        R = np.concatenate([fl.xT - x, [f_ref @ (x - xg)]])
        G = np.zeros((n + 1, n + 1))
        G[:n, :n] = fl.M - np.eye(n)
        G[:n, n] = fT
        G[n, :n] = f_ref
        try:
            d = np.linalg.solve(G, -R)
        except np.linalg.LinAlgError as exc:
            raise ShootingError("singular shooting matrix (the orbit degenerates to an "
                                "equilibrium or the multiplier 1 is not simple)") from exc
        x, T = x + d[:n], T + d[n]
        if not (np.all(np.isfinite(x)) and np.isfinite(T) and T > 0):
            raise ShootingError(f"Newton iterate left the admissible set (T = {T:.6g})")
        if np.max(np.abs(d)) <= tol * max(1.0, float(np.max(np.abs(x))), T):
            fl = _flow(system, p, x, T, times=_grid(T, _SAMPLES))
            orbit = _orbit(system, p, x, T, fl.M, fl.saved, fl.xT, parameter)
            if np.max(orbit.amplitude) <= 1e3 * tol * max(1.0, float(np.max(np.abs(x)))):
                raise ShootingError("shooting converged to an equilibrium, not a cycle: start "
                                    "from a guess with a larger amplitude")
            return orbit
    raise ShootingError(f"shooting did not converge in {max_iter} Newton iterations "
                        f"(last step {np.max(np.abs(d)):.3e})")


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


class _CorrectorFailure(Exception):
    pass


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
    n = system.dimension
    name = hopf.parameter
    lo, hi = _parameter_bounds(parameter_bounds)
    step_size = positive_number(step_size, "step_size")
    steps = whole_number(steps, "steps", 1)
    mu_h = finite_number(hopf.value, "hopf.value")
    x_h = finite_state(system, hopf.state, "hopf.state")
    T_h = positive_number(hopf.period, "hopf.period")
    q = np.asarray(hopf.eigenvector, dtype=complex)
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise ValueError(f"hopf.eigenvector = {q.tolist()}: must be {n} finite complex numbers")
    require_finite_rhs(system, system.with_parameter(p, name, mu_h), x_h, "hopf.state")
    s_x = (positive_number(state_scale, "state_scale") if state_scale is not None
           else max(1.0, float(np.max(np.abs(x_h)))))
    if parameter_scale is not None:
        s_mu = positive_number(parameter_scale, "parameter_scale")
    else:
        s_mu = hi - lo if np.isfinite(hi - lo) else max(1.0, abs(mu_h))
    amp0 = (positive_number(amplitude0, "amplitude0") if amplitude0 is not None
            else step_size * s_x)
    max_period = (50.0 * T_h if max_period is None
                  else _positive_or_inf(max_period, "max_period"))
    if max_amplitude is None:
        max_amp = None
    else:
        max_amp = np.broadcast_to(np.asarray(max_amplitude, float), (n,))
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
    cos_turn = math.cos(math.radians(max_turn_deg))
    scale = np.concatenate([np.full(n, s_x), [T_h, s_mu]])
    dmu = 1e-6 * s_mu  # step of the central difference ∂f/∂μ
    i_T, i_mu = n, n + 1

    def params_at(mu):
        return system.with_parameter(p, name, mu)

    def evaluate(v, x_ref, f_ref):
        """Residual of (periodicity, phase), its Jacobian w.r.t. v, and the flow."""
        u = v * scale
        x, T, mu = u[:n], u[i_T], u[i_mu]
        if not (T > 0 and np.all(np.isfinite(u))):
            raise _CorrectorFailure(f"non-admissible iterate (T = {T:.6g})")
        pm = params_at(mu)
        try:
            # Saved: the amplitude grid and the divergence grid over this iterate's period
            # (the last iterate of a corrector describes the orbit it converged to).
            fl = _flow(system, pm, x, T, param=(params_at(mu + dmu), params_at(mu - dmu), dmu),
                       times=np.concatenate([_grid(T, _SAMPLES), _grid(T, _DIVERGENCE_SAMPLES)]))
        except (ShootingError, ValueError) as exc:
            raise _CorrectorFailure(str(exc)) from exc
        R = np.concatenate([fl.xT - x, [f_ref @ (x - x_ref)]])
        G = np.zeros((n + 1, n + 2))
        G[:n, :n] = fl.M - np.eye(n)
        G[:n, i_T] = system.rhs(fl.xT, pm)
        G[:n, i_mu] = fl.dmu
        G[n, :n] = f_ref
        return R, G * scale[None, :], fl, pm

    def correct(v_pred, v_base, t_base, sigma, x_ref, f_ref):
        v = v_pred.copy()
        for it in range(1, max_newton + 1):
            R, Gv, fl, pm = evaluate(v, x_ref, f_ref)
            F = np.concatenate([R, [t_base @ (v - v_base) - sigma]])
            try:
                d = np.linalg.solve(np.vstack([Gv, t_base]), -F)
            except np.linalg.LinAlgError as exc:
                raise _CorrectorFailure("singular corrector matrix") from exc
            v = v + d
            if np.max(np.abs(d)) <= tol:
                return v, Gv, fl, pm, it
        raise _CorrectorFailure(f"corrector did not converge in {max_newton} iterations")

    def tangent(Gv, t_prev):
        rhs_ = np.zeros(n + 2)
        rhs_[-1] = 1.0
        t = np.linalg.solve(np.vstack([Gv, t_prev]), rhs_)
        return t / np.linalg.norm(t)

    def phase_ref(v):
        u = v * scale
        f = np.asarray(system.rhs(u[:n], params_at(u[i_mu])), float)
        return u[:n], f / np.linalg.norm(f)

    def describe(v, fl, pm):
        # M and the saved states belong to the last Newton iterate, within tol of v.
        u = v * scale
        return _orbit(system, pm, u[:n], u[i_T], fl.M, fl.saved[:_SAMPLES + 1], fl.xT, u[i_mu])

    # --- first cycle: fixed projection on Re q, parameter predicted by the normal form.
    rho = amp0 / 2.0
    mu_guesses = [mu_h]
    if hopf.criticality != "degenerate" and hopf.crossing_speed != 0 and np.isfinite(hopf.l1):
        mu_nf = hopf.predicted_parameter(rho)
        mu_guesses = [mu_nf, mu_h, 2 * mu_h - mu_nf]
    v_h = np.concatenate([x_h, [T_h, mu_h]]) / scale
    t0 = np.concatenate([q.real / s_x, [0.0, 0.0]])
    t0 /= np.linalg.norm(t0)
    x_ref0 = x_h + amp0 * q.real
    f_ref0 = np.asarray(system.rhs(x_ref0, params_at(mu_h)), float)
    f_ref0 /= np.linalg.norm(f_ref0)
    first = None
    errors = []
    for mu_g in mu_guesses:
        v_pred = np.concatenate([x_ref0, [T_h, mu_g]]) / scale
        sigma0 = float(t0 @ (v_pred - v_h))
        try:
            first = correct(v_pred, v_h, t0, sigma0, x_ref0, f_ref0)
            break
        except _CorrectorFailure as exc:
            errors.append(f"{name} = {mu_g:.6g}: {exc}")
    if first is None:
        raise ShootingError(f"no cycle of amplitude {amp0:g} near the Hopf point "
                            f"{name} = {mu_h:.6g}: " + "; ".join(errors))
    v_k, Gv, fl, pm, _ = first
    t_k = tangent(Gv, t0)
    s_k = float(t0 @ (v_k - v_h))
    orb = describe(v_k, fl, pm)

    rows: list[PeriodicOrbit] = [orb]
    arclength = [s_k]
    folds: list[CycleFold] = []
    changes: list[tuple[float, str]] = []
    amp_first = float(np.max(orb.amplitude))
    reason, message = "steps", f"reached steps = {steps}"

    def n_unstable(o: PeriodicOrbit) -> int:
        return int(np.sum(np.abs(o.nontrivial_multipliers) > 1.0))

    def refine_fold(v_base, t_base, h, x_ref, f_ref, g0, g1):
        cache = {}

        def g(sig):
            if sig == 0.0:
                return g0
            if sig == h:
                return g1
            v, Gv_, fl_, pm_, _ = correct(v_base + sig * t_base, v_base, t_base, sig, x_ref, f_ref)
            t = tangent(Gv_, t_base)
            cache[sig] = (v, fl_, pm_)
            return t[i_mu]

        try:
            sig = brentq(g, 0.0, h, xtol=1e-10 * h, maxiter=60)
            if sig not in cache:
                sig = min(max(sig, 1e-9 * h), (1.0 - 1e-9) * h)
                g(sig)
            v, fl_, pm_ = cache[sig]
            o = describe(v, fl_, pm_)
            return CycleFold(o.parameter, o.period, o.amplitude)
        except (_CorrectorFailure, ValueError, RuntimeError):
            return None

    h = float(step_size)
    while len(rows) < steps:
        x_ref, f_ref = phase_ref(v_k)
        try:
            v_new, Gv, fl, pm, its = correct(v_k + h * t_k, v_k, t_k, h, x_ref, f_ref)
            t_new = tangent(Gv, t_k)
            if t_new @ t_k < cos_turn:
                raise _CorrectorFailure(f"tangent turned by "
                                        f"{math.degrees(math.acos(min(1.0, t_new @ t_k))):.1f}°")
        except (_CorrectorFailure, np.linalg.LinAlgError) as exc:
            h /= 2.0
            if h < h_min:
                u = v_k * scale
                reason = "shooting_failed"
                message = (f"step fell below min_step = {h_min:.3g} at {name} = {u[i_mu]:.8g}, "
                           f"T = {u[i_T]:.6g}: {exc}")
                break
            continue
        orb = describe(v_new, fl, pm)
        mu_new = orb.parameter
        if not lo <= mu_new <= hi:
            reason = "parameter_bounds"
            message = f"{name} = {mu_new:.8g} left [{lo:g}, {hi:g}]"
            break
        dev = abs(orb.multipliers[orb.trivial_index] - 1.0)
        if dev > trivial_tol:
            reason = "inaccurate"
            message = (f"trivial multiplier off 1 by {dev:.2e} at {name} = {mu_new:.8g}, T = "
                       f"{orb.period:.6g} (largest |multiplier| {abs(orb.multipliers[0]):.3g}): "
                       "single shooting is ill-conditioned here")
            break
        if t_k[i_mu] * t_new[i_mu] < 0:
            fold = refine_fold(v_k, t_k, h, x_ref, f_ref, t_k[i_mu], t_new[i_mu])
            if fold is None:  # fall back to the end nearer the turning point
                turning_up = t_k[i_mu] > 0  # μ was increasing: the fold is a maximum of μ
                pick = max((rows[-1], orb),
                           key=lambda o: o.parameter if turning_up else -o.parameter)
                fold = CycleFold(pick.parameter, pick.period, pick.amplitude)
            folds.append(fold)
        nu_old, nu_new = n_unstable(rows[-1]), n_unstable(orb)
        if nu_old != nu_new:
            changes.append(_stability_change(rows[-1], orb))
        rows.append(orb)
        arclength.append(arclength[-1] + h)
        v_k, t_k = v_new, t_new
        if orb.period > max_period:
            reason = "period"
            message = (f"period T = {orb.period:.6g} exceeds max_period = {max_period:.6g} at "
                       f"{name} = {mu_new:.8g} (approach to a homoclinic orbit?)")
            break
        if max_amp is not None and np.any(orb.amplitude > max_amp):
            reason = "amplitude"
            message = (f"amplitude {orb.amplitude.tolist()} exceeds {max_amp.tolist()} at "
                       f"{name} = {mu_new:.8g}")
            break
        if system.divergence is not None:
            xs = fl.saved[_SAMPLES + 1:]
            if max(system.divergence(xi) for xi in xs) > 0:
                reason = "divergence"
                message = f"the cycle crosses the divergence bound at {name} = {mu_new:.8g}"
                break
        if np.max(orb.amplitude) < 0.25 * amp_first:
            reason = "collapsed"
            message = (f"the cycles shrank back to an equilibrium at {name} = {mu_new:.8g} "
                       "(another Hopf point)")
            break
        if its <= 4:
            h = min(1.5 * h, h_max)

    return CycleBranch(
        name=name,
        parameter=np.array([o.parameter for o in rows]),
        period=np.array([o.period for o in rows]),
        state0=np.array([o.x0 for o in rows]),
        amplitude=np.array([o.amplitude for o in rows]),
        multipliers=np.array([o.multipliers for o in rows]),
        stable=np.array([o.stable for o in rows]),
        arclength=np.array(arclength),
        folds=folds, stability_changes=changes, stop_reason=reason, stop_message=message,
        hopf=hopf, system=system, params=p)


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


def _stability_change(a: PeriodicOrbit, b: PeriodicOrbit) -> tuple[float, str]:
    """Where and how a multiplier crossed the unit circle between orbits ``a`` and ``b``."""
    mb = b.nontrivial_multipliers
    ma = a.nontrivial_multipliers
    # The crossing multiplier: the one of b nearest the unit circle, matched to a.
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
