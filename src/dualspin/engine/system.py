"""The dynamical-system contract every analysis of the engine works on."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["System"]


@dataclass(frozen=True)
class System:
    """An autonomous ODE ``x' = f(x, p)``.

    Attributes
    ----------
    rhs:
        ``f(x, p) -> array`` of the same shape as ``x`` (state on the last axis).
    jacobian:
        ``J(x, p) -> array`` of shape ``x.shape + (n,)``, ``J[..., i, j] = ∂f_i/∂x_j``.
    with_parameter:
        ``with_parameter(p, name, value) -> p'``: a copy of ``p`` with one parameter
        changed; used by continuation and sweeps.
    state_names:
        Names of the state components, for labelled output.
    divergence:
        Optional ``g(x) -> float``; a trajectory is called divergent once
        ``g(x) > 0`` (e.g. total angle of attack minus its bound).
    """

    rhs: Callable[[np.ndarray, Any], np.ndarray]
    jacobian: Callable[[np.ndarray, Any], np.ndarray]
    with_parameter: Callable[[Any, str, float], Any]
    state_names: tuple[str, ...]
    divergence: Callable[[np.ndarray], float] | None = None

    def __post_init__(self):
        for name in ("rhs", "jacobian", "with_parameter"):
            if not callable(getattr(self, name)):
                raise TypeError(f"System.{name} = {getattr(self, name)!r}: must be callable")
        if self.divergence is not None and not callable(self.divergence):
            raise TypeError(f"System.divergence = {self.divergence!r}: must be callable or None")
        names = self.state_names
        if (not isinstance(names, tuple) or not names
                or not all(isinstance(n, str) and n for n in names)):
            raise ValueError(f"System.state_names = {names!r}: must be a non-empty tuple of "
                             "non-empty strings, one per state component")

    @property
    def dimension(self) -> int:
        return len(self.state_names)
