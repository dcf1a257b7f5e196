"""Every model the package holds, read from the module that builds it, without importing it.

A model module declares itself in one module-level literal, ``MODEL_DECLARATION``:

.. code-block:: python

    MODEL_DECLARATION = {
        "name": "brusselator",            # what a case's ``model:`` names
        "builds": "brusselator_model",    # the function () -> dualspin.model.base.Model
        "order": 10,                      # its place in listings
        "title": "Brusselator, ...",      # one line
        "states": {"x": "1", "y": "1"},   # state names in vector order -> UDUNITS unit
        "parameters": {"a": "1", "b": "1"},   # parameter names -> unit
        "sections": ["x", "y"],           # states with a Poincaré section (projections)
        "divergence_unit": "1",           # unit of its divergence function and bound
    }

Being a literal, the declaration is read from the source: the configuration's
validation, the workflow and the registry of compiled drivers know every model's states,
parameters and units without importing NumPy or Numba.  :func:`load_model` imports the
module and builds the :class:`~dualspin.model.base.Model`; a test holds each built model
to its declaration.  A model of the user's own is one more module in this package
(``docs/models.md``).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

from ..sources import NO_LITERAL, declared_in_package, module_literal

__all__ = ["ModelDeclaration", "DECLARATION_NAME", "DEFAULT_MODEL", "model_catalog",
           "load_model", "model_declaration"]

#: The name of the literal a model module declares itself in.
DECLARATION_NAME = "MODEL_DECLARATION"
#: The model of a case that names none.
DEFAULT_MODEL = "rocket4"

_FIELDS = ("name", "builds", "order", "title", "states", "parameters", "sections",
           "divergence_unit")


@dataclass(frozen=True)
class ModelDeclaration:
    """One model as its module declares it."""

    name: str
    module: str
    builds: str
    order: float
    title: str
    states: Mapping[str, str]        # name -> unit, in state-vector order
    parameters: Mapping[str, str]    # name -> unit
    sections: tuple[str, ...]
    divergence_unit: str             # unit of the divergence function and its bound


def _read(path: Path, module: str) -> list[ModelDeclaration]:
    value = module_literal(path, DECLARATION_NAME)
    if value is NO_LITERAL:
        return []
    if not isinstance(value, dict) or set(value) != set(_FIELDS):
        raise ValueError(f"{path}: {DECLARATION_NAME} must be a dict with the keys "
                         f"{list(_FIELDS)}, got {value!r}")
    text = [k for k in ("name", "builds", "title", "divergence_unit")
            if not (isinstance(value[k], str) and value[k].strip())]
    maps = [k for k in ("states", "parameters") if not (
        isinstance(value[k], dict) and value[k]
        and all(isinstance(n, str) and isinstance(u, str) for n, u in value[k].items()))]
    sections = value["sections"]
    if (text or maps or not isinstance(value["order"], int | float)
            or not isinstance(sections, list) or not set(sections) <= set(value["states"] or {})):
        raise ValueError(f"{path}: {DECLARATION_NAME}: names and title must be non-empty "
                         "strings, order a number, states and parameters non-empty maps of "
                         "names to units, sections a list of states; got "
                         f"{value!r}")
    return [ModelDeclaration(value["name"], module, value["builds"], float(value["order"]),
                             " ".join(value["title"].split()),
                             MappingProxyType(dict(value["states"])),
                             MappingProxyType(dict(value["parameters"])), tuple(sections),
                             value["divergence_unit"])]


@lru_cache(maxsize=None)
def model_catalog(package_dir: str | None = None) -> dict[str, ModelDeclaration]:
    """Every model the modules of the model package declare, in their declared order."""
    folder = Path(package_dir) if package_dir else Path(__file__).resolve().parent
    return declared_in_package(folder, __package__, _read, "model")


def model_declaration(name: str) -> ModelDeclaration:
    """The declaration of model ``name``; :class:`KeyError` naming the models there are."""
    catalog = model_catalog()
    if name not in catalog:
        raise KeyError(f"model {name!r}: must be one of {', '.join(catalog)}")
    return catalog[name]


@lru_cache(maxsize=None)
def load_model(name: str):
    """The :class:`~dualspin.model.base.Model` ``name`` (built once per process)."""
    decl = model_declaration(name)
    return getattr(importlib.import_module(decl.module), decl.builds)()
