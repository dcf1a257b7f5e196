"""Layer 3: one function per study kind, ``(config slice) -> xarray.Dataset``.

A study is one module: it declares itself in ``STUDY_DECLARATION``
(:mod:`dualspin.studies.catalog`: its configuration name, its function, its title),
which the registry below, the command line and the report read without importing it.
A study's module is imported when the study is first looked up
(``STUDY_FUNCTIONS["threshold"]`` or ``from dualspin.studies import threshold_study``),
so that a job pays for the imports of its own study only (:mod:`dualspin.lazy`);
``STUDY_FUNCTIONS.module(name)`` says where a study lives without importing it (the
workflow digests a study's code from it).
"""

from __future__ import annotations

from ..lazy import LazyRegistry, package_dir, package_getattr
from .catalog import study_catalog

#: Study name in the configuration -> the function that runs one of its cases.
STUDY_FUNCTIONS = LazyRegistry("study", {name: (decl.module, decl.runs)
                                         for name, decl in study_catalog().items()})

_WHERE = STUDY_FUNCTIONS.attributes()

__all__ = ["STUDY_FUNCTIONS", *_WHERE]

__getattr__ = package_getattr(__name__, _WHERE)
__dir__ = package_dir(__name__, __all__)
