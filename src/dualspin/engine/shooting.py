r"""Periodic orbits by single shooting, with their monodromy matrix and Floquet multipliers.

Flow and monodromy
    ``φ_t(x0)`` and ``M = ∂φ_T/∂x0`` from the state together with the variational
    equations ``Φ' = J(x) Φ``, ``Φ(0) = I`` (``n + n²`` equations), and on request the
    parametric one ``y' = J y + ∂f/∂μ``, ``y(0) = 0``, whose ``y(T) = ∂φ_T/∂μ``
    (``∂f/∂μ`` by the central difference ``(f(p₊) − f(p₋))/(2h)``), integrated by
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
    ``⟨f(x̂), x0 − x̂⟩ = 0`` (``x̂`` the guess), bordered system

    .. math:: \begin{pmatrix} M − I & f(φ_T(x_0)) \\ f(\hat x)^T & 0 \end{pmatrix}
              \begin{pmatrix} Δx_0 \\ ΔT \end{pmatrix} = −\begin{pmatrix}
              φ_T(x_0) − x_0 \\ ⟨f(\hat x), x_0 − \hat x⟩ \end{pmatrix}.

Inputs are a :class:`~dualspin.engine.system.System`, its parameters ``p``, states
``x0`` of shape ``(n,)`` in the system's units and periods ``T`` in its time units.
Outputs: :class:`PeriodicOrbit` (period, multipliers, amplitude per component,
monodromy), :class:`VariationalFlow` (the state, ``M`` and ``∂φ_T/∂μ`` at ``T`` and the
states at the times asked for).  A failed or non-finite integration, a Newton
iteration that does not converge and an orbit that collapses onto an equilibrium
raise :class:`ShootingError`; a bad argument raises :class:`ValueError` naming it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numba
import numpy as np

from .batch import STATUS_DIVERGED, STATUS_OK, integrate_batch
from .checks import finite_state, positive_number, require_finite_rhs, whole_number
from .system import System
from .variational import variational_parameters, variational_start, variational_system

__all__ = ["ShootingError", "PeriodicOrbit", "VariationalFlow", "variational_flow", "monodromy",
           "floquet_multipliers", "orbit_amplitude", "period_grid", "describe_orbit",
           "sample_orbit", "shoot_periodic_orbit", "RTOL", "ATOL", "MAX_STEPS",
           "AMPLITUDE_SAMPLES"]

RTOL, ATOL = 1e-11, 1e-12
#: Step attempts per flow of the compiled integrator before it counts as failed (a flow
#: over one period takes tens to a few thousand steps).
MAX_STEPS = 200_000
#: Samples per period for the amplitude (extrema refined by a parabola through the
#: three samples around each, which makes the error O(N⁻⁴) of the amplitude).
AMPLITUDE_SAMPLES = 512


class ShootingError(RuntimeError):
    """Shooting for a periodic orbit did not converge (or converged to an equilibrium)."""


class VariationalFlow(NamedTuple):
    """The flow over ``[0, T]`` with its variational equations.

    ``xT = φ_T(x0)`` (n,); ``M = ∂φ_T/∂x0`` (n, n), ``None`` without the variational
    equations; ``dmu = ∂φ_T/∂μ`` (n,), ``None`` without the parametric one; ``saved``
    (k, n) the states at the ``k`` times asked for, ``None`` when none were.
    """

    xT: np.ndarray
    M: np.ndarray | None
    dmu: np.ndarray | None
    saved: np.ndarray | None


def _period(T) -> float:
    return positive_number(T, "T", unit=" (time units of the system)")


def period_grid(T: float, num: int) -> np.ndarray:
    """``num + 1`` equally spaced times ``t_k = k T/num`` over one period ``[0, T]``."""
    return np.linspace(0.0, T, num + 1)


def variational_flow(system: System, p: Any, x0: np.ndarray, T: float, *,
                     variational: bool = True, param: tuple[Any, Any, float] | None = None,
                     times=None) -> VariationalFlow:
    """Integrate ``x`` (and ``Φ``, and ``∂x/∂μ`` if ``param = (p₊, p₋, h)``) over ``[0, T]``.

    ``x0`` (n,) must be finite and ``T > 0`` (the callers check them); ``p₊, p₋`` are
    ``p`` with the parameter ``μ`` at ``μ ± h``.  ``times`` (in ``[0, T]``) are where
    the states are saved, from the dense output.  Raises :class:`ShootingError` when
    the integration fails or ends non-finite, :class:`ValueError` when ``system.pack``
    does not give one number per parameter of the compiled system.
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


