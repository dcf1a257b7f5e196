"""Layer 4: files — NetCDF with units and provenance."""

from .netcdf import atomic_path, read_dataset, scalar_value, write_dataset
from .provenance import code_version, provenance_attrs

__all__ = ["write_dataset", "read_dataset", "atomic_path", "scalar_value", "provenance_attrs",
           "code_version"]
