"""Layer 3: one function per study kind, ``(config slice) -> xarray.Dataset``."""

from .calibration import calibrate
from .eigenvalues import equilibrium_eigenvalues
from .equilibrium import equilibrium_branch
from .phase import phase_trajectories

#: Study name in the configuration -> the function that runs one of its cases.
STUDY_FUNCTIONS = {
    "phase_trajectories": phase_trajectories,
    "equilibrium_branch": equilibrium_branch,
    "eigenvalues": equilibrium_eigenvalues,
    "calibration": calibrate,
}

__all__ = ["STUDY_FUNCTIONS", "phase_trajectories", "equilibrium_branch",
           "equilibrium_eigenvalues", "calibrate"]
