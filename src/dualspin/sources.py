r"""What a piece of code depends on: the source closure of a module and its digest.

Two things must change exactly when the code they stand for changes: the key of a
compiled integration kernel in the on-disk cache, and the version stamp that
makes Snakemake rerun a job.  Both are a digest of a *source closure*: a module
together with every module of the same top-level package that it imports,
directly or through others, found statically (no import is executed).

Rules
-----
* ``import pkg.a``, ``from pkg import a``, ``from .a import x``, ``from . import a``
  and imports inside functions all count; an import of another top-level package
  (NumPy, the standard library) does not: its version is recorded separately.
* The package ``__init__`` files a module's import would execute only as a side
  effect (its parents) are *not* part of its closure: ``import pkg.a``,
  ``from pkg import a`` and ``from . import a`` bring ``pkg.a`` alone when ``a`` is a
  submodule.  A package whose own names are imported (``from ..model import X``,
  ``from . import NAME``, ``from . import *``) is, with everything its ``__init__``
  imports; so is a subpackage imported as a module (``from pkg import sub``).
* A module may name data files it reads in a module-level tuple
  ``__data_files__ = ("data/x.csv", ...)``, paths relative to the top-level
  package directory; their bytes join the digest.
* Each module enters the digest as its syntax tree with docstrings removed
  (:func:`ast.dump`), so comments, docstrings, blank lines and formatting do not
  change it, while any change to what the code does does.  Files are read anew at
  every call and parsed once per content, never trusted by their timestamps.

The functions take a module's dotted name and find its file from the top-level
package's directory, which is where ``root`` says (by default where the package is
imported from), so a copy of a package elsewhere on disk has its own closure.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
from pathlib import Path

__all__ = ["module_file", "source_closure", "source_digest", "package_root", "module_literal",
           "NO_LITERAL", "declared_in_package"]

#: What :func:`module_literal` returns for a module that does not assign the name.
NO_LITERAL = object()


def package_root(top: str) -> Path:
    """Directory of the top-level package ``top`` (the one holding its ``__init__.py``)."""
    spec = importlib.util.find_spec(top)
    if spec is None or spec.origin is None:
        raise ValueError(f"package {top!r} cannot be found on sys.path")
    origin = Path(spec.origin)
    return origin.parent if origin.name == "__init__.py" else origin


def module_file(name: str, root: Path | None = None) -> Path | None:
    """The source file of module ``name`` under the top-level package directory ``root``.

    None when ``name`` is not a module of that package (for example an attribute
    imported with ``from pkg.mod import attr``).
    """
    top, *rest = name.split(".")
    root = Path(root) if root is not None else package_root(top)
    if root.suffix == ".py":               # a top-level module, not a package
        return root if not rest else None
    if not rest:
        candidates = [root / "__init__.py"]
    else:                                  # a package shadows a module of its name
        base = root.joinpath(*rest)
        candidates = [base / "__init__.py", base.parent / f"{base.name}.py"]
    return next((c for c in candidates if c.is_file()), None)


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _resolve(module: str, is_package: bool, level: int, target: str | None) -> str:
    """Absolute dotted name of a relative import ``from <level dots><target>``."""
    if level == 0:
        return target or ""
    parts = module.split(".")
    base = parts if is_package else parts[:-1]
    if level - 1 > len(base) - 1:
        raise ValueError(f"{module}: relative import beyond the top-level package")
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


# What is read from a module, by the SHA-256 of its bytes: a file's stamp (mtime, size)
# may stay the same across an edit (an edit of the same length within the clock's
# resolution, a copy or an archive that restores stamps).
_PARSED: dict[bytes, "_Parsed"] = {}


class _Parsed:
    """What a module's text says, read once per content: its syntax tree without
    docstrings; its canonical text, ``ast.dump`` of that tree, which comments,
    docstrings and formatting do not change; and its import statements
    ``(level, module, names)`` (``module`` None and ``level`` 0 for ``import a, b``)."""

    __slots__ = ("tree", "canonical", "statements")

    def __init__(self, data: bytes, path: Path):
        self.tree = ast.parse(data.decode("utf-8"), filename=str(path))
        self.statements: list[tuple[int, str | None, tuple[str, ...]]] = []
        for node in ast.walk(self.tree):
            if isinstance(node, ast.Import):
                self.statements.append((0, None, tuple(alias.name for alias in node.names)))
            elif isinstance(node, ast.ImportFrom):
                self.statements.append((node.level, node.module,
                                        tuple(alias.name for alias in node.names)))
            else:
                _strip_docstring(node)
        self.canonical = ast.dump(self.tree, annotate_fields=False)


def _parsed(path: Path) -> _Parsed:
    data = path.read_bytes()
    key = hashlib.sha256(data).digest()
    if key not in _PARSED:
        _PARSED[key] = _Parsed(data, path)
    return _PARSED[key]


def _tree(path: Path) -> tuple[ast.Module, str]:
    """Syntax tree of ``path`` (docstrings removed) and its canonical text (:class:`_Parsed`)."""
    parsed = _parsed(path)
    return parsed.tree, parsed.canonical


def _strip_docstring(node: ast.AST) -> None:
    """Remove the docstring of a module, class or function node, in place."""
    if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
        body = node.body
        if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                and isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]


def _imports(module: str, path: Path, root: Path, find=module_file) -> list[str]:
    """Modules of the same top-level package that ``module`` imports (``find`` is
    :func:`module_file` or a memo of it)."""
    top = module.split(".")[0]
    found: list[str] = []

    def add(name: str) -> None:
        if name.split(".")[0] == top and find(name, root) is not None:
            found.append(name)

    for level, target, names in _parsed(path).statements:
        if target is None and level == 0:       # import a, b.c
            for name in names:
                add(name)
            continue
        base = _resolve(module, _is_package(path), level, target)
        if base.split(".")[0] != top:           # another top-level package
            continue
        for name in names:
            sub = f"{base}.{name}"
            if name != "*" and find(sub, root) is not None:
                add(sub)                        # a submodule: ``base`` runs only as its parent
            else:
                add(base)                       # a name of ``base`` itself, or all of them
    return found


def _data_files(path: Path) -> tuple[str, ...]:
    tree, _ = _tree(path)
    for node in tree.body:
        if isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id == "__data_files__" for t in targets):
                value = ast.literal_eval(node.value)
                if not (isinstance(value, tuple) and all(isinstance(v, str) for v in value)):
                    raise ValueError(f"{path}: __data_files__ must be a tuple of path strings")
                return value
    return ()


def source_closure(*modules: str, root: Path | None = None) -> dict[str, Path]:
    """Every module of the package that ``modules`` import, transitively: ``{name: file}``.

    ``modules`` are dotted names of one top-level package; ``root`` is that package's
    directory (by default where it is imported from).
    """
    if not modules:
        raise ValueError("source_closure needs at least one module name")
    tops = {m.split(".")[0] for m in modules}
    if len(tops) != 1:
        raise ValueError(f"modules {modules!r}: must all belong to one top-level package")
    root = Path(root) if root is not None else package_root(tops.pop())
    found: dict[str, Path | None] = {}      # module_file, looked up once per call

    def find(name: str, root: Path) -> Path | None:
        if name not in found:
            found[name] = module_file(name, root)
        return found[name]

    out: dict[str, Path] = {}
    todo = list(modules)
    while todo:
        name = todo.pop()
        if name in out:
            continue
        path = find(name, root)
        if path is None:
            raise ValueError(f"module {name!r}: no source file under {root}")
        out[name] = path
        todo.extend(_imports(name, path, root, find))
    return dict(sorted(out.items()))


def source_digest(*modules: str, root: Path | None = None, extra: tuple[str, ...] = ()) -> str:
    """SHA-256 (hex) of the source closure of ``modules``, its data files and ``extra``.

    ``extra`` strings (versions, layouts) join the digest as they are.
    """
    closure = source_closure(*modules, root=root)
    top = next(iter(closure)).split(".")[0]
    root = Path(root) if root is not None else package_root(top)
    base = root if root.suffix != ".py" else root.parent
    h = hashlib.sha256()
    for name, path in closure.items():
        h.update(f"module {name}\n".encode())
        h.update(_tree(path)[1].encode())
        for rel in _data_files(path):
            data = base / rel
            if not data.is_file():
                raise ValueError(f"{path}: __data_files__ names {rel!r}, which is not a file "
                                 f"under {base}")
            h.update(f"\ndata {rel}\n".encode())
            h.update(data.read_bytes())
        h.update(b"\n")
    for item in extra:
        h.update(f"extra {item}\n".encode())
    return h.hexdigest()


def module_literal(path: str | Path, name: str):
    """The value of the top-level assignment ``name = <literal>`` in the module file
    ``path``, read from its source (:func:`ast.literal_eval`) without importing it;
    :data:`NO_LITERAL` when the module assigns no such name.

    Raises :class:`ValueError` naming the file and the name when the value is not a
    literal (a name, a call, an f-string).
    """
    path = Path(path)
    tree, _ = _tree(path)
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, ast.AnnAssign) and node.value else []
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            try:
                return ast.literal_eval(node.value)
            except ValueError as exc:
                raise ValueError(f"{path}: {name} must be a literal ({exc})") from None
    return NO_LITERAL


def declared_in_package(folder: str | Path, package: str, read, what: str) -> dict:
    """``{name: declaration}`` of what the modules of a package declare, by declared order.

    ``read(path, module)`` gives the declarations of one module file (each with ``name``,
    ``order`` and ``module``), read from its source; every ``*.py`` of ``folder`` (the
    package ``package``) is read, in file-name order.  The result is sorted by ``(order,
    name)``.  Raises :class:`ValueError` naming both modules when two declare one name
    (``what`` says of what: "figure", "study").
    """
    found: dict = {}
    for path in sorted(Path(folder).glob("*.py")):
        module = package if path.stem == "__init__" else f"{package}.{path.stem}"
        for decl in read(path, module):
            if decl.name in found:
                raise ValueError(f"{what} {decl.name!r} declared twice: in "
                                 f"{found[decl.name].module} and {module}")
            found[decl.name] = decl
    return dict(sorted(found.items(), key=lambda item: (item[1].order, item[0])))
