"""Paper Table 3: the Jacobian eigenvalues, paper against reproduction.

The table (CSV and Markdown) lists, for every wind case and oscillation mode, the
real part [1/s] and the imaginary part [rad/s] of the upper eigenvalue of the pair,
as printed in the paper and as reproduced, their difference (reproduced − paper),
the tolerance and the verdict.  The figure places the same eigenvalues in the
complex plane, one panel per feature point: paper values as large open markers,
reproduced values as small filled markers of the same shape and colour, so that
agreement shows as a dot inside its ring.
"""

from __future__ import annotations

import math
import os
import re

import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from ..io import InputError, atomic_path
from . import style
from .phase import wind_label

__all__ = ["table3_comparison", "eigenvalue_table", "parse_claim"]

REQUIRED_COLUMNS = ("claim", "paper", "reproduced", "tolerance", "verdict")
TABLE_COLUMNS = ["case", "mode", "part", "paper", "reproduced", "difference",
                 "tolerance", "verdict"]
CLAIM_PATTERN = re.compile(r"^eig\.(?P<fp>[^.]+)\.(?P<case>[^.]+)\.mode(?P<mode>\d+)"
                           r"\.(?P<part>re|im)$")
WIND_TAG = re.compile(r"^(?:wy(?P<wy>[0-9mp]+))?(?:wz(?P<wz>[0-9mp]+))?$")
CASE_MARKERS = ["o", "s", "D", "^", "v", "P", "h"]

PANEL_SIZE = (style.PAGE_WIDTH / 2, 2.9)  # [inch]


def _where(reproduction: pd.DataFrame | None) -> str:
    """``'<file>: '`` for a table read from a file (``attrs["source"]``), else ''."""
    source = reproduction.attrs.get("source", "") if reproduction is not None else ""
    return f"{source}: " if source else ""


def parse_claim(claim: str, reproduction: pd.DataFrame | None = None) -> dict:
    """Split ``eig.<fp>.<case>.mode<k>.<re|im>`` into fp, case, mode (int) and part;
    :class:`~dualspin.io.InputError` (naming the table's file) if it is not of that form."""
    match = CLAIM_PATTERN.match(claim)
    if match is None:
        raise InputError(f"{_where(reproduction)}table3_comparison: claim id {claim!r} is "
                         "not of the form eig.<fp>.<case>.mode<k>.<re|im>")
    return {**match.groupdict(), "mode": int(match["mode"])}


def eigenvalue_table(reproduction: pd.DataFrame) -> pd.DataFrame:
    """The Table 3 rows of ``reproduction`` (claims ``eig.*.re`` / ``eig.*.im``).

    Columns: case (``<fp>_<wind>``), mode, part (``re`` [1/s] or ``im`` [rad/s]), paper,
    reproduced, difference (reproduced − paper), tolerance, verdict.  An extra column
    ``feature_point`` (upper case) is kept for the figure.  Errors are
    :class:`~dualspin.io.InputError` and name the table's file, when it was read from one
    (``reproduction.attrs["source"]``).
    """
    where = _where(reproduction)
    missing = [c for c in REQUIRED_COLUMNS if c not in reproduction.columns]
    if missing:
        raise InputError(f"{where}table3_comparison: reproduction lacks columns "
                         f"{', '.join(missing)}")
    claims = reproduction["claim"].astype(str)
    rows = reproduction[claims.str.startswith("eig.") & claims.str.endswith((".re", ".im"))]
    if rows.empty:
        raise InputError(f"{where}table3_comparison: reproduction has no eigenvalue claims "
                         "(eig.<fp>.<case>.mode<k>.<re|im>)")
    parsed = pd.DataFrame([parse_claim(c, reproduction) for c in rows["claim"]],
                          index=rows.index)
    paper = rows["paper"].astype(float)
    reproduced = rows["reproduced"].astype(float)
    return pd.DataFrame({
        "case": parsed["fp"] + "_" + parsed["case"],
        "mode": parsed["mode"],
        "part": parsed["part"],
        "paper": paper,
        "reproduced": reproduced,
        "difference": reproduced - paper,
        "tolerance": rows["tolerance"].fillna("").astype(str),
        "verdict": rows["verdict"].fillna("").astype(str),
        "feature_point": parsed["fp"].str.upper(),
    }).reset_index(drop=True)


#: Number format of each numeric Markdown column.
MARKDOWN_FORMATS = {"paper": "{:.4g}", "reproduced": "{:.4f}", "difference": "{:+.4f}"}


def _cell(column: str, value) -> str:
    """One Markdown cell: numbers in the column's format, missing values as ``—``."""
    if column not in MARKDOWN_FORMATS:
        return str(value) or "—"
    return "—" if math.isnan(value) else MARKDOWN_FORMATS[column].format(value)


