"""Layer 4: files — NetCDF with units and provenance, atomic writes, plain input errors.

The NetCDF reader and writer (and with them xarray) are imported at their first use
(:mod:`dualspin.lazy`): the errors, the atomic writes and the code versions cost no
xarray import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import package_dir, package_getattr, type_checking_imports
from .atomic import atomic_path
from .errors import DiskFullError, InputError, Interrupted
from .provenance import code_version, provenance_attrs

if TYPE_CHECKING:
    from .netcdf import (flag_codes, read_dataset, require_variables, scalar_value, source_of,
                         write_dataset)

__all__ = ["write_dataset", "read_dataset", "atomic_path", "scalar_value", "source_of",
           "require_variables", "provenance_attrs", "code_version", "InputError",
           "DiskFullError", "Interrupted", "flag_codes"]

__getattr__ = package_getattr(__name__, type_checking_imports(__file__))
__dir__ = package_dir(__name__, __all__)
