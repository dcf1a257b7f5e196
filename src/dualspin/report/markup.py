"""HTML building blocks of the report: escaping, numbers, tables, images, the page.

Every piece of text that reaches the page goes through :func:`esc`; markup is only
ever built here from escaped parts.  The page is self-contained: inline CSS, images
as ``data:`` URIs, no scripts and no external resources.  The CSS is responsive from
phone width up: text wraps, wide tables scroll inside their own box, and a table
of class ``cards`` (the claims) turns into one card per row below :data:`CARD_WIDTH`,
the values that matter most side by side at the top of each card, and one of class
``stacked`` into its rows, each cell under its column's name.
Each figure opens at its full size, its PNG's width in CSS pixels, by a link to
itself: the ``:target`` rule lifts the width limit, the figure then scrolls sideways
inside its own box (no script, no second copy of the image).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterable, Sequence

from .units import num

__all__ = ["esc", "num", "verdict_badge", "table", "png_data_uri", "png_size",
           "zoomable_figure", "page", "CSS", "CARD_WIDTH"]

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Screens narrower than this show the claims as cards (896 px at the 16-px font).
CARD_WIDTH = "56rem"
NUM = ' class="num"'


def esc(text) -> str:
    """``text`` (any object) as HTML-escaped text, quotes included."""
    return html.escape("" if text is None else str(text), quote=True)


def verdict_badge(verdict: str) -> str:
    """A coloured label for a verdict (the colour repeats the word, never replaces it)."""
    v = str(verdict or "").strip() or "none"
    css = {"consistent": "reproduced", "inconsistent": "deviates"}.get(v, v)
    css = css if css in ("reproduced", "deviates", "recorded", "pending") else "other"
    return f'<span class="verdict verdict-{css}">{esc(v)}</span>'


def table(header: Sequence[str], rows: Iterable[Sequence[str]], *, numeric: Iterable[int] = (),
          row_attrs: Iterable[str] | None = None, caption: str = "", css: str = "",
          columns: Sequence[str] | None = None) -> str:
    """A table in a horizontally scrolling box.

    ``header`` is plain text (escaped here); ``rows`` hold ready HTML cells (escape
    text with :func:`esc` first).  Columns listed in ``numeric`` are right-aligned;
    ``row_attrs`` gives extra attributes per row (ready HTML, e.g. ``data-claim="x"``).
    ``columns`` names each column: its cells get the class ``c-<name>`` and the
    header as ``data-label``, which the cards of ``css="claims cards"`` print.
    """
    numeric = set(numeric)
    head = "".join(f'<th scope="col"{NUM if k in numeric else ""}>{esc(h)}</th>'
                   for k, h in enumerate(header))
    attrs = list(row_attrs) if row_attrs is not None else None

    def cell_attrs(k: int) -> str:
        classes = (["num"] if k in numeric else []) + ([f"c-{columns[k]}"] if columns else [])
        label = f' data-label="{esc(header[k])}"' if columns else ""
        return (f' class="{esc(" ".join(classes))}"' if classes else "") + label

    body = []
    for i, row in enumerate(rows):
        cells = "".join(f"<td{cell_attrs(k)}>{cell}</td>" for k, cell in enumerate(row))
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


def zoomable_figure(name: str, data: bytes, alt: str, caption: str, back: str) -> str:
    """A ``<figure id="full-<name>">`` of PNG bytes that opens at its full size.

    The image is a link to its own figure; while the figure is the page's target it
    is shown at its PNG's width [CSS px] in a box of its own that scrolls sideways,
    with a link back to ``#<back>`` that fits it to the page again.  ``caption`` is
    ready HTML."""
    width, height = png_size(data, name)
    target = esc(f"full-{name}")
    size = f"{width} × {height} px"
    back_link = f'<a class="zoom-out" href="#{esc(back)}">Fit to the page</a>'
    return (f'<figure id="{target}" class="zoomable"><div class="zoom-top">{back_link}</div>'
            '<div class="zoom-box">'
            f'<a class="zoom" href="#{target}" title="open at full size ({size})">'
            f'<img src="{png_data_uri(data)}" alt="{esc(alt)}" width="{width}" '
            f'height="{height}" data-figure="{esc(name)}"></a></div>'
            f"<figcaption>{caption} "
            f'<a class="zoom-in" href="#{target}">Open at full size ({size})</a>{back_link}'
            "</figcaption></figure>")


_CSS = """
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
table.claims td.c-claim { white-space: normal; overflow-wrap: anywhere; min-width: 8rem;
  max-width: 13rem; }
