"""Figures and tables of the paper, drawn from study Datasets.

Each function takes the study outputs and an output base path (no extension) and
writes ``<base>.png`` and ``<base>.svg`` (and, for Table 3, ``<base>.csv`` and
``<base>.md``).
"""

from .equilibrium import equilibrium_branches
from .phase import phase_portraits
from .table3 import table3_comparison

#: Figure name -> the function that draws it.
FIGURES = {
    "fig3": phase_portraits,
    "fig4": equilibrium_branches,
    "table3": table3_comparison,
}

__all__ = ["FIGURES", "phase_portraits", "equilibrium_branches", "table3_comparison"]