def _compiled_flow(system, p, x0, T, variational, param, times) -> VariationalFlow:
    """:func:`variational_flow` on the compiled extended system ``z = (x, vec Φ, y)``.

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
    return VariationalFlow(zT[:n].copy(), M, dmu, saved)


class _ExtendedRhs:
    """The right-hand side of ``(x, vec Φ, y)`` on the NumPy model, for SciPy's integrator."""

    def __init__(self, system: System, p: Any, variational: bool, param):
        self.system, self.p, self.variational, self.param = system, p, variational, param

    def __call__(self, _t, y):
        system, p, n = self.system, self.p, self.system.dimension
        x = y[:n]
        f = system.rhs(x, p)
        if not self.variational:
            return f
        J = system.jacobian(x, p)
        parts = [f, (J @ y[n:n + n * n].reshape(n, n)).ravel()]
        if self.param is not None:
            p_plus, p_minus, h = self.param
            fmu = (system.rhs(x, p_plus) - system.rhs(x, p_minus)) / (2.0 * h)
            parts.append(J @ y[n + n * n:] + fmu)
        return np.concatenate(parts)


def _scipy_flow(system, p, x0, T, variational, param, times) -> VariationalFlow:
    """:func:`variational_flow` by SciPy's DOP853 on the NumPy right-hand side and Jacobian."""
    from scipy.integrate import solve_ivp

    n = system.dimension
    y0 = [x0]
    if variational:
        y0.append(np.eye(n).ravel())
        if param is not None:
            y0.append(np.zeros(n))
    with np.errstate(all="ignore"):
        sol = solve_ivp(_ExtendedRhs(system, p, variational, param), (0.0, T), np.concatenate(y0),
                        method="DOP853", rtol=RTOL, atol=ATOL, dense_output=times is not None)
    yT = sol.y[:, -1]
    if not sol.success or not np.all(np.isfinite(yT)):
        raise ShootingError(f"integration over T = {T:.6g} failed: {sol.message}")
    M = yT[n:n + n * n].reshape(n, n) if variational else None
    dmu = yT[n + n * n:] if (variational and param is not None) else None
    saved = sol.sol(np.asarray(times, float))[:n].T if times is not None else None
    return VariationalFlow(yT[:n], M, dmu, saved)


def monodromy(system: System, p: Any, x0, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``(φ_T(x0), M)``: the state after time ``T`` and the monodromy ``M = ∂φ_T/∂x0`` (n, n)."""
    x0 = finite_state(system, x0, "x0")
    T = _period(T)
    require_finite_rhs(system, p, x0, "x0")
    fl = variational_flow(system, p, x0, T)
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


def orbit_amplitude(x: np.ndarray) -> np.ndarray:
    """Half peak-to-peak amplitude ``(max − min)/2`` of each column of periodic samples.

    ``x`` is ``(N + 1, n)``, equally spaced over one period, the last row the first
    again.  Each extremum is the vertex of the parabola through the sample at the
    extreme and its two neighbours (cyclically), ``b − (c − a)²/(8(a − 2b + c))``,
    which makes the error of a smooth orbit's amplitude O(N⁻⁴).  Same units as ``x``.
    """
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
    x0 = finite_state(system, x0, "x0")
    num = whole_number(num, "num", 2)
    T = _period(T)
    require_finite_rhs(system, p, x0, "x0")
    t = period_grid(T, num)
    return t, variational_flow(system, p, x0, T, variational=False, times=t).saved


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


def describe_orbit(system: System, p: Any, x0: np.ndarray, T: float, M: np.ndarray,
                   xs: np.ndarray, xT: np.ndarray, parameter: float) -> PeriodicOrbit:
    """The orbit through ``x0`` of period ``T`` from its flow.

    ``M`` (n, n) is its monodromy, ``xs`` its ``AMPLITUDE_SAMPLES + 1`` states over one
    period (last = first; :func:`orbit_amplitude`) and ``xT = φ_T(x0)``, whose distance
    from ``x0`` is the residual.  The multipliers are the eigenvalues of ``M``; the
    trivial one has the eigenvector best aligned with ``f(x0)`` among those within
    0.5 of 1, and the orbit is stable when every other one has ``|μ| < 1``.
    """
    mult, k = _floquet(M, system.rhs(x0, p))
    nontrivial = np.delete(mult, k)
    return PeriodicOrbit(parameter=float(parameter), x0=np.array(x0, float), period=float(T),
                         multipliers=mult, trivial_index=k,
                         stable=bool(np.all(np.abs(nontrivial) < 1.0)),
                         amplitude=orbit_amplitude(xs), monodromy=np.array(M),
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
    xg = finite_state(system, x_guess, "x_guess")
    T = _period(T_guess)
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
        fl = variational_flow(system, p, x, T)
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
            fl = variational_flow(system, p, x, T, times=period_grid(T, AMPLITUDE_SAMPLES))
            orbit = describe_orbit(system, p, x, T, fl.M, fl.saved, fl.xT, parameter)
            if np.max(orbit.amplitude) <= 1e3 * tol * max(1.0, float(np.max(np.abs(x)))):
                raise ShootingError("shooting converged to an equilibrium, not a cycle: start "
                                    "from a guess with a larger amplitude")
            return orbit
    raise ShootingError(f"shooting did not converge in {max_iter} Newton iterations "
                        f"(last step {np.max(np.abs(d)):.3e})")
