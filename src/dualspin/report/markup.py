"""HTML building blocks of the report: escaping, numbers, tables, images, the page.

Every piece of text that reaches the page goes through :func:`esc`; markup is only
ever built here from escaped parts.  The page is self-contained: inline CSS, images
as ``data:`` URIs, no scripts and no external resources.  The CSS is responsive from
phone width up: text wraps, wide tables scroll inside their own box.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable, Sequence

__all__ = ["esc", "num", "verdict_badge", "table", "png_data_uri", "png_size", "page", "CSS"]

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
NUM = ' class="num"'


def esc(text) -> str:
    """``text`` (any object) as HTML-escaped text, quotes included."""
    return html.escape("" if text is None else str(text), quote=True)


def num(value, digits: int = 5, *, signed: bool = False) -> str:
    """A number to ``digits`` significant digits (``—`` if missing or not finite)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "—"
    if not math.isfinite(v):
        return "—"
    return f"{v:+.{digits}g}" if signed else f"{v:.{digits}g}"


def verdict_badge(verdict: str) -> str:
    """A coloured label for a verdict (the colour repeats the word, never replaces it)."""
    v = str(verdict or "").strip() or "none"
    css = v if v in ("reproduced", "deviates", "recorded", "pending") else "other"
    return f'<span class="verdict verdict-{css}">{esc(v)}</span>'


def table(header: Sequence[str], rows: Iterable[Sequence[str]], *, numeric: Iterable[int] = (),
          row_attrs: Iterable[str] | None = None, caption: str = "", css: str = "") -> str:
    """A table in a horizontally scrolling box.

    ``header`` is plain text (escaped here); ``rows`` hold ready HTML cells (escape
    text with :func:`esc` first).  Columns listed in ``numeric`` are right-aligned;
    ``row_attrs`` gives extra attributes per row (ready HTML, e.g. ``data-claim="x"``).
    """
    numeric = set(numeric)
    head = "".join(f'<th scope="col"{NUM if k in numeric else ""}>{esc(h)}</th>'
                   for k, h in enumerate(header))
    attrs = list(row_attrs) if row_attrs is not None else None
    body = []
    for i, row in enumerate(rows):
        cells = "".join(f'<td{NUM if k in numeric else ""}>{cell}</td>'
                        for k, cell in enumerate(row))
        extra = f" {attrs[i]}" if attrs and attrs[i] else ""
        body.append(f"<tr{extra}>{cells}</tr>")
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    cls = f' class="{esc(css)}"' if css else ""
    return (f'<div class="table-wrap"><table{cls}>{cap}<thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table></div>')


def png_size(data: bytes, name: str = "image") -> tuple[int, int]:
    """(width, height) [px] from a PNG header; ValueError naming ``name`` if not a PNG."""
    if len(data) < 24 or not data.startswith(PNG_SIGNATURE) or data[12:16] != b"IHDR":
        raise ValueError(f"{name}: not a PNG image")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def png_data_uri(data: bytes) -> str:
    """A ``data:image/png;base64,...`` URI of PNG bytes."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


CSS = """
:root { --fg: #1b1b1b; --muted: #555; --line: #d6d6d6; --head: #f3f3f3; --accent: #0072b2;
  --ok: #00684a; --ok-bg: #dff3ea; --bad: #a33b00; --bad-bg: #fde7da;
  --rec: #00507d; --rec-bg: #e1edf7; --pend: #555; --pend-bg: #ececec; }
* { box-sizing: border-box; }
html { -webkit-text-size-adjust: 100%; text-size-adjust: 100%; }
body { margin: 0; color: var(--fg); background: #fff;
  font: 16px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
main { max-width: 88rem; margin: 0 auto; padding: 0.75rem 1rem 3rem; overflow-wrap: break-word; }
h1 { font-size: 1.45rem; line-height: 1.25; margin: 0.8rem 0 0.4rem; }
h2 { font-size: 1.25rem; margin: 2.2rem 0 0.6rem; padding-bottom: 0.2rem;
  border-bottom: 2px solid var(--line); }
h3 { font-size: 1.05rem; margin: 1.6rem 0 0.4rem; }
p { margin: 0.4rem 0 0.7rem; }
a { color: var(--accent); }
code { font-size: 0.85em; overflow-wrap: anywhere; word-break: break-all; }
.muted, caption { color: var(--muted); font-size: 0.9rem; }
caption { text-align: left; caption-side: top; padding: 0.3rem 0.5rem; }
img { max-width: 100%; height: auto; display: block; border: 1px solid var(--line); }
figure { margin: 0; min-width: 0; }
figcaption { font-size: 0.9rem; color: var(--muted); margin-top: 0.3rem; }
.table-wrap { overflow-x: auto; -webkit-overflow-scrolling: touch; max-width: 100%;
  margin: 0.4rem 0 1rem; border: 1px solid var(--line); }
table { border-collapse: collapse; width: 100%; font-size: 0.85rem; }
th, td { padding: 0.3rem 0.5rem; border-bottom: 1px solid var(--line); text-align: left;
  vertical-align: top; }
th { background: var(--head); font-weight: 600; white-space: nowrap; }
td.num, th.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
td:first-child { white-space: nowrap; }
table.claims td:first-child { white-space: normal; overflow-wrap: anywhere; min-width: 8rem;
  max-width: 13rem; }
table.claims td:nth-child(2) { min-width: 13rem; }
table.claims td:last-child { min-width: 15rem; }
tr.row-deviates td { background: #fff7f2; }
.verdict { display: inline-block; padding: 0 0.45rem; border-radius: 0.7rem; font-weight: 600;
  font-size: 0.8rem; white-space: nowrap; border: 1px solid transparent; }
.verdict-reproduced { color: var(--ok); background: var(--ok-bg); border-color: #9fd8c1; }
.verdict-deviates { color: var(--bad); background: var(--bad-bg); border-color: #f2b592; }
.verdict-recorded { color: var(--rec); background: var(--rec-bg); border-color: #a9c8e3; }
.verdict-pending, .verdict-other { color: var(--pend); background: var(--pend-bg);
  border-color: #cfcfcf; }
.summary { display: flex; flex-wrap: wrap; gap: 0.4rem 1rem; padding: 0; list-style: none; }
.figure-block { display: grid; grid-template-columns: minmax(0, 1fr); gap: 0.8rem 1.4rem;
  align-items: start; }
.two-columns { display: grid; grid-template-columns: minmax(0, 1fr); gap: 0 1.6rem; }
.notice { border-left: 4px solid var(--line); padding: 0.4rem 0.8rem; background: #fafafa; }
.paper-says { border-left: 4px solid #999; padding-left: 0.7rem; }
.our-reading { border-left: 4px solid var(--accent); padding-left: 0.7rem; }
nav ol { padding-left: 1.3rem; margin: 0.3rem 0; }
details summary { cursor: pointer; color: var(--accent); }
@media (min-width: 48rem) { .two-columns { grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); }
  nav ol { columns: 2; } }
@media (min-width: 64rem) { .figure-block { grid-template-columns: minmax(0, 3fr) minmax(0, 2fr); } }
@media print { .table-wrap { overflow: visible; } }
"""


def page(title: str, body: str) -> str:
    """The complete HTML document around ``body`` (ready HTML)."""
    return ("<!DOCTYPE html>\n"
            '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{esc(title)}</title>\n"
            f"<style>{CSS}</style>\n</head>\n<body>\n<main>\n{body}\n</main>\n</body>\n</html>\n")
