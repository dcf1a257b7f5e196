"""Figures and tables of the paper, drawn from study Datasets.

Each function takes the study outputs and an output base path (no extension) and
writes ``<base>.png`` and ``<base>.svg`` (and, for Table 3, ``<base>.csv`` and
``<base>.md``).

A figure is one module: it declares its figures in ``FIGURE_DECLARATIONS``
(:mod:`dualspin.figures.catalog`), which the registry below, the workflow's rule and the
report read without importing the module.  The module is imported when the figure is
first looked up (:mod:`dualspin.lazy`): ``FIGURES.module(name)`` says where a figure is
drawn without importing Matplotlib (the workflow digests a figure's code from it), and
``from dualspin.figures import <drawing function>`` works as well.
"""

from ..lazy import LazyRegistry, package_dir, package_getattr
from .catalog import figure_catalog

#: Figure name -> the function that draws it.
FIGURES = LazyRegistry("figure", {name: (decl.module, decl.draws)
                                  for name, decl in figure_catalog().items()})

_WHERE = FIGURES.attributes()

__all__ = ["FIGURES", *_WHERE]

__getattr__ = package_getattr(__name__, _WHERE)
__dir__ = package_dir(__name__, __all__)