table.claims td.c-statement { min-width: 13rem; }
table.claims td.c-explanation { min-width: 15rem; }
table.claims .holds { white-space: normal; }
table.claims td.c-tolerance, .nowrap { white-space: nowrap; }
.why { color: var(--muted); white-space: normal; font-size: 0.85rem; }
td.num .why { display: block; min-width: 10rem; text-align: left; }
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
.zoom-box { overflow-x: auto; -webkit-overflow-scrolling: touch; max-width: 100%; }
a.zoom { display: block; cursor: zoom-in; }
.zoom-in, .zoom-out { white-space: nowrap; }
.zoom-out, .zoom-top { display: none; }
figure.zoomable { scroll-margin-top: 0.5rem; }
figure.zoomable:target { grid-column: 1 / -1; }
figure.zoomable:target img { max-width: none; }
figure.zoomable:target a.zoom { cursor: auto; }
figure.zoomable:target .zoom-in { display: none; }
figure.zoomable:target .zoom-out { display: inline; }
figure.zoomable:target .zoom-top { display: block; margin-bottom: 0.3rem; }
@media (max-width: @CARD_WIDTH) {
  table.cards, table.cards tbody, table.cards caption { display: block; }
  table.cards thead { display: none; }
  table.cards tr { display: grid; grid-template-columns: repeat(6, minmax(0, 1fr));
    grid-template-areas: "claim claim claim claim verdict verdict"
      "paper paper paper reproduced reproduced reproduced"
      "statement statement statement statement statement statement"
      "difference difference difference tolerance tolerance tolerance"
      "explanation explanation explanation explanation explanation explanation";
    gap: 0.25rem 0.75rem; padding: 0.55rem 0.6rem; border-bottom: 1px solid var(--line); }
  table.cards td { display: block; border: 0; padding: 0; min-width: 0; max-width: none;
    white-space: normal; text-align: left; overflow-wrap: anywhere; }
  table.cards td.c-claim { min-width: 0; max-width: none; font-weight: 600; }
  table.cards td.c-statement, table.cards td.c-explanation { min-width: 0; }
  table.cards td[data-label]::before { content: attr(data-label); display: block;
    font-size: 0.72rem; color: var(--muted); font-weight: 400; }
  table.cards td.c-claim::before, table.cards td.c-verdict::before { content: none; }
  table.cards td:empty { display: none; }
  table.cards td.c-claim { grid-area: claim; } table.cards td.c-verdict { grid-area: verdict;
    justify-self: end; text-align: right; }
  table.cards td.c-paper { grid-area: paper; } table.cards td.c-reproduced { grid-area: reproduced; }
  table.cards td.c-statement { grid-area: statement; }
  table.cards td.c-difference { grid-area: difference; }
  table.cards td.c-tolerance { grid-area: tolerance; }
  table.cards td.c-explanation { grid-area: explanation; }
  td.num .why { min-width: 0; }
  table.stacked, table.stacked tbody, table.stacked tr, table.stacked td { display: block; }
  table.stacked thead, table.stacked td:empty { display: none; }
  table.stacked tr { padding: 0.5rem 0.6rem; border-bottom: 1px solid var(--line); }
  table.stacked td { border: 0; padding: 0.1rem 0; white-space: normal; overflow-wrap: anywhere; }
  table.stacked td[data-label]::before { content: attr(data-label); display: block;
    font-size: 0.72rem; color: var(--muted); } }
table.reasons td.c-reason { min-width: 16rem; }
@media (min-width: 48rem) { .two-columns { grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); }
  nav ol { columns: 2; } }
@media (min-width: 64rem) { .figure-block { grid-template-columns: minmax(0, 3fr) minmax(0, 2fr); } }
@media print { .table-wrap { overflow: visible; } }
"""


CSS = _CSS.replace("@CARD_WIDTH", CARD_WIDTH)


def page(title: str, body: str) -> str:
    """The complete HTML document around ``body`` (ready HTML)."""
    return ("<!DOCTYPE html>\n"
            '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{esc(title)}</title>\n"
            f"<style>{CSS}</style>\n</head>\n<body>\n<main>\n{body}\n</main>\n</body>\n</html>\n")
