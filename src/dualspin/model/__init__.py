"""Layer 1: the models, pure mathematics without I/O.

A model is one :class:`~dualspin.model.base.Model` object (its states, parameters,
right-hand side and Jacobian in NumPy and compiled, divergence and sections), built by
a module of this package that declares it (:mod:`dualspin.model.catalog`):
:mod:`~dualspin.model.rocket4`, the dual-spin rocket, and
:mod:`~dualspin.model.brusselator`.  The rocket's equations and parameters are also
exported here under their own names.

The names below are imported from their submodules when first used (:mod:`dualspin.lazy`),
so that reading the catalog of models imports neither NumPy nor Numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import package_dir, package_getattr, type_checking_imports

if TYPE_CHECKING:
    from .base import Model, Quantity
    from .catalog import DEFAULT_MODEL, load_model, model_catalog
    from .equations import (STATE_NAMES, STATE_UNITS, air_relative_angle_of_attack, jacobian,
                            rhs, total_angle_of_attack)
    from .parameters import (FIELD_SPECS, LIFT_WIND_MODES, PAPER_SYMBOLS, ParameterError,
                             RocketParameters)

__all__ = ["Model", "Quantity", "DEFAULT_MODEL", "load_model", "model_catalog",
           "RocketParameters", "ParameterError", "FIELD_SPECS", "PAPER_SYMBOLS", "LIFT_WIND_MODES",
           "rhs", "jacobian", "total_angle_of_attack", "air_relative_angle_of_attack", "STATE_NAMES",
           "STATE_UNITS"]

__getattr__ = package_getattr(__name__, type_checking_imports(__file__))
__dir__ = package_dir(__name__, __all__)