def _markdown(table: pd.DataFrame) -> str:
    """Table 3 as a Markdown table followed by a note on units."""
    align = {"case": ":---", "part": ":---", "verdict": ":---"}
    lines = ["| " + " | ".join(TABLE_COLUMNS) + " |",
             "|" + "|".join(align.get(c, "---:") for c in TABLE_COLUMNS) + "|"]
    lines += ["| " + " | ".join(_cell(c, row[c]) for c in TABLE_COLUMNS) + " |"
              for _, row in table.iterrows()]
    lines += ["", "Real parts (re) in 1/s, imaginary parts (im) in rad/s; "
              "difference = reproduced − paper."]
    return "\n".join(lines) + "\n"


def _write_text(path: str, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _case_legend(case: str) -> str:
    """Legend text of a case id ``<fp>_<wind tag>``, e.g. ``$w_{y2}$ = 10 m/s``."""
    tag = case.split("_", 1)[1]
    if tag == "calm":
        return "no wind"
    match = WIND_TAG.match(tag)
    if match is None or not any(match.groupdict().values()):
        return tag
    value = {k: float(v.replace("m", "-").replace("p", ".")) if v else 0.0
             for k, v in match.groupdict().items()}
    return wind_label(value["wy"], value["wz"])


def _eigenvalues(table: pd.DataFrame, column: str) -> pd.DataFrame:
    """Eigenvalues from ``column`` as columns re [1/s] and im [rad/s] per (case, mode);
    pairs with a missing part are dropped."""
    wide = table.set_index(["case", "mode", "part"])[column].unstack("part")
    return wide.reindex(columns=["re", "im"]).dropna()


def _draw_panel(ax, fp: str, table: pd.DataFrame) -> None:
    """Paper (open) and reproduced (filled) eigenvalues of one feature point."""
    paper, reproduced = _eigenvalues(table, "paper"), _eigenvalues(table, "reproduced")
    cases = list(dict.fromkeys(table["case"]))
    handles = []
    for k, case in enumerate(cases):
        colour = style.OKABE_ITO[k % len(style.OKABE_ITO)]
        marker = CASE_MARKERS[k % len(CASE_MARKERS)]
        if case in paper.index.get_level_values("case"):
            p = paper.loc[case]
            ax.plot(p["re"], p["im"], linestyle="none", marker=marker, ms=9, mfc="none",
                    mec=colour, mew=1.0, zorder=2)
        if case in reproduced.index.get_level_values("case"):
            r = reproduced.loc[case]
            ax.plot(r["re"], r["im"], linestyle="none", marker=marker, ms=3.5, color=colour,
                    mec="black", mew=0.3, zorder=3)
        handles.append(Line2D([], [], linestyle="none", marker=marker, ms=5, color=colour,
                              label=_case_legend(case)))
    handles += [Line2D([], [], linestyle="none", marker="o", ms=9, mfc="none", mec="black",
                       label="paper"),
                Line2D([], [], linestyle="none", marker="o", ms=3.5, color="black",
                       label="reproduced")]
    _label_modes(ax, reproduced)
    ax.margins(0.15)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(r"Re $\lambda$ [1/s]")
    ax.set_ylabel(r"Im $\lambda$ [rad/s]")
    ax.set_title(fp)
    ax.legend(handles=handles, loc="best")


def _label_modes(ax, reproduced: pd.DataFrame) -> None:
    """Write ``mode k`` to the right of the rightmost reproduced eigenvalue of each mode."""
    for mode, group in reproduced.groupby(level="mode"):
        rightmost = group.loc[group["re"].idxmax()]
        ax.annotate(f"mode {mode}", (rightmost["re"], rightmost["im"]),
                    xytext=(10, 0), textcoords="offset points", va="center", fontsize=7)


def _figure(table: pd.DataFrame, out_base: str) -> None:
    """The complex-plane comparison, one panel per feature point, saved as PNG and SVG."""
    fps = sorted(table["feature_point"].unique(), key=style.feature_point_key)
    with style.styled():
        fig = style.new_figure(PANEL_SIZE[0] * len(fps), PANEL_SIZE[1])
        axes = fig.subplots(1, len(fps), squeeze=False).ravel()
        for k, (ax, fp) in enumerate(zip(axes, fps)):
            _draw_panel(ax, fp, table[table["feature_point"] == fp])
            style.panel_label(ax, k)
        style.save(fig, out_base)


def table3_comparison(reproduction: pd.DataFrame, out_base: str | os.PathLike) -> None:
    """Table 3, paper versus reproduction: ``out_base`` + ``.csv``, ``.md``, ``.png``, ``.svg``.

    ``reproduction`` has one row per claim (columns claim, paper, reproduced,
    tolerance, verdict, ...); only the eigenvalue claims ``eig.<fp>.<case>.mode<k>.re|im``
    are used.  Raises ValueError if there are none or a column is missing.
    """
    base = os.fspath(out_base)
    table = eigenvalue_table(reproduction)
    with atomic_path(base + ".csv") as tmp:
        table[TABLE_COLUMNS].to_csv(tmp, index=False)
    _write_text(base + ".md", _markdown(table[TABLE_COLUMNS]))
    _figure(table, base)
