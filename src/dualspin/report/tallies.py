"""The claims of the reproduction table counted: per verdict, and grouped by the paper's
section.

Input: the table as :func:`dualspin.report.inputs.read_table` gives it (one row per
claim, with ``verdict`` and ``section`` columns).  Output: plain data (counts, texts,
row positions), no HTML.  Nothing here raises on a table with no rows.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import pandas as pd

from .content import SECTION_TITLES, section_key

__all__ = ["VERDICTS", "NOT_IN_PAPER", "ClaimGroup", "verdict_counts", "verdict_tally",
           "section_number", "claim_groups"]

#: The verdicts of the reproduction table, in the order the report lists them.
VERDICTS = ("reproduced", "deviates", "recorded", "pending")
#: Title of the group of claims the paper does not list.
NOT_IN_PAPER = "Computed by the pipeline, not claims of the paper"


@dataclass(frozen=True)
class ClaimGroup:
    """The claims of one section of the paper: its number (``""`` for claims the paper
    does not list), its title, and the rows of the table, in table order."""

    number: str
    title: str
    rows: pd.DataFrame


def verdict_counts(table: pd.DataFrame) -> dict[str, int]:
    """Number of claims per verdict, the four of :data:`VERDICTS` first (zero included),
    then any other verdict the table holds."""
    counts = table["verdict"].value_counts().to_dict()
    ordered = {v: int(counts.pop(v, 0)) for v in VERDICTS}
    return {**ordered, **{str(k): int(v) for k, v in counts.items()}}


def verdict_tally(rows: pd.DataFrame) -> str:
    """``3 reproduced, 1 deviates``: the verdicts of ``rows``, the most frequent first,
    only those present."""
    counts = rows["verdict"].value_counts().to_dict()
    return ", ".join(f"{n} {v}" for v, n in counts.items())


def section_number(section: str) -> str:
    """The leading number of a paper section label (``4.4.1 Fig. 10`` -> ``4.4.1``);
    ``""`` where the label does not start with one."""
    number = section.split(" ", 1)[0] if section else ""
    return number if re.fullmatch(r"\d+(\.\d+)*", number) else ""


def claim_groups(table: pd.DataFrame) -> list[ClaimGroup]:
    """The claims by the paper's section, in the paper's order (§4.1 before §4.4.1),
    the claims the paper does not list last."""
    groups: dict[str, list[int]] = {}
    for i, section in enumerate(table["section"]):
        groups.setdefault(section_number(section), []).append(i)
    order = sorted((n for n in groups if n), key=section_key) + ([""] if "" in groups else [])
    return [ClaimGroup(n, SECTION_TITLES.get(n, f"§{n}") if n else NOT_IN_PAPER,
                       table.iloc[groups[n]]) for n in order]
