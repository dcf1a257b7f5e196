"""Layer 3: one function per study kind, ``(config slice) -> xarray.Dataset``."""

from .calibration import calibrate
from .critical import critical_trajectory
from .eigenvalues import equilibrium_eigenvalues
from .equilibrium import equilibrium_branch
from .hopf import hopf_study
from .phase import phase_trajectories
from .sequence import projection_sequence_study
from .threshold import threshold_study

#: Study name in the configuration -> the function that runs one of its cases.
STUDY_FUNCTIONS = {
    "phase_trajectories": phase_trajectories,
    "equilibrium_branch": equilibrium_branch,
    "eigenvalues": equilibrium_eigenvalues,
    "calibration": calibrate,
    "projection_sequence": projection_sequence_study,
    "threshold": threshold_study,
    "hopf": hopf_study,
    "critical_trajectory": critical_trajectory,
}

__all__ = ["STUDY_FUNCTIONS", "phase_trajectories", "equilibrium_branch",
           "equilibrium_eigenvalues", "calibrate", "projection_sequence_study", "threshold_study",
           "hopf_study", "critical_trajectory"]
