r"""How an integration ended: it reached its end time, it diverged, or the solver failed.

:func:`~dualspin.engine.batch.integrate_batch` gives every trajectory a status:

* ``REACHED_END`` (0) — integrated over the whole of ``[0, t_end]``;
* ``DIVERGED`` (1) — the divergence bound ``g(x, p) > 0`` was crossed, or the state
  became non-finite: a property of the motion, and a result;
* ``FAILED`` (2) — the solver could not go on while the state was still finite and
  inside the bound: the step size fell below ten ulps of ``t`` (*step size
  underflow*) or ``max_steps`` step attempts were used.  Nothing is known about
  the motion after the stop, so a failure is neither bounded nor divergent motion.

The two causes of a failure are told apart by the step count: a run stopped by
``max_steps`` has made exactly ``max_steps`` attempts (accepted + rejected), one
stopped by underflow fewer.
"""

from __future__ import annotations

import inspect

import numpy as np

from .batch import STATUS_DIVERGED, STATUS_FAILED, STATUS_OK, BatchSolution, integrate_batch

__all__ = ["REACHED_END", "DIVERGED", "FAILED", "STOP_MEANINGS", "DEFAULT_MAX_STEPS",
           "failure_causes", "failure_reason"]

REACHED_END, DIVERGED, FAILED = STATUS_OK, STATUS_DIVERGED, STATUS_FAILED
#: Meaning of each status, indexed by its code (CF ``flag_meanings`` order).
STOP_MEANINGS = ("reached_end", "diverged", "failed")
#: :func:`integrate_batch`'s own limit on step attempts per trajectory.
DEFAULT_MAX_STEPS: int = inspect.signature(integrate_batch).parameters["max_steps"].default

MAX_STEPS_CAUSE = "max_steps"
UNDERFLOW_CAUSE = "step size underflow"


def failure_causes(sol: BatchSolution, max_steps: int) -> np.ndarray:
    """(N,) the cause of each solver failure: ``"max_steps"`` or ``"step size underflow"``;
    ``""`` for a trajectory that did not fail.  ``max_steps`` is the limit the batch ran with."""
    attempts = sol.n_steps + sol.n_rejected
    causes = np.where(attempts >= max_steps, MAX_STEPS_CAUSE, UNDERFLOW_CAUSE).astype(object)
    causes[sol.status != FAILED] = ""
    return causes


def failure_reason(cause: str, parameter: str, value: float, t_stop: float) -> str:
    """``solver failure (max_steps) at mu = 12.5 at t = 3.2 s``: one failed run in words."""
    return f"solver failure ({cause}) at {parameter} = {value:.10g} at t = {t_stop:.6g} s"
