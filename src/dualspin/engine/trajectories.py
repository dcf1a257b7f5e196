"""Single-trajectory integration with a divergence stop.

Uses SciPy's DOP853 (Dormand–Prince 8(5,3)) with dense output, sampled on a fixed
time grid.  Divergence — ``system.divergence(x) > 0`` or a non-finite state — is a
terminal event; the trajectory is returned up to that time with its status, never
raised as an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .checks import finite_state, positive_number, require_finite_rhs
from .system import System

__all__ = ["Trajectory", "integrate"]


@dataclass(frozen=True)
class Trajectory:
    """Samples ``state[k, :]`` at ``time[k]`` [s]; NaN after a divergence.

    ``diverged`` tells whether the divergence bound was crossed and ``t_diverged``
    when (NaN if it was not).
    """

    time: np.ndarray
    state: np.ndarray
    diverged: bool
    t_diverged: float


def integrate(system: System, p: Any, x0, t_end: float, dt: float, *, rtol: float = 1e-10,
              atol: float = 1e-12) -> Trajectory:
    """Integrate from ``x0`` over ``[0, t_end]`` [s], sampling every ``dt`` [s].

    Bad input (a state, a time or a tolerance that is not a finite number in range,
    a non-finite parameter of ``p``, a right-hand side not finite at ``x0``) raises
    :class:`ValueError`; a divergence of the motion is a result, not an error.
    """
    # SciPy's integrators cost tenths of a second to import: only a caller pays for them.
    from scipy.integrate import solve_ivp

    t_end = positive_number(t_end, "t_end", unit=" [s]")
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        dt = float("nan")
    if not (np.isfinite(dt) and 0 < dt <= t_end):
        raise ValueError(f"dt = {dt!r}: must be a finite number in (0, t_end = {t_end}] [s]")
    positive_number(rtol, "rtol")
    positive_number(atol, "atol")
    x0 = finite_state(system, x0, "x0")
    # A NaN parameter would otherwise end the run at t = 0 and be reported as a divergence.
    require_finite_rhs(system, p, x0, "x0")
    n = int(round(t_end / dt)) + 1
    t_eval = np.linspace(0.0, dt * (n - 1), n)

    def f(_t, x):
        return system.rhs(x, p)

    events = []
    if system.divergence is not None:
        def diverge(_t, x):
            g = system.divergence(x)
            return g if np.isfinite(g) else 1.0
        diverge.terminal = True
        diverge.direction = 1.0
        events.append(diverge)
    with np.errstate(all="ignore"):
        sol = solve_ivp(f, (0.0, t_eval[-1]), x0, method="DOP853", t_eval=t_eval,
                        events=events or None, rtol=rtol, atol=atol)
    state = np.full((n, system.dimension), np.nan)
    state[: sol.y.shape[1]] = sol.y.T
    diverged = sol.status == 1 or not sol.success
    if sol.status == 1:
        t_div = float(sol.t_events[0][0])
    elif not sol.success:
        t_div = float(sol.t[-1]) if sol.t.size else 0.0
    else:
        t_div = float("nan")
    return Trajectory(t_eval, state, bool(diverged), t_div)
