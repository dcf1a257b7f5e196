"""Figures and tables of the paper, drawn from study Datasets.

Each function takes the study outputs and an output base path (no extension) and
writes ``<base>.png`` and ``<base>.svg`` (and, for Table 3, ``<base>.csv`` and
``<base>.md``).

A figure's module is imported when the figure is first looked up (:mod:`dualspin.lazy`):
``FIGURES.module(name)`` says where a figure is drawn without importing Matplotlib
(the workflow digests a figure's code from it).
"""

from typing import TYPE_CHECKING

from ..lazy import LazyRegistry, package_dir, package_getattr, type_checking_imports

if TYPE_CHECKING:
    from .critical import critical_trajectory
    from .equilibrium import equilibrium_branches
    from .hopf import hopf_analysis
    from .phase import phase_portraits
    from .portrait import limit_cycle_portrait
    from .sequences import (damping_moment_sequences, density_sequence, static_moment_sequences,
                            wind_density_sequences, wind_sequence)
    from .table3 import table3_comparison

#: Figure name -> the name of the function that draws it.
_FUNCTIONS = {
    "fig3": "phase_portraits",
    "fig4": "equilibrium_branches",
    "table3": "table3_comparison",
    "fig6": "density_sequence",
    "fig7": "limit_cycle_portrait",
    "fig8": "wind_density_sequences",
    "fig9": "wind_sequence",
    "fig10": "static_moment_sequences",
    "fig11": "damping_moment_sequences",
    "fig12": "critical_trajectory",
    "hopf": "hopf_analysis",
}
_WHERE = type_checking_imports(__file__)

#: Figure name -> the function that draws it.
FIGURES = LazyRegistry("figure", {key: (f"{__name__}.{_WHERE[function]}", function)
                                  for key, function in _FUNCTIONS.items()})

__all__ = ["FIGURES", "phase_portraits", "equilibrium_branches", "table3_comparison",
           "density_sequence", "limit_cycle_portrait", "wind_density_sequences",
           "wind_sequence", "static_moment_sequences", "damping_moment_sequences",
           "critical_trajectory", "hopf_analysis"]

__getattr__ = package_getattr(__name__, _WHERE)
__dir__ = package_dir(__name__, __all__)
