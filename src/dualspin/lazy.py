"""Names imported at their first use: package attributes and registries.

A job of the workflow is one process that runs one study or draws one figure; the
imports of the others (SciPy's optimisers, Numba, Matplotlib: tenths of a second each)
would be paid for nothing.  A package therefore names where its public names live
and imports a submodule when one of its names is first used:

* :func:`package_getattr` makes the module-level ``__getattr__`` of a package
  (PEP 562) from ``{name: submodule}``; ``from package import name`` and
  ``package.name`` work as with eager imports, and the value is then kept in the
  package's namespace.  The mapping is read from the package's own
  ``if TYPE_CHECKING:`` block (:func:`type_checking_imports`), which thus says, in one
  place, where each name lives: for readers, type checkers and the static import
  closure of :mod:`dualspin.sources` (which reads every import statement of a module,
  executed or not), as for the lazy import;
* :class:`LazyRegistry` is a mapping ``key -> module.attribute`` (the studies by
  their configuration name, the figures by theirs) whose values are imported at their
  first look-up; its keys, order and length cost no import.
"""

from __future__ import annotations

import ast
import importlib
import sys
from collections.abc import Callable, Iterator, Mapping, MutableMapping
from typing import Any

__all__ = ["package_getattr", "package_dir", "type_checking_imports", "LazyRegistry"]


def type_checking_imports(path: str) -> dict[str, str]:
    """``{name: submodule}`` of the relative imports ``from .submodule import name`` in the
    ``if TYPE_CHECKING:`` blocks at the top level of the module file ``path``."""
    with open(path, encoding="utf-8") as fh:
        tree = ast.parse(fh.read(), filename=path)
    where = {}
    for node in tree.body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) \
                and node.test.id == "TYPE_CHECKING":
            for statement in node.body:
                if isinstance(statement, ast.ImportFrom) and statement.level == 1 \
                        and statement.module:
                    where.update((alias.asname or alias.name, statement.module)
                                 for alias in statement.names)
    return where


def package_getattr(package: str, where: Mapping[str, str]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package``: ``where`` maps each public name to the
    submodule (relative to ``package``, e.g. ``"batch"``) that defines it."""

    def __getattr__(name: str) -> Any:
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__


def package_dir(package: str, public: list[str]) -> Callable[[], list[str]]:
    """The module ``__dir__`` of ``package``: its namespace and its public names."""

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(public))

    return __dir__


class LazyRegistry(MutableMapping):
    """``key -> module.attribute``, in the order given; a value is imported at its first
    look-up.  An entry may be replaced (a test puts a failing study in place of one),
    not added or removed: the keys are the registry's."""

    def __init__(self, what: str, entries: Mapping[str, tuple[str, str]]):
        self._what = what
        self._entries = dict(entries)
        self._replaced: dict[str, Any] = {}

    def __getitem__(self, key: str) -> Any:
        if key in self._replaced:
            return self._replaced[key]
        if key not in self._entries:
            raise KeyError(key)
        module, attribute = self._entries[key]
        return getattr(importlib.import_module(module), attribute)

    def __setitem__(self, key: str, value: Any) -> None:
        if key not in self._entries:
            raise KeyError(f"{self._what} {key!r}: must be one of {sorted(self._entries)}")
        self._replaced[key] = value

    def __delitem__(self, key: str) -> None:
        raise TypeError(f"a {self._what} cannot be removed from the registry, only replaced")

    def __contains__(self, key: object) -> bool:
        return key in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def module(self, key: str) -> str:
        """The dotted name of the module that defines ``key``'s value (no import)."""
        if key not in self._entries:
            raise KeyError(f"{self._what} {key!r}: must be one of {sorted(self._entries)}")
        return self._entries[key][0]

    def attributes(self) -> dict[str, str]:
        """``{attribute: submodule}`` of the entries: the mapping :func:`package_getattr`
        takes, for a package whose registry values live in its own submodules."""
        return {attribute: module.rsplit(".", 1)[1]
                for module, attribute in self._entries.values()}

    def __repr__(self) -> str:
        return f"LazyRegistry({self._what}: {', '.join(self._entries)})"
