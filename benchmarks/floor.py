r"""The right-hand-side evaluation floor of batched integration.

An explicit integrator cannot be faster than the evaluations of ``f`` it makes.  For
``N`` trajectories each needing ``E_i`` evaluations of a right-hand side costing ``c``
[ns] each, on ``T`` threads, the floor is

.. math::  t_{floor} = c \, \sum_i E_i / T .

DOP853 makes 12 evaluations per step attempt (11 new stages and ``f(x_{n+1})``, which is
the first stage of the next step), accepted or rejected, and 2 to start (``f(x_0)`` and
the probe of the initial step size, HNW I §II.4), so for a trajectory of ``s`` accepted
and ``r`` rejected steps ``E = 12 (s + r) + 2``.  The cost ``c`` is measured as the
time per call of :func:`dualspin.model.compiled.rocket_rhs_compiled` in a compiled loop
over states of the workload's trajectories, one thread.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from dualspin.model.compiled import rocket_rhs_compiled

EVALS_PER_ATTEMPT = 12
EVALS_AT_START = 2
#: Evaluations per timing of the rhs loop: some 10 ms of work on one core.
_EVALS_PER_TIMING = 200_000


def evaluations(n_steps: np.ndarray, n_rejected: np.ndarray) -> np.ndarray:
    """(N,) evaluations of ``f`` per trajectory, ``12 (s + r) + 2``."""
    return EVALS_PER_ATTEMPT * (np.asarray(n_steps) + np.asarray(n_rejected)) + EVALS_AT_START


@njit
def _rhs_loop(states, params, sweeps):
    """Evaluate ``f`` at every row of ``states`` with that row of ``params``, ``sweeps`` times.

    The sum of two components of every result is returned, so that no call can be
    dropped as dead code.
    """
    out = np.empty(states.shape[1])
    total = 0.0
    for _ in range(sweeps):
        for k in range(states.shape[0]):
            rocket_rhs_compiled(states[k], params[k], out)
            total += out[0] - out[3]
    return total


def rhs_cost_ns(states: np.ndarray, params: np.ndarray, repeats: int) -> tuple[float, float]:
    """Min and median [ns] of the cost of one ``rocket_rhs_compiled`` call.

    ``states`` (K, 4) and ``params`` (K, m) are paired rows; each of ``repeats`` timings
    makes about 2·10⁵ calls.
    """
    states = np.ascontiguousarray(states, dtype=float)
    params = np.ascontiguousarray(params, dtype=float)
    if not np.all(np.isfinite(states)):
        raise ValueError("states for the rhs cost must be finite")
    _rhs_loop(states[:1], params[:1], 1)                     # compile
    sweeps = max(1, math.ceil(_EVALS_PER_TIMING / states.shape[0]))
    calls = sweeps * states.shape[0]
    costs = []
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        _rhs_loop(states, params, sweeps)
        costs.append((time.perf_counter() - start) / calls * 1e9)
    return float(np.min(costs)), float(np.median(costs))
