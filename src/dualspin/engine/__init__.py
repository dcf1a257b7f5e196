"""Layer 2: analyses generic over any right-hand side ``f(x, p)`` with Jacobian ``J(x, p)``.

Nothing here knows about rockets: a system is a pair of callables taking a state
array ``x`` (last axis the state) and a parameter object, plus a way to change one
parameter (see :class:`~dualspin.engine.system.System`).

The names below are imported from their submodules when first used
(``from dualspin.engine import integrate_batch`` imports :mod:`~dualspin.engine.batch`
and what it needs, not SciPy's integrators or the periodic orbits): a job that needs
one analysis does not pay for the import of all of them (:mod:`dualspin.lazy`).  The
``TYPE_CHECKING`` block says where each name lives; for :mod:`dualspin.sources`, a
module that imports names of this package depends on every module listed there.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import package_dir, package_getattr, type_checking_imports

if TYPE_CHECKING:
    from .batch import (STATUS_DIVERGED, STATUS_FAILED, STATUS_OK, BatchSolution,
                        CompiledSystem, integrate_batch)
    from .cycle_branch import CycleBranch, CycleFold
    from .cycle_continuation import continue_cycles_from_hopf
    from .equilibria import (ContinuationError, NewtonError, continue_equilibrium,
                             newton_equilibrium)
    from .hopf import (HopfError, HopfPoint, detect_hopf, eigenvalues_along_branch,
                       first_lyapunov_coefficient, hopf_points_on_branch, refine_hopf,
                       track_eigenvalues)
    from .lyapunov import LyapunovCoefficient, lyapunov_coefficient
    from .sequences import (DIVERGED, FAILED, OSCILLATING, SETTLED, ProjectionSequence,
                            Transition, projection_sequence)
    from .shooting import (PeriodicOrbit, ShootingError, floquet_multipliers, monodromy,
                           sample_orbit, shoot_periodic_orbit)
    from .stability import classify_equilibrium, oscillation_modes, sorted_eigenvalues
    from .system import System
    from .thresholds import (ThresholdBracket, ThresholdLadder, converged_critical_values,
                             critical_values)
    from .trajectories import Trajectory, integrate

__all__ = [
    # equilibria and their stability
    "System", "newton_equilibrium", "continue_equilibrium", "NewtonError", "ContinuationError",
    "sorted_eigenvalues", "oscillation_modes", "classify_equilibrium",
    # single and batched integration
    "integrate", "Trajectory", "CompiledSystem", "BatchSolution", "integrate_batch",
    "STATUS_OK", "STATUS_DIVERGED", "STATUS_FAILED",
    # Hopf points, periodic orbits
    "HopfPoint", "HopfError", "detect_hopf", "hopf_points_on_branch", "refine_hopf",
    "first_lyapunov_coefficient", "lyapunov_coefficient", "LyapunovCoefficient",
    "eigenvalues_along_branch", "track_eigenvalues", "PeriodicOrbit", "CycleBranch", "CycleFold",
    "ShootingError", "monodromy", "floquet_multipliers", "shoot_periodic_orbit", "sample_orbit",
    "continue_cycles_from_hopf",
    # projection sequences and thresholds
    "projection_sequence", "ProjectionSequence", "Transition", "SETTLED", "OSCILLATING",
    "DIVERGED", "FAILED", "critical_values", "converged_critical_values", "ThresholdBracket",
    "ThresholdLadder",
]


__getattr__ = package_getattr(__name__, type_checking_imports(__file__))
__dir__ = package_dir(__name__, __all__)
