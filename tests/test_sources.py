"""Source closures and their digests, on a small package written for each test."""

from __future__ import annotations

import importlib
import os
import shutil
import textwrap
from pathlib import Path

import pytest

from dualspin.sources import module_file, source_closure, source_digest

# The package ``tree_pkg``: which module imports which, and how.
FILES = {
    "__init__.py": '''
        """The package's own docstring."""
        from .core import VALUE
        NAME = "tree"
    ''',
    "core.py": '''
        """Core: relative imports of a sibling, of a module in a subpackage, and a foreign one."""
        import json

        import numpy as np

        from . import helpers
        from .sub.leaf import THING

        VALUE = 1  # a comment


        def scaled(x):
            """Twice ``x`` [m]."""
            return 2 * x * VALUE


        class Holder:
            """Holds a number."""

            size = 3
    ''',
    "helpers.py": '''
        import tree_pkg.absolute
    ''',
    "absolute.py": '''
        def late():
            from tree_pkg import lazy
            return lazy.X
    ''',
    "lazy.py": '''
        X = 2
    ''',
    "sub/__init__.py": '''
        import os
        PARENT = True
    ''',
    "sub/leaf.py": '''
        THING = 3
        __data_files__ = ("data/table.csv",)
    ''',
    "by_name.py": '''
        from tree_pkg import sub
    ''',
    "attribute.py": '''
        from . import NAME
    ''',
    "star.py": '''
        from . import *
    ''',
    "unused.py": '''
        Y = 4
    ''',
    "data/table.csv": "a,b\n1,2\n",
}


def write_package(root: Path, name: str = "tree_pkg") -> Path:
    package = root / name
    for rel, text in FILES.items():
        path = package / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return package


@pytest.fixture()
def package(tmp_path) -> Path:
    return write_package(tmp_path)


def rewrite(path: Path, old: str, new: str, keep_stamp: bool = False) -> None:
    """Replace ``old`` by ``new`` in ``path``; ``keep_stamp`` restores the file's mtime."""
    stat = path.stat()
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{path.name}: {old!r}"
    path.write_text(text.replace(old, new), encoding="utf-8")
    if keep_stamp:
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))


def test_closure_follows_every_kind_of_in_package_import(package):
    closure = source_closure("tree_pkg.core", root=package)
    # Relative sibling, subpackage module, absolute import in a sibling, an import
    # inside a function; numpy and json are foreign; the parent package's __init__
    # (tree_pkg) and tree_pkg.sub are imported only as parents; unused is not imported.
    assert list(closure) == ["tree_pkg.absolute", "tree_pkg.core", "tree_pkg.helpers",
                             "tree_pkg.lazy", "tree_pkg.sub.leaf"]
    assert closure["tree_pkg.sub.leaf"] == package / "sub" / "leaf.py"


def test_a_package_imported_by_name_brings_its_init(package):
    # ``from tree_pkg import sub`` imports the subpackage as a module: its __init__ counts,
    # tree_pkg's runs only as its parent.
    assert source_closure("tree_pkg.by_name", root=package) == {
        "tree_pkg.by_name": package / "by_name.py",
        "tree_pkg.sub": package / "sub" / "__init__.py"}
    # ``from . import NAME`` takes a name defined in tree_pkg/__init__.py, which itself
    # imports core, and so on.
    closure = source_closure("tree_pkg.attribute", root=package)
    assert {"tree_pkg", "tree_pkg.core", "tree_pkg.sub.leaf"} <= set(closure)
    assert closure["tree_pkg"] == package / "__init__.py"


def test_a_star_import_of_the_package_brings_its_init(package):
    assert "tree_pkg" in source_closure("tree_pkg.star", root=package)


