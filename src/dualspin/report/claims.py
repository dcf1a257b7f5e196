"""The claims of the reproduction table as the report prints them.

One row per claim: its id, what the paper says, the paper's value, the reproduced one,
their difference, the tolerance, the verdict and the explanation.  Values carry their
units (:func:`~dualspin.report.units.with_unit`); a direction the paper states
(tolerance ``sign``) reads "negative" or "positive", not as its code −1 or +1; a check
(``check``) reads as what holds with "yes" or "no" ("w_z2 destabilises first: yes",
:data:`~dualspin.report.content.CHECK_TEXT`) and the value it was judged on; a value
the pipeline did not compute reads "no value", the reason in the explanation.
Below :data:`~dualspin.report.markup.CARD_WIDTH` each row is a card with the claim,
the verdict and both values at its top.
"""

from __future__ import annotations

import math
import re

import pandas as pd

from .content import SIGN_TEXT, check_text
from .markup import esc, table, verdict_badge
from .units import num, percent, plain_text, tolerance_label, with_unit

__all__ = ["CLAIM_HEADER", "CLAIM_COLUMNS", "explanation", "claim_table", "paper_cell",
           "reproduced_cell", "difference_cell"]

CLAIM_HEADER = ("claim", "what the paper says", "paper", "reproduced", "difference",
                "tolerance", "verdict", "explanation")
#: Column names (cell classes ``c-<name>``, the areas of a card).
CLAIM_COLUMNS = ("claim", "statement", "paper", "reproduced", "difference", "tolerance",
                 "verdict", "explanation")
NO_VALUE = "no value"


def _number(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _kind(row: pd.Series) -> str:
    """``sign``, ``check`` or ``""``: how the paper's claim is judged."""
    tolerance = str(row.get("tolerance", "") or "").strip()
    return tolerance if tolerance in ("sign", "check") else ""


def explanation(row: pd.Series) -> str:
    """The sentence shown beside a claim: its note, led by what a deviation means."""
    note = str(row.get("note", "") or "").strip()
    verdict = str(row.get("verdict", ""))
    expect = str(row.get("expect", ""))
    if verdict == "deviates":
        lead = {"deviate": "Expected to deviate.",
                "reproduce": "Unexpected: this claim should reproduce, and CI fails on it."
                }.get(expect, "Deviates.")
        return f"{lead} {note or 'No explanation recorded.'}"
    if verdict == "pending":
        return note or "No configured study computes this claim."
    if verdict == "reproduced" and expect == "deviate":
        return f"Expected to deviate, but within the tolerance here. {note}".strip()
    return note


def paper_cell(row: pd.Series) -> str:
    """The paper's value (HTML): with its unit, a direction in words, "yes" for a check."""
    value, kind = _number(row.get("paper")), _kind(row)
    if kind == "check":
        return "yes"
    if not math.isfinite(value):
        return '<span class="why">not given</span>'
    if kind == "sign":
        return esc(SIGN_TEXT[int(math.copysign(1, value)) if value else 0])
    return esc(with_unit(num(value, 6), str(row.get("unit", ""))))


def reproduced_cell(row: pd.Series) -> str:
    """The reproduced value (HTML): with its unit; a check as what holds and yes or no."""
    value = _number(row.get("reproduced"))
    if not math.isfinite(value):
        return f'<span class="why">{NO_VALUE}</span>'
    text = with_unit(num(value, 5), str(row.get("unit", "")))
    check = check_text(str(row.get("claim", "")))
    if check is None and _kind(row) == "check":
        check = ("check holds", "{value}")
    if check is None:
        return esc(text)
    holds, template = check
    answer = {"reproduced": "yes", "deviates": "no"}.get(str(row.get("verdict", "")), "—")
    shown = f' <span class="why">({esc(template.format(value=text))})</span>' if template else ""
    return f'<span class="holds">{esc(holds)}: {answer}</span>{shown}'


def difference_cell(row: pd.Series) -> str:
    """Reproduced − paper with its unit and, in brackets, relative; ``""`` where the
    claim has no numeric difference (a direction, a check, a value not computed)."""
    diff, rel = _number(row.get("abs_diff")), _number(row.get("rel_diff"))
    if not math.isfinite(diff):
        return ""
    text = with_unit(num(diff, 3, signed=True), str(row.get("unit", "")))
    if math.isfinite(rel):
        return f'{esc(text)} <span class="nowrap">({esc(percent(rel))})</span>'
    return esc(text)


def claim_table(rows: pd.DataFrame, caption: str = "") -> str:
    """The claims of ``rows`` as a table, one ``<tr data-claim>`` per claim."""
    cells, attrs = [], []
    for _, row in rows.iterrows():
        cells.append([
            f"<code>{esc(row['claim'])}</code>",
            esc(plain_text(row.get("statement", ""))),
            paper_cell(row),
            reproduced_cell(row),
            difference_cell(row),
            esc(tolerance_label(str(row.get("tolerance", "") or ""))),
            verdict_badge(row.get("verdict", "")),
            esc(plain_text(explanation(row))),
        ])
        verdict = re.sub(r"[^a-z]", "", str(row.get("verdict", "")).lower())
        attrs.append(f'data-claim="{esc(row["claim"])}" data-verdict="{esc(verdict)}" '
                     f'class="row-{esc(verdict or "none")}"')
    return table(CLAIM_HEADER, cells, numeric=(2, 3, 4), row_attrs=attrs, caption=caption,
                 css="claims cards", columns=CLAIM_COLUMNS)
