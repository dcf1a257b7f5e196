"""Layer 2: analyses generic over any right-hand side ``f(x, p)`` with Jacobian ``J(x, p)``.

Nothing here knows about rockets: a system is a pair of callables taking a state
array ``x`` (last axis the state) and a parameter object, plus a way to change one
parameter (see :class:`~dualspin.engine.system.System`).
"""

from .equilibria import ContinuationError, NewtonError, continue_equilibrium, newton_equilibrium
from .stability import classify_equilibrium, oscillation_modes, sorted_eigenvalues
from .system import System
from .trajectories import Trajectory, integrate

__all__ = ["System", "newton_equilibrium", "continue_equilibrium", "NewtonError",
           "ContinuationError", "sorted_eigenvalues", "oscillation_modes", "classify_equilibrium",
           "integrate", "Trajectory"]
