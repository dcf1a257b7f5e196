"""Layer 4: files — NetCDF with units and provenance, atomic writes, plain input errors."""

from .atomic import atomic_path
from .errors import DiskFullError, InputError, Interrupted
from .netcdf import (flag_codes, read_dataset, require_variables, scalar_value, source_of,
                     write_dataset)
from .provenance import code_version, provenance_attrs

__all__ = ["write_dataset", "read_dataset", "atomic_path", "scalar_value", "source_of",
           "require_variables", "provenance_attrs", "code_version", "InputError",
           "DiskFullError", "Interrupted", "flag_codes"]
