"""The model documentation in docs/ and the citations that point into it.

Code, configuration, data and tests cite the model and the protocols as
``docs/<page>.md, '<section>'``; these tests keep every such citation, every link from
the README and the parameter table true to the files they name.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from dualspin.model import FIELD_SPECS

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: What the repository ships as source, configuration, tests and documentation.
SCANNED = ("src", "config", "tests", "workflow", "docs", "README.md")
#: Directories of generated files inside the scanned trees.
GENERATED = ("__pycache__", ".egg-info")
#: File names of model and claim documents the repository does not contain; the model
#: is documented in docs/ (built from parts so that this file does not cite them).
ABSENT_DOCUMENTS = tuple(stem + ".md" for stem in ("MODEL", "PAPER"))
#: ``docs/model.md, 'Parameters'``, the page possibly in backticks, the section in single
#: or double quotes right after the comma.
CITATION = re.compile(r"docs/([\w.-]+\.md)`{0,2}(?:, '([^'\n]+)'|, \"([^\"\n]+)\")?")
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*$", re.MULTILINE)


def _text_files():
    for entry in SCANNED:
        path = ROOT / entry
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for f in files:
            if any(part.endswith(GENERATED) for part in f.relative_to(ROOT).parts):
                continue
            try:
                yield f, f.read_text(encoding="utf-8")
            except UnicodeDecodeError:      # binary data, no prose
                continue


def _headings(page: Path) -> list[str]:
    return HEADING.findall(page.read_text(encoding="utf-8"))


def _slug(heading: str) -> str:
    """The anchor a Markdown renderer gives a heading (GitHub's rule)."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_no_file_cites_a_model_document_the_repository_lacks():
    hits = [f"{f.relative_to(ROOT)}:{n}: {line.strip()}"
            for f, text in _text_files()
            for n, line in enumerate(text.splitlines(), 1)
            if any(name in line for name in ABSENT_DOCUMENTS)]
    assert hits == []


def test_docs_citations_name_existing_pages_and_sections():
    cited, missing = 0, []
    for f, text in _text_files():
        for match in CITATION.finditer(text):
            page = DOCS / match[1]
            section = match[2] or match[3]
            where = f"{f.relative_to(ROOT)}: docs/{match[1]}" + (f", {section!r}" if section else "")
            if not page.is_file():
                missing.append(where + " (no such page)")
            elif section and section not in _headings(page):
                missing.append(where + " (no such section)")
            elif f.parent != DOCS:
                cited += 1
    assert missing == []
    assert cited > 0, "nothing outside docs/ cites the documentation"


@pytest.mark.parametrize("source", ["README.md", "docs/README.md", "docs/model.md",
                                    "docs/protocols.md"])
def test_links_into_docs_resolve(source):
    page = ROOT / source
    links = [t for t in LINK.findall(page.read_text(encoding="utf-8"))
             if not re.match(r"[a-z]+:", t)]
    if source == "README.md":
        links = [t for t in links if t.startswith("docs/")]
        assert links, "README.md does not link to docs/"
    broken = []
    for target in links:
        file_part, _, anchor = target.partition("#")
        path = (page.parent / file_part).resolve() if file_part else page
        if not path.exists():
            broken.append(target)
        elif anchor and anchor not in {_slug(h) for h in _headings(path)}:
            broken.append(target)
    assert broken == []


def test_every_parameter_field_is_in_the_model_documentation():
    text = (DOCS / "model.md").read_text(encoding="utf-8")
    assert [name for name in FIELD_SPECS if f"`{name}`" not in text] == []
