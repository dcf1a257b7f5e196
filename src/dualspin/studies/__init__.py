"""Layer 3: one function per study kind, ``(config slice) -> xarray.Dataset``.

A study's module is imported when the study is first looked up
(``STUDY_FUNCTIONS["threshold"]`` or ``from dualspin.studies import threshold_study``),
so that a job pays for the imports of its own study only (:mod:`dualspin.lazy`);
``STUDY_FUNCTIONS.module(name)`` says where a study lives without importing it (the
workflow digests a study's code from it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import LazyRegistry, package_dir, package_getattr, type_checking_imports

if TYPE_CHECKING:
    from .calibration import calibrate
    from .critical import critical_trajectory
    from .eigenvalues import equilibrium_eigenvalues
    from .equilibrium import equilibrium_branch
    from .hopf import hopf_study
    from .phase import phase_trajectories
    from .sequence import projection_sequence_study
    from .threshold import threshold_study

#: Study name in the configuration -> the name of the function that runs one of its cases.
_FUNCTIONS = {
    "phase_trajectories": "phase_trajectories",
    "equilibrium_branch": "equilibrium_branch",
    "eigenvalues": "equilibrium_eigenvalues",
    "calibration": "calibrate",
    "projection_sequence": "projection_sequence_study",
    "threshold": "threshold_study",
    "hopf": "hopf_study",
    "critical_trajectory": "critical_trajectory",
}
_WHERE = type_checking_imports(__file__)

#: Study name in the configuration -> the function that runs one of its cases.
STUDY_FUNCTIONS = LazyRegistry("study", {key: (f"{__name__}.{_WHERE[function]}", function)
                                         for key, function in _FUNCTIONS.items()})

__all__ = ["STUDY_FUNCTIONS", "phase_trajectories", "equilibrium_branch",
           "equilibrium_eigenvalues", "calibrate", "projection_sequence_study", "threshold_study",
           "hopf_study", "critical_trajectory"]

__getattr__ = package_getattr(__name__, _WHERE)
__dir__ = package_dir(__name__, __all__)
