"""The dynamical-system contract every analysis of the engine works on."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

if TYPE_CHECKING:
    from .batch import CompiledSystem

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
    compiled, jacobian_compiled, pack:
        Optional compiled counterpart, all three or none: ``compiled`` the same ODE
        as an autonomous :class:`~dualspin.engine.batch.CompiledSystem` (same state names),
        ``jacobian_compiled`` an ``@njit`` ``jac(x, p, out) -> None`` writing
        ``out[i, j] = ∂f_i/∂x_j`` into ``out`` (n, n), and ``pack(p) -> (m,)`` the
        parameter vector of ``p`` ordered as ``compiled.parameter_names``.  The
        periodic-orbit analysis then integrates the variational equations with the
        compiled integrator (:mod:`dualspin.engine.variational`) instead of SciPy.
    """

    rhs: Callable[[np.ndarray, Any], np.ndarray]
    jacobian: Callable[[np.ndarray, Any], np.ndarray]
    with_parameter: Callable[[Any, str, float], Any]
    state_names: tuple[str, ...]
    divergence: Callable[[np.ndarray], float] | None = None
    compiled: CompiledSystem | None = None
    jacobian_compiled: Any = None
    pack: Callable[[Any], np.ndarray] | None = None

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
        self._check_compiled()

    def _check_compiled(self) -> None:
        parts = {"compiled": self.compiled, "jacobian_compiled": self.jacobian_compiled,
                 "pack": self.pack}
        given = [k for k, v in parts.items() if v is not None]
        if not given:
            return
        if len(given) != len(parts):
            missing = ", ".join(k for k in parts if k not in given)
            raise ValueError(f"System.{', System.'.join(given)} given without System.{missing}: "
                             "the compiled counterpart needs compiled, jacobian_compiled and "
                             "pack together")
        from numba.core.dispatcher import Dispatcher

        from .batch import CompiledSystem
        if not isinstance(self.compiled, CompiledSystem):
            raise TypeError(f"System.compiled = {self.compiled!r}: must be a CompiledSystem")
        if self.compiled.time_dependent:
            raise ValueError("System.compiled: its right-hand side depends on time; the "
                             "compiled counterpart of a System is autonomous, f(x, p), like "
                             "the System (its variational equations need that)")
        if self.compiled.state_names != self.state_names:
            raise ValueError(f"System.compiled.state_names = {self.compiled.state_names!r}: must "
                             f"be the state names of the system, {self.state_names!r}")
        if not isinstance(self.jacobian_compiled, Dispatcher):
            raise TypeError(f"System.jacobian_compiled = {self.jacobian_compiled!r}: must be a "
                            "numba @njit function jac(x, p, out) -> None")
        if not callable(self.pack):
            raise TypeError(f"System.pack = {self.pack!r}: must be callable, pack(p) -> "
                            "parameter vector")

    @property
    def dimension(self) -> int:
        return len(self.state_names)
