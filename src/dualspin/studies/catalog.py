"""What each study is, read from the module that runs it, without importing it.

A study module declares itself in one module-level literal, ``STUDY_DECLARATION``:

.. code-block:: python

    STUDY_DECLARATION = {
        "name": "eigenvalues",                    # the study's key in the configuration
        "runs": "equilibrium_eigenvalues",        # the function, (slice) -> xarray.Dataset
        "order": 3,                               # its place in listings
        "title": "Jacobian eigenvalues at the equilibrium under wind (Table 3)",
        "setting_units": {},                      # optional: see below
        "integrates": [],                         # optional: see below
        "slice": "case",                          # optional: see below
        "schema": {                               # its configuration block (below)
            "settings": {"max_steps": {"type": "integer", "minimum": 1}},
            "required": [],
            "case": {"required": ["feature_point", "wy2", "wz2"],
                     "properties": {"feature_point": {"type": "string"}, ...}},
        },
    }

``setting_units`` names the unit of each setting of the study's block or of its cases
that is a ``{value, unit}`` quantity (``{"duration": "s"}``); the configuration's
validation requires those units (:func:`dualspin.config.validate`).  ``integrates``
lists the compiled drivers its cases integrate with, of their model: ``trajectories``
(plain), ``sections`` (with the Poincaré section of the case's ``component``) and
``variational`` (the variational equations); :mod:`dualspin.studies.kernels` compiles
them before the study's jobs start.  ``slice`` says which feature points a case's job
reads: ``"case"`` (the default) those its case names (``feature_point`` and a
comparison's), ``"all"`` every one.  ``merges`` (optional) names the function that merges a case's
chunks: such a study's function takes ``chunk=(k, N)`` and then returns the k-th of N
parts of the case, which ``merges(slice, parts)`` combines into the case's result; the
workflow runs each part as a job of its own (``chunks`` in the study's block) and the
merge as another.  ``schema`` is the study's block of the configuration: its
settings (each a JSON schema; ``$ref`` names the definitions of
``dualspin/data/config.schema.yaml``), which of them are required, and the keys of one
case (``required`` and ``properties``: the case's settings, overrides and claims).
:meth:`StudyDeclaration.block_schema` wraps them in the JSON schema of the block, no
other key allowed, cases named by ``$defs/case_name``; the validation puts it under
``studies`` (:func:`dualspin.config.study_schema`).  The title becomes
the ``title`` attribute of every NetCDF file the study writes and its line in
``dualspin run --help``.  Being a literal, the declaration is read from the
source (:func:`dualspin.sources.module_literal`): the registry of studies, the command
line and the report learn every study without importing NumPy, SciPy or Numba, and a
study declared without a title is refused when the registry is built, before any study
runs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

from ..model.catalog import DEFAULT_MODEL, model_declaration
from ..sources import NO_LITERAL, declared_in_package, module_literal

__all__ = ["StudyDeclaration", "DECLARATION_NAME", "read_study_declaration", "study_catalog",
           "case_modules"]

#: The name of the literal a study module declares itself in.
DECLARATION_NAME = "STUDY_DECLARATION"

_FIELDS = ("name", "runs", "order", "title")
_OPTIONAL = ("setting_units", "integrates", "slice", "schema", "merges")
_SLICES = ("case", "all")
#: The block of a study that declares no schema: any mapping with cases.
_ANY_BLOCK = {"settings": {}, "required": [], "case": {"required": [], "properties": {}},
              "any": True}
_KINDS = ("trajectories", "sections", "variational")


@dataclass(frozen=True)
class StudyDeclaration:
    """One study: where it runs and how its outputs are titled."""

    name: str
    module: str          # dotted name of the module that runs it
    runs: str            # the function's name in it: (config slice) -> xarray.Dataset
    order: float
    title: str           # the NetCDF title of its outputs, one line
    setting_units: Mapping[str, str] = field(default_factory=dict)   # setting -> unit
    integrates: tuple[str, ...] = ()   # the kinds of compiled driver its cases use
    slice: str = "case"                # which feature points a case's job reads
    schema: Mapping = field(default_factory=lambda: MappingProxyType(_ANY_BLOCK))
    merges: str = ""                   # the function merging its chunks ("": not chunked)

    def block_schema(self) -> dict:
        """The JSON schema of the study's configuration block (module notes); a study
        that declares no schema accepts any mapping with cases."""
        s = self.schema
        if s.get("any"):
            return {"type": "object", "required": ["cases"]}
        case = {"type": "object", "additionalProperties": False,
                "required": list(s["case"]["required"]),
                "properties": dict(s["case"]["properties"])}
        return {"type": "object", "additionalProperties": False,
                "required": [*s["required"], "cases"],
                "properties": {**s["settings"],
                               "cases": {"type": "object",
                                         "propertyNames": {"$ref": "#/$defs/case_name"},
                                         "additionalProperties": case}}}


def read_study_declaration(path: str | Path, module: str) -> StudyDeclaration | None:
    """The study module ``module`` (source file ``path``) declares, or None."""
    path = Path(path)
    value = module_literal(path, DECLARATION_NAME)
    if value is NO_LITERAL:
        return None
    if not isinstance(value, dict) or not set(_FIELDS) <= set(value) <= set(_FIELDS + _OPTIONAL):
        raise ValueError(f"{path}: {DECLARATION_NAME} must be a dict with the keys "
                         f"{list(_FIELDS)} (and optionally {list(_OPTIONAL)}), got {value!r}")
    units = value.get("setting_units", {})
    if not (isinstance(units, dict) and all(isinstance(k, str) and isinstance(u, str)
                                            for k, u in units.items())):
        raise ValueError(f"{path}: {DECLARATION_NAME}: 'setting_units' must map setting "
                         f"names to unit strings, got {units!r}")
    kinds = value.get("integrates", [])
    if not (isinstance(kinds, list) and set(kinds) <= set(_KINDS)):
        raise ValueError(f"{path}: {DECLARATION_NAME}: 'integrates' must be a list of "
                         f"{list(_KINDS)}, got {kinds!r}")
    schema = value.get("schema", _ANY_BLOCK)
    if value.get("slice", "case") not in _SLICES or not _is_block(schema):
        raise ValueError(f"{path}: {DECLARATION_NAME}: 'slice' must be one of {list(_SLICES)} "
                         "and 'schema' a dict {'settings': {name: schema}, 'required': [names], "
                         "'case': {'required': [keys], 'properties': {key: schema}}}, got "
                         f"{value.get('slice')!r}, {schema!r}")
    text = [key for key in ("name", "runs", "title") if not (isinstance(value[key], str)
                                                             and value[key].strip())]
    if text or not isinstance(value["order"], int | float):
        raise ValueError(f"{path}: {DECLARATION_NAME}: {text or ['order']} must be "
                         f"{'non-empty strings' if text else 'a number'}, got {value!r}")
    merges = value.get("merges", "")
    if not isinstance(merges, str):
        raise ValueError(f"{path}: {DECLARATION_NAME}: 'merges' must name a function of the "
                         f"module, got {merges!r}")
    return StudyDeclaration(value["name"], module, value["runs"], float(value["order"]),
                            " ".join(value["title"].split()), MappingProxyType(dict(units)),
                            tuple(kinds), value.get("slice", "case"), schema, merges)


def _is_block(schema) -> bool:
    """Whether ``schema`` has the form of a declared configuration block (module notes)."""
    if not isinstance(schema, dict) or not {"settings", "required", "case"} <= set(schema):
        return False
    case = schema["case"]
    return (isinstance(schema["settings"], dict) and isinstance(schema["required"], list)
            and isinstance(case, dict) and isinstance(case.get("required"), list)
            and isinstance(case.get("properties"), dict))


@lru_cache(maxsize=None)
def study_catalog(package_dir: str | None = None) -> dict[str, StudyDeclaration]:
    """Every study the modules of the studies package declare, in their declared order.

    ``package_dir`` defaults to this package's directory.  Raises :class:`ValueError`
    naming both modules when two declare the same study.
    """
    folder = Path(package_dir) if package_dir else Path(__file__).resolve().parent
    return declared_in_package(folder, __package__, _declared_study, "study")


def _declared_study(path: Path, module: str) -> list[StudyDeclaration]:
    decl = read_study_declaration(path, module)
    return [decl] if decl is not None else []


def case_modules(study: str, spec: dict) -> tuple[str, ...]:
    """The modules one case's job runs: its study's and its model's (``model``, the rocket
    by default), which the study imports by name, so that the code version of the job
    (:func:`dualspin.io.code_version`) covers the model's equations and kernels."""
    return (study_catalog()[study].module,
            model_declaration(spec.get("model", DEFAULT_MODEL)).module)