def test_module_file_picks_the_package_over_a_module_of_the_same_name(package, monkeypatch):
    (package / "sub.py").write_text("SHADOWED = True\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(package.parent))
    monkeypatch.delitem(__import__("sys").modules, "tree_pkg", raising=False)
    imported = importlib.import_module("tree_pkg.sub")
    try:
        assert module_file("tree_pkg.sub", package) == Path(imported.__file__)
        assert module_file("tree_pkg.sub", package) == package / "sub" / "__init__.py"
    finally:
        for name in [m for m in __import__("sys").modules if m.startswith("tree_pkg")]:
            monkeypatch.delitem(__import__("sys").modules, name)


def test_closure_errors_name_the_module(package):
    with pytest.raises(ValueError, match="tree_pkg.missing"):
        source_closure("tree_pkg.missing", root=package)
    with pytest.raises(ValueError, match="one top-level package"):
        source_closure("tree_pkg.core", "other.core", root=package)
    (package / "beyond.py").write_text("from ... import x\n", encoding="utf-8")
    with pytest.raises(ValueError, match="tree_pkg.beyond: relative import beyond"):
        source_closure("tree_pkg.beyond", root=package)


def test_digest_ignores_comments_docstrings_and_blank_lines(package):
    before = source_digest("tree_pkg.core", root=package)
    core = package / "core.py"
    rewrite(core, '"""Core: relative', '"""The core module: relative')
    rewrite(core, '"""Twice ``x`` [m]."""', '"""Twice ``x`` [m], a new docstring."""')
    rewrite(core, '"""Holds a number."""', '"""Holds a number (a class docstring)."""')
    rewrite(core, "VALUE = 1  # a comment", "\n\nVALUE = 1   # another comment\n# and a line")
    rewrite(package / "lazy.py", "X = 2", "# a comment first\nX = (\n    2\n)")
    assert source_digest("tree_pkg.core", root=package) == before


def test_digest_changes_with_the_code_of_any_module_in_the_closure(package):
    before = source_digest("tree_pkg.core", root=package)
    rewrite(package / "unused.py", "Y = 4", "Y = 5")
    assert source_digest("tree_pkg.core", root=package) == before
    rewrite(package / "lazy.py", "X = 2", "X = 3")        # reached through a function
    after = source_digest("tree_pkg.core", root=package)
    assert after != before
    rewrite(package / "core.py", "return 2 * x", "return 3 * x")
    assert source_digest("tree_pkg.core", root=package) not in (before, after)


def test_digest_follows_the_content_not_the_file_stamp(package):
    # An edit of the same size with the old mtime (a restored archive, a copy that keeps
    # stamps, a coarse clock) is still an edit.
    before = source_digest("tree_pkg.core", root=package)
    rewrite(package / "core.py", "VALUE = 1", "VALUE = 7", keep_stamp=True)
    assert source_digest("tree_pkg.core", root=package) != before


def test_digest_covers_declared_data_files(package):
    before = source_digest("tree_pkg.core", root=package)
    table = package / "data" / "table.csv"
    table.write_text("a,b\n1,3\n", encoding="utf-8")
    assert source_digest("tree_pkg.core", root=package) != before
    table.unlink()
    with pytest.raises(ValueError, match=r"data/table\.csv"):
        source_digest("tree_pkg.core", root=package)


def test_data_files_must_be_a_tuple_of_paths(package):
    rewrite(package / "sub" / "leaf.py", '("data/table.csv",)', '["data/table.csv"]')
    with pytest.raises(ValueError, match="__data_files__ must be a tuple"):
        source_digest("tree_pkg.sub.leaf", root=package)


def test_digest_is_that_of_the_content_wherever_the_package_lies(package, tmp_path):
    copy = tmp_path / "elsewhere" / "tree_pkg"
    shutil.copytree(package, copy)
    assert source_digest("tree_pkg.core", root=copy) == source_digest("tree_pkg.core",
                                                                       root=package)
    assert source_digest("tree_pkg.core", root=package, extra=("numba=0",)) != \
        source_digest("tree_pkg.core", root=package)


def test_a_module_outside_any_package_is_its_own_closure(tmp_path):
    script = tmp_path / "script.py"
    script.write_text("import json\nimport script_helper\nZ = 1\n", encoding="utf-8")
    assert source_closure("script", root=script) == {"script": script}
    before = source_digest("script", root=script)
    rewrite(script, "Z = 1", "Z = 2")
    assert source_digest("script", root=script) != before
